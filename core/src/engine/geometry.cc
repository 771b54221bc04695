#include "engine/geometry.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/constants.hpp>
#include <limits>

namespace egomap {
namespace {

float Clamp01(float x) { return x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x); }

// A unit vector perpendicular to unit u, chosen the same way every time.
glm::vec3 StablePerpendicular(const glm::vec3& u) {
  glm::vec3 helper = std::fabs(u.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  return glm::normalize(glm::cross(u, helper));
}

// Zero-area triangle: the closest of its three edges (an edge region, or a vertex region at the
// edge's ends).
TrianglePoint ClosestPointOnDegenerateTriangle(const glm::vec3& p, const glm::vec3& a,
                                               const glm::vec3& b, const glm::vec3& c) {
  const SegmentPoint onAb = ClosestPointOnSegment(p, a, b);
  const SegmentPoint onBc = ClosestPointOnSegment(p, b, c);
  const SegmentPoint onCa = ClosestPointOnSegment(p, c, a);
  const float dAb = glm::dot(p - onAb.point, p - onAb.point);
  const float dBc = glm::dot(p - onBc.point, p - onBc.point);
  const float dCa = glm::dot(p - onCa.point, p - onCa.point);
  TrianglePoint out;
  if (dAb <= dBc && dAb <= dCa) {
    out.point = onAb.point;
    out.barycentric = {1.0f - onAb.t, onAb.t, 0.0f};
    out.region = onAb.t <= 0.0f   ? TriangleRegion::kVertexA
                 : onAb.t >= 1.0f ? TriangleRegion::kVertexB
                                  : TriangleRegion::kEdgeAB;
  } else if (dBc <= dCa) {
    out.point = onBc.point;
    out.barycentric = {0.0f, 1.0f - onBc.t, onBc.t};
    out.region = onBc.t <= 0.0f   ? TriangleRegion::kVertexB
                 : onBc.t >= 1.0f ? TriangleRegion::kVertexC
                                  : TriangleRegion::kEdgeBC;
  } else {
    out.point = onCa.point;
    out.barycentric = {onCa.t, 0.0f, 1.0f - onCa.t};
    out.region = onCa.t <= 0.0f   ? TriangleRegion::kVertexC
                 : onCa.t >= 1.0f ? TriangleRegion::kVertexA
                                  : TriangleRegion::kEdgeCA;
  }
  return out;
}

bool IsDegenerate(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  const glm::vec3 ab = b - a, ac = c - a;
  const glm::vec3 n = glm::cross(ab, ac);
  const float scale = glm::dot(ab, ab) * glm::dot(ac, ac);
  // sin^2 of the angle at a below 1e-12, or a zero edge.
  return !(glm::dot(n, n) > 1e-12f * scale) || scale == 0.0f;
}

// Solid angle of triangle abc seen from p (Van Oosterom and Strackee 1983), signed positive when
// the triangle is counter-clockwise seen from p's side opposite its normal, i.e. p is behind it.
float SolidAngle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  const glm::vec3 va = a - p, vb = b - p, vc = c - p;
  const float la = glm::length(va), lb = glm::length(vb), lc = glm::length(vc);
  const float triple = glm::dot(va, glm::cross(vb, vc));
  const float denom =
      la * lb * lc + glm::dot(va, vb) * lc + glm::dot(va, vc) * lb + glm::dot(vb, vc) * la;
  if (triple == 0.0f && denom == 0.0f) return 0.0f;
  return 2.0f * std::atan2(triple, denom);
}

}  // namespace

const char* TriangleRegionName(TriangleRegion r) {
  switch (r) {
    case TriangleRegion::kInside:
      return "inside";
    case TriangleRegion::kEdgeAB:
      return "edgeAB";
    case TriangleRegion::kEdgeBC:
      return "edgeBC";
    case TriangleRegion::kEdgeCA:
      return "edgeCA";
    case TriangleRegion::kVertexA:
      return "vertexA";
    case TriangleRegion::kVertexB:
      return "vertexB";
    case TriangleRegion::kVertexC:
      return "vertexC";
  }
  return "unknown";
}

TrianglePoint ClosestPointOnTriangle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                                     const glm::vec3& c) {
  if (IsDegenerate(a, b, c)) return ClosestPointOnDegenerateTriangle(p, a, b, c);
  return ClosestPointOnProperTriangle(p, a, b, c);
}

bool IsZeroAreaTriangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  return IsDegenerate(a, b, c);
}

TrianglePoint ClosestPointOnProperTriangle(const glm::vec3& p, const glm::vec3& a,
                                           const glm::vec3& b, const glm::vec3& c) {
  TrianglePoint out;
  const glm::vec3 ab = b - a, ac = c - a, ap = p - a;
  const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0f && d2 <= 0.0f) {
    out.point = a;
    out.barycentric = {1, 0, 0};
    out.region = TriangleRegion::kVertexA;
    return out;
  }
  const glm::vec3 bp = p - b;
  const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0f && d4 <= d3) {
    out.point = b;
    out.barycentric = {0, 1, 0};
    out.region = TriangleRegion::kVertexB;
    return out;
  }
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0f && d1 >= 0.0f && d3 <= 0.0f) {
    const float v = d1 / (d1 - d3);
    out.point = a + v * ab;
    out.barycentric = {1.0f - v, v, 0.0f};
    out.region = TriangleRegion::kEdgeAB;
    return out;
  }
  const glm::vec3 cp = p - c;
  const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0f && d5 <= d6) {
    out.point = c;
    out.barycentric = {0, 0, 1};
    out.region = TriangleRegion::kVertexC;
    return out;
  }
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0f && d2 >= 0.0f && d6 <= 0.0f) {
    const float w = d2 / (d2 - d6);
    out.point = a + w * ac;
    out.barycentric = {1.0f - w, 0.0f, w};
    out.region = TriangleRegion::kEdgeCA;
    return out;
  }
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0.0f && (d4 - d3) >= 0.0f && (d5 - d6) >= 0.0f) {
    const float w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    out.point = b + w * (c - b);
    out.barycentric = {0.0f, 1.0f - w, w};
    out.region = TriangleRegion::kEdgeBC;
    return out;
  }
  const float denom = 1.0f / (va + vb + vc);
  const float v = vb * denom, w = vc * denom;
  out.point = a + ab * v + ac * w;
  out.barycentric = {1.0f - v - w, v, w};
  out.region = TriangleRegion::kInside;
  return out;
}

SegmentPoint ClosestPointOnSegment(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b) {
  SegmentPoint out;
  const glm::vec3 ab = b - a;
  const float len2 = glm::dot(ab, ab);
  if (!(len2 > 0.0f)) {
    out.point = a;
    out.t = 0.0f;
    return out;
  }
  out.t = Clamp01(glm::dot(p - a, ab) / len2);
  out.point = a + out.t * ab;
  return out;
}

SegmentPair ClosestPointsBetweenSegments(const glm::vec3& p1, const glm::vec3& q1,
                                         const glm::vec3& p2, const glm::vec3& q2) {
  // Ericson, Real-Time Collision Detection 5.1.9, with the parallel case resolved to the middle
  // of the overlap instead of an arbitrary end.
  constexpr float kZeroLength2 = 1e-12f;  // (1 micrometre)^2
  SegmentPair out;
  const glm::vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const float a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
  float s = 0.0f, t = 0.0f;
  if (a <= kZeroLength2 && e <= kZeroLength2) {
    out.parallel = true;
  } else if (a <= kZeroLength2) {
    t = Clamp01(f / e);
    out.parallel = true;
  } else {
    const float c = glm::dot(d1, r);
    if (e <= kZeroLength2) {
      s = Clamp01(-c / a);
      out.parallel = true;
    } else {
      const float b = glm::dot(d1, d2);
      const float denom = a * e - b * b;
      if (denom > 1e-6f * a * e) {
        s = Clamp01((b * f - c * e) / denom);
      } else {
        out.parallel = true;
        // Projections of the second segment's ends on the first segment's parameter.
        const float s0 = -c / a, s1 = (b - c) / a;
        const float lo = std::max(0.0f, std::min(s0, s1));
        const float hi = std::min(1.0f, std::max(s0, s1));
        if (lo <= hi) {
          s = 0.5f * (lo + hi);
        } else {
          s = std::max(s0, s1) < 0.0f ? 0.0f : 1.0f;
        }
      }
      t = (b * s + f) / e;
      if (t < 0.0f) {
        t = 0.0f;
        s = Clamp01(-c / a);
      } else if (t > 1.0f) {
        t = 1.0f;
        s = Clamp01((b - c) / a);
      }
    }
  }
  out.s = s;
  out.t = t;
  out.pointFirst = p1 + s * d1;
  out.pointSecond = p2 + t * d2;
  out.distance = glm::length(out.pointFirst - out.pointSecond);
  return out;
}

CapsuleProjection ProjectOnCapsule(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                                   float radius, const glm::vec3& fallbackNormal) {
  CapsuleProjection out;
  const SegmentPoint onAxis = ClosestPointOnSegment(p, a, b);
  out.axisPoint = onAxis.point;
  out.t = onAxis.t;
  const glm::vec3 d = p - onAxis.point;
  const float len = glm::length(d);
  const glm::vec3 axis = b - a;
  const float axisLength = glm::length(axis);
  const float size = std::max(radius + axisLength, 1e-3f);
  if (len > 1e-6f * size) {
    out.normal = d / len;
  } else {
    // METHOD.md 3.1 divides by |p - c|: on the axis, take the fallback direction, made radial.
    out.onAxis = true;
    glm::vec3 n = fallbackNormal;
    if (axisLength > 0.0f) {
      const glm::vec3 u = axis / axisLength;
      n -= u * glm::dot(n, u);
      const float nl = glm::length(n);
      n = nl > 1e-6f ? n / nl : StablePerpendicular(u);
    } else {
      const float nl = glm::length(n);
      n = nl > 1e-6f ? n / nl : glm::vec3(0, 0, 1);
    }
    out.normal = n;
  }
  out.point = out.axisPoint + radius * out.normal;
  out.signedDistance = len - radius;
  return out;
}

CapsuleProjection ProjectOnCapsule(const glm::vec3& p, const SurfaceCapsule& capsule) {
  return ProjectOnCapsule(p, capsule.startWorld, capsule.endWorld, capsule.radius,
                          capsule.frameWorld * glm::vec3(0, 0, 1));
}

float SignedDistanceToCapsule(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                              float radius) {
  return glm::length(p - ClosestPointOnSegment(p, a, b).point) - radius;
}

float CapsuleCapsuleSignedDistance(const glm::vec3& a0, const glm::vec3& b0, float r0,
                                   const glm::vec3& a1, const glm::vec3& b1, float r1) {
  return ClosestPointsBetweenSegments(a0, b0, a1, b1).distance - r0 - r1;
}

float CapsulePenetrationDepth(const glm::vec3& a0, const glm::vec3& b0, float r0,
                              const glm::vec3& a1, const glm::vec3& b1, float r1) {
  return std::max(0.0f, -CapsuleCapsuleSignedDistance(a0, b0, r0, a1, b1, r1));
}

float CapsulePenetrationDepth(const SurfaceCapsule& first, const SurfaceCapsule& second) {
  return CapsulePenetrationDepth(first.startWorld, first.endWorld, first.radius, second.startWorld,
                                 second.endWorld, second.radius);
}

bool IntersectRayTriangle(const glm::vec3& origin, const glm::vec3& dir, const glm::vec3& a,
                          const glm::vec3& b, const glm::vec3& c, float* tOut) {
  const glm::vec3 e1 = b - a, e2 = c - a;
  const glm::vec3 pv = glm::cross(dir, e2);
  const float det = glm::dot(e1, pv);
  const float scale = glm::dot(e1, e1) * glm::dot(e2, e2) * glm::dot(dir, dir);
  if (!(det * det > 1e-14f * scale)) return false;  // ray parallel to the plane, or degenerate
  const float inv = 1.0f / det;
  const glm::vec3 tv = origin - a;
  const float u = glm::dot(tv, pv) * inv;
  if (u < 0.0f || u > 1.0f) return false;
  const glm::vec3 qv = glm::cross(tv, e1);
  const float v = glm::dot(dir, qv) * inv;
  if (v < 0.0f || u + v > 1.0f) return false;
  const float t = glm::dot(e2, qv) * inv;
  if (!(t >= 0.0f)) return false;
  *tOut = t;
  return true;
}

MeshDistance SignedDistanceToMesh(const glm::vec3& p, Span<const glm::vec3> vertices,
                                  Span<const std::array<uint8_t, 3>> triangles) {
  MeshDistance out;
  float best = std::numeric_limits<float>::infinity();
  float solidAngle = 0.0f;
  const size_t n = vertices.size();
  for (size_t i = 0; i < triangles.size(); ++i) {
    const auto& tri = triangles[i];
    if (tri[0] >= n || tri[1] >= n || tri[2] >= n) continue;
    const glm::vec3& a = vertices[tri[0]];
    const glm::vec3& b = vertices[tri[1]];
    const glm::vec3& c = vertices[tri[2]];
    solidAngle += SolidAngle(p, a, b, c);
    if (IsDegenerate(a, b, c)) continue;
    const TrianglePoint q = ClosestPointOnTriangle(p, a, b, c);
    const float d2 = glm::dot(p - q.point, p - q.point);
    if (d2 < best) {
      best = d2;
      out.triangle = static_cast<int>(i);
      out.closest = q;
    }
  }
  out.windingNumber = solidAngle / (4.0f * glm::pi<float>());
  if (out.triangle < 0) return out;
  const float distance = std::sqrt(best);
  out.signedDistance = out.windingNumber > 0.5f ? -distance : distance;
  return out;
}

MeshDistance SignedDistanceToTrunk(const glm::vec3& p, const PosedSurface& surface) {
  const TrunkTopology& topology = GetTrunkTopology();
  return SignedDistanceToMesh(p, Span<const glm::vec3>(surface.verticesWorld),
                              Span<const std::array<uint8_t, 3>>(topology.triangles));
}

float CapsuleMeshPenetrationDepth(const glm::vec3& a, const glm::vec3& b, float radius,
                                  Span<const glm::vec3> vertices,
                                  Span<const std::array<uint8_t, 3>> triangles, int samples) {
  samples = std::max(2, std::min(samples, 1024));
  float depth = 0.0f;
  for (int i = 0; i < samples; ++i) {
    const float t = static_cast<float>(i) / static_cast<float>(samples - 1);
    const MeshDistance d = SignedDistanceToMesh(a + t * (b - a), vertices, triangles);
    if (d.triangle < 0) return 0.0f;
    depth = std::max(depth, radius - d.signedDistance);
  }
  return depth;
}

float CapsuleTrunkPenetrationDepth(const SurfaceCapsule& capsule, const PosedSurface& surface,
                                   int samples) {
  const TrunkTopology& topology = GetTrunkTopology();
  return CapsuleMeshPenetrationDepth(capsule.startWorld, capsule.endWorld, capsule.radius,
                                     Span<const glm::vec3>(surface.verticesWorld),
                                     Span<const std::array<uint8_t, 3>>(topology.triangles),
                                     samples);
}

}  // namespace egomap
