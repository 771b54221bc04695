// libFuzzer target: the glTF / glb / VRM / VRMA loader (docs/hardening.md).
#include <cstddef>
#include <cstdint>

#include "egomap/io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const egomap::LoadOptions options = egomap::fuzz::FuzzLoadOptions();
  egomap::Expected<egomap::Asset> asset =
      egomap::LoadGltf(egomap::Span<const uint8_t>(data, size), options);
  egomap::fuzz::CheckStatus(asset.status());
  return 0;
}
