find_package(GTest REQUIRED)
file(GLOB CLOUDCURVES_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(NOT TARGET cloudcurves_server)
  list(FILTER CLOUDCURVES_TEST_SOURCES EXCLUDE REGEX "serve_[a-z_]*test\\.cpp$")
endif()
# Test-only code (analytic shapes, distances to polylines) lives here, not in the library.
add_executable(cloudcurves_tests ${CLOUDCURVES_TEST_SOURCES} support/analytic.cpp support/polyline_distance.cpp)
target_include_directories(cloudcurves_tests PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
find_package(ZLIB REQUIRED)  # the illustration test decodes the PNG it embeds
target_link_libraries(cloudcurves_tests PRIVATE cloudcurves GTest::gtest_main ZLIB::ZLIB cloudcurves_warnings)
if(TARGET cloudcurves_server)
  target_link_libraries(cloudcurves_tests PRIVATE cloudcurves_server PkgConfig::HTTPLIB)
endif()
target_compile_definitions(cloudcurves_tests PRIVATE
  CLOUDCURVES_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  CLOUDCURVES_CLI="$<$<TARGET_EXISTS:cloudcurves_cli>:$<TARGET_FILE:cloudcurves_cli>>")
include(GoogleTest)
gtest_discover_tests(cloudcurves_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
if(TARGET cloudcurves_cli)
  add_dependencies(cloudcurves_tests cloudcurves_cli)
endif()

# Outputs read back by independent tools (ezdxf, librsvg): a shell test per set.
if(TARGET cloudcurves_cli)
  add_test(NAME External.CurvesInOtherTools
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/external/curves_in_other_tools.sh $<TARGET_FILE:cloudcurves_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(External.CurvesInOtherTools PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# End-to-end tests of the web app in headless Chromium (Playwright). They need node, `npm ci` in
# apps/server/web (scripts/web.sh) and /usr/bin/chromium (scripts/deps.sh installs both); without
# them the test reports itself skipped, except under CI=true, where it fails.
# One CTest per file apps/server/web/test/e2e*.mjs (e2e.mjs: web_e2e, e2e_NAME.mjs: web_e2e_NAME);
# test/harness.mjs is what they share.
if(TARGET cloudcurves_cli AND TARGET cloudcurves_server)
  file(GLOB web_e2e_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/server/web/test/e2e*.mjs)
  foreach(file IN LISTS web_e2e_files)
    get_filename_component(stem ${file} NAME_WE)
    string(REPLACE "e2e" "web_e2e" name ${stem})
    if(CLOUDCURVES_NODE)
      add_test(NAME ${name} COMMAND ${CLOUDCURVES_NODE} ${file} $<TARGET_FILE:cloudcurves_cli>)
    else()
      add_test(NAME ${name} COMMAND sh -c "echo '${name} SKIPPED: node not found'; [ -z \"$CI\" ] && exit 77; exit 1")
    endif()
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
  endforeach()
endif()

# The stone tool's illustration from its ground-truth ridges, rendered by librsvg.
add_executable(stone_illustration external/stone_illustration.cpp)
target_include_directories(stone_illustration PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stone_illustration PRIVATE cloudcurves cloudcurves_warnings)
add_test(NAME External.IllustrationInRsvg
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/external/illustration_in_rsvg.sh $<TARGET_FILE:stone_illustration> ${PROJECT_SOURCE_DIR})
set_tests_properties(External.IllustrationInRsvg PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# Every point format read both ways with Open3D where python3-open3d is installed, else skipped
# with the reason; scripts/interop.sh adds CloudCompare and PCL.
if(TARGET cloudcurves_cli)
  add_test(NAME External.FormatsInOpen3D
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/external/formats_in_other_tools.sh $<TARGET_FILE:cloudcurves_cli> ${PROJECT_SOURCE_DIR} open3d)
  set_tests_properties(External.FormatsInOpen3D PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

if(TARGET cloudcurves_cli)
  add_test(NAME External.FeaturesInOtherTools
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/external/features_in_other_tools.sh $<TARGET_FILE:cloudcurves_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(External.FeaturesInOtherTools PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# The repository's account of the method (docs/method.md) holds every section the code cites, no
# file names a path outside the repository or an issue number, and the docs' relative links
# resolve (tests/docs_check.py, standard library only). It needs nothing built: configure, then
# `ctest -R Docs`.
find_program(CLOUDCURVES_PYTHON3 python3)
if(CLOUDCURVES_PYTHON3)
  add_test(NAME Docs.MethodAndCitations
           COMMAND ${CLOUDCURVES_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs_check.py ${PROJECT_SOURCE_DIR})
else()
  add_test(NAME Docs.MethodAndCitations
           COMMAND sh -c "echo 'Docs.MethodAndCitations SKIPPED: python3 not found'; [ -z \"$CI\" ] && exit 77; exit 1")
endif()
set_tests_properties(Docs.MethodAndCitations PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)

# The installed package on its own: cmake --install, then tests/consumer built out of tree with
# find_package(cloudcurves), reading a cloud and projecting a ray.
if(TARGET cloudcurves_cli)
  add_test(NAME Install.ConsumerProject
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check.sh ${PROJECT_BINARY_DIR} $<TARGET_FILE:cloudcurves_cli>)
  set_tests_properties(Install.ConsumerProject PROPERTIES TIMEOUT 600)
endif()
