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

# The server's request parser: its sources are compiled into the target (so they are instrumented
# too), without the HTTP server around them.
if(TARGET server_request_fuzz)
  target_sources(server_request_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/apps/common/json_input.cpp
    ${PROJECT_SOURCE_DIR}/apps/common/requests.cpp ${PROJECT_SOURCE_DIR}/apps/server/request_params.cpp)
  target_include_directories(server_request_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/apps/common ${PROJECT_SOURCE_DIR}/apps/server)
  target_link_libraries(server_request_fuzz PRIVATE nlohmann_json::nlohmann_json)
endif()
