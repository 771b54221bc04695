// Helpers for the per-element loops written to vectorise (docs/egocentric-coordinates.md
// "Cost"): plain C++ that GCC and Clang turn into SSE2 / WASM SIMD lanes, bit for bit the scalar
// results.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace egomap::lanes {

// condition ? a : b through the bits. A float ?: is if-converted only when neither arm can trap,
// which GCC's default -ftrapping-math never assumes once it has sunk an arm's arithmetic into the
// branch; this form leaves no branch to sink into. Both arms are computed anyway.
inline float Select(bool condition, float a, float b) {
  uint32_t bitsA, bitsB;
  std::memcpy(&bitsA, &a, sizeof(float));
  std::memcpy(&bitsB, &b, sizeof(float));
  const uint32_t mask = 0u - static_cast<uint32_t>(condition);
  const uint32_t bits = (bitsA & mask) | (bitsB & ~mask);
  float out;
  std::memcpy(&out, &bits, sizeof(float));
  return out;
}

// glm::normalize(glm::quat_cast(m)) of the 3x3 matrix with columns (m00, m01, m02), (m10, m11,
// m12), (m20, m21, m22), operation for operation: quat_cast takes the largest of 4w^2 - 1,
// 4x^2 - 1, 4y^2 - 1, 4z^2 - 1 (the first of equals), normalize multiplies by 1 / |q| (the
// identity for |q| <= 0). Every case is computed and the right one selected.
inline void NormalizedQuatCast(float m00, float m01, float m02, float m10, float m11, float m12,
                               float m20, float m21, float m22, float* qw, float* qx, float* qy,
                               float* qz) {
  const float fourX = m00 - m11 - m22, fourY = m11 - m00 - m22, fourZ = m22 - m00 - m11;
  const float fourW = m00 + m11 + m22;
  const bool big1 = fourX > fourW;
  const float best1 = Select(big1, fourX, fourW);
  const bool big2 = fourY > best1;
  const float best2 = Select(big2, fourY, best1);
  const bool big3 = fourZ > best2;
  const float best = Select(big3, fourZ, best2);
  const float biggest = std::sqrt(best + 1.0f) * 0.5f;
  const float mult = 0.25f / biggest;
  const float a = (m12 - m21) * mult, b = (m20 - m02) * mult, c = (m01 - m10) * mult;
  const float d = (m01 + m10) * mult, e = (m20 + m02) * mult, f = (m12 + m21) * mult;
  const bool is3 = big3, is2 = big2 & !big3, is1 = big1 & !big2 & !big3;  // no branches
  // Index 0: (biggest, a, b, c); 1: (a, biggest, d, e); 2: (b, d, biggest, f); 3: (c, e, f,
  // biggest), as (w, x, y, z).
  const float w = Select(is3, c, Select(is2, b, Select(is1, a, biggest)));
  const float x = Select(is3, e, Select(is2, d, Select(is1, biggest, a)));
  const float y = Select(is3, f, Select(is2, biggest, Select(is1, d, b)));
  const float z = Select(is3, biggest, Select(is2, f, Select(is1, e, c)));
  const float length = std::sqrt((w * w + x * x) + (y * y + z * z));
  const float inverse = 1.0f / length;
  const bool zero = length <= 0.0f;
  *qw = Select(zero, 1.0f, w * inverse);
  *qx = Select(zero, 0.0f, x * inverse);
  *qy = Select(zero, 0.0f, y * inverse);
  *qz = Select(zero, 0.0f, z * inverse);
}

}  // namespace egomap::lanes
