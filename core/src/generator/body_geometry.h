// Geometry on the generated character's skin: posing the closed body parts with linear
// blend skinning, ray casts, inside tests and skin-to-skin gaps. Used by the motion authoring
// solver (motion_library.cc).
#pragma once
#include <string>
#include <vector>

#include "egomap/asset.h"
#include "egomap/math.h"
#include "egomap/status.h"

namespace egomap::generator {

// Every part of an asset posed: positions per mesh primitive, plus bounding boxes.
struct PosedParts {
  std::vector<std::vector<glm::vec3>> positions;
  std::vector<glm::vec3> boxMin, boxMax;
};

// Skins every primitive with the world matrices of every joint.
Status PoseParts(const Asset& asset, const std::vector<glm::mat4>& jointGlobal, PosedParts* out);

// Index of the primitive named `name`, or -1.
int FindPart(const Asset& asset, const std::string& name);

// Parity test: is `point` inside the closed triangle mesh of part `part`?
bool InsidePart(const Asset& asset, const PosedParts& posed, int part, const glm::vec3& point);

// First intersection of the ray origin + t * direction (t > 0) with the part; false if none.
bool RayCastPart(const Asset& asset, const PosedParts& posed, int part, const glm::vec3& origin,
                 const glm::vec3& direction, float* tOut, glm::vec3* normalOut);

// Closest point of triangle abc to p.
glm::vec3 ClosestPointOnTriangle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                                 const glm::vec3& c);

struct SkinGap {
  float distance = 1e9f;     // smallest distance between effector vertices and body triangles
                             // (and body vertices and effector triangles)
  bool penetrating = false;  // an effector vertex inside a body part or the reverse
  int insideCount = 0;
};
// Gap between two sets of parts; only geometry within `searchRadius` of the effector boxes is
// examined for the distance (farther gaps are reported as >= searchRadius).
SkinGap MeasureGap(const Asset& asset, const PosedParts& posed, const std::vector<int>& effector,
                   const std::vector<int>& body, float searchRadius = 0.05f);

}  // namespace egomap::generator
