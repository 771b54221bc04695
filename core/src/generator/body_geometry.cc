#include "generator/body_geometry.h"

#include <algorithm>
#include <cmath>

#include "egomap/generator.h"

namespace egomap::generator {

Status PoseParts(const Asset& asset, const std::vector<glm::mat4>& jointGlobal, PosedParts* out) {
  out->positions.resize(asset.meshes.size());
  out->boxMin.resize(asset.meshes.size());
  out->boxMax.resize(asset.meshes.size());
  for (size_t i = 0; i < asset.meshes.size(); ++i) {
    EGOMAP_RETURN_IF_ERROR(SkinPrimitive(asset, asset.meshes[i], Span<const glm::mat4>(jointGlobal),
                                         &out->positions[i]));
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const glm::vec3& p : out->positions[i]) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    out->boxMin[i] = lo;
    out->boxMax[i] = hi;
  }
  return Status::Ok();
}

int FindPart(const Asset& asset, const std::string& name) {
  for (size_t i = 0; i < asset.meshes.size(); ++i)
    if (asset.meshes[i].name == name) return static_cast<int>(i);
  return -1;
}

namespace {

// Moller-Trumbore; returns t or -1.
float RayTriangle(const glm::vec3& o, const glm::vec3& d, const glm::vec3& a, const glm::vec3& b,
                  const glm::vec3& c) {
  const glm::vec3 e1 = b - a, e2 = c - a;
  const glm::vec3 pv = glm::cross(d, e2);
  const float det = glm::dot(e1, pv);
  if (std::fabs(det) < 1e-14f) return -1.0f;
  const float inv = 1.0f / det;
  const glm::vec3 tv = o - a;
  const float u = glm::dot(tv, pv) * inv;
  if (u < 0.0f || u > 1.0f) return -1.0f;
  const glm::vec3 qv = glm::cross(tv, e1);
  const float v = glm::dot(d, qv) * inv;
  if (v < 0.0f || u + v > 1.0f) return -1.0f;
  return glm::dot(e2, qv) * inv;
}

bool InBox(const glm::vec3& p, const glm::vec3& lo, const glm::vec3& hi, float margin) {
  return p.x >= lo.x - margin && p.y >= lo.y - margin && p.z >= lo.z - margin &&
         p.x <= hi.x + margin && p.y <= hi.y + margin && p.z <= hi.z + margin;
}

}  // namespace

bool InsidePart(const Asset& asset, const PosedParts& posed, int part, const glm::vec3& point) {
  if (!InBox(point, posed.boxMin[part], posed.boxMax[part], 0.0f)) return false;
  // A skewed direction so the ray almost never grazes an edge or a vertex exactly.
  const glm::vec3 d = glm::normalize(glm::vec3(0.5773f, 0.6123f, 0.5402f));
  const std::vector<uint32_t>& idx = asset.meshes[part].indices;
  const std::vector<glm::vec3>& pos = posed.positions[part];
  int crossings = 0;
  for (size_t t = 0; t + 2 < idx.size(); t += 3)
    if (RayTriangle(point, d, pos[idx[t]], pos[idx[t + 1]], pos[idx[t + 2]]) > 0.0f) ++crossings;
  return (crossings & 1) != 0;
}

bool RayCastPart(const Asset& asset, const PosedParts& posed, int part, const glm::vec3& origin,
                 const glm::vec3& direction, float* tOut, glm::vec3* normalOut) {
  const std::vector<uint32_t>& idx = asset.meshes[part].indices;
  const std::vector<glm::vec3>& pos = posed.positions[part];
  float best = 1e30f;
  bool found = false;
  for (size_t t = 0; t + 2 < idx.size(); t += 3) {
    const glm::vec3 &a = pos[idx[t]], &b = pos[idx[t + 1]], &c = pos[idx[t + 2]];
    const float hit = RayTriangle(origin, direction, a, b, c);
    if (hit > 0.0f && hit < best) {
      best = hit;
      *normalOut = glm::normalize(glm::cross(b - a, c - a));
      found = true;
    }
  }
  *tOut = best;
  return found;
}

glm::vec3 ClosestPointOnTriangle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                                 const glm::vec3& c) {
  // Voronoi-region walk (Ericson, Real-Time Collision Detection, 5.1.5).
  const glm::vec3 ab = b - a, ac = c - a, ap = p - a;
  const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0f && d2 <= 0.0f) return a;
  const glm::vec3 bp = p - b;
  const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0f && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0f && d1 >= 0.0f && d3 <= 0.0f) return a + ab * (d1 / (d1 - d3));
  const glm::vec3 cp = p - c;
  const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0f && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0f && d2 >= 0.0f && d6 <= 0.0f) return a + ac * (d2 / (d2 - d6));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0.0f && (d4 - d3) >= 0.0f && (d5 - d6) >= 0.0f)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const float denom = 1.0f / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

namespace {

void VerticesToTriangles(const Asset& asset, const PosedParts& posed, int from, int to,
                         float radius, SkinGap* gap) {
  const glm::vec3 lo = posed.boxMin[from] - glm::vec3(radius);
  const glm::vec3 hi = posed.boxMax[from] + glm::vec3(radius);
  const std::vector<uint32_t>& idx = asset.meshes[to].indices;
  const std::vector<glm::vec3>& pos = posed.positions[to];
  const std::vector<glm::vec3>& pts = posed.positions[from];
  for (size_t t = 0; t + 2 < idx.size(); t += 3) {
    const glm::vec3 &a = pos[idx[t]], &b = pos[idx[t + 1]], &c = pos[idx[t + 2]];
    const glm::vec3 tlo = glm::min(a, glm::min(b, c)), thi = glm::max(a, glm::max(b, c));
    if (tlo.x > hi.x || tlo.y > hi.y || tlo.z > hi.z || thi.x < lo.x || thi.y < lo.y ||
        thi.z < lo.z)
      continue;
    for (const glm::vec3& p : pts) {
      if (!InBox(p, tlo, thi, std::min(radius, gap->distance))) continue;
      const float d = glm::length(p - ClosestPointOnTriangle(p, a, b, c));
      gap->distance = std::min(gap->distance, d);
    }
  }
}

}  // namespace

SkinGap MeasureGap(const Asset& asset, const PosedParts& posed, const std::vector<int>& effector,
                   const std::vector<int>& body, float searchRadius) {
  SkinGap gap;
  gap.distance = searchRadius;
  for (int e : effector) {
    for (int b : body) {
      for (const glm::vec3& p : posed.positions[e])
        if (InsidePart(asset, posed, b, p)) ++gap.insideCount;
      for (const glm::vec3& p : posed.positions[b])
        if (InsidePart(asset, posed, e, p)) ++gap.insideCount;
      VerticesToTriangles(asset, posed, e, b, searchRadius, &gap);
      VerticesToTriangles(asset, posed, b, e, searchRadius, &gap);
    }
  }
  gap.penetrating = gap.insideCount > 0;
  return gap;
}

}  // namespace egomap::generator
