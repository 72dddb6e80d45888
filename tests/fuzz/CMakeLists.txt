# libFuzzer targets (scripts/fuzz.sh, docs/ECOSYSTEM.md "Fuzzing"). Configured by the top level
# only with WETCD_FUZZ=ON, in place of everything else: the targets need the scene reader and the
# state-file reader, a fraction of libwetcd, so only those sources are compiled here.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "WETCD_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
endif()
set(WETCD_FUZZ_SANITIZERS address,undefined)
# -O1: quicker to compile than the Release flags, and fast enough per execution.
set(WETCD_FUZZ_COMMON -O1 -g -fno-sanitize-recover=all -fno-omit-frame-pointer)
set(SRC ${PROJECT_SOURCE_DIR}/src)
add_library(wetcd_fuzz_readers STATIC
  ${SRC}/scene/scene.cpp ${SRC}/scene/parameter_table.cpp ${SRC}/scene/protocol.cpp
  ${SRC}/liquid/model_registry.cpp ${SRC}/liquid/pendular/pendular_keys.cpp
  ${SRC}/liquid/pendular/redistribution.cpp ${SRC}/liquid/pressure/pressure_keys.cpp
  ${SRC}/liquid/funicular/funicular_keys.cpp ${SRC}/liquid/bridge_table.cpp ${SRC}/liquid/young_laplace.cpp
  ${SRC}/app/wall_controls.cpp ${SRC}/app/wall_controls/strain_rate.cpp ${SRC}/core/wall_box.cpp ${SRC}/core/memory.cpp
  ${SRC}/contact/wall_shapes.cpp ${SRC}/contact/wall_shapes/plane.cpp ${SRC}/contact/wall_shapes/cylinder.cpp
  ${SRC}/core/particles.cpp
  ${SRC}/io/state_file.cpp ${SRC}/io/hdf5_handle.cpp ${SRC}/io/atomic_file.cpp
  ${SRC}/parallel/communicator.cpp ${SRC}/parallel/mpi_io.cpp ${SRC}/parallel/mpi_scope.cpp
  model_stubs.cpp)
target_include_directories(wetcd_fuzz_readers PUBLIC ${PROJECT_SOURCE_DIR}/include)
# (the top level returns before it sets WETCD_BUILD_DEFINITIONS)
target_compile_definitions(wetcd_fuzz_readers PRIVATE WETCD_VERSION="${PROJECT_VERSION}" WETCD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# fuzzer-no-link: coverage instrumentation for the library, libFuzzer's main only in the targets.
target_compile_options(wetcd_fuzz_readers PUBLIC -fsanitize=fuzzer-no-link,${WETCD_FUZZ_SANITIZERS} ${WETCD_FUZZ_COMMON})
# (PETSc and CGAL for the headers of the models, which the registry includes)
target_link_libraries(wetcd_fuzz_readers PUBLIC MPI::MPI_CXX PkgConfig::PETSC PkgConfig::HDF5MPI PkgConfig::EIGEN3 yaml-cpp CGAL::CGAL)

# The harness once for the four targets.
add_library(wetcd_fuzz_harness STATIC fuzz_harness.cpp fuzz_support.cpp)
target_link_libraries(wetcd_fuzz_harness PUBLIC wetcd_fuzz_readers)

foreach(target fuzz_scene fuzz_set fuzz_particles fuzz_checkpoint)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,${WETCD_FUZZ_SANITIZERS} ${WETCD_FUZZ_COMMON})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,${WETCD_FUZZ_SANITIZERS})
  target_link_libraries(${target} PRIVATE wetcd_fuzz_harness)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endforeach()
