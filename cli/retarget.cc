// egomap retarget: one motion from a source character onto a target character, written as a glb
// of the target with the retargeted clip, and optionally a JSON report.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "retarget_flags.h"
#include "egomap/clip_util.h"
#include "egomap/io.h"
#include "egomap/retargeter.h"

namespace egomap::cli {

int RunRetarget(int argc, char** argv) {
  std::vector<std::string> keys = {"source",
                                   "target",
                                   "motion",
                                   "clip",
                                   "out",
                                   "source-measurements",
                                   "target-measurements",
                                   "source-calibration",
                                   "target-calibration",
                                   "source-mapping",
                                   "target-mapping",
                                   "report"};
  std::vector<std::string> flags = {"keep-animations", "animation-only", "fit-trunk-faces"};
  AddRetargetOptionFlags(/*withMode=*/true, &keys, &flags);
  auto args = ParseArgs(argc, argv, keys, flags);
  if (!args.ok()) return Fail("retarget: " + args.message());
  for (const char* required : {"source", "target", "out"})
    if (!args->Has(required)) return Fail(std::string("retarget: missing --") + required);
  auto outFormat = OutputFormatForPath(args->Get("out"));
  if (!outFormat.ok()) return Fail("retarget: " + outFormat.message());
  ExportOptions exportOptions = ExportOptionsFor(args->Get("out"));
  exportOptions.keepAnimations = args->Has("keep-animations");
  exportOptions.animationOnly = args->Has("animation-only");
  // Option values are checked before any file is read.
  RetargetOptions options;
  if (Status st = ReadRetargetOptionFlags(*args, /*withMode=*/true, &options); !st.ok())
    return Fail("retarget: " + st.message());
  const std::string mode = RetargetModeName(options.mode);

  auto sourceAsset = LoadAssetFile(args->Get("source"));
  if (!sourceAsset.ok()) return Fail(sourceAsset.message());
  auto targetAsset = LoadAssetFile(args->Get("target"));
  if (!targetAsset.ok()) return Fail(targetAsset.message());
  auto source =
      LoadCharacterFile(args->Get("source"), *sourceAsset, args->Get("source-measurements"),
                        args->Get("source-calibration"), args->Get("source-mapping"),
                        args->Has("fit-trunk-faces"));
  if (!source.ok()) return Fail(source.message());
  auto target =
      LoadCharacterFile(args->Get("target"), *targetAsset, args->Get("target-measurements"),
                        args->Get("target-calibration"), args->Get("target-mapping"),
                        args->Has("fit-trunk-faces"));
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

  auto retargeter = Retargeter::Create(*source, *target, options);
  if (!retargeter.ok()) return Fail(retargeter.message());
  const auto start = std::chrono::steady_clock::now();
  auto result = (*retargeter)->RetargetClip(clip);
  const auto end = std::chrono::steady_clock::now();
  if (!result.ok()) return Fail("retarget: " + result.message());
  const int frames = clip.frameCount();
  const double msPerFrame =
      std::chrono::duration<double, std::milli>(end - start).count() / std::max(1, frames);

  auto exported = ExportClip(*targetAsset, *target, *result, *outFormat, exportOptions);
  if (!exported.ok()) return Fail("retarget: " + args->Get("out") + ": " + exported.message());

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
  Status st = WriteExported(args->Get("out"), *exported);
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
