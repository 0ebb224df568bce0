// libFuzzer target for the PCD reader: any input either gives a valid, non-empty cloud of finite
// points or throws cloudcurves::Error. Anything else (another exception, a crash, a sanitizer
// report) is a bug. A cloud that reads is also written and read back, which must succeed.
#include <cloudcurves/core/error.h>
#include <cloudcurves/io/cloud_io.h>

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

namespace {

void check(const cloudcurves::Cloud& cloud) {
  if (cloud.empty()) __builtin_trap();
  for (const auto& p : cloud.points)
    if (!p.allFinite()) __builtin_trap();
  try {
    cloud.validate();
  } catch (const cloudcurves::Error&) {
    __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr cloudcurves::CloudFormat kFormat = cloudcurves::CloudFormat::pcd;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size), std::ios::binary);
  cloudcurves::ReadResult result;
  try {
    result = cloudcurves::read_cloud(in, kFormat, "fuzz", {});
  } catch (const cloudcurves::Error&) {
    return 0;
  }
  check(result.cloud);
  // What was read must write and read back to as many points.
  cloudcurves::WriteOptions options;
  options.ascii = size % 2 == 1;  // both encodings, chosen by the input
  std::ostringstream out(std::ios::binary);
  cloudcurves::write_cloud(out, kFormat, result.cloud, options);
  std::istringstream again(out.str(), std::ios::binary);
  const auto back = cloudcurves::read_cloud(again, kFormat, "fuzz-rewritten", {});
  if (back.cloud.size() != result.cloud.size()) __builtin_trap();
  return 0;
}
