// The retargeter (METHOD.md pipeline): source surface -> egocentric coordinates and planes;
// base retarget -> target surface -> denormalised joint targets and relaxed planes -> limb IK.
// Everything is allocated in Create(); Retarget() only writes into those buffers.
#include "egomap/retargeter.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "engine/arm_pair.h"
#include "engine/base_retarget.h"
#include "engine/contact_anchor.h"
#include "engine/denormalization.h"
#include "engine/egocentric_coordinates.h"
#include "engine/egocentric_planes.h"
#include "engine/foot_planting.h"
#include "engine/geometry.h"
#include "engine/leg_contact.h"
#include "engine/limb_ik.h"
#include "engine/reach_lean.h"
#include "engine/trunk_clearance.h"

namespace egomap {

namespace {

// 1 when x is NaN or infinite. Branch-free (| rather than ||), so the checks below compile to
// straight-line code over every field.
inline unsigned NotFinite(float x) { return !(std::fabs(x) <= std::numeric_limits<float>::max()); }
inline unsigned NotFinite(const glm::vec3& v) {
  return NotFinite(v.x) | NotFinite(v.y) | NotFinite(v.z);
}
inline unsigned NotFinite(const glm::quat& q) {
  return NotFinite(q.x) | NotFinite(q.y) | NotFinite(q.z) | NotFinite(q.w);
}

// Every field of the pose / posed surface is finite: the per-frame check standing for the
// egocentric stages' Validate() on the inputs the retargeter builds from finite joints.
bool IsFinite(const HumanoidPose& pose) {
  unsigned bad = 0;
  for (int b = 0; b < kHumanBoneCount; ++b)
    bad |= NotFinite(pose.positionWorld[b]) | NotFinite(pose.rotationWorld[b]);
  return bad == 0;
}
bool CapsulesFinite(const PosedSurface& surface) {
  unsigned bad = 0;
  for (const SurfaceCapsule& c : surface.capsules)
    bad |= NotFinite(c.startWorld) | NotFinite(c.endWorld) | NotFinite(c.radius) |
           NotFinite(c.frameWorld) | NotFinite(c.length);
  return bad == 0;
}
bool IsFinite(const PosedSurface& surface) {
  unsigned bad = 0;
  for (const glm::vec3& v : surface.verticesWorld) bad |= NotFinite(v);
  for (const SurfaceTriangle& t : surface.triangles)
    bad |= NotFinite(t.aWorld) | NotFinite(t.bWorld) | NotFinite(t.cWorld) |
           NotFinite(t.normalWorld) | NotFinite(t.frameWorld) | NotFinite(t.area);
  return bad == 0 && CapsulesFinite(surface);
}

bool RadiiAndHeightPositive(const Character& c) {
  for (float r : c.surface.capsuleRadius)
    if (!(std::isfinite(r) && r > 0.0f)) return false;
  return std::isfinite(c.height) && c.height > 0.0f;
}

}  // namespace

struct Retargeter::Impl {
  Character source;
  Character target;
  RetargetOptions options;
  BaseRetargetMap map;
  // Per-frame buffers, sized once.
  std::vector<glm::mat4> sourceGlobal;
  std::vector<Transform> targetLocal;
  std::vector<glm::mat4> targetGlobal;
  std::vector<glm::quat> targetRotationWorld;
  std::vector<unsigned char> hasTargetRotation;
  std::vector<Transform> clipSourceLocal;
  HumanoidPose sourcePose;
  HumanoidPose targetPose;
  PosedSurface sourceSurface;
  PosedSurface targetSurface;
  // ComputeTriangleTests of both surfaces, once per pose (the trunk/head does not move in a later
  // pass).
  TriangleTests sourceTriangles;
  TriangleTests targetTriangles;
  // SegmentFramesWorld of each posed surface, for the stages that read it (once per pose).
  std::array<glm::quat, kLimbSegmentCount> sourceSegmentFrames;
  std::array<glm::quat, kLimbSegmentCount> targetSegmentFrames;
  EgocentricCoordinates coordinates;
  EgocentricTargets egocentricTargets;
  EgocentricPlanes planes;
  RelaxedPlanes relaxedPlanes;
  TrunkClearances trunkClearances;
  // The last pass's contact anchors, and the hands' anchors on the other arm (RefineArmPair).
  ContactAnchors contactAnchors;
  std::array<HandAnchorOnArm, 2> handAnchors;
  // The element each hand's anchor chose and the hand target's distance from it
  // (RefineArmPair's hands that touch each other slide over it).
  std::array<HandAnchorOnElement, 2> handAnchorElements;
  // Copies of the planes between capsules that overlap on the source, moved back by that overlap
  // (SolveLimbs), and the capsules the previous pass read (passStep).
  std::array<RelaxedPlane, kEgocentricPlaneCount> ikPlanes;
  std::array<SurfaceCapsule, kLimbSegmentCount> previousCapsules;
  RetargetDebug debug;
  // The surface-gap denormalisation: limb radii (per character) and source bone lengths (per
  // frame).
  std::array<float, kEgocentricJointCount> sourceJointRadius{};
  std::array<float, kEgocentricJointCount> targetJointRadius{};
  std::array<float, kHumanBoneCount> sourceBoneLength{};
  // Both characters' capsule radii and heights are positive and finite: with finite poses and
  // surfaces (one cheap check per frame) every input of the egocentric stages passes their
  // Validate().
  bool charactersValid = false;
  // The bones the trunk/head vertices ride on, and their target pose before the last IK pass.
  std::array<HumanBone, kHumanBoneCount> trunkAnchors;
  int trunkAnchorCount = 0;
  std::array<glm::vec3, kHumanBoneCount> trunkAnchorPosition;
  std::array<glm::quat, kHumanBoneCount> trunkAnchorRotation;
  // The global matrix each targetPose bone was read from (ComputeHumanoidPose): a later pass
  // re-reads only the bones whose matrix the IK changed.
  std::array<glm::mat4, kHumanBoneCount> targetPoseGlobal;
  // Legs away from contact (leg_contact.h): each leg's contact weight this frame (legContact), the
  // weight of its egocentric solution (legWeight: legContact, or 1 without legsFollowSource) and
  // the base retarget's canonical rotations of its upperLeg, lowerLeg, foot.
  std::array<float, 2> legWeight{{1.0f, 1.0f}};
  std::array<float, 2> legContact{{1.0f, 1.0f}};
  std::array<std::array<glm::quat, 3>, 2> baseLegRotation;
  // The target's heel and toe points on the base retarget's pose (PlantFeet::baseContactWorld).
  std::array<std::array<glm::vec3, 2>, 2> baseFootContactWorld{};
  // Foot planting (foot_planting.h): both characters' heel and toe points and the temporal state
  // (with the leg and hold gates' and the cut detector's: Reset() clears them all).
  FootContactPoints sourceFootPoints;
  FootContactPoints targetFootPoints;
  FootPlantingState planting;
  LegGateState legGate;
  // How much of its planted hold each foot gives up (LegHoldContactWeights), ramped like the
  // leg gate.
  LegGateState holdGate;
  std::array<float, 2> holdContact{{1.0f, 1.0f}};
  ReachLeanState leanState;  // the reach lean's angle, rate limited (reach_lean.h)
  std::array<ReachLeanState, 2> raiseState;  // each seated thigh's rise, rate limited
  SourceCutDetector sourceCut;
  float frameSeconds = 1.0f / 30.0f;  // of the frame being retargeted

  Status RunFrame(Span<const Transform> sourceLocal, Span<Transform> targetLocalOut);
  Status PlantFeetStep();
  void GateLegs();
  void BlendLegsToBase();
  Status CheckSourceLocal(Span<const Transform> sourceLocal, Span<Transform> targetLocalOut) const;
  Status RunBaseRetarget();
  void PoseCharacters();
  Status RunEgocentric();
  Status CheckPosedCharacters();
  Status CheckRePosedTarget(bool trunkMoved);
  ComputeEgocentricCoordinates CoordinatesStage();
  ComputeEgocentricPlanes PlanesStage();
  ComputeTrunkClearance ClearanceStage();
  DenormalizeEgocentricCoordinates DenormalizeStage(bool trunkMoved);
  bool RePoseTarget();
  Status SolveLimbs();
  bool LeanToReach();
  void FillLeanArm(int a, const LimbSegment* legs, int legCount, ReachLeanArm* arm) const;
  float HandShareOnLegs(int a, const LimbSegment* legs, int legCount) const;
  void RaiseThighsToReach();
  Status RefineArms();
  Status SolveLimb(Limb limb, const LimbIkProblem& problem);
  void RecordHandAnchors();
  void RecordHandAnchorElement(int a, const ContactAnchor& anchor);
  void BuildIkPlanes();
  void StepCapsules();
  void FillDebug();
};

RetargetOptions PaperOptions(const RetargetOptions& options) {
  if (!options.paper) return options;
  RetargetOptions paper = options;
  paper.passes = 1;
  paper.passStep = 1.0f;
  paper.surfaceGap = false;
  paper.effectorExtent = false;
  paper.trunkClearance = false;
  paper.contactAnchor = false;
  paper.armPair = false;
  paper.handPair = false;
  paper.footPlanting = false;
  paper.legsFollowSource = false;
  paper.reachLean = false;
  paper.importanceCutoff = 0.0f;
  return paper;
}

Retargeter::Retargeter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Retargeter::~Retargeter() = default;

Expected<std::unique_ptr<Retargeter>> Retargeter::Create(const Character& source,
                                                         const Character& target,
                                                         const RetargetOptions& options) {
  if (Status st = CheckRetargetOptions(options); !st.ok())
    return Status::Error("retargeter: " + st.message());
  auto impl = std::make_unique<Impl>();
  impl->source = source;
  impl->target = target;
  impl->options = PaperOptions(options);
  auto map = BuildBaseRetargetMap(impl->source, impl->target);
  if (!map.ok()) return map.status();
  impl->map = std::move(*map);
  const size_t ns = static_cast<size_t>(source.skeleton.jointCount());
  const size_t nt = static_cast<size_t>(target.skeleton.jointCount());
  impl->sourceGlobal.resize(ns);
  impl->clipSourceLocal.resize(ns);
  impl->targetLocal.resize(nt);
  impl->targetGlobal.resize(nt);
  impl->targetRotationWorld.assign(nt, glm::quat(1, 0, 0, 0));
  impl->hasTargetRotation.assign(nt, 0);
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    impl->sourceJointRadius[j] = EgocentricJointRadius(source.surface.capsuleRadius, j);
    impl->targetJointRadius[j] = EgocentricJointRadius(target.surface.capsuleRadius, j);
  }
  impl->charactersValid = RadiiAndHeightPositive(impl->source) && RadiiAndHeightPositive(impl->target);
  std::array<bool, kHumanBoneCount> isAnchor{};
  for (HumanBone anchor : GetTrunkTopology().vertexAnchor) isAnchor[Index(anchor)] = true;
  for (int b = 0; b < kHumanBoneCount; ++b)
    if (isAnchor[b]) impl->trunkAnchors[impl->trunkAnchorCount++] = static_cast<HumanBone>(b);
  impl->sourceFootPoints = ComputeFootContactPoints(impl->source);
  impl->targetFootPoints = ComputeFootContactPoints(impl->target);
  impl->debug.referencePoints.reserve(kEgocentricJointCount * kSurfaceElementCount);
  impl->debug.planes.reserve(kEgocentricPlaneCount);
  return std::unique_ptr<Retargeter>(new Retargeter(std::move(impl)));
}

Status Retargeter::Retarget(Span<const Transform> sourceLocal, Span<Transform> targetLocalOut,
                            float frameSeconds) {
  if (!(frameSeconds > 0.0f) || !std::isfinite(frameSeconds))
    return Status::Error("retarget: frameSeconds must be a positive finite number of seconds");
  impl_->frameSeconds = frameSeconds;
  return impl_->RunFrame(sourceLocal, targetLocalOut);
}

void Retargeter::Reset() {
  impl_->planting = FootPlantingState();
  impl_->legGate = LegGateState();
  impl_->holdGate = LegGateState();
  impl_->leanState = ReachLeanState();
  impl_->raiseState = {};
  impl_->sourceCut = SourceCutDetector();
}

bool Retargeter::FootPlanted(int side) const {
  const auto& foot = impl_->planting.points[side & 1];
  return foot[0].planted || foot[1].planted;
}

const RetargetDebug& Retargeter::debug() const { return impl_->debug; }
const Character& Retargeter::source() const { return impl_->source; }
const Character& Retargeter::target() const { return impl_->target; }
const RetargetOptions& Retargeter::options() const { return impl_->options; }
void Retargeter::SetMode(RetargetMode mode) { impl_->options.mode = mode; }

namespace {

// ComputeHumanoidPose for the bones whose global matrix differs (bit for bit) from `read`, the one
// each was last read from; the others keep their pose, which is what ComputeHumanoidPose would
// give again (the IK turns limb bones only, so most of the pose is untouched between passes).
void UpdateHumanoidPose(const Character& character, Span<const glm::mat4> globalWorld,
                        std::array<glm::mat4, kHumanBoneCount>* read, HumanoidPose* pose) {
  for (int b = 0; b < kHumanBoneCount; ++b) {
    const glm::mat4& g = globalWorld[character.resolvedJoint[b]];
    if (std::memcmp(&g, &(*read)[b], sizeof(glm::mat4)) == 0) continue;
    (*read)[b] = g;
    pose->positionWorld[b] = PositionOf(g);
    pose->rotationWorld[b] = glm::normalize(RotationOf(g) * character.jointToCanonical[b]);
  }
}

}  // namespace

Status Retargeter::Impl::RunFrame(Span<const Transform> sourceLocal,
                                  Span<Transform> targetLocalOut) {
  EGOMAP_RETURN_IF_ERROR(CheckSourceLocal(sourceLocal, targetLocalOut));
  EGOMAP_RETURN_IF_ERROR(ComputeGlobalMatrices(source.skeleton, sourceLocal, sourceGlobal));
  // A cut in the source starts the temporal state afresh (foot_planting.h).
  if (sourceCut.Step(sourceGlobal[map.sourceHipsJoint], source.height, frameSeconds)) {
    planting = FootPlantingState();
    legGate = LegGateState();
    holdGate = LegGateState();
    leanState = ReachLeanState();
    raiseState = {};
  }
  EGOMAP_RETURN_IF_ERROR(RunBaseRetarget());
  const bool egocentric = options.mode == RetargetMode::kEgocentric;
  if (egocentric || options.debug) PoseCharacters();
  if (egocentric) EGOMAP_RETURN_IF_ERROR(RunEgocentric());
  for (size_t i = 0; i < targetLocal.size(); ++i) {
    const Transform& t = targetLocal[i];
    if (!IsFinite(t.translation) || !IsFinite(t.rotation))
      return Status::Error("retarget: produced a non-finite transform for target joint '" +
                           target.skeleton.names[i] + "'");
  }
  if (options.debug) FillDebug();
  for (size_t i = 0; i < targetLocal.size(); ++i) targetLocalOut[i] = targetLocal[i];
  return Status::Ok();
}

// The boundary of a frame: the pose's size and finite transforms.
Status Retargeter::Impl::CheckSourceLocal(Span<const Transform> sourceLocal,
                                          Span<Transform> targetLocalOut) const {
  if (sourceLocal.size() != sourceGlobal.size())
    return Status::Error("retarget: the source pose has " + std::to_string(sourceLocal.size()) +
                         " joints, the source character " + std::to_string(sourceGlobal.size()));
  if (targetLocalOut.size() != targetLocal.size())
    return Status::Error("retarget: the output has room for " +
                         std::to_string(targetLocalOut.size()) +
                         " joints, the target character has " + std::to_string(targetLocal.size()));
  for (size_t i = 0; i < sourceLocal.size(); ++i) {
    const Transform& t = sourceLocal[i];
    if (!IsFinite(t.translation) || !IsFinite(t.rotation) || !IsFinite(t.scale))
      return Status::Error("retarget: source joint '" + source.skeleton.names[i] +
                           "' has a non-finite transform");
  }
  return Status::Ok();
}

Status Retargeter::Impl::RunBaseRetarget() {
  BaseRetarget base;
  base.source = &source;
  base.target = &target;
  base.map = &map;
  base.sourceGlobalWorld = sourceGlobal;
  base.targetLocalOut = Span<Transform>(targetLocal);
  base.targetGlobalWorldOut = Span<glm::mat4>(targetGlobal);
  base.strideTravel = options.footPlanting;  // the base retarget of both modes (docs/choices.md)
  return base.Run();
}

// Both characters' humanoid poses and body surfaces in this frame's (base-retargeted) pose.
void Retargeter::Impl::PoseCharacters() {
  ComputeHumanoidPose(source, sourceGlobal, &sourcePose);
  PoseBodySurface(source.surface, sourcePose, &sourceSurface);
  // Per frame: canonical segments may span joints outside the canonical set (a shoulder between
  // chest and upperArm), so their lengths change with the pose; tau on the source uses these.
  sourceBoneLength = BoneLengths(sourcePose);
  ComputeHumanoidPose(target, targetGlobal, &targetPose);
  for (int b = 0; b < kHumanBoneCount; ++b)
    targetPoseGlobal[b] = targetGlobal[target.resolvedJoint[b]];
  PoseBodySurface(target.surface, targetPose, &targetSurface);
}

// The egocentric stages (METHOD.md sections 3-6): source coordinates and planes once, then per
// pass the denormalisation on the target and the limb IK, then the arm pair refinement.
Status Retargeter::Impl::RunEgocentric() {
  EGOMAP_RETURN_IF_ERROR(CheckPosedCharacters());
  for (int leg = 0; leg < 2; ++leg) {
    const Limb limb = leg == 0 ? Limb::kLeftLeg : Limb::kRightLeg;
    baseLegRotation[leg] = {targetPose.rotationWorld[Index(LimbRootBone(limb))],
                            targetPose.rotationWorld[Index(LimbMidBone(limb))],
                            targetPose.rotationWorld[Index(LimbEndBone(limb))]};
    for (int k = 0; k < 2; ++k)
      baseFootContactWorld[leg][k] = ContactPointWorld(targetFootPoints.points[leg][k], targetGlobal);
  }
  sourceTriangles = ComputeTriangleTests(sourceSurface);
  targetTriangles = ComputeTriangleTests(targetSurface);
  sourceSegmentFrames = SegmentFramesWorld(sourceSurface);
  EGOMAP_RETURN_IF_ERROR(CoordinatesStage().Run());
  GateLegs();
  if (options.usePlanes) {
    EGOMAP_RETURN_IF_ERROR(PlanesStage().Run());
  }
  // The trunk and the shoulders do not move in the IK: once per frame.
  if (options.trunkClearance) EGOMAP_RETURN_IF_ERROR(ClearanceStage().Run());
  bool trunkMoved = true;  // since the previous denormalisation into egocentricTargets
  bool leaned = false;     // the reach lean turned the trunk after the previous pass
  for (int pass = 0; pass < options.passes; ++pass) {
    if (pass > 0) {
      trunkMoved = RePoseTarget();
      EGOMAP_RETURN_IF_ERROR(CheckRePosedTarget(trunkMoved));
      if (leaned && options.trunkClearance) EGOMAP_RETURN_IF_ERROR(ClearanceStage().Run());
    }
    // The target's capsules as this pass reads them (RePoseTarget re-posed them).
    targetSegmentFrames = SegmentFramesWorld(targetSurface);
    EGOMAP_RETURN_IF_ERROR(DenormalizeStage(trunkMoved).Run());
    if (options.contactAnchor) {
      AnchorContacts anchor;
      anchor.coordinates = &coordinates;
      anchor.targetSurface = &targetSurface;
      anchor.targets = &egocentricTargets;
      if (options.surfaceGap) anchor.sourceJointRadius = &sourceJointRadius;
      anchor.entryLimbExtent = options.surfaceGap && options.effectorExtent;
      anchor.sourceHeight = source.height;
      anchor.output = &contactAnchors;
      EGOMAP_RETURN_IF_ERROR(anchor.Run());
    }
    if (options.usePlanes) {
      RelaxEgocentricPlanes relax;
      relax.surface = &targetSurface;
      relax.planes = &planes;
      relax.output = &relaxedPlanes;
      relax.segmentFrames = &targetSegmentFrames;
      EGOMAP_RETURN_IF_ERROR(relax.Run());
    }
    // The last pass, from the leaned trunk: the seated thighs rise to what is still out of reach.
    if (options.reachLean && pass > 0 && pass + 1 == options.passes) RaiseThighsToReach();
    if (pass + 1 == options.passes) RecordHandAnchors();
    EGOMAP_RETURN_IF_ERROR(SolveLimbs());
    // Once a frame, after the first pass: the next passes re-pose the leaned trunk and solve the
    // arms from there.
    if (options.reachLean && pass == 0 && options.passes > 1) leaned = LeanToReach();
  }
  if (options.armPair) EGOMAP_RETURN_IF_ERROR(RefineArms());
  BlendLegsToBase();
  if (options.footPlanting) EGOMAP_RETURN_IF_ERROR(PlantFeetStep());
  return Status::Ok();
}

// Each leg's contact weight from the source gaps of its knee and ankle, ramped (leg_contact.h).
void Retargeter::Impl::GateLegs() {
  const LegContactGateOptions gate;
  legContact = StepLegGate(LegEgocentricWeights(coordinates, options.surfaceGap ? &sourceJointRadius : nullptr,
                                                source.height, gate),
                           frameSeconds, gate, &legGate);
  legWeight = options.legsFollowSource ? legContact : std::array<float, 2>{{1.0f, 1.0f}};
  holdContact = StepLegGate(LegHoldContactWeights(coordinates, options.surfaceGap ? &sourceJointRadius : nullptr,
                                                    source.height, gate),
                             frameSeconds, gate, &holdGate);
}

// Legs away from contact: each leg's solved canonical rotations slerped back to the base
// retarget's by its weight (leg_contact.h). After every pass, so the arms read the same leg
// capsules as without it.
void Retargeter::Impl::BlendLegsToBase() {
  if (!(legWeight[0] < 1.0f) && !(legWeight[1] < 1.0f)) return;
  for (size_t i = 0; i < hasTargetRotation.size(); ++i) hasTargetRotation[i] = 0;
  for (int leg = 0; leg < 2; ++leg) {
    const float w = legWeight[leg];
    if (!(w < 1.0f)) continue;
    const Limb limb = leg == 0 ? Limb::kLeftLeg : Limb::kRightLeg;
    const HumanBone bones[3] = {LimbRootBone(limb), LimbMidBone(limb), LimbEndBone(limb)};
    for (int k = 0; k < 3; ++k) {
      const int b = Index(bones[k]);
      const int joint = target.resolvedJoint[b];
      glm::quat canonical = baseLegRotation[leg][k];
      if (w > 0.0f)
        canonical = glm::normalize(glm::slerp(
            canonical, glm::normalize(RotationOf(targetGlobal[joint]) * target.jointToCanonical[b]), w));
      targetRotationWorld[joint] = glm::normalize(canonical * glm::inverse(target.jointToCanonical[b]));
      hasTargetRotation[joint] = 1;
    }
  }
  ForwardKinematicsWithGlobalRotations(target.skeleton, Span<Transform>(targetLocal),
                                       targetRotationWorld, hasTargetRotation,
                                       Span<glm::mat4>(targetGlobal));
}

// The floor and the foot planting on the solved pose (foot_planting.h), with the scratch
// rotations of the limb IK's write-back; legs in contact keep their egocentric solution.
Status Retargeter::Impl::PlantFeetStep() {
  PlantFeet plant;
  plant.source = &source;
  plant.target = &target;
  plant.sourcePoints = &sourceFootPoints;
  plant.targetPoints = &targetFootPoints;
  plant.sourceGlobalWorld = sourceGlobal;
  plant.baseContactWorld = baseFootContactWorld;
  plant.frameSeconds = frameSeconds;
  plant.hipsHeightRatio = map.hipsHeightRatio;
  plant.strideRatio = map.strideRatio;
  plant.facingSourceToTarget = map.facingSourceToTarget;
  plant.legWeight = {{1.0f - legContact[0], 1.0f - legContact[1]}};
  plant.holdWeight = {{1.0f - holdContact[0], 1.0f - holdContact[1]}};
  plant.targetLocal = Span<Transform>(targetLocal);
  plant.targetGlobalWorld = Span<glm::mat4>(targetGlobal);
  plant.scratchRotationWorld = Span<glm::quat>(targetRotationWorld);
  plant.scratchHasRotation = Span<unsigned char>(hasTargetRotation);
  plant.state = &planting;
  return plant.Run();
}

// The per-frame boundary of the egocentric stages. Their inputs are built here from finite
// joints, so a branch-free finiteness check of both posed characters (with the radii and heights
// checked in Create) stands for their Validate(); when it fails, their Validate() names the
// failure, in the order they run.
Status Retargeter::Impl::CheckPosedCharacters() {
  if (charactersValid && IsFinite(sourcePose) && IsFinite(sourceSurface) &&
      IsFinite(targetPose) && IsFinite(targetSurface))
    return Status::Ok();
  EGOMAP_RETURN_IF_ERROR(CoordinatesStage().Validate());
  if (options.usePlanes) EGOMAP_RETURN_IF_ERROR(PlanesStage().Validate());
  if (options.trunkClearance) EGOMAP_RETURN_IF_ERROR(ClearanceStage().Validate());
  return DenormalizeStage(true).Validate();
}

// The same boundary for the target re-posed by a later pass. With the trunk where it was only the
// capsules were re-posed (the trunk/head vertices and triangles are those checked before).
Status Retargeter::Impl::CheckRePosedTarget(bool trunkMoved) {
  const bool surfaceFinite = trunkMoved ? IsFinite(targetSurface) : CapsulesFinite(targetSurface);
  if (IsFinite(targetPose) && surfaceFinite) return Status::Ok();
  return DenormalizeStage(trunkMoved).Validate();
}

ComputeEgocentricCoordinates Retargeter::Impl::CoordinatesStage() {
  ComputeEgocentricCoordinates coords;
  coords.pose = &sourcePose;
  coords.surface = &sourceSurface;
  coords.epsilon = options.epsilon;
  coords.importanceCutoff = options.importanceCutoff;
  coords.output = &coordinates;
  coords.triangleTests = &sourceTriangles;
  coords.segmentFrames = &sourceSegmentFrames;
  if (options.surfaceGap) coords.jointRadius = &sourceJointRadius;
  if (options.surfaceGap && options.effectorExtent) coords.effector = &source.surface.effector;
  return coords;
}

ComputeEgocentricPlanes Retargeter::Impl::PlanesStage() {
  ComputeEgocentricPlanes computePlanes;
  computePlanes.surface = &sourceSurface;
  computePlanes.output = &planes;
  computePlanes.segmentFrames = &sourceSegmentFrames;
  return computePlanes;
}

ComputeTrunkClearance Retargeter::Impl::ClearanceStage() {
  ComputeTrunkClearance clearance;
  clearance.sourceSurface = &sourceSurface;
  clearance.targetSurface = &targetSurface;
  clearance.sourceHeight = source.height;
  clearance.targetHeight = target.height;
  clearance.exemptArmsTheOtherForearmTouches = !options.contactAnchor;
  clearance.output = &trunkClearances;
  clearance.sourceTriangleTests = &sourceTriangles;
  clearance.targetTriangleTests = &targetTriangles;
  return clearance;
}

DenormalizeEgocentricCoordinates Retargeter::Impl::DenormalizeStage(bool trunkMoved) {
  DenormalizeEgocentricCoordinates denorm;
  denorm.pose = &targetPose;
  denorm.surface = &targetSurface;
  denorm.coordinates = &coordinates;
  denorm.output = &egocentricTargets;
  denorm.triangleTests = &targetTriangles;
  denorm.segmentFrames = &targetSegmentFrames;
  if (options.surfaceGap) {
    denorm.sourceJointRadius = &sourceJointRadius;
    denorm.targetJointRadius = &targetJointRadius;
    denorm.sourceBoneLength = &sourceBoneLength;
    if (options.effectorExtent) {
      denorm.sourceEffector = &source.surface.effector;
      denorm.targetEffector = &target.surface.effector;
    }
  }
  denorm.reuseTrunkEntries = !trunkMoved;
  // The IK reads the end joints' rotation targets only (SolveLimbs); FillDebug none.
  denorm.midJointRotations = false;
  return denorm;
}

// Re-poses the target surface with the solved limbs (METHOD.md section 4 choice). The IK turns
// limb bones only, so the trunk/head is normally where it was: then only the capsules are re-posed
// (the same numbers as a full re-pose, at a fraction of the cost). Returns whether the trunk moved.
bool Retargeter::Impl::RePoseTarget() {
  for (int a = 0; a < trunkAnchorCount; ++a) {
    trunkAnchorPosition[a] = targetPose.positionWorld[Index(trunkAnchors[a])];
    trunkAnchorRotation[a] = targetPose.rotationWorld[Index(trunkAnchors[a])];
  }
  UpdateHumanoidPose(target, targetGlobal, &targetPoseGlobal, &targetPose);
  previousCapsules = targetSurface.capsules;
  bool trunkMoved = false;
  for (int a = 0; a < trunkAnchorCount; ++a) {
    const int b = Index(trunkAnchors[a]);
    trunkMoved = trunkMoved || targetPose.positionWorld[b] != trunkAnchorPosition[a] ||
                 targetPose.rotationWorld[b] != trunkAnchorRotation[a];
  }
  if (trunkMoved) {
    PoseBodySurface(target.surface, targetPose, &targetSurface);
    targetTriangles = ComputeTriangleTests(targetSurface);
  } else {
    PoseSurfaceCapsules(target.surface, targetPose, &targetSurface);
  }
  if (options.passStep < 1.0f) StepCapsules();
  return trunkMoved;
}

// One limb's IK and its canonical world rotations written back to the target's joints (for
// ForwardKinematicsWithGlobalRotations). The boundary of the IK: the poses were checked this
// frame (CheckPosedCharacters); what that does not cover, the targets and the bone lengths, is
// checked here, and SolveLimbIk::Validate() names the failure (a zero-length bone, ...).
Status Retargeter::Impl::SolveLimb(Limb limb, const LimbIkProblem& problem) {
  LimbIkSolution solution;
  SolveLimbIk solve;
  solve.problem = &problem;
  solve.output = &solution;
  const float l1 = glm::length(problem.midWorld - problem.rootWorld);
  const float l2 = glm::length(problem.endWorld - problem.midWorld);
  const bool ready = IsFinite(problem.midTargetWorld) &&
                     IsFinite(problem.endTargetWorld) && IsFinite(problem.endTargetRotationWorld) &&
                     problem.gamma >= 0.0f && problem.gamma <= 1.0f && l1 > 1e-6f * (l1 + l2) &&
                     l2 > 1e-6f * (l1 + l2);
  if (!ready) EGOMAP_RETURN_IF_ERROR(solve.Validate());
  EGOMAP_RETURN_IF_ERROR(solve.Run());
  const int l = static_cast<int>(limb);
  debug.solvedPositionWorld[2 * l] = solution.midWorld;  // egocentric joint order: mid, end
  debug.solvedPositionWorld[2 * l + 1] = solution.endWorld;
  const HumanBone bones[3] = {LimbRootBone(limb), LimbMidBone(limb), LimbEndBone(limb)};
  const glm::quat canonical[3] = {solution.upperRotationWorld, solution.lowerRotationWorld,
                                  solution.endRotationWorld};
  for (int k = 0; k < 3; ++k) {
    const int joint = target.humanoid[bones[k]];
    if (joint < 0) continue;
    targetRotationWorld[joint] =
        glm::normalize(canonical[k] * glm::inverse(target.jointToCanonical[Index(bones[k])]));
    hasTargetRotation[joint] = 1;
  }
  return Status::Ok();
}

Status Retargeter::Impl::SolveLimbs() {
  // One pass on the base pose (docs/choices.md "Which target pose"): the capsules and trunk used
  // for denormalisation and planes are those of the base-retargeted target.
  for (size_t i = 0; i < hasTargetRotation.size(); ++i) hasTargetRotation[i] = 0;
  if (options.usePlanes) BuildIkPlanes();
  for (int l = 0; l < kLimbCount; ++l) {
    const Limb limb = static_cast<Limb>(l);
    const HumanBone rootBone = LimbRootBone(limb), midBone = LimbMidBone(limb),
                    endBone = LimbEndBone(limb);
    const int midJoint = 2 * l,
              endJoint = 2 * l + 1;  // egocentric joint order (per limb: mid, end)
    LimbIkProblem problem;
    problem.rootWorld = targetPose.positionWorld[Index(rootBone)];
    problem.midWorld = targetPose.positionWorld[Index(midBone)];
    problem.endWorld = targetPose.positionWorld[Index(endBone)];
    problem.upperRotationWorld = targetPose.rotationWorld[Index(rootBone)];
    problem.lowerRotationWorld = targetPose.rotationWorld[Index(midBone)];
    problem.endRotationWorld = targetPose.rotationWorld[Index(endBone)];
    problem.midTargetWorld = egocentricTargets.positionWorld[midJoint];
    problem.endTargetWorld = egocentricTargets.positionWorld[endJoint];
    problem.gamma = IkBlendGamma(egocentricTargets.maxImportance[endJoint],
                                 egocentricTargets.maxImportance[midJoint]);
    // Canonical frames have +Z forward on every bone (character.h): knees bend forward, elbows
    // back, and the hint turns with the upper bone's twist (docs/planes-and-ik.md).
    const bool arm = limb == Limb::kLeftArm || limb == Limb::kRightArm;
    problem.bendHintWorld = problem.upperRotationWorld * glm::vec3(0, 0, arm ? -1.0f : 1.0f);
    problem.endTargetRotationWorld = egocentricTargets.rotationWorld[endJoint];
    problem.hasEndTargetRotation = true;
    const LimbSegment upper = UpperSegment(limb), lower = LowerSegment(limb);
    problem.upperRadius = targetSurface.capsules[Index(upper)].radius;
    problem.lowerRadius = targetSurface.capsules[Index(lower)].radius;
    problem.upperPlaneCount = 0;
    problem.lowerPlaneCount = 0;
    if (options.usePlanes) {
      auto collect = [&](LimbSegment segment, const RelaxedPlane** out, int* count) {
        *count = 0;
        for (int k = 0; k < kPlanesPerSegment; ++k)
          out[(*count)++] = &ikPlanes[Index(segment) * kPlanesPerSegment + k];
      };
      collect(upper, problem.upperPlanes, &problem.upperPlaneCount);
      collect(lower, problem.lowerPlanes, &problem.lowerPlaneCount);
    }
    if (options.trunkClearance && l < 2 && trunkClearances.arms[l].active) {
      // The egocentric elbow target is moved onto the clearance's half-space rather than bounding
      // the IK's elbow, which magnified left/right asymmetries (docs/choices.md "Trunk
      // clearance"). Continuous: the push is max(0, depth).
      const TrunkClearance& c = trunkClearances.arms[l];
      const float depth = c.elbowBound - glm::dot(c.normalWorld, problem.midTargetWorld);
      if (depth > 0.0f) problem.midTargetWorld += depth * c.normalWorld;
      problem.hasMidPreferenceBound = true;
      problem.midPreferenceNormal = c.normalWorld;
      problem.midPreferenceBound = c.preferenceBound;
    }
    EGOMAP_RETURN_IF_ERROR(SolveLimb(limb, problem));
  }
  ForwardKinematicsWithGlobalRotations(target.skeleton, Span<Transform>(targetLocal),
                                       targetRotationWorld, hasTargetRotation,
                                       Span<glm::mat4>(targetGlobal));
  return Status::Ok();
}

// The reach lean (docs/choices.md "Reach lean"): the spine turns forward about its joint by the
// smallest angle that brings each hand's target on the legs within reach (engine/reach_lean.h),
// rate limited from frame to frame. Returns whether it turned.
// Arm a's shoulder, hand target, reach and source extension (ReachLeanArm), and its legShare on
// the leg capsules `legs`: the importance share there, ramped, times the source hand's contact
// with them and how bent the source arm is.
void Retargeter::Impl::FillLeanArm(int a, const LimbSegment* legs, int legCount,
                                   ReachLeanArm* arm) const {
  const Limb limb = a == 0 ? Limb::kLeftArm : Limb::kRightArm;
  const HumanBone root = LimbRootBone(limb), mid = LimbMidBone(limb), end = LimbEndBone(limb);
  const float sourceReach = source.segmentLength[Index(mid)] + source.segmentLength[Index(end)];
  arm->shoulderWorld = targetPose.positionWorld[Index(root)];
  arm->handTargetWorld = egocentricTargets.positionWorld[2 * a + 1];
  arm->reach = target.segmentLength[Index(mid)] + target.segmentLength[Index(end)];
  arm->sourceExtension =
      sourceReach > 0.0f ? glm::length(sourcePose.positionWorld[Index(end)] -
                                       sourcePose.positionWorld[Index(root)]) / sourceReach
                         : 1.0f;
  const float share = HandShareOnLegs(a, legs, legCount);
  float gap = 3.4e38f;
  const int hand = 2 * a + 1;
  const float radius = options.surfaceGap ? sourceJointRadius[hand] : 0.0f;
  for (int k = 0; k < legCount; ++k) {
    const int element = CapsuleElementId(legs[k]);
    if (!coordinates.entries[hand][element].valid) continue;
    gap = std::min(gap, glm::length(coordinates.debug[hand][element].displacementWorld) - radius);
  }
  const float contact = 1.0f - Smoothstep(kLeanFullContactGap * source.height,
                                          kLeanNoContactGap * source.height, gap);
  // A source arm hanging straight is as long as it is: its hand lies where that length puts it
  // (walking, the hands by the thighs), not where it reaches for a contact.
  const float bent = 1.0f - Smoothstep(kLeanStraightFrom, kLeanStraight, arm->sourceExtension);
  arm->legShare = glm::clamp((share - kLeanLegShareFrom) / (kLeanLegShareFull - kLeanLegShareFrom),
                             0.0f, 1.0f) * contact * bent;
}

// The hand of arm a's importance share on the leg capsules `legs`, in [0, 1].
float Retargeter::Impl::HandShareOnLegs(int a, const LimbSegment* legs, int legCount) const {
  const int hand = 2 * a + 1;
  float onLegs = 0.0f;
  for (int k = 0; k < legCount; ++k) {
    const EgocentricCoordinate& e = coordinates.entries[hand][CapsuleElementId(legs[k])];
    if (e.valid) onLegs += e.importance;
  }
  const float sum = coordinates.importanceSum[hand];
  return sum > 0.0f ? std::min(1.0f, onLegs / sum) : 0.0f;
}

bool Retargeter::Impl::LeanToReach() {
  const int spine = target.resolvedJoint[Index(HumanBone::kSpine)];
  const int parent = target.skeleton.parents[spine];
  if (parent < 0) return false;
  ReachLean lean;
  lean.pivotWorld = PositionOf(targetGlobal[spine]);
  lean.leftWorld = glm::normalize(targetPose.rotationWorld[Index(HumanBone::kHips)] *
                                  glm::vec3(1.0f, 0.0f, 0.0f));
  const LimbSegment legs[4] = {LimbSegment::kLeftUpperLeg, LimbSegment::kLeftLowerLeg,
                               LimbSegment::kRightUpperLeg, LimbSegment::kRightLowerLeg};
  for (int a = 0; a < 2; ++a) FillLeanArm(a, legs, 4, &lean.arms[a]);
  const float angle = StepReachLean(lean.Angle(), frameSeconds, &leanState);
  if (!(angle > 0.0f)) return false;
  const glm::quat parentWorld = RotationOf(targetGlobal[parent]);
  const glm::quat turn = glm::angleAxis(angle, lean.leftWorld);
  Transform& local = targetLocal[spine];
  local.rotation = glm::normalize(glm::inverse(parentWorld) * turn * parentWorld * local.rotation);
  ComputeGlobalMatrices(target.skeleton, Span<const Transform>(targetLocal),
                        Span<glm::mat4>(targetGlobal));
  return true;
}

// Seated thighs rise (reach_lean.h): on the last pass, with the trunk leaned, each seated leg
// whose thigh a hand's target lies on beyond the arm's reach turns knee-up about its hip by the
// ReachLean angle with the hip as pivot, rate limited. The leg's knee and foot targets turn
// rigidly with it, and each hand's target by its importance share on that leg (the part of it
// that lies on the thigh).
void Retargeter::Impl::RaiseThighsToReach() {
  const glm::vec3 leftWorld = glm::normalize(targetPose.rotationWorld[Index(HumanBone::kHips)] *
                                             glm::vec3(1.0f, 0.0f, 0.0f));
  for (int leg = 0; leg < 2; ++leg) {
    const Limb limb = leg == 0 ? Limb::kLeftLeg : Limb::kRightLeg;
    const HumanBone hip = LimbRootBone(limb), knee = LimbMidBone(limb);
    const LimbSegment segments[2] = {UpperSegment(limb), LowerSegment(limb)};
    // The source thigh's slope below the horizontal (world up: the floor's normal).
    const glm::vec3 thighSource =
        sourcePose.positionWorld[Index(knee)] - sourcePose.positionWorld[Index(hip)];
    const float thighLength = glm::length(thighSource);
    const float below = thighLength > 0.0f
                            ? std::asin(glm::clamp(-thighSource.y / thighLength, -1.0f, 1.0f))
                            : kRaiseStandingBelow;
    const float seated = 1.0f - Smoothstep(kRaiseSeatedBelow, kRaiseStandingBelow, below);
    ReachLean raise;
    raise.pivotWorld = targetPose.positionWorld[Index(hip)];
    raise.leftWorld = leftWorld;
    raise.maxAngle = kRaiseMaxAngle;
    float wanted = 0.0f;  // a standing leg: none, and the arms are not read
    if (seated > 0.0f) {
      for (int a = 0; a < 2; ++a) {
        FillLeanArm(a, segments, 2, &raise.arms[a]);
        raise.arms[a].legShare *= seated;
        raise.arms[a].allowedExtension = kRaiseExtension;
      }
      wanted = raise.Angle();
    }
    const float angle =
        StepReachLean(wanted, frameSeconds, &raiseState[leg], kRaiseRadiansPerSecond);
    if (!(angle > 0.0f)) continue;
    // Knee up: the shoulder turning forward about the hip is the thigh turning back up.
    const glm::quat turn = glm::angleAxis(-angle, leftWorld);
    for (int j = 2 * Index(limb); j < 2 * Index(limb) + 2; ++j) {
      glm::vec3& p = egocentricTargets.positionWorld[j];
      p = raise.pivotWorld + turn * (p - raise.pivotWorld);
      egocentricTargets.rotationWorld[j] = glm::normalize(turn * egocentricTargets.rotationWorld[j]);
    }
    for (int a = 0; a < 2; ++a) {
      const glm::quat handTurn = glm::angleAxis(-angle * HandShareOnLegs(a, segments, 2), leftWorld);
      glm::vec3& p = egocentricTargets.positionWorld[2 * a + 1];
      p = raise.pivotWorld + handTurn * (p - raise.pivotWorld);
    }
  }
}

// Each hand anchored to a capsule of the other arm keeps the distance from its axis that the
// anchor gave its target on the capsules this pass read (RefineArmPair).
void Retargeter::Impl::RecordHandAnchors() {
  for (int a = 0; a < 2; ++a) {
    HandAnchorOnArm& h = handAnchors[a];
    h = HandAnchorOnArm();
    h.segment = UpperSegment(static_cast<Limb>(1 - a));
    handAnchorElements[a] = HandAnchorOnElement();
    if (!options.contactAnchor) continue;
    const ContactAnchor& anchor = contactAnchors.joints[2 * a + 1];
    if (options.handPair && anchor.element >= 0) RecordHandAnchorElement(a, anchor);
    if (!(anchor.weight > 0.0f) || anchor.element < 0) continue;
    const int segment = anchor.element - kTrunkTriangleCount;
    if (anchor.element < kTrunkTriangleCount) continue;
    if (LimbOf(static_cast<LimbSegment>(segment)) != static_cast<Limb>(1 - a)) continue;
    const SurfaceCapsule& c = targetSurface.capsules[segment];
    const glm::vec3 hand = egocentricTargets.positionWorld[2 * a + 1];
    h.segment = static_cast<LimbSegment>(segment);
    h.weight = anchor.weight;
    h.axisDistance =
        glm::length(hand - ClosestPointOnSegment(hand, c.startWorld, c.endWorld).point);
  }
}

// The trunk/head mesh (when the hand's anchor chose one of its triangles) or the leg capsule the
// anchor chose, as this pass posed it, and the hand target's distance from it (from a capsule's
// axis).
void Retargeter::Impl::RecordHandAnchorElement(int a, const ContactAnchor& anchor) {
  const glm::vec3 hand = egocentricTargets.positionWorld[2 * a + 1];
  HandAnchorOnElement& e = handAnchorElements[a];
  e.trunk = anchor.element < kTrunkTriangleCount;
  if (e.trunk) {
    float nearest = 3.4e38f;
    for (const SurfaceTriangle& t : targetSurface.triangles)
      nearest = std::min(nearest, glm::length(hand - ClosestPointOnTriangle(hand, t.aWorld, t.bWorld,
                                                                            t.cWorld).point));
    e.distance = nearest;
  } else {
    // The other arm moves in the refinement: a hand on it is held by HandAnchorOnArm instead.
    const LimbSegment segment = static_cast<LimbSegment>(anchor.element - kTrunkTriangleCount);
    if (LimbOf(segment) == Limb::kLeftArm || LimbOf(segment) == Limb::kRightArm) return;
    const SurfaceCapsule& c = targetSurface.capsules[Index(segment)];
    e.aWorld = c.startWorld;
    e.bWorld = c.endWorld;
    e.distance = glm::length(hand - ClosestPointOnSegment(hand, c.startWorld, c.endWorld).point);
  }
  // Known whatever the anchor's weight: a hand the pair pulls must not go into or leave the
  // element it is nearest even where its wrist is too far for the anchor (fingertips on the
  // head, hands_on_head onto the child: 2.2 % H off it with the anchor's weight).
  e.known = true;
}

// RefineArmPair on the solved arms; an arm it moves is solved again by the limb IK toward the
// refined elbow and hand, without planes (the refinement has taken the pair's own constraints
// into account), keeping the hand's egocentric rotation target.
Status Retargeter::Impl::RefineArms() {
  if (!options.contactAnchor && !options.trunkClearance && !options.usePlanes) return Status::Ok();
  // Only the arms' bones are read (nothing reads the rest of targetPose after this): as
  // UpdateHumanoidPose does, bit for bit, for the six bones.
  for (int a = 0; a < 2; ++a) {
    const Limb limb = static_cast<Limb>(a);
    for (HumanBone bone : {LimbRootBone(limb), LimbMidBone(limb), LimbEndBone(limb)}) {
      const int b = Index(bone);
      const glm::mat4& g = targetGlobal[target.resolvedJoint[b]];
      if (std::memcmp(&g, &targetPoseGlobal[b], sizeof(glm::mat4)) == 0) continue;
      targetPoseGlobal[b] = g;
      targetPose.positionWorld[b] = PositionOf(g);
      targetPose.rotationWorld[b] = glm::normalize(RotationOf(g) * target.jointToCanonical[b]);
    }
  }
  RefineArmPair refine;
  for (int a = 0; a < 2; ++a) {
    const Limb limb = static_cast<Limb>(a);
    refine.arms[a].shoulderWorld = targetPose.positionWorld[Index(LimbRootBone(limb))];
    refine.arms[a].elbowWorld = targetPose.positionWorld[Index(LimbMidBone(limb))];
    refine.arms[a].handWorld = targetPose.positionWorld[Index(LimbEndBone(limb))];
    refine.upperRadius[a] = target.surface.capsuleRadius[Index(UpperSegment(limb))];
    refine.lowerRadius[a] = target.surface.capsuleRadius[Index(LowerSegment(limb))];
  }
  refine.sourceSurface = &sourceSurface;
  refine.heightRatio = target.height / source.height;
  refine.sourceHeight = source.height;
  // The body's forward as it faces now: the chest's canonical +Z (docs/choices.md "Canonical bone
  // frame"), not the rest pose's, so the forearms' front/back order turns with the body.
  refine.sourceForwardWorld =
      glm::normalize(sourcePose.rotationWorld[Index(HumanBone::kChest)] * glm::vec3(0, 0, 1));
  refine.targetForwardWorld =
      glm::normalize(targetPose.rotationWorld[Index(HumanBone::kChest)] * glm::vec3(0, 0, 1));
  refine.handAnchors = handAnchors;
  for (int a = 0; a < 2; ++a) {
    const HumanBone hand = LimbEndBone(static_cast<Limb>(a));
    refine.hands.sourceShape[a] = &source.surface.effector[a];
    refine.hands.targetShape[a] = &target.surface.effector[a];
    refine.hands.sourceHandWorld[a] = sourcePose.positionWorld[Index(hand)];
    refine.hands.sourceRotationWorld[a] = sourcePose.rotationWorld[Index(hand)];
    refine.hands.targetRotationWorld[a] = targetPose.rotationWorld[Index(hand)];
    refine.hands.anchors[a] = handAnchorElements[a];
  }
  refine.hands.trunkSurface = &targetSurface;
  refine.handPair = options.handPair;
  if (options.trunkClearance) refine.clearances = &trunkClearances;
  std::array<ArmChain, 2> refined;
  refine.output = &refined;
  // Its boundary: the source surface was checked this frame and the radii and heights in Create;
  // the arms come from the IK: finite, and a zero-length bone gets Validate()'s message.
  bool armsReady = true;
  for (const ArmChain& arm : refine.arms)
    armsReady = armsReady && IsFinite(arm.shoulderWorld) && IsFinite(arm.elbowWorld) &&
                IsFinite(arm.handWorld) && glm::length(arm.elbowWorld - arm.shoulderWorld) > 0.0f &&
                glm::length(arm.handWorld - arm.elbowWorld) > 0.0f;
  if (!armsReady) EGOMAP_RETURN_IF_ERROR(refine.Validate());
  EGOMAP_RETURN_IF_ERROR(refine.Run());
  for (size_t i = 0; i < hasTargetRotation.size(); ++i) hasTargetRotation[i] = 0;
  bool moved = false;
  for (int a = 0; a < 2; ++a) {
    if (refined[a].elbowWorld == refine.arms[a].elbowWorld &&
        refined[a].handWorld == refine.arms[a].handWorld)
      continue;
    const Limb limb = static_cast<Limb>(a);
    const HumanBone rootBone = LimbRootBone(limb), midBone = LimbMidBone(limb),
                    endBone = LimbEndBone(limb);
    LimbIkProblem problem;
    problem.rootWorld = refine.arms[a].shoulderWorld;
    problem.midWorld = refine.arms[a].elbowWorld;
    problem.endWorld = refine.arms[a].handWorld;
    problem.upperRotationWorld = targetPose.rotationWorld[Index(rootBone)];
    problem.lowerRotationWorld = targetPose.rotationWorld[Index(midBone)];
    problem.endRotationWorld = targetPose.rotationWorld[Index(endBone)];
    problem.midTargetWorld = refined[a].elbowWorld;
    problem.endTargetWorld = refined[a].handWorld;
    problem.bendHintWorld = problem.upperRotationWorld * glm::vec3(0, 0, -1);  // elbows back
    problem.endTargetRotationWorld = egocentricTargets.rotationWorld[2 * a + 1];
    problem.hasEndTargetRotation = true;
    problem.upperRadius = refine.upperRadius[a];
    problem.lowerRadius = refine.lowerRadius[a];
    EGOMAP_RETURN_IF_ERROR(SolveLimb(limb, problem));
    moved = true;
  }
  if (!moved) return Status::Ok();
  ForwardKinematicsWithGlobalRotations(target.skeleton, Span<Transform>(targetLocal),
                                       targetRotationWorld, hasTargetRotation,
                                       Span<glm::mat4>(targetGlobal));
  return Status::Ok();
}

// The half-spaces handed to the limb IK: the relaxed planes (Appendix B), those between capsules
// that overlap on the source moved back by the whole overlap, scaled like the gap of any plane by
// the reference segment's length, so the target may overlap as much as the source but not more
// (docs/choices.md "Planes between capsules that overlap on the source").
void Retargeter::Impl::BuildIkPlanes() {
  for (int p = 0; p < kEgocentricPlaneCount; ++p) {
    RelaxedPlane& plane = ikPlanes[p];
    plane = relaxedPlanes.relaxed[p];
    const float halfGap = planes.planes[p].halfGapPerLength;
    if (halfGap > 0.0f) continue;
    const SurfaceCapsule& reference = targetSurface.capsules[plane.reference];
    const float overlap = -2.0f * halfGap * glm::length(reference.endWorld - reference.startWorld);
    plane.pointWorld -= overlap * plane.normalWorld;
  }
}

// passStep: the capsules the next pass reads move this fraction of the way from those the
// previous pass read to those of its IK result (docs/choices.md "Passes"). The segment frame
// follows by normalised interpolation; the radius is the character's.
void Retargeter::Impl::StepCapsules() {
  const float step = options.passStep;
  for (int s = 0; s < kLimbSegmentCount; ++s) {
    SurfaceCapsule& now = targetSurface.capsules[s];
    const SurfaceCapsule& before = previousCapsules[s];
    now.startWorld = before.startWorld + step * (now.startWorld - before.startWorld);
    now.endWorld = before.endWorld + step * (now.endWorld - before.endWorld);
    const glm::quat frame =
        glm::dot(now.frameWorld, before.frameWorld) < 0.0f ? -now.frameWorld : now.frameWorld;
    now.frameWorld = glm::normalize(before.frameWorld + step * (frame - before.frameWorld));
    now.length = glm::length(now.endWorld - now.startWorld);
  }
}

void Retargeter::Impl::FillDebug() {
  debug.sourceSurface = sourceSurface;
  debug.targetSurface = targetSurface;
  debug.referencePoints.clear();
  debug.planes.clear();
  if (options.mode != RetargetMode::kEgocentric) return;
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    debug.targetPositionWorld[j] = egocentricTargets.positionWorld[j];
    for (int e = 0; e < kSurfaceElementCount; ++e) {
      const EgocentricCoordinate& c = coordinates.entries[j][e];
      if (!c.valid) continue;
      ReferencePointDebug r;
      r.sourceWorld = coordinates.debug[j][e].referencePointWorld;
      r.targetWorld = egocentricTargets.referencePointWorld[j][e];
      r.candidateWorld = egocentricTargets.candidatePositionWorld[j][e];
      r.importance = egocentricTargets.normalizedImportance[j][e];
      r.joint = j;
      r.element = e;
      debug.referencePoints.push_back(r);
    }
  }
  if (!options.usePlanes) return;
  for (int k = 0; k < kEgocentricPlaneCount; ++k) {
    const RelaxedPlane& p = relaxedPlanes.relaxed[k];
    PlaneDebug d;
    d.pointWorld = p.pointWorld;
    d.normalWorld = p.normalWorld;
    d.sigma = p.sigma;
    d.constrainedSegment = p.constrained;
    d.referenceSegment = p.reference;
    debug.planes.push_back(d);
  }
}

Expected<AnimationClip> Retargeter::RetargetClip(const AnimationClip& sourceClip) {
  Impl& s = *impl_;
  if (!(sourceClip.frameRate > 0.0f) || !std::isfinite(sourceClip.frameRate))
    return Status::Error("retarget clip: frame rate must be positive");
  const int frames = sourceClip.frameCount();
  if (frames <= 0) return Status::Error("retarget clip: the clip has no frames");
  const int nt = s.target.skeleton.jointCount();
  AnimationClip out;
  out.name = sourceClip.name;
  out.frameRate = sourceClip.frameRate;
  out.duration = static_cast<float>(frames - 1) / sourceClip.frameRate;
  // Rotation tracks for every joint, translation for the hips (the root motion).
  out.tracks.resize(nt + 1);
  for (int j = 0; j < nt; ++j) {
    out.tracks[j].joint = j;
    out.tracks[j].path = TrackPath::kRotation;
    out.tracks[j].times.resize(frames);
    out.tracks[j].values.resize(frames);
  }
  Track& hips = out.tracks[nt];
  hips.joint = s.map.targetHipsJoint;
  hips.path = TrackPath::kTranslation;
  hips.times.resize(frames);
  hips.values.resize(frames);
  std::vector<Transform> targetLocal(nt);
  Reset();
  s.frameSeconds = 1.0f / sourceClip.frameRate;
  for (int f = 0; f < frames; ++f) {
    const float t = static_cast<float>(f) / sourceClip.frameRate;
    EGOMAP_RETURN_IF_ERROR(SampleClip(s.source.skeleton, sourceClip, t, s.clipSourceLocal));
    EGOMAP_RETURN_IF_ERROR(s.RunFrame(s.clipSourceLocal, targetLocal));
    for (int j = 0; j < nt; ++j) {
      const glm::quat& q = targetLocal[j].rotation;
      out.tracks[j].times[f] = t;
      out.tracks[j].values[f] = glm::vec4(q.x, q.y, q.z, q.w);
    }
    hips.times[f] = t;
    hips.values[f] = glm::vec4(targetLocal[s.map.targetHipsJoint].translation, 0.0f);
  }
  return out;
}

}  // namespace egomap
