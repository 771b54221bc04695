// A tiny application built against an installed egomap (find_package(egomap)): loads two
// characters and retargets the source's rest pose onto the target, which must then stand in its
// own rest: hips at the target's rest hips height above its floor (the root mapping scales the
// source's hips height by the hips ratio, METHOD.md section 6).
// Usage: egomap_consumer source.glb target.glb. Exit 0 and one line on stdout on success.
#include <cmath>
#include <cstdio>
#include <vector>

#include "egomap/character.h"
#include "egomap/io.h"
#include "egomap/retargeter.h"
#include "egomap/skeleton.h"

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
  std::vector<glm::mat4> targetGlobal(targetLocal.size());
  status = egomap::ComputeGlobalMatrices(target->skeleton, targetLocal, targetGlobal);
  if (!status.ok()) {
    std::fprintf(stderr, "%s\n", status.message().c_str());
    return 1;
  }
  const int hips = target->resolvedJoint[egomap::Index(egomap::HumanBone::kHips)];
  const float hipsHeight = egomap::PositionOf(targetGlobal[hips]).y - target->floorY;
  if (!std::isfinite(hipsHeight) || std::fabs(hipsHeight - target->hipsHeight) > 0.01f) {
    std::fprintf(stderr, "retargeted rest hips at %f m, expected the target's rest %f m\n",
                 hipsHeight, target->hipsHeight);
    return 1;
  }
  std::printf("egomap consumer: %d source joints onto %zu target joints, hips at %.3f m\n",
              source->skeleton.jointCount(), targetLocal.size(), hipsHeight);
  return 0;
}
