// Contact metrics (METHOD.md section 8).
#include "egomap/metrics.h"

#include <algorithm>
#include <cmath>

#include "engine/denormalization.h"
#include "engine/geometry.h"
#include "eval/contact_metrics.h"

namespace egomap {
namespace {

// Penetration into the trunk counts the outer part of the upper segments only: their joints sit
// inside the trunk at the shoulder and hip by construction.
float TrunkDepth(const SurfaceCapsule& capsule, bool upper, const PosedSurface& surface) {
  if (!upper) return CapsuleTrunkPenetrationDepth(capsule, surface);
  SurfaceCapsule outer = capsule;
  outer.startWorld = glm::mix(capsule.startWorld, capsule.endWorld, 0.5f);
  return CapsuleTrunkPenetrationDepth(outer, surface);
}

bool IsUpper(int segment) {
  LimbSegment s = static_cast<LimbSegment>(segment);
  return UpperSegment(LimbOf(s)) == s;
}

float MaxTrunkDepth(const PosedSurface& surface) {
  float depth = 0.0f;
  for (int s = 0; s < kLimbSegmentCount; ++s)
    depth = std::max(depth, TrunkDepth(surface.capsules[s], IsUpper(s), surface));
  return depth;
}

float MaxCapsuleDepth(const PosedSurface& surface) {
  float depth = 0.0f;
  for (int i = 0; i < kLimbSegmentCount; ++i)
    for (int j = i + 1; j < kLimbSegmentCount; ++j) {
      if (LimbOf(static_cast<LimbSegment>(i)) == LimbOf(static_cast<LimbSegment>(j))) continue;
      // Both upper legs meet at the hips: their overlap near the joints is anatomy, not error.
      depth = std::max(depth, CapsulePenetrationDepth(surface.capsules[i], surface.capsules[j]));
    }
  return depth;
}

}  // namespace

float DistanceToElement(const glm::vec3& pointWorld, const PosedSurface& surface, int element) {
  if (element < kTrunkTriangleCount) {
    const SurfaceTriangle& t = surface.triangles[element];
    return glm::length(pointWorld -
                       ClosestPointOnTriangle(pointWorld, t.aWorld, t.bWorld, t.cWorld).point);
  }
  const SurfaceCapsule& c = surface.capsules[element - kTrunkTriangleCount];
  return SignedDistanceToCapsule(pointWorld, c.startWorld, c.endWorld, c.radius);
}

namespace {

// An effector's own gap to an element (ContactMetricsOptions::effectorExtent): the joint's
// distance to the element (to a capsule's surface) minus the effector's extent toward the
// element's closest point, in the end bone's canonical frame.
float EffectorGap(const glm::vec3& jointWorld, const glm::quat& rotationWorld,
                  const EffectorShape& shape, const PosedSurface& surface, int element) {
  glm::vec3 closest;
  float radius = 0.0f;
  if (element < kTrunkTriangleCount) {
    const SurfaceTriangle& t = surface.triangles[element];
    closest = ClosestPointOnTriangle(jointWorld, t.aWorld, t.bWorld, t.cWorld).point;
  } else {
    const SurfaceCapsule& c = surface.capsules[element - kTrunkTriangleCount];
    closest = ClosestPointOnSegment(jointWorld, c.startWorld, c.endWorld).point;
    radius = c.radius;
  }
  const glm::vec3 toward = closest - jointWorld;
  const float length = glm::length(toward);
  if (!(length > 1e-9f)) return -radius;  // the joint on the element: no direction to it
  return length - radius - EffectorExtent(shape, glm::conjugate(rotationWorld) * (toward / length));
}

const EffectorShape* ShapeOf(const std::array<EffectorShape, kEffectorCount>* effector, int joint) {
  if (effector == nullptr || !IsEndJoint(joint)) return nullptr;
  const EffectorShape& shape = (*effector)[Index(EgocentricJointLimb(joint))];
  return shape.calibrated ? &shape : nullptr;
}

}  // namespace

void MeasureFrameContacts(const HumanoidPose& sourcePose, const PosedSurface& sourceSurface,
                          float sourceHeight, const HumanoidPose& targetPose,
                          const PosedSurface& targetSurface, float targetHeight,
                          const EgocentricPlanes* sourcePlanes,
                          const ContactMetricsOptions& options, FrameContactMetrics* out,
                          const std::array<EffectorShape, kEffectorCount>* sourceEffector,
                          const std::array<EffectorShape, kEffectorCount>* targetEffector) {
  *out = FrameContactMetrics();
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    const int bone = Index(EgocentricJointBone(j));
    const glm::vec3 sourceJoint = sourcePose.positionWorld[bone];
    float best = 1e30f;
    int bestElement = -1;
    for (int e = 0; e < kSurfaceElementCount; ++e) {
      if (!IsElementOfJoint(j, e)) continue;
      if (e < kTrunkTriangleCount && IsDegenerateTriangle(sourceSurface.triangles[e])) continue;
      float d = DistanceToElement(sourceJoint, sourceSurface, e);
      if (d < best) {
        best = d;
        bestElement = e;
      }
    }
    if (bestElement < 0) continue;
    out->element[j] = bestElement;
    out->sourceDistance[j] = best;
    out->targetDistance[j] =
        DistanceToElement(targetPose.positionWorld[bone], targetSurface, bestElement);
    out->inContact[j] = best < options.contactThreshold * sourceHeight;
    std::array<float, kLimbSegmentCount> sourceRadius, targetRadius;
    for (int s = 0; s < kLimbSegmentCount; ++s) {
      sourceRadius[s] = sourceSurface.capsules[s].radius;
      targetRadius[s] = targetSurface.capsules[s].radius;
    }
    out->sourceGap[j] = best - EgocentricJointRadius(sourceRadius, j);
    out->targetGap[j] = out->targetDistance[j] - EgocentricJointRadius(targetRadius, j);
    const EffectorShape* sourceShape = options.effectorExtent ? ShapeOf(sourceEffector, j) : nullptr;
    const EffectorShape* targetShape = options.effectorExtent ? ShapeOf(targetEffector, j) : nullptr;
    if (sourceShape != nullptr && targetShape != nullptr) {
      out->sourceGap[j] = EffectorGap(sourceJoint, sourcePose.rotationWorld[bone], *sourceShape,
                                      sourceSurface, bestElement);
      out->targetGap[j] = EffectorGap(targetPose.positionWorld[bone], targetPose.rotationWorld[bone],
                                      *targetShape, targetSurface, bestElement);
    }
    if (out->inContact[j]) {
      out->contactError[j] =
          std::fabs(out->targetGap[j] / targetHeight - out->sourceGap[j] / sourceHeight);
      out->centreContactError[j] =
          std::fabs(out->targetDistance[j] / targetHeight - out->sourceDistance[j] / sourceHeight);
      out->maxContactError = std::max(out->maxContactError, out->contactError[j]);
      ++out->contactCount;
    }
  }
  const float ratio = targetHeight / sourceHeight;
  out->trunkPenetration =
      std::max(0.0f, MaxTrunkDepth(targetSurface) - ratio * MaxTrunkDepth(sourceSurface));
  out->capsulePenetration =
      std::max(0.0f, MaxCapsuleDepth(targetSurface) - ratio * MaxCapsuleDepth(sourceSurface));
  if (sourcePlanes) {
    for (int k = 0; k < kEgocentricPlaneCount; ++k) {
      const EgocentricPlane& plane = sourcePlanes->planes[k];
      const WorldPlane world =
          DenormaliseEgocentricPlane(plane, targetSurface.capsules[plane.reference]);
      const SurfaceCapsule& c = targetSurface.capsules[plane.constrained];
      const float dStart = glm::dot(world.normalWorld, c.startWorld - world.pointWorld);
      const float dEnd = glm::dot(world.normalWorld, c.endWorld - world.pointWorld);
      // Wholly behind the plane: the segment changed sides, not merely grazed it.
      if (std::max(dStart, dEnd) < 0.0f) ++out->orderViolations;
    }
  }
}

}  // namespace egomap

namespace egomap {

FrameEvaluator::FrameEvaluator(const Character& source, const Character& target,
                               const ContactMetricsOptions& options)
    : source_(source),
      target_(target),
      options_(options),
      sourceGlobal_(source.skeleton.jointCount()),
      targetGlobal_(target.skeleton.jointCount()),
      planes_(std::make_unique<EgocentricPlanes>()) {}

FrameEvaluator::~FrameEvaluator() = default;

Status FrameEvaluator::Measure(Span<const Transform> sourceLocal, Span<const Transform> targetLocal,
                               FrameContactMetrics* out) {
  EGOMAP_RETURN_IF_ERROR(ComputeGlobalMatrices(source_.skeleton, sourceLocal, sourceGlobal_));
  EGOMAP_RETURN_IF_ERROR(ComputeGlobalMatrices(target_.skeleton, targetLocal, targetGlobal_));
  ComputeHumanoidPose(source_, sourceGlobal_, &sourcePose_);
  ComputeHumanoidPose(target_, targetGlobal_, &targetPose_);
  PoseBodySurface(source_.surface, sourcePose_, &sourceSurface_);
  PoseBodySurface(target_.surface, targetPose_, &targetSurface_);
  ComputeEgocentricPlanes planes;
  planes.surface = &sourceSurface_;
  planes.output = planes_.get();
  // The boundary of the evaluator: the poses come from the caller's transforms.
  EGOMAP_RETURN_IF_ERROR(planes.Validate());
  EGOMAP_RETURN_IF_ERROR(planes.Run());
  MeasureFrameContacts(sourcePose_, sourceSurface_, source_.height, targetPose_, targetSurface_,
                       target_.height, planes_.get(), options_, out, &source_.surface.effector,
                       &target_.surface.effector);
  return Status::Ok();
}

}  // namespace egomap
