#pragma once
/// @file pose/p3p.hpp
/// Perspective-three-point: the camera motions T with lambda_i y_i = T x_i for three 3-D points
/// x_i and three bearings y_i, by Lambda Twist (Persson and Nordberg, ECCV 2018).
///
/// Outline (written from the paper's description): the depths lambda satisfy three quadrics
/// Lambda^T M_ij Lambda = a_ij = |x_i - x_j|^2. Two homogeneous combinations D1 = a23 M12 - a12 M23
/// and D2 = a23 M13 - a13 M23 vanish on the solution; a real root gamma of det(D1 + gamma D2) = 0
/// (a cubic) makes D0 = D1 + gamma D2 rank 2 and indefinite, so Lambda^T D0 Lambda = 0 splits
/// into two planes. On each plane the quadric Lambda^T D1 Lambda = 0 leaves at most two
/// directions, the scale follows from the a_ij, and Gauss-Newton polishes the depths. The motion
/// is then the rigid alignment (Umeyama, pose/umeyama.hpp) of the x_i onto lambda_i y_i.

#include <mlpslam/geometry.hpp>
#include <mlpslam/pose/umeyama.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <array>
#include <cmath>
#include <span>

namespace mlpslam {

namespace detail {

// Adjugate (transposed cofactor matrix) of a 3x3 matrix.
inline Eigen::Matrix3d adjugate3(const Eigen::Matrix3d& m) noexcept {
    Eigen::Matrix3d a;
    a(0, 0) = m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1);
    a(0, 1) = m(0, 2) * m(2, 1) - m(0, 1) * m(2, 2);
    a(0, 2) = m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1);
    a(1, 0) = m(1, 2) * m(2, 0) - m(1, 0) * m(2, 2);
    a(1, 1) = m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0);
    a(1, 2) = m(0, 2) * m(1, 0) - m(0, 0) * m(1, 2);
    a(2, 0) = m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0);
    a(2, 1) = m(0, 1) * m(2, 0) - m(0, 0) * m(2, 1);
    a(2, 2) = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
    return a;
}

// Real roots of c3 x^3 + c2 x^2 + c1 x + c0 (a quadratic or linear when the leading terms
// vanish), each polished by two Newton steps. Returns the number of roots written.
inline int real_cubic_roots(double c3, double c2, double c1, double c0, std::array<double, 3>& roots) noexcept {
    const double scale = std::max({std::abs(c3), std::abs(c2), std::abs(c1), std::abs(c0)});
    if (!(scale > 0.0) || !std::isfinite(scale)) return 0;
    int n = 0;
    if (std::abs(c3) < 1e-14 * scale) {
        if (std::abs(c2) < 1e-14 * scale) {
            if (std::abs(c1) < 1e-14 * scale) return 0;
            roots[0] = -c0 / c1;
            return 1;
        }
        const double disc = c1 * c1 - 4.0 * c2 * c0;
        if (disc < 0.0) return 0;
        const double q = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
        roots[n++] = q / c2;
        if (q != 0.0) roots[n++] = c0 / q;
        return n;
    }
    const double a = c2 / c3, b = c1 / c3, c = c0 / c3;
    const double q = (a * a - 3.0 * b) / 9.0;
    const double r = (2.0 * a * a * a - 9.0 * a * b + 27.0 * c) / 54.0;
    if (r * r < q * q * q) {
        const double theta = std::acos(std::clamp(r / std::sqrt(q * q * q), -1.0, 1.0));
        const double m = -2.0 * std::sqrt(q);
        constexpr double kTwoPi = 6.283185307179586476925286766559;
        roots[0] = m * std::cos(theta / 3.0) - a / 3.0;
        roots[1] = m * std::cos((theta + kTwoPi) / 3.0) - a / 3.0;
        roots[2] = m * std::cos((theta - kTwoPi) / 3.0) - a / 3.0;
        n = 3;
    } else {
        const double big = -std::copysign(std::cbrt(std::abs(r) + std::sqrt(r * r - q * q * q)), r);
        const double small = big != 0.0 ? q / big : 0.0;
        roots[0] = big + small - a / 3.0;
        n = 1;
    }
    for (int i = 0; i < n; ++i) {
        for (int k = 0; k < 2; ++k) {
            const double x = roots[i];
            const double f = ((x + a) * x + b) * x + c;
            const double df = (3.0 * x + 2.0 * a) * x + b;
            if (df != 0.0) roots[i] = x - f / df;
        }
    }
    return n;
}

}  // namespace detail

/// All P3P solutions (at most 4) with lambda_i * normalise(bearings[i]) = R points[i] + t and
/// every lambda_i > 0. `points` are in the source frame (camera t-1), `bearings` any non-zero
/// multiples of the rays in the target camera (K^-1 [u, v, 1]^T). Returns how many motions were
/// written; 0 for degenerate input (coincident or collinear points, parallel rays, no real
/// solution).
/// @note Persson and Nordberg, "Lambda Twist: An Accurate Fast Robust Perspective Three Point
/// (P3P) Solver", ECCV 2018 (the cubic, Eq. 14-17; the plane split; Gauss-Newton on lambda).
[[nodiscard]] inline int solve_p3p_lambda_twist(const std::array<Eigen::Vector3d, 3>& points,
                                                const std::array<Eigen::Vector3d, 3>& bearings,
                                                std::array<RigidMotion, 4>& solutions) noexcept {
    std::array<Eigen::Vector3d, 3> y;
    for (int i = 0; i < 3; ++i) {
        const double norm = bearings[i].norm();
        if (!(norm > 0.0) || !std::isfinite(norm) || !points[i].allFinite()) return 0;
        y[i] = bearings[i] / norm;
    }
    const double c12 = y[0].dot(y[1]), c13 = y[0].dot(y[2]), c23 = y[1].dot(y[2]);
    if (std::max({c12, c13, c23}) > 1.0 - 1e-12) return 0;  // parallel rays
    const Eigen::Vector3d d12 = points[0] - points[1], d13 = points[0] - points[2];
    const double a12 = d12.squaredNorm(), a13 = d13.squaredNorm(), a23 = (points[1] - points[2]).squaredNorm();
    if (!(d12.cross(d13).squaredNorm() > 1e-12 * a12 * a13)) return 0;  // coincident or collinear

    Eigen::Matrix3d m12, m13, m23;
    m12 << 1, -c12, 0, -c12, 1, 0, 0, 0, 0;
    m13 << 1, 0, -c13, 0, 0, 0, -c13, 0, 1;
    m23 << 0, 0, 0, 0, 1, -c23, 0, -c23, 1;
    const Eigen::Matrix3d d1 = a23 * m12 - a12 * m23;
    const Eigen::Matrix3d d2 = a23 * m13 - a13 * m23;
    // det(D1 + g D2) = det D1 + g tr(adj(D1) D2) + g^2 tr(adj(D2) D1) + g^3 det D2.
    std::array<double, 3> gammas{};
    const int root_count = detail::real_cubic_roots(d2.determinant(), (detail::adjugate3(d2) * d1).trace(),
                                                    (detail::adjugate3(d1) * d2).trace(), d1.determinant(), gammas);
    const Eigen::Matrix3d m_sum = m12 + m13 + m23;
    const double a_sum = a12 + a13 + a23;
    int count = 0;
    for (int root = 0; root < root_count && count == 0; ++root) {
        const double gamma = gammas[root];
        const Eigen::Matrix3d d0 = d1 + gamma * d2;
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(d0);
        if (eig.info() != Eigen::Success) continue;
        const Eigen::Vector3d sigma = eig.eigenvalues();
        int null = 0;
        for (int i = 1; i < 3; ++i)
            if (std::abs(sigma(i)) < std::abs(sigma(null))) null = i;
        const int p = (null + 1) % 3, q = (null + 2) % 3;
        if (!(sigma(p) * sigma(q) < 0.0)) continue;  // not indefinite: try another root
        const Eigen::Vector3d e0 = eig.eigenvectors().col(null);
        const Eigen::Vector3d ep = eig.eigenvectors().col(p), eq = eig.eigenvectors().col(q);
        const double k = std::sqrt(-sigma(q) / sigma(p));
        // On the plane the quadric with the larger restriction is the better conditioned one.
        const Eigen::Matrix3d& d = std::abs(gamma) < 1.0 ? d2 : d1;
        for (const double sign : {1.0, -1.0}) {
            const Eigen::Vector3d m = sign * k * ep + eq;
            const double qa = e0.dot(d * e0), qb = e0.dot(d * m), qc = m.dot(d * m);
            double disc = qb * qb - qa * qc;
            if (disc < 0.0) {
                if (disc < -1e-12 * (qb * qb + std::abs(qa * qc))) continue;
                disc = 0.0;
            }
            const double root_disc = std::sqrt(disc);
            const double h = -(qb + std::copysign(root_disc, qb));  // stable quadratic roots
            std::array<Eigen::Vector3d, 2> directions;
            int direction_count = 0;
            if (std::abs(qa) >= std::abs(qc)) {
                if (qa == 0.0) continue;
                directions[direction_count++] = (h / qa) * e0 + m;
                if (h != 0.0) directions[direction_count++] = (qc / h) * e0 + m;
            } else {
                directions[direction_count++] = e0 + (h / qc) * m;
                if (h != 0.0) directions[direction_count++] = e0 + (qa / h) * m;
            }
            for (int di = 0; di < direction_count && count < 4; ++di) {
                const Eigen::Vector3d& dir = directions[di];
                const double den = dir.dot(m_sum * dir);
                if (!(den > 0.0)) continue;
                Eigen::Vector3d lambda = std::sqrt(a_sum / den) * dir;
                if (lambda.sum() < 0.0) lambda = -lambda;
                if (!(lambda.minCoeff() > 0.0)) continue;
                // Gauss-Newton on the three distance equations.
                Eigen::Vector3d f;
                for (int it = 0; it < 6; ++it) {
                    const double l1 = lambda(0), l2 = lambda(1), l3 = lambda(2);
                    f << l1 * l1 + l2 * l2 - 2.0 * c12 * l1 * l2 - a12, l1 * l1 + l3 * l3 - 2.0 * c13 * l1 * l3 - a13,
                        l2 * l2 + l3 * l3 - 2.0 * c23 * l2 * l3 - a23;
                    Eigen::Matrix3d j;
                    j << 2.0 * (l1 - c12 * l2), 2.0 * (l2 - c12 * l1), 0.0, 2.0 * (l1 - c13 * l3), 0.0,
                        2.0 * (l3 - c13 * l1), 0.0, 2.0 * (l2 - c23 * l3), 2.0 * (l3 - c23 * l2);
                    const Eigen::FullPivLU<Eigen::Matrix3d> lu(j);
                    if (!lu.isInvertible()) break;
                    const Eigen::Vector3d step = lu.solve(f);
                    lambda -= step;
                    if (step.norm() < 1e-14 * lambda.norm()) break;
                }
                const double l1 = lambda(0), l2 = lambda(1), l3 = lambda(2);
                f << l1 * l1 + l2 * l2 - 2.0 * c12 * l1 * l2 - a12, l1 * l1 + l3 * l3 - 2.0 * c13 * l1 * l3 - a13,
                    l2 * l2 + l3 * l3 - 2.0 * c23 * l2 * l3 - a23;
                if (!(lambda.minCoeff() > 0.0) || !(f.cwiseAbs().maxCoeff() <= 1e-6 * a_sum)) continue;
                bool duplicate = false;
                std::array<Eigen::Vector3d, 3> target;
                for (int i = 0; i < 3; ++i) target[i] = lambda(i) * y[i];
                for (int s = 0; s < count && !duplicate; ++s) {
                    double gap = 0.0;
                    for (int i = 0; i < 3; ++i) gap += (solutions[s] * points[i] - target[i]).squaredNorm();
                    duplicate = gap < 1e-12 * a_sum;
                }
                if (duplicate) continue;
                const Similarity aligned = umeyama_alignment(std::span<const Eigen::Vector3d>(points),
                                                             std::span<const Eigen::Vector3d>(target), false);
                if (!aligned.motion.rotation.allFinite() || !aligned.motion.translation.allFinite()) continue;
                solutions[count++] = aligned.motion;
            }
        }
    }
    return count;
}

}  // namespace mlpslam
