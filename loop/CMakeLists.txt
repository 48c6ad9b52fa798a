# loop/: the model against measurements. Uses sim, render and imaging.
add_library(crushlab_loop src/measured.cpp src/measurement_effects.cpp src/loop_model.cpp src/model_loop.cpp src/loop_engine.cpp src/loop_material.cpp src/loop_elements.cpp src/loop_design.cpp src/loop_select.cpp src/loop_report.cpp src/loop_verdict.cpp src/loop_fitted.cpp src/loop_null.cpp src/loop_bootstrap.cpp src/loop_joint.cpp src/emulator.cpp src/synth_lab.cpp)
target_include_directories(crushlab_loop PUBLIC include)
target_link_libraries(crushlab_loop PUBLIC crushlab_sim crushlab_render crushlab_imaging nlohmann_json::nlohmann_json PRIVATE crushlab_warnings fmt::fmt yaml-cpp Eigen3::Eigen NLopt::nlopt)
crushlab_pch(crushlab_loop <fmt/format.h> <opencv2/core.hpp>)
