// The retargeter: built once from a source and a target character, then frame by frame, online
// (no look-ahead). METHOD.md pipeline; the baseline mode is the same code path with the
// egocentric stages switched off. Its only temporal state is the foot planting's (which source
// heels and toes are planted, and where the target's were pinned): Reset() clears it, as seeking
// must (docs/choices.md "Floor and foot planting").
#pragma once
#include <array>
#include <memory>
#include <vector>

#include "egomap/asset.h"
#include "egomap/body_surface.h"
#include "egomap/character.h"
#include "egomap/retarget_options.h"
#include "egomap/status.h"

namespace egomap {

struct ReferencePointDebug {
  glm::vec3 sourceWorld;     // reference point on the source surface
  glm::vec3 targetWorld;     // denormalised reference point on the target surface
  glm::vec3 candidateWorld;  // the candidate joint position it proposes on the target
  float importance = 0.0f;   // normalised importance
  int joint = 0;             // egocentric joint 0..7
  int element = 0;           // surface element id
};

struct PlaneDebug {
  glm::vec3 pointWorld;
  glm::vec3 normalWorld;
  float sigma = 1.0f;
  int constrainedSegment = 0;
  int referenceSegment = 0;
};

struct RetargetDebug {
  std::vector<ReferencePointDebug> referencePoints;  // capacity reserved once
  std::array<glm::vec3, 8> targetPositionWorld;      // egocentric joint targets
  std::array<glm::vec3, 8> solvedPositionWorld;      // where the IK put them
  std::vector<PlaneDebug> planes;                    // 48
  PosedSurface sourceSurface;
  PosedSurface targetSurface;
};

class Retargeter {
 public:
  static Expected<std::unique_ptr<Retargeter>> Create(const Character& source,
                                                      const Character& target,
                                                      const RetargetOptions& options = {});
  ~Retargeter();
  // sourceLocal: local transforms of every source joint; targetLocalOut: every target joint.
  // frameSeconds: time since the previous frame (the foot planting's source speeds). No heap
  // allocation. Writes nothing on failure.
  Status Retarget(Span<const Transform> sourceLocal, Span<Transform> targetLocalOut,
                  float frameSeconds = 1.0f / 30.0f);
  // Forgets the foot planting's past frames (the next frame starts afresh): call it on a seek, a
  // loop or a new clip. RetargetClip does it first.
  void Reset();
  // Whether the heel or toe of a foot (0 left, 1 right) is planted on the last frame.
  bool FootPlanted(int side) const;
  const RetargetDebug& debug() const;
  const Character& source() const;
  const Character& target() const;
  const RetargetOptions& options() const;
  void SetMode(RetargetMode mode);
  // Samples the source clip at its frame rate and retargets every frame into a target clip of the
  // same frame count and rate (LINEAR keys for every target joint). Resets first, then runs the
  // frames in order with frameSeconds = 1 / rate: the same as Reset() and Retarget() frame by frame.
  Expected<AnimationClip> RetargetClip(const AnimationClip& sourceClip);

  struct Impl;

 private:
  explicit Retargeter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace egomap
