// How each trunk/head vertex is placed at calibration (docs/body-surface.md): a ray from the
// body axis at a level defined by the rest joint heights, in a direction fixed in the body frame
// (forward / up / left at rest). Shared by body_surface.cc (topology) and calibration.cc.
#pragma once
#include "egomap/body_surface.h"

namespace egomap::internal {

enum class TrunkLevel : int {
  kHips = 0,       // hip line + 0.08 (shoulder line - hip line)
  kBelly,          // hip line + 0.30 (...): the navel
  kChest,          // hip line + 0.80 (...): upper chest, below the armpits
  kLeftShoulder,   // the left upperArm joint, ray straight up
  kRightShoulder,  // the right upperArm joint, ray straight up
  kNeck,           // neck joint + 0.35 (head joint - neck joint)
  kHead,           // head centre
};

struct TrunkVertexSpec {
  const char* name;
  HumanBone anchor;
  TrunkLevel level;
  float azimuthDegrees;    // around the body's up axis, from forward (0) toward the left (+90)
  float elevationDegrees;  // above the horizontal plane (90 = up)
  int mirror;              // the left/right mirror image (itself on the midline)
};

const TrunkVertexSpec& GetTrunkVertexSpec(int vertex);

// Direction of a spec in the body frame: x = left, y = up, z = forward.
glm::vec3 SpecDirectionBody(const TrunkVertexSpec& spec);

}  // namespace egomap::internal
