# engine/render: the headless EGL RGB-D renderer (EGL and OpenGL are linked in engine/CMakeLists.txt).
target_sources(rvs_engine PRIVATE
  egl_context.cpp
  pinhole_projection.cpp
  render_mesh.cpp
  rgbd_renderer.cpp
)
