# Benchmarks: built with the project, run by hand (see docs/PERFORMANCE.md).
add_executable(bench_nlgs ${CMAKE_CURRENT_SOURCE_DIR}/nlgs_throughput.cpp)
target_link_libraries(bench_nlgs PRIVATE wetcd_lib)
set_target_properties(bench_nlgs PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_executable(bench_checkpoint_io ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_io.cpp)
target_link_libraries(bench_checkpoint_io PRIVATE wetcd_lib)
set_target_properties(bench_checkpoint_io PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
