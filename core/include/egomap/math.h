// Math types and the few conversions everybody needs. GLM underneath.
#pragma once
#ifndef GLM_FORCE_XYZW_ONLY
#define GLM_FORCE_XYZW_ONLY
#endif
#include <cmath>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace egomap {

// Local or global rigid-body-with-scale transform: T * R * S (glTF's TRS).
struct Transform {
  glm::vec3 translation{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // glm order (w, x, y, z)
  glm::vec3 scale{1.0f};
};

// The one and only conversion between the [x, y, z, w] order of glTF / three.js / BVH tools and
// glm::quat, whose constructor takes (w, x, y, z).
inline glm::quat QuatFromXyzw(const float* xyzw) {
  return glm::quat(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
}
inline glm::quat QuatFromXyzw(float x, float y, float z, float w) { return glm::quat(w, x, y, z); }
inline void QuatToXyzw(const glm::quat& q, float* xyzwOut) {
  xyzwOut[0] = q.x;
  xyzwOut[1] = q.y;
  xyzwOut[2] = q.z;
  xyzwOut[3] = q.w;
}

// T * R * S as a matrix.
// Inline: called out of line, its mat4 came back through memory in narrower stores than the
// caller's 16-byte loads, which missed store forwarding in the forward kinematics.
inline glm::mat4 ToMatrix(const Transform& t) {
  const glm::mat3 r = glm::mat3_cast(t.rotation);
  glm::mat4 m(1.0f);
  m[0] = glm::vec4(r[0] * t.scale.x, 0.0f);
  m[1] = glm::vec4(r[1] * t.scale.y, 0.0f);
  m[2] = glm::vec4(r[2] * t.scale.z, 0.0f);
  m[3] = glm::vec4(t.translation, 1.0f);
  return m;
}
// Inverse of ToMatrix for matrices without shear (scale may be non-uniform, not negative).
Transform FromMatrix(const glm::mat4& m);
// Rotation part of an affine matrix, with the column scales removed.
glm::quat RotationOf(const glm::mat4& m);
// RotationOf(*matrices[i]) for i < count, bit for bit, several at a time in vectorisable loops
// (the humanoid poses of every frame).
void RotationsOf(const glm::mat4* const* matrices, int count, glm::quat* out);
inline glm::vec3 PositionOf(const glm::mat4& m) { return glm::vec3(m[3]); }

// Shortest rotation taking unit vector `from` to unit vector `to` (handles opposite vectors).
glm::quat RotationBetween(const glm::vec3& from, const glm::vec3& to);
// Rotation whose +Y axis is `primary` and whose +Z axis is `secondary` made orthogonal to it.
// Falls back to a stable perpendicular when they are parallel.
glm::quat FrameFromAxes(const glm::vec3& primary, const glm::vec3& secondary);
// FrameFromAxes of `count` axis pairs, out[i] bit for bit FrameFromAxes(primary[i], secondary[i]),
// computed several at a time in vectorisable loops (the trunk frames of every posed surface).
void FramesFromAxes(const glm::vec3* primary, const glm::vec3* secondary, int count,
                    glm::quat* out);
// Quaternion in the same hemisphere as `reference` (q and -q are the same rotation).
inline glm::quat SameHemisphere(const glm::quat& q, const glm::quat& reference) {
  return glm::dot(q, reference) < 0.0f ? -q : q;
}
// Angle of the rotation q in radians, in [0, pi].
float AngleOf(const glm::quat& q);
// True when every component is finite.
// (Inline: the retargeter checks every joint of every frame with these.)
inline bool IsFinite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
inline bool IsFinite(const glm::quat& q) {
  return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w);
}
bool IsFinite(const glm::mat4& m);

// 0 at or below lo, 1 at or above hi, C1 in between (3t^2 - 2t^3); a step at hi when hi <= lo.
// The fades of the method's extensions (trunk clearance, contact anchoring) use it.
inline float Smoothstep(float lo, float hi, float x) {
  if (!(hi > lo)) return x >= hi ? 1.0f : 0.0f;
  float t = (x - lo) / (hi - lo);
  t = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
  return t * t * (3.0f - 2.0f * t);
}

}  // namespace egomap
