// Calibration of the body surface approximation (METHOD.md section 2), three sources.
#pragma once
#include "egomap/asset.h"
#include "egomap/body_surface.h"
#include "egomap/character.h"
#include "egomap/measurements.h"

namespace egomap {

// From the skinned mesh in bind pose. `character` has everything but `surface` filled
// (rest = bind pose). Capsule radius: a robust statistic of the skin vertices' distances to each
// segment axis; trunk/head vertices: where rays from the spine/head axes meet the skin.
Expected<BodySurfaceCalibration> CalibrateFromSkin(const Character& character, const Asset& asset);

// The second step of the skin calibration, which BuildCharacter applies: the rays put the
// trunk/head vertices on the skin and the faces between them cut inside a round belly or head;
// each vertex is moved along its ray until the faces around it lie on the skin on average
// (docs/body-surface.md "Faces on the skin").
Status FitTrunkFacesToSkin(const Character& character, const Asset& asset,
                           BodySurfaceCalibration* calibration);

// The same fit on the analytic body the measurement calibration puts the vertices on (its
// elliptic trunk rings, neck cylinder and head ellipsoid; `measurements` null = estimated from
// the bones, as CalibrateFromBones), so estimated and skinned bodies have their faces on their
// bodies alike.
Status FitTrunkFacesToBody(const Character& character, const BodyMeasurements* measurements,
                           BodySurfaceCalibration* calibration);

// From Table 1 measurements for skeleton-only characters (BVH).
Expected<BodySurfaceCalibration> CalibrateFromMeasurements(const Character& character,
                                                           const BodyMeasurements& measurements);

// From the skeleton alone: measurements estimated from bone lengths and height (documented).
Expected<BodySurfaceCalibration> CalibrateFromBones(const Character& character);

// From a performer's touched surface points (io.h SurfacePoints, the rltonoli format): the
// bones estimate, with the measured limb radii and the trunk/head vertices the points name moved
// onto the skin (docs/body-surface.md "From touched surface points"). `metresPerUnit`: the
// points' units (a BVH asset's unitScale).
Expected<BodySurfaceCalibration> CalibrateFromSurfacePoints(const Character& character,
                                                            const SurfacePoints& points,
                                                            float metresPerUnit);

namespace internal {
// A world point at rest as an offset in `anchor`'s canonical frame (vertexOffsetCanonical).
glm::vec3 OffsetInAnchor(const Character& c, HumanBone anchor, const glm::vec3& pointWorld);
}  // namespace internal

}  // namespace egomap
