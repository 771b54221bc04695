// Clip-level metrics (METHOD.md section 8): fidelity, popping, foot behaviour.
#include "egomap/clip_metrics.h"

#include <algorithm>
#include <cmath>

namespace egomap {
namespace {

constexpr float kDegrees = 57.29577951308232f;
constexpr HumanBone kFoot[2] = {HumanBone::kLeftFoot, HumanBone::kRightFoot};

float Horizontal(const glm::vec3& a, const glm::vec3& b, const glm::vec3& up) {
  const glm::vec3 d = b - a;
  return glm::length(d - glm::dot(d, up) * up);
}

}  // namespace

float RotationAngleBetween(const glm::quat& a, const glm::quat& b) {
  // |dot| of unit quaternions is cos(angle / 2); clamp against rounding above 1.
  const float d = std::min(1.0f, std::fabs(glm::dot(glm::normalize(a), glm::normalize(b))));
  return 2.0f * std::acos(d);
}

RotationDifference CompareJointRotations(const Character& character, Span<const Transform> localA,
                                         Span<const Transform> localB) {
  RotationDifference out;
  int count = 0;
  const int n = character.skeleton.jointCount();
  if (static_cast<int>(localA.size()) != n || static_cast<int>(localB.size()) != n) return out;
  for (int b = 0; b < kHumanBoneCount; ++b) {
    if (!IsRequired(static_cast<HumanBone>(b))) continue;
    const int joint = character.humanoid.joint[b];
    if (joint < 0) continue;
    const float angle = RotationAngleBetween(localA[joint].rotation, localB[joint].rotation);
    out.meanAngle += angle;
    out.maxAngle = std::max(out.maxAngle, angle);
    ++count;
  }
  if (count > 0) out.meanAngle /= static_cast<float>(count);
  return out;
}

float LargestJointJump(const HumanoidPose& previous, const HumanoidPose& current) {
  float jump = 0.0f;
  for (int b = 0; b < kHumanBoneCount; ++b) {
    if (!IsRequired(static_cast<HumanBone>(b))) continue;
    jump = std::max(jump, glm::length(current.positionWorld[b] - previous.positionWorld[b]));
  }
  return jump;
}

float FootHeightAboveRest(const Character& character, const HumanoidPose& pose, int side) {
  const int foot = Index(kFoot[side & 1]);
  const glm::vec3& up = character.upWorld;
  const float restHeight = glm::dot(character.restPose.positionWorld[foot], up) - character.floorY;
  return glm::dot(pose.positionWorld[foot], up) - character.floorY - restHeight;
}

ClipMetricsAccumulator::ClipMetricsAccumulator(const Character& source, const Character& target,
                                               const ClipMetricsOptions& options)
    : source_(source), target_(target), options_(options) {}

// Contact and penetration, summarised (metrics.h measures them per frame).
void ClipMetricsAccumulator::AddContacts(const FrameContactMetrics& contacts,
                                         ClipFrameMetrics* frame) {
  const float targetHeight = std::max(1e-6f, target_.height);
  if (contacts.contactCount > 0) {
    ++sums_.contactFrames;
    float sum = 0.0f;
    for (int j = 0; j < kEgocentricJointCount; ++j)
      if (contacts.inContact[j]) sum += contacts.contactError[j];
    sums_.contactSamples += contacts.contactCount;
    contactErrorSum_ += sum;
    frame->meanContactError = sum / static_cast<float>(contacts.contactCount);
    frame->maxContactError = contacts.maxContactError;
    sums_.maxContactError = std::max(sums_.maxContactError, contacts.maxContactError);
  }
  const float trunk = contacts.trunkPenetration / targetHeight;
  const float capsule = contacts.capsulePenetration / targetHeight;
  trunkSum_ += trunk;
  capsuleSum_ += capsule;
  orderSum_ += contacts.orderViolations;
  sums_.maxTrunkPenetration = std::max(sums_.maxTrunkPenetration, trunk);
  sums_.maxCapsulePenetration = std::max(sums_.maxCapsulePenetration, capsule);
}

// Fidelity: away from contact the egocentric mode should move like the baseline.
void ClipMetricsAccumulator::AddFidelity(Span<const Transform> targetLocal,
                                         Span<const Transform> baselineLocal,
                                         ClipFrameMetrics* frame) {
  const RotationDifference d = CompareJointRotations(target_, targetLocal, baselineLocal);
  frame->fidelityMeanDegrees = d.meanAngle * kDegrees;
  frame->fidelityMaxDegrees = d.maxAngle * kDegrees;
  ++sums_.noContactFrames;
  fidelitySum_ += frame->fidelityMeanDegrees;
  sums_.fidelityMaxDegrees = std::max(sums_.fidelityMaxDegrees, frame->fidelityMaxDegrees);
}

// Feet: planted on the source = near its rest height and slow; the target should stay put too.
std::array<bool, 2> ClipMetricsAccumulator::AddFeet(const HumanoidPose& sourcePose,
                                                    const HumanoidPose& targetPose,
                                                    ClipFrameMetrics* frame) {
  const float targetHeight = std::max(1e-6f, target_.height);
  const float sourceHeight = std::max(1e-6f, source_.height);
  std::array<bool, 2> planted{{false, false}};
  for (int side = 0; side < 2; ++side) {
    const int foot = Index(kFoot[side]);
    const float height = FootHeightAboveRest(source_, sourcePose, side);
    float speed = 0.0f;
    if (havePrevious_)
      speed = Horizontal(previousSource_.positionWorld[foot], sourcePose.positionWorld[foot],
                         source_.upWorld) *
              options_.frameRate;
    planted[side] = height < options_.footPlantedHeight * sourceHeight &&
                    speed < options_.footPlantedSpeed * sourceHeight;
    if (!planted[side]) continue;
    const float targetFoot =
        std::fabs(FootHeightAboveRest(target_, targetPose, side)) / targetHeight;
    frame->footHeight[side] = targetFoot;
    ++sums_.plantedSamples;
    footHeightSum_ += targetFoot;
    sums_.maxFootHeight = std::max(sums_.maxFootHeight, targetFoot);
    if (havePrevious_ && previousPlanted_[side]) {
      frame->footSlide[side] = Horizontal(previousTarget_.positionWorld[foot],
                                          targetPose.positionWorld[foot], target_.upWorld) /
                               targetHeight;
      footSlideSum_ += frame->footSlide[side];
      sourceSlideSum_ += Horizontal(previousSource_.positionWorld[foot],
                                    sourcePose.positionWorld[foot], source_.upWorld) /
                         sourceHeight;
      ++slideSamples_;
    }
  }
  return planted;
}

void ClipMetricsAccumulator::AddFrame(const HumanoidPose& sourcePose,
                                      const HumanoidPose& targetPose,
                                      Span<const Transform> targetLocal,
                                      Span<const Transform> baselineLocal,
                                      const FrameContactMetrics& contacts,
                                      ClipFrameMetrics* frameOut) {
  ClipFrameMetrics frame;
  const float targetHeight = std::max(1e-6f, target_.height);
  const float sourceHeight = std::max(1e-6f, source_.height);
  ++sums_.frameCount;
  AddContacts(contacts, &frame);
  if (contacts.contactCount == 0 && !baselineLocal.empty())
    AddFidelity(targetLocal, baselineLocal, &frame);
  const std::array<bool, 2> planted = AddFeet(sourcePose, targetPose, &frame);

  // Popping: the largest jump of any joint between consecutive frames.
  if (havePrevious_) {
    frame.jump = LargestJointJump(previousTarget_, targetPose) / targetHeight;
    sums_.maxJump = std::max(sums_.maxJump, frame.jump);
    sums_.sourceMaxJump =
        std::max(sums_.sourceMaxJump, LargestJointJump(previousSource_, sourcePose) / sourceHeight);
  }
  previousSource_ = sourcePose;
  previousTarget_ = targetPose;
  previousPlanted_ = planted;
  havePrevious_ = true;
  if (frameOut) *frameOut = frame;
}

ClipMetrics ClipMetricsAccumulator::Summary() const {
  ClipMetrics out = sums_;
  auto mean = [](double sum, int n) { return n > 0 ? static_cast<float>(sum / n) : 0.0f; };
  out.meanContactError = mean(contactErrorSum_, sums_.contactSamples);
  out.meanTrunkPenetration = mean(trunkSum_, sums_.frameCount);
  out.meanCapsulePenetration = mean(capsuleSum_, sums_.frameCount);
  out.meanOrderViolations = mean(orderSum_, sums_.frameCount);
  out.fidelityMeanDegrees = mean(fidelitySum_, sums_.noContactFrames);
  out.meanFootHeight = mean(footHeightSum_, sums_.plantedSamples);
  out.meanFootSlide = mean(footSlideSum_, slideSamples_);
  out.sourceMeanFootSlide = mean(sourceSlideSum_, slideSamples_);
  return out;
}

}  // namespace egomap
