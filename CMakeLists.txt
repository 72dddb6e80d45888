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
# AddressSanitizer and UndefinedBehaviorSanitizer for everything built here (scripts/sanitize.sh,
# docs/ECOSYSTEM.md): any undefined behaviour stops the program (no recovery).
option(WETCD_SANITIZE "Build with -fsanitize=address,undefined (scripts/sanitize.sh)" OFF)
set(WETCD_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
if(WETCD_SANITIZE)
  add_compile_options(${WETCD_SANITIZE_FLAGS})
  add_link_options(${WETCD_SANITIZE_FLAGS})
endif()

# --- dependencies (Debian bookworm packages) ---------------------------------------------
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
pkg_check_modules(HDF5MPI REQUIRED IMPORTED_TARGET hdf5-openmpi)
pkg_check_modules(EIGEN3 REQUIRED IMPORTED_TARGET eigen3)
find_package(yaml-cpp REQUIRED)
find_package(CGAL REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
# METIS has no CMake package: an imported target, which cmake/wetcdConfig.cmake.in defines the
# same way for projects that link the installed library.
add_library(wetcd::metis UNKNOWN IMPORTED)
set_target_properties(wetcd::metis PROPERTIES IMPORTED_LOCATION ${METIS_LIBRARY}
                      INTERFACE_INCLUDE_DIRECTORIES ${METIS_INCLUDE_DIR})
find_package(GTest REQUIRED)

# libFuzzer targets of the input readers (tests/fuzz/, scripts/fuzz.sh): a build folder of its
# own (build-fuzz/, clang++-14) that compiles only the sources the readers need, so it is quick.
option(WETCD_FUZZ "Build only the libFuzzer targets (clang, -fsanitize=fuzzer,address,undefined)" OFF)
if(WETCD_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()

# --- the library ----------------------------------------------------------------------------
# Everything but main.cpp is the library libwetcd.a (target wetcd_lib, exported as wetcd::wetcd);
# the executable, the unit tests, the benchmarks and outside projects link it.
file(GLOB_RECURSE WETCD_SOURCES CONFIGURE_DEPENDS src/*.cpp)
list(FILTER WETCD_SOURCES EXCLUDE REGEX "src/app/main.cpp$")
add_library(wetcd_lib STATIC ${WETCD_SOURCES})
set_target_properties(wetcd_lib PROPERTIES OUTPUT_NAME wetcd EXPORT_NAME wetcd)
target_compile_features(wetcd_lib PUBLIC cxx_std_20)  # the headers are C++20 (std::span)
target_include_directories(wetcd_lib PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The version and the source tree (the default bridge table data/bridge_table.h5) are the
# library's own business, and of the programs built beside it; outside projects do not see them.
set(WETCD_BUILD_DEFINITIONS WETCD_VERSION="${PROJECT_VERSION}" WETCD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(wetcd_lib PRIVATE ${WETCD_BUILD_DEFINITIONS})
target_link_libraries(wetcd_lib PUBLIC MPI::MPI_CXX PkgConfig::PETSC PkgConfig::HDF5MPI
                      PkgConfig::EIGEN3 yaml-cpp wetcd::metis CGAL::CGAL)
if(WETCD_SANITIZE)
  target_link_options(wetcd_lib INTERFACE ${WETCD_SANITIZE_FLAGS})  # what links a sanitized libwetcd.a
endif()

add_executable(wetcd src/app/main.cpp)
target_compile_definitions(wetcd PRIVATE ${WETCD_BUILD_DEFINITIONS})
target_link_libraries(wetcd PRIVATE wetcd_lib)
set_target_properties(wetcd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR} EXPORT_NAME cli
                      INSTALL_RPATH_USE_LINK_PATH TRUE)  # the installed wetcd finds PETSc where it was linked

# --- install: cmake --install build --prefix P (docs/ECOSYSTEM.md) ---------------------------
# P/bin/wetcd, P/lib/libwetcd.a, P/include/wetcd/..., P/lib/cmake/wetcd/ (find_package(wetcd),
# targets wetcd::wetcd and wetcd::cli), P/lib/pkgconfig/wetcd.pc, P/share/wetcd/bridge_table.h5.
install(TARGETS wetcd_lib wetcd EXPORT wetcdTargets
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/wetcd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES data/bridge_table.h5 DESTINATION ${CMAKE_INSTALL_DATADIR}/wetcd)
set(WETCD_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/wetcd)
install(EXPORT wetcdTargets NAMESPACE wetcd:: DESTINATION ${WETCD_CMAKE_DIR})
configure_package_config_file(cmake/wetcdConfig.cmake.in ${PROJECT_BINARY_DIR}/wetcdConfig.cmake
                              INSTALL_DESTINATION ${WETCD_CMAKE_DIR}
                              PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/wetcdConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/wetcdConfig.cmake ${PROJECT_BINARY_DIR}/wetcdConfigVersion.cmake
        DESTINATION ${WETCD_CMAKE_DIR})
# pkg-config: the prefix is found from the .pc file's own place (pcfiledir), so the file is
# right wherever `cmake --install --prefix` puts the tree.
get_filename_component(WETCD_METIS_LIBDIR ${METIS_LIBRARY} DIRECTORY)
file(RELATIVE_PATH WETCD_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(cmake/wetcd.pc.in ${PROJECT_BINARY_DIR}/wetcd.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/wetcd.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# --- tests and benchmarks -------------------------------------------------------------------
enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
