// Every shipped asset as bytes: measurements JSON, character .glb, motion .glb + .bvh.
// `egomap assets --out assets` writes them; tests/assets_test.cc regenerates and compares.
#include <string>
#include <vector>

#include "egomap/generator.h"
#include "egomap/io.h"

namespace egomap {

Expected<std::vector<GeneratedFile>> GenerateAllAssets() {
  std::vector<GeneratedFile> files;
  WriteOptions writeOptions;
  writeOptions.generator = "egomap character generator";
  Asset performer;
  bool havePerformer = false;
  for (const ShippedCharacter& c : ShippedCharacters()) {
    const std::string json = WriteMeasurementsJson(c.measurements);
    files.push_back(
        {"measurements/" + c.name + ".json", std::vector<uint8_t>(json.begin(), json.end())});
    Expected<Asset> asset = GenerateCharacter(c.measurements, GeneratorOptions{c.name});
    if (!asset.ok()) return Status::Error("character '" + c.name + "': " + asset.message());
    Expected<std::vector<uint8_t>> glb = WriteGlb(*asset, {}, writeOptions);
    if (!glb.ok()) return Status::Error("character '" + c.name + "': " + glb.message());
    files.push_back({"characters/" + c.name + ".glb", std::move(*glb)});
    if (c.name == "performer") {
      performer = std::move(*asset);
      havePerformer = true;
    }
  }
  if (!havePerformer) return Status::Error("the shipped characters have no performer");
  Expected<std::vector<GeneratedMotion>> motions = GenerateMotions(performer);
  if (!motions.ok()) return motions.status();
  // BVH holds the joints only: the "body" mesh node (the last node) is left out.
  Skeleton joints = performer.skeleton;
  const int body = joints.FindJoint("body");
  if (body == joints.jointCount() - 1) {
    joints.names.pop_back();
    joints.parents.pop_back();
    joints.restLocal.pop_back();
    joints.sourceIndex.pop_back();
  }
  for (const GeneratedMotion& motion : *motions) {
    Expected<std::vector<uint8_t>> glb = WriteGlb(performer, {motion.clip}, writeOptions);
    if (!glb.ok()) return Status::Error("motion '" + motion.name + "': " + glb.message());
    files.push_back({"motions/" + motion.name + ".glb", std::move(*glb)});
    Expected<std::string> bvh = WriteBvh(joints, motion.clip, 0.01f);
    if (!bvh.ok()) return Status::Error("motion '" + motion.name + "' BVH: " + bvh.message());
    files.push_back(
        {"motions/" + motion.name + ".bvh", std::vector<uint8_t>(bvh->begin(), bvh->end())});
  }
  return files;
}

}  // namespace egomap
