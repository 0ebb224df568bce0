// libFuzzer target: the mesh reader (OFF and OBJ faces) on arbitrary bytes must either read a
// mesh or throw cloudcurves::Error; anything else (a crash, UB, a leak, another exception) is a
// bug. The first byte picks the format.
#include <cloudcurves/core/error.h>
#include <cloudcurves/io/mesh_io.h>

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const auto format = (data[0] & 1) ? cloudcurves::CloudFormat::obj : cloudcurves::CloudFormat::off;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  try {
    cloudcurves::read_triangle_mesh(in, format, "fuzz");
  } catch (const cloudcurves::Error&) {
  }
  return 0;
}
