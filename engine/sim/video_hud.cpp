// The episode video's text and marks (see video_hud.hpp).
#include "engine/sim/video_hud.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace rvs::engine {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kPad = 6;             // px between the text and its box's edge
constexpr double kBoxAlpha = 0.75;  // how much of the image under a box is darkened away

std::string format(const char* f, ...) {
  char buffer[256];
  va_list args;
  va_start(args, f);
  std::vsnprintf(buffer, sizeof buffer, f, args);
  va_end(args);
  return buffer;
}

// Where img starts in the image it is a view of (0, 0 for a whole image).
cv::Point origin_in_parent(const cv::Mat& img) {
  cv::Size whole;
  cv::Point offset;
  img.locateROI(whole, offset);
  return offset;
}

void darken(cv::Mat img, cv::Rect box) {
  box &= cv::Rect(0, 0, img.cols, img.rows);
  if (box.empty()) return;
  cv::Mat roi = img(box);
  roi.convertTo(roi, -1, 1.0 - kBoxAlpha, 0.0);
}

struct SpanMetrics {
  cv::Size size;
  int baseline;
};
SpanMetrics measure(const HudSpan& span) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(span.text, kFont, span.scale, span.thickness, &baseline);
  return {size, baseline + span.thickness};
}

// "ball centre 0.18 m away (estimate)", and where the avoid task reacts to it.
std::string ball_distance_text(const VideoState& s) {
  std::string text = format("ball centre %.2f m away (estimate)", s.obstacle_distance);
  if (s.safe_distance > 0.0) text += format("; the avoidance acts inside d = %.1f m", s.safe_distance);
  return text;
}

void draw_detection(cv::Mat panel, const VideoDetection& d, HudLog* log) {
  const cv::Point c(static_cast<int>(std::lround(d.pixel.x())), static_cast<int>(std::lround(d.pixel.y())));
  const int r = static_cast<int>(std::lround(d.radius_px)) + 4;
  const cv::Scalar colour = d.id == kObstacleId ? kObstacleColour : d.id >= 0 ? kTargetColour : kUnknownColour;
  cv::circle(panel, c, r, colour, 2, cv::LINE_AA);
  static constexpr const char* kTargetLabels[kMaxTargets] = {"target i", "target j", "target 3", "target 4"};
  const char* label = d.id == kObstacleId ? "obstacle" : d.id >= 0 && d.id < kMaxTargets ? kTargetLabels[d.id] : "?";
  draw_text_row(panel, {{label, colour, 0.5, 1}}, {c.x + r + 2, c.y - r - 12}, log);
}

// What the circles' colours mean, in a box with its top-left at `corner`.
void draw_detection_legend(cv::Mat panel, cv::Point corner, HudLog* log) {
  struct Entry {
    cv::Scalar colour;
    const char* text;
  };
  static const Entry kEntries[] = {{kTargetColour, "green: target i / j"},
                                   {kObstacleColour, "red: obstacle (the tracked ball)"},
                                   {kUnknownColour, "grey ?: blob not yet identified"}};
  constexpr double kScale = 0.45;
  constexpr int kRow = 20, kSymbol = 18;  // px
  int width = 0;
  for (const Entry& e : kEntries) width = std::max(width, measure({e.text, e.colour, kScale, 1}).size.width);
  const cv::Rect box(corner.x, corner.y, width + kSymbol + 2 * kPad, 3 * kRow + kPad);
  darken(panel, box);
  const cv::Point parent = origin_in_parent(panel);
  for (int i = 0; i < 3; ++i) {
    const Entry& e = kEntries[i];
    const int y = box.y + kPad / 2 + kRow * i + kRow / 2;
    cv::circle(panel, {box.x + kPad + 6, y}, 6, e.colour, 2, cv::LINE_AA);
    const cv::Point at(box.x + kPad + kSymbol, y + 5);
    cv::putText(panel, e.text, at, kFont, kScale, kHudWhite, 1, cv::LINE_AA);
    if (log) log->push_back({e.text, cv::Rect(at.x + parent.x, y - kRow / 2 + parent.y, width, kRow), kHudWhite});
  }
}

}  // namespace

cv::Size text_row_size(const std::vector<HudSpan>& spans) {
  int width = 0, ascent = 0, descent = 0;
  for (const HudSpan& span : spans) {
    const SpanMetrics m = measure(span);
    width += m.size.width;
    ascent = std::max(ascent, m.size.height);
    descent = std::max(descent, m.baseline);
  }
  return {width + 2 * kPad, ascent + descent + 2 * kPad};
}

cv::Rect draw_text_row(cv::Mat img, const std::vector<HudSpan>& spans, cv::Point corner, HudLog* log) {
  const cv::Size size = text_row_size(spans);
  corner.x = std::clamp(corner.x, 0, std::max(0, img.cols - size.width));
  corner.y = std::clamp(corner.y, 0, std::max(0, img.rows - size.height));
  const cv::Rect box(corner, size);
  darken(img, box);
  int ascent = 0;
  for (const HudSpan& span : spans) ascent = std::max(ascent, measure(span).size.height);
  const cv::Point parent = origin_in_parent(img);
  cv::Point pen(corner.x + kPad, corner.y + kPad + ascent);
  for (const HudSpan& span : spans) {
    const SpanMetrics m = measure(span);
    cv::putText(img, span.text, pen, kFont, span.scale, span.colour, span.thickness, cv::LINE_AA);
    const cv::Rect drawn(pen.x, pen.y - m.size.height, m.size.width, m.size.height + m.baseline);
    if (log) log->push_back({span.text, drawn + parent, span.colour});
    pen.x += m.size.width;
  }
  return box;
}

ModeBanner mode_banner(const VideoState& s) {
  const bool avoid_task = s.safe_distance > 0.0;
  ModeBanner b;
  if (!s.goal_set) {
    b = {"ACQUIRING", cv::Scalar(220, 220, 220), "no hover goal yet: the filter starts on the targets"};
  } else if (avoid_task && s.approaching_goal) {
    b = {"APPROACH", cv::Scalar(220, 200, 120), format("hover iMPC flies to the hover point, %.2f m to go", s.position_error)};
  } else if (avoid_task && !s.avoidance_engaged && s.position_error > kRecoveredWithin) {
    b = {"RECOVERING", cv::Scalar(0, 170, 255), format("hover iMPC flies back, %.2f m to go", s.position_error)};
  } else if (avoid_task && s.obstacle_tracked && s.obstacle_distance < s.safe_distance) {
    b = {"AVOIDING", cv::Scalar(90, 90, 255), ball_distance_text(s)};
  } else {
    b = {"HOVER", cv::Scalar(110, 230, 110), s.obstacle_tracked ? ball_distance_text(s) : "no ball tracked"};
  }
  if (!s.onboard_mode.empty() && s.onboard_mode != "nominal" && s.onboard_mode != "acquiring") {
    b.detail += "; filter " + s.onboard_mode;
  }
  return b;
}

std::string status_line(const VideoState& s) {
  const std::string clearance = std::isfinite(s.clearance) ? format("%.3f m", s.clearance) : std::string("-");
  return format("t %6.2f s   true: clearance (hull to nearest ball surface) %s, position error %.3f m   %s%s", s.t,
                clearance.c_str(), s.position_error, s.controller.c_str(), s.slow ? "   [slow motion]" : "");
}

void draw_onboard_panel(cv::Mat panel, const cv::Mat& bgr, const std::vector<VideoDetection>& detections,
                        const VideoState& s, HudLog* log) {
  if (!bgr.empty()) {
    bgr.copyTo(panel);
    for (const VideoDetection& d : detections) draw_detection(panel, d, log);
  }
  // The title and the legend share the top-left corner: the targets the camera holds sit near the
  // middle of the image, and their labels to the right of them.
  const cv::Rect title = draw_text_row(panel, {{"onboard camera (detections)"}}, {8, 8}, log);
  if (bgr.empty()) {
    draw_text_row(panel, {{"oracle perception: no camera image", cv::Scalar(200, 200, 200), 0.7, 1}},
                  {20, panel.rows / 2 - 20}, log);
  } else {
    draw_detection_legend(panel, {8, title.br().y + 4}, log);
  }
  const ModeBanner banner = mode_banner(s);
  const std::vector<HudSpan> row = {{banner.mode, banner.colour, 0.8, 2}, {"   " + banner.detail, kHudWhite, 0.55, 1}};
  draw_text_row(panel, row, {8, panel.rows - 8 - text_row_size(row).height}, log);
}

}  // namespace rvs::engine
