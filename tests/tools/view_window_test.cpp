// `rvs view` under a virtual X server (xvfb-run): the window opens, a scripted key push and a
// scripted click throw are made, the screenshot shows a real frame, and the saved scenario replays
// with `rvs run` to the same verdict, collisions, events and byte-identical telemetry.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sys/wait.h>

#include "support/temp_files.hpp"

namespace {
namespace fs = std::filesystem;
using rvs::testing::read_file;

int exit_code(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

bool on_path(const std::string& program) {
  return std::system(("command -v " + program + " > /dev/null 2>&1").c_str()) == 0;
}

nlohmann::json summary(const std::string& dir) { return nlohmann::json::parse(read_file(dir + "/summary.json")); }

TEST(ViewWindow, ScriptedSessionScreenshotAndReplayUnderXvfb) {
  if (!on_path("xvfb-run") || !on_path("xauth")) {
    GTEST_SKIP() << "xvfb-run or xauth is not installed (Debian: xvfb xauth; tools/setup installs both): the window "
                    "test needs a virtual X server";
  }
  const std::string dir = rvs::testing::fresh_temp_dir("rvs_view_test_", "session");
  fs::create_directories(dir);
  const std::string actions = dir + "/actions.json", shot = dir + "/shot.png", saved = dir + "/saved.lua";
  // A push to the right for 0.25 s at 0.5 s, then, at 3.0 s, a click just above the 3D view's
  // centre (the drone, as the chase camera sees it from behind): a ball from beyond it, in front.
  std::ofstream(actions) << R"([{"t": 0.5, "key": "right", "hold": 0.25}, {"t": 3.0, "click": [0.5, 0.47], "speed": 7.4}])";
  // -f: our own authority file, so that xvfb-run has no temporary folder of its own to remove (its
  // cleanup once failed with exit 5 after rvs had finished); -e: the X server's messages.
  const std::string xvfb = "xvfb-run -a -f " + dir + "/Xauthority -e " + dir + "/xvfb.log -s \"-screen 0 1280x800x24\" ";
  const std::string view = xvfb + RVS_BINARY +
                           " view scripts/default.lua --actions " + actions + " --screenshot " + shot +
                           " --save-scenario " + saved + " --exit-after 8 --out " + dir + "/view > " + dir + "/view.log 2>&1";
  const int view_code = exit_code(std::system(view.c_str()));
  ASSERT_TRUE(view_code == 0 || view_code == 1) << "exit " << view_code << "\n" << read_file(dir + "/view.log");

  // The screenshot is the window, drawn: its size, many colours, and a 3D view (the top left
  // 760 x 500 px) that shows the renderer's sky and ground, not a flat or black field.
  const cv::Mat image = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << read_file(dir + "/view.log");
  EXPECT_EQ(image.cols, 1280);
  EXPECT_EQ(image.rows, 800);
  auto distinct_colours = [](const cv::Mat& m) {
    std::set<int> colours;
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x) {
        const cv::Vec3b p = m.at<cv::Vec3b>(y, x);
        colours.insert(p[0] << 16 | p[1] << 8 | p[2]);
      }
    return colours.size();
  };
  const cv::Mat scene = image(cv::Rect(10, 10, 740, 480));
  cv::Scalar mean, stddev;
  cv::meanStdDev(scene, mean, stddev);
  // The renderer's unlit sky and ground checker (RendererSettings' defaults, × 255, BGR).
  auto share_near = [&](const cv::Vec3b& colour) {
    cv::Mat near;
    cv::inRange(scene, cv::Scalar(colour[0] - 3, colour[1] - 3, colour[2] - 3), cv::Scalar(colour[0] + 3, colour[1] + 3, colour[2] + 3), near);
    return cv::countNonZero(near) / static_cast<double>(scene.total());
  };
  const double sky = share_near({191, 171, 158}), dark = share_near({87, 87, 87}), light = share_near({112, 112, 112});
  const std::size_t all = distinct_colours(image);
  std::printf("screenshot: %zu distinct colours; 3D view: sky %.0f %%, ground squares %.0f %% + %.0f %%, stddev %.1f\n", all,
              100 * sky, 100 * dark, 100 * light, stddev[1]);
  EXPECT_GT(all, 300u) << "the scene, the onboard image and the plots have many shades";
  EXPECT_GT(sky, 0.05);
  EXPECT_GT(dark, 0.05);
  EXPECT_GT(light, 0.05);
  EXPECT_GT(stddev[1], 15.0) << "sky and ground differ";

  // The session: both operator actions took effect and are in the saved file.
  const nlohmann::json live = summary(dir + "/view");
  EXPECT_TRUE(live["complete"].get<bool>());
  int operator_throws = 0, operator_pushes = 0;
  for (const auto& e : live["events"]) {
    operator_throws += e["name"] == "operator throw";
    operator_pushes += e["name"] == "operator push";
  }
  EXPECT_EQ(operator_throws, 1);
  EXPECT_EQ(operator_pushes, 3) << "0.25 s held: three 0.1 s pushes";
  const std::string text = read_file(saved);
  EXPECT_NE(text.find("at(3.000, function() throw{"), std::string::npos) << text;
  // The click threw from the far side of the sphere, in front of the drone (it hovers near x = 0.5
  // m, facing +x), and at it: flown past a drone staying put, the ball would hit.
  const std::size_t from = text.find("throw{ from = {");
  ASSERT_NE(from, std::string::npos) << text;
  EXPECT_GT(std::stod(text.substr(from + std::string("throw{ from = {").size())), 2.0) << text;
  int threats = 0;
  for (const auto& t : live["throws"]) {
    threats += t["name"] == "operator throw" && t["undisturbed_miss_m"].get<double>() <= 0.0;
  }
  EXPECT_EQ(threats, 1) << live["throws"].dump();

  // Headless replay: the same outcome.
  const std::string run = std::string(RVS_BINARY) + " run " + saved + " --no-video --out " + dir + "/replay > " + dir +
                          "/replay.log 2>&1";
  const int run_code = exit_code(std::system(run.c_str()));
  EXPECT_EQ(run_code, view_code) << read_file(dir + "/replay.log");
  const nlohmann::json replay = summary(dir + "/replay");
  EXPECT_EQ(replay["passed"], live["passed"]);
  EXPECT_EQ(replay["collisions"].size(), live["collisions"].size());
  EXPECT_EQ(replay["events"].size(), live["events"].size());
  EXPECT_EQ(replay["min_clearance_m"], live["min_clearance_m"]);
  EXPECT_EQ(read_file(dir + "/replay/telemetry.csv"), read_file(dir + "/view/telemetry.csv"));
  std::printf("session: %s, %zu collisions, min clearance %.4f m\n", live["passed"].get<bool>() ? "passed" : "failed",
              live["collisions"].size(), live["min_clearance_m"].get<double>());
}

TEST(ViewWindow, WithoutADisplaySaysSoAndExits3) {
  const std::string dir = rvs::testing::fresh_temp_dir("rvs_view_test_", "nodisplay");
  fs::create_directories(dir);
  const std::string cmd = std::string("env -u DISPLAY -u WAYLAND_DISPLAY ") + RVS_BINARY + " view scripts/default.lua --out " +
                          dir + " > " + dir + "/log 2>&1";
  EXPECT_EQ(exit_code(std::system(cmd.c_str())), 3);
  EXPECT_NE(read_file(dir + "/log").find("xvfb-run"), std::string::npos) << read_file(dir + "/log");
}

TEST(ViewWindow, ABadScriptExits2BeforeAnyWindow) {
  const std::string dir = rvs::testing::fresh_temp_dir("rvs_view_test_", "bad");
  fs::create_directories(dir);
  std::ofstream(dir + "/bad.lua") << "scenario{ duration = -1 }\n";
  const std::string cmd = std::string("env -u DISPLAY ") + RVS_BINARY + " view " + dir + "/bad.lua > " + dir + "/log 2>&1";
  EXPECT_EQ(exit_code(std::system(cmd.c_str())), 2) << read_file(dir + "/log");
  EXPECT_NE(read_file(dir + "/log").find("bad.lua"), std::string::npos) << read_file(dir + "/log");
}

TEST(ViewWindow, ABadActionsFileExits2NamingTheAction) {
  const std::string dir = rvs::testing::fresh_temp_dir("rvs_view_test_", "bad_actions");
  fs::create_directories(dir);
  std::ofstream(dir + "/a.json") << R"([{"t": 1, "click": [0.5, 0.5]}, {"t": 2, "key": "right", "hold": "long"}])";
  const std::string cmd = std::string("env -u DISPLAY ") + RVS_BINARY + " view scripts/default.lua --actions " + dir +
                          "/a.json --out " + dir + " > " + dir + "/log 2>&1";
  EXPECT_EQ(exit_code(std::system(cmd.c_str())), 2) << read_file(dir + "/log");
  EXPECT_NE(read_file(dir + "/log").find("action 2: \"hold\""), std::string::npos) << read_file(dir + "/log");
}

}  // namespace
