// KITTI tracking labels (what `mlpslam simulate` writes and `run --kitti-odom` reads): every
// accepted label has a valid box, a positive size, frames that never decrease and an object pose
// that is a rotation; formatting the labels and parsing the text again accepts them all.
#include "fuzz_common.hpp"

#include <mlpslam/kitti/tracking_labels.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace mlpslam;
    std::istringstream in(mlpslam_fuzz::as_text(data, size));
    kitti::TrackingLabels labels;
    try {
        labels = kitti::parse_tracking_labels(in, "labels.txt");
    } catch (const DataError&) {
        return 0;
    }
    std::string text;
    for (std::size_t i = 0; i < labels.labels.size(); ++i) {
        const auto& l = labels.labels[i];
        mlpslam_fuzz::require(l.box.is_valid(), "an accepted label with an invalid box");
        mlpslam_fuzz::require(l.height_m > 0 && l.width_m > 0 && l.length_m > 0, "a non-positive size");
        mlpslam_fuzz::require(i == 0 || l.frame >= labels.labels[i - 1].frame, "frames decrease");
        mlpslam_fuzz::require(l.camera_from_object().is_valid(1e-6), "an object pose that is not a rotation");
        mlpslam_fuzz::require(labels.of_frame(l.frame).size() >= 1, "of_frame lost a label");
        text += kitti::format_tracking_label(l) + "\n";
    }
    std::istringstream again(text);
    try {
        const auto back = kitti::parse_tracking_labels(again, "formatted.txt");
        mlpslam_fuzz::require(back.labels.size() == labels.labels.size(), "formatting lost labels");
    } catch (const DataError&) {
        // %.4f can round a sub-1e-4 box to zero width: the reader then rightly refuses it.
        bool tiny = false;
        for (const auto& l : labels.labels)
            tiny = tiny || l.box.x_max - l.box.x_min < 1e-3f || l.box.y_max - l.box.y_min < 1e-3f ||
                   l.height_m < 1e-5 || l.width_m < 1e-5 || l.length_m < 1e-5;
        mlpslam_fuzz::require(tiny, "formatted labels are refused");
    }
    return 0;
}
