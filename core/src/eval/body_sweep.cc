// The body sweep (docs/evaluation.md "Body sweep").
#include "egomap/body_sweep.h"

#include <cstdio>

#include "egomap/metrics.h"
#include "egomap/retargeter.h"

namespace egomap {
namespace {

// A range [lo, hi]; lengths and radii as shares of the height, the height in metres.
struct Range {
  float lo, hi;
};

// One class: a box of the Table 1 space. Forearm and shank radii are shares of the upper
// segment's radius.
struct SweepClass {
  const char* name;
  Range height, arm, leg, upperArmRadius, lowerArmShare, upperLegRadius, lowerLegShare, belly,
      head;
};

constexpr Range kArmShare{0.7f, 0.9f}, kLegShare{0.6f, 0.8f};
// An adult of ordinary proportions; the other classes move one or a few axes out of it.
constexpr SweepClass kClasses[] = {
    {"typical", {1.5f, 1.95f}, {0.30f, 0.36f}, {0.44f, 0.50f}, {0.020f, 0.030f}, kArmShare,
     {0.035f, 0.050f}, kLegShare, {0.10f, 0.15f}, {0.12f, 0.14f}},
    {"toddler", {0.8f, 1.05f}, {0.25f, 0.32f}, {0.25f, 0.36f}, {0.035f, 0.060f}, kArmShare,
     {0.045f, 0.060f}, kLegShare, {0.15f, 0.22f}, {0.18f, 0.22f}},
    {"child", {1.0f, 1.5f}, {0.28f, 0.34f}, {0.38f, 0.46f}, {0.025f, 0.040f}, kArmShare,
     {0.035f, 0.050f}, kLegShare, {0.12f, 0.17f}, {0.15f, 0.18f}},
    {"tall", {1.95f, 2.1f}, {0.32f, 0.38f}, {0.46f, 0.52f}, {0.015f, 0.028f}, kArmShare,
     {0.030f, 0.045f}, kLegShare, {0.09f, 0.14f}, {0.11f, 0.13f}},
    {"thin", {1.4f, 2.0f}, {0.30f, 0.38f}, {0.44f, 0.52f}, {0.008f, 0.015f}, kArmShare,
     {0.015f, 0.025f}, kLegShare, {0.07f, 0.10f}, {0.11f, 0.14f}},
    {"thickLimbed", {1.2f, 1.9f}, {0.28f, 0.36f}, {0.40f, 0.48f}, {0.045f, 0.060f}, kArmShare,
     {0.050f, 0.060f}, kLegShare, {0.14f, 0.20f}, {0.12f, 0.16f}},
    {"stocky", {1.4f, 1.75f}, {0.27f, 0.32f}, {0.36f, 0.42f}, {0.030f, 0.045f}, kArmShare,
     {0.045f, 0.060f}, kLegShare, {0.17f, 0.23f}, {0.12f, 0.15f}},
    {"bigBelly", {1.5f, 1.9f}, {0.30f, 0.36f}, {0.42f, 0.50f}, {0.025f, 0.040f}, kArmShare,
     {0.040f, 0.055f}, kLegShare, {0.22f, 0.30f}, {0.12f, 0.14f}},
    {"longArms", {1.5f, 1.95f}, {0.45f, 0.60f}, {0.44f, 0.50f}, {0.020f, 0.030f}, kArmShare,
     {0.035f, 0.050f}, kLegShare, {0.10f, 0.15f}, {0.12f, 0.14f}},
    {"shortArms", {1.5f, 1.95f}, {0.25f, 0.28f}, {0.44f, 0.50f}, {0.020f, 0.030f}, kArmShare,
     {0.035f, 0.050f}, kLegShare, {0.10f, 0.15f}, {0.12f, 0.14f}},
    {"longLegs", {1.5f, 1.95f}, {0.30f, 0.36f}, {0.54f, 0.60f}, {0.020f, 0.030f}, kArmShare,
     {0.035f, 0.050f}, kLegShare, {0.10f, 0.15f}, {0.11f, 0.13f}},
    {"shortLegs", {1.5f, 1.95f}, {0.30f, 0.36f}, {0.25f, 0.34f}, {0.020f, 0.030f}, kArmShare,
     {0.035f, 0.050f}, kLegShare, {0.10f, 0.15f}, {0.12f, 0.14f}},
    {"bigHead", {1.3f, 1.9f}, {0.30f, 0.36f}, {0.42f, 0.48f}, {0.020f, 0.030f}, kArmShare,
     {0.035f, 0.050f}, kLegShare, {0.10f, 0.15f}, {0.18f, 0.22f}},
};

// Radical inverse of i in `base` (the Halton sequence's coordinate), in [0, 1).
float RadicalInverse(int i, int base) {
  float result = 0.0f, f = 1.0f / static_cast<float>(base);
  for (int n = i; n > 0; n /= base, f /= static_cast<float>(base))
    result += f * static_cast<float>(n % base);
  return result;
}

float Pick(const Range& r, int i, int base) { return r.lo + (r.hi - r.lo) * RadicalInverse(i, base); }

}  // namespace

std::vector<std::string> SweepClassNames() {
  std::vector<std::string> out;
  for (const SweepClass& c : kClasses) out.push_back(c.name);
  return out;
}

std::vector<SweepBody> SweepBodies(int perClass) {
  std::vector<SweepBody> out;
  for (const SweepClass& c : kClasses) {
    for (int k = 0; k < perClass; ++k) {
      const int i = k + 1;  // Halton index 0 is the box corner on every axis
      SweepBody body;
      char name[64];
      std::snprintf(name, sizeof(name), "%s_%02d", c.name, k);
      body.name = name;
      body.bodyClass = c.name;
      BodyMeasurements& m = body.measurements;
      const float h = Pick(c.height, i, 2);
      m.height = h;
      m.armLength = h * Pick(c.arm, i, 3);
      m.legLength = h * Pick(c.leg, i, 5);
      m.upperArmRadius = h * Pick(c.upperArmRadius, i, 7);
      m.lowerArmRadius = m.upperArmRadius * Pick(c.lowerArmShare, i, 11);
      m.upperLegRadius = h * Pick(c.upperLegRadius, i, 13);
      m.lowerLegRadius = m.upperLegRadius * Pick(c.lowerLegShare, i, 17);
      m.bellyThickness = h * Pick(c.belly, i, 19);
      m.headSize = h * Pick(c.head, i, 23);
      out.push_back(body);
    }
  }
  return out;
}

Expected<SweepClip> PrepareSweepClip(const std::string& name, const Character& source,
                                     const Asset* sourceAsset, const AnimationClip& clip,
                                     int stride, const SkinContactOptions& options) {
  auto surface = ContactSurface::Create(source, sourceAsset);
  if (!surface.ok()) return Status::Error(name + ": " + surface.message());
  SweepClip out;
  out.name = name;
  out.source = &source;
  out.clip = &clip;
  out.stride = stride < 1 ? 1 : stride;
  out.sourceIsSkin = surface->isSkin();
  const int frames = clip.frameCount();
  out.sourceContacts.resize(frames);
  std::vector<Transform> local(source.skeleton.jointCount());
  for (int f = 0; f < frames; f += out.stride) {
    EGOMAP_RETURN_IF_ERROR(SampleClip(source.skeleton, clip, f / clip.frameRate, local));
    EGOMAP_RETURN_IF_ERROR(surface->Pose(local));
    FindSourceContacts(*surface, options, &out.sourceContacts[f]);
  }
  return out;
}

Expected<SweepScore> ScoreSweepTarget(const SweepClip& clip, const Character& target,
                                      ContactSurface* targetSurface,
                                      const SkinContactOptions& options,
                                      const RetargetOptions& egocentricOptions) {
  const Character& source = *clip.source;
  SweepScore score;
  std::vector<Transform> sourceLocal(source.skeleton.jointCount());
  std::vector<Transform> targetLocal(target.skeleton.jointCount());
  // The crude surface's hand as the egocentric options map it (the wrist sphere, or the effector's
  // own extent).
  ContactMetricsOptions crudeOptions;
  crudeOptions.effectorExtent = egocentricOptions.effectorExtent;
  FrameEvaluator crude(source, target, crudeOptions);
  FrameContactMetrics crudeFrame;
  SkinContactFrame frame;
  for (RetargetMode mode : {RetargetMode::kEgocentric, RetargetMode::kBaseline}) {
    RetargetOptions retargetOptions;
    if (mode == RetargetMode::kEgocentric) retargetOptions = egocentricOptions;
    retargetOptions.mode = mode;
    auto retargeter = Retargeter::Create(source, target, retargetOptions);
    if (!retargeter.ok()) return retargeter.status();
    SweepModeScore& out = mode == RetargetMode::kEgocentric ? score.egocentric : score.baseline;
    SkinContactAccumulator accumulator(options);
    double crudeErrorSum = 0.0;
    const int frames = static_cast<int>(clip.sourceContacts.size());
    // Every frame is retargeted in order (the retargeter carries state from frame to frame).
    for (int f = 0; f < frames; ++f) {
      EGOMAP_RETURN_IF_ERROR(
          SampleClip(source.skeleton, *clip.clip, f / clip.clip->frameRate, sourceLocal));
      EGOMAP_RETURN_IF_ERROR(
          (*retargeter)->Retarget(sourceLocal, targetLocal, 1.0f / clip.clip->frameRate));
      if (f % clip.stride != 0) continue;
      frame = clip.sourceContacts[f];
      if (frame.count > 0) {
        EGOMAP_RETURN_IF_ERROR(targetSurface->Pose(targetLocal));
        MeasureTargetContacts(*targetSurface, options, &frame);
      }
      accumulator.Add(frame);
      EGOMAP_RETURN_IF_ERROR(crude.Measure(sourceLocal, targetLocal, &crudeFrame));
      for (int j = 0; j < kEgocentricJointCount; ++j) {
        if (!crudeFrame.inContact[j]) continue;
        ++out.crudeContacts;
        out.crudeKept += crudeFrame.contactError[j] <= options.keptGapShare ? 1 : 0;
        crudeErrorSum += crudeFrame.contactError[j];
      }
    }
    out.skin = accumulator.Summary();
    if (out.crudeContacts > 0)
      out.crudeMeanError = static_cast<float>(crudeErrorSum / out.crudeContacts);
  }
  return score;
}

}  // namespace egomap
