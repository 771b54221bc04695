// Clip-level quality of a retargeted motion (METHOD.md section 8): what the per-frame
// contact metrics (metrics.h) do not see. Fidelity to the baseline on frames without contact,
// popping (frame-to-frame jumps), and foot behaviour where the source foot is planted.
#pragma once
#include <array>

#include "egomap/character.h"
#include "egomap/metrics.h"
#include "egomap/span.h"

namespace egomap {

struct ClipMetricsOptions {
  // A source foot is planted when its joint is within this share of the source height above its
  // rest height over the floor, and moves horizontally slower than footPlantedSpeed heights/s.
  float footPlantedHeight = 0.02f;
  float footPlantedSpeed = 0.15f;
  float frameRate = 30.0f;  // of the sampled clip, for the planted speed
};

// Angle of the rotation taking `a` to `b`, radians in [0, pi] (q and -q are the same rotation).
float RotationAngleBetween(const glm::quat& a, const glm::quat& b);

// Mean and max, over the required canonical bones present in `character`, of the angle between
// the joint local rotations of two poses of that character (radians).
struct RotationDifference {
  float meanAngle = 0.0f;
  float maxAngle = 0.0f;
};
RotationDifference CompareJointRotations(const Character& character, Span<const Transform> localA,
                                         Span<const Transform> localB);

// Largest displacement of a required canonical joint between two consecutive poses (metres).
float LargestJointJump(const HumanoidPose& previous, const HumanoidPose& current);

// Height of a foot joint above the floor minus its rest height there (metres): 0 at rest stance.
float FootHeightAboveRest(const Character& character, const HumanoidPose& pose, int side);

// One frame's clip metrics. Angles in degrees, lengths in target heights (so targets of different
// sizes compare). Values that do not apply to the frame are negative (-1).
struct ClipFrameMetrics {
  float meanContactError = -1.0f;  // over joints in contact; -1 when none
  float maxContactError = 0.0f;
  float fidelityMeanDegrees = -1.0f;  // vs baseline, frames with no contact; -1 otherwise
  float fidelityMaxDegrees = -1.0f;
  float jump = 0.0f;  // LargestJointJump / target height (0 on the first frame)
  std::array<float, 2> footHeight{{-1.0f, -1.0f}};  // |FootHeightAboveRest| / H where planted
  std::array<float, 2> footSlide{{-1.0f, -1.0f}};   // horizontal foot motion / H, planted twice
};

struct ClipMetrics {
  int frameCount = 0;
  int contactFrames = 0;          // frames with at least one joint in contact on the source
  int contactSamples = 0;         // joint-frames in contact
  float meanContactError = 0.0f;  // over contactSamples, in heights
  float maxContactError = 0.0f;
  float meanTrunkPenetration = 0.0f;  // per frame, in target heights
  float maxTrunkPenetration = 0.0f;
  float meanCapsulePenetration = 0.0f;
  float maxCapsulePenetration = 0.0f;
  float meanOrderViolations = 0.0f;  // per frame, of the 48 planes
  int noContactFrames = 0;
  float fidelityMeanDegrees = 0.0f;  // mean over no-contact frames of the per-frame mean angle
  float fidelityMaxDegrees = 0.0f;
  float maxJump = 0.0f;         // target, heights per frame
  float sourceMaxJump = 0.0f;   // the source's own, for reference
  int plantedSamples = 0;       // foot-frames where the source foot is planted
  float meanFootHeight = 0.0f;  // heights
  float maxFootHeight = 0.0f;
  float meanFootSlide = 0.0f;        // heights per planted frame pair
  float sourceMeanFootSlide = 0.0f;  // the source's, in source heights
};

// Accumulates a clip frame by frame (frames in order). No allocation.
class ClipMetricsAccumulator {
 public:
  ClipMetricsAccumulator(const Character& source, const Character& target,
                         const ClipMetricsOptions& options = {});
  // `baselineLocal` may be empty (no fidelity). `contacts` from MeasureFrameContacts on the same
  // poses. Writes the frame's values to `frameOut` when not null.
  void AddFrame(const HumanoidPose& sourcePose, const HumanoidPose& targetPose,
                Span<const Transform> targetLocal, Span<const Transform> baselineLocal,
                const FrameContactMetrics& contacts, ClipFrameMetrics* frameOut);
  ClipMetrics Summary() const;

 private:
  // The steps of AddFrame, in order.
  void AddContacts(const FrameContactMetrics& contacts, ClipFrameMetrics* frame);
  void AddFidelity(Span<const Transform> targetLocal, Span<const Transform> baselineLocal,
                   ClipFrameMetrics* frame);
  std::array<bool, 2> AddFeet(const HumanoidPose& sourcePose, const HumanoidPose& targetPose,
                              ClipFrameMetrics* frame);

  const Character& source_;
  const Character& target_;
  ClipMetricsOptions options_;
  ClipMetrics sums_;
  double contactErrorSum_ = 0, trunkSum_ = 0, capsuleSum_ = 0, orderSum_ = 0, fidelitySum_ = 0;
  double footHeightSum_ = 0, footSlideSum_ = 0, sourceSlideSum_ = 0;
  int slideSamples_ = 0;
  bool havePrevious_ = false;
  HumanoidPose previousSource_{}, previousTarget_{};
  std::array<bool, 2> previousPlanted_{{false, false}};
};

}  // namespace egomap
