// The skin gap between mesh primitives (tests/assets_test.cc, tests/contact_skin_test.cc), on the
// library's skinning of skin_contacts.h, independent of the generator's own solver.
//
// Gap criterion (docs/generator.md): the gap is the smallest distance between an effector-part
// vertex and a body-part triangle, or a body-part vertex and an effector-part triangle; a vertex
// of one set inside a closed part of the other (odd ray-crossing parity along a fixed skewed
// direction) is interpenetration.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "egomap/asset.h"
#include "egomap/character.h"
#include "engine/geometry.h"
#include "egomap/skeleton.h"
#include "egomap/skin_contacts.h"
#include "test_util.h"

namespace egomap::test {

struct Posed {
  std::map<std::string, std::vector<glm::vec3>> positions;
  std::map<std::string, const MeshPrimitive*> prims;
};

// The library's linear blend skinning (core/include/egomap/skin_contacts.h), split back into the
// asset's primitives (BuildSkinModel concatenates the skinned ones in order).
inline Posed SkinAll(const Asset& asset, const std::vector<glm::mat4>& global) {
  Posed out;
  auto model = BuildSkinModel(asset, nullptr);
  EXPECT_TRUE(model.ok()) << model.message();
  if (!model.ok()) return out;
  std::vector<glm::mat4> skinning;
  std::vector<glm::vec3> all;
  SkinPositions(*model, global, &skinning, &all);
  size_t offset = 0;
  for (const MeshPrimitive& prim : asset.meshes) {
    if (prim.skin < 0) continue;
    out.positions[prim.name].assign(all.begin() + offset,
                                    all.begin() + offset + prim.positions.size());
    out.prims[prim.name] = &prim;
    offset += prim.positions.size();
  }
  return out;
}

inline float PointTriangleDistance(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                                   const glm::vec3& c) {
  return glm::length(p - ClosestPointOnTriangle(p, a, b, c).point);
}

inline bool Inside(const std::vector<glm::vec3>& pos, const std::vector<uint32_t>& idx,
                   const glm::vec3& p) {
  const glm::vec3 d = glm::normalize(glm::vec3(0.31f, 0.72f, 0.62f));
  int crossings = 0;
  for (size_t t = 0; t < idx.size(); t += 3) {
    const glm::vec3 a = pos[idx[t]], b = pos[idx[t + 1]], c = pos[idx[t + 2]];
    const glm::vec3 e1 = b - a, e2 = c - a, h = glm::cross(d, e2);
    const float det = glm::dot(e1, h);
    if (std::fabs(det) < 1e-14f) continue;
    const glm::vec3 s = p - a;
    const float u = glm::dot(s, h) / det;
    if (u < 0 || u > 1) continue;
    const glm::vec3 q = glm::cross(s, e1);
    const float v = glm::dot(d, q) / det;
    if (v < 0 || u + v > 1) continue;
    if (glm::dot(e2, q) / det > 0) ++crossings;
  }
  return crossings % 2 == 1;
}

struct Gap {
  float distance = 1e9f;
  int inside = 0;
};

// Pairs of parts that already overlap in the rest pose are joined by design (a limb root inside
// the torso); their overlap is not interpenetration. `joined` may be null (nothing skipped).
using Joined = std::set<std::pair<std::string, std::string>>;

inline Gap Measure(const Posed& posed, const std::vector<std::string>& effector,
                   const std::vector<std::string>& body, const Joined* joined = nullptr) {
  Gap g;
  auto oneWay = [&](const std::string& from, const std::string& to) {
    const std::vector<glm::vec3>& pts = posed.positions.at(from);
    const std::vector<glm::vec3>& pos = posed.positions.at(to);
    const std::vector<uint32_t>& idx = posed.prims.at(to)->indices;
    for (const glm::vec3& p : pts) {
      if (Inside(pos, idx, p)) ++g.inside;
      for (size_t t = 0; t < idx.size(); t += 3) {
        const glm::vec3 a = pos[idx[t]], b = pos[idx[t + 1]], c = pos[idx[t + 2]];
        // Cheap reject: the triangle's bounding sphere is farther than the best so far.
        const glm::vec3 centre = (a + b + c) / 3.0f;
        const float r = std::max(glm::length(a - centre),
                                 std::max(glm::length(b - centre), glm::length(c - centre)));
        if (glm::length(p - centre) - r > g.distance) continue;
        g.distance = std::min(g.distance, PointTriangleDistance(p, a, b, c));
      }
    }
  };
  for (const std::string& e : effector)
    for (const std::string& b : body) {
      if (e == b || (joined != nullptr && joined->count({e, b}) != 0)) continue;
      oneWay(e, b);
      oneWay(b, e);
    }
  return g;
}

inline Joined JoinedAtRest(const Asset& asset) {
  std::vector<glm::mat4> global(asset.skeleton.jointCount());
  EXPECT_OK(ComputeGlobalMatrices(asset.skeleton, asset.skeleton.restLocal, global));
  const Posed rest = SkinAll(asset, global);
  Joined joined;
  for (const MeshPrimitive& a : asset.meshes)
    for (const MeshPrimitive& b : asset.meshes)
      if (a.name < b.name && Measure(rest, {a.name}, {b.name}).inside > 0) {
        joined.insert({a.name, b.name});
        joined.insert({b.name, a.name});
      }
  return joined;
}

}  // namespace egomap::test
