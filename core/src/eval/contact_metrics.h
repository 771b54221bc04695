// The per-frame contact measures behind FrameEvaluator (METHOD.md section 8), on posed surfaces.
#pragma once
#include "egomap/body_surface.h"
#include "egomap/metrics.h"
#include "engine/egocentric_planes.h"

namespace egomap {

// Distance of a point to a surface element's surface: unsigned to a triangle, |p - c| - r to a
// capsule (negative inside).
float DistanceToElement(const glm::vec3& pointWorld, const PosedSurface& surface, int element);

// Measures one frame. `sourcePlanes` may be null (then orderViolations = 0). The effector shapes
// are read with options.effectorExtent, and may be null (then the capsule sphere stands for them).
void MeasureFrameContacts(const HumanoidPose& sourcePose, const PosedSurface& sourceSurface,
                          float sourceHeight, const HumanoidPose& targetPose,
                          const PosedSurface& targetSurface, float targetHeight,
                          const EgocentricPlanes* sourcePlanes,
                          const ContactMetricsOptions& options, FrameContactMetrics* out,
                          const std::array<EffectorShape, kEffectorCount>* sourceEffector = nullptr,
                          const std::array<EffectorShape, kEffectorCount>* targetEffector = nullptr);

}  // namespace egomap
