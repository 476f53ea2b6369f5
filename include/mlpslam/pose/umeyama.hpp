#pragma once
/// @file pose/umeyama.hpp
/// Least-squares similarity between two point sets (Umeyama 1991), rigid or with scale: what
/// trajectories are aligned with before their errors are computed, and what P3P's last step is.

#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <cstddef>
#include <span>

namespace mlpslam {

/// A similarity transform x' = scale * rotation * x + translation (scale 1: rigid).
struct Similarity {
    RigidMotion motion;  ///< rotation and translation
    double scale = 1.0;

    /// Applies the transform to a point.
    [[nodiscard]] Eigen::Vector3d operator*(const Eigen::Vector3d& x) const {
        return scale * (motion.rotation * x) + motion.translation;
    }
    /// Applies the transform to a camera-to-world pose: position transformed, orientation rotated.
    [[nodiscard]] RigidMotion apply(const RigidMotion& pose) const {
        return {motion.rotation * pose.rotation, (*this) * pose.translation};
    }
};

/// Least-squares alignment of `source` onto `target` (Umeyama 1991): the SE(3) (or, with
/// `with_scale`, Sim(3)) transform minimising sum ||target_i - (s R source_i + t)||^2.
/// @throws InvalidArgument for different sizes or fewer than 2 points (3 non-collinear for a
/// unique rotation; with collinear points one minimiser is returned).
[[nodiscard]] inline Similarity umeyama_alignment(std::span<const Eigen::Vector3d> source,
                                                  std::span<const Eigen::Vector3d> target, bool with_scale) {
    if (source.size() != target.size())
        throw InvalidArgument("umeyama_alignment: " + std::to_string(source.size()) + " source and " +
                              std::to_string(target.size()) + " target points");
    if (source.size() < 2) throw InvalidArgument("umeyama_alignment: needs at least 2 points");
    const double n = static_cast<double>(source.size());
    Eigen::Vector3d mu_s = Eigen::Vector3d::Zero(), mu_t = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < source.size(); ++i) {
        mu_s += source[i];
        mu_t += target[i];
    }
    mu_s /= n;
    mu_t /= n;
    Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
    double var_s = 0.0;
    for (std::size_t i = 0; i < source.size(); ++i) {
        const Eigen::Vector3d ds = source[i] - mu_s;
        sigma += (target[i] - mu_t) * ds.transpose();
        var_s += ds.squaredNorm();
    }
    sigma /= n;
    var_s /= n;
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
    if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) s(2, 2) = -1.0;
    Similarity out;
    out.motion.rotation = svd.matrixU() * s * svd.matrixV().transpose();
    out.scale = with_scale && var_s > 0.0 ? (svd.singularValues().asDiagonal() * s).trace() / var_s : 1.0;
    out.motion.translation = mu_t - out.scale * out.motion.rotation * mu_s;
    return out;
}

}  // namespace mlpslam
