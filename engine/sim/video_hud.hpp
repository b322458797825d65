// The episode video's text and marks: every piece of text sits on a dark semi-opaque box, so it
// reads on the pale sky and the grey floor alike; the mode banner says what the drone is doing in
// one word; the onboard panel circles and names the detections and has a legend for the colours.
// Distances use one vocabulary everywhere: "ball centre … away" is centre to centre (the onboard
// estimate), "clearance" is from the drone's hull to a ball's surface (true).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/sim/video_state.hpp"

namespace rvs::engine {

/// A piece of text as drawn: its rectangle in the outermost image (the canvas when drawn into a
/// panel of it) and colour. Drawing functions append what they drew, so a caller (a test) can read
/// what a frame said and where.
struct HudText {
  std::string text;
  cv::Rect box;
  cv::Scalar colour;
};
using HudLog = std::vector<HudText>;

const cv::Scalar kHudWhite(235, 235, 235);
/// The onboard panel's circles (BGR): targets, the tracked ball, a blob not yet identified.
const cv::Scalar kTargetColour(80, 220, 60), kObstacleColour(60, 60, 255), kUnknownColour(170, 170, 170);

/// One run of text in one colour and size; a row of them shares one box.
struct HudSpan {
  std::string text;
  cv::Scalar colour = kHudWhite;
  double scale = 0.55;
  int thickness = 1;
};

/// The box a row of spans needs (text plus padding).
cv::Size text_row_size(const std::vector<HudSpan>& spans);
/// Draws the spans side by side on a dark semi-opaque box with its top-left at `corner` (moved
/// inside img where it would stick out) and returns the box (img coordinates). Logs each span.
cv::Rect draw_text_row(cv::Mat img, const std::vector<HudSpan>& spans, cv::Point corner, HudLog* log);

/// The mode banner: what the drone is doing (one word in its colour) and the ball it reacts to.
struct ModeBanner {
  std::string mode;  ///< ACQUIRING, HOVER, AVOIDING or RECOVERING
  cv::Scalar colour;
  std::string detail;
};
/// RECOVERING lasts while the hover iMPC flies the return and the drone is more than this from
/// its hover point (the onboard handover keeps the hover iMPC flying after the return is done).
constexpr double kRecoveredWithin = 0.10;  // m, true position error
ModeBanner mode_banner(const VideoState& s);

/// The HUD line under both panels: time, the true clearance and position error, the controller.
std::string status_line(const VideoState& s);

/// Draws the onboard image into `panel` (its size) with the detections circled and named, a legend
/// of the circles' colours, and the mode banner; a note instead when bgr is empty (oracle
/// perception). Logs its text when log is not null.
void draw_onboard_panel(cv::Mat panel, const cv::Mat& bgr, const std::vector<VideoDetection>& detections,
                        const VideoState& s, HudLog* log = nullptr);

}  // namespace rvs::engine
