// libFuzzer target: LoadAsset's format detection and, for what loads, the whole path to a
// character (humanoid mapping, rest frames, body surface calibration) and one retargeted frame
// onto itself, with every output checked finite (docs/hardening.md).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

#include "egomap/character.h"
#include "egomap/io.h"
#include "egomap/retargeter.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const egomap::LoadOptions options = egomap::fuzz::FuzzLoadOptions();
  egomap::Expected<egomap::Asset> asset =
      egomap::LoadAsset(egomap::Span<const uint8_t>(data, size), options);
  egomap::fuzz::CheckStatus(asset.status());
  if (!asset.ok()) return 0;
  egomap::Expected<egomap::Character> character = egomap::BuildCharacter(*asset);
  egomap::fuzz::CheckStatus(character.status());
  if (!character.ok()) return 0;
  auto retargeter = egomap::Retargeter::Create(*character, *character);
  egomap::fuzz::CheckStatus(retargeter.status());
  if (!retargeter.ok()) return 0;
  std::vector<egomap::Transform> out(character->skeleton.restLocal.size());
  const egomap::Status s =
      (*retargeter)
          ->Retarget(egomap::Span<const egomap::Transform>(character->restLocal),
                     egomap::Span<egomap::Transform>(out));
  egomap::fuzz::CheckStatus(s);
  if (!s.ok()) return 0;
  // "Retargeting never emits NaN or Inf for any input that loaded".
  for (const egomap::Transform& t : out) {
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(t.translation[k])) std::abort();
    for (int k = 0; k < 4; ++k)
      if (!std::isfinite(t.rotation[k])) std::abort();
  }
  return 0;
}
