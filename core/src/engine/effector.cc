// The end effectors as elements of their own (docs/body-surface.md "Hands and feet"): names, the
// fixed support directions and the extent of an effector toward a direction.
#include <algorithm>
#include <cmath>

#include "egomap/body_surface.h"

namespace egomap {
namespace {

// The 26 directions of a cube's faces, edges and corners, normalised once.
struct Directions {
  std::array<glm::vec3, kEffectorDirectionCount> unit;
  Directions() {
    int k = 0;
    for (int x = -1; x <= 1; ++x)
      for (int y = -1; y <= 1; ++y)
        for (int z = -1; z <= 1; ++z)
          if (x != 0 || y != 0 || z != 0)
            unit[k++] = glm::normalize(glm::vec3(static_cast<float>(x), static_cast<float>(y),
                                                 static_cast<float>(z)));
  }
};

const Directions& GetDirections() {
  static const Directions directions;
  return directions;
}

}  // namespace

const char* EffectorName(Limb limb) {
  switch (limb) {
    case Limb::kLeftArm:
      return "leftHand";
    case Limb::kRightArm:
      return "rightHand";
    case Limb::kLeftLeg:
      return "leftFoot";
    case Limb::kRightLeg:
      return "rightFoot";
    case Limb::kCount:
      break;
  }
  return "unknown";
}

const char* ContactPointName(Limb limb, int point) {
  static const char* const kHand[kContactPointCount] = {"palm", "backOfHand", "fingertip"};
  static const char* const kFoot[kContactPointCount] = {"heel", "sole", "toe"};
  if (point < 0 || point >= kContactPointCount) return "unknown";
  return limb == Limb::kLeftArm || limb == Limb::kRightArm ? kHand[point] : kFoot[point];
}

glm::vec3 EffectorDirection(int k) {
  if (k < 0 || k >= kEffectorDirectionCount) return glm::vec3(0.0f);
  return GetDirections().unit[k];
}

float EffectorExtent(const EffectorShape& shape, const glm::vec3& directionCanonical) {
  // The support function of the points' convex hull; continuous in the direction, so the
  // denormalised distance never jumps when another point becomes the touching one.
  float extent = 0.0f;
  for (const glm::vec3& p : shape.pointCanonical)
    extent = std::max(extent, p.x * directionCanonical.x + p.y * directionCanonical.y +
                                  p.z * directionCanonical.z);
  return extent;
}

std::array<glm::vec3, kEffectorDirectionCount> SupportPoints(const glm::vec3* points, int count) {
  std::array<glm::vec3, kEffectorDirectionCount> support{};
  const Directions& directions = GetDirections();
  for (int k = 0; k < kEffectorDirectionCount; ++k) {
    float best = -3.4e38f;
    for (int i = 0; i < count; ++i) {
      const float d = glm::dot(points[i], directions.unit[k]);
      if (d > best) {
        best = d;
        support[k] = points[i];
      }
    }
  }
  return support;
}

}  // namespace egomap
