# core/: what every module shares and none owns — the input error (file, line, key), atomic file
# writes, the one settings reader, seeded random numbers. Depends on no other crushlab module.
add_library(crushlab_core src/error.cpp src/atomic_write.cpp src/number_row.cpp src/run_dir.cpp src/storage_check.cpp src/settings_reader.cpp src/gnuplot.cpp src/coco_rle.cpp)
target_include_directories(crushlab_core PUBLIC include)
target_link_libraries(crushlab_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json yaml-cpp
  PRIVATE crushlab_warnings fmt::fmt OpenMP::OpenMP_CXX)
crushlab_pch(crushlab_core <fmt/format.h>)
