// Lossless export (docs/io-gltf.md "Export"): retarget onto every shipped and third-party
// character, write, reload, and compare the documents: every bufferView's bytes (images,
// compressed data, morph targets), the mesh, material, texture, extension and extras JSON, the
// node names; the new clip reads back with the values written.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include <algorithm>
#include <cmath>
#include <dirent.h>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "egomap/character.h"
#include "egomap/clip_util.h"
#include "egomap/io.h"
#include "egomap/retargeter.h"
#include "io/gltf_internal.h"
#include "test_util.h"

namespace egomap {
namespace {

using json = nlohmann::json;

struct Doc {
  json root;
  std::vector<uint8_t> bin;
};

Doc ParseGlb(const std::vector<uint8_t>& bytes) {
  Doc d;
  gltf::GlbChunks chunks;
  Status st = gltf::SplitGlb(bytes, &chunks);
  EXPECT_TRUE(st.ok()) << st.message();
  d.root = json::parse(chunks.jsonText, nullptr, false);
  d.bin.assign(chunks.bin.begin(), chunks.bin.end());
  return d;
}

// The stored bytes of a bufferView (compressed views give their compressed bytes).
std::vector<uint8_t> ViewBytes(const Doc& d, size_t view) {
  const json& v = d.root["bufferViews"][view];
  const size_t offset = v.value("byteOffset", 0u), length = v["byteLength"].get<size_t>();
  EXPECT_EQ(v["buffer"].get<int>(), 0);
  if (offset + length > d.bin.size()) return {};
  return std::vector<uint8_t>(d.bin.begin() + offset, d.bin.begin() + offset + length);
}

std::vector<std::string> Characters() {
  std::vector<std::string> files;
  for (const std::string& path :
       {test::SourcePath("assets/characters"), test::SharedData("characters")}) {
    DIR* d = opendir(path.c_str());
    if (d == nullptr) continue;
    while (dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (name.size() > 4 && (name.substr(name.size() - 4) == ".glb" ||
                              name.substr(name.size() - 4) == ".vrm"))
        files.push_back(path + "/" + name);
    }
    closedir(d);
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The clip written onto a target: the hand-over-mouth motion retargeted when it is a humanoid,
// else (the fox) its own first clip.
Expected<AnimationClip> ClipFor(const Asset& target, const std::string& name) {
  static const std::vector<uint8_t> motionBytes =
      test::ReadBytes(test::SourcePath("assets/motions/hand_over_mouth.glb"));
  auto motion = LoadAsset(motionBytes);
  if (!motion.ok()) return motion.status();
  auto source = BuildCharacter(*motion);
  if (!source.ok()) return source.status();
  auto character = BuildCharacter(target);
  if (!character.ok()) {
    if (target.clips.empty()) return Status::Error(name + ": not a humanoid and no clip");
    return target.clips[0];
  }
  auto retargeter = Retargeter::Create(*source, *character, {});
  if (!retargeter.ok()) return retargeter.status();
  return (*retargeter)->RetargetClip(motion->clips[0]);
}

TEST(GltfExport, EveryCharacterComesBackWhole) {
  const std::vector<std::string> files = Characters();
  ASSERT_GE(files.size(), 6u);  // at least the shipped characters
  int compared = 0;
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const std::vector<uint8_t> bytes = test::ReadBytes(file);
    LoadOptions load;
    load.name = file;
    Expected<Asset> asset = LoadAsset(bytes, load);
    if (!asset.ok()) {
      // Only a build without meshoptimizer may refuse a file (the VALID avatars).
      EXPECT_NE(asset.message().find("EXT_meshopt_compression"), std::string::npos)
          << asset.message();
      continue;
    }
    Expected<AnimationClip> clip = ClipFor(*asset, file);
    ASSERT_OK(clip);
    const OutputFormat format = asset->format == Format::kVrm ? OutputFormat::kVrm : OutputFormat::kGlb;
    Expected<ExportedFiles> out = ExportGltf(*asset, {*clip}, format);
    ASSERT_OK(out);
    EXPECT_TRUE(out->beside.empty());
    const Doc in = ParseGlb(bytes), written = ParseGlb(out->bytes);

    // Everything but buffers, bufferViews, accessors, nodes and animations is the same JSON.
    for (const char* key : {"asset", "scene", "scenes", "meshes", "materials", "textures",
                            "images", "samplers", "skins", "cameras", "extensions",
                            "extensionsUsed", "extensionsRequired", "extras"})
      EXPECT_EQ(in.root.value(key, json()), written.root.value(key, json())) << key;
    // Every original bufferView keeps its bytes (images, morph targets, compressed streams).
    const json& inViews = in.root["bufferViews"];
    ASSERT_GE(written.root["bufferViews"].size(), inViews.size());
    for (size_t v = 0; v < inViews.size(); ++v) {
      if (inViews[v]["buffer"].get<int>() != 0) continue;  // meshopt fallback: no bytes
      EXPECT_EQ(ViewBytes(in, v), ViewBytes(written, v)) << "bufferView " << v;
    }
    for (size_t a = 0; a < in.root.value("accessors", json::array()).size(); ++a)
      EXPECT_EQ(in.root["accessors"][a], written.root["accessors"][a]) << "accessor " << a;
    // Nodes: the same names, meshes, skins, children, extensions and extras.
    ASSERT_EQ(in.root["nodes"].size(), written.root["nodes"].size());
    for (size_t n = 0; n < in.root["nodes"].size(); ++n) {
      json a = in.root["nodes"][n], b = written.root["nodes"][n];
      for (json* node : {&a, &b})
        for (const char* trs : {"matrix", "translation", "rotation", "scale"}) node->erase(trs);
      EXPECT_EQ(a, b) << "node " << n;
    }
    // One animation: the new clip, read back with its values.
    ASSERT_EQ(written.root["animations"].size(), 1u);
    Expected<Asset> back = LoadAsset(out->bytes);
    ASSERT_OK(back);
    EXPECT_EQ(back->format, asset->format);
    EXPECT_EQ(back->skeleton.names, asset->skeleton.names);
    EXPECT_EQ(back->meshes.size(), asset->meshes.size());
    ASSERT_EQ(back->clips.size(), 1u);
    std::vector<Transform> want(asset->skeleton.jointCount()), got(want.size());
    for (float t : {0.0f, clip->duration * 0.37f, clip->duration}) {
      ASSERT_OK(SampleClip(asset->skeleton, *clip, t, want));
      ASSERT_OK(SampleClip(back->skeleton, back->clips[0], t, got));
      for (size_t j = 0; j < want.size(); ++j) {
        // Skinned mesh nodes are not animated (their transform does not matter).
        if (written.root["nodes"][asset->skeleton.sourceIndex[j]].contains("skin")) continue;
        EXPECT_LT(glm::length(want[j].translation - got[j].translation), 1e-5f) << j;
        EXPECT_GT(std::fabs(glm::dot(want[j].rotation, got[j].rotation)), 1.0f - 1e-6f) << j;
      }
    }
    ++compared;
  }
  EXPECT_GE(compared, 6);
}

// The VALID avatar: images (webp), morph targets and its extensions, counted.
TEST(GltfExport, ValidAvatarKeepsImagesMorphTargetsAndExtensions) {
  EGOMAP_REQUIRE_SHARED_DATA();
  const std::vector<uint8_t> bytes =
      test::ReadBytes(test::SharedData("characters/valid_White_F_2_Busi.glb"));
  Expected<Asset> asset = LoadAsset(bytes);
  if (!asset.ok()) GTEST_SKIP() << asset.message();
  Expected<AnimationClip> clip = ClipFor(*asset, "valid");
  ASSERT_OK(clip);
  Expected<ExportedFiles> out = ExportGltf(*asset, {*clip}, OutputFormat::kGlb);
  ASSERT_OK(out);
  const Doc d = ParseGlb(out->bytes);
  int withTargets = 0;
  for (const json& mesh : d.root["meshes"])
    for (const json& prim : mesh["primitives"]) withTargets += prim.contains("targets");
  EXPECT_EQ(withTargets, 2);  // the two primitives with morph targets of the input
  EXPECT_GT(d.root["images"].size(), 0u);
  const std::string used = d.root["extensionsUsed"].dump();
  for (const char* ext : {"EXT_meshopt_compression", "KHR_mesh_quantization", "EXT_texture_webp"})
    EXPECT_NE(used.find(ext), std::string::npos) << ext;
}

TEST(GltfExport, KeepAnimationsKeepsTheFilesClips) {
  EGOMAP_REQUIRE_SHARED_DATA();
  Expected<Asset> asset = LoadAsset(test::ReadBytes(test::SharedData("characters/khronos_CesiumMan.glb")));
  ASSERT_OK(asset);
  ASSERT_EQ(asset->clips.size(), 1u);
  AnimationClip extra = asset->clips[0];
  extra.name = "copy";
  ExportOptions keep;
  keep.keepAnimations = true;
  Expected<ExportedFiles> kept = ExportGltf(*asset, {extra}, OutputFormat::kGlb, keep);
  ASSERT_OK(kept);
  Expected<Asset> back = LoadAsset(kept->bytes);
  ASSERT_OK(back);
  ASSERT_EQ(back->clips.size(), 2u);
  EXPECT_EQ(back->clips[1].name, "copy");
  Expected<ExportedFiles> replaced = ExportGltf(*asset, {extra}, OutputFormat::kGlb);
  ASSERT_OK(replaced);
  back = LoadAsset(replaced->bytes);
  ASSERT_OK(back);
  ASSERT_EQ(back->clips.size(), 1u);
  EXPECT_EQ(back->clips[0].name, "copy");
}

TEST(GltfExport, GltfOutputWritesItsBufferBeside) {
  EGOMAP_REQUIRE_SHARED_DATA();
  Expected<Asset> asset = LoadAsset(test::ReadBytes(test::SharedData("characters/khronos_CesiumMan.glb")));
  ASSERT_OK(asset);
  ExportOptions options;
  options.bufferUri = "man.bin";
  Expected<ExportedFiles> out = ExportGltf(*asset, asset->clips, OutputFormat::kGltf, options);
  ASSERT_OK(out);
  ASSERT_EQ(out->beside.size(), 1u);
  EXPECT_EQ(out->beside[0].first, "man.bin");
  EXPECT_EQ(ExternalUris(out->bytes), (std::vector<ExternalUri>{{"man.bin", true}}));
  LoadOptions load;
  load.resources = out->beside;
  Expected<Asset> back = LoadAsset(out->bytes, load);
  ASSERT_OK(back);
  EXPECT_EQ(back->skeleton.names, asset->skeleton.names);
  EXPECT_EQ(back->meshes[0].positions, asset->meshes[0].positions);
  // And the .gltf (with its buffer and images) exported again as a .glb packs them in.
  Expected<ExportedFiles> glb = ExportGltf(*back, back->clips, OutputFormat::kGlb);
  ASSERT_OK(glb);
  EXPECT_TRUE(glb->beside.empty());
  Expected<Asset> again = LoadAsset(glb->bytes);
  ASSERT_OK(again);
  EXPECT_EQ(again->meshes[0].positions, asset->meshes[0].positions);
  const Doc d = ParseGlb(glb->bytes);
  EXPECT_EQ(d.root["buffers"].size(), 1u);
  EXPECT_FALSE(d.root["buffers"][0].contains("uri"));
}

TEST(GltfExport, FormatsByExtension) {
  EXPECT_EQ(*OutputFormatForPath("a/b.GLB"), OutputFormat::kGlb);
  EXPECT_EQ(*OutputFormatForPath("x.gltf"), OutputFormat::kGltf);
  EXPECT_EQ(*OutputFormatForPath("x.vrm"), OutputFormat::kVrm);
  EXPECT_EQ(*OutputFormatForPath("x.vrma"), OutputFormat::kVrma);
  EXPECT_EQ(*OutputFormatForPath("x.bvh"), OutputFormat::kBvh);
  Expected<OutputFormat> bad = OutputFormatForPath("out.fbx");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("unknown output extension '.fbx'"), std::string::npos);
  EXPECT_FALSE(OutputFormatForPath("dir.v2/out").ok());
}

TEST(GltfExport, VrmNeedsAVrmTarget) {
  Expected<Asset> asset = LoadAsset(test::ReadBytes(test::SourcePath("assets/characters/child.glb")));
  ASSERT_OK(asset);
  Expected<ExportedFiles> out = ExportGltf(*asset, {}, OutputFormat::kVrm);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.message().find("a .vrm output needs a VRM target"), std::string::npos);
}

TEST(GltfExport, AnimationOnlyHasNoMesh) {
  Expected<Asset> asset = LoadAsset(test::ReadBytes(test::SourcePath("assets/characters/child.glb")));
  ASSERT_OK(asset);
  Expected<AnimationClip> clip = ClipFor(*asset, "child");
  ASSERT_OK(clip);
  ExportOptions options;
  options.animationOnly = true;
  Expected<ExportedFiles> out = ExportGltf(*asset, {*clip}, OutputFormat::kGlb, options);
  ASSERT_OK(out);
  const Doc d = ParseGlb(out->bytes);
  EXPECT_FALSE(d.root.contains("meshes"));
  EXPECT_FALSE(d.root.contains("skins"));
  EXPECT_EQ(d.root["nodes"].size(), static_cast<size_t>(asset->skeleton.jointCount()));
  Expected<Asset> back = LoadAsset(out->bytes);
  ASSERT_OK(back);
  EXPECT_EQ(back->skeleton.names, asset->skeleton.names);
  ASSERT_EQ(back->clips.size(), 1u);
  EXPECT_EQ(back->clips[0].tracks.size(), clip->tracks.size());
}

// VRMA: humanoid bones with identity rest rotations; retargeting a VRM's motion and reading the
// VRMA back gives, bone by bone, world rotation deltas from the rest equal to the clip's.
TEST(GltfExport, VrmaCarriesTheHumanoidMotion) {
  Expected<Asset> asset = LoadAsset(test::ReadBytes(test::SourcePath("assets/characters/child.glb")));
  ASSERT_OK(asset);
  Expected<Character> character = BuildCharacter(*asset);
  ASSERT_OK(character);
  Expected<AnimationClip> clip = ClipFor(*asset, "child");
  ASSERT_OK(clip);
  Expected<std::vector<uint8_t>> vrma = WriteVrma(*character, *clip);
  ASSERT_OK(vrma);
  Expected<Asset> back = LoadAsset(*vrma);
  ASSERT_OK(back);
  EXPECT_EQ(back->format, Format::kVrma);
  ASSERT_TRUE(back->hasHumanoidHint);
  ASSERT_EQ(back->clips.size(), 1u);
  const Skeleton& vs = back->skeleton;
  std::vector<Transform> local(vs.jointCount()), tlocal(character->skeleton.jointCount());
  std::vector<glm::mat4> global(vs.jointCount()), tglobal(tlocal.size());
  const float t = clip->duration * 0.6f;
  ASSERT_OK(SampleClip(vs, back->clips[0], t, local));
  ASSERT_OK(ComputeGlobalMatrices(vs, local, global));
  ASSERT_OK(SampleClip(character->skeleton, *clip, t, tlocal));
  ASSERT_OK(ComputeGlobalMatrices(character->skeleton, tlocal, tglobal));
  int checked = 0;
  for (int b = 0; b < kHumanBoneCount; ++b) {
    const int vj = back->humanoidHint.joint[b], tj = character->humanoid.joint[b];
    if (vj < 0 || tj < 0) continue;
    EXPECT_GT(std::fabs(vs.restLocal[vj].rotation.w), 1.0f - 1e-6f)
        << "rest rotation of " << HumanBoneName(static_cast<HumanBone>(b));
    // The child faces +Z: the VRMA's world rotation is the target's delta from its rest.
    const glm::quat want = RotationOf(tglobal[tj]) * glm::inverse(RotationOf(character->restGlobal[tj]));
    const glm::quat got = RotationOf(global[vj]);
    EXPECT_GT(std::fabs(glm::dot(want, got)), 1.0f - 1e-5f) << HumanBoneName(static_cast<HumanBone>(b));
    ++checked;
  }
  EXPECT_GE(checked, 17);
  const glm::vec3 hipsWant = PositionOf(tglobal[character->humanoid[HumanBone::kHips]]);
  const glm::vec3 hipsGot = PositionOf(global[back->humanoidHint[HumanBone::kHips]]);
  EXPECT_LT(glm::length(hipsWant - hipsGot), 1e-5f);
}


// A player puts VRMA keys on a VRM's T-pose: the same motion written from an A-posed rest (the
// child's arms turned 40 degrees down at the shoulders) gives the same VRMA as from its T-pose.
TEST(GltfExport, VrmaFromAnAPoseRestEqualsTheTPoseOne) {
  Expected<Asset> asset = LoadAsset(test::ReadBytes(test::SourcePath("assets/characters/child.glb")));
  ASSERT_OK(asset);
  Expected<Character> tpose = BuildCharacter(*asset);
  ASSERT_OK(tpose);
  Expected<AnimationClip> clip = ClipFor(*asset, "child");
  ASSERT_OK(clip);
  Character apose = *tpose;
  const Skeleton& skeleton = apose.skeleton;
  for (HumanBone arm : {HumanBone::kLeftUpperArm, HumanBone::kRightUpperArm}) {
    const int root = apose.humanoid[arm];
    const glm::vec3 pivot = PositionOf(apose.restGlobal[root]);
    const float down = arm == HumanBone::kLeftUpperArm ? -0.7f : 0.7f;  // about +Z, facing +Z
    const glm::mat4 turn = glm::translate(glm::mat4(1.0f), pivot) *
                           glm::mat4_cast(glm::angleAxis(down, glm::vec3(0, 0, 1))) *
                           glm::translate(glm::mat4(1.0f), -pivot);
    for (int j = 0; j < skeleton.jointCount(); ++j) {
      int a = j;
      while (a >= 0 && a != root) a = skeleton.parents[a];
      if (a == root) apose.restGlobal[j] = turn * apose.restGlobal[j];
    }
  }
  Expected<std::vector<uint8_t>> fromT = WriteVrma(*tpose, *clip);
  Expected<std::vector<uint8_t>> fromA = WriteVrma(apose, *clip);
  ASSERT_OK(fromT);
  ASSERT_OK(fromA);
  Expected<Asset> backT = LoadAsset(*fromT);
  Expected<Asset> backA = LoadAsset(*fromA);
  ASSERT_OK(backT);
  ASSERT_OK(backA);
  const Skeleton& st = backT->skeleton;
  ASSERT_EQ(st.jointCount(), backA->skeleton.jointCount());
  std::vector<Transform> localT(st.jointCount()), localA(st.jointCount());
  std::vector<glm::mat4> globalT(st.jointCount()), globalA(st.jointCount());
  ASSERT_OK(ComputeGlobalMatrices(st, st.restLocal, globalT));
  ASSERT_OK(ComputeGlobalMatrices(backA->skeleton, backA->skeleton.restLocal, globalA));
  for (int j = 0; j < st.jointCount(); ++j)
    EXPECT_LT(glm::length(PositionOf(globalT[j]) - PositionOf(globalA[j])), 1e-5f)
        << "rest position of " << st.names[j];
  float armKeyTurn = 0.0f;
  for (float share : {0.0f, 0.3f, 0.6f, 0.9f}) {
    const float t = clip->duration * share;
    ASSERT_OK(SampleClip(st, backT->clips[0], t, localT));
    ASSERT_OK(SampleClip(backA->skeleton, backA->clips[0], t, localA));
    ASSERT_OK(ComputeGlobalMatrices(st, localT, globalT));
    ASSERT_OK(ComputeGlobalMatrices(backA->skeleton, localA, globalA));
    for (int j = 0; j < st.jointCount(); ++j) {
      const float dot = std::fabs(glm::dot(RotationOf(globalT[j]), RotationOf(globalA[j])));
      EXPECT_GT(dot, 1.0f - 1e-5f) << st.names[j] << " at " << t << " s";
    }
    const int leftArm = backT->humanoidHint[HumanBone::kLeftUpperArm];
    armKeyTurn = std::max(armKeyTurn, 2.0f * std::acos(std::min(1.0f,
        std::fabs(RotationOf(globalT[leftArm]).w))));
  }
  // The motion moves the arm, so the comparison is not between two identities.
  EXPECT_GT(armKeyTurn, 0.1f);
}

}  // namespace
}  // namespace egomap
