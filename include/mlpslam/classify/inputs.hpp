#pragma once
/// @file classify/inputs.hpp
/// The named inputs a learned classifier reads from a PointBatch, in order: the three errors
/// (e_I, e_D, e_Re) and the box-context features (depth_z, depth_robust_z, box_u, box_v,
/// depth_m, group_size). A model file records these names (mlp/io.hpp, version 2);
/// ClassifierInputs turns them into the model's input rows and refuses, naming the input, a batch
/// that lacks one, before any work.

#include <mlpslam/classify/normalization.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/stages/box_context_inputs.hpp>
#include <mlpslam/stages/point_batch.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam {

/// Where a named input lives in a PointBatch.
struct InputSource {
    enum class Kind : std::uint8_t { Error, BoxContext } kind = Kind::Error;
    std::size_t row = 0;  ///< row of PointBatch::errors or PointBatch::box_context
};

/// The source of a known input name, or nothing.
[[nodiscard]] inline std::optional<InputSource> find_input(std::string_view name) noexcept {
    for (std::size_t k = 0; k < kErrorFeatureCount; ++k)
        if (kErrorFeatureNames[k] == name) return InputSource{InputSource::Kind::Error, k};
    for (std::size_t k = 0; k < kBoxContextFeatureCount; ++k)
        if (kBoxContextFeatureNames[k] == name) return InputSource{InputSource::Kind::BoxContext, k};
    return std::nullopt;
}

/// The three error names followed by the names of `context`: the inputs of mlp (no context) or mlp+.
[[nodiscard]] inline std::vector<std::string> error_and_context_names(std::span<const BoxContextFeature> context) {
    std::vector<std::string> names(kErrorFeatureNames.begin(), kErrorFeatureNames.end());
    for (auto f : context) names.emplace_back(kBoxContextFeatureNames[static_cast<std::size_t>(f)]);
    return names;
}

/// Parses a comma-separated list of box-context feature names ("depth_z,box_u").
/// @throws InvalidArgument for an unknown or repeated name, or an empty item.
[[nodiscard]] inline std::vector<BoxContextFeature> parse_box_context_features(std::string_view list) {
    std::vector<BoxContextFeature> out;
    std::size_t start = 0;
    while (start <= list.size()) {
        const std::size_t comma = std::min(list.find(',', start), list.size());
        const auto f = parse_box_context_feature(list.substr(start, comma - start));
        if (std::find(out.begin(), out.end(), f) != out.end())
            throw InvalidArgument("box-context feature '" + std::string(list.substr(start, comma - start)) +
                                  "' is listed twice");
        out.push_back(f);
        start = comma + 1;
    }
    return out;
}

/// The names a classifier reads, resolved once; gather() builds its input rows from a batch.
class ClassifierInputs {
public:
    ClassifierInputs() = default;
    /// @throws InvalidArgument naming an input mlpslam cannot build from a batch.
    explicit ClassifierInputs(std::span<const std::string> names) : names_(names.begin(), names.end()) {
        for (const auto& n : names_) {
            const auto s = find_input(n);
            if (!s) {
                std::string known;
                for (auto k : kErrorFeatureNames) (known += known.empty() ? "" : ", ") += k;
                known += ", " + box_context_feature_list();
                throw InvalidArgument("input '" + n + "' is not one mlpslam can build from a point batch (known: " +
                                      known + ")");
            }
            sources_.push_back(*s);
            needs_context_ = needs_context_ || s->kind == InputSource::Kind::BoxContext;
        }
    }

    /// Number of input rows.
    [[nodiscard]] std::size_t size() const noexcept { return names_.size(); }
    [[nodiscard]] const std::vector<std::string>& names() const noexcept { return names_; }
    /// Whether any input is a box-context feature.
    [[nodiscard]] bool needs_box_context() const noexcept { return needs_context_; }
    /// True when the inputs are exactly e_I, e_D, e_Re: the batch's error rows can be read in place.
    [[nodiscard]] bool errors_only() const noexcept {
        if (sources_.size() != kErrorFeatureCount) return false;
        for (std::size_t k = 0; k < sources_.size(); ++k)
            if (sources_[k].kind != InputSource::Kind::Error || sources_[k].row != k) return false;
        return true;
    }

    /// @throws InvalidArgument naming the first input `batch` lacks (a box-context input when the
    /// batch has no box grouping). An empty batch lacks nothing.
    void require(const PointBatch& batch) const {
        if (!needs_context_ || batch.has_box_context || batch.empty()) return;
        for (std::size_t k = 0; k < sources_.size(); ++k)
            if (sources_[k].kind == InputSource::Kind::BoxContext)
                throw InvalidArgument("the model reads input '" + names_[k] + "' (input " + std::to_string(k + 1) +
                                      " of " + std::to_string(names_.size()) +
                                      "), a box-context feature, but the batch has no box grouping "
                                      "(for a labelled CSV: no 'track' column)");
    }

    /// The model's input rows for `batch`: a view of batch.errors when errors_only(), else the rows
    /// gathered into `scratch` (no allocation once it is large enough).
    /// @throws InvalidArgument as require().
    [[nodiscard]] FeatureView gather(const PointBatch& batch, FeatureBatch& scratch) const {
        require(batch);
        if (errors_only()) return batch.errors.view();
        const std::size_t n = batch.size();
        scratch.resize(sources_.size(), n);
        if (n == 0) return scratch.view();
        for (std::size_t k = 0; k < sources_.size(); ++k) {
            const auto& s = sources_[k];
            const FeatureBatch& from = s.kind == InputSource::Kind::Error ? batch.errors : batch.box_context;
            std::copy_n(from.row(s.row).data(), n, scratch.row(k).data());
        }
        return scratch.view();
    }

private:
    std::vector<std::string> names_;
    std::vector<InputSource> sources_;
    bool needs_context_ = false;
};

}  // namespace mlpslam
