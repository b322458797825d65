# rvs view: the operator window. The recording and replay part (rvs_operator) needs no display and
# is tested headless; the window (rvs_view) links GLFW and Debian's Dear ImGui, whose GLFW and
# OpenGL 3 backends are compiled into libimgui.a. Linking needs no display; only opening one does.
find_package(glfw3 3.3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(OpenGL REQUIRED COMPONENTS OpenGL)
find_package(nlohmann_json REQUIRED)

add_library(rvs_operator STATIC operator_session.cpp)
target_include_directories(rvs_operator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rvs_operator PUBLIC rvs_engine)
rvs_target_defaults(rvs_operator)

add_library(rvs_view STATIC view_window.cpp scripted_actions.cpp)
target_include_directories(rvs_view PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# ImGui's headers are third-party: SYSTEM, so that -Werror applies to our code only.
target_include_directories(rvs_view SYSTEM PRIVATE ${IMGUI_INCLUDE_DIRS})
target_link_libraries(rvs_view PUBLIC rvs_operator PRIVATE PkgConfig::IMGUI glfw OpenGL::OpenGL
  nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
rvs_target_defaults(rvs_view)
