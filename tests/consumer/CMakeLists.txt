# A project outside cloudcurves that uses its installed package: what a user's CMakeLists.txt
# needs, and nothing from the source tree (tests/consumer/check.sh builds it after cmake --install).
cmake_minimum_required(VERSION 3.21)
project(cloudcurves_consumer LANGUAGES CXX)
find_package(cloudcurves REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE cloudcurves::cloudcurves)
