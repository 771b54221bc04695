// The calibration stage (METHOD.md section 2, docs/body-surface.md): picks the source of a rig's
// body surface and runs it.
#include <string>

#include "engine/calibration.h"

namespace egomap {
namespace {

bool HasSkinnedVertices(const Asset* skin) {
  if (skin == nullptr) return false;
  for (const MeshPrimitive& p : skin->meshes)
    if (p.skin >= 0 && !p.positions.empty()) return true;
  return false;
}

// A calibration file from before the hands and feet were elements of their own: their shapes are
// estimated from the measurements (or the bones), with a warning.
void EstimateMissingEffectors(const CharacterRig& rig, const BodyMeasurements* measurements,
                              BodySurfaceCalibration* surface) {
  bool missing = false;
  for (const EffectorShape& e : surface->effector) missing = missing || !e.calibrated;
  if (!missing) return;
  Expected<BodySurfaceCalibration> estimate =
      measurements ? CalibrateFromMeasurements(rig, *measurements) : CalibrateFromBones(rig);
  if (!estimate.ok()) return;  // the capsule radius stands for the extent (EffectorShape)
  for (int l = 0; l < kEffectorCount; ++l) {
    if (surface->effector[l].calibrated) continue;
    surface->effector[l] = estimate->effector[l];
    surface->effectorWarnings.push_back(std::string(EffectorName(static_cast<Limb>(l))) +
                                        ": not in the calibration file, shape estimated");
  }
}

// No usable skin: the measurements, else the bones; the faces fitted to that analytic body when
// asked.
Expected<BodySurfaceCalibration> FromMeasurementsOrBones(const CalibrateBodySurface& stage) {
  Expected<BodySurfaceCalibration> cal = Status::Error("no calibration");
  if (stage.measurements) cal = CalibrateFromMeasurements(*stage.rig, *stage.measurements);
  const BodyMeasurements* measured = cal.ok() ? stage.measurements : nullptr;
  if (!cal.ok()) cal = CalibrateFromBones(*stage.rig);
  if (cal.ok() && stage.fitTrunkFaces)
    EGOMAP_RETURN_IF_ERROR(FitTrunkFacesToBody(*stage.rig, measured, &*cal));
  return cal;
}

}  // namespace

Status CalibrateBodySurface::Validate() const {
  std::string problems;
  auto add = [&](const std::string& p) { problems += (problems.empty() ? "" : "; ") + p; };
  if (rig == nullptr) add("no rig");
  if (rig != nullptr && skin != nullptr &&
      skin->skeleton.jointCount() != rig->skeleton.jointCount())
    add("the skin's file has " + std::to_string(skin->skeleton.jointCount()) +
        " joints, the rig " + std::to_string(rig->skeleton.jointCount()));
  if (surfacePoints != nullptr && !(metresPerUnit > 0.0f))
    add("the surface points' metres per unit must be positive");
  if (problems.empty()) return Status::Ok();
  return Status::Error("calibration: " + problems);
}

Expected<BodySurfaceCalibration> CalibrateBodySurface::Run() const {
  EGOMAP_RETURN_IF_ERROR(Validate());
  if (calibration != nullptr) {
    BodySurfaceCalibration surface = *calibration;
    surface.source = "file";
    EstimateMissingEffectors(*rig, measurements, &surface);
    return surface;
  }
  if (surfacePoints != nullptr) return CalibrateFromSurfacePoints(*rig, *surfacePoints, metresPerUnit);
  if (HasSkinnedVertices(skin)) {
    Expected<BodySurfaceCalibration> cal = CalibrateFromSkin(*rig, *skin);
    if (cal.ok() && fitTrunkFaces) EGOMAP_RETURN_IF_ERROR(FitTrunkFacesToSkin(*rig, *skin, &*cal));
    if (cal.ok()) return cal;
  }
  return FromMeasurementsOrBones(*this);
}

}  // namespace egomap
