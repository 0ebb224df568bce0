#pragma once
// The library's version, as project(cloudcurves VERSION ...) in CMakeLists.txt says (CMake
// refuses to configure when the two differ). The server's /api/info reports it.

namespace cloudcurves {

inline constexpr const char* kVersion = "0.1.0";

}  // namespace cloudcurves
