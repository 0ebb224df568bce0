// libFuzzer target for the server's request parser (apps/server/request_params.h over
// apps/common): feature parameters, curves, designs and projection requests, the first byte
// choosing which. The property is server_request_check.h's; a break of it is printed and trapped,
// as is a crash or a sanitizer report. Seeds: fuzz/corpus/server_request/.
#include <cstdio>

#include "server_request_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string fault = cloudcurves::fuzz::check_server_request(data, size);
  if (!fault.empty()) {
    std::fprintf(stderr, "server_request_fuzz: %s\n", fault.c_str());
    __builtin_trap();
  }
  return 0;
}
