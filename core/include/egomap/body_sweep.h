// The body sweep (docs/evaluation.md "Body sweep"): bodies sampled deterministically over the
// appendix Table 1 space in named classes, and the contacts of a motion measured on each body's
// skin after retargeting, egocentric and baseline.
#pragma once
#include <string>
#include <vector>

#include "egomap/asset.h"
#include "egomap/character.h"
#include "egomap/measurements.h"
#include "egomap/retarget_options.h"
#include "egomap/skin_contacts.h"

namespace egomap {

struct SweepBody {
  std::string name;       // "<class>_<index>"
  std::string bodyClass;  // "typical", "toddler", ...
  BodyMeasurements measurements;
};

// The class names, in sweep order.
std::vector<std::string> SweepClassNames();
// `perClass` bodies of every class (13 classes: 16 per class gives 208 bodies). Each class is a
// box of the Table 1 space (docs/evaluation.md lists them) sampled by a Halton sequence, so the
// first n bodies of a class are the same whatever perClass is.
std::vector<SweepBody> SweepBodies(int perClass);

// One source motion with its source contacts found once (they do not depend on the target).
struct SweepClip {
  std::string name;
  const Character* source = nullptr;
  const AnimationClip* clip = nullptr;
  int stride = 1;  // contacts are measured on every stride-th frame (all frames are retargeted)
  std::vector<SkinContactFrame> sourceContacts;  // per frame; empty frames when not measured
  bool sourceIsSkin = false;
};
Expected<SweepClip> PrepareSweepClip(const std::string& name, const Character& source,
                                     const Asset* sourceAsset, const AnimationClip& clip,
                                     int stride, const SkinContactOptions& options = {});

struct SweepModeScore {
  SkinContactSummary skin;
  // The crude-surface metric beside it (metrics.h): joint-frames in contact, how many have a
  // contact error <= keptGapShare, and their mean error (share of height).
  int crudeContacts = 0;
  int crudeKept = 0;
  float crudeMeanError = 0.0f;
};
struct SweepScore {
  SweepModeScore egocentric, baseline;
};

// Retargets the clip onto `target` in both modes and measures it on `targetSurface` (posed here).
// `retargetOptions` are the egocentric run's; the baseline run takes only its mode.
Expected<SweepScore> ScoreSweepTarget(const SweepClip& clip, const Character& target,
                                      ContactSurface* targetSurface,
                                      const SkinContactOptions& options = {},
                                      const RetargetOptions& retargetOptions = {});

// Kept contacts summed over runs (a class, a body, the whole sweep).
struct SweepTally {
  long measured = 0;
  long kept = 0;
  long crudeContacts = 0;
  long crudeKept = 0;
  void Add(const SweepModeScore& s) {
    measured += s.skin.measured;
    kept += s.skin.kept;
    crudeContacts += s.crudeContacts;
    crudeKept += s.crudeKept;
  }
  void Add(const SweepTally& t) {
    measured += t.measured;
    kept += t.kept;
    crudeContacts += t.crudeContacts;
    crudeKept += t.crudeKept;
  }
  // -1 when nothing was measured.
  double KeptFraction() const { return measured > 0 ? static_cast<double>(kept) / measured : -1.0; }
  double CrudeKeptFraction() const {
    return crudeContacts > 0 ? static_cast<double>(crudeKept) / crudeContacts : -1.0;
  }
};

}  // namespace egomap
