#pragma once
/// @file pose/normal_equations.hpp
/// The optimiser's inner loop: robustified 6x6 normal equations of the stereo and mono
/// reprojection residuals (pose/residuals.hpp) over points stored structure-of-arrays.
/// Points are processed in blocks of kPoseLanes with one accumulator per lane, so the compiler
/// can vectorise the block without reassociating sums (results do not depend on -ffast-math).

#include <mlpslam/camera.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/pose/point_model.hpp>
#include <mlpslam/pose/se3.hpp>
#include <mlpslam/types.hpp>

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace mlpslam::detail {

/// Points per block; arrays are padded to a multiple of it with inactive points.
inline constexpr std::size_t kPoseLanes = 4;

/// The used points of one solve, structure-of-arrays, padded to a multiple of kPoseLanes.
struct PosePoints {
    std::vector<double> x, y, z;         // previous 3-D point (camera t-1), metres
    std::vector<double> u, v, u_right;   // current observation, pixels (u_right 0 for mono)
    std::vector<double> stereo;          // 1 stereo, 0 mono
    std::vector<double> information;     // 1 / sigma^2 of the octave
    std::vector<double> huber_delta;     // sqrt(chi2 threshold) by default
    std::vector<double> chi2_threshold;  // outlier threshold
    std::vector<double> active;          // 1 when the point enters the normal equations
    std::size_t count = 0;               // used points (before padding)

    void resize(std::size_t n) {
        count = n;
        const std::size_t padded = (n + kPoseLanes - 1) / kPoseLanes * kPoseLanes;
        for (auto* a : {&x, &y, &z, &u, &v, &u_right, &stereo, &information, &huber_delta, &chi2_threshold, &active})
            a->resize(padded);
        for (std::size_t i = n; i < padded; ++i) {
            x[i] = y[i] = 0.0;
            z[i] = 1.0;
            u[i] = v[i] = u_right[i] = stereo[i] = information[i] = active[i] = 0.0;
            huber_delta[i] = chi2_threshold[i] = 1.0;
        }
    }
    [[nodiscard]] std::size_t padded() const noexcept { return x.size(); }

    /// Fills point k from correspondence c (usable for pose, point_model.hpp): the previous point
    /// back-projected, the current observation, stereo or mono, the octave's information and the
    /// chi2 threshold of its kind. Leaves huber_delta and active to the caller. Returns stereo.
    bool set(std::size_t k, const StereoCamera& camera, const Correspondence& c, double info, double chi2_stereo,
             double chi2_mono) noexcept {
        const Eigen::Vector3d p = camera.back_project(c.u1, c.v1, c.depth1_m);
        const bool is_stereo = is_stereo_for_pose(c);
        x[k] = p.x();
        y[k] = p.y();
        z[k] = p.z();
        u[k] = c.u2;
        v[k] = c.v2;
        u_right[k] = is_stereo ? c.right_u2 : 0.0;
        stereo[k] = is_stereo ? 1.0 : 0.0;
        information[k] = info;
        chi2_threshold[k] = is_stereo ? chi2_stereo : chi2_mono;
        return is_stereo;
    }
};

/// H = sum w J^T Omega J (6x6), g = sum w J^T Omega r, cost = sum rho(chi2) over active points.
struct PoseNormalEquations {
    Eigen::Matrix<double, 6, 6> h;
    Eigen::Matrix<double, 6, 1> g;
    double cost = 0.0;
};

/// Accumulates the normal equations at `motion`. With `huber`, each point gets the IRLS weight
/// w = min(1, delta / sqrt(chi2)) and the cost rho(chi2) = chi2 or 2 delta sqrt(chi2) - delta^2
/// (g2o's RobustKernelHuber); without, w = 1 and rho = chi2. Points whose moved depth is at most
/// `min_depth_m` contribute nothing.
template <bool kHuber>
[[nodiscard]] inline PoseNormalEquations accumulate_pose_normal_equations(const PosePoints& p, const StereoCamera& camera,
                                                                        const RigidMotion& motion,
                                                                        double min_depth_m) noexcept {
    // One Eigen array of kPoseLanes doubles per quantity: Eigen maps it to SSE2 / AVX packets.
    using Lane = Eigen::Array<double, static_cast<int>(kPoseLanes), 1>;
    using LaneMap = Eigen::Map<const Lane, Eigen::Unaligned>;
    constexpr int kTerms = 27;  // 20 non-zero entries of H's upper triangle, 6 of g, the cost
    Lane acc[kTerms];
    for (auto& a : acc) a.setZero();
    const Eigen::Matrix3d& r = motion.rotation;
    const double t0 = motion.translation.x(), t1 = motion.translation.y(), t2 = motion.translation.z();
    const double fx = camera.fx, fy = camera.fy, cx = camera.cx, cy = camera.cy, bf = camera.bf();
    const Lane zero = Lane::Zero(), one = Lane::Ones();
    const std::size_t n = p.padded();
    for (std::size_t i = 0; i < n; i += kPoseLanes) {
        const LaneMap px(p.x.data() + i), py(p.y.data() + i), pz(p.z.data() + i);
        const Lane X = r(0, 0) * px + r(0, 1) * py + r(0, 2) * pz + t0;
        const Lane Y = r(1, 0) * px + r(1, 1) * py + r(1, 2) * pz + t1;
        const Lane Z = r(2, 0) * px + r(2, 1) * py + r(2, 2) * pz + t2;
        const auto front = Z > min_depth_m;
        const Lane iz = front.select(Z, one).inverse();
        const Lane xn = X * iz, yn = Y * iz;
        const Lane st = LaneMap(p.stereo.data() + i);
        const Lane info = LaneMap(p.information.data() + i);
        const Lane u = fx * xn + cx;
        const Lane eu = u - LaneMap(p.u.data() + i);
        const Lane ev = fy * yn + cy - LaneMap(p.v.data() + i);
        const Lane er = (u - bf * iz - LaneMap(p.u_right.data() + i)) * st;
        const Lane chi2 = info * (eu * eu + ev * ev + er * er);
        const Lane act = front.select(LaneMap(p.active.data() + i), zero);
        Lane wi;
        if constexpr (kHuber) {
            const Lane d = LaneMap(p.huber_delta.data() + i);
            const Lane s = chi2.sqrt();
            const auto inner = chi2 <= d * d;
            wi = inner.select(one, d / (s > 0.0).select(s, one)) * info * act;
            acc[26] += act * inner.select(chi2, 2.0 * d * s - d * d);
        } else {
            wi = info * act;
            acc[26] += act * chi2;
        }
        // Rows of J (pose/residuals.hpp); entries known to be 0 are left out.
        const Lane a0 = fx * iz, a2 = -a0 * xn, a3 = -fx * xn * yn, a4 = fx * (1.0 + xn * xn), a5 = -fx * yn;
        const Lane b1 = fy * iz, b2 = -b1 * yn, b3 = -fy * (1.0 + yn * yn), b4 = fy * xn * yn, b5 = fy * xn;
        const Lane c = bf * iz * iz;
        const Lane s0 = st * a0, s2 = st * (a2 + c), s3 = st * (a3 + c * Y), s4 = st * (a4 - c * X), s5 = st * a5;
        const Lane wa0 = wi * a0, wa2 = wi * a2, wa3 = wi * a3, wa4 = wi * a4, wa5 = wi * a5;
        const Lane wb1 = wi * b1, wb2 = wi * b2, wb3 = wi * b3, wb4 = wi * b4, wb5 = wi * b5;
        const Lane ws0 = wi * s0, ws2 = wi * s2, ws3 = wi * s3, ws4 = wi * s4, ws5 = wi * s5;
        acc[0] += wa0 * a0 + ws0 * s0;               // (0,0)
        acc[1] += wa0 * a2 + ws0 * s2;               // (0,2)
        acc[2] += wa0 * a3 + ws0 * s3;               // (0,3)
        acc[3] += wa0 * a4 + ws0 * s4;               // (0,4)
        acc[4] += wa0 * a5 + ws0 * s5;               // (0,5)
        acc[5] += wb1 * b1;                          // (1,1)
        acc[6] += wb1 * b2;                          // (1,2)
        acc[7] += wb1 * b3;                          // (1,3)
        acc[8] += wb1 * b4;                          // (1,4)
        acc[9] += wb1 * b5;                          // (1,5)
        acc[10] += wa2 * a2 + wb2 * b2 + ws2 * s2;   // (2,2)
        acc[11] += wa2 * a3 + wb2 * b3 + ws2 * s3;   // (2,3)
        acc[12] += wa2 * a4 + wb2 * b4 + ws2 * s4;   // (2,4)
        acc[13] += wa2 * a5 + wb2 * b5 + ws2 * s5;   // (2,5)
        acc[14] += wa3 * a3 + wb3 * b3 + ws3 * s3;   // (3,3)
        acc[15] += wa3 * a4 + wb3 * b4 + ws3 * s4;   // (3,4)
        acc[16] += wa3 * a5 + wb3 * b5 + ws3 * s5;   // (3,5)
        acc[17] += wa4 * a4 + wb4 * b4 + ws4 * s4;   // (4,4)
        acc[18] += wa4 * a5 + wb4 * b5 + ws4 * s5;   // (4,5)
        acc[19] += wa5 * a5 + wb5 * b5 + ws5 * s5;   // (5,5)
        acc[20] += wa0 * eu + ws0 * er;              // g0
        acc[21] += wb1 * ev;                         // g1
        acc[22] += wa2 * eu + wb2 * ev + ws2 * er;   // g2
        acc[23] += wa3 * eu + wb3 * ev + ws3 * er;   // g3
        acc[24] += wa4 * eu + wb4 * ev + ws4 * er;   // g4
        acc[25] += wa5 * eu + wb5 * ev + ws5 * er;   // g5
    }
    double sum[kTerms];
    for (int k = 0; k < kTerms; ++k) sum[k] = acc[k].sum();
    PoseNormalEquations out;
    auto& h = out.h;
    constexpr int kUpper[20][2] = {{0, 0}, {0, 2}, {0, 3}, {0, 4}, {0, 5}, {1, 1}, {1, 2}, {1, 3}, {1, 4}, {1, 5},
                                   {2, 2}, {2, 3}, {2, 4}, {2, 5}, {3, 3}, {3, 4}, {3, 5}, {4, 4}, {4, 5}, {5, 5}};
    h.setZero();
    for (int k = 0; k < 20; ++k) {
        h(kUpper[k][0], kUpper[k][1]) = sum[k];
        h(kUpper[k][1], kUpper[k][0]) = sum[k];
    }
    for (int k = 0; k < 6; ++k) out.g(k) = sum[20 + k];
    out.cost = sum[26];
    return out;
}

/// chi2 = r^T Omega r of every used point at `motion` (+inf behind the camera).
inline void pose_point_chi2(const PosePoints& p, const StereoCamera& camera, const RigidMotion& motion,
                            double min_depth_m, double* chi2) noexcept {
    const double bf = camera.bf();
    for (std::size_t i = 0; i < p.count; ++i) {
        const Eigen::Vector3d y = motion * Eigen::Vector3d(p.x[i], p.y[i], p.z[i]);
        if (!(y.z() > min_depth_m)) {
            chi2[i] = std::numeric_limits<double>::infinity();
            continue;
        }
        const double iz = 1.0 / y.z();
        const double u = camera.fx * y.x() * iz + camera.cx;
        const double eu = u - p.u[i];
        const double ev = camera.fy * y.y() * iz + camera.cy - p.v[i];
        const double er = (u - bf * iz - p.u_right[i]) * p.stereo[i];
        const double e = p.information[i] * (eu * eu + ev * ev + er * er);
        chi2[i] = std::isfinite(e) ? e : std::numeric_limits<double>::infinity();
    }
}

}  // namespace mlpslam::detail
