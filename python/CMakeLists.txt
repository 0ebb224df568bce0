# The Python extension module cloudcurves._core (CLOUDCURVES_BUILD_PYTHON; setup.py turns it on
# and copies the module into the package). pybind11 and Python come from Debian
# (pybind11-dev or python3-pybind11, python3-dev); setup.py passes the interpreter it runs under.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)
pybind11_add_module(cloudcurves_python MODULE NO_EXTRAS  # NO_EXTRAS: no LTO, whose serial link takes minutes here
  src/module.cpp src/cloud_bindings.cpp src/projection_bindings.cpp src/curvature_bindings.cpp src/feature_bindings.cpp)
set_target_properties(cloudcurves_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
# src/ for io/cloud_builder.h: Cloud(points) builds its cloud as the readers do.
target_include_directories(cloudcurves_python PRIVATE ${PROJECT_SOURCE_DIR}/src)
# A shared module links the static request parser: position-independent like the library.
set_property(TARGET cloudcurves_app_common PROPERTY POSITION_INDEPENDENT_CODE ON)
target_link_libraries(cloudcurves_python PRIVATE cloudcurves cloudcurves_app_common cloudcurves_warnings)
