#pragma once
// CGAL's data from Debian's libcgal-demo package: scripts/test.sh fetches it with
// scripts/cgal_data.sh and passes its folder in CLOUDCURVES_CGAL_DATA_DIR; the tests that need it
// skip themselves without it.
#include <cstdlib>
#include <fstream>
#include <string>

namespace cloudcurves::test {

// The path of `relative` in that folder, or "" when the variable is unset or the file missing.
inline std::string cgal_data_file(const std::string& relative) {
  const char* dir = std::getenv("CLOUDCURVES_CGAL_DATA_DIR");
  if (dir == nullptr || *dir == '\0') return "";
  const std::string path = std::string(dir) + "/" + relative;
  return std::ifstream(path).good() ? path : "";
}

}  // namespace cloudcurves::test
