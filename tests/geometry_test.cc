// Closest points, capsule projection, segment pairs and mesh distances (engine/geometry.h).
#include "engine/geometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "test_util.h"

namespace egomap {
namespace {

constexpr float kTol = 1e-6f;

void ExpectVec(const glm::vec3& actual, const glm::vec3& expected, float tol = kTol) {
  EXPECT_NEAR(actual.x, expected.x, tol);
  EXPECT_NEAR(actual.y, expected.y, tol);
  EXPECT_NEAR(actual.z, expected.z, tol);
}

// Right triangle a = (0,0,0), b = (2,0,0), c = (0,2,0) in the z = 0 plane.
const glm::vec3 kA(0, 0, 0), kB(2, 0, 0), kC(0, 2, 0);

struct RegionCase {
  glm::vec3 p;
  glm::vec3 point;
  glm::vec3 barycentric;
  TriangleRegion region;
};

TEST(GeometryTriangle, ClosestPointInEveryVoronoiRegion) {
  const RegionCase cases[] = {
      // Inside: straight above (0.5, 0.5).
      {{0.5f, 0.5f, 3.0f}, {0.5f, 0.5f, 0}, {0.5f, 0.25f, 0.25f}, TriangleRegion::kInside},
      // Edge ab (y = 0): below it.
      {{1.5f, -1.0f, 1.0f}, {1.5f, 0, 0}, {0.25f, 0.75f, 0}, TriangleRegion::kEdgeAB},
      // Edge bc (x + y = 2): beyond the hypotenuse, (2,2) projects on (1,1).
      {{2.0f, 2.0f, -1.0f}, {1.0f, 1.0f, 0}, {0, 0.5f, 0.5f}, TriangleRegion::kEdgeBC},
      // Edge ca (x = 0): left of it, at y = 0.5 (w = 0.25).
      {{-3.0f, 0.5f, 0.0f}, {0, 0.5f, 0}, {0.75f, 0, 0.25f}, TriangleRegion::kEdgeCA},
      // Vertex regions.
      {{-1.0f, -1.0f, 0.5f}, kA, {1, 0, 0}, TriangleRegion::kVertexA},
      {{3.0f, -0.5f, 0.0f}, kB, {0, 1, 0}, TriangleRegion::kVertexB},
      {{-0.5f, 3.0f, 2.0f}, kC, {0, 0, 1}, TriangleRegion::kVertexC},
  };
  for (const RegionCase& rc : cases) {
    SCOPED_TRACE(TriangleRegionName(rc.region));
    const TrianglePoint q = ClosestPointOnTriangle(rc.p, kA, kB, kC);
    EXPECT_EQ(q.region, rc.region) << TriangleRegionName(q.region);
    ExpectVec(q.point, rc.point);
    ExpectVec(q.barycentric, rc.barycentric);
    ExpectVec(q.barycentric.x * kA + q.barycentric.y * kB + q.barycentric.z * kC, q.point);
  }
}

TEST(GeometryTriangle, DegenerateTriangleUsesItsEdges) {
  // Collinear a, b, c on the x axis: the closest point of (1, 1, 0) is (1, 0, 0) on an edge.
  const TrianglePoint q = ClosestPointOnTriangle({1, 1, 0}, {0, 0, 0}, {2, 0, 0}, {3, 0, 0});
  ExpectVec(q.point, {1, 0, 0});
  EXPECT_EQ(q.region, TriangleRegion::kEdgeAB);
  ExpectVec(q.barycentric, {0.5f, 0.5f, 0.0f});
  // All three points equal: that point, no NaN.
  const TrianglePoint r = ClosestPointOnTriangle({1, 1, 1}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0});
  ExpectVec(r.point, {0, 0, 0});
  EXPECT_TRUE(IsFinite(r.barycentric));
  EXPECT_NEAR(r.barycentric.x + r.barycentric.y + r.barycentric.z, 1.0f, kTol);
}

// The split used by the egocentric coordinates (one triangle, many joints) is the same function.
TEST(GeometryTriangle, SplitClosestPointMatchesClosestPointOnTriangle) {
  EXPECT_FALSE(IsZeroAreaTriangle(kA, kB, kC));
  EXPECT_TRUE(IsZeroAreaTriangle({0, 0, 0}, {2, 0, 0}, {3, 0, 0}));
  EXPECT_TRUE(IsZeroAreaTriangle({1, 1, 1}, {1, 1, 1}, {1, 1, 1}));
  for (int i = 0; i < 200; ++i) {
    // Points all around the triangle, every Voronoi region included.
    const glm::vec3 p(std::sin(0.37f * i) * 3.0f, std::cos(0.71f * i) * 3.0f,
                      std::sin(1.3f * i) * 2.0f);
    const TrianglePoint whole = ClosestPointOnTriangle(p, kA, kB, kC);
    const TrianglePoint split = ClosestPointOnProperTriangle(p, kA, kB, kC);
    EXPECT_EQ(whole.point, split.point) << i;
    EXPECT_EQ(whole.barycentric, split.barycentric) << i;
    EXPECT_EQ(whole.region, split.region) << i;
  }
}

TEST(GeometrySegment, ClosestPointOnSegmentClampsAndHandlesZeroLength) {
  SegmentPoint s = ClosestPointOnSegment({1, 5, 0}, {0, 0, 0}, {4, 0, 0});
  EXPECT_NEAR(s.t, 0.25f, kTol);
  ExpectVec(s.point, {1, 0, 0});
  s = ClosestPointOnSegment({-2, 1, 0}, {0, 0, 0}, {4, 0, 0});
  EXPECT_EQ(s.t, 0.0f);
  s = ClosestPointOnSegment({9, 1, 0}, {0, 0, 0}, {4, 0, 0});
  EXPECT_EQ(s.t, 1.0f);
  ExpectVec(s.point, {4, 0, 0});
  s = ClosestPointOnSegment({9, 1, 0}, {1, 1, 1}, {1, 1, 1});  // ZeroLengthBone
  EXPECT_EQ(s.t, 0.0f);
  ExpectVec(s.point, {1, 1, 1});
}

TEST(GeometrySegment, CrossingSegments) {
  // x axis segment and a segment along z crossing above it at x = 1, y = 2.
  const SegmentPair p = ClosestPointsBetweenSegments({0, 0, 0}, {4, 0, 0}, {1, 2, -1}, {1, 2, 3});
  EXPECT_FALSE(p.parallel);
  EXPECT_NEAR(p.s, 0.25f, kTol);
  EXPECT_NEAR(p.t, 0.25f, kTol);
  ExpectVec(p.pointFirst, {1, 0, 0});
  ExpectVec(p.pointSecond, {1, 2, 0});
  EXPECT_NEAR(p.distance, 2.0f, kTol);
}

TEST(GeometrySegment, SkewSegmentsClampedAtEnds) {
  // The lines cross at x = 6 beyond the first segment's end: s clamps to 1.
  const SegmentPair p = ClosestPointsBetweenSegments({0, 0, 0}, {4, 0, 0}, {6, 1, -1}, {6, 1, 1});
  EXPECT_NEAR(p.s, 1.0f, kTol);
  EXPECT_NEAR(p.t, 0.5f, kTol);
  EXPECT_NEAR(p.distance, std::sqrt(5.0f), 1e-5f);
}

TEST(GeometrySegment, ParallelOverlappingTakesTheMiddleOfTheOverlap) {
  // Overlap of [0, 4] and [2, 6] along x, 1 apart in y: the middle of [2, 4] is x = 3.
  const SegmentPair p = ClosestPointsBetweenSegments({0, 0, 0}, {4, 0, 0}, {2, 1, 0}, {6, 1, 0});
  EXPECT_TRUE(p.parallel);
  ExpectVec(p.pointFirst, {3, 0, 0});
  ExpectVec(p.pointSecond, {3, 1, 0});
  EXPECT_NEAR(p.distance, 1.0f, kTol);
  // Same answer with the second segment reversed and the roles swapped.
  const SegmentPair q = ClosestPointsBetweenSegments({6, 1, 0}, {2, 1, 0}, {0, 0, 0}, {4, 0, 0});
  ExpectVec(q.pointFirst, {3, 1, 0});
  ExpectVec(q.pointSecond, {3, 0, 0});
}

TEST(GeometrySegment, ParallelDisjointAndCollinear) {
  // Parallel without overlap: nearest ends (4,0,0) and (5,1,0).
  SegmentPair p = ClosestPointsBetweenSegments({0, 0, 0}, {4, 0, 0}, {5, 1, 0}, {7, 1, 0});
  EXPECT_TRUE(p.parallel);
  ExpectVec(p.pointFirst, {4, 0, 0});
  ExpectVec(p.pointSecond, {5, 1, 0});
  // Collinear overlapping: distance 0 in the middle of [1, 3].
  p = ClosestPointsBetweenSegments({0, 0, 0}, {3, 0, 0}, {1, 0, 0}, {5, 0, 0});
  EXPECT_NEAR(p.distance, 0.0f, kTol);
  ExpectVec(p.pointFirst, {2, 0, 0});
  // Collinear disjoint: the gap between 3 and 4.
  p = ClosestPointsBetweenSegments({0, 0, 0}, {3, 0, 0}, {4, 0, 0}, {5, 0, 0});
  EXPECT_NEAR(p.distance, 1.0f, kTol);
  ExpectVec(p.pointFirst, {3, 0, 0});
  ExpectVec(p.pointSecond, {4, 0, 0});
}

TEST(GeometrySegment, ZeroLengthBone) {
  // First segment a point.
  SegmentPair p = ClosestPointsBetweenSegments({1, 1, 0}, {1, 1, 0}, {0, 0, 0}, {4, 0, 0});
  EXPECT_TRUE(p.parallel);
  EXPECT_NEAR(p.t, 0.25f, kTol);
  ExpectVec(p.pointSecond, {1, 0, 0});
  EXPECT_NEAR(p.distance, 1.0f, kTol);
  // Second segment a point.
  p = ClosestPointsBetweenSegments({0, 0, 0}, {4, 0, 0}, {3, 2, 0}, {3, 2, 0});
  EXPECT_NEAR(p.s, 0.75f, kTol);
  EXPECT_NEAR(p.distance, 2.0f, kTol);
  // Both points.
  p = ClosestPointsBetweenSegments({0, 0, 0}, {0, 0, 0}, {0, 3, 4}, {0, 3, 4});
  EXPECT_NEAR(p.distance, 5.0f, kTol);
  EXPECT_EQ(p.s, 0.0f);
  EXPECT_EQ(p.t, 0.0f);
}

TEST(GeometryCapsule, BodyAndBothCaps) {
  // Axis from (0,0,0) to (0,2,0), radius 0.5.
  const glm::vec3 a(0, 0, 0), b(0, 2, 0);
  // Body: p = (3, 1, 0) -> c = (0,1,0), x = (0.5,1,0).
  CapsuleProjection q = ProjectOnCapsule({3, 1, 0}, a, b, 0.5f, {0, 0, 1});
  ExpectVec(q.axisPoint, {0, 1, 0});
  ExpectVec(q.point, {0.5f, 1, 0});
  ExpectVec(q.normal, {1, 0, 0});
  EXPECT_NEAR(q.t, 0.5f, kTol);
  EXPECT_NEAR(q.signedDistance, 2.5f, kTol);
  EXPECT_FALSE(q.onAxis);
  // Start cap: p = (0,-3,4): c = a, direction (0,-0.6,0.8).
  q = ProjectOnCapsule({0, -3, 4}, a, b, 0.5f, {0, 0, 1});
  EXPECT_EQ(q.t, 0.0f);
  ExpectVec(q.point, {0, -0.3f, 0.4f});
  EXPECT_NEAR(q.signedDistance, 4.5f, 1e-5f);
  // End cap, on the axis beyond b: the normal runs along the axis.
  q = ProjectOnCapsule({0, 5, 0}, a, b, 0.5f, {0, 0, 1});
  EXPECT_EQ(q.t, 1.0f);
  ExpectVec(q.point, {0, 2.5f, 0});
  ExpectVec(q.normal, {0, 1, 0});
  EXPECT_FALSE(q.onAxis);
  // Inside: negative distance.
  EXPECT_NEAR(SignedDistanceToCapsule({0.2f, 1, 0}, a, b, 0.5f), -0.3f, kTol);
}

TEST(GeometryCapsule, JointOnSurfaceAndOnAxisFallback) {
  const glm::vec3 a(0, 0, 0), b(0, 2, 0);
  // On the surface: distance 0, x = p.
  CapsuleProjection q = ProjectOnCapsule({0, 1.5f, 0.5f}, a, b, 0.5f, {1, 0, 0});
  EXPECT_NEAR(q.signedDistance, 0.0f, kTol);
  ExpectVec(q.point, {0, 1.5f, 0.5f});
  // On the axis: the fallback (1, 1, 0) made perpendicular to the axis -> (1, 0, 0).
  q = ProjectOnCapsule({0, 1, 0}, a, b, 0.5f, {1, 1, 0});
  EXPECT_TRUE(q.onAxis);
  ExpectVec(q.normal, {1, 0, 0});
  ExpectVec(q.point, {0.5f, 1, 0});
  EXPECT_NEAR(q.signedDistance, -0.5f, kTol);
  // Fallback parallel to the axis: still a unit perpendicular, no NaN.
  q = ProjectOnCapsule({0, 1, 0}, a, b, 0.5f, {0, 1, 0});
  EXPECT_TRUE(q.onAxis);
  EXPECT_NEAR(glm::length(q.normal), 1.0f, kTol);
  EXPECT_NEAR(glm::dot(q.normal, glm::vec3(0, 1, 0)), 0.0f, kTol);
  // Zero-length capsule (a sphere) with p at its centre.
  q = ProjectOnCapsule({1, 1, 1}, {1, 1, 1}, {1, 1, 1}, 0.2f, {0, 0, 2});
  EXPECT_TRUE(q.onAxis);
  ExpectVec(q.point, {1, 1, 1.2f});
  // SurfaceCapsule overload: the frame's +Z is the fallback.
  SurfaceCapsule capsule;
  capsule.startWorld = a;
  capsule.endWorld = b;
  capsule.radius = 0.5f;
  capsule.frameWorld = glm::angleAxis(glm::half_pi<float>(), glm::vec3(0, 1, 0));  // +Z -> +X
  q = ProjectOnCapsule({0, 1, 0}, capsule);
  ExpectVec(q.normal, {1, 0, 0}, 1e-5f);
}

TEST(GeometryCapsule, CapsuleCapsulePenetration) {
  // Two parallel vertical capsules 0.15 apart, radii 0.1 and 0.1: overlap 0.05.
  EXPECT_NEAR(
      CapsulePenetrationDepth({0, 0, 0}, {0, 1, 0}, 0.1f, {0.15f, 0, 0}, {0.15f, 1, 0}, 0.1f),
      0.05f, kTol);
  // Crossing at a right angle, 0.5 apart, radii 0.1: no penetration, distance 0.3.
  EXPECT_NEAR(
      CapsuleCapsuleSignedDistance({-1, 0, 0}, {1, 0, 0}, 0.1f, {0, 0.5f, -1}, {0, 0.5f, 1}, 0.1f),
      0.3f, kTol);
  EXPECT_EQ(CapsulePenetrationDepth({-1, 0, 0}, {1, 0, 0}, 0.1f, {0, 0.5f, -1}, {0, 0.5f, 1}, 0.1f),
            0.0f);
}

TEST(GeometryRay, RayTriangleHitsBothFacesAndMisses) {
  float t = -1.0f;
  EXPECT_TRUE(IntersectRayTriangle({0.5f, 0.5f, 5}, {0, 0, -1}, kA, kB, kC, &t));
  EXPECT_NEAR(t, 5.0f, kTol);
  EXPECT_TRUE(IntersectRayTriangle({0.5f, 0.5f, -2}, {0, 0, 1}, kA, kB, kC, &t));
  EXPECT_NEAR(t, 2.0f, kTol);
  EXPECT_FALSE(IntersectRayTriangle({0.5f, 0.5f, 5}, {0, 0, 1}, kA, kB, kC, &t));   // behind
  EXPECT_FALSE(IntersectRayTriangle({1.5f, 1.5f, 5}, {0, 0, -1}, kA, kB, kC, &t));  // outside
  EXPECT_FALSE(IntersectRayTriangle({0.5f, 0.5f, 5}, {1, 0, 0}, kA, kB, kC, &t));   // parallel
}

// Unit cube [0,1]^3 as 12 outward counter-clockwise triangles.
void UnitCube(std::vector<glm::vec3>* v, std::vector<std::array<uint8_t, 3>>* t) {
  for (int i = 0; i < 8; ++i)
    v->push_back(glm::vec3(static_cast<float>(i & 1), static_cast<float>((i >> 1) & 1),
                           static_cast<float>((i >> 2) & 1)));
  *t = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
}

TEST(GeometryMesh, SignedDistanceToClosedMesh) {
  std::vector<glm::vec3> v;
  std::vector<std::array<uint8_t, 3>> t;
  UnitCube(&v, &t);
  // Outward normals: every triangle's normal points away from the centre.
  for (const auto& tri : t) {
    const glm::vec3 n = glm::cross(v[tri[1]] - v[tri[0]], v[tri[2]] - v[tri[0]]);
    EXPECT_GT(glm::dot(n, v[tri[0]] - glm::vec3(0.5f)), 0.0f);
  }
  MeshDistance d = SignedDistanceToMesh({0.5f, 0.5f, 0.8f}, v, t);
  EXPECT_NEAR(d.signedDistance, -0.2f, 1e-5f);
  EXPECT_NEAR(d.windingNumber, 1.0f, 1e-4f);
  d = SignedDistanceToMesh({0.5f, 0.5f, 1.5f}, v, t);
  EXPECT_NEAR(d.signedDistance, 0.5f, 1e-5f);
  EXPECT_NEAR(d.windingNumber, 0.0f, 1e-4f);
  // Outside near a corner (nearest feature a vertex): distance to the corner, positive.
  d = SignedDistanceToMesh({2, 2, 2}, v, t);
  EXPECT_NEAR(d.signedDistance, std::sqrt(3.0f), 1e-5f);
  // A capsule sinking 0.3 into the top face: penetration r + 0.3 - ... = 0.1 + 0.3.
  EXPECT_NEAR(CapsuleMeshPenetrationDepth({0.5f, 0.7f, 0.5f}, {0.5f, 2, 0.5f}, 0.1f, v, t), 0.4f,
              1e-5f);
  EXPECT_NEAR(CapsuleMeshPenetrationDepth({0.5f, 1.2f, 0.5f}, {0.5f, 2, 0.5f}, 0.1f, v, t), 0.0f,
              1e-6f);
}

// Deterministic pseudo-random numbers in [-1, 1] (a fixed LCG, so failures reproduce).
struct Lcg {
  uint32_t state = 12345u;
  float Next() {
    state = state * 1664525u + 1013904223u;
    return static_cast<float>(state >> 8) / static_cast<float>(1u << 24) * 2.0f - 1.0f;
  }
  glm::vec3 Vec() { return {Next(), Next(), Next()}; }
};

TEST(GeometryTriangle, NoSampledPointOfTheTriangleIsCloser) {
  Lcg rng;
  for (int trial = 0; trial < 200; ++trial) {
    const glm::vec3 a = rng.Vec(), b = rng.Vec(), c = rng.Vec(), p = 2.0f * rng.Vec();
    const TrianglePoint q = ClosestPointOnTriangle(p, a, b, c);
    const float best = glm::length(p - q.point);
    ExpectVec(q.barycentric.x * a + q.barycentric.y * b + q.barycentric.z * c, q.point, 1e-5f);
    EXPECT_NEAR(q.barycentric.x + q.barycentric.y + q.barycentric.z, 1.0f, 1e-5f);
    EXPECT_GE(std::min({q.barycentric.x, q.barycentric.y, q.barycentric.z}), -1e-6f);
    const int n = 40;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const float u = static_cast<float>(i) / n, v = static_cast<float>(j) / n;
        const glm::vec3 s = a + u * (b - a) + v * (c - a);
        ASSERT_GE(glm::length(p - s), best - 1e-5f) << "trial " << trial;
      }
  }
}

TEST(GeometrySegment, NoSampledPairOfPointsIsCloser) {
  Lcg rng;
  for (int trial = 0; trial < 200; ++trial) {
    const glm::vec3 p1 = rng.Vec(), q1 = rng.Vec(), p2 = rng.Vec();
    // Every fourth pair parallel, to exercise that branch too.
    const glm::vec3 q2 = trial % 4 == 0 ? p2 + 0.7f * (q1 - p1) : rng.Vec();
    const SegmentPair r = ClosestPointsBetweenSegments(p1, q1, p2, q2);
    ExpectVec(r.pointFirst, p1 + r.s * (q1 - p1), 1e-5f);
    ExpectVec(r.pointSecond, p2 + r.t * (q2 - p2), 1e-5f);
    const int n = 60;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) {
        const glm::vec3 a = p1 + (static_cast<float>(i) / n) * (q1 - p1);
        const glm::vec3 b = p2 + (static_cast<float>(j) / n) * (q2 - p2);
        ASSERT_GE(glm::length(a - b), r.distance - 1e-5f) << "trial " << trial;
      }
  }
}

}  // namespace
}  // namespace egomap
