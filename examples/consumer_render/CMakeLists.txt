# A program that renders with treesway's OpenGL library as an installed CMake package.
cmake_minimum_required(VERSION 3.25)
project(treesway_consumer_render LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(treesway 0.1 REQUIRED COMPONENTS render)
add_executable(consumer_render main.cpp)
target_link_libraries(consumer_render PRIVATE treesway::render)
