# Build-time step of apps/server: bundles web/ into OUT_DIR with esbuild when node and the npm
# packages (scripts/web.sh: npm ci) are there; otherwise empties OUT_DIR, and the program embeds
# no front end (it then serves its "front end not built" page).
# cmake -DNODE=... -DWEB_DIR=... -DOUT_DIR=... -P build_web.cmake
if(NODE AND EXISTS "${WEB_DIR}/node_modules/esbuild/package.json" AND EXISTS "${WEB_DIR}/node_modules/three/package.json")
  execute_process(COMMAND "${NODE}" "${WEB_DIR}/build.mjs" "${OUT_DIR}" RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "front end: the esbuild bundle failed (exit ${rc})")
  endif()
else()
  if(NOT NODE)
    set(why "node was not found")
  else()
    set(why "the npm packages are not installed (run: bash scripts/web.sh)")
  endif()
  message(STATUS "front end not built: ${why}; the server will serve a placeholder page")
  file(REMOVE_RECURSE "${OUT_DIR}")
endif()
