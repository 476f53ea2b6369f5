#pragma once
// A deterministic synthetic labelled dataset that mimics the real drive (docs/results.md), for
// developing and testing classifiers before (and besides) the real CSVs:
//  - frames with several boxes; each box is one track (parked car, moving car / cyclist, or a
//    far "tram" whose motion is below a pixel); per box an object depth cluster plus background
//    points at other (mostly larger) depths;
//  - static points: e_Re = |n|^2 with n a 2-D Gaussian whose scale varies per point (median about
//    2.4 px^2), plus a heavy tail of mismatches up to about 1e5 px^2;
//  - dynamic points: the object's own image motion (motion_px) added to that noise, so e_Re grows
//    like motion^2; some movers are slow and thus invisible;
//  - background points in boxes: static, but a third of them carry large e_Re (parallax and
//    depth bleeding at the object's silhouette): what depth clustering can remove;
//  - e_D nearly uninformative (motion along the epipolar lines), e_I pure noise;
//  - ambiguous: a shell of points around moving objects whose label is a coin flip.
// Columns: the paper's eleven plus track, object (class name), ambiguous (0/1), motion_px.

#include <mlpslam/io/labelled_csv.hpp>
#include <mlpslam/random.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mlpslam::testing {

struct SyntheticDatasetConfig {
    std::uint64_t seed = 1;
    std::size_t frames = 40;
    std::size_t tracks = 8;               // boxes per frame (every track is visible in every frame)
    std::size_t object_points = 24;       // mean object points per box
    std::size_t background_points = 18;   // mean background points per box
    double mismatch_fraction = 0.03;      // static points with a gross mismatch
    double parallax_fraction = 0.35;      // background points with a large e_Re
    double ambiguous_fraction = 0.08;     // points of moving objects in the uncertain shell
};

namespace detail {
inline std::string number_text(double v) {
    std::string s;
    mlpslam::detail::append_number(s, static_cast<float>(v));
    return s;
}
}  // namespace detail

/// Builds the dataset; the same config gives the same rows bit for bit.
inline LabelledDataset make_synthetic_dataset(const SyntheticDatasetConfig& config = {}) {
    Rng rng(config.seed);
    struct Track {
        int id;
        std::string cls;
        bool moving;
        double motion_px;   // image motion of the object per frame (0 when parked)
        double depth_m;     // object depth at frame 0
        double speed_m;     // depth change per frame
        double u_centre, v_centre, width, height;
    };
    std::vector<Track> tracks;
    for (std::size_t t = 0; t < config.tracks; ++t) {
        Track tr{};
        tr.id = static_cast<int>(t);
        const std::size_t kind = t % 4;  // 0,1 parked car; 2 moving car / cyclist; 3 tram-like or cyclist
        tr.moving = kind >= 2;
        if (kind < 2) tr.cls = "Car", tr.motion_px = 0.0;
        else if (kind == 2) tr.cls = (t / 4) % 2 == 0 ? "Car" : "Cyclist", tr.motion_px = rng.uniform(3.0, 8.0);
        else tr.cls = (t / 4) % 2 == 0 ? "Tram" : "Cyclist", tr.motion_px = (t / 4) % 2 == 0 ? rng.uniform(0.2, 0.7) : rng.uniform(2.0, 5.0);
        tr.depth_m = tr.cls == "Tram" ? rng.uniform(60.0, 80.0) : rng.uniform(8.0, 35.0);
        tr.speed_m = tr.moving ? rng.uniform(-0.3, 0.3) : 0.0;
        tr.u_centre = rng.uniform(150.0, 1090.0);
        tr.v_centre = rng.uniform(160.0, 230.0);
        tr.width = std::clamp(1800.0 / tr.depth_m * (tr.cls == "Cyclist" ? 0.5 : 1.0), 25.0, 400.0);
        tr.height = std::clamp(1100.0 / tr.depth_m, 20.0, 200.0);
        tracks.push_back(tr);
    }
    LabelledDataset ds;
    ds.source = "synthetic(seed=" + std::to_string(config.seed) + ")";
    ds.extra_columns = {"track", "object", "ambiguous", "motion_px"};
    auto lognormal = [&](double median, double sigma) { return median * std::exp(sigma * rng.normal()); };
    auto count_around = [&](std::size_t mean) {
        const double c = static_cast<double>(mean) * rng.uniform(0.5, 1.5);
        return static_cast<std::size_t>(std::max(1.0, std::round(c)));
    };
    std::vector<std::string> extras(4);
    for (std::size_t f = 0; f < config.frames; ++f) {
        for (const Track& tr : tracks) {
            const double depth = tr.depth_m + tr.speed_m * static_cast<double>(f);
            const double depth_sigma = 0.15 + 0.0004 * depth * depth;  // stereo error grows like z^2
            const double angle = rng.uniform(0.0, 6.283185307179586);  // motion direction in the image
            const std::size_t n_obj = count_around(config.object_points);
            const std::size_t n_bg = count_around(config.background_points);
            for (std::size_t k = 0; k < n_obj + n_bg; ++k) {
                const bool background = k >= n_obj;
                LabelledPoint p;
                p.id1 = static_cast<int>(f);
                p.id2 = static_cast<int>(f) + 1;
                p.u1 = static_cast<float>(tr.u_centre + tr.width * rng.uniform(-0.5, 0.5));
                p.v1 = static_cast<float>(tr.v_centre + tr.height * rng.uniform(-0.5, 0.5));
                p.z1 = static_cast<float>(background ? depth + rng.uniform(3.0, 45.0) : depth + depth_sigma * rng.normal());
                if (p.z1 < 1.0f) p.z1 = 1.0f;
                const bool dynamic = tr.moving && !background;
                bool ambiguous = false;
                std::uint8_t label = dynamic ? kDynamicClass : kStaticClass;
                if (tr.moving && !background && rng.uniform() < config.ambiguous_fraction) {
                    ambiguous = true;
                    label = rng.uniform() < 0.5 ? kDynamicClass : kStaticClass;
                }
                // the image motion the object adds to this point (nearly along the epipolar line)
                const double motion = dynamic ? tr.motion_px * rng.uniform(0.8, 1.2) : 0.0;
                const double noise_scale = 1.32 * std::exp(0.35 * rng.normal());
                const double nx = noise_scale * rng.normal() + motion * std::cos(angle);
                const double ny = noise_scale * rng.normal() + motion * std::sin(angle);
                double e_re = nx * nx + ny * ny;
                double e_d = std::abs(0.6 * rng.normal()) + motion * std::abs(0.12 * rng.normal());
                const double mismatch = rng.uniform();
                if (mismatch < config.mismatch_fraction) {
                    e_re = std::exp(rng.uniform(std::log(30.0), std::log(1e5)));
                    e_d = rng.uniform(0.0, 40.0);
                } else if (background && rng.uniform() < config.parallax_fraction) {
                    e_re = lognormal(60.0, 1.2);
                    e_d = std::abs(1.5 * rng.normal());
                }
                if (ambiguous && label == kStaticClass && rng.uniform() < 0.5) e_re = lognormal(2.4, 0.6);
                p.u2 = static_cast<float>(p.u1 + nx);
                p.v2 = static_cast<float>(p.v1 + ny);
                p.label = label;
                p.e_reprojection_px2 = static_cast<float>(e_re);
                p.e_epipolar_px = static_cast<float>(e_d);
                p.e_intensity = static_cast<float>(lognormal(90.0, 1.3));
                extras[0] = std::to_string(tr.id);
                extras[1] = tr.cls;
                extras[2].assign(1, ambiguous ? '1' : '0');
                extras[3] = detail::number_text(tr.moving && !background ? tr.motion_px : 0.0);
                ds.append(p, extras);
            }
        }
    }
    return ds;
}

}  // namespace mlpslam::testing
