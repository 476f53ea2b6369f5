#include "mlpslam/cli.hpp"

#include <mlpslam/io/atomic_file.hpp>

#include <iostream>
#include <unistd.h>

int main(int argc, char** argv) {
    mlpslam::remove_temporaries_on_signals();  // a kill during --out leaves no OUT.tmp-* behind
    std::vector<std::string> args(argv, argv + argc);
    return mlpslam::cli::run(args, std::cout, std::cerr, isatty(STDOUT_FILENO) != 0);
}
