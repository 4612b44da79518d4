# A project that uses installed meshprep libraries:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<meshprep prefix> && cmake --build build
cmake_minimum_required(VERSION 3.22)
project(meshprep_library_example LANGUAGES CXX)

find_package(meshprep 0.1 REQUIRED)  # brings C++20 with its targets

add_executable(remesh_report main.cpp)
target_link_libraries(remesh_report PRIVATE meshprep::pipeline meshprep::io)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(remesh_report PRIVATE -Wall -Wextra -Wshadow -pedantic)
endif()
