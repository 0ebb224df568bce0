add_executable(cloudcurves_cli main.cpp)
