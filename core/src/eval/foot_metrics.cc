// Feet and legs of a retargeted clip (foot_metrics.h; docs/evaluation.md "Feet and legs").
#include "egomap/foot_metrics.h"

#include <algorithm>
#include <cmath>

#include "egomap/clip_metrics.h"
#include "engine/foot_planting.h"
#include "engine/leg_contact.h"

namespace egomap {

namespace {

constexpr HumanBone kFootBone[2] = {HumanBone::kLeftFoot, HumanBone::kRightFoot};
constexpr HumanBone kLegBones[2][3] = {
    {HumanBone::kLeftUpperLeg, HumanBone::kLeftLowerLeg, HumanBone::kLeftFoot},
    {HumanBone::kRightUpperLeg, HumanBone::kRightLowerLeg, HumanBone::kRightFoot}};

glm::vec3 Horizontal(const glm::vec3& v, const glm::vec3& up) { return v - glm::dot(v, up) * up; }

bool Under(const Skeleton& skeleton, int joint, int ancestor) {
  for (int j = joint; j >= 0; j = skeleton.parents[j])
    if (j == ancestor) return true;
  return false;
}

}  // namespace

FootMetricsAccumulator::FootMetricsAccumulator(const Character& source, const Character& target,
                                               const Asset* targetAsset, float frameRate)
    : source_(source), target_(target), frameRate_(frameRate > 0.0f ? frameRate : 30.0f) {
  const FootContactPoints s = ComputeFootContactPoints(source), t = ComputeFootContactPoints(target);
  for (int side = 0; side < 2; ++side)
    for (int k = 0; k < 2; ++k) {
      sourcePoints_[side][k] = {s.points[side][k].joint, s.points[side][k].offsetLocal};
      targetPoints_[side][k] = {t.points[side][k].joint, t.points[side][k].offsetLocal};
    }
  if (targetAsset == nullptr) return;
  // The vertices whose heaviest joint is a foot or below it (toes, toe ends).
  const int n = target.skeleton.jointCount();
  std::vector<int> matrixOf;  // per skin entry of the current primitive's skin
  for (const MeshPrimitive& p : targetAsset->meshes) {
    if (p.skin < 0 || p.skin >= static_cast<int>(targetAsset->skins.size())) continue;
    const Skin& skin = targetAsset->skins[p.skin];
    if (p.jointIndices.size() != p.positions.size() || p.weights.size() != p.positions.size()) continue;
    matrixOf.assign(skin.joints.size(), -1);
    for (size_t v = 0; v < p.positions.size(); ++v) {
      const glm::u16vec4 ji = p.jointIndices[v];
      const glm::vec4 w = p.weights[v];
      int heaviest = 0;
      for (int k = 1; k < 4; ++k)
        if (w[k] > w[heaviest]) heaviest = k;
      if (ji[heaviest] >= skin.joints.size()) continue;
      const int joint = skin.joints[ji[heaviest]];
      if (joint < 0 || joint >= n) continue;
      for (int side = 0; side < 2; ++side) {
        if (!Under(target.skeleton, joint, target.resolvedJoint[Index(kFootBone[side])])) continue;
        SkinVertex sv;
        sv.bindPosition = p.positions[v];
        sv.weight = w;
        bool ok = true;
        for (int k = 0; k < 4; ++k) {
          if (ji[k] >= skin.joints.size()) {
            ok = false;
            break;
          }
          if (matrixOf[ji[k]] < 0) {
            matrixOf[ji[k]] = static_cast<int>(inverseBind_.size());
            inverseBind_.push_back(ji[k] < skin.inverseBindMatrices.size()
                                       ? skin.inverseBindMatrices[ji[k]]
                                       : glm::mat4(1.0f));
            inverseBindJoint_.push_back(skin.joints[ji[k]]);
          }
          sv.joint[k] = skin.joints[ji[k]];
          sv.matrix[k] = matrixOf[ji[k]];
        }
        if (ok) footVertices_[side].push_back(sv);
      }
    }
  }
  matrices_.resize(inverseBind_.size());
  sums_.onSkin = !footVertices_[0].empty() && !footVertices_[1].empty();
}

float FootMetricsAccumulator::LowestFootPoint(int side) const {
  const glm::vec3 up = target_.upWorld;
  float lowest = 3.4e38f;
  for (const SkinVertex& v : footVertices_[side]) {
    glm::vec3 p(0.0f);
    for (int k = 0; k < 4; ++k)
      if (v.weight[k] > 0.0f) p += v.weight[k] * glm::vec3(matrices_[v.matrix[k]] * glm::vec4(v.bindPosition, 1.0f));
    lowest = std::min(lowest, glm::dot(p, up));
  }
  return lowest;
}

void FootMetricsAccumulator::AddFrame(Span<const glm::mat4> sourceGlobal,
                                      Span<const glm::mat4> targetGlobal,
                                      Span<const glm::mat4> baselineGlobal,
                                      const FrameContactMetrics& contacts) {
  const auto world = [](const ContactPoint& p, Span<const glm::mat4> global) {
    return glm::vec3(global[p.joint] * glm::vec4(p.offsetLocal, 1.0f));
  };
  const FootPlantingOptions plant;
  const float hs = source_.height, ht = target_.height;
  const glm::vec3 upS = source_.upWorld, upT = target_.upWorld;
  if (sums_.onSkin)
    for (size_t m = 0; m < matrices_.size(); ++m)
      matrices_[m] = targetGlobal[inverseBindJoint_[m]] * inverseBind_[m];
  for (int side = 0; side < 2; ++side) {
    bool footPlanted = false;
    std::array<glm::vec3, 2> s, t;
    for (int k = 0; k < 2; ++k) {
      s[k] = world(sourcePoints_[side][k], sourceGlobal);
      t[k] = world(targetPoints_[side][k], targetGlobal);
      const float height = glm::dot(s[k], upS) - source_.floorY;
      const float speed = havePrevious_
                              ? glm::length(Horizontal(s[k] - previousSource_[side][k], upS)) * frameRate_
                              : 0.0f;
      const bool was = planted_[side][k];
      planted_[side][k] = ContactPlanted(was, height, speed, hs, plant);
      footPlanted = footPlanted || planted_[side][k];
      if (was && planted_[side][k] && havePrevious_) {
        slideSum_ += glm::length(Horizontal(t[k] - previousTarget_[side][k], upT)) / ht;
        sourceSlideSum_ += glm::length(Horizontal(s[k] - previousSource_[side][k], upS)) / hs;
        ++slidePairs_;
      }
    }
    const float lowest = sums_.onSkin ? LowestFootPoint(side)
                                      : std::min(glm::dot(t[0], upT), glm::dot(t[1], upT));
    const float above = lowest - target_.floorY;
    sums_.maxDepthBelowFloor = std::max(sums_.maxDepthBelowFloor, -above);
    if (footPlanted) {
      ++sums_.plantedSamples;
      heightSum_ += std::fabs(above) / ht;
      sums_.maxPlantedHeight = std::max(sums_.maxPlantedHeight, std::fabs(above) / ht);
    }
    previousSource_[side] = s;
    previousTarget_[side] = t;
  }
  havePrevious_ = true;
  // Leg drift where no source knee or ankle is near an element (the leg gate's "no contact").
  if (baselineGlobal.size() == targetGlobal.size()) {
    float nearest = 3.4e38f;
    for (int j = 4; j < 8; ++j) nearest = std::min(nearest, contacts.sourceGap[j]);
    if (nearest >= LegContactGateOptions().noContactGap * hs) {
      float sum = 0.0f;
      for (const auto& leg : kLegBones)
        for (HumanBone b : leg) {
          const int j = target_.resolvedJoint[Index(b)];
          const float angle =
              RotationAngleBetween(RotationOf(targetGlobal[j]), RotationOf(baselineGlobal[j])) *
              57.29578f;
          sum += angle;
          sums_.legDriftMaxDegrees = std::max(sums_.legDriftMaxDegrees, angle);
        }
      driftSum_ += sum / 6.0f;
      ++sums_.legFreeFrames;
    }
  }
}

FootMetrics FootMetricsAccumulator::Summary() const {
  FootMetrics out = sums_;
  out.meanPlantedHeight = out.plantedSamples > 0 ? static_cast<float>(heightSum_ / out.plantedSamples) : 0.0f;
  out.slidePerSecond = slidePairs_ > 0 ? static_cast<float>(slideSum_ / slidePairs_ * frameRate_) : 0.0f;
  out.sourceSlidePerSecond =
      slidePairs_ > 0 ? static_cast<float>(sourceSlideSum_ / slidePairs_ * frameRate_) : 0.0f;
  out.legDriftMeanDegrees = out.legFreeFrames > 0 ? static_cast<float>(driftSum_ / out.legFreeFrames) : 0.0f;
  return out;
}

}  // namespace egomap
