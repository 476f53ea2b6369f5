#pragma once
/// @file frontend.hpp
/// From a foreign frontend's frame to the pipeline's FrameData, through FrontendTraits
/// (concepts.hpp): the camera, the boxes, the correspondences (viewed in place when the traits
/// can, copied otherwise) and both left images when the traits offer them.

#include <mlpslam/concepts.hpp>
#include <mlpslam/frame.hpp>
#include <mlpslam/image.hpp>
#include <mlpslam/types.hpp>

#include <concepts>
#include <span>
#include <vector>

namespace mlpslam {

/// A FrontendFrame whose traits hand the correspondences as a view of the frontend's own
/// storage (`static std::span<const Correspondence> correspondence_view(const F&)`), so that no
/// copy is made.
template <class F>
concept FrontendFrameWithView = FrontendFrame<F> && requires(const F& frame) {
    { FrontendTraits<F>::correspondence_view(frame) } -> std::convertible_to<std::span<const Correspondence>>;
};

/// A FrontendFrame whose traits also give the previous left image
/// (`static GrayImageView previous_left_image(const F&)`), which e_I compares with the current one.
template <class F>
concept FrontendFrameWithPreviousImage = FrontendFrameWithImage<F> && requires(const F& frame) {
    { FrontendTraits<F>::previous_left_image(frame) } -> std::convertible_to<GrayImageView>;
};

/// Buffers bind_frontend_frame copies into when the traits cannot hand a view; keep one per
/// tracker and reuse it, so a warmed-up binding does not allocate.
struct FrontendFrameStorage {
    std::vector<Correspondence> correspondences;
    std::vector<ObjectBox> boxes;
};

/// Fills the input half of `frame` from `source`: camera, boxes, correspondences, the left images
/// where the traits give them (e_I is 0 without both), and `motion_prior`. The spans in `frame`
/// point into `source` or `storage`: keep both alive while the pipeline runs.
template <FrontendFrame F>
void bind_frontend_frame(const F& source, const RigidMotion& motion_prior, FrameData& frame,
                         FrontendFrameStorage& storage) {
    using Traits = FrontendTraits<F>;
    frame.camera = Traits::camera(source);
    Traits::boxes(source, storage.boxes);
    frame.boxes = storage.boxes;
    if constexpr (FrontendFrameWithView<F>) {
        frame.correspondences = Traits::correspondence_view(source);
    } else {
        Traits::correspondences(source, storage.correspondences);
        frame.correspondences = storage.correspondences;
    }
    frame.current_left = {};
    frame.previous_left = {};
    if constexpr (FrontendFrameWithImage<F>) frame.current_left = Traits::left_image(source);
    if constexpr (FrontendFrameWithPreviousImage<F>) frame.previous_left = Traits::previous_left_image(source);
    frame.motion_prior = motion_prior;
    frame.box_is_moving = {};
}

}  // namespace mlpslam
