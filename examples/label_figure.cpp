// Draws one frame of a labelled KITTI raw CSV the way the paper's Figure 1 does: static points
// blue, dynamic yellow, ambiguous grey, the tracklet boxes of the frame (moving objects red,
// parked green) with track id and class.
//
//   example_label_figure CSV DATE_DIR DRIVE FRAME OUT.png
//
// The PNG is encoded in memory and written through write_file_atomically (temporary, then rename).

#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/io/labelled_csv.hpp>
#include <mlpslam/kitti/raw.hpp>
#include <mlpslam/label/tracklet_objects.hpp>
#include <mlpslam/opencv/image.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    if (argc != 6) {
        std::cerr << "usage: " << argv[0] << " CSV DATE_DIR DRIVE FRAME OUT.png\n";
        return 2;
    }
    try {
        using namespace mlpslam;
        const LabelledDataset ds = read_labelled_csv(argv[1]);
        const kitti::RawDrive drive = kitti::load_raw_drive(argv[2], argv[3]);
        const label::DriveObjects objects = label::load_drive_objects(drive);
        const int frame = std::stoi(argv[4]);
        if (frame < 0 || static_cast<std::size_t>(frame) >= drive.size()) throw InvalidArgument("frame out of range");
        const cv::Mat gray = opencv::read_stereo_pair(drive.image_files(static_cast<std::size_t>(frame))).left;
        cv::Mat image;
        cv::cvtColor(gray, image, cv::COLOR_GRAY2BGR);
        for (const auto& o : objects.by_frame[static_cast<std::size_t>(frame)]) {
            if (!o.in_image) continue;
            const cv::Scalar colour = o.moving ? cv::Scalar(40, 40, 230) : cv::Scalar(60, 200, 60);
            const cv::Rect r(cv::Point(static_cast<int>(o.box_2d.x_min), static_cast<int>(o.box_2d.y_min)),
                             cv::Point(static_cast<int>(o.box_2d.x_max), static_cast<int>(o.box_2d.y_max)));
            cv::rectangle(image, r, colour, 2, cv::LINE_AA);
            const std::string text = std::to_string(o.track_id) + " " + std::string(to_string(o.object_class));
            cv::putText(image, text, r.tl() + cv::Point(2, 14), cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
        }
        const auto amb = ds.extra_numbers("ambiguous");
        std::size_t counts[3] = {0, 0, 0};
        for (std::size_t i = 0; i < ds.size(); ++i) {
            const auto& r = ds.rows[i];
            if (r.id2 != frame) continue;
            const bool ambiguous = amb[i] != 0.0;
            const cv::Scalar colour = ambiguous ? cv::Scalar(160, 160, 160)
                                                : (r.label == kDynamicClass ? cv::Scalar(0, 230, 255) : cv::Scalar(255, 120, 0));
            ++counts[ambiguous ? 2 : r.label];
            cv::circle(image, cv::Point2f(r.u2, r.v2), 3, colour, cv::FILLED, cv::LINE_AA);
        }
        const std::string legend = "frame " + std::to_string(frame) + ": static " + std::to_string(counts[0]) +
                                   " (blue), dynamic " + std::to_string(counts[1]) + " (yellow), ambiguous " +
                                   std::to_string(counts[2]) + " (grey)";
        cv::putText(image, legend, cv::Point(8, image.rows - 10), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255),
                    2, cv::LINE_AA);
        std::vector<unsigned char> png;
        if (!cv::imencode(".png", image, png)) throw Error("PNG encoding failed");
        write_file_atomically(argv[5], [&](std::ostream& out) {
            out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
        });
        std::cout << argv[5] << ": " << legend << '\n';
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "example_label_figure: " << e.what() << '\n';
        return 2;
    }
}
