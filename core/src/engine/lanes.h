// Helpers for the per-element loops written to vectorise (issue 3, docs/egocentric-coordinates.md
// "Cost"): plain C++ that GCC and Clang turn into SSE2 / WASM SIMD lanes, bit for bit the scalar
// results.
#pragma once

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

}  // namespace egomap::lanes
