add_executable(crushlab main.cpp)
target_link_libraries(crushlab PRIVATE crushlab_sim crushlab_warnings CLI11::CLI11 fmt::fmt OpenMP::OpenMP_CXX)
set_target_properties(crushlab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
