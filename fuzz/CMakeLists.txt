if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "CLOUDCURVES_BUILD_FUZZ needs clang (CXX=clang++)")
endif()
file(GLOB CLOUDCURVES_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(source ${CLOUDCURVES_FUZZ_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE cloudcurves)
endforeach()
# The request-file parser is an app library, not part of cloudcurves: its sources are compiled
# into the fuzzer, so that they get the fuzzer's coverage instrumentation.
find_package(nlohmann_json 3 REQUIRED)
target_sources(json_input_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/apps/common/json_input.cpp
                                       ${PROJECT_SOURCE_DIR}/apps/common/requests.cpp)
target_include_directories(json_input_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/apps/common)
target_link_libraries(json_input_fuzz PRIVATE nlohmann_json::nlohmann_json)

# The server's request parser: its sources are compiled into the target (so they are instrumented
# too), without the HTTP server around them.
if(TARGET server_request_fuzz)
  target_sources(server_request_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/apps/common/json_input.cpp
    ${PROJECT_SOURCE_DIR}/apps/common/requests.cpp ${PROJECT_SOURCE_DIR}/apps/server/request_params.cpp)
  target_include_directories(server_request_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/apps/common ${PROJECT_SOURCE_DIR}/apps/server)
  target_link_libraries(server_request_fuzz PRIVATE nlohmann_json::nlohmann_json)
endif()
