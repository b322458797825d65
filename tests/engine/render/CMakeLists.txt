# Renderer tests: the projection and mesh preparation on the CPU, then real EGL frames of the
# tennis ball checked against cv::projectPoints and ray–sphere depth.
find_package(OpenCV 4 REQUIRED COMPONENTS calib3d)
rvs_add_test(NAME render_test
  SOURCES pinhole_projection_test.cpp render_mesh_test.cpp rgbd_renderer_test.cpp
  LIBS rvs_engine opencv_calib3d
  LABELS unit)
