// Numerical robustness of the retargeter (docs/hardening.md): for every character that
// loads (assets/ and ../shared/data) as source and target, extreme poses (full limb extension,
// elbows and knees folded so capsule axes coincide, random rotations), a degenerate surface
// (every trunk vertex on its anchor joint: zero-area triangles, joints exactly on the surface)
// never give NaN or Inf; 100 000 frames leave the heap where it was.
#include <gtest/gtest.h>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "egomap/character.h"
#include "egomap/io.h"
#include "egomap/retargeter.h"
#include "test_util.h"

namespace egomap {
namespace {

namespace fs = std::filesystem;

struct Loaded {
  std::string name;
  Asset asset;
  Character character;
};

std::vector<std::string> Files(const std::string& dir, const std::vector<std::string>& exts) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    for (const std::string& x : exts)
      if (ext == x) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Every character file that loads and builds (the others are the loaders' business).
const std::vector<Loaded>& Characters() {
  static const std::vector<Loaded>* all = [] {
    auto* v = new std::vector<Loaded>();
    std::vector<std::string> paths = Files(test::SourcePath("assets/characters"), {".glb", ".vrm"});
    if (test::HaveSharedData()) {
      for (const std::string& p : Files(test::SharedData("characters"), {".glb", ".vrm", ".bvh"}))
        paths.push_back(p);
    }
    for (const std::string& p : paths) {
      const std::vector<uint8_t> bytes = test::ReadBytes(p);
      Expected<Asset> a = LoadAsset(Span<const uint8_t>(bytes.data(), bytes.size()));
      if (!a.ok()) continue;
      Expected<Character> c = BuildCharacter(*a);
      if (!c.ok()) continue;
      v->push_back({fs::path(p).filename().string(), std::move(a.value()), std::move(c.value())});
    }
    return v;
  }();
  return *all;
}

bool Finite(const Transform& t) {
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(t.translation[k]) || !std::isfinite(t.scale[k])) return false;
  for (int k = 0; k < 4; ++k)
    if (!std::isfinite(t.rotation[k])) return false;
  return true;
}

// Sets the local rotation of a humanoid bone (when the character has it).
void Rotate(const Character& c, HumanBone bone, const glm::quat& q, std::vector<Transform>* pose) {
  const int j = c.humanoid[bone];
  if (j >= 0) (*pose)[j].rotation = (*pose)[j].rotation * q;
}

// Source poses: rest (limbs at full extension in a T/A pose), elbows and knees folded back on
// themselves by 180 degrees (lower and upper capsule axes coincide), arms folded across the chest
// (hands on the trunk), then random rotations on every joint.
std::vector<std::vector<Transform>> ExtremePoses(const Character& c, int randomCount) {
  std::vector<std::vector<Transform>> poses;
  poses.push_back(c.restLocal);
  const float pi = 3.14159265f;
  for (const glm::vec3& axis : {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)}) {
    std::vector<Transform> folded = c.restLocal;
    const glm::quat q = glm::angleAxis(pi, axis);
    for (HumanBone b : {HumanBone::kLeftLowerArm, HumanBone::kRightLowerArm,
                        HumanBone::kLeftLowerLeg, HumanBone::kRightLowerLeg})
      Rotate(c, b, q, &folded);
    poses.push_back(folded);
    std::vector<Transform> crossed = c.restLocal;
    for (HumanBone b : {HumanBone::kLeftUpperArm, HumanBone::kRightUpperArm})
      Rotate(c, b, glm::angleAxis(0.5f * pi, axis), &crossed);
    for (HumanBone b : {HumanBone::kLeftLowerArm, HumanBone::kRightLowerArm})
      Rotate(c, b, glm::angleAxis(0.75f * pi, axis), &crossed);
    poses.push_back(crossed);
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int i = 0; i < randomCount; ++i) {
    std::vector<Transform> p = c.restLocal;
    for (Transform& t : p) {
      glm::quat q(u(rng), u(rng), u(rng), u(rng));
      if (glm::length(q) < 1e-3f) continue;
      t.rotation = glm::normalize(q);
    }
    poses.push_back(p);
  }
  return poses;
}

void ExpectFinite(const Character& source, const Character& target, const std::string& what,
                  int randomCount) {
  for (RetargetMode mode : {RetargetMode::kEgocentric, RetargetMode::kBaseline}) {
    RetargetOptions options;
    options.mode = mode;
    Expected<std::unique_ptr<Retargeter>> r = Retargeter::Create(source, target, options);
    ASSERT_TRUE(r.ok()) << what << ": " << r.message();
    std::vector<Transform> out(target.skeleton.restLocal.size());
    const std::vector<std::vector<Transform>> poses = ExtremePoses(source, randomCount);
    for (size_t p = 0; p < poses.size(); ++p) {
      ASSERT_OK((*r)->Retarget(Span<const Transform>(poses[p]), Span<Transform>(out)));
      for (size_t j = 0; j < out.size(); ++j)
        ASSERT_TRUE(Finite(out[j])) << what << " (" << RetargetModeName(mode) << "), pose " << p
                                    << ", joint " << target.skeleton.names[j];
    }
  }
}

TEST(Robustness, EveryLoadablePairRetargetsFinite) {
  const std::vector<Loaded>& all = Characters();
  ASSERT_GE(all.size(), 2u) << "need at least two characters (assets/characters)";
  for (const Loaded& s : all)
    for (const Loaded& t : all) ExpectFinite(s.character, t.character, s.name + " -> " + t.name, 2);
}

TEST(Robustness, EveryLoadableMotionRetargetsFinite) {
  // Every motion file that loads and maps, a few frames of its first clip onto every character.
  std::vector<std::string> paths = Files(test::SourcePath("assets/motions"), {".glb", ".bvh"});
  if (test::HaveSharedData())
    for (const std::string& p : Files(test::SharedData("motions"), {".bvh", ".vrma"}))
      paths.push_back(p);
  int checked = 0;
  for (const std::string& p : paths) {
    const std::vector<uint8_t> bytes = test::ReadBytes(p);
    Expected<Asset> a = LoadAsset(Span<const uint8_t>(bytes.data(), bytes.size()));
    if (!a.ok() || a->clips.empty()) continue;
    Expected<Character> source = BuildCharacter(*a);
    if (!source.ok()) continue;
    std::vector<Transform> in(a->skeleton.restLocal.size());
    for (const Loaded& t : Characters()) {
      Expected<std::unique_ptr<Retargeter>> r = Retargeter::Create(*source, t.character);
      ASSERT_TRUE(r.ok()) << r.message();
      std::vector<Transform> out(t.character.skeleton.restLocal.size());
      const AnimationClip& clip = a->clips[0];
      for (int f = 0; f < 4; ++f) {
        ASSERT_OK(SampleClip(a->skeleton, clip, clip.duration * f / 3.0f, Span<Transform>(in)));
        ASSERT_OK((*r)->Retarget(Span<const Transform>(in), Span<Transform>(out)));
        for (const Transform& x : out) ASSERT_TRUE(Finite(x)) << p << " -> " << t.name;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
}

// Every trunk vertex on its anchor joint: all trunk triangles have zero area and the joints lie
// exactly on the (degenerate) surface; capsules of radius 1 mm. Reference points on such elements
// must be skipped or finite, never NaN.
TEST(Robustness, DegenerateSurfaceRetargetsFinite) {
  const std::vector<Loaded>& all = Characters();
  ASSERT_FALSE(all.empty());
  BodySurfaceCalibration flat;
  flat.source = "file";
  for (glm::vec3& v : flat.vertexOffsetCanonical) v = glm::vec3(0.0f);
  for (float& r : flat.capsuleRadius) r = 1e-3f;
  CharacterOptions options;
  options.calibration = &flat;
  Expected<Character> degenerate = BuildCharacter(all[0].asset, options);
  ASSERT_TRUE(degenerate.ok()) << degenerate.message();
  for (const Loaded& t : all) {
    ExpectFinite(*degenerate, t.character, "degenerate " + all[0].name + " -> " + t.name, 4);
    ExpectFinite(t.character, *degenerate, t.name + " -> degenerate " + all[0].name, 4);
  }
}

// 100 000 frames: LeakSanitizer (stage 20) reports any leak at exit; natively (glibc) the heap in
// use must not grow, since per-frame code allocates nothing.
TEST(Robustness, HundredThousandFramesKeepTheHeap) {
  const std::vector<Loaded>& all = Characters();
  ASSERT_GE(all.size(), 2u);
  const Character& source = all[0].character;
  const Character& target = all[1].character;
  Expected<std::unique_ptr<Retargeter>> r = Retargeter::Create(source, target);
  ASSERT_TRUE(r.ok()) << r.message();
  const std::vector<std::vector<Transform>> poses = ExtremePoses(source, 8);
  std::vector<Transform> out(target.skeleton.restLocal.size());
  // Warm-up frames (lazy first-use buffers are allowed), then the measured run.
  for (const auto& p : poses)
    ASSERT_OK((*r)->Retarget(Span<const Transform>(p), Span<Transform>(out)));
#if defined(__GLIBC__)
  const size_t before = mallinfo2().uordblks;
#endif
  int failures = 0;
  for (int f = 0; f < 100000; ++f) {
    const std::vector<Transform>& p = poses[f % poses.size()];
    if (!(*r)->Retarget(Span<const Transform>(p), Span<Transform>(out)).ok()) ++failures;
  }
  EXPECT_EQ(failures, 0);
  for (const Transform& x : out) EXPECT_TRUE(Finite(x));
#if defined(__GLIBC__)
  const size_t after = mallinfo2().uordblks;
  // Under ASan mallinfo2 does not see the sanitizer's allocator (both read 0): still equal.
  EXPECT_LE(after, before + 4096) << "heap in use grew by " << (after - before) << " bytes";
#endif
}

}  // namespace
}  // namespace egomap
