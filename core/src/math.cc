#include "egomap/math.h"

#include <cmath>

namespace egomap {

glm::mat4 ToMatrix(const Transform& t) {
  glm::mat3 r = glm::mat3_cast(t.rotation);
  glm::mat4 m(1.0f);
  m[0] = glm::vec4(r[0] * t.scale.x, 0.0f);
  m[1] = glm::vec4(r[1] * t.scale.y, 0.0f);
  m[2] = glm::vec4(r[2] * t.scale.z, 0.0f);
  m[3] = glm::vec4(t.translation, 1.0f);
  return m;
}

Transform FromMatrix(const glm::mat4& m) {
  Transform t;
  t.translation = glm::vec3(m[3]);
  glm::vec3 c0(m[0]), c1(m[1]), c2(m[2]);
  t.scale = glm::vec3(glm::length(c0), glm::length(c1), glm::length(c2));
  // A mirrored matrix has a negative determinant: put the sign on x so the rest is a rotation.
  if (glm::dot(glm::cross(c0, c1), c2) < 0.0f) t.scale.x = -t.scale.x;
  glm::mat3 r(t.scale.x != 0.0f ? c0 / t.scale.x : glm::vec3(1, 0, 0),
              t.scale.y != 0.0f ? c1 / t.scale.y : glm::vec3(0, 1, 0),
              t.scale.z != 0.0f ? c2 / t.scale.z : glm::vec3(0, 0, 1));
  t.rotation = glm::normalize(glm::quat_cast(r));
  return t;
}

glm::quat RotationOf(const glm::mat4& m) { return FromMatrix(m).rotation; }

glm::quat RotationBetween(const glm::vec3& from, const glm::vec3& to) {
  float d = glm::dot(from, to);
  // No shortcut for (nearly) equal vectors: (1 + d, from x to) is well conditioned there and
  // gives the identity for equal ones, while snapping d > 1 - 1e-7 to the identity dropped every
  // rotation below ~5e-4 rad (the IK's second pass, a few mm-rad from its first, then jumped by
  // that much between left and right or between source = target and the source).
  if (d < -1.0f + 1e-7f) {
    glm::vec3 axis = glm::cross(glm::vec3(1, 0, 0), from);
    if (glm::dot(axis, axis) < 1e-8f) axis = glm::cross(glm::vec3(0, 1, 0), from);
    return glm::angleAxis(glm::pi<float>(), glm::normalize(axis));
  }
  glm::vec3 c = glm::cross(from, to);
  glm::quat q(1.0f + d, c.x, c.y, c.z);
  return glm::normalize(q);
}

glm::quat FrameFromAxes(const glm::vec3& primary, const glm::vec3& secondary) {
  glm::vec3 y = glm::normalize(primary);
  glm::vec3 z = secondary - y * glm::dot(secondary, y);
  if (glm::dot(z, z) < 1e-10f) {
    glm::vec3 helper = std::fabs(y.z) < 0.9f ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0);
    z = helper - y * glm::dot(helper, y);
  }
  z = glm::normalize(z);
  glm::vec3 x = glm::cross(y, z);
  return glm::normalize(glm::quat_cast(glm::mat3(x, y, z)));
}

float AngleOf(const glm::quat& q) {
  // atan2 keeps full precision near the identity, where acos(w) loses it (w = 1 - 1e-8).
  float s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  return 2.0f * std::atan2(s, std::fabs(q.w));
}

bool IsFinite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
bool IsFinite(const glm::quat& q) {
  return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w);
}
bool IsFinite(const glm::mat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

}  // namespace egomap
