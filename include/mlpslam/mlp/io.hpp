#pragma once
/// @file mlp/io.hpp
/// Over 300 lines: the weights format has one reader and one writer that must stay in step (all versions).
/// The MLP weights file: small, versioned, human-readable text.
///
///     mlpslam-mlp 2       <- 3 when the model holds an operating point (temperature, threshold)
///     dims 3
///     inputs e_I e_D e_Re  <- what each input row is (classify/inputs.hpp), in order
///     scaling log1p raw log1p
///     mean 2.1 0.43 1.7
///     std 1.9 0.61 1.2
///     trained_on kitti drive 0005, split seed 1, preset default
///     layers 2
///     layer 3 64          <- inputs outputs, then `outputs` rows of `inputs` weights (W row j)
///     0.12 -0.5 0.03
///     ...
///     bias 0.01 ...       <- `outputs` values
///     layer 64 2
///     ...
///     temperature 1.37    <- version 3 only, each line optional: the softmax temperature T
///     threshold 0.5       <- and the decision threshold on softmax(logits / T)[1]
///     end
///
/// An mlp+ model names its box-context inputs after the errors (`inputs e_I e_D e_Re depth_z
/// box_u`), each with its scaling, mean and std in the same column. Version 1 (no `inputs` line)
/// still loads: its inputs are e_I, e_D, e_Re (then input4, ... for a wider file, which no batch
/// provides). Numbers are written in the shortest form that reads back to the same float, so save
/// then load is exact. Lines starting with '#' and blank lines are ignored. trained_on is one line
/// of free text (line breaks in it are written as spaces; bytes that are not UTF-8 are replaced by
/// U+FFFD on write and on read, so the text is always valid UTF-8). A model without an operating
/// point is written as version 2, byte for byte as before version 3 existed; one with a
/// temperature or a threshold as version 3, which older readers refuse by its version instead of
/// classifying with a different operating point. scripts/export_torch.py writes version 1.

#include <mlpslam/classify/normalization.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/io/text_reader.hpp>
#include <mlpslam/limits.hpp>
#include <mlpslam/mlp/model.hpp>

#include <charconv>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam {

/// The first line of every weights file, without the version number.
inline constexpr std::string_view kMlpFileMagic = "mlpslam-mlp";
/// The newest version this library writes (it reads 1, 2 and 3; writes 2 for a model without an
/// operating point, 3 for one with).
inline constexpr int kMlpFileVersion = 3;

namespace detail {

/// `text` with every byte sequence that is not well-formed UTF-8 replaced by U+FFFD and control
/// characters (line breaks, tabs, ...) by spaces.
[[nodiscard]] inline std::string printable_utf8(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    const auto* p = reinterpret_cast<const unsigned char*>(text.data());
    const std::size_t n = text.size();
    for (std::size_t i = 0; i < n;) {
        const unsigned char c = p[i];
        std::size_t len = 0;
        unsigned lo = 0x80, hi = 0xBF;  // allowed range of the second byte
        if (c < 0x80) len = 1;
        else if (c >= 0xC2 && c <= 0xDF) len = 2;
        else if (c == 0xE0) len = 3, lo = 0xA0;
        else if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) len = 3;
        else if (c == 0xED) len = 3, hi = 0x9F;
        else if (c == 0xF0) len = 4, lo = 0x90;
        else if (c >= 0xF1 && c <= 0xF3) len = 4;
        else if (c == 0xF4) len = 4, hi = 0x8F;
        bool ok = len > 0 && i + len <= n;
        for (std::size_t k = 1; ok && k < len; ++k) {
            const unsigned b = p[i + k];
            ok = k == 1 ? (b >= lo && b <= hi) : (b >= 0x80 && b <= 0xBF);
        }
        if (!ok) {
            out += "\xEF\xBF\xBD";
            ++i;
        } else if (len == 1) {
            out += (c < 0x20 || c == 0x7F) ? ' ' : static_cast<char>(c);
            ++i;
        } else {
            out.append(text.substr(i, len));
            i += len;
        }
    }
    return out;
}

/// trained_on as the file holds it: printable UTF-8 (printable_utf8), leading and trailing blanks
/// removed, so that reading what was written gives back the same text.
[[nodiscard]] inline std::string provenance_text(std::string_view text) {
    std::string t = printable_utf8(text);
    const std::size_t b = t.find_first_not_of(" \t");
    if (b == std::string::npos) return {};
    const std::size_t e = t.find_last_not_of(" \t");
    return t.substr(b, e - b + 1);
}

inline void append_mlp_float(std::string& out, float v) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, res.ptr);
}

/// Reads content lines (blank and '#' lines skipped) through the one LineReader, so lines
/// longer than limits::kMaxLineBytes and read errors are refused like in every other text file,
/// and splits them on spaces and tabs.
class MlpFileReader {
public:
    MlpFileReader(std::istream& in, std::string name) : lines_(in, std::move(name)) {}

    /// Reads the next content line; throws "unexpected end of file" naming `expected`.
    void next(std::string_view expected) {
        for (;;) {
            if (!lines_.next(line_))
                throw DataError(lines_.name(), lines_.line_number() + 1,
                                "unexpected end of file, expected " + std::string(expected));
            split_fields(line_, {}, true, tokens_);
            if (!tokens_.empty() && tokens_.front().front() != '#') return;
        }
    }
    [[nodiscard]] const std::vector<std::string_view>& tokens() const noexcept { return tokens_; }
    /// The current line, valid until the next call of next().
    [[nodiscard]] std::string_view line() const noexcept { return line_; }
    [[nodiscard]] std::size_t line_no() const noexcept { return lines_.line_number(); }
    [[noreturn]] void fail(const std::string& what) const { throw DataError(lines_.name(), line_no(), what); }
    [[nodiscard]] const std::string& name() const noexcept { return lines_.name(); }

    /// Requires the line to start with `key` and hold exactly `count` values after it (any count when npos).
    void expect_key(std::string_view key, std::size_t count = std::string_view::npos) const {
        if (tokens_.front() != key) fail("expected '" + std::string(key) + "', got '" + std::string(tokens_.front()) + "'");
        if (count != std::string_view::npos && tokens_.size() != count + 1) {
            std::string what(1, '\'');  // appended piecewise: GCC 12 misreports "literal" + string&& (-Wrestrict)
            what += key;
            what += "' needs ";
            what += std::to_string(count);
            what += " values, got ";
            what += std::to_string(tokens_.size() - 1);
            fail(what);
        }
    }
    /// Token i as a finite float (parse_finite_float: correctly rounded, beyond the float range refused).
    [[nodiscard]] float number(std::size_t i) const {
        float v = 0;
        switch (parse_finite_float(tokens_[i], v)) {
            case FloatParse::Ok: return v;
            case FloatParse::OutOfRange: fail("value '" + std::string(tokens_[i]) + "' is beyond the float range");
            case FloatParse::NotANumber: break;
        }
        fail("expected a finite number, got '" + std::string(tokens_[i]) + "'");
    }
    /// Token i as a positive integer no larger than `max`.
    [[nodiscard]] std::size_t count(std::size_t i, std::size_t max) const {
        const std::string_view s = tokens_[i];
        std::size_t v = 0;
        const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
        if (res.ec != std::errc{} || res.ptr != s.data() + s.size() || v == 0 || v > max)
            fail("expected an integer in 1.." + std::to_string(max) + ", got '" + std::string(s) + "'");
        return v;
    }

private:
    LineReader lines_;
    std::string_view line_;
    std::vector<std::string_view> tokens_;
};

}  // namespace detail

/// Largest layer width a weights file may declare (limits::kMaxMlpLayerWidth).
inline constexpr std::size_t kMlpMaxLayerWidth = limits::kMaxMlpLayerWidth;

/// Writes `model` in the weights format.
/// @throws InvalidArgument when the model does not validate.
inline void write_mlp(std::ostream& out, const MlpModel& model) {
    model.validate();
    std::string s;
    const bool operating_point = model.has_operating_point();
    s += kMlpFileMagic;
    s += operating_point ? " 3\n" : " 2\n";
    const std::size_t d = model.input_dims();
    s += "dims " + std::to_string(d) + "\ninputs";
    for (const auto& name : model.input_names()) (s += ' ') += name;
    s += "\nscaling";
    for (auto sc : model.normalizer.scaling) (s += ' ') += to_string(sc);
    s += "\nmean";
    for (float v : model.normalizer.mean) s += ' ', detail::append_mlp_float(s, v);
    s += "\nstd";
    for (float v : model.normalizer.stddev) s += ' ', detail::append_mlp_float(s, v);
    const std::string provenance = detail::provenance_text(model.trained_on);
    s += "\ntrained_on " + provenance + "\nlayers " + std::to_string(model.layers.size()) + '\n';
    for (const auto& l : model.layers) {
        s += "layer " + std::to_string(l.inputs) + ' ' + std::to_string(l.outputs) + '\n';
        for (std::size_t j = 0; j < l.outputs; ++j) {
            for (std::size_t k = 0; k < l.inputs; ++k) {
                if (k) s += ' ';
                detail::append_mlp_float(s, l.w(j, k));
            }
            s += '\n';
        }
        s += "bias";
        for (float v : l.bias) s += ' ', detail::append_mlp_float(s, v);
        s += '\n';
    }
    if (model.temperature) s += "temperature ", detail::append_mlp_float(s, *model.temperature), s += '\n';
    if (model.threshold) s += "threshold ", detail::append_mlp_float(s, *model.threshold), s += '\n';
    s += "end\n";
    out << s;
}

/// Writes `model` to `path` atomically.
inline void save_mlp(const std::filesystem::path& path, const MlpModel& model) {
    write_file_atomically(path, [&](std::ostream& out) { write_mlp(out, model); });
}

/// Parses a weights file (version 1, 2 or 3) from a stream; `name` is used in messages.
/// @throws DataError naming `name` and the line for a wrong magic or version, a missing or
/// surplus value, a number that is not finite, widths that do not chain or exceed the limits
/// (limits.hpp), a normaliser whose length is not `dims`, input names that are not `dims`
/// distinct words, a std <= 0, a last layer without 2 outputs, a temperature outside
/// [kMlpMinTemperature, kMlpMaxTemperature] or a threshold outside (0, 1) (or either given twice,
/// or in a file older than version 3), or a truncated file.
[[nodiscard]] inline MlpModel parse_mlp(std::istream& in, const std::string& name) {
    detail::MlpFileReader r(in, name);
    MlpModel m;
    r.next("the header 'mlpslam-mlp 2'");
    if (r.tokens().front() != kMlpFileMagic || r.tokens().size() != 2)
        r.fail("not an mlpslam weights file: expected 'mlpslam-mlp VERSION' (1 to " + std::to_string(kMlpFileVersion) + ")");
    if (r.tokens()[1] != "1" && r.tokens()[1] != "2" && r.tokens()[1] != "3")
        r.fail("unsupported weights file version '" + std::string(r.tokens()[1]) +
               "', this library reads versions 1, 2 and 3");
    const bool version1 = r.tokens()[1] == "1";
    const bool version3 = r.tokens()[1] == "3";
    r.next("'dims D'");
    r.expect_key("dims", 1);
    const std::size_t d = r.count(1, kMlpMaxInputDims);
    if (!version1) {
        r.next("'inputs NAME...'");
        r.expect_key("inputs");
        if (r.tokens().size() != d + 1)
            r.fail("'inputs' has " + std::to_string(r.tokens().size() - 1) + " names, dims is " + std::to_string(d));
        for (std::size_t k = 1; k <= d; ++k) {
            const std::string_view t = r.tokens()[k];
            for (std::size_t j = 1; j < k; ++j)
                if (r.tokens()[j] == t) r.fail("input '" + detail::printable_utf8(t) + "' is named twice");
            m.inputs.emplace_back(t);
        }
    }
    r.next("'scaling ...'");
    r.expect_key("scaling");
    if (r.tokens().size() != d + 1)
        r.fail("'scaling' has " + std::to_string(r.tokens().size() - 1) + " values, dims is " + std::to_string(d));
    for (std::size_t k = 1; k <= d; ++k) {
        const std::string_view t = r.tokens()[k];
        if (t == "log1p") m.normalizer.scaling.push_back(FeatureScaling::Log1p);
        else if (t == "raw") m.normalizer.scaling.push_back(FeatureScaling::Raw);
        else r.fail("scaling must be 'raw' or 'log1p', got '" + std::string(t) + "'");
    }
    for (auto* key : {"mean", "std"}) {
        r.next(std::string("'") + key + " ...'");
        r.expect_key(key);
        if (r.tokens().size() != d + 1)
            r.fail(std::string("'") + key + "' has " + std::to_string(r.tokens().size() - 1) + " values, dims is " +
                   std::to_string(d));
        const bool is_std = std::string_view(key) == "std";
        auto& v = is_std ? m.normalizer.stddev : m.normalizer.mean;
        for (std::size_t k = 1; k <= d; ++k) {
            v.push_back(r.number(k));
            if (is_std && !(v.back() > 0.0f)) r.fail("every std must be > 0, got '" + std::string(r.tokens()[k]) + "'");
        }
    }
    r.next("'trained_on ...'");
    r.expect_key("trained_on");
    {
        const std::string_view line = r.line();
        const std::size_t at = line.find("trained_on") + std::string_view("trained_on").size();
        m.trained_on = detail::provenance_text(line.substr(at));
    }
    r.next("'layers N'");
    r.expect_key("layers", 1);
    const std::size_t n_layers = r.count(1, limits::kMaxMlpLayers);
    std::size_t previous = d;
    for (std::size_t l = 0; l < n_layers; ++l) {
        r.next("'layer " + std::to_string(previous) + " OUT' (layer " + std::to_string(l + 1) + ")");
        r.expect_key("layer", 2);
        MlpLayer layer;
        layer.inputs = r.count(1, kMlpMaxLayerWidth);
        layer.outputs = r.count(2, kMlpMaxLayerWidth);
        if (layer.inputs != previous)
            r.fail("layer " + std::to_string(l + 1) + " has " + std::to_string(layer.inputs) + " inputs, expected " +
                   std::to_string(previous) + (l == 0 ? " (dims)" : " (outputs of the layer before)"));
        if (l + 1 == n_layers && layer.outputs != kMlpOutputs)
            r.fail("the last layer has " + std::to_string(layer.outputs) + " outputs, expected 2 logits");
        // No reserve: a malformed header must not ask for gigabytes before its rows are read.
        for (std::size_t j = 0; j < layer.outputs; ++j) {
            r.next("weight row " + std::to_string(j + 1) + " of layer " + std::to_string(l + 1));
            if (r.tokens().size() != layer.inputs)
                r.fail("weight row " + std::to_string(j + 1) + " of layer " + std::to_string(l + 1) + " has " +
                       std::to_string(r.tokens().size()) + " values, expected " + std::to_string(layer.inputs));
            for (std::size_t k = 0; k < layer.inputs; ++k) layer.weights.push_back(r.number(k));
        }
        r.next("'bias ...' of layer " + std::to_string(l + 1));
        r.expect_key("bias");
        if (r.tokens().size() != layer.outputs + 1)
            r.fail("'bias' of layer " + std::to_string(l + 1) + " has " + std::to_string(r.tokens().size() - 1) +
                   " values, expected " + std::to_string(layer.outputs));
        for (std::size_t j = 1; j <= layer.outputs; ++j) layer.bias.push_back(r.number(j));
        previous = layer.outputs;
        m.layers.push_back(std::move(layer));
    }
    r.next(version3 ? "'temperature T', 'threshold P' or 'end'" : "'end'");
    while (version3 && (r.tokens().front() == "temperature" || r.tokens().front() == "threshold")) {
        const bool is_t = r.tokens().front() == "temperature";
        r.expect_key(r.tokens().front(), 1);
        std::optional<float>& field = is_t ? m.temperature : m.threshold;
        if (field) r.fail(std::string("'") + (is_t ? "temperature" : "threshold") + "' is given twice");
        float v = 0;
        const bool finite = parse_finite_float(r.tokens()[1], v) == FloatParse::Ok;
        if (is_t && !(finite && v >= kMlpMinTemperature && v <= kMlpMaxTemperature))
            r.fail("temperature must be a number in [0.001, 1000], got '" + std::string(r.tokens()[1]) + "'");
        if (!is_t && !(finite && v > 0.0f && v < 1.0f))
            r.fail("threshold must be a number in (0, 1), got '" + std::string(r.tokens()[1]) + "'");
        field = v;
        r.next("'end'");
    }
    if (!version3 && (r.tokens().front() == "temperature" || r.tokens().front() == "threshold"))
        r.fail("'" + std::string(r.tokens().front()) + "' needs a version-3 file ('mlpslam-mlp 3')");
    r.expect_key("end", 0);
    try {
        m.validate();
    } catch (const InvalidArgument& e) {
        throw DataError(name, r.line_no(), e.what());
    }
    return m;
}

/// Reads a weights file.
/// @throws DataError naming the file when it cannot be opened, and as parse_mlp.
[[nodiscard]] inline MlpModel load_mlp(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw DataError(path.string(), 0, "cannot open MLP weights file for reading");
    return parse_mlp(in, path.string());
}

}  // namespace mlpslam
