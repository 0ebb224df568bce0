# `cloudcurves serve`: the HTTP server (cpp-httplib from Debian's libcpp-httplib-dev, found with
# pkg-config) and the front end in web/, bundled with esbuild from npm at build time when node and
# `npm ci`'s packages are there (scripts/web.sh), and compiled into the program. Without them the
# program builds all the same and serves a "front end not built" page beside the full API.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(Threads REQUIRED)
find_program(CLOUDCURVES_NODE node DOC "node, to bundle the front end (optional)")

add_executable(cloudcurves_embed_assets embed_assets.cpp)
target_compile_features(cloudcurves_embed_assets PRIVATE cxx_std_17)

set(CLOUDCURVES_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(web_out ${CMAKE_CURRENT_BINARY_DIR}/web)
set(assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/web_assets.cpp)
# Runs every build (esbuild takes well under a second); the generated file changes, and so is
# recompiled, only when the bundle does.
add_custom_target(cloudcurves_web_assets ALL
  COMMAND ${CMAKE_COMMAND} -DNODE=${CLOUDCURVES_NODE} -DWEB_DIR=${CLOUDCURVES_WEB_DIR} -DOUT_DIR=${web_out}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build_web.cmake
  COMMAND cloudcurves_embed_assets ${assets_cpp} ${web_out}
  BYPRODUCTS ${assets_cpp}
  COMMENT "Front end: bundle with esbuild (when available) and embed"
  VERBATIM)

add_library(cloudcurves_server STATIC server.cpp access.cpp connection_guard.cpp request_body.cpp request_form.cpp
  request_log.cpp request_params.cpp curve_store.cpp feature_jobs.cpp feature_backend.cpp feature_progress.cpp
  feature_drawing.cpp served_cloud.cpp cloud_opener.cpp assets.cpp ${assets_cpp})
add_dependencies(cloudcurves_server cloudcurves_web_assets)
target_include_directories(cloudcurves_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cloudcurves_server PUBLIC cloudcurves cloudcurves_app_common
  PRIVATE PkgConfig::HTTPLIB Threads::Threads cloudcurves_warnings)
