// egomap retarget: one motion from a source character onto a target character, written as a glb
// of the target with the retargeted clip, and optionally a JSON report.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "egomap/clip_util.h"
#include "egomap/io.h"
#include "egomap/retargeter.h"

namespace egomap::cli {

int RunRetarget(int argc, char** argv) {
  auto args = ParseArgs(
      argc, argv,
      {"source", "target", "motion", "clip", "out", "mode", "source-measurements",
       "target-measurements", "source-calibration", "target-calibration", "source-mapping",
       "target-mapping", "report", "pass-step", "importance-cutoff"},
      {"no-planes", "no-surface-gap", "no-trunk-clearance", "no-contact-anchor", "no-arm-pair",
       "no-foot-planting", "no-legs-follow"});
  if (!args.ok()) return Fail("retarget: " + args.message());
  for (const char* required : {"source", "target", "out"})
    if (!args->Has(required)) return Fail(std::string("retarget: missing --") + required);
  const std::string mode = args->Get("mode", "egocentric");
  if (mode != "egocentric" && mode != "baseline")
    return Fail("retarget: --mode must be egocentric or baseline, not '" + mode + "'");
  // Option values are checked before any file is read.
  float passStep = RetargetOptions().passStep;
  if (args->Has("pass-step")) {
    const std::string text = args->Get("pass-step");
    char* end = nullptr;
    const float step = std::strtof(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !(step > 0.0f && step <= 1.0f))
      return Fail("retarget: --pass-step must be a number in (0, 1], not '" + text + "'");
    passStep = step;
  }
  float importanceCutoff = RetargetOptions().importanceCutoff;
  if (args->Has("importance-cutoff")) {
    const std::string text = args->Get("importance-cutoff");
    char* end = nullptr;
    const float cutoff = std::strtof(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !(cutoff >= 0.0f && cutoff < 0.5f))
      return Fail("retarget: --importance-cutoff must be a number in [0, 0.5), not '" + text + "'");
    importanceCutoff = cutoff;
  }

  auto sourceAsset = LoadAssetFile(args->Get("source"));
  if (!sourceAsset.ok()) return Fail(sourceAsset.message());
  auto targetAsset = LoadAssetFile(args->Get("target"));
  if (!targetAsset.ok()) return Fail(targetAsset.message());
  auto source =
      LoadCharacterFile(args->Get("source"), *sourceAsset, args->Get("source-measurements"),
                        args->Get("source-calibration"), args->Get("source-mapping"));
  if (!source.ok()) return Fail(source.message());
  auto target =
      LoadCharacterFile(args->Get("target"), *targetAsset, args->Get("target-measurements"),
                        args->Get("target-calibration"), args->Get("target-mapping"));
  if (!target.ok()) return Fail(target.message());

  // The motion: the source's own clip, or a clip of another file on the same joint names.
  AnimationClip clip;
  if (args->Has("motion")) {
    auto motionAsset = LoadAssetFile(args->Get("motion"));
    if (!motionAsset.ok()) return Fail(motionAsset.message());
    auto found = FindClip(motionAsset->clips, args->Get("clip"));
    if (!found.ok()) return Fail(args->Get("motion") + ": " + found.message());
    auto remapped = RemapClipByName(motionAsset->skeleton, **found, source->skeleton);
    if (!remapped.ok()) return Fail(args->Get("motion") + ": " + remapped.message());
    clip = std::move(*remapped);
  } else {
    auto found = FindClip(sourceAsset->clips, args->Get("clip"));
    if (!found.ok()) return Fail(args->Get("source") + ": " + found.message());
    clip = **found;
  }

  RetargetOptions options;
  options.mode = mode == "baseline" ? RetargetMode::kBaseline : RetargetMode::kEgocentric;
  options.usePlanes = !args->Has("no-planes");
  options.surfaceGap = !args->Has("no-surface-gap");
  options.trunkClearance = !args->Has("no-trunk-clearance");
  options.contactAnchor = !args->Has("no-contact-anchor");
  options.armPair = !args->Has("no-arm-pair");
  options.footPlanting = !args->Has("no-foot-planting");
  options.legsFollowSource = !args->Has("no-legs-follow");
  options.passStep = passStep;
  options.importanceCutoff = importanceCutoff;
  auto retargeter = Retargeter::Create(*source, *target, options);
  if (!retargeter.ok()) return Fail(retargeter.message());
  const auto start = std::chrono::steady_clock::now();
  auto result = (*retargeter)->RetargetClip(clip);
  const auto end = std::chrono::steady_clock::now();
  if (!result.ok()) return Fail("retarget: " + result.message());
  const int frames = clip.frameCount();
  const double msPerFrame =
      std::chrono::duration<double, std::milli>(end - start).count() / std::max(1, frames);

  Asset outAsset = *targetAsset;
  outAsset.clips.clear();
  auto glb = WriteGlb(outAsset, {*result});
  if (!glb.ok()) return Fail("retarget: " + glb.message());

  std::string reportText;
  if (args->Has("report")) {
    nlohmann::json report;
    report["frames"] = frames;
    report["fps"] = clip.frameRate;
    report["mode"] = mode;
    report["msPerFrame"] = msPerFrame;
    report["source"] = source->name;
    report["target"] = target->name;
    report["targetHeight"] = target->height;
    const HumanBone tracked[9] = {
        HumanBone::kLeftLowerArm,  HumanBone::kLeftHand,     HumanBone::kRightLowerArm,
        HumanBone::kRightHand,     HumanBone::kLeftLowerLeg, HumanBone::kLeftFoot,
        HumanBone::kRightLowerLeg, HumanBone::kRightFoot,    HumanBone::kHead};
    nlohmann::json joints = nlohmann::json::object();
    const Skeleton& skel = target->skeleton;
    std::vector<Transform> local(skel.jointCount());
    std::vector<glm::mat4> global(skel.jointCount());
    std::vector<nlohmann::json> tracks(9, nlohmann::json::array());
    for (int f = 0; f < frames; ++f) {
      if (!SampleClip(skel, *result, static_cast<float>(f) / clip.frameRate, local).ok()) break;
      if (!ComputeGlobalMatrices(skel, local, global).ok()) break;
      for (int k = 0; k < 9; ++k) {
        glm::vec3 p = PositionOf(global[target->resolvedJoint[Index(tracked[k])]]);
        tracks[k].push_back({p.x, p.y, p.z});
      }
    }
    for (int k = 0; k < 9; ++k) joints[HumanBoneName(tracked[k])] = tracks[k];
    report["positionsWorld"] = joints;
    reportText = report.dump(1);
  }
  Status st = WriteFileAtomic(args->Get("out"), glb->data(), glb->size());
  if (!st.ok()) return Fail(st.message());
  if (!reportText.empty()) {
    st = WriteFileAtomic(args->Get("report"), reportText.data(), reportText.size());
    if (!st.ok()) return Fail(st.message());
  }
  std::fprintf(stderr, "egomap: retargeted %d frames (%s) in %.4f ms/frame -> %s\n", frames,
               mode.c_str(), msPerFrame, args->Get("out").c_str());
  return 0;
}

}  // namespace egomap::cli
