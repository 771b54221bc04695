// Feet and legs of a retargeted clip (docs/evaluation.md "Feet and legs"): planted-foot height
// above the floor and depth below it, measured on the skin's lowest foot vertex when the target
// has a skin (else its heel and toe points), slide while planted, and leg drift from the baseline
// on frames where the source's legs touch nothing. Planted = the foot planting's own source
// detection (a heel or toe low and slow, with hysteresis), so the metric and the method agree on
// what a planted foot is.
#pragma once
#include <array>
#include <vector>

#include "egomap/asset.h"
#include "egomap/character.h"
#include "egomap/metrics.h"
#include "egomap/span.h"

namespace egomap {

struct FootMetrics {
  int plantedSamples = 0;          // foot-frames planted on the source
  float meanPlantedHeight = 0.0f;  // |lowest foot point - floor| / target height, planted samples
  float maxPlantedHeight = 0.0f;
  float maxDepthBelowFloor = 0.0f;  // metres, every frame and foot (0: never below)
  float slidePerSecond = 0.0f;      // target heights per second, planted frame pairs
  float sourceSlidePerSecond = 0.0f;  // the source's own, source heights per second
  int legFreeFrames = 0;             // frames where no source knee or ankle touches an element
  float legDriftMeanDegrees = 0.0f;  // leg bones' world rotation vs the baseline, those frames
  float legDriftMaxDegrees = 0.0f;
  bool onSkin = false;               // heights from skin vertices
};

// Accumulates a clip frame by frame (frames in order). Allocates only in the constructor.
class FootMetricsAccumulator {
 public:
  // `targetAsset`: the target's asset for its skin (null or unskinned: the heel and toe points).
  FootMetricsAccumulator(const Character& source, const Character& target, const Asset* targetAsset,
                         float frameRate);
  // World matrices of every joint; `baselineGlobal` may be empty (no drift). `contacts` from
  // MeasureFrameContacts on the same frame (its source gaps tell the legs in contact).
  void AddFrame(Span<const glm::mat4> sourceGlobal, Span<const glm::mat4> targetGlobal,
                Span<const glm::mat4> baselineGlobal, const FrameContactMetrics& contacts);
  FootMetrics Summary() const;

 private:
  struct SkinVertex {
    glm::vec3 bindPosition;
    std::array<int, 4> joint;  // skeleton joints
    std::array<int, 4> matrix;  // into matrices_
    glm::vec4 weight;
  };
  float LowestFootPoint(int side) const;  // of this frame's matrices_

  struct ContactPoint {  // foot_planting.h's FootContactPoint
    int joint = 0;
    glm::vec3 offsetLocal{0.0f};
  };
  using FootPoints = std::array<std::array<ContactPoint, 2>, 2>;  // [side][heel, toe]

  const Character& source_;
  const Character& target_;
  float frameRate_;
  FootPoints sourcePoints_{}, targetPoints_{};
  std::array<std::vector<SkinVertex>, 2> footVertices_;
  std::vector<glm::mat4> inverseBind_;  // per skin matrix used by a foot vertex
  std::vector<int> inverseBindJoint_;
  std::vector<glm::mat4> matrices_;     // this frame's skinning matrices
  FootMetrics sums_;
  double heightSum_ = 0, slideSum_ = 0, sourceSlideSum_ = 0, driftSum_ = 0;
  int slidePairs_ = 0;
  std::array<std::array<bool, 2>, 2> planted_{};
  std::array<std::array<glm::vec3, 2>, 2> previousSource_{}, previousTarget_{};
  bool havePrevious_ = false;
};

}  // namespace egomap
