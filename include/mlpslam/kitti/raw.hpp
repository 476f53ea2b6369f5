#pragma once
/// @file kitti/raw.hpp
/// KITTI raw layout: DATE/calib_{cam_to_cam,velo_to_cam,imu_to_velo}.txt and
/// DATE/DRIVE/{image_00,image_01}/data/*.png, timestamps, oxts/data/*.txt, turned into the
/// rectified stereo camera and ground-truth poses of the rectified left camera. Eigen only: the images are read by opencv::read_stereo_pair from image_files().

#include <mlpslam/camera.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/kitti/odometry.hpp>
#include <mlpslam/kitti/text.hpp>
#include <mlpslam/limits.hpp>
#include <mlpslam/pose/interpolation.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <istream>
#include <numbers>
#include <string>
#include <vector>

namespace mlpslam::kitti {

/// The three calibration files of a raw recording date.
struct RawCalibration {
    Eigen::Matrix<double, 3, 4> p_rect_00;  ///< rectified left projection
    Eigen::Matrix<double, 3, 4> p_rect_01;  ///< rectified right projection
    Eigen::Matrix3d r_rect_00;              ///< rectifying rotation of camera 0: X_rect = R_rect_00 X_cam0
    RigidMotion cam0_from_velo;             ///< calib_velo_to_cam.txt (R, T): Velodyne -> unrectified camera 0
    RigidMotion velo_from_imu;              ///< calib_imu_to_velo.txt (R, T): IMU/GPS -> Velodyne
    StereoCamera camera;                    ///< from P_rect_00 / P_rect_01, size from S_rect_00

    /// Velodyne -> rectified camera 0: R_rect_00 * T_cam0_velo.
    [[nodiscard]] RigidMotion rect_from_velo() const { return RigidMotion{r_rect_00, Eigen::Vector3d::Zero()} * cam0_from_velo; }
    /// IMU -> rectified camera 0.
    [[nodiscard]] RigidMotion rect_from_imu() const { return rect_from_velo() * velo_from_imu; }
};

/// Builds the calibration from the three parsed files (calib_cam_to_cam, calib_velo_to_cam,
/// calib_imu_to_velo).
/// @throws DataError naming the file and line of a missing or malformed entry, an S_rect_00
/// outside the image limits, a matrix that is not a rotation, a translation beyond
/// limits::kMaxCoordinateM, or an implausible camera (StereoCamera::from_projection_matrices).
[[nodiscard]] inline RawCalibration raw_calibration_from(const KeyValueFile& cam, const KeyValueFile& velo_to_cam,
                                                         const KeyValueFile& imu_to_velo) {
    RawCalibration c;
    c.p_rect_00 = cam.matrix<3, 4>("P_rect_00");
    c.p_rect_01 = cam.matrix<3, 4>("P_rect_01");
    c.r_rect_00 = cam.matrix<3, 3>("R_rect_00");
    const auto& size = cam.values("S_rect_00", 2);
    if (!(size[0] >= limits::kMinImageSidePx && size[1] >= limits::kMinImageSidePx && size[0] <= limits::kMaxImageSidePx &&
          size[1] <= limits::kMaxImageSidePx && size[0] == std::floor(size[0]) && size[1] == std::floor(size[1])))
        throw DataError(cam.path, cam.entries.at("S_rect_00").line,
                        "S_rect_00 " + mlpslam::detail::number_text(size[0]) + " x " + mlpslam::detail::number_text(size[1]) +
                            " is not an image size of " + std::to_string(limits::kMinImageSidePx) + " to " +
                            std::to_string(limits::kMaxImageSidePx) + " px a side");
    if (!RigidMotion{c.r_rect_00, Eigen::Vector3d::Zero()}.is_valid(1e-4))
        throw DataError(cam.path, cam.entries.at("R_rect_00").line, "R_rect_00 is not a rotation");
    try {
        c.camera = StereoCamera::from_projection_matrices(c.p_rect_00, c.p_rect_01, static_cast<int>(size[0]),
                                                          static_cast<int>(size[1]));
    } catch (const InvalidArgument& e) {
        throw DataError(cam.path, cam.entries.at("P_rect_01").line, e.what());
    }
    auto rigid = [](const KeyValueFile& f) {
        RigidMotion m{f.matrix<3, 3>("R"), f.matrix<3, 1>("T")};
        if (!m.is_valid(1e-4)) throw DataError(f.path, f.entries.at("R").line, "R is not a rotation");
        if (!(m.translation.cwiseAbs().maxCoeff() <= limits::kMaxCoordinateM))
            throw DataError(f.path, f.entries.at("T").line,
                            "T is beyond limits::kMaxCoordinateM = " + mlpslam::detail::number_text(limits::kMaxCoordinateM) + " m");
        return m;
    };
    c.cam0_from_velo = rigid(velo_to_cam);
    c.velo_from_imu = rigid(imu_to_velo);
    return c;
}

/// Reads the three calibration files in `date_dir` (see raw_calibration_from).
/// @throws DataError naming the missing or malformed file and line.
[[nodiscard]] inline RawCalibration read_raw_calibration(const std::filesystem::path& date_dir) {
    const KeyValueFile cam = read_key_value_file(date_dir / "calib_cam_to_cam.txt");
    const KeyValueFile velo = read_key_value_file(date_dir / "calib_velo_to_cam.txt");
    const KeyValueFile imu = read_key_value_file(date_dir / "calib_imu_to_velo.txt");
    return raw_calibration_from(cam, velo, imu);
}

/// One OXTS packet (oxts/dataformat.txt): the 30 values, with the six the poses use named.
struct OxtsPacket {
    std::array<double, 30> values{};  ///< lat, lon, alt, roll, pitch, yaw, vn, ve, vf, ... in file order
    [[nodiscard]] double lat_deg() const noexcept { return values[0]; }
    [[nodiscard]] double lon_deg() const noexcept { return values[1]; }
    [[nodiscard]] double alt_m() const noexcept { return values[2]; }
    [[nodiscard]] double roll_rad() const noexcept { return values[3]; }
    [[nodiscard]] double pitch_rad() const noexcept { return values[4]; }
    [[nodiscard]] double yaw_rad() const noexcept { return values[5]; }
    [[nodiscard]] double forward_speed_mps() const noexcept { return values[8]; }
};

/// Parses one OXTS packet (one line of 30 numbers); `name` is used in messages.
/// @throws DataError naming `name` and the line when it does not hold one line of 30 numbers, or
/// latitude, longitude, altitude or an angle lies outside its range (|lat| < 90 deg, |lon| <= 180
/// deg, altitude and |roll|, |pitch|, |yaw| within limits.hpp).
[[nodiscard]] inline OxtsPacket parse_oxts_packet(std::istream& in, const std::string& name) {
    std::vector<std::size_t> lines;
    const auto rows = parse_number_rows(in, name, 30, &lines);
    if (rows.size() != 1)
        throw DataError(name, rows.size() > 1 ? lines[1] : 0,
                        "expected one line of 30 numbers, got " + std::to_string(rows.size()) + " lines");
    OxtsPacket p;
    std::copy(rows[0].begin(), rows[0].end(), p.values.begin());
    using mlpslam::detail::number_text;
    if (!(std::abs(p.lat_deg()) < 90.0) || !(std::abs(p.lon_deg()) <= 180.0))  // the Mercator y diverges at the poles
        throw DataError(name, lines[0], "latitude " + number_text(p.lat_deg()) + " or longitude " +
                                            number_text(p.lon_deg()) + " deg out of range");
    if (!(p.alt_m() >= limits::kMinAltitudeM && p.alt_m() <= limits::kMaxAltitudeM))
        throw DataError(name, lines[0], 3, "altitude " + number_text(p.alt_m()) + " m outside " +
                                               number_text(limits::kMinAltitudeM) + " to " +
                                               number_text(limits::kMaxAltitudeM) + " m (limits.hpp)");
    for (std::size_t k = 3; k < 6; ++k)
        if (!(std::abs(p.values[k]) <= limits::kMaxOxtsAngleRad))
            throw DataError(name, lines[0], k + 1, std::string(k == 3 ? "roll" : k == 4 ? "pitch" : "yaw") + " " +
                                                      number_text(p.values[k]) + " rad is beyond 2 pi");
    return p;
}

/// Reads one oxts/data/NNNNNNNNNN.txt file (see parse_oxts_packet).
[[nodiscard]] inline OxtsPacket read_oxts_packet(const std::filesystem::path& path) {
    std::ifstream in = open_text_file(path, "OXTS packet");
    return parse_oxts_packet(in, path.string());
}

/// Earth radius of KITTI's OXTS conversion (metres).
inline constexpr double kEarthRadiusM = 6378137.0;

/// T_{world<-imu} of a packet: Mercator position with the scale of the first latitude
/// (`mercator_scale` = cos(lat_0)), altitude as z, R = Rz(yaw) Ry(pitch) Rx(roll).
/// @note The KITTI raw devkit's convertOxtsToPose.
[[nodiscard]] inline RigidMotion oxts_to_world_from_imu(const OxtsPacket& p, double mercator_scale) {
    constexpr double pi = std::numbers::pi;
    const double tx = mercator_scale * p.lon_deg() * pi * kEarthRadiusM / 180.0;
    const double ty = mercator_scale * kEarthRadiusM * std::log(std::tan((90.0 + p.lat_deg()) * pi / 360.0));
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(p.yaw_rad(), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(p.pitch_rad(), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(p.roll_rad(), Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    return {r, Eigen::Vector3d(tx, ty, p.alt_m())};
}

/// One drive of the raw layout with its ground truth.
struct RawDrive {
    std::filesystem::path date_dir;   ///< DATE
    std::filesystem::path drive_dir;  ///< DATE/DRIVE
    std::string drive;                ///< folder name of the drive ("2011_09_26_drive_0001_sync")
    RawCalibration calibration;
    std::vector<std::filesystem::path> left_images;   ///< image_00/data/*.png, sorted
    std::vector<std::filesystem::path> right_images;  ///< image_01/data/*.png, sorted
    std::vector<double> times_s;         ///< image_00/timestamps.txt, seconds since the first frame
    std::vector<OxtsPacket> oxts;        ///< one per frame
    /// oxts/timestamps.txt on the camera's clock: seconds since the first image.
    std::vector<double> oxts_times_s;
    /// T_{world<-rectified cam0} per frame from the frame's OXTS packet, world = the rectified
    /// left camera of frame 0 (poses[0] is the identity). The packet's time differs from the
    /// image's by up to 5 ms in the synced drives.
    std::vector<RigidMotion> poses;
    /// The same trajectory resampled at the image times (resample_poses; world as `poses`, so
    /// the first is within millimetres of, not exactly, the identity). Evaluations against it
    /// are free of the packet-timing error (about 3 cm RMS at city speeds).
    std::vector<RigidMotion> poses_at_image_times;

    /// Number of stereo frames.
    [[nodiscard]] std::size_t size() const noexcept { return left_images.size(); }
    /// The rectified stereo camera.
    [[nodiscard]] const StereoCamera& camera() const noexcept { return calibration.camera; }
    /// The files of stereo pair `frame` and the size they must have (the calibration's
    /// S_rect_00); opencv::read_stereo_pair reads them.
    /// @throws InvalidArgument for a frame out of range.
    [[nodiscard]] StereoImageFiles image_files(std::size_t frame) const {
        if (frame >= size()) throw InvalidArgument("RawDrive::image_files: frame " + std::to_string(frame) + " out of range");
        return {left_images[frame], right_images[frame], calibration.camera.width_px, calibration.camera.height_px};
    }
    /// Ground-truth T_{to<-from} between the rectified left cameras of two frames.
    [[nodiscard]] RigidMotion relative_motion(std::size_t from, std::size_t to) const {
        if (from >= poses.size() || to >= poses.size()) throw InvalidArgument("RawDrive::relative_motion: frame out of range");
        return poses[to].inverse() * poses[from];
    }
    /// Length of the ground-truth camera path, metres.
    [[nodiscard]] double path_length_m() const {
        double s = 0;
        for (std::size_t i = 1; i < poses.size(); ++i) s += (poses[i].translation - poses[i - 1].translation).norm();
        return s;
    }
};

namespace detail {
inline std::vector<std::filesystem::path> sorted_files(const std::filesystem::path& dir, std::string_view ext) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) throw DataError(dir.string(), 0, "missing folder");
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.is_regular_file() && e.path().extension() == ext) {
            if (files.size() >= limits::kMaxFrames)
                throw DataError(dir.string(), 0, "holds more than " + std::to_string(limits::kMaxFrames) + " " +
                                                     std::string(ext) + " files (limits::kMaxFrames)");
            files.push_back(e.path());
        }
    std::sort(files.begin(), files.end());
    if (files.empty()) throw DataError(dir.string(), 0, "holds no " + std::string(ext) + " files");
    return files;
}
}  // namespace detail

/// Finds the drive folder: `drive` as given, or DATE_drive_DRIVE_sync for a bare number ("0001").
[[nodiscard]] inline std::filesystem::path raw_drive_dir(const std::filesystem::path& date_dir, const std::string& drive) {
    std::error_code ec;
    const auto direct = date_dir / drive;
    if (std::filesystem::is_directory(direct, ec)) return direct;
    const auto date = date_dir.filename().empty() ? date_dir.parent_path().filename() : date_dir.filename();
    const auto expanded = date_dir / (date.string() + "_drive_" + drive + "_sync");
    if (std::filesystem::is_directory(expanded, ec)) return expanded;
    throw DataError(direct.string(), 0, "missing raw drive folder (also tried " + expanded.string() + ")");
}

/// Loads raw drive `drive` of the date folder `date_dir`: calibration, image lists, timestamps,
/// OXTS packets and the ground-truth poses of the rectified left camera,
/// P_i = T_w_imu(i) * T_velo_imu^-1 * T_cam0_velo^-1 * R_rect_00^-1, made relative to frame 0.
/// @throws DataError naming the missing or malformed file (and line), or a count mismatch.
[[nodiscard]] inline RawDrive load_raw_drive(const std::filesystem::path& date_dir, const std::string& drive) {
    RawDrive d;
    d.date_dir = date_dir;
    d.drive_dir = raw_drive_dir(date_dir, drive);
    d.drive = d.drive_dir.filename().string();
    d.calibration = read_raw_calibration(date_dir);
    d.left_images = detail::sorted_files(d.drive_dir / "image_00" / "data", ".png");
    d.right_images = detail::sorted_files(d.drive_dir / "image_01" / "data", ".png");
    if (d.right_images.size() != d.left_images.size())
        throw DataError((d.drive_dir / "image_01" / "data").string(), 0,
                        "has " + std::to_string(d.right_images.size()) + " images, image_00/data has " +
                            std::to_string(d.left_images.size()));
    for (std::size_t i = 0; i < d.size(); ++i)
        if (d.left_images[i].filename() != d.right_images[i].filename())
            throw DataError(d.right_images[i].string(), 0, "does not pair with " + d.left_images[i].string());
    const auto ts_path = d.drive_dir / "image_00" / "timestamps.txt";
    RawTime first_image{};
    d.times_s = read_raw_timestamps(ts_path, &first_image);
    if (d.times_s.size() != d.size())
        throw DataError(ts_path.string(), 0, "has " + std::to_string(d.times_s.size()) + " timestamps for " +
                                                 std::to_string(d.size()) + " images");
    const auto oxts_files = detail::sorted_files(d.drive_dir / "oxts" / "data", ".txt");
    if (oxts_files.size() != d.size())
        throw DataError((d.drive_dir / "oxts" / "data").string(), 0,
                        "has " + std::to_string(oxts_files.size()) + " packets for " + std::to_string(d.size()) + " images");
    for (const auto& f : oxts_files) d.oxts.push_back(read_oxts_packet(f));
    const double scale = std::cos(d.oxts.front().lat_deg() * std::numbers::pi / 180.0);
    const RigidMotion imu_from_rect = d.calibration.rect_from_imu().inverse();
    std::vector<RigidMotion> absolute;
    absolute.reserve(d.size());
    for (const auto& p : d.oxts) absolute.push_back(oxts_to_world_from_imu(p, scale) * imu_from_rect);
    const RigidMotion first_inv = absolute.front().inverse();
    for (const auto& a : absolute) d.poses.push_back(first_inv * a);
    const auto oxts_ts_path = d.drive_dir / "oxts" / "timestamps.txt";
    if (std::filesystem::exists(oxts_ts_path) && d.size() >= 2) {
        RawTime first_packet{};
        d.oxts_times_s = read_raw_timestamps(oxts_ts_path, &first_packet);
        if (d.oxts_times_s.size() != d.size())
            throw DataError(oxts_ts_path.string(), 0, "has " + std::to_string(d.oxts_times_s.size()) +
                                                          " timestamps for " + std::to_string(d.size()) + " packets");
        const double offset = first_packet.seconds_since(first_image);
        for (double& t : d.oxts_times_s) t += offset;
        try {
            d.poses_at_image_times = resample_poses(d.oxts_times_s, d.poses, d.times_s);
        } catch (const InvalidArgument& e) {
            throw DataError(oxts_ts_path.string(), 0, std::string("cannot put the ground truth on the image times: ") + e.what());
        }
    }
    return d;
}

}  // namespace mlpslam::kitti
