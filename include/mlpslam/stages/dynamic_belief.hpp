#pragma once
/// @file stages/dynamic_belief.hpp
/// Evidence over time: the pipeline's stage after the classifier. A SLAM system sees the same
/// object, and the same feature, for many frames; judging each point alone in one frame pair
/// throws that away. DynamicBelief keeps a dynamic belief (log-odds) per feature track and per
/// object track, accumulated from the classifier's probabilities with a decay and a cap, and
/// labels each candidate from its own belief and its object's:
///
///     l      = logit(p_dynamic) - logit(t), p clamped to [floor, 1 - floor]   (the frame's evidence;
///              t the classifier's decision threshold, 0.5 unless its model stores one)
///     L_obj <- clamp(decay^dt * L_obj + mean of l over the object's candidates, +-cap)
///     L_pt  <- clamp(decay^dt * L_pt + l, +-cap)
///     dynamic  when  L_pt + object_weight * L_obj > threshold,
///              or when the classifier refused it in this frame (keep_frame_refusals, default)
///
/// A point or object seen for the first time (or not for `forget_frames` frames) starts from its
/// frame's evidence, and an object enters the decision only from its second frame, so new points
/// of new objects get the single-frame decision. A mover whose single-frame probabilities hover
/// near the threshold is caught as they add up; the cap bounds how long a car that pulls away
/// stays "static" (two to three frames at the defaults). With keep_frame_refusals off the beliefs
/// also take refusals back (a parked car that looked static for many frames keeps its points
/// through one noisy frame): better labels, a worse pose on the streets measured, because what the
/// classifier refuses on a static object is mostly that frame's outliers (docs/belief.md).
/// Deterministic; no allocation once the tables have grown to the scene. EvidenceStage is the
/// concept a replacement satisfies.

#include <mlpslam/error.hpp>
#include <mlpslam/radix_sort.hpp>
#include <mlpslam/types.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace mlpslam {

/// One frame's candidates as the evidence stage sees them, in the classifier's batch order.
struct CandidateEvidence {
    /// The classifier's probability of dynamic per candidate; empty when it gives labels only
    /// (the rules, the SVM): the stage then reads `verdict` as evidence of a fixed strength.
    std::span<const float> p_dynamic;
    std::span<const std::uint8_t> verdict;    ///< the single-frame label: 0 static, 1 dynamic
    std::span<const std::uint64_t> point_id;  ///< feature-track identity (kNoPointId: none); empty: none
    std::span<const int> track_id;            ///< the object's track id (< 0: untracked); empty: none
    /// The call re-runs the frame of the previous call (the frontend matched it again): its
    /// evidence replaces the previous call's instead of adding to it.
    bool repeat_of_last_frame = false;
    /// The probability at which the classifier's verdicts flip (its decision threshold, in
    /// (0, 1)): evidence is measured from it, so a point seen once gets the classifier's label.
    float verdict_threshold = 0.5f;
};

/// A stage that turns the classifier's single-frame verdicts into the pipeline's labels
/// (labels.size() >= the candidate count, 0 static / 1 dynamic), returning how many labels
/// differ from the verdicts. Called once per FilterPipeline::process in the classifier modes,
/// with zero candidates too (time passes for the stage).
template <class S>
concept EvidenceStage = requires(S& stage, const CandidateEvidence& evidence, std::span<std::uint8_t> labels) {
    { stage.update(evidence, labels) } -> std::convertible_to<std::size_t>;
};

/// Settings of DynamicBelief (see the file comment for the rule).
struct DynamicBeliefConfig {
    /// Whether the stage acts. Unset (the default): as the pipeline's mode says
    /// (FilterModeInfo::evidence_by_default: on in `full`, the mode its settings were chosen for;
    /// off in the others, so `mlp` and the rules stay single-frame baselines); a DynamicBelief used
    /// alone acts. true: in every classifier mode; false: nowhere, the verdicts pass unchanged
    /// (the single-frame pipeline).
    std::optional<bool> enabled;
    float decay = 0.8f;                 ///< per frame, on both beliefs, in (0, 1]
    float cap = 4.0f;                   ///< |belief| at most this, log-odds (> 0)
    float object_weight = 1.0f;         ///< weight of the object's belief in the decision (>= 0)
    float threshold = 0.0f;             ///< dynamic above this combined log-odds (0: p = 0.5)
    float probability_floor = 0.02f;    ///< p clamped to [floor, 1 - floor] before the logit, in (0, 0.5)
    float label_evidence = 2.0f;        ///< log-odds of one verdict of a classifier without probabilities (> 0)
    /// An identity last seen `forget_frames` or more frames ago starts anew (in [1, 1000]).
    std::uint32_t forget_frames = 10;
    /// A candidate the classifier refuses in this frame stays refused whatever the beliefs say:
    /// the beliefs only add refusals. (A static object's point whose errors disagree with the
    /// coarse pose in one frame is an outlier of that frame, whatever the object does.) Chosen
    /// for the pose over the evidence suite (docs/belief.md); false: the beliefs may overrule.
    bool keep_frame_refusals = true;

    /// @throws InvalidArgument naming the first setting out of range.
    void validate() const {
        auto bad = [](const char* name, double v, const char* range) {
            return InvalidArgument(std::string("belief ") + name + " " + std::to_string(v) + " is not " + range);
        };
        if (!(decay > 0.0f && decay <= 1.0f)) throw bad("decay", decay, "in (0, 1]");
        if (!(cap > 0.0f && std::isfinite(cap))) throw bad("cap", cap, "finite and > 0");
        if (!(object_weight >= 0.0f && std::isfinite(object_weight))) throw bad("object weight", object_weight, "finite and >= 0");
        if (!std::isfinite(threshold)) throw bad("threshold", threshold, "finite");
        if (!(probability_floor > 0.0f && probability_floor < 0.5f)) throw bad("probability floor", probability_floor, "in (0, 0.5)");
        if (!(label_evidence > 0.0f && std::isfinite(label_evidence))) throw bad("label evidence", label_evidence, "finite and > 0");
        if (forget_frames < 1 || forget_frames > 1000)
            throw InvalidArgument("belief forget frames " + std::to_string(forget_frames) + " is not in [1, 1000]");
    }
};

/// The bundled EvidenceStage (see the file comment). Not thread-safe: one per pipeline.
class DynamicBelief {
public:
    /// @throws InvalidArgument from DynamicBeliefConfig::validate.
    explicit DynamicBelief(DynamicBeliefConfig config = {}) : config_(config) {
        config_.validate();
        decay_pow_.resize(config_.forget_frames + 1);
        float d = 1.0f;
        for (float& x : decay_pow_) x = d, d *= config_.decay;
    }

    /// Whether it acts, where the caller's default is `by_default` (FilterPipeline passes its
    /// mode's, DynamicBeliefConfig::enabled).
    [[nodiscard]] bool enabled(bool by_default = true) const noexcept { return config_.enabled.value_or(by_default); }
    [[nodiscard]] const DynamicBeliefConfig& config() const noexcept { return config_; }

    /// Labels the frame's candidates (see EvidenceStage). Disabled: copies the verdicts.
    /// Labels min(verdict, labels) candidates; a probability, id or track span shorter than
    /// that is not read (as if empty).
    std::size_t update(const CandidateEvidence& in, std::span<std::uint8_t> labels) {
        const std::size_t n = std::min(in.verdict.size(), labels.size());
        std::copy_n(in.verdict.begin(), n, labels.begin());
        if (!enabled()) return 0;
        if (!in.repeat_of_last_frame && staged_) {
            points_.swap(next_points_);
            objects_.swap(next_objects_);
            ++frame_;
        }
        staged_ = true;
        const bool has_p = in.p_dynamic.size() >= n;
        const bool has_ids = in.point_id.size() >= n;
        const bool has_tracks = in.track_id.size() >= n;

        // The frame's evidence per candidate, and per object its mean.
        const float t = in.verdict_threshold > 0.0f && in.verdict_threshold < 1.0f ? in.verdict_threshold : 0.5f;
        const float offset = std::log(t / (1.0f - t));
        evidence_.resize(n);
        for (std::size_t k = 0; k < n; ++k)
            evidence_[k] = has_p ? log_odds(in.p_dynamic[k]) - offset : verdict_evidence(in.verdict[k]);
        // Each object's mean evidence, summed in ascending order of value (a defined order,
        // whatever the candidates' order): one sort of (object, value) keys.
        object_keys_.clear();
        if (has_tracks)
            for (std::size_t k = 0; k < n; ++k)
                if (in.track_id[k] >= 0) object_keys_.push_back(object_key(in.track_id[k], evidence_[k]));
        radix_sort(object_keys_, key_scratch_, [](std::uint64_t key) { return key; });
        frame_objects_.clear();
        for (std::size_t i = 0; i < object_keys_.size();) {
            const std::uint64_t id = object_keys_[i] >> 32;
            double sum = 0.0;
            std::size_t j = i;
            for (; j < object_keys_.size() && (object_keys_[j] >> 32) == id; ++j) sum += key_value(object_keys_[j]);
            frame_objects_.push_back({id, static_cast<float>(sum / static_cast<double>(j - i)), frame_});
            i = j;
        }

        // The objects' beliefs after this frame (first frame of an object: its mean evidence).
        for (Entry& o : frame_objects_) {
            const Entry* old = find(objects_, o.id);
            o.known = old != nullptr;
            o.log_odds = clamp(old ? decayed(*old) + o.log_odds : o.log_odds);
        }

        // The feature tracks' beliefs: the frame's identities sorted by id and walked along the
        // remembered (sorted) table, one pass instead of a search per candidate.
        point_belief_.resize(n);
        for (std::size_t k = 0; k < n; ++k) point_belief_[k] = evidence_[k];
        by_id_.clear();
        if (has_ids)
            for (std::size_t k = 0; k < n; ++k)
                if (in.point_id[k] != kNoPointId) by_id_.push_back({in.point_id[k], static_cast<std::uint32_t>(k)});
        radix_sort(by_id_, id_scratch_, [](const IdOf& e) { return e.id; });
        frame_points_.clear();
        std::size_t r = 0;  // into points_
        for (std::size_t i = 0; i < by_id_.size();) {
            const std::uint64_t id = by_id_[i].id;
            while (r < points_.size() && points_[r].id < id) ++r;
            const Entry* old = r < points_.size() && points_[r].id == id && remembered(points_[r]) ? &points_[r] : nullptr;
            // an id given twice in one frame (a host's duplicate) keeps its lowest belief
            float lowest = std::numeric_limits<float>::infinity();
            for (; i < by_id_.size() && by_id_[i].id == id; ++i) {
                const std::uint32_t k = by_id_[i].candidate;
                if (old) point_belief_[k] = clamp(decayed(*old) + evidence_[k]);
                lowest = std::min(lowest, point_belief_[k]);
            }
            frame_points_.push_back({id, lowest, frame_});
        }

        // Each candidate's label.
        std::size_t changed = 0;
        for (std::size_t k = 0; k < n; ++k) {
            float score = point_belief_[k];
            if (has_tracks && in.track_id[k] >= 0) {
                const Entry* o = find(frame_objects_, static_cast<std::uint64_t>(in.track_id[k]));
                if (o && o->known) score += config_.object_weight * o->log_odds;
            }
            const std::uint8_t label = score > config_.threshold || (config_.keep_frame_refusals && in.verdict[k] != 0) ? 1 : 0;
            changed += label != labels[k];
            labels[k] = label;
        }

        merge(points_, frame_points_, next_points_);
        merge(objects_, frame_objects_, next_objects_);
        return changed;
    }

    /// Feature tracks and objects the stage remembers (after the last update).
    [[nodiscard]] std::size_t remembered_points() const noexcept { return next_points_.size(); }
    [[nodiscard]] std::size_t remembered_objects() const noexcept { return next_objects_.size(); }
    /// The belief about an object after the last update (nullopt-like NaN when it has none).
    [[nodiscard]] float object_belief(int track_id) const noexcept {
        const Entry* e = track_id < 0 ? nullptr : find(next_objects_, static_cast<std::uint64_t>(track_id));
        return e ? e->log_odds : std::numeric_limits<float>::quiet_NaN();
    }
    /// The belief about a feature track after the last update (NaN when it has none).
    [[nodiscard]] float point_belief(std::uint64_t point_id) const noexcept {
        const Entry* e = find(next_points_, point_id);
        return e ? e->log_odds : std::numeric_limits<float>::quiet_NaN();
    }
    /// Forgets everything (a new sequence).
    void reset() noexcept {
        points_.clear(), next_points_.clear(), objects_.clear(), next_objects_.clear();
        frame_ = 0, staged_ = false;
    }

private:
    struct Entry {
        std::uint64_t id = 0;
        float log_odds = 0.0f;
        std::uint32_t frame = 0;  ///< frame of the last evidence
        bool known = false;       ///< scratch: the object had a belief before this frame
    };
    struct IdOf {
        std::uint64_t id = 0;
        std::uint32_t candidate = 0;
    };

    // (object, value) as one key whose unsigned order is the id's, then the value's (the float's
    // bits made order-preserving: negatives inverted, positives with the sign bit set). Track
    // ids are ints >= 0, so they fit the upper 32 bits.
    [[nodiscard]] static std::uint64_t object_key(int track, float value) noexcept {
        const auto bits = std::bit_cast<std::uint32_t>(value);
        const std::uint32_t ordered = (bits & 0x80000000u) != 0 ? ~bits : bits | 0x80000000u;
        return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(track)) << 32) | ordered;
    }
    [[nodiscard]] static float key_value(std::uint64_t key) noexcept {
        const auto ordered = static_cast<std::uint32_t>(key);
        return std::bit_cast<float>((ordered & 0x80000000u) != 0 ? ordered & 0x7fffffffu : ~ordered);
    }

    [[nodiscard]] float log_odds(float p) const noexcept {
        if (!(p == p)) p = 0.5f;  // NaN: no evidence
        const float f = config_.probability_floor;
        p = std::clamp(p, f, 1.0f - f);
        return std::log(p / (1.0f - p));
    }
    [[nodiscard]] float verdict_evidence(std::uint8_t v) const noexcept { return v ? config_.label_evidence : -config_.label_evidence; }
    [[nodiscard]] float clamp(float x) const noexcept { return std::clamp(x, -config_.cap, config_.cap); }
    [[nodiscard]] float decayed(const Entry& e) const noexcept { return decay_pow_[frame_ - e.frame] * e.log_odds; }

    // An entry last seen at most forget_frames ago.
    [[nodiscard]] bool remembered(const Entry& e) const noexcept { return frame_ - e.frame <= config_.forget_frames; }
    // The entry of `id` in the sorted `table` if it is still remembered, else nullptr.
    [[nodiscard]] const Entry* find(const std::vector<Entry>& table, std::uint64_t id) const noexcept {
        const auto it = std::lower_bound(table.begin(), table.end(), id, [](const Entry& e, std::uint64_t x) { return e.id < x; });
        if (it == table.end() || it->id != id || !remembered(*it)) return nullptr;
        return &*it;
    }

    // out = `fresh` (this frame's, sorted, unique) and the entries of `old` this frame did not
    // update that are still remembered, sorted by id.
    void merge(const std::vector<Entry>& old, const std::vector<Entry>& fresh, std::vector<Entry>& out) const {
        out.clear();
        std::size_t i = 0, j = 0;
        while (i < old.size() || j < fresh.size()) {
            if (j == fresh.size() || (i < old.size() && old[i].id < fresh[j].id)) {
                if (frame_ - old[i].frame < config_.forget_frames) out.push_back(old[i]);
                ++i;
            } else {
                if (i < old.size() && old[i].id == fresh[j].id) ++i;
                out.push_back(fresh[j++]);
            }
        }
    }

    DynamicBeliefConfig config_;
    std::vector<float> decay_pow_;  // decay^dt for dt in [0, forget_frames]
    std::vector<Entry> points_, next_points_, frame_points_;
    std::vector<Entry> objects_, next_objects_, frame_objects_;
    std::vector<float> evidence_, point_belief_;
    std::vector<std::uint64_t> object_keys_, key_scratch_;
    std::vector<IdOf> by_id_, id_scratch_;
    std::uint32_t frame_ = 0;
    bool staged_ = false;  // next_* hold an update not yet committed
};

static_assert(EvidenceStage<DynamicBelief>);

}  // namespace mlpslam
