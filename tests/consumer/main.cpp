#include <mlpslam/mlpslam.hpp>

#include <cstdio>
#include <vector>

int main() {
    mlpslam::DepthFilter filter;
    std::vector<mlpslam::Correspondence> points(6);
    for (std::size_t i = 0; i < points.size(); ++i) {
        points[i].u2 = 10.0f + static_cast<float>(i);
        points[i].v2 = 10.0f;
        points[i].depth1_m = i == 5 ? 40.0f : 10.0f;
    }
    std::vector<mlpslam::ObjectBox> boxes{{mlpslam::ObjectClass::Car, 1, 1.0f, {0, 0, 100, 100}}};
    std::vector<mlpslam::PointLabel> labels(points.size());
    std::vector<int> box_of_point(points.size());
    filter.apply(points, boxes, labels, box_of_point);
    std::printf("%s\n", mlpslam::to_string(labels[5]).data());
    return labels[5] == mlpslam::PointLabel::Background ? 0 : 1;
}
