// Contact anchoring of the end joints (our extension of the method, docs/choices.md "Contact
// anchoring"). The paper's joint target is the importance-weighted blend of one candidate per
// surface element (METHOD.md section 4). Where a hand touches one element, the ~60 other
// candidates (each right about its own element, not about the touched one on a body of other
// proportions) still hold most of the weight, and the blend sinks the hand into the element or
// floats it off: the appendix child's hand went 1-2 cm into the arm it rests on. The anchor keeps
// the blend's position along the touched element and takes the distance from it from that
// element's own candidate: the blended target moves along the element's normal until its distance
// to the element is the candidate's. Where several elements are about as close (a palm on the
// belly touches three triangles) their shifts are blended by a soft minimum of the source gaps,
// so nothing jumps where the nearest element changes. No allocation.
#pragma once
#include <array>

#include "egomap/body_surface.h"
#include "engine/denormalization.h"
#include "engine/egocentric_coordinates.h"
#include "egomap/status.h"

namespace egomap {

struct ContactAnchor {
  float weight = 0.0f;         // 0: the source joint is not near any element; 1: full anchoring
  int element = -1;            // the element with the smallest source gap (-1: none used)
  glm::vec3 shiftWorld{0.0f};  // what was added to the joint's target
};

struct ContactAnchors {
  std::array<ContactAnchor, kEgocentricJointCount> joints;
};

struct AnchorContacts {
  // The source coordinates (their debug displacement gives |v|) and the targets denormalised from
  // them on `targetSurface`; targets->positionWorld of the anchored joints is moved in place.
  const EgocentricCoordinates* coordinates = nullptr;
  const PosedSurface* targetSurface = nullptr;
  EgocentricTargets* targets = nullptr;
  // Optional limb radius at each source joint (EgocentricJointRadius): the source gap is then
  // |v| - r_J, as in the surface-gap denormalisation. Null: |v|.
  const std::array<float, kEgocentricJointCount>* sourceJointRadius = nullptr;
  // With sourceJointRadius: the source gap of each entry takes the limb extent the coordinates
  // used (EgocentricCoordinateDebug::limbExtent: a hand's or foot's extent toward the element)
  // where it is below the limb radius, the radius elsewhere.
  bool entryLimbExtent = false;
  float sourceHeight = 0.0f;
  // Full anchoring where the smallest source gap is at most this share of the source height, none
  // from noAnchorGap on (smoothstep in between): a hand 2 cm off a crude capsule is resting on
  // the skin (the capsules are fitted inside it), one a hand length away is not touching.
  float fullAnchorGap = 0.015f;
  float noAnchorGap = 0.04f;
  // Width of the soft minimum over the elements' gaps, share of the source height (weights
  // exp(-(g - g_min) / width), ending at 6 widths).
  float blendWidth = 0.005f;
  // Anchor the elbows and knees too (measured worse on the shipped contact motions: their
  // targets matter only through the IK's swivel and the Appendix C blend).
  bool midJoints = false;
  ContactAnchors* output = nullptr;  // optional

  Status Validate() const;  // lists every failure
  // Assumes Validate() passes (asserted in debug builds): the caller validates at its boundary
  // (the Retargeter once per frame). Returns Ok.
  Status Run() const;
};

}  // namespace egomap
