# lab/: the sizing algorithms validated against the simulation's exact truth (validate-sizing and its
# sweep). Uses sim, render and imaging; knows nothing of the loop.
add_library(crushlab_lab src/validate_sizing.cpp src/coco_eval.cpp src/score_command.cpp)
target_include_directories(crushlab_lab PUBLIC include)
target_link_libraries(crushlab_lab PUBLIC crushlab_sim crushlab_render crushlab_imaging nlohmann_json::nlohmann_json PRIVATE crushlab_warnings fmt::fmt)
