// ClosestPointOnProperTriangle over every trunk triangle at once, in structure-of-arrays lanes
// (docs/egocentric-coordinates.md "Cost"): the egocentric coordinates and the trunk
// clearance project a point on all 58 triangles, whose regions differ from triangle to triangle.
#pragma once

#include <array>

#include "egomap/body_surface.h"
#include "lanes.h"

namespace egomap::lanes {

// The triangles' vertices and edges, one array per component.
struct TriangleLanes {
  static constexpr int kCount = kTrunkTriangleCount;
  std::array<float, kCount> ax, ay, az, bx, by, bz, cx, cy, cz;
  std::array<float, kCount> abx, aby, abz, acx, acy, acz, bcx, bcy, bcz;  // b - a, c - a, c - b
};

inline void LoadTriangleLanes(const PosedSurface& surface, TriangleLanes* out) {
  for (int t = 0; t < TriangleLanes::kCount; ++t) {
    const SurfaceTriangle& tri = surface.triangles[t];
    out->ax[t] = tri.aWorld.x;
    out->ay[t] = tri.aWorld.y;
    out->az[t] = tri.aWorld.z;
    out->bx[t] = tri.bWorld.x;
    out->by[t] = tri.bWorld.y;
    out->bz[t] = tri.bWorld.z;
    out->cx[t] = tri.cWorld.x;
    out->cy[t] = tri.cWorld.y;
    out->cz[t] = tri.cWorld.z;
  }
  for (int t = 0; t < TriangleLanes::kCount; ++t) {
    out->abx[t] = out->bx[t] - out->ax[t];
    out->aby[t] = out->by[t] - out->ay[t];
    out->abz[t] = out->bz[t] - out->az[t];
    out->acx[t] = out->cx[t] - out->ax[t];
    out->acy[t] = out->cy[t] - out->ay[t];
    out->acz[t] = out->cz[t] - out->az[t];
    out->bcx[t] = out->cx[t] - out->bx[t];
    out->bcy[t] = out->cy[t] - out->by[t];
    out->bcz[t] = out->cz[t] - out->bz[t];
  }
}

// Closest points of p on the triangles and their barycentrics.
struct TrianglePointLanes {
  std::array<float, TriangleLanes::kCount> x, y, z, u, v, w;
};

// ClosestPointOnProperTriangle (geometry.cc, Ericson 5.1.5) for every triangle, bit for bit: each
// region's point is computed in every lane and the first region whose test holds is selected, so
// there is no branch to mispredict and the loop vectorises. Zero-area triangles are not handled
// (the caller takes ClosestPointOnTriangle for those).
inline void ClosestPointsOnProperTriangles(const glm::vec3& point, const TriangleLanes& t,
                                           TrianglePointLanes* out) {
  const float px = point.x, py = point.y, pz = point.z;  // not reloaded through `out`
  for (int i = 0; i < TriangleLanes::kCount; ++i) {
    const float apx = px - t.ax[i], apy = py - t.ay[i], apz = pz - t.az[i];
    const float d1 = t.abx[i] * apx + t.aby[i] * apy + t.abz[i] * apz;
    const float d2 = t.acx[i] * apx + t.acy[i] * apy + t.acz[i] * apz;
    const float bpx = px - t.bx[i], bpy = py - t.by[i], bpz = pz - t.bz[i];
    const float d3 = t.abx[i] * bpx + t.aby[i] * bpy + t.abz[i] * bpz;
    const float d4 = t.acx[i] * bpx + t.acy[i] * bpy + t.acz[i] * bpz;
    const float vc = d1 * d4 - d3 * d2;
    const float cpx = px - t.cx[i], cpy = py - t.cy[i], cpz = pz - t.cz[i];
    const float d5 = t.abx[i] * cpx + t.aby[i] * cpy + t.abz[i] * cpz;
    const float d6 = t.acx[i] * cpx + t.acy[i] * cpy + t.acz[i] * cpz;
    const float vb = d5 * d2 - d1 * d6;
    const float va = d3 * d6 - d5 * d4;
    // The region tests, in ClosestPointOnProperTriangle's order (& for no branches).
    const bool vertexA = (d1 <= 0.0f) & (d2 <= 0.0f);
    const bool vertexB = (d3 >= 0.0f) & (d4 <= d3);
    const bool edgeAB = (vc <= 0.0f) & (d1 >= 0.0f) & (d3 <= 0.0f);
    const bool vertexC = (d6 >= 0.0f) & (d5 <= d6);
    const bool edgeCA = (vb <= 0.0f) & (d2 >= 0.0f) & (d6 <= 0.0f);
    const bool edgeBC = (va <= 0.0f) & ((d4 - d3) >= 0.0f) & ((d5 - d6) >= 0.0f);
    // Inside: v = vb / (va + vb + vc), w = vc / (va + vb + vc), as vb * (1 / sum).
    const float denom = 1.0f / (va + vb + vc);
    const float vIn = vb * denom, wIn = vc * denom;
    float x = t.ax[i] + t.abx[i] * vIn + t.acx[i] * wIn;
    float y = t.ay[i] + t.aby[i] * vIn + t.acy[i] * wIn;
    float z = t.az[i] + t.abz[i] * vIn + t.acz[i] * wIn;
    float u = 1.0f - vIn - wIn, v = vIn, w = wIn;
    // Later regions first, so the earliest test that holds is the one left.
    const float wBc = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    x = Select(edgeBC, t.bx[i] + wBc * t.bcx[i], x);
    y = Select(edgeBC, t.by[i] + wBc * t.bcy[i], y);
    z = Select(edgeBC, t.bz[i] + wBc * t.bcz[i], z);
    u = Select(edgeBC, 0.0f, u);
    v = Select(edgeBC, 1.0f - wBc, v);
    w = Select(edgeBC, wBc, w);
    const float wCa = d2 / (d2 - d6);
    x = Select(edgeCA, t.ax[i] + wCa * t.acx[i], x);
    y = Select(edgeCA, t.ay[i] + wCa * t.acy[i], y);
    z = Select(edgeCA, t.az[i] + wCa * t.acz[i], z);
    u = Select(edgeCA, 1.0f - wCa, u);
    v = Select(edgeCA, 0.0f, v);
    w = Select(edgeCA, wCa, w);
    x = Select(vertexC, t.cx[i], x);
    y = Select(vertexC, t.cy[i], y);
    z = Select(vertexC, t.cz[i], z);
    u = Select(vertexC, 0.0f, u);
    v = Select(vertexC, 0.0f, v);
    w = Select(vertexC, 1.0f, w);
    const float vAb = d1 / (d1 - d3);
    x = Select(edgeAB, t.ax[i] + vAb * t.abx[i], x);
    y = Select(edgeAB, t.ay[i] + vAb * t.aby[i], y);
    z = Select(edgeAB, t.az[i] + vAb * t.abz[i], z);
    u = Select(edgeAB, 1.0f - vAb, u);
    v = Select(edgeAB, vAb, v);
    w = Select(edgeAB, 0.0f, w);
    x = Select(vertexB, t.bx[i], x);
    y = Select(vertexB, t.by[i], y);
    z = Select(vertexB, t.bz[i], z);
    u = Select(vertexB, 0.0f, u);
    v = Select(vertexB, 1.0f, v);
    w = Select(vertexB, 0.0f, w);
    out->x[i] = Select(vertexA, t.ax[i], x);
    out->y[i] = Select(vertexA, t.ay[i], y);
    out->z[i] = Select(vertexA, t.az[i], z);
    out->u[i] = Select(vertexA, 1.0f, u);
    out->v[i] = Select(vertexA, 0.0f, v);
    out->w[i] = Select(vertexA, 0.0f, w);
  }
}

}  // namespace egomap::lanes
