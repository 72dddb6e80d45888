# Benchmarks: built with the project, run by hand (see docs/PERFORMANCE.md).
add_executable(bench_nlgs ${CMAKE_CURRENT_SOURCE_DIR}/nlgs_throughput.cpp)
target_link_libraries(bench_nlgs PRIVATE wetcd_lib)
set_target_properties(bench_nlgs PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_executable(bench_checkpoint_io ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_io.cpp)
target_link_libraries(bench_checkpoint_io PRIVATE wetcd_lib)
set_target_properties(bench_checkpoint_io PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# Pore pressure solve (CG + BoomerAMG vs GAMG) on random Delaunay graphs (docs/PRESSURE_SOLVER.md).
add_executable(bench_pressure_solve ${CMAKE_CURRENT_SOURCE_DIR}/pressure_solve.cpp)
target_link_libraries(bench_pressure_solve PRIVATE wetcd_lib CGAL::CGAL)
set_target_properties(bench_pressure_solve PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_executable(bench_pore_network ${CMAKE_CURRENT_SOURCE_DIR}/pore_network.cpp)
target_link_libraries(bench_pore_network PRIVATE wetcd_lib)
set_target_properties(bench_pore_network PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
