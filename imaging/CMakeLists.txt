# imaging/: video size-detection with OpenCV. Reads images and camera files only.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d)
# libpng and libjpeg directly: image_file.cpp decodes PNG and JPEG with their warnings as errors.
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
add_library(crushlab_imaging
  src/image_file.cpp
  src/camera_model.cpp
  src/calibration.cpp
  src/sizing.cpp src/imagej_outline.cpp src/polarity.cpp src/split_touching.cpp src/overlay.cpp
  src/velocity.cpp
  src/size_command.cpp
  src/compare.cpp
  src/lab_chain.cpp src/lab_psd.cpp
)
target_include_directories(crushlab_imaging PUBLIC include ${OpenCV_INCLUDE_DIRS})
target_link_libraries(crushlab_imaging
  PUBLIC crushlab_core ${OpenCV_LIBS} nlohmann_json::nlohmann_json
  PRIVATE crushlab_warnings fmt::fmt PNG::PNG JPEG::JPEG)
crushlab_pch(crushlab_imaging <fmt/format.h> <opencv2/core.hpp> <opencv2/imgproc.hpp>)
