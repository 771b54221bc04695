// A rig given as plain arrays (an engine's scene, three.js bones and a SkinnedMesh): the way to
// build a Character without a file. BuildCharacter(rig) maps, computes the rest frames and
// calibrates exactly as BuildCharacter(asset) does for a file holding the same rig.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "egomap/asset.h"
#include "egomap/character.h"
#include "egomap/humanoid.h"
#include "egomap/math.h"
#include "egomap/status.h"

namespace egomap {

struct Rig {
  // The joints in parent-first order: parents[i] < i, or -1 for a root.
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Transform> restLocal;  // the rig's own rest (default) local transforms, metres
  // Optional: the local transforms of the pose the skin is bound in (empty: restLocal).
  std::vector<Transform> bindLocal;

  // Optional skin in the bind pose, in the space the roots' transforms are given in. One entry
  // per vertex in each of the first three; a joint index of -1 is no joint.
  std::vector<glm::vec3> skinPositions;
  std::vector<glm::ivec4> skinJoints;  // joint indices into names
  std::vector<glm::vec4> skinWeights;  // normalised to sum 1
  std::vector<uint32_t> skinTriangles;  // 3 vertex ids per triangle
  // The joints the skin is bound to (its skeleton): the joints the humanoid mapping may choose
  // by name. Empty: every joint.
  std::vector<int> skinBoundJoints;

  // Optional humanoid map known from the rig itself (a VRM's humanoid bones); it wins over name
  // matching, as a VRM file's does. Ignored unless hasHumanoidHint.
  bool hasHumanoidHint = false;
  HumanoidMap humanoidHint;

  int jointCount() const { return static_cast<int>(names.size()); }
  bool skinned() const { return !skinPositions.empty(); }
  // Sizes, parent order, finite transforms, skin arrays of one length, triangle and joint ids in
  // range; lists every failure.
  Status Validate() const;
};

// The rig of a loaded file: its joints, its bind pose and its skinned meshes as one skin.
// BuildCharacter(RigFromAsset(a)) equals BuildCharacter(a) but for skeleton.sourceIndex (the rig's
// own joint order).
Rig RigFromAsset(const Asset& asset);

// The one-skin Asset a Rig stands for (inverse bind matrices from its bind pose): what
// BuildCharacter(rig) builds from, and the skin the skin contact metrics pose for a rig.
Expected<Asset> AssetFromRig(const Rig& rig);

Expected<Character> BuildCharacter(const Rig& rig, const CharacterOptions& options = {});

}  // namespace egomap
