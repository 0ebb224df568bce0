# Request parsing shared by the CLI and the server (JSON with JSON-path errors, rays, cameras,
# designs). Not part of the installed library, which keeps nlohmann_json private.
find_package(nlohmann_json 3 REQUIRED)
add_library(cloudcurves_app_common STATIC json_input.cpp requests.cpp design_json.cpp)
target_include_directories(cloudcurves_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cloudcurves_app_common PUBLIC cloudcurves nlohmann_json::nlohmann_json PRIVATE cloudcurves_warnings)
