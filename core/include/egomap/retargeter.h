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
#include "egomap/status.h"

namespace egomap {

enum class RetargetMode { kEgocentric, kBaseline };
const char* RetargetModeName(RetargetMode mode);  // "egocentric", "baseline"

struct RetargetOptions {
  RetargetMode mode = RetargetMode::kEgocentric;
  bool debug = false;     // fill RetargetDebug every frame
  bool usePlanes = true;  // spatial-order half-space constraints (METHOD.md section 5)
  float epsilon = 1e-3f;  // Appendix A epsilon
  // Denormalise-and-solve passes (METHOD.md section 4 choice): 1 reads the other limbs' capsules
  // from the base pose; 2 re-poses the target surface after the first IK and solves again, so a
  // hand that rests on the other arm follows where that arm went (docs/choices.md).
  int passes = 2;
  // Surface-gap denormalisation (docs/choices.md "Surface gap"): the kinematic path scales the gap
  // between the joint's own limb surface and the element, not the distance of the joint centre,
  // so a thick-limbed target does not sink into the body and a thin-limbed one does not float.
  bool surfaceGap = true;
  // Trunk clearance of the upper arms (trunk_clearance.h, docs/choices.md "Trunk clearance"): the
  // elbow target is moved where the upper arm's outer half does not sink into the trunk. It
  // removes most of the trunk penetration of thick-armed targets (measured in docs/choices.md);
  // false gives the paper's method alone.
  bool trunkClearance = true;
  // Contact anchoring of the hands and feet (contact_anchor.h, docs/choices.md "Contact
  // anchoring"): where a source end joint is near an element, its blended target takes its
  // distance to that element from the element's own candidate. With it the trunk clearance also
  // moves an arm the other hand rests on (the hand follows the arm). false: the blend alone.
  bool contactAnchor = true;
  // Passes after the first re-pose the target's capsules only this fraction of the way from where
  // the previous pass read them to where its IK put them (docs/choices.md "Passes"): two limbs
  // that reference each other (folded arms, knees together) otherwise each chase the other's old
  // position and overshoot by the same amount, so odd and even passes alternate. 1 re-poses fully.
  float passStep = 0.5f;
  // Entries whose normalised importance is below this are left out of the denormalisation, those
  // below twice it fade in (docs/choices.md "Importance cutoff"): over half of a joint's ~60
  // entries are triangles facing away from it, weighing 1e-5 each; the default 1e-4 takes a fifth
  // off the cost of a frame and moves the targets by at most 3e-5 m. 0 blends every entry, as the
  // paper does.
  float importanceCutoff = 1e-4f;
  // Arm pair refinement (our extension, docs/choices.md "Arm pair refinement"): after the limb IK,
  // the two arms' elbows and hands are moved together onto the pair's constraints (capsules of
  // different arms no deeper into each other than on the source, the crossed forearms' order, a
  // hand's anchored distance to the other arm, the trunk clearance), then re-solved.
  bool armPair = true;
  // Feet on the floor (docs/choices.md "Floor and foot planting"): the floor as a reference
  // element for the heels and toes, online foot planting (contacts detected on the source's
  // current and past frames; planted heels and toes held on the target, released with a fade;
  // the hips lowered when a held foot is out of reach) and horizontal root motion scaled by the
  // leg length (the stride). The retargeter's only temporal state; false: none.
  bool footPlanting = true;
  // Legs whose knee and ankle are far from every element on the source follow the base retarget
  // (docs/choices.md "Legs away from contact"); false: the egocentric IK everywhere.
  bool legsFollowSource = true;
};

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
