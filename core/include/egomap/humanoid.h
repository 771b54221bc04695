// The canonical humanoid (METHOD.md section 1), in the VRM humanoid bone vocabulary, and the
// automatic mapping from a file's own joint names to it.
#pragma once
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "egomap/skeleton.h"
#include "egomap/status.h"

namespace egomap {

enum class HumanBone : int {
  kHips = 0,
  kSpine,
  kChest,
  kUpperChest,  // optional
  kNeck,
  kHead,
  kLeftShoulder,  // optional
  kLeftUpperArm,
  kLeftLowerArm,
  kLeftHand,
  kRightShoulder,  // optional
  kRightUpperArm,
  kRightLowerArm,
  kRightHand,
  kLeftUpperLeg,
  kLeftLowerLeg,
  kLeftFoot,
  kLeftToes,  // optional
  kRightUpperLeg,
  kRightLowerLeg,
  kRightFoot,
  kRightToes,  // optional
  kCount
};
constexpr int kHumanBoneCount = static_cast<int>(HumanBone::kCount);

inline constexpr int Index(HumanBone b) { return static_cast<int>(b); }
// "hips", "leftUpperArm", ... (VRM 1.0 names).
const char* HumanBoneName(HumanBone bone);
// Parses a VRM 1.0 or 0.x bone name (case-insensitive); returns false if unknown.
bool ParseHumanBoneName(const std::string& name, HumanBone* out);
// upperChest, shoulders and toes are optional; every other bone is required.
bool IsRequired(HumanBone bone);
// The canonical parent over required bones only (so the chain is the same on every character):
// hips -> none, spine -> hips, chest -> spine, upperChest -> chest, neck -> chest, head -> neck,
// shoulder -> chest, upperArm -> chest, lowerArm -> upperArm, hand -> lowerArm,
// upperLeg -> hips, lowerLeg -> upperLeg, foot -> lowerLeg, toes -> foot.
HumanBone RequiredParent(HumanBone bone);  // returns HumanBone::kCount for hips

// Canonical bone -> joint index in a Skeleton (-1 = not present).
struct HumanoidMap {
  std::array<int, kHumanBoneCount> joint;
  HumanoidMap() { joint.fill(-1); }
  int operator[](HumanBone b) const { return joint[Index(b)]; }
  int& operator[](HumanBone b) { return joint[Index(b)]; }
  // Canonical names of the required bones that are -1.
  std::vector<std::string> MissingRequired() const;
};

// Canonical name -> file joint name, e.g. {"leftUpperArm", "Bip01 L UpperArm"}.
struct UserMapping {
  std::vector<std::pair<std::string, std::string>> entries;
};

// Parses a user mapping JSON object. Unknown canonical names and non-string values are errors.
Expected<UserMapping> ParseUserMapping(const std::string& json);

// Maps a skeleton onto the canonical humanoid.
// - `hint` (may be null): a mapping known from the file itself (VRM humanoid extension, VRMA
//   humanBones); it wins over name matching.
// - `user` (may be null): overrides both, entry by entry.
// - `candidates` (may be empty): joint indices allowed for name matching (for glTF, the skin
//   joints); empty = all joints.
// Matching ignores case, separators and common prefixes, and knows the VRM, Mixamo, CMU/BVH,
// Blender, Unreal and plain descriptive schemes. Fails with
// "not a humanoid: missing leftLowerArm, rightLowerArm" when required bones are missing, and
// when the mapping is not a valid tree (e.g. lowerArm not a descendant of upperArm).
Expected<HumanoidMap> MapHumanoid(const Skeleton& skeleton, const HumanoidMap* hint,
                                  const UserMapping* user, const std::vector<int>& candidates = {});

// The same mapping without the missing-bones check: the bones that could be found (for reports
// such as `egomap info` on a non-humanoid). Still fails on a bad hint or user mapping.
Expected<HumanoidMap> MapHumanoidPartial(const Skeleton& skeleton, const HumanoidMap* hint,
                                         const UserMapping* user,
                                         const std::vector<int>& candidates = {});

}  // namespace egomap
