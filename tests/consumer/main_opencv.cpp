// Built only when the installed package found OpenCV: mlpslam::opencv brings the OpenCV bridges
// and the KITTI readers, with OpenCV and pugixml linked for the consumer.
#include <mlpslam/kitti/tracklets.hpp>
#include <mlpslam/opencv/image.hpp>

#include <opencv2/core.hpp>

#include <cstdio>

int main() {
    const cv::Mat image(4, 6, CV_8UC1, cv::Scalar(7));
    const mlpslam::GrayImageView view = mlpslam::opencv::gray_view(image);
    const auto tracklets = mlpslam::kitti::parse_tracklets(
        "<boost_serialization><tracklets><count>0</count></tracklets></boost_serialization>", "inline.xml");
    bool rejected = false;
    try {
        (void)mlpslam::kitti::parse_tracklets("<not xml", "bad.xml");
    } catch (const mlpslam::DataError&) {
        rejected = true;
    }
    std::printf("view %dx%d, %zu tracklets, bad XML rejected: %d\n", view.width, view.height, tracklets.size(), rejected);
    return view.is_valid() && view.width == 6 && view.height == 4 && tracklets.empty() && rejected ? 0 : 1;
}
