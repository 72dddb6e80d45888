cmake_minimum_required(VERSION 3.22)
project(wetcd VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# -ffp-contract=off: no fused multiply-add reassociation, so results do not depend on
# what the compiler chose to fuse (bitwise reproducibility across builds of one machine).
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG -march=x86-64-v2 -ffp-contract=off")
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# --- dependencies (Debian bookworm packages) ---------------------------------------------
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
pkg_check_modules(HDF5MPI REQUIRED IMPORTED_TARGET hdf5-openmpi)
pkg_check_modules(EIGEN3 REQUIRED IMPORTED_TARGET eigen3)
find_package(yaml-cpp REQUIRED)
find_package(CGAL REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_package(GTest REQUIRED)

# --- the library ----------------------------------------------------------------------------
file(GLOB_RECURSE WETCD_SOURCES CONFIGURE_DEPENDS src/*.cpp)
list(FILTER WETCD_SOURCES EXCLUDE REGEX "src/app/main.cpp$")
add_library(wetcd_lib STATIC ${WETCD_SOURCES})
target_include_directories(wetcd_lib PUBLIC include ${METIS_INCLUDE_DIR})
target_compile_definitions(wetcd_lib PUBLIC WETCD_VERSION="${PROJECT_VERSION}"
                           WETCD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(wetcd_lib PUBLIC MPI::MPI_CXX PkgConfig::PETSC PkgConfig::HDF5MPI
                      PkgConfig::EIGEN3 yaml-cpp ${METIS_LIBRARY} CGAL::CGAL)

add_executable(wetcd src/app/main.cpp)
target_link_libraries(wetcd PRIVATE wetcd_lib)
set_target_properties(wetcd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# --- tests and benchmarks -------------------------------------------------------------------
enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
