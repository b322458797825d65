// One frame of the episode video (see episode_frame.hpp).
#include "engine/sim/episode_frame.hpp"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace rvs::engine {

const cv::Scalar EpisodeFrame::kDividerColour(235, 235, 235);
const cv::Scalar EpisodeFrame::kBackground(24, 24, 24);

EpisodeFrame::EpisodeFrame(int chase_width, int chase_height, const CameraIntrinsics& onboard, const Model& drone,
                           const Model& ball)
    : chase_width_(chase_width), chase_height_(chase_height), onboard_(onboard),
      chase_view_(chase_width, chase_height, kChaseHfovDeg, drone, ball), camera_(chase_view_.intrinsics()) {
  const int width = chase_width + kDividerWidth + onboard.width;
  const int height = panel_height() + kHudHeight;
  canvas_.create(height + height % 2, width + width % 2, CV_8UC3);  // H.264 wants even sizes
}

const cv::Mat& EpisodeFrame::draw(const VideoState& s, const cv::Mat& onboard_bgr,
                                  const std::vector<VideoDetection>& detections) {
  texts_.clear();
  const Eigen::Isometry3d& world_T_camera = camera_.update(s);
  chase_view_.render(s, world_T_camera, &chase_);
  trail_.add(s);
  trail_.draw(chase_, chase_view_.intrinsics(), world_T_camera);

  canvas_.setTo(kBackground);
  chase_.copyTo(canvas_(chase_rect()));
  char title[64];
  std::snprintf(title, sizeof title, "third person (camera following %.1f m from the drone)", camera_.settings().distance);
  draw_text_row(canvas_(chase_rect()), {{title}}, {8, 8}, &texts_);
  canvas_(divider_rect()).setTo(kDividerColour);
  draw_onboard_panel(canvas_(onboard_rect()), onboard_bgr, detections, s, &texts_);
  const std::string status = status_line(s);
  int baseline = 0;
  const cv::Size size = cv::getTextSize(status, cv::FONT_HERSHEY_SIMPLEX, 0.55, 1, &baseline);
  const cv::Point at(10, panel_height() + (kHudHeight + size.height) / 2);
  cv::putText(canvas_, status, at, cv::FONT_HERSHEY_SIMPLEX, 0.55, kHudWhite, 1, cv::LINE_AA);
  texts_.push_back({status, cv::Rect(at.x, at.y - size.height, size.width, size.height + baseline), kHudWhite});
  return canvas_;
}

}  // namespace rvs::engine
