# render/: the headless high-speed camera (OSMesa, OpenGL 4.5 core). Links OSMesa alone for GL:
# never OpenGL::GL/libGL beside it, or GL calls reach do-nothing stubs and frames come out black.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d)

add_library(crushlab_render
  src/camera.cpp
  src/osmesa_context.cpp
  src/scene_renderer.cpp
  src/shaders.cpp
  src/shadow_map.cpp
  src/render_run.cpp
  src/run_parts.cpp
  src/coco_annotations.cpp
  src/flight_scene.cpp
  src/tray_scene.cpp
  src/camera_rig.cpp
  src/sensor.cpp
  src/rock_cells.cpp
  src/scenery.cpp
  src/rigid_settle.cpp
  src/pile_settle.cpp
  src/tray_layout.cpp
)
# voro++ (Debian voro++-dev) ships no CMake or pkg-config file.
find_path(VOROPP_INCLUDE_DIR voro++/voro++.hh REQUIRED)
find_library(VOROPP_LIBRARY voro++ REQUIRED)
target_include_directories(crushlab_render PUBLIC include ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(crushlab_render PRIVATE GL_GLEXT_PROTOTYPES)
target_link_libraries(crushlab_render
  PUBLIC crushlab_sim Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE crushlab_warnings PkgConfig::OSMESA fmt::fmt assimp::assimp ${VOROPP_LIBRARY})
target_include_directories(crushlab_render SYSTEM PRIVATE ${VOROPP_INCLUDE_DIR})
crushlab_pch(crushlab_render <fmt/format.h> <opencv2/core.hpp> <opencv2/imgproc.hpp>)
