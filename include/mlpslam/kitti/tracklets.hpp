#pragma once
/// @file kitti/tracklets.hpp
/// KITTI raw tracklet_labels.xml (boost-serialisation XML, read with pugixml): the tracklets in
/// the Velodyne frame as the file has them. label/tracklet_objects.hpp turns them into per-frame
/// boxes in the camera with speeds and moving flags. Needs pugixml.

#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/kitti/text.hpp>
#include <mlpslam/limits.hpp>
#include <mlpslam/types.hpp>

#include <Eigen/Geometry>
#include <pugixml.hpp>

#include <algorithm>
#include <array>
#include <span>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam::kitti {

/// One annotated pose of a tracklet (Velodyne frame).
struct TrackletPose {
    Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();  ///< tx ty tz: centre of the box's BOTTOM face
    Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();   ///< rx ry rz (KITTI sets only rz, the yaw)
    int state = 0;       ///< 0 unset, 1 interpolated, 2 labelled
    int occlusion = 0;   ///< 0 visible, 1 partly, 2 largely occluded, 3 unknown
    int truncation = 0;  ///< 0 in image, 1 truncated, 2 out of image, 99 ignore
};

/// One object track of tracklet_labels.xml.
struct Tracklet {
    std::string type_name;          ///< objectType as written ("Car", "Tram", ...)
    ObjectClass object_class = ObjectClass::Unknown;
    double height_m = 0, width_m = 0, length_m = 0;
    int first_frame = 0;            ///< frame index of poses[0]
    std::vector<TrackletPose> poses;  ///< one per frame from first_frame on

    /// Last frame index with a pose.
    [[nodiscard]] int last_frame() const noexcept { return first_frame + static_cast<int>(poses.size()) - 1; }
    /// T_{velo<-object}: object frame origin at the bottom-face centre, x along the length,
    /// y along the width, z up; R = Rz(rz) Ry(ry) Rx(rx).
    [[nodiscard]] RigidMotion velo_from_object(std::size_t pose) const {
        const auto& p = poses.at(pose);
        const Eigen::Matrix3d r = (Eigen::AngleAxisd(p.rotation_rad.z(), Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(p.rotation_rad.y(), Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(p.rotation_rad.x(), Eigen::Vector3d::UnitX()))
                                      .toRotationMatrix();
        return {r, p.translation_m};
    }
};

namespace detail {
inline pugi::xml_node child_of(const pugi::xml_node& node, const char* name, const std::string& file,
                                     const std::string& where) {
    const pugi::xml_node c = node.child(name);
    if (!c) throw DataError(file, 0, where + ": missing <" + name + ">");
    return c;
}
inline double number_of(const pugi::xml_node& node, const char* name, const std::string& file, const std::string& where) {
    const pugi::xml_node c = child_of(node, name, file, where);
    double v = 0;
    const std::string text = c.text().as_string();
    if (!parse_double(text, v)) throw DataError(file, 0, where + ": <" + name + "> is not a finite number: '" + text + "'");
    return v;
}
inline int int_of(const pugi::xml_node& node, const char* name, const std::string& file, const std::string& where) {
    const double v = number_of(node, name, file, where);
    if (v != std::floor(v) || std::abs(v) > 1e9) throw DataError(file, 0, where + ": <" + name + "> is not an integer");
    return static_cast<int>(v);
}
}  // namespace detail

/// Parses the text of tracklet_labels.xml; `file` is used in messages. Positions in messages are
/// tracklet and pose indices (XML has no useful line numbers after pugixml's parse; a parse error
/// gives the byte offset).
/// @throws DataError naming the file for invalid XML, a missing element, a non-number, a box size
/// that is not positive or beyond limits::kMaxCoordinateM, a position beyond it, a first frame or
/// pose count beyond limits::kMaxFrames, an unknown class, or a count that disagrees with the items.
[[nodiscard]] inline std::vector<Tracklet> parse_tracklets(std::string_view xml, const std::string& file) {
    pugi::xml_document doc;
    const pugi::xml_parse_result res = doc.load_buffer(xml.data(), xml.size());
    if (!res)
        throw DataError(file, 0, std::string("invalid XML at byte ") + std::to_string(res.offset) + ": " + res.description());
    const pugi::xml_node tracklets = doc.child("boost_serialization").child("tracklets");
    if (!tracklets) throw DataError(file, 0, "missing <boost_serialization><tracklets>");
    const int count = detail::int_of(tracklets, "count", file, "tracklets");
    std::vector<Tracklet> out;
    for (const pugi::xml_node item : tracklets.children("item")) {
        const std::string where = "tracklet " + std::to_string(out.size());
        Tracklet t;
        t.type_name = detail::child_of(item, "objectType", file, where).text().as_string();
        const auto cls = parse_object_class(t.type_name);
        if (!cls) throw DataError(file, 0, where + ": unknown objectType '" + t.type_name + "'");
        t.object_class = *cls;
        t.height_m = detail::number_of(item, "h", file, where);
        t.width_m = detail::number_of(item, "w", file, where);
        t.length_m = detail::number_of(item, "l", file, where);
        if (!(t.height_m > 0 && t.width_m > 0 && t.length_m > 0))
            throw DataError(file, 0, where + ": box size h, w, l must be positive");
        if (!(std::max({t.height_m, t.width_m, t.length_m}) <= limits::kMaxCoordinateM))
            throw DataError(file, 0, where + ": box size beyond limits::kMaxCoordinateM");
        t.first_frame = detail::int_of(item, "first_frame", file, where);
        if (t.first_frame < 0) throw DataError(file, 0, where + ": negative first_frame");
        if (static_cast<std::size_t>(t.first_frame) >= limits::kMaxFrames)
            throw DataError(file, 0, where + ": first_frame beyond limits::kMaxFrames");
        const pugi::xml_node poses = detail::child_of(item, "poses", file, where);
        const int pose_count = detail::int_of(poses, "count", file, where + " poses");
        for (const pugi::xml_node p : poses.children("item")) {
            const std::string pw = where + " pose " + std::to_string(t.poses.size());
            TrackletPose tp;
            if (t.poses.size() + static_cast<std::size_t>(t.first_frame) >= limits::kMaxFrames)
                throw DataError(file, 0, pw + ": the track reaches beyond limits::kMaxFrames frames");
            tp.translation_m = {detail::number_of(p, "tx", file, pw), detail::number_of(p, "ty", file, pw),
                                detail::number_of(p, "tz", file, pw)};
            if (!(tp.translation_m.cwiseAbs().maxCoeff() <= limits::kMaxCoordinateM))
                throw DataError(file, 0, pw + ": position beyond limits::kMaxCoordinateM");
            tp.rotation_rad = {detail::number_of(p, "rx", file, pw), detail::number_of(p, "ry", file, pw),
                               detail::number_of(p, "rz", file, pw)};
            tp.state = detail::int_of(p, "state", file, pw);
            tp.occlusion = detail::int_of(p, "occlusion", file, pw);
            tp.truncation = detail::int_of(p, "truncation", file, pw);
            t.poses.push_back(tp);
        }
        if (static_cast<int>(t.poses.size()) != pose_count)
            throw DataError(file, 0, where + ": <count> says " + std::to_string(pose_count) + " poses, found " +
                                         std::to_string(t.poses.size()));
        out.push_back(std::move(t));
    }
    if (static_cast<int>(out.size()) != count)
        throw DataError(file, 0, "<count> says " + std::to_string(count) + " tracklets, found " + std::to_string(out.size()));
    return out;
}

/// Reads tracklet_labels.xml (see parse_tracklets).
/// @throws DataError naming the file for a missing or unreadable file, and as parse_tracklets.
[[nodiscard]] inline std::vector<Tracklet> read_tracklets(const std::filesystem::path& path) {
    const std::string file = path.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw DataError(file, 0, "missing tracklet file (no such file)");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw DataError(file, 0, "cannot open tracklet file for reading");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw DataError(file, 0, "read error");
    return parse_tracklets(text, file);
}

}  // namespace mlpslam::kitti
