// libFuzzer target: the OBJ reader on arbitrary bytes must either read a cloud or throw
// cloudcurves::Error; anything else (a crash, UB, a leak, another exception) is a bug.
#include <cloudcurves/core/error.h>
#include <cloudcurves/io/cloud_io.h>

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    cloudcurves::read_cloud(in, cloudcurves::CloudFormat::obj, "fuzz", {});
  } catch (const cloudcurves::Error&) {
  }
  return 0;
}
