// Closest points, projections and signed distances on the body surface elements (METHOD.md
// sections 2, 3.1, 5 and 8): triangles, segments, capsules and the closed trunk/head mesh.
// Every function is total: degenerate input (zero-length segments, zero-area triangles, a point on
// a capsule axis) gives a defined, documented answer, never NaN. No allocation.
#pragma once
#include <array>
#include <cstdint>

#include "egomap/body_surface.h"
#include "egomap/math.h"
#include "egomap/span.h"

namespace egomap {

// Voronoi region of a triangle that holds the closest point.
enum class TriangleRegion : uint8_t {
  kInside = 0,
  kEdgeAB,
  kEdgeBC,
  kEdgeCA,
  kVertexA,
  kVertexB,
  kVertexC,
};
const char* TriangleRegionName(TriangleRegion r);  // "inside", "edgeAB", ..., "vertexC"

struct TrianglePoint {
  glm::vec3 point{0.0f};
  glm::vec3 barycentric{1.0f, 0.0f, 0.0f};  // point = u a + v b + w c, u + v + w = 1, all >= 0
  TriangleRegion region = TriangleRegion::kVertexA;
};

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5). A degenerate
// (zero-area) triangle is treated as its three edges.
TrianglePoint ClosestPointOnTriangle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                                     const glm::vec3& c);
// The two halves of ClosestPointOnTriangle, for one triangle tested against many points (the 8
// egocentric joints): whether it takes the degenerate (three edges) branch, and the closest point
// when it does not. ClosestPointOnTriangle(p, a, b, c) is exactly
// IsZeroAreaTriangle(a, b, c) ? <three edges> : ClosestPointOnProperTriangle(p, a, b, c).
bool IsZeroAreaTriangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c);
TrianglePoint ClosestPointOnProperTriangle(const glm::vec3& p, const glm::vec3& a,
                                           const glm::vec3& b, const glm::vec3& c);

struct SegmentPoint {
  glm::vec3 point{0.0f};
  float t = 0.0f;  // point = a + t (b - a), t in [0, 1]; 0 for a zero-length segment
};
SegmentPoint ClosestPointOnSegment(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b);

struct SegmentPair {
  float s = 0.0f;  // on the first segment: p1 + s (q1 - p1)
  float t = 0.0f;  // on the second segment: p2 + t (q2 - p2)
  glm::vec3 pointFirst{0.0f};
  glm::vec3 pointSecond{0.0f};
  float distance = 0.0f;
  bool parallel = false;  // the lines are parallel (or a segment has zero length)
};
// Closest points between segments p1q1 and p2q2. Parallel overlapping segments have a whole
// interval of closest pairs: the middle of the overlap is returned, so the answer is stable and
// symmetric. Zero-length segments are points.
SegmentPair ClosestPointsBetweenSegments(const glm::vec3& p1, const glm::vec3& q1,
                                         const glm::vec3& p2, const glm::vec3& q2);

struct CapsuleProjection {
  glm::vec3 point{0.0f};        // reference point x on the capsule surface (METHOD.md 3.1)
  glm::vec3 axisPoint{0.0f};    // c, the closest point of the axis
  glm::vec3 normal{0.0f};       // radial unit direction (x - c) / r, the surface normal at x
  float t = 0.0f;               // axial fraction of c, in [0, 1]
  float signedDistance = 0.0f;  // |p - c| - r: negative inside
  bool onAxis = false;          // p was on the axis: `normal` is the fallback direction
};
// Projection of p on the capsule with axis ab and radius r: x = c + r (p - c) / |p - c|.
// When p is on the axis (|p - c| below 1e-6 of the capsule's size) the radial direction is
// undefined: `fallbackNormal` made perpendicular to the axis is used (and if it is parallel to
// the axis, a stable perpendicular of the axis). At a cap, c is an end point and the normal may
// point along the axis.
CapsuleProjection ProjectOnCapsule(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                                   float radius, const glm::vec3& fallbackNormal);
// Same, for a posed capsule; the fallback is the capsule frame's +Z (the body's forward at rest).
CapsuleProjection ProjectOnCapsule(const glm::vec3& p, const SurfaceCapsule& capsule);

float SignedDistanceToCapsule(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                              float radius);

// Distance between the surfaces of two capsules (negative when they overlap) and the depth by
// which they interpenetrate (max(0, -distance)).
float CapsuleCapsuleSignedDistance(const glm::vec3& a0, const glm::vec3& b0, float r0,
                                   const glm::vec3& a1, const glm::vec3& b1, float r1);
float CapsulePenetrationDepth(const glm::vec3& a0, const glm::vec3& b0, float r0,
                              const glm::vec3& a1, const glm::vec3& b1, float r1);
float CapsulePenetrationDepth(const SurfaceCapsule& first, const SurfaceCapsule& second);

// Ray origin + t dir (t >= 0) against triangle abc, both faces (Moller-Trumbore). Writes the ray
// parameter of the hit.
bool IntersectRayTriangle(const glm::vec3& origin, const glm::vec3& dir, const glm::vec3& a,
                          const glm::vec3& b, const glm::vec3& c, float* tOut);

// Signed distance of p to a closed triangle mesh: unsigned distance to the nearest triangle,
// negative when p is inside. Inside = generalised winding number above 1/2 (robust at edges and
// vertices, where the nearest triangle's normal is not). Zero-area triangles are skipped.
struct MeshDistance {
  float signedDistance = 0.0f;
  int triangle = -1;  // nearest triangle, -1 when the mesh has no usable triangle
  TrianglePoint closest;
  float windingNumber = 0.0f;
};
MeshDistance SignedDistanceToMesh(const glm::vec3& p, Span<const glm::vec3> vertices,
                                  Span<const std::array<uint8_t, 3>> triangles);
// The posed trunk/head mesh (GetTrunkTopology triangles on out.verticesWorld).
MeshDistance SignedDistanceToTrunk(const glm::vec3& p, const PosedSurface& surface);

// Depth by which a capsule enters a closed mesh: max over `samples` points of its axis of
// r - signedDistance(axis point), floored at 0. Exact for the sampled points; between samples it
// may under-estimate by at most the sagitta of the mesh curvature over length / (samples - 1).
float CapsuleMeshPenetrationDepth(const glm::vec3& a, const glm::vec3& b, float radius,
                                  Span<const glm::vec3> vertices,
                                  Span<const std::array<uint8_t, 3>> triangles, int samples = 17);
float CapsuleTrunkPenetrationDepth(const SurfaceCapsule& capsule, const PosedSurface& surface,
                                   int samples = 17);

}  // namespace egomap
