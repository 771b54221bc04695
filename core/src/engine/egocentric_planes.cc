// Egocentric planes and their relaxation (METHOD.md section 5, Appendix B).
#include "engine/egocentric_planes.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

#include "engine/geometry.h"

namespace egomap {
namespace {

// The limb a segment belongs to. body_surface.h orders segments limb by limb (upper, lower).
constexpr int LimbIndexOf(int segment) { return segment / 2; }

// The plane index tables, built at compile time: they are read per plane per frame (relaxation,
// IK plane selection), where the loops they replace showed up in the profile.
struct PlaneTables {
  int reference[kLimbSegmentCount][kPlanesPerSegment];  // k-th segment of the other limbs
  int index[kLimbSegmentCount][kLimbSegmentCount];      // EgocentricPlaneIndex, -1 on one limb
};

constexpr PlaneTables BuildPlaneTables() {
  PlaneTables t{};
  for (int i = 0; i < kLimbSegmentCount; ++i) {
    for (int j = 0; j < kLimbSegmentCount; ++j) t.index[i][j] = -1;
    int seen = 0;
    for (int j = 0; j < kLimbSegmentCount; ++j) {
      if (LimbIndexOf(j) == LimbIndexOf(i)) continue;
      t.reference[i][seen] = j;
      t.index[i][j] = i * kPlanesPerSegment + seen;
      ++seen;
    }
  }
  return t;
}
constexpr PlaneTables kPlaneTables = BuildPlaneTables();

// The k-th segment (k in 0..5) of the limbs other than `constrained`'s, in increasing order.
int ReferenceOf(int constrained, int k) {
  if (constrained < 0 || constrained >= kLimbSegmentCount || k < 0 || k >= kPlanesPerSegment)
    return -1;
  return kPlaneTables.reference[constrained][k];
}

WorldPlane DenormaliseOnFrame(const EgocentricPlane& plane, const SurfaceCapsule& reference,
                              const glm::quat& frame);

bool CapsuleIsFinite(const SurfaceCapsule& c) {
  return IsFinite(c.startWorld) && IsFinite(c.endWorld) && IsFinite(c.frameWorld) &&
         std::isfinite(c.radius) && std::isfinite(c.length);
}

void AppendError(std::string* errors, const std::string& what) {
  if (!errors->empty()) errors->append("; ");
  errors->append(what);
}

// Plane ep_{i|j} on posed capsules (METHOD.md section 5, choice: through the middle of the gap
// between the two surfaces along the closest-point line, normal toward i).
EgocentricPlane BuildPlane(const SurfaceCapsule& ci, const SurfaceCapsule& cj,
                           const glm::quat& frameJ, int i, int j) {
  EgocentricPlane plane;
  plane.constrained = i;
  plane.reference = j;
  // Parallel axes: the shared helper returns the middle of the overlap, so the plane does not
  // jump from one end to the other as the segments slide.
  const SegmentPair closest =
      ClosestPointsBetweenSegments(ci.startWorld, ci.endWorld, cj.startWorld, cj.endWorld);
  const float t = closest.t;
  const glm::vec3 axisI = ci.endWorld - ci.startWorld;
  const glm::vec3 axisJ = cj.endWorld - cj.startWorld;
  const glm::vec3 closestI = closest.pointFirst;
  const glm::vec3 closestJ = closest.pointSecond;
  const float lengthJ = glm::length(axisJ);
  const float scale = glm::length(axisI) + lengthJ + ci.radius + cj.radius;
  const float tiny = 1e-6f * scale;

  glm::vec3 delta = closestI - closestJ;
  float distance = glm::length(delta);
  glm::vec3 normal;
  if (distance > tiny) {
    normal = delta / distance;
  } else {
    // Axes meet: perpendicular to j's axis toward i's middle, else j's frame X (documented).
    plane.degenerate = true;
    distance = 0.0f;
    const glm::vec3 axisDirJ = frameJ * glm::vec3(0, 1, 0);
    glm::vec3 toMiddle = 0.5f * (ci.startWorld + ci.endWorld) - closestJ;
    toMiddle -= axisDirJ * glm::dot(toMiddle, axisDirJ);
    const float len = glm::length(toMiddle);
    normal = len > tiny ? toMiddle / len : frameJ * glm::vec3(1, 0, 0);
  }
  const float gap = distance - ci.radius - cj.radius;
  plane.axialFraction = t;
  plane.normalReference = glm::normalize(glm::conjugate(frameJ) * normal);
  plane.halfGapPerLength = lengthJ > tiny ? 0.5f * gap / lengthJ : 0.0f;
  plane.sourceWorld.normalWorld = normal;
  plane.sourceWorld.pointWorld = closestJ + normal * (cj.radius + 0.5f * gap);
  return plane;
}

}  // namespace

int EgocentricPlaneIndex(LimbSegment constrained, LimbSegment reference) {
  const int i = Index(constrained);
  const int j = Index(reference);
  if (i < 0 || i >= kLimbSegmentCount || j < 0 || j >= kLimbSegmentCount) return -1;
  return kPlaneTables.index[i][j];
}

LimbSegment EgocentricPlaneConstrained(int index) {
  return static_cast<LimbSegment>(index / kPlanesPerSegment);
}

LimbSegment EgocentricPlaneReference(int index) {
  return static_cast<LimbSegment>(
      ReferenceOf(index / kPlanesPerSegment, index % kPlanesPerSegment));
}

glm::quat SegmentFrameWorld(const SurfaceCapsule& capsule) {
  const glm::vec3 axis = capsule.endWorld - capsule.startWorld;
  const float len2 = glm::dot(axis, axis);
  const float scale = capsule.radius + capsule.length;
  if (!(len2 > 1e-12f * scale * scale) || len2 <= 0.0f) return glm::normalize(capsule.frameWorld);
  return FrameFromAxes(axis, capsule.frameWorld * glm::vec3(0, 0, 1));
}

std::array<glm::quat, kLimbSegmentCount> SegmentFramesWorld(const PosedSurface& surface) {
  std::array<glm::vec3, kLimbSegmentCount> axis, front;
  std::array<bool, kLimbSegmentCount> tooShort;
  for (int s = 0; s < kLimbSegmentCount; ++s) {
    const SurfaceCapsule& capsule = surface.capsules[s];
    axis[s] = capsule.endWorld - capsule.startWorld;
    front[s] = capsule.frameWorld * glm::vec3(0, 0, 1);
    const float len2 = glm::dot(axis[s], axis[s]);
    const float scale = capsule.radius + capsule.length;
    tooShort[s] = !(len2 > 1e-12f * scale * scale) || len2 <= 0.0f;
  }
  std::array<glm::quat, kLimbSegmentCount> frames;
  FramesFromAxes(axis.data(), front.data(), kLimbSegmentCount, frames.data());
  for (int s = 0; s < kLimbSegmentCount; ++s)
    if (tooShort[s]) frames[s] = glm::normalize(surface.capsules[s].frameWorld);
  return frames;
}

WorldPlane DenormaliseEgocentricPlane(const EgocentricPlane& plane,
                                      const SurfaceCapsule& reference) {
  return DenormaliseOnFrame(plane, reference, SegmentFrameWorld(reference));
}

namespace {
WorldPlane DenormaliseOnFrame(const EgocentricPlane& plane, const SurfaceCapsule& reference,
                              const glm::quat& frame) {
  const glm::vec3 axis = reference.endWorld - reference.startWorld;
  const glm::vec3 normal = glm::normalize(frame * plane.normalReference);
  const float offset = reference.radius + plane.halfGapPerLength * glm::length(axis);
  WorldPlane out;
  out.normalWorld = normal;
  out.pointWorld = reference.startWorld + plane.axialFraction * axis + normal * offset;
  return out;
}
}  // namespace

float CapsuleSignedDistance(const SurfaceCapsule& capsule, const WorldPlane& plane) {
  // Linear along the axis, so the minimum is at an end.
  const float a = glm::dot(plane.normalWorld, capsule.startWorld - plane.pointWorld);
  const float b = glm::dot(plane.normalWorld, capsule.endWorld - plane.pointWorld);
  return std::min(a, b) - capsule.radius;
}

Status ComputeEgocentricPlanes::Validate() const {
  std::string errors;
  if (surface == nullptr) AppendError(&errors, "surface is null");
  if (output == nullptr) AppendError(&errors, "output is null");
  if (surface != nullptr) {
    for (int s = 0; s < kLimbSegmentCount; ++s) {
      const SurfaceCapsule& c = surface->capsules[s];
      const char* name = LimbSegmentName(static_cast<LimbSegment>(s));
      if (!CapsuleIsFinite(c))
        AppendError(&errors, std::string("capsule ") + name + " is not finite");
      if (!(c.radius >= 0.0f))
        AppendError(&errors, std::string("capsule ") + name + " has a negative radius");
      if (!(glm::dot(c.frameWorld, c.frameWorld) > 0.25f))
        AppendError(&errors, std::string("capsule ") + name + " has a non-unit frameWorld");
    }
  }
  if (errors.empty()) return Status::Ok();
  return Status::Error("ComputeEgocentricPlanes: " + errors);
}

Status ComputeEgocentricPlanes::Run() const {
  assert(Validate().ok());
  const std::array<glm::quat, kLimbSegmentCount> frames =
      segmentFrames != nullptr ? *segmentFrames : SegmentFramesWorld(*surface);
  for (int i = 0; i < kLimbSegmentCount; ++i) {
    for (int k = 0; k < kPlanesPerSegment; ++k) {
      const int j = ReferenceOf(i, k);
      output->planes[i * kPlanesPerSegment + k] =
          BuildPlane(surface->capsules[i], surface->capsules[j], frames[j], i, j);
    }
  }
  return Status::Ok();
}

float RelaxationWeight(float d) {
  // 2^-d overflows to +inf for very negative d, which correctly gives k = 0.
  return 1.0f / (1.0f + std::exp2(-d));
}

float RelaxationSigma(float kPrime, float kPlus) {
  const float sum = kPrime + kPlus;
  if (!(sum > 1e-30f)) return 0.5f;
  return kPrime / sum;
}

Status RelaxEgocentricPlanes::Validate() const {
  std::string errors;
  if (surface == nullptr) AppendError(&errors, "surface is null");
  if (planes == nullptr) AppendError(&errors, "planes is null");
  if (output == nullptr) AppendError(&errors, "output is null");
  if (surface != nullptr) {
    for (int s = 0; s < kLimbSegmentCount; ++s) {
      const SurfaceCapsule& c = surface->capsules[s];
      // Names are built only on failure: Validate runs every frame and must not allocate.
      const auto name = [s] {
        return std::string("target capsule ") + LimbSegmentName(static_cast<LimbSegment>(s));
      };
      if (!CapsuleIsFinite(c)) AppendError(&errors, name() + " is not finite");
      // d is measured in units of the constrained segment's radius (METHOD.md section 5).
      if (!(c.radius > 0.0f)) AppendError(&errors, name() + " needs a positive radius");
      if (!(glm::dot(c.frameWorld, c.frameWorld) > 0.25f))
        AppendError(&errors, name() + " has a non-unit frameWorld");
    }
  }
  if (planes != nullptr) {
    for (int p = 0; p < kEgocentricPlaneCount; ++p) {
      const EgocentricPlane& e = planes->planes[p];
      const auto where = [p] { return "plane " + std::to_string(p); };
      if (e.constrained != Index(EgocentricPlaneConstrained(p)) ||
          e.reference != Index(EgocentricPlaneReference(p)))
        AppendError(&errors, where() + " has segments that do not match its index");
      if (!std::isfinite(e.axialFraction) || !std::isfinite(e.halfGapPerLength) ||
          !IsFinite(e.normalReference))
        AppendError(&errors, where() + " is not finite");
      else if (std::fabs(glm::length(e.normalReference) - 1.0f) > 1e-3f)
        AppendError(&errors, where() + " has a non-unit normal");
    }
  }
  if (errors.empty()) return Status::Ok();
  return Status::Error("RelaxEgocentricPlanes: " + errors);
}

Status RelaxEgocentricPlanes::Run() const {
  assert(Validate().ok());
  const std::array<glm::quat, kLimbSegmentCount> frames =
      segmentFrames != nullptr ? *segmentFrames : SegmentFramesWorld(*surface);
  // ep'_{i|j} for every plane first: each is also the ep'_{j|i} that the transposed plane needs.
  for (int p = 0; p < kEgocentricPlaneCount; ++p) {
    const EgocentricPlane& plane = planes->planes[p];
    output->denormalised[p] =
        DenormaliseOnFrame(plane, surface->capsules[plane.reference], frames[plane.reference]);
  }
  for (int p = 0; p < kEgocentricPlaneCount; ++p) {
    const EgocentricPlane& plane = planes->planes[p];
    const int i = plane.constrained;
    const int j = plane.reference;
    const SurfaceCapsule& ci = surface->capsules[i];
    const SurfaceCapsule& cj = surface->capsules[j];
    const WorldPlane prime = output->denormalised[p];

    // ep+: ep'_{j|i} (denormalised on i') moved to the tangent of ls'_j, pointing the other way
    // (Appendix B). Its point is ep''s point projected on it, so it varies continuously.
    const int transposed =
        EgocentricPlaneIndex(static_cast<LimbSegment>(j), static_cast<LimbSegment>(i));
    const WorldPlane& other = output->denormalised[transposed];
    WorldPlane plus;
    plus.normalWorld = -other.normalWorld;
    const float tangentOffset = std::max(glm::dot(plus.normalWorld, cj.startWorld),
                                         glm::dot(plus.normalWorld, cj.endWorld)) +
                                cj.radius;
    plus.pointWorld =
        prime.pointWorld -
        (glm::dot(plus.normalWorld, prime.pointWorld) - tangentOffset) * plus.normalWorld;

    const float dPrime = CapsuleSignedDistance(ci, prime) / ci.radius;
    const float dPlus = CapsuleSignedDistance(ci, plus) / ci.radius;
    const float sigma = RelaxationSigma(RelaxationWeight(dPrime), RelaxationWeight(dPlus));

    // Interpolated plane (Appendix B, Fig. 2e): the plane equations n.x - c are blended, so the
    // relaxed plane turns about the line where ep' and ep+ meet (the pencil of planes) and every
    // point in front of both stays in front of it. Opposite normals blended half and half have no
    // direction: keep the heavier plane (docs/planes-and-ik.md).
    const float offsetPrime = glm::dot(prime.normalWorld, prime.pointWorld);
    glm::vec3 normal = sigma * prime.normalWorld + (1.0f - sigma) * plus.normalWorld;
    float offset = sigma * offsetPrime + (1.0f - sigma) * tangentOffset;
    const float len = glm::length(normal);
    if (len > 1e-4f) {
      normal /= len;
      offset /= len;
    } else if (sigma >= 0.5f) {
      normal = prime.normalWorld;
      offset = offsetPrime;
    } else {
      normal = plus.normalWorld;
      offset = tangentOffset;
    }
    // Its point: the blend of the two planes' points, put on the relaxed plane.
    const glm::vec3 pivot = sigma * prime.pointWorld + (1.0f - sigma) * plus.pointWorld;
    RelaxedPlane& out = output->relaxed[p];
    out.normalWorld = normal;
    out.pointWorld = pivot - (glm::dot(normal, pivot) - offset) * normal;
    out.sigma = sigma;
    out.dPrime = dPrime;
    out.dPlus = dPlus;
    out.constrained = i;
    out.reference = j;
    output->safe[p] = plus;
  }
  return Status::Ok();
}

void PlanesConstrainingSegment(const RelaxedPlanes& planes, LimbSegment segment,
                               const RelaxedPlane** out6) {
  const int i = Index(segment);
  for (int k = 0; k < kPlanesPerSegment; ++k) {
    out6[k] =
        (i >= 0 && i < kLimbSegmentCount) ? &planes.relaxed[i * kPlanesPerSegment + k] : nullptr;
  }
}

}  // namespace egomap
