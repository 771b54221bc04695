// Calibration of the body surface approximation (METHOD.md section 2), three sources.
#pragma once
#include "egomap/asset.h"
#include "egomap/body_surface.h"
#include "egomap/character.h"
#include "egomap/measurements.h"

namespace egomap {

// The calibration stage (METHOD.md section 2): the body surface of a rig, from the first source
// it has: a calibration file, a performer's touched surface points, the skinned mesh in bind
// pose, Table 1 measurements, or the bone lengths alone. BuildCharacter runs it.
struct CalibrateBodySurface {
  const CharacterRig* rig = nullptr;
  // The file the rig came from: its skinned meshes, bind pose = the rig's rest (null: no skin).
  const Asset* skin = nullptr;
  const BodySurfaceCalibration* calibration = nullptr;  // given whole: wins over everything
  const SurfacePoints* surfacePoints = nullptr;
  float metresPerUnit = 1.0f;  // the surface points' units (a BVH asset's unitScale)
  const BodyMeasurements* measurements = nullptr;
  bool fitTrunkFaces = false;  // CharacterOptions::fitTrunkFaces

  // A rig, a skin of the rig's joint count, positive units; lists every failure.
  Status Validate() const;
  Expected<BodySurfaceCalibration> Run() const;
};

// From the skinned mesh in bind pose (rest = bind pose). Capsule radius: a robust statistic of the skin vertices' distances to each
// segment axis; trunk/head vertices: where rays from the spine/head axes meet the skin.
Expected<BodySurfaceCalibration> CalibrateFromSkin(const CharacterRig& character, const Asset& asset);

// The second step of the skin calibration, which BuildCharacter applies: the rays put the
// trunk/head vertices on the skin and the faces between them cut inside a round belly or head;
// each vertex is moved along its ray until the faces around it lie on the skin on average
// (docs/body-surface.md "Faces on the skin").
Status FitTrunkFacesToSkin(const CharacterRig& character, const Asset& asset,
                           BodySurfaceCalibration* calibration);

// The same fit on the analytic body the measurement calibration puts the vertices on (its
// elliptic trunk rings, neck cylinder and head ellipsoid; `measurements` null = estimated from
// the bones, as CalibrateFromBones), so estimated and skinned bodies have their faces on their
// bodies alike.
Status FitTrunkFacesToBody(const CharacterRig& character, const BodyMeasurements* measurements,
                           BodySurfaceCalibration* calibration);

// From Table 1 measurements for skeleton-only characters (BVH).
Expected<BodySurfaceCalibration> CalibrateFromMeasurements(const CharacterRig& character,
                                                           const BodyMeasurements& measurements);

// From the skeleton alone: measurements estimated from bone lengths and height (documented).
Expected<BodySurfaceCalibration> CalibrateFromBones(const CharacterRig& character);

// From a performer's touched surface points (io.h SurfacePoints, the rltonoli format): the
// bones estimate, with the measured limb radii and the trunk/head vertices the points name moved
// onto the skin (docs/body-surface.md "From touched surface points"). `metresPerUnit`: the
// points' units (a BVH asset's unitScale).
Expected<BodySurfaceCalibration> CalibrateFromSurfacePoints(const CharacterRig& character,
                                                            const SurfacePoints& points,
                                                            float metresPerUnit);

namespace internal {
// A world point at rest as an offset in `anchor`'s canonical frame (vertexOffsetCanonical).
glm::vec3 OffsetInAnchor(const CharacterRig& c, HumanBone anchor, const glm::vec3& pointWorld);
}  // namespace internal

}  // namespace egomap
