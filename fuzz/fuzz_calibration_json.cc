// libFuzzer target: ParseCalibrationJson (docs/hardening.md).
#include <cstddef>
#include <cstdint>
#include <string>

#include "egomap/body_surface.h"
#include "egomap/io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  egomap::fuzz::CheckStatus(egomap::ParseCalibrationJson(text).status());
  return 0;
}
