# A downstream project: find_package(palace) must give palace::palace and the components.
cmake_minimum_required(VERSION 3.25)
project(palace_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(palace 0.1 REQUIRED)
add_executable(palace_consumer main.cpp)
target_link_libraries(palace_consumer PRIVATE palace::palace palace::core palace::calib)
