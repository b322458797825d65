// The episode video's frame, checked on its pixels: the chase camera follows the drone closely and
// smoothly and frames an incoming ball, the ball's trail lies on its past positions, a divider
// separates the panels, the banner text reads against its box, the legend explains the circles
// and the distances are named one way.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "engine/assets/asset_manifest.hpp"
#include "engine/sim/episode_frame.hpp"

namespace rvs::engine {
namespace {

const CameraIntrinsics kOnboard = CameraIntrinsics::from_hfov(848, 480, 87.0);
constexpr double kBallRadius = 0.0335;

Model drone_model() { return load_asset("assets/quadrotor/manifest.json").model; }
Model ball_model() { return load_asset("assets/ball/manifest.json").model; }

// The default scenario's drone at its hover point, two targets ahead, nothing thrown yet.
VideoState hovering(double t = 0.0) {
  VideoState s;
  s.t = t;
  s.world_T_body.translation() = Eigen::Vector3d(-0.5, 0.0, -1.5);
  s.targets = {{Eigen::Vector3d(2.5, -0.25, -1.5), kBallRadius}, {Eigen::Vector3d(2.5, 0.25, -1.5), kBallRadius}};
  s.clearance = 2.9;
  s.position_error = 0.01;
  s.controller = "avoid iMPC N=20";
  s.goal_set = true;
  s.avoidance_engaged = true;
  s.onboard_mode = "nominal";
  s.safe_distance = 2.0;
  return s;
}

VideoState avoiding(double t = 0.0) {
  VideoState s = hovering(t);
  s.obstacle_tracked = true;
  s.obstacle_distance = 0.18;
  s.clearance = 0.091;
  return s;
}

// A ball thrown from 6 m ahead at the drone at 7.4 m/s, `t` s after the throw.
Eigen::Vector3d ball_at(double t) { return Eigen::Vector3d(5.5, 0.3, -1.6) + t * Eigen::Vector3d(-7.4, -0.4, 0.0); }

void add_ball(VideoState* s, const Eigen::Vector3d& p) {
  VideoBall b;
  b.id = 7;
  b.world_T_ball.translation() = p;
  b.radius = kBallRadius;
  s->balls.push_back(b);
}

// The floor's grey: where the onboard camera's lower half (and so the banner) usually looks.
cv::Mat grey_floor_image() { return cv::Mat(kOnboard.height, kOnboard.width, CV_8UC3, cv::Scalar(100, 100, 100)); }

double luminance(const cv::Vec3b& bgr) { return 0.0722 * bgr[0] + 0.7152 * bgr[1] + 0.2126 * bgr[2]; }

// The mean luminance of the brightest 15 % of a text's pixels minus that of the darkest half: the
// glyphs against what is behind them.
double text_contrast(const cv::Mat& canvas, const cv::Rect& box) {
  std::vector<double> l;
  const cv::Mat roi = canvas(box & cv::Rect(0, 0, canvas.cols, canvas.rows));
  for (int y = 0; y < roi.rows; ++y)
    for (int x = 0; x < roi.cols; ++x) l.push_back(luminance(roi.at<cv::Vec3b>(y, x)));
  std::sort(l.begin(), l.end());
  const std::size_t half = l.size() / 2, top = l.size() * 85 / 100;
  double dark = 0.0, bright = 0.0;
  for (std::size_t i = 0; i < half; ++i) dark += l[i] / half;
  for (std::size_t i = top; i < l.size(); ++i) bright += l[i] / (l.size() - top);
  return bright - dark;
}

const HudText* find_text(const HudLog& log, const std::string& part) {
  for (const HudText& t : log)
    if (t.text.find(part) != std::string::npos) return &t;
  return nullptr;
}

// Magenta-ish: nothing in the scene is (the sky is pale blue, the drone's colours are red and orange).
bool is_trail_colour(const cv::Vec3b& p) { return p[0] > p[1] + 50 && p[2] > p[1] + 40; }

// ---- the chase camera (no rendering) ----------------------------------------------------------

const CameraIntrinsics kChase = CameraIntrinsics::from_hfov(640, 480, EpisodeFrame::kChaseHfovDeg);

TEST(ChaseCamera, FollowsTheDroneAtTwoToThreeMetres) {
  ChaseCamera camera(kChase);
  VideoState s = hovering();
  for (int i = 0; i <= 100; ++i) {
    s.t = 0.04 * i;
    if (i == 25) s.world_T_body.translation() += Eigen::Vector3d(0.0, 1.0, 0.5);  // a 1.1 m dodge
    camera.update(s);
    if (i == 0 || i == 100) {
      const double distance = (camera.world_T_camera().translation() - s.world_T_body.translation()).norm();
      EXPECT_GE(distance, 2.0) << "frame " << i;
      EXPECT_LE(distance, 3.0) << "frame " << i;
      Eigen::Vector2d px;
      ASSERT_TRUE(project(kChase, camera.world_T_camera(), s.world_T_body.translation(), &px));
      EXPECT_NEAR(px.x(), kChase.cx, 5.0);  // the drone in the middle once the camera caught up
      EXPECT_NEAR(px.y(), kChase.cy, 5.0);
    }
  }
}

TEST(ChaseCamera, TheDronesShakesDoNotShakeTheCamera) {
  ChaseCamera camera(kChase);
  VideoState s = hovering();
  for (int i = 0; i < 50; ++i, s.t += 0.04) camera.update(s);  // settled
  constexpr double kShake = 0.01;                               // m, alternating every frame
  double max_step = 0.0, max_turn = 0.0;
  for (int i = 0; i < 50; ++i, s.t += 0.04) {
    const Eigen::Isometry3d before = camera.world_T_camera();
    s.world_T_body.translation().y() = (i % 2 ? 1.0 : -1.0) * kShake;
    const Eigen::Isometry3d& after = camera.update(s);
    max_step = std::max(max_step, (after.translation() - before.translation()).norm());
    max_turn = std::max(max_turn, std::acos(std::min(1.0, after.linear().col(2).dot(before.linear().col(2)))));
  }
  // Unsmoothed, the camera would jump 2 cm and turn by 2 cm / 2.4 m each frame.
  EXPECT_LT(max_step, 0.3 * 2 * kShake);
  EXPECT_LT(max_turn, 0.3 * 2 * kShake / 2.4);
}

TEST(ChaseCamera, FramesTheDroneAndAnIncomingBall) {
  ChaseCamera camera(kChase);
  VideoState s = hovering();
  add_ball(&s, ball_at(0.0));  // just thrown, 6 m ahead: 25° from the drone as the camera sees it
  for (int i = 0; i < 50; ++i, s.t += 0.04) camera.update(s);
  const Eigen::Vector3d drone = s.world_T_body.translation(), ball = s.balls[0].world_T_ball.translation();
  for (const Eigen::Vector3d& p : {drone, ball}) {
    Eigen::Vector2d px;
    ASSERT_TRUE(project(kChase, camera.world_T_camera(), p, &px));
    EXPECT_GT(px.x(), 0.1 * kChase.width) << p.transpose();  // aimed at the drone alone, the ball sits at 0.95
    EXPECT_LT(px.x(), 0.9 * kChase.width) << p.transpose();
    EXPECT_GT(px.y(), 0.1 * kChase.height) << p.transpose();
    EXPECT_LT(px.y(), 0.9 * kChase.height) << p.transpose();
  }
}

// ---- the mode banner and the status line (no rendering) ----------------------------------------

TEST(ModeBanner, NamesWhatTheDroneDoes) {
  VideoState s = hovering();
  EXPECT_EQ(mode_banner(s).mode, "HOVER");
  EXPECT_EQ(mode_banner(avoiding()).mode, "AVOIDING");
  s.goal_set = false;
  EXPECT_EQ(mode_banner(s).mode, "ACQUIRING");
  s = hovering();
  s.avoidance_engaged = false;  // the hover iMPC flies the return
  s.position_error = 0.4;
  EXPECT_EQ(mode_banner(s).mode, "RECOVERING");
  s.position_error = 0.05;
  EXPECT_EQ(mode_banner(s).mode, "HOVER");
  s.approaching_goal = true;  // the hover iMPC flies to a goal just set
  s.position_error = 0.5;
  EXPECT_EQ(mode_banner(s).mode, "APPROACH");
  EXPECT_NE(mode_banner(s).detail.find("0.50 m to go"), std::string::npos) << mode_banner(s).detail;
  s.approaching_goal = false;
  s.position_error = 0.05;
  s.onboard_mode = "prediction-only";
  EXPECT_NE(mode_banner(s).detail.find("filter prediction-only"), std::string::npos);
}

TEST(ModeBanner, OneDistanceVocabulary) {
  const VideoState s = avoiding();
  EXPECT_NE(mode_banner(s).detail.find("ball centre 0.18 m away"), std::string::npos) << mode_banner(s).detail;
  EXPECT_NE(status_line(s).find("clearance (hull to nearest ball surface) 0.091 m"), std::string::npos)
      << status_line(s);
  VideoState far = s;
  far.obstacle_distance = 3.2;  // tracked, beyond d: hovering, the same words for the distance
  EXPECT_NE(mode_banner(far).detail.find("ball centre 3.20 m away"), std::string::npos) << mode_banner(far).detail;
}

// ---- whole frames ------------------------------------------------------------------------------

class EpisodeFrameTest : public ::testing::Test {
 protected:
  EpisodeFrame frame{640, 480, kOnboard, drone_model(), ball_model()};
};

TEST_F(EpisodeFrameTest, TheDroneIsLargeInTheChasePanel) {
  const VideoState s = hovering();
  frame.draw(s, grey_floor_image(), {});
  // The same view with and without the drone: the pixels that differ are the drone's.
  ChaseView view(640, 480, EpisodeFrame::kChaseHfovDeg, drone_model(), ball_model());
  VideoState without = s;
  without.world_T_body.translation() = Eigen::Vector3d(0.0, 0.0, 1000.0);  // far below the ground
  cv::Mat with_bgr, without_bgr, diff;
  view.render(s, frame.world_T_chase(), &with_bgr);
  view.render(without, frame.world_T_chase(), &without_bgr);
  cv::absdiff(with_bgr, without_bgr, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  std::vector<cv::Point> drone;
  cv::findNonZero(diff > 10, drone);
  ASSERT_FALSE(drone.empty());
  const cv::Rect box = cv::boundingRect(drone);
  // A fixed camera 2 m from the start with a 75° view drew the drone about 60 px across (63 px from
  // this camera's pose with that view).
  EXPECT_GT(box.width, 100) << box;
  EXPECT_GT(static_cast<int>(drone.size()), 1500);
}

TEST_F(EpisodeFrameTest, TheTrailLiesOnTheBallsPastPositions) {
  VideoState s = hovering();
  constexpr double kDt = 0.04;
  constexpr int kFrames = 16;  // 0.6 s of flight
  cv::Mat canvas;
  for (int i = 0; i <= kFrames; ++i) {
    s.t = i * kDt;
    s.balls.clear();
    add_ball(&s, ball_at(s.t));
    canvas = frame.draw(s, grey_floor_image(), {});
  }
  const cv::Mat chase = canvas(frame.chase_rect());
  std::vector<cv::Point2d> path;
  int checked = 0;
  for (double age = 0.0; age <= BallTrail::kWindow + 1e-9; age += 0.01) {
    Eigen::Vector2d px;
    ASSERT_TRUE(project(frame.chase_intrinsics(), frame.world_T_chase(), ball_at(s.t - age), &px));
    path.emplace_back(px.x(), px.y());
    if (age < 0.04 || age > 0.3) continue;  // skip the ball itself and the faintest tail
    bool found = false;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        found |= is_trail_colour(chase.at<cv::Vec3b>(cvRound(px.y()) + dy, cvRound(px.x()) + dx));
    EXPECT_TRUE(found) << "no trail " << age << " s back, at " << px.transpose();
    ++checked;
  }
  EXPECT_GE(checked, 20);
  // And nowhere else: every trail-coloured pixel is within 4 px of the ball's projected path.
  int stray = 0, total = 0;
  for (int y = 0; y < chase.rows; ++y)
    for (int x = 0; x < chase.cols; ++x) {
      if (!is_trail_colour(chase.at<cv::Vec3b>(y, x))) continue;
      ++total;
      double nearest = 1e9;
      for (const cv::Point2d& p : path) nearest = std::min(nearest, std::hypot(p.x - x, p.y - y));
      stray += nearest > 4.0;
    }
  EXPECT_GT(total, 0);
  EXPECT_LE(stray, total / 50);
}

TEST_F(EpisodeFrameTest, ADividerSeparatesThePanels) {
  const cv::Mat& canvas = frame.draw(hovering(), grey_floor_image(), {});
  const cv::Rect d = frame.divider_rect();
  EXPECT_EQ(d.x, 640);
  EXPECT_EQ(frame.onboard_rect().x, 640 + EpisodeFrame::kDividerWidth);
  EXPECT_EQ(canvas.cols, 640 + EpisodeFrame::kDividerWidth + kOnboard.width);
  const cv::Vec3b colour(EpisodeFrame::kDividerColour[0], EpisodeFrame::kDividerColour[1],
                         EpisodeFrame::kDividerColour[2]);
  int differs_left = 0, differs_right = 0;
  for (int y = 0; y < d.height; ++y) {
    for (int x = d.x; x < d.x + d.width; ++x) ASSERT_EQ(canvas.at<cv::Vec3b>(y, x), colour) << x << ", " << y;
    differs_left += std::abs(luminance(canvas.at<cv::Vec3b>(y, d.x - 1)) - luminance(colour)) > 40;
    differs_right += std::abs(luminance(canvas.at<cv::Vec3b>(y, d.x + d.width)) - luminance(colour)) > 40;
  }
  EXPECT_GT(differs_left, 0.9 * d.height);
  EXPECT_GT(differs_right, 0.9 * d.height);
}

TEST_F(EpisodeFrameTest, TheBannerReadsOnTheGreyFloor) {
  VideoState recovering = hovering();
  recovering.avoidance_engaged = false;
  recovering.position_error = 0.4;
  VideoState acquiring = hovering();
  acquiring.goal_set = false;
  for (const VideoState& s : {avoiding(), hovering(), recovering, acquiring}) {
    const cv::Mat& canvas = frame.draw(s, grey_floor_image(), {});
    const ModeBanner banner = mode_banner(s);
    const HudText* word = find_text(frame.texts(), banner.mode);
    ASSERT_NE(word, nullptr) << banner.mode;
    EXPECT_TRUE(frame.onboard_rect().contains(word->box.tl())) << banner.mode;
    // Without the box, red on the grey floor gives about 20.
    EXPECT_GT(text_contrast(canvas, word->box), 70.0) << banner.mode;
    const HudText* detail = find_text(frame.texts(), banner.detail);
    ASSERT_NE(detail, nullptr) << banner.detail;
    EXPECT_GT(text_contrast(canvas, detail->box), 70.0) << banner.detail;
  }
}

TEST_F(EpisodeFrameTest, TheLegendExplainsTheGreyCircle) {
  VideoDetection blob;
  blob.pixel = Eigen::Vector2d(300, 200);
  blob.radius_px = 8;
  blob.id = -1;
  const cv::Mat& canvas = frame.draw(hovering(), grey_floor_image(), {blob});
  ASSERT_NE(find_text(frame.texts(), "?"), nullptr);
  const HudText* legend = find_text(frame.texts(), "grey ?: blob not yet identified");
  ASSERT_NE(legend, nullptr);
  EXPECT_TRUE(frame.onboard_rect().contains(legend->box.tl()));
  EXPECT_GT(text_contrast(canvas, legend->box), 70.0);
  EXPECT_NE(find_text(frame.texts(), "red: obstacle"), nullptr);
  EXPECT_NE(find_text(frame.texts(), "green: target"), nullptr);
}

TEST_F(EpisodeFrameTest, TheFrameSaysBallCentreAndClearanceNotObstacleDistance) {
  frame.draw(avoiding(), grey_floor_image(), {});
  EXPECT_NE(find_text(frame.texts(), "ball centre 0.18 m away"), nullptr);
  EXPECT_NE(find_text(frame.texts(), "clearance (hull to nearest ball surface) 0.091 m"), nullptr);
  for (const HudText& t : frame.texts()) EXPECT_EQ(t.text.find("obstacle 0."), std::string::npos) << t.text;
}

}  // namespace
}  // namespace rvs::engine
