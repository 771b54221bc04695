// A tiny application built against an installed egomap (find_package(egomap)): loads two
// characters, retargets the source's rest pose onto the target and checks the result is finite.
// Usage: egomap_consumer source.glb target.glb. Exit 0 and one line on stdout on success.
#include <cmath>
#include <cstdio>
#include <vector>

#include "egomap/character.h"
#include "egomap/io.h"
#include "egomap/retargeter.h"

namespace {

egomap::Expected<egomap::Character> LoadCharacter(const char* path) {
  auto bytes = egomap::ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  auto asset = egomap::LoadAsset(egomap::Span<const uint8_t>(bytes->data(), bytes->size()));
  if (!asset.ok()) return asset.status();
  egomap::CharacterOptions options;
  options.name = path;
  return egomap::BuildCharacter(*asset, options);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: egomap_consumer source.glb target.glb\n");
    return 2;
  }
  auto source = LoadCharacter(argv[1]);
  auto target = LoadCharacter(argv[2]);
  if (!source.ok() || !target.ok()) {
    std::fprintf(stderr, "%s\n", (!source.ok() ? source.message() : target.message()).c_str());
    return 1;
  }
  auto retargeter = egomap::Retargeter::Create(*source, *target);
  if (!retargeter.ok()) {
    std::fprintf(stderr, "%s\n", retargeter.status().message().c_str());
    return 1;
  }
  std::vector<egomap::Transform> targetLocal(target->skeleton.jointCount());
  egomap::Status status = (*retargeter)->Retarget(source->restLocal, targetLocal);
  if (!status.ok()) {
    std::fprintf(stderr, "%s\n", status.message().c_str());
    return 1;
  }
  for (const egomap::Transform& t : targetLocal) {
    if (!std::isfinite(t.rotation.w) || !std::isfinite(t.translation.y)) {
      std::fprintf(stderr, "non-finite retargeted pose\n");
      return 1;
    }
  }
  std::printf("egomap consumer: retargeted %zu source joints onto %zu target joints\n",
              static_cast<size_t>(source->skeleton.jointCount()), targetLocal.size());
  return 0;
}
