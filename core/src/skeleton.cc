#include "egomap/skeleton.h"

#include <cmath>
#include <functional>
#include <sstream>

namespace egomap {

int Skeleton::FindJoint(const std::string& name) const {
  for (int i = 0; i < jointCount(); ++i)
    if (names[i] == name) return i;
  return -1;
}

int Skeleton::FindBySource(int source) const {
  for (int i = 0; i < jointCount(); ++i)
    if (sourceIndex[i] == source) return i;
  return -1;
}

Status Skeleton::Validate() const {
  std::ostringstream errors;
  const size_t n = names.size();
  if (parents.size() != n) errors << "parents has " << parents.size() << " entries for " << n << " joints; ";
  if (restLocal.size() != n) errors << "restLocal has " << restLocal.size() << " entries for " << n << " joints; ";
  if (sourceIndex.size() != n) errors << "sourceIndex has " << sourceIndex.size() << " entries for " << n << " joints; ";
  for (size_t i = 0; i < n && i < parents.size(); ++i) {
    if (parents[i] != kNoParent && (parents[i] < 0 || parents[i] >= static_cast<int>(i)))
      errors << "joint " << i << " '" << names[i] << "' has parent " << parents[i]
             << " that does not come before it; ";
  }
  for (size_t i = 0; i < n && i < restLocal.size(); ++i) {
    const Transform& t = restLocal[i];
    if (!IsFinite(t.translation) || !IsFinite(t.rotation) || !IsFinite(t.scale))
      errors << "joint " << i << " '" << names[i] << "' has a non-finite rest transform; ";
    else if (std::fabs(glm::length(t.rotation) - 1.0f) > 1e-3f)
      errors << "joint " << i << " '" << names[i] << "' has a non-unit rest rotation; ";
  }
  std::string s = errors.str();
  if (s.empty()) return Status::Ok();
  s.resize(s.size() - 2);
  return Status::Error("invalid skeleton: " + s);
}

Expected<Skeleton> BuildSkeleton(const RawSkeleton& raw, int maxJoints) {
  Skeleton out;
  std::string error;
  // Iterative depth-first walk: recursion depth must not depend on the file.
  struct Item {
    const RawJoint* joint;
    int parent;
  };
  std::vector<Item> stack;
  for (auto it = raw.roots.rbegin(); it != raw.roots.rend(); ++it) stack.push_back({&*it, -1});
  while (!stack.empty()) {
    Item item = stack.back();
    stack.pop_back();
    if (out.jointCount() >= maxJoints)
      return Status::Error("skeleton has more than " + std::to_string(maxJoints) + " joints");
    const RawJoint& j = *item.joint;
    const Transform& t = j.restLocal;
    if (!IsFinite(t.translation) || !IsFinite(t.rotation) || !IsFinite(t.scale))
      return Status::Error("joint '" + j.name + "' has a non-finite rest transform");
    int index = out.jointCount();
    out.names.push_back(j.name);
    out.parents.push_back(item.parent);
    Transform normalized = t;
    float len = glm::length(t.rotation);
    if (len < 1e-6f) return Status::Error("joint '" + j.name + "' has a zero rest rotation quaternion");
    normalized.rotation = t.rotation / len;
    out.restLocal.push_back(normalized);
    out.sourceIndex.push_back(j.sourceIndex);
    for (auto it = j.children.rbegin(); it != j.children.rend(); ++it) stack.push_back({&*it, index});
  }
  return out;
}

Status ComputeGlobalMatrices(const Skeleton& skeleton, Span<const Transform> local,
                             Span<glm::mat4> globalOut, const glm::mat4& root) {
  const size_t n = skeleton.names.size();
  if (local.size() != n || globalOut.size() != n || skeleton.parents.size() != n)
    return Status::Error("forward kinematics: span sizes do not match the skeleton's " +
                         std::to_string(n) + " joints");
  for (size_t i = 0; i < n; ++i) {
    int p = skeleton.parents[i];
    const glm::mat4& parent = p < 0 ? root : globalOut[p];
    globalOut[i] = parent * ToMatrix(local[i]);
  }
  return Status::Ok();
}

Status ComputeLocalFromGlobal(const Skeleton& skeleton, Span<const glm::mat4> global,
                              Span<Transform> localOut) {
  const size_t n = skeleton.names.size();
  if (global.size() != n || localOut.size() != n)
    return Status::Error("local from global: span sizes do not match the skeleton's " +
                         std::to_string(n) + " joints");
  for (size_t i = 0; i < n; ++i) {
    int p = skeleton.parents[i];
    glm::mat4 m = p < 0 ? global[i] : glm::inverse(global[p]) * global[i];
    localOut[i] = FromMatrix(m);
  }
  return Status::Ok();
}

}  // namespace egomap
