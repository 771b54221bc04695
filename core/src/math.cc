#include "egomap/math.h"

#include <cmath>

#include "engine/lanes.h"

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

void FramesFromAxes(const glm::vec3* primary, const glm::vec3* secondary, int count,
                    glm::quat* out) {
  // FrameFromAxes, glm's normalize and quat_cast written out lane by lane: every operation of the
  // scalar version in its order, both sides of each branch computed and selected (lanes::Select).
  using lanes::Select;
  constexpr int kChunk = 16;
  for (int first = 0; first < count; first += kChunk) {
    const int n = count - first < kChunk ? count - first : kChunk;
    // Structure of arrays: four lanes of one component per SSE2 / WASM register.
    float px[kChunk], py[kChunk], pz[kChunk], sx0[kChunk], sy0[kChunk], sz0[kChunk];
    for (int i = 0; i < n; ++i) {
      px[i] = primary[first + i].x;
      py[i] = primary[first + i].y;
      pz[i] = primary[first + i].z;
      sx0[i] = secondary[first + i].x;
      sy0[i] = secondary[first + i].y;
      sz0[i] = secondary[first + i].z;
    }
    float qw[kChunk], qx[kChunk], qy[kChunk], qz[kChunk];
    for (int i = 0; i < n; ++i) {
      const glm::vec3 p(px[i], py[i], pz[i]);
      const glm::vec3 s(sx0[i], sy0[i], sz0[i]);
      // y = normalize(primary) = primary * (1 / sqrt(dot)).
      const float inverseY = 1.0f / std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
      const float yx = p.x * inverseY, yy = p.y * inverseY, yz = p.z * inverseY;
      // z = secondary - y dot(secondary, y), or the helper axis made orthogonal when parallel.
      const float ds = s.x * yx + s.y * yy + s.z * yz;
      const float sx = s.x - yx * ds, sy = s.y - yy * ds, sz = s.z - yz * ds;
      const bool useZ = std::fabs(yz) < 0.9f;  // helper (0, 0, 1), else (1, 0, 0)
      const float hx = Select(useZ, 0.0f, 1.0f), hz = Select(useZ, 1.0f, 0.0f), hy = 0.0f;
      const float dh = hx * yx + hy * yy + hz * yz;
      const float helperX = hx - yx * dh, helperY = hy - yy * dh, helperZ = hz - yz * dh;
      const bool parallel = sx * sx + sy * sy + sz * sz < 1e-10f;
      const float zx0 = Select(parallel, helperX, sx), zy0 = Select(parallel, helperY, sy),
                  zz0 = Select(parallel, helperZ, sz);
      const float inverseZ = 1.0f / std::sqrt(zx0 * zx0 + zy0 * zy0 + zz0 * zz0);
      const float zx = zx0 * inverseZ, zy = zy0 * inverseZ, zz = zz0 * inverseZ;
      // x = cross(y, z); the matrix columns are x, y, z.
      const float xx = yy * zz - zy * yz, xy = yz * zx - zz * yx, xz = yx * zy - zx * yy;
      // quat_cast: the largest of 4w^2 - 1, 4x^2 - 1, 4y^2 - 1, 4z^2 - 1 (first of equals).
      const float fourX = xx - yy - zz, fourY = yy - xx - zz, fourZ = zz - xx - yy;
      const float fourW = xx + yy + zz;
      const bool big1 = fourX > fourW;
      const float best1 = Select(big1, fourX, fourW);
      const bool big2 = fourY > best1;
      const float best2 = Select(big2, fourY, best1);
      const bool big3 = fourZ > best2;
      const float best = Select(big3, fourZ, best2);
      const float biggest = std::sqrt(best + 1.0f) * 0.5f;
      const float mult = 0.25f / biggest;
      const float a = (yz - zy) * mult, b = (zx - xz) * mult, c = (xy - yx) * mult;
      const float d = (xy + yx) * mult, e = (zx + xz) * mult, f = (yz + zy) * mult;
      const bool is3 = big3, is2 = big2 & !big3, is1 = big1 & !big2 & !big3;  // no branches
      // Index 0: (biggest, a, b, c); 1: (a, biggest, d, e); 2: (b, d, biggest, f); 3: (c, e, f,
      // biggest), as (w, x, y, z).
      const float w = Select(is3, c, Select(is2, b, Select(is1, a, biggest)));
      const float x = Select(is3, e, Select(is2, d, Select(is1, biggest, a)));
      const float y = Select(is3, f, Select(is2, biggest, Select(is1, d, b)));
      const float z = Select(is3, biggest, Select(is2, f, Select(is1, e, c)));
      // glm::normalize(q): q * (1 / |q|), the identity for |q| <= 0.
      const float length = std::sqrt((w * w + x * x) + (y * y + z * z));
      const float inverse = 1.0f / length;
      const bool zero = length <= 0.0f;
      qw[i] = Select(zero, 1.0f, w * inverse);
      qx[i] = Select(zero, 0.0f, x * inverse);
      qy[i] = Select(zero, 0.0f, y * inverse);
      qz[i] = Select(zero, 0.0f, z * inverse);
    }
    for (int i = 0; i < n; ++i) out[first + i] = glm::quat(qw[i], qx[i], qy[i], qz[i]);
  }
}

float AngleOf(const glm::quat& q) {
  // atan2 keeps full precision near the identity, where acos(w) loses it (w = 1 - 1e-8).
  float s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  return 2.0f * std::atan2(s, std::fabs(q.w));
}

bool IsFinite(const glm::mat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

}  // namespace egomap
