# A project outside wetcd that uses the installed package (docs/ECOSYSTEM.md): configured by
# tests/outside_project/run.cmake with CMAKE_PREFIX_PATH set to the install prefix.
cmake_minimum_required(VERSION 3.22)
project(wetcd_outside LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(wetcd 0.1 REQUIRED)
add_executable(falling_grains falling_grains.cpp)
target_link_libraries(falling_grains PRIVATE wetcd::wetcd)
target_compile_options(falling_grains PRIVATE -Wall -Wextra)
