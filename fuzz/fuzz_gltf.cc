// libFuzzer target: the glTF / glb / VRM / VRMA loader and, on what loads, the document export
// with the file's own clips (docs/hardening.md, docs/io-gltf.md "Export").
#include <cstddef>
#include <cstdint>

#include "egomap/io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const egomap::LoadOptions options = egomap::fuzz::FuzzLoadOptions();
  egomap::Expected<egomap::Asset> asset =
      egomap::LoadGltf(egomap::Span<const uint8_t>(data, size), options);
  egomap::fuzz::CheckStatus(asset.status());
  if (asset.ok()) {
    egomap::Expected<egomap::ExportedFiles> glb =
        egomap::ExportGltf(*asset, asset->clips, egomap::OutputFormat::kGlb);
    egomap::fuzz::CheckStatus(glb.status());
    egomap::ExportOptions keep;
    keep.keepAnimations = true;
    egomap::Expected<egomap::ExportedFiles> gltf =
        egomap::ExportGltf(*asset, {}, egomap::OutputFormat::kGltf, keep);
    egomap::fuzz::CheckStatus(gltf.status());
  }
  return 0;
}
