cmake_minimum_required(VERSION 3.21)  # PROJECT_IS_TOP_LEVEL; Debian 12 has 3.25
project(cloudcurves VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# A project that adds cloudcurves with add_subdirectory or FetchContent gets the library alone;
# the front ends, tests and benches are on by default only when cloudcurves is built by itself.
option(CLOUDCURVES_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(CLOUDCURVES_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(CLOUDCURVES_BUILD_CLI "Build the cloudcurves command-line program" ${PROJECT_IS_TOP_LEVEL})
option(CLOUDCURVES_BUILD_SERVER "Build the web app, `cloudcurves serve` (needs cpp-httplib; the front end also needs node)" ${PROJECT_IS_TOP_LEVEL})
option(CLOUDCURVES_BUILD_PYTHON "Build the Python module cloudcurves._core (needs pybind11; pip install . builds it)" OFF)
option(CLOUDCURVES_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(CLOUDCURVES_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
find_package(OpenMP REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(liblzf REQUIRED)  # PCD binary_compressed (BSD licence)
find_package(ZLIB REQUIRED)    # deflate for the PNG shading of illustrations

# One version: include/cloudcurves/core/version.h must say what project() says.
file(STRINGS ${PROJECT_SOURCE_DIR}/include/cloudcurves/core/version.h CLOUDCURVES_VERSION_LINE REGEX "kVersion = ")
if(NOT CLOUDCURVES_VERSION_LINE MATCHES "\"${PROJECT_VERSION}\"")
  message(FATAL_ERROR "include/cloudcurves/core/version.h (${CLOUDCURVES_VERSION_LINE}) differs from project VERSION ${PROJECT_VERSION}")
endif()

include(GNUInstallDirs)

# Warnings and sanitizers through an interface target, never global flags.
add_library(cloudcurves_warnings INTERFACE)
target_compile_options(cloudcurves_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wno-sign-compare>)
if(CLOUDCURVES_SANITIZE)
  target_compile_options(cloudcurves_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(cloudcurves_warnings INTERFACE -fsanitize=address,undefined)
endif()

file(GLOB_RECURSE CLOUDCURVES_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(cloudcurves ${CLOUDCURVES_SOURCES})
add_library(cloudcurves::cloudcurves ALIAS cloudcurves)
target_compile_features(cloudcurves PUBLIC cxx_std_17)
target_include_directories(cloudcurves
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(cloudcurves
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE nanoflann::nanoflann liblzf::liblzf ZLIB::ZLIB nlohmann_json::nlohmann_json $<BUILD_INTERFACE:cloudcurves_warnings>)
set_target_properties(cloudcurves PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(CLOUDCURVES_BUILD_FUZZ)
  target_compile_options(cloudcurves PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
endif()

if(CLOUDCURVES_BUILD_CLI OR CLOUDCURVES_BUILD_SERVER OR CLOUDCURVES_BUILD_PYTHON)
  add_subdirectory(apps/common)
endif()
if(CLOUDCURVES_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(CLOUDCURVES_BUILD_SERVER)
  add_subdirectory(apps/server)
endif()
if(CLOUDCURVES_BUILD_CLI)
  add_subdirectory(apps/cli)
endif()

if(CLOUDCURVES_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(CLOUDCURVES_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(CLOUDCURVES_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# Install and export so that find_package(cloudcurves) works.
install(TARGETS cloudcurves EXPORT cloudcurvesTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/cloudcurves DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT cloudcurvesTargets NAMESPACE cloudcurves:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cloudcurves)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/cloudcurvesConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cloudcurvesConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cloudcurves)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cloudcurvesConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cloudcurvesConfig.cmake ${PROJECT_BINARY_DIR}/cloudcurvesConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cloudcurves)
