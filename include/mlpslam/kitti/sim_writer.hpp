#pragma once
/// @file kitti/sim_writer.hpp
/// Writes a simulated sequence (sim::StereoSimulator) in the KITTI odometry layout, so that
/// load_odometry_sequence and everything built on it read it like real data:
///
///   ROOT/sequences/NAME/image_0/NNNNNN.png   left, 8-bit grey
///   ROOT/sequences/NAME/image_1/NNNNNN.png   right, 8-bit grey
///   ROOT/sequences/NAME/object_id/NNNNNN.png left view, 16-bit: 0 static world or sky, else track id + 1
///   ROOT/sequences/NAME/calib.txt            P0..P3 (3x4, row-major) and Tr (identity)
///   ROOT/sequences/NAME/times.txt            one time per frame, 10 Hz
///   ROOT/sequences/NAME/labels.txt           boxes in the tracking label format (kitti/tracking_labels.hpp)
///   ROOT/sequences/NAME/simulator.txt        "mlpslam simulator V": the scenario's sim::simulator_version
///   ROOT/poses/NAME.txt                      T_{camera 0 <- camera t}, 3x4 row-major, the first the identity
///
/// Every file is written atomically (PNGs encoded in memory, then written). Part of mlpslam::opencv.

#include <mlpslam/error.hpp>
#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/kitti/tracking_labels.hpp>
#include <mlpslam/sim/sequence.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace mlpslam::kitti {

/// What write_simulated_sequence wrote.
struct SimWriteSummary {
    std::filesystem::path sequence_dir;
    std::size_t frames = 0;
    std::size_t labels = 0;          ///< label lines (object boxes over all frames)
    std::size_t moving_labels = 0;   ///< of which the object was moving
    std::size_t tracks = 0;          ///< distinct track ids labelled
    std::size_t moving_tracks = 0;   ///< of which moving in at least one labelled frame
};

/// The tracking label of one simulated object.
[[nodiscard]] inline TrackingLabel tracking_label_of(int frame, const sim::SimObjectLabel& o) {
    TrackingLabel l;
    l.frame = frame, l.track_id = o.track_id, l.object_class = o.object_class;
    l.truncated = o.truncation, l.occluded = o.occlusion, l.box = o.box_2d;
    l.height_m = o.height_m, l.width_m = o.width_m, l.length_m = o.length_m;
    l.set_pose(o.camera_from_object);
    l.moving = o.moving;
    return l;
}

namespace detail {
inline void write_png(const std::filesystem::path& path, const cv::Mat& image) {
    std::vector<unsigned char> bytes;
    if (!cv::imencode(".png", image, bytes)) throw DataError(path.string(), 0, "PNG encoding failed");
    write_file_atomically(path, [&](std::ostream& out) {
        out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    });
}
inline void write_matrix_row(std::ostream& out, const Eigen::Matrix<double, 3, 4>& m) {
    char buf[32];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) {
            std::snprintf(buf, sizeof buf, "%s%.12e", r == 0 && c == 0 ? "" : " ", m(r, c));
            out << buf;
        }
}
}  // namespace detail

/// Renders every frame of `simulator` and writes the tree under `root` as sequence `name`.
/// `progress(done, total)` is called after each frame.
/// @throws DataError naming a file that cannot be written; InvalidArgument for an empty name.
inline SimWriteSummary write_simulated_sequence(sim::StereoSimulator& simulator, const std::filesystem::path& root,
                                                const std::string& name,
                                                const std::function<void(std::size_t, std::size_t)>& progress = {}) {
    namespace fs = std::filesystem;
    if (name.empty() || name.find('/') != std::string::npos)
        throw InvalidArgument("simulate: the sequence name must be non-empty and hold no '/', got '" + name + "'");
    SimWriteSummary s;
    s.sequence_dir = root / "sequences" / name;
    std::error_code ec;
    for (const fs::path& d : {s.sequence_dir / "image_0", s.sequence_dir / "image_1", s.sequence_dir / "object_id", root / "poses"}) {
        fs::create_directories(d, ec);
        if (ec) throw DataError(d.string(), 0, "cannot create folder: " + ec.message());
    }
    const StereoCamera& cam = simulator.camera();
    write_file_atomically(s.sequence_dir / "calib.txt", [&](std::ostream& out) {
        Eigen::Matrix<double, 3, 4> p0 = Eigen::Matrix<double, 3, 4>::Zero();
        p0.leftCols<3>() = cam.k();
        Eigen::Matrix<double, 3, 4> p1 = p0;
        p1(0, 3) = -cam.bf();
        const char* keys[4] = {"P0: ", "P1: ", "P2: ", "P3: "};
        for (int i = 0; i < 4; ++i) {
            out << keys[i];
            detail::write_matrix_row(out, i % 2 == 0 ? p0 : p1);
            out << '\n';
        }
        out << "Tr: ";
        detail::write_matrix_row(out, RigidMotion::identity().matrix3x4());
        out << '\n';
    });
    std::string labels, poses, times;
    std::vector<int> moving_of_track;
    sim::SimFrame frame;
    char buf[32];
    for (std::size_t f = 0; f < simulator.size(); ++f) {
        simulator.render(f, frame);
        std::snprintf(buf, sizeof buf, "%06zu.png", f);
        const cv::Mat left(frame.height, frame.width, CV_8UC1, frame.left.data());
        const cv::Mat right(frame.height, frame.width, CV_8UC1, frame.right.data());
        const cv::Mat ids(frame.height, frame.width, CV_16UC1, frame.object_id.data());
        detail::write_png(s.sequence_dir / "image_0" / buf, left);
        detail::write_png(s.sequence_dir / "image_1" / buf, right);
        detail::write_png(s.sequence_dir / "object_id" / buf, ids);
        for (const auto& o : frame.objects) {
            labels += format_tracking_label(tracking_label_of(static_cast<int>(f), o));
            labels += '\n';
            ++s.labels;
            s.moving_labels += o.moving;
            const auto id = static_cast<std::size_t>(o.track_id);
            if (moving_of_track.size() <= id) moving_of_track.resize(id + 1, -1);
            moving_of_track[id] = std::max(moving_of_track[id], o.moving ? 1 : 0);
        }
        std::ostringstream row;
        detail::write_matrix_row(row, frame.pose.matrix3x4());
        poses += row.str() + '\n';
        std::snprintf(buf, sizeof buf, "%.6e\n", frame.time_s);
        times += buf;
        ++s.frames;
        if (progress) progress(f + 1, simulator.size());
    }
    for (int m : moving_of_track) s.tracks += m >= 0, s.moving_tracks += m == 1;
    auto text = [](const std::string& t) { return [&t](std::ostream& out) { out << t; }; };
    write_file_atomically(s.sequence_dir / "labels.txt", text(labels));
    write_file_atomically(s.sequence_dir / "times.txt", text(times));
    write_file_atomically(root / "poses" / (name + ".txt"), text(poses));
    const std::string stamp = "mlpslam simulator " + std::to_string(sim::simulator_version(simulator.config().scenario)) + "\n";
    write_file_atomically(s.sequence_dir / "simulator.txt", text(stamp));
    return s;
}

/// The sim::simulator_version that rendered the sequence in `sequence_dir` (ROOT/sequences/NAME),
/// from its simulator.txt; 0 when the file is missing or is not a stamp (rendered before stamps,
/// or not by this simulator).
[[nodiscard]] inline int simulated_version(const std::filesystem::path& sequence_dir) {
    std::ifstream in(sequence_dir / "simulator.txt");
    std::string a, b;
    int version = 0;
    if (!(in >> a >> b >> version) || a != "mlpslam" || b != "simulator" || version < 1) return 0;
    return version;
}

}  // namespace mlpslam::kitti
