# Script mode (cmake -DIN=file -DOUT=header -DNAMESPACE=ns -DNAME=identifier -P this file): writes a
# header that holds the text of IN as a std::string_view constant, so that a program carries the
# file (the shipped default model) and needs no path to find it at run time. The text is cut into
# raw-string pieces of at most 8000 bytes (compilers limit single literals), which the compiler
# joins; IN must not contain the delimiter )mlpslam_embed".
file(READ "${IN}" text)
string(FIND "${text}" ")mlpslam_embed\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter")
endif()
string(LENGTH "${text}" length)
set(pieces "")
set(offset 0)
while(offset LESS length)
  string(SUBSTRING "${text}" ${offset} 8000 piece)
  string(APPEND pieces "    R\"mlpslam_embed(${piece})mlpslam_embed\"\n")
  math(EXPR offset "${offset} + 8000")
endwhile()
if(pieces STREQUAL "")
  set(pieces "    \"\"\n")
endif()
get_filename_component(source_name "${IN}" NAME)
file(WRITE "${OUT}.tmp" "// Generated at build time by cmake/mlpslamEmbedText.cmake from ${source_name}: do not edit.
#pragma once
#include <string_view>

namespace ${NAMESPACE} {
/// The text of ${source_name}, embedded.
inline constexpr std::string_view ${NAME} =
${pieces};
}  // namespace ${NAMESPACE}
")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
