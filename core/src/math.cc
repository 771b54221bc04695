#include "egomap/math.h"

#include <cmath>

#include "lanes.h"

namespace egomap {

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
      lanes::NormalizedQuatCast(xx, xy, xz, yx, yy, yz, zx, zy, zz, &qw[i], &qx[i], &qy[i], &qz[i]);
    }
    for (int i = 0; i < n; ++i) out[first + i] = glm::quat(qw[i], qx[i], qy[i], qz[i]);
  }
}

void RotationsOf(const glm::mat4* const* matrices, int count, glm::quat* out) {
  // FromMatrix(m).rotation lane by lane: the column lengths, the mirror sign on x, the columns
  // divided by their lengths (a unit axis for a zero column), glm's quat_cast and normalize.
  using lanes::Select;
  constexpr int kChunk = 16;
  for (int first = 0; first < count; first += kChunk) {
    const int n = count - first < kChunk ? count - first : kChunk;
    float m[9][kChunk];
    for (int i = 0; i < n; ++i) {
      const glm::mat4& g = *matrices[first + i];
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) m[3 * c + r][i] = g[c][r];
    }
    float qw[kChunk], qx[kChunk], qy[kChunk], qz[kChunk];
    for (int i = 0; i < n; ++i) {
      const float ax = m[0][i], ay = m[1][i], az = m[2][i];  // columns c0, c1, c2
      const float bx = m[3][i], by = m[4][i], bz = m[5][i];
      const float cx = m[6][i], cy = m[7][i], cz = m[8][i];
      float sx = std::sqrt(ax * ax + ay * ay + az * az);
      const float sy = std::sqrt(bx * bx + by * by + bz * bz);
      const float sz = std::sqrt(cx * cx + cy * cy + cz * cz);
      // dot(cross(c0, c1), c2) < 0: a mirror, its sign put on x.
      const float crossX = ay * bz - by * az, crossY = az * bx - bz * ax,
                  crossZ = ax * by - bx * ay;
      const bool mirrored = crossX * cx + crossY * cy + crossZ * cz < 0.0f;
      sx = Select(mirrored, -sx, sx);
      const bool zeroX = sx == 0.0f, zeroY = sy == 0.0f, zeroZ = sz == 0.0f;
      const float m00 = Select(zeroX, 1.0f, ax / sx), m01 = Select(zeroX, 0.0f, ay / sx),
                  m02 = Select(zeroX, 0.0f, az / sx);
      const float m10 = Select(zeroY, 0.0f, bx / sy), m11 = Select(zeroY, 1.0f, by / sy),
                  m12 = Select(zeroY, 0.0f, bz / sy);
      const float m20 = Select(zeroZ, 0.0f, cx / sz), m21 = Select(zeroZ, 0.0f, cy / sz),
                  m22 = Select(zeroZ, 1.0f, cz / sz);
      lanes::NormalizedQuatCast(m00, m01, m02, m10, m11, m12, m20, m21, m22, &qw[i], &qx[i], &qy[i],
                                &qz[i]);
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
