// Skeleton: editable import tree (RawSkeleton) built into a flat runtime Skeleton whose joints are
// ordered parents-before-children, so forward kinematics is one forward loop.
#pragma once
#include <string>
#include <vector>

#include "egomap/math.h"
#include "egomap/span.h"
#include "egomap/status.h"

namespace egomap {

struct RawJoint {
  std::string name;
  Transform restLocal;
  std::vector<RawJoint> children;
  int sourceIndex = -1;  // index in the file (glTF node index, BVH joint order); -1 if none
};

struct RawSkeleton {
  std::vector<RawJoint> roots;
};

struct Skeleton {
  static constexpr int kNoParent = -1;
  std::vector<std::string> names;
  std::vector<int> parents;            // parents[i] < i, or kNoParent
  std::vector<Transform> restLocal;    // the file's default local transforms
  std::vector<int> sourceIndex;        // the file's own index of each joint (-1 if none)

  int jointCount() const { return static_cast<int>(names.size()); }
  // Index of the joint with exactly this name, or -1.
  int FindJoint(const std::string& name) const;
  // Index of the joint whose sourceIndex is `source`, or -1.
  int FindBySource(int source) const;
  // Checks sizes, parent order, unit quaternions and finite values; lists every failure.
  Status Validate() const;
};

// Flattens depth-first (parents before children). Fails on empty names duplicates? no: names may
// repeat in files; fails on non-finite transforms and more than `maxJoints` joints.
Expected<Skeleton> BuildSkeleton(const RawSkeleton& raw, int maxJoints = 65536);

// Forward kinematics: globalOut[i] = globalOut[parent] * ToMatrix(local[i]). `root` premultiplies
// the roots. No allocation. Fails (writing nothing) when spans have the wrong size.
Status ComputeGlobalMatrices(const Skeleton& skeleton, Span<const Transform> local,
                             Span<glm::mat4> globalOut, const glm::mat4& root = glm::mat4(1.0f));

// Local transforms whose forward kinematics give `global` (inverse of ComputeGlobalMatrices).
Status ComputeLocalFromGlobal(const Skeleton& skeleton, Span<const glm::mat4> global,
                              Span<Transform> localOut);

}  // namespace egomap
