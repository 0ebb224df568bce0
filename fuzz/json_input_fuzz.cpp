// libFuzzer target: the design and rays request files (`draw --design`, `project --rays`) on
// arbitrary bytes must either parse or throw cloudcurves::Error (JsonError naming the JSON path);
// anything else (a crash, UB, a leak, a nlohmann exception escaping) is a bug. The first byte
// picks the document: even a design, odd rays.
#include <cloudcurves/core/error.h>

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "json_input.h"
#include "requests.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool rays = data[0] & 1;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    const auto in = cloudcurves::app::JsonInput::from_text(text, "fuzz.json");
    if (rays) cloudcurves::app::parse_rays(in, in.member(in.root(), "", "rays"), "/rays");
    else cloudcurves::app::parse_design(in);
  } catch (const cloudcurves::Error&) {
  }
  return 0;
}
