#include "egomap/skeleton.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <glm/gtc/constants.hpp>
#include <vector>

#include "test_util.h"

namespace egomap {
namespace {

// A chain root -> a -> b, each 1 m along its parent's +X, each turned 90 degrees about +Z.
RawSkeleton Chain() {
  RawSkeleton raw;
  RawJoint b{"b", {}, {}, 2};
  b.restLocal.translation = {1, 0, 0};
  b.restLocal.rotation = glm::angleAxis(glm::half_pi<float>(), glm::vec3(0, 0, 1));
  RawJoint a{"a", {}, {b}, 1};
  a.restLocal.translation = {1, 0, 0};
  a.restLocal.rotation = glm::angleAxis(glm::half_pi<float>(), glm::vec3(0, 0, 1));
  RawJoint root{"root", {}, {a}, 0};
  root.restLocal.rotation = glm::angleAxis(glm::half_pi<float>(), glm::vec3(0, 0, 1));
  raw.roots.push_back(root);
  return raw;
}

TEST(Skeleton, BuildOrdersParentsBeforeChildren) {
  auto s = BuildSkeleton(Chain());
  ASSERT_OK(s);
  ASSERT_EQ(s->jointCount(), 3);
  EXPECT_EQ(s->names[0], "root");
  EXPECT_EQ(s->parents[0], -1);
  EXPECT_EQ(s->parents[1], 0);
  EXPECT_EQ(s->parents[2], 1);
  EXPECT_OK(s->Validate());
}

TEST(Skeleton, ForwardKinematicsMatchesHandComputedChain) {
  auto s = BuildSkeleton(Chain());
  ASSERT_OK(s);
  std::vector<glm::mat4> g(3);
  ASSERT_OK(ComputeGlobalMatrices(*s, s->restLocal, g));
  // root at origin facing +Y; a at (0,1,0) facing -X; b at (-1,1,0) facing -Y.
  EXPECT_NEAR(g[1][3].x, 0.0f, 1e-6f);
  EXPECT_NEAR(g[1][3].y, 1.0f, 1e-6f);
  EXPECT_NEAR(g[2][3].x, -1.0f, 1e-6f);
  EXPECT_NEAR(g[2][3].y, 1.0f, 1e-6f);
  glm::vec3 bx = glm::vec3(g[2][0]);
  EXPECT_NEAR(bx.y, -1.0f, 1e-6f);
}

TEST(Skeleton, ScaledAndTranslatedParent) {
  auto s = BuildSkeleton(Chain());
  ASSERT_OK(s);
  std::vector<Transform> local = s->restLocal;
  local[0].scale = glm::vec3(2.0f);
  local[0].translation = {5, 0, 0};
  std::vector<glm::mat4> g(3);
  ASSERT_OK(ComputeGlobalMatrices(*s, local, g));
  EXPECT_NEAR(g[2][3].x, 5.0f - 2.0f, 1e-5f);
  EXPECT_NEAR(g[2][3].y, 2.0f, 1e-5f);
}

TEST(Skeleton, LocalFromGlobalRoundTrip) {
  auto s = BuildSkeleton(Chain());
  ASSERT_OK(s);
  std::vector<glm::mat4> g(3);
  ASSERT_OK(ComputeGlobalMatrices(*s, s->restLocal, g));
  std::vector<Transform> back(3);
  ASSERT_OK(ComputeLocalFromGlobal(*s, g, back));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(glm::length(back[i].translation - s->restLocal[i].translation), 0.0f, 1e-5f);
    EXPECT_NEAR(std::fabs(glm::dot(back[i].rotation, s->restLocal[i].rotation)), 1.0f, 1e-5f);
  }
}

TEST(Skeleton, FkRejectsWrongSpanSize) {
  auto s = BuildSkeleton(Chain());
  ASSERT_OK(s);
  std::vector<glm::mat4> g(2);
  Status st = ComputeGlobalMatrices(*s, s->restLocal, g);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("3 joints"), std::string::npos);
}

TEST(Skeleton, NonFiniteRestIsRejected) {
  RawSkeleton raw = Chain();
  raw.roots[0].children[0].restLocal.translation.x = std::nanf("");
  auto s = BuildSkeleton(raw);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("'a'"), std::string::npos);
}

TEST(Math, QuatXyzwConversionKeepsComponentOrder) {
  const float xyzw[4] = {0.1f, 0.2f, 0.3f, 0.9f};
  glm::quat q = QuatFromXyzw(xyzw);
  EXPECT_FLOAT_EQ(q.w, 0.9f);
  EXPECT_FLOAT_EQ(q.x, 0.1f);
  float back[4];
  QuatToXyzw(q, back);
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(back[i], xyzw[i]);
}

TEST(Math, TrsMatrixRoundTrip) {
  Transform t;
  t.translation = {1, 2, 3};
  t.rotation = glm::normalize(glm::quat(0.8f, 0.2f, -0.4f, 0.1f));
  t.scale = {2, 3, 4};
  Transform back = FromMatrix(ToMatrix(t));
  EXPECT_NEAR(glm::length(back.translation - t.translation), 0.0f, 1e-5f);
  EXPECT_NEAR(glm::length(back.scale - t.scale), 0.0f, 1e-5f);
  EXPECT_NEAR(std::fabs(glm::dot(back.rotation, t.rotation)), 1.0f, 1e-5f);
}

TEST(Math, FrameFromAxes) {
  glm::quat q = FrameFromAxes(glm::vec3(1, 0, 0), glm::vec3(0, 0, 1));
  glm::vec3 y = q * glm::vec3(0, 1, 0);
  glm::vec3 z = q * glm::vec3(0, 0, 1);
  EXPECT_NEAR(y.x, 1.0f, 1e-6f);
  EXPECT_NEAR(z.z, 1.0f, 1e-6f);
}

// The vectorised batch must give FrameFromAxes bit for bit: random axes (every quat_cast branch
// occurs among them), parallel pairs (the helper-axis fallback, both helpers), zero vectors, and a
// count that is not a multiple of the lane or chunk width.
TEST(Math, FramesFromAxesIsFrameFromAxesBitForBit) {
  std::vector<glm::vec3> primary, secondary;
  uint32_t state = 12345u;
  auto next = [&state] {
    state = state * 1664525u + 1013904223u;
    return static_cast<float>(state >> 8) / static_cast<float>(1u << 24) * 2.0f - 1.0f;
  };
  for (int i = 0; i < 997; ++i) {
    primary.emplace_back(next(), next(), next());
    secondary.emplace_back(next(), next(), next());
  }
  primary.emplace_back(0, 0, 1);  // parallel, |y.z| >= 0.9: helper +X
  secondary.emplace_back(0, 0, 2);
  primary.emplace_back(0, 1, 0);  // parallel, |y.z| < 0.9: helper +Z
  secondary.emplace_back(0, -3, 0);
  primary.emplace_back(1, 0, 0);  // zero secondary
  secondary.emplace_back(0, 0, 0);
  primary.emplace_back(0, 0, 0);  // zero primary (NaN, bit for bit the same NaN)
  secondary.emplace_back(0, 0, 1);
  const int n = static_cast<int>(primary.size());
  std::vector<glm::quat> batch(n);
  FramesFromAxes(primary.data(), secondary.data(), n, batch.data());
  int quatCastCases[4] = {0, 0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const glm::quat one = FrameFromAxes(primary[i], secondary[i]);
    EXPECT_EQ(0, std::memcmp(&one, &batch[i], sizeof(glm::quat)))
        << i << ": " << one.w << " " << one.x << " " << one.y << " " << one.z << " vs "
        << batch[i].w << " " << batch[i].x << " " << batch[i].y << " " << batch[i].z;
    // Which component quat_cast took as the largest (the one that is not from a product).
    const float c[4] = {std::fabs(one.w), std::fabs(one.x), std::fabs(one.y), std::fabs(one.z)};
    quatCastCases[std::max_element(c, c + 4) - c]++;
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(quatCastCases[k], 10) << k;
}

// The vectorised batch must give RotationOf bit for bit: random matrices with scales (every
// quat_cast branch among them), a mirrored one and one with a zero column.
TEST(Math, RotationsOfIsRotationOfBitForBit) {
  std::vector<glm::mat4> matrices;
  uint32_t state = 777u;
  auto next = [&state] {
    state = state * 1664525u + 1013904223u;
    return static_cast<float>(state >> 8) / static_cast<float>(1u << 24) * 2.0f - 1.0f;
  };
  for (int i = 0; i < 501; ++i) {
    Transform t;
    t.rotation = glm::normalize(glm::quat(next(), next(), next(), next()));
    t.translation = glm::vec3(next(), next(), next());
    t.scale = glm::vec3(1.0f + 0.5f * next(), 1.0f + 0.5f * next(), 1.0f + 0.5f * next());
    matrices.push_back(ToMatrix(t));
  }
  glm::mat4 mirrored = matrices[0];
  mirrored[0] = -mirrored[0];
  matrices.push_back(mirrored);
  glm::mat4 flat = matrices[1];
  flat[1] = glm::vec4(0.0f);
  matrices.push_back(flat);
  const int n = static_cast<int>(matrices.size());
  std::vector<const glm::mat4*> pointers;
  for (const glm::mat4& m : matrices) pointers.push_back(&m);
  std::vector<glm::quat> batch(n);
  RotationsOf(pointers.data(), n, batch.data());
  int quatCastCases[4] = {0, 0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const glm::quat one = RotationOf(matrices[i]);
    EXPECT_EQ(0, std::memcmp(&one, &batch[i], sizeof(glm::quat))) << i;
    const float c[4] = {std::fabs(one.w), std::fabs(one.x), std::fabs(one.y), std::fabs(one.z)};
    quatCastCases[std::max_element(c, c + 4) - c]++;
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(quatCastCases[k], 10) << k;
}

}  // namespace
}  // namespace egomap
