// Base retarget (METHOD.md section 6): the rotation transfer every engine does, through the
// canonical frames so that T-pose and A-pose rests are reconciled.
#include "engine/base_retarget.h"

#include <cmath>
#include <string>

namespace egomap {

Expected<BaseRetargetMap> BuildBaseRetargetMap(const Character& source, const Character& target) {
  BaseRetargetMap map;
  const int n = target.skeleton.jointCount();
  map.targetJointBone.assign(n, -1);
  for (int b = 0; b < kHumanBoneCount; ++b) {
    int j = target.humanoid.joint[b];
    if (j >= 0 && j < n) map.targetJointBone[j] = b;
  }
  map.targetJointSourceJoint.assign(n, -1);
  for (int j = 0; j < n; ++j) {
    if (map.targetJointBone[j] >= 0) continue;
    int s = source.skeleton.FindJoint(target.skeleton.names[j]);
    if (s >= 0) map.targetJointSourceJoint[j] = s;
  }
  map.targetHipsJoint = target.resolvedJoint[Index(HumanBone::kHips)];
  map.sourceHipsJoint = source.resolvedJoint[Index(HumanBone::kHips)];
  // Yaw between the bodies' forward directions (both horizontal by construction).
  map.facingSourceToTarget = RotationBetween(source.forwardWorld, target.forwardWorld);
  if (!(source.hipsHeight > 0.0f) || !(target.hipsHeight > 0.0f))
    return Status::Error("base retarget: hips height must be positive");
  map.hipsHeightRatio = target.hipsHeight / source.hipsHeight;
  const auto legLength = [](const Character& c) {
    return c.segmentLength[Index(HumanBone::kLeftLowerLeg)] + c.segmentLength[Index(HumanBone::kLeftFoot)] +
           c.segmentLength[Index(HumanBone::kRightLowerLeg)] + c.segmentLength[Index(HumanBone::kRightFoot)];
  };
  const float sourceLeg = legLength(source), targetLeg = legLength(target);
  map.strideRatio = sourceLeg > 0.0f && targetLeg > 0.0f ? targetLeg / sourceLeg : map.hipsHeightRatio;
  return map;
}

Status BaseRetarget::Validate() const {
  std::string errors;
  if (!source) errors += "source is null; ";
  if (!target) errors += "target is null; ";
  if (!map) errors += "map is null; ";
  if (source && sourceGlobalWorld.size() != static_cast<size_t>(source->skeleton.jointCount()))
    errors += "sourceGlobalWorld has " + std::to_string(sourceGlobalWorld.size()) +
              " matrices for " + std::to_string(source->skeleton.jointCount()) + " joints; ";
  if (target) {
    size_t n = static_cast<size_t>(target->skeleton.jointCount());
    if (targetLocalOut.size() != n) errors += "targetLocalOut has the wrong size; ";
    if (targetGlobalWorldOut.size() != n) errors += "targetGlobalWorldOut has the wrong size; ";
    if (map && map->targetJointBone.size() != n) errors += "map was built for another target; ";
  }
  if (errors.empty()) return Status::Ok();
  errors.resize(errors.size() - 2);
  return Status::Error("base retarget: " + errors);
}

void ForwardKinematicsWithGlobalRotations(const Skeleton& skeleton, Span<Transform> local,
                                          Span<const glm::quat> rotationWorld,
                                          Span<const unsigned char> hasRotationWorld,
                                          Span<glm::mat4> globalWorldOut) {
  const int n = skeleton.jointCount();
  for (int i = 0; i < n; ++i) {
    int p = skeleton.parents[i];
    if (hasRotationWorld[i]) {
      glm::quat parentRotation = p < 0 ? glm::quat(1, 0, 0, 0) : RotationOf(globalWorldOut[p]);
      local[i].rotation = glm::normalize(glm::inverse(parentRotation) * rotationWorld[i]);
    }
    globalWorldOut[i] = p < 0 ? ToMatrix(local[i]) : globalWorldOut[p] * ToMatrix(local[i]);
  }
}

Status BaseRetarget::Run() const {
  EGOMAP_RETURN_IF_ERROR(Validate());
  const Skeleton& skel = target->skeleton;
  const int n = skel.jointCount();
  const glm::vec3 sourceHipsWorld = PositionOf(sourceGlobalWorld[map->sourceHipsJoint]);
  const glm::vec3 sourceRestHips = source->restPose.positionWorld[Index(HumanBone::kHips)];
  const glm::vec3 targetRestHips = target->restPose.positionWorld[Index(HumanBone::kHips)];
  // Root translation: height above the floor and horizontal travel scaled by the hips ratio,
  // travel turned into the target's facing.
  glm::vec3 travel = sourceHipsWorld - sourceRestHips;
  travel.y = 0.0f;
  travel = (map->facingSourceToTarget * travel) * (strideTravel ? map->strideRatio : map->hipsHeightRatio);
  glm::vec3 targetHipsWorld = targetRestHips + travel;
  targetHipsWorld.y = target->floorY + (sourceHipsWorld.y - source->floorY) * map->hipsHeightRatio;

  for (int i = 0; i < n; ++i) {
    const int p = skel.parents[i];
    Transform local = target->restLocal[i];
    const int b = map->targetJointBone[i];
    const glm::mat4 parent = p < 0 ? glm::mat4(1.0f) : targetGlobalWorldOut[p];
    if (b >= 0) {
      // Global rotation of the source bone's canonical frame, carried to the target's joint.
      const glm::quat sourceRotationWorld = RotationOf(sourceGlobalWorld[source->resolvedJoint[b]]);
      const glm::quat canonicalWorld =
          CarryCanonicalRotation(*map, sourceRotationWorld * source->jointToCanonical[b]);
      const glm::quat jointWorld = canonicalWorld * glm::inverse(target->jointToCanonical[b]);
      local.rotation = glm::normalize(glm::inverse(RotationOf(parent)) * jointWorld);
    } else if (map->targetJointSourceJoint[i] >= 0) {
      // Same-named extra joint: carry its rotation relative to the rest (local frames).
      const int s = map->targetJointSourceJoint[i];
      const int sp = source->skeleton.parents[s];
      const glm::quat sourceLocal =
          sp < 0 ? RotationOf(sourceGlobalWorld[s])
                 : glm::inverse(RotationOf(sourceGlobalWorld[sp])) * RotationOf(sourceGlobalWorld[s]);
      local.rotation = glm::normalize(target->restLocal[i].rotation *
                                      glm::inverse(source->restLocal[s].rotation) * sourceLocal);
    }
    if (i == map->targetHipsJoint) {
      local.translation = glm::vec3(glm::inverse(parent) * glm::vec4(targetHipsWorld, 1.0f));
    }
    targetLocalOut[i] = local;
    targetGlobalWorldOut[i] = parent * ToMatrix(local);
  }
  return Status::Ok();
}

}  // namespace egomap
