# SPDX-License-Identifier: MIT
# A program built on an installed colorsurf: cmake -S . -B build -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.21)
project(colorsurf_consumer LANGUAGES CXX)

find_package(colorsurf 0.1 REQUIRED)

add_executable(consumer main.cpp)
# C++20, the include path and every library colorsurf needs come with the target.
target_link_libraries(consumer PRIVATE colorsurf::colorsurf)
