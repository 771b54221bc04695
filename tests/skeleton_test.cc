#include "egomap/skeleton.h"

#include <gtest/gtest.h>

#include <glm/gtc/constants.hpp>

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

}  // namespace
}  // namespace egomap
