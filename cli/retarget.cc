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

namespace {

// The two files and their characters (measurements, calibrations, mappings as given).
struct RetargetInputs {
  Asset sourceAsset, targetAsset;
  Character source, target;
};

Status LoadRetargetInputs(const Args& args, RetargetInputs* in) {
  auto sourceAsset = LoadAssetFile(args.Get("source"));
  if (!sourceAsset.ok()) return sourceAsset.status();
  in->sourceAsset = std::move(*sourceAsset);
  auto targetAsset = LoadAssetFile(args.Get("target"));
  if (!targetAsset.ok()) return targetAsset.status();
  in->targetAsset = std::move(*targetAsset);
  auto source =
      LoadCharacterFile(args.Get("source"), in->sourceAsset, args.Get("source-measurements"),
                        args.Get("source-calibration"), args.Get("source-mapping"),
                        args.Has("fit-trunk-faces"));
  if (!source.ok()) return source.status();
  in->source = std::move(*source);
  auto target =
      LoadCharacterFile(args.Get("target"), in->targetAsset, args.Get("target-measurements"),
                        args.Get("target-calibration"), args.Get("target-mapping"),
                        args.Has("fit-trunk-faces"));
  if (!target.ok()) return target.status();
  in->target = std::move(*target);
  return Status::Ok();
}

// The motion: the source's own clip, or a clip of another file on the same joint names.
Expected<AnimationClip> SourceMotion(const Args& args, const RetargetInputs& in) {
  if (args.Has("motion")) {
    auto motionAsset = LoadAssetFile(args.Get("motion"));
    if (!motionAsset.ok()) return motionAsset.status();
    auto found = FindClip(motionAsset->clips, args.Get("clip"));
    if (!found.ok()) return Status::Error(args.Get("motion") + ": " + found.message());
    auto remapped = RemapClipByName(motionAsset->skeleton, **found, in.source.skeleton);
    if (!remapped.ok()) return Status::Error(args.Get("motion") + ": " + remapped.message());
    return std::move(*remapped);
  }
  auto found = FindClip(in.sourceAsset.clips, args.Get("clip"));
  if (!found.ok()) return Status::Error(args.Get("source") + ": " + found.message());
  return AnimationClip(**found);
}

// The --report JSON: the run's numbers and the world positions of the tracked joints per frame.
std::string ReportJson(const RetargetInputs& in, const AnimationClip& clip,
                       const AnimationClip& result, const std::string& mode, double msPerFrame) {
  const Character& target = in.target;
  const int frames = clip.frameCount();
  nlohmann::json report;
  report["frames"] = frames;
  report["fps"] = clip.frameRate;
  report["mode"] = mode;
  report["msPerFrame"] = msPerFrame;
  report["source"] = in.source.name;
  report["target"] = target.name;
  report["targetHeight"] = target.height;
  const HumanBone tracked[9] = {
      HumanBone::kLeftLowerArm,  HumanBone::kLeftHand,     HumanBone::kRightLowerArm,
      HumanBone::kRightHand,     HumanBone::kLeftLowerLeg, HumanBone::kLeftFoot,
      HumanBone::kRightLowerLeg, HumanBone::kRightFoot,    HumanBone::kHead};
  nlohmann::json joints = nlohmann::json::object();
  const Skeleton& skel = target.skeleton;
  std::vector<Transform> local(skel.jointCount());
  std::vector<glm::mat4> global(skel.jointCount());
  std::vector<nlohmann::json> tracks(9, nlohmann::json::array());
  for (int f = 0; f < frames; ++f) {
    if (!SampleClip(skel, result, static_cast<float>(f) / clip.frameRate, local).ok()) break;
    if (!ComputeGlobalMatrices(skel, local, global).ok()) break;
    for (int k = 0; k < 9; ++k) {
      glm::vec3 p = PositionOf(global[target.resolvedJoint[Index(tracked[k])]]);
      tracks[k].push_back({p.x, p.y, p.z});
    }
  }
  for (int k = 0; k < 9; ++k) joints[HumanBoneName(tracked[k])] = tracks[k];
  report["positionsWorld"] = joints;
  return report.dump(1);
}

}  // namespace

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

  RetargetInputs in;
  if (Status st = LoadRetargetInputs(*args, &in); !st.ok()) return Fail(st.message());
  auto clip = SourceMotion(*args, in);
  if (!clip.ok()) return Fail(clip.message());

  auto retargeter = Retargeter::Create(in.source, in.target, options);
  if (!retargeter.ok()) return Fail(retargeter.message());
  const auto start = std::chrono::steady_clock::now();
  auto result = (*retargeter)->RetargetClip(*clip);
  const auto end = std::chrono::steady_clock::now();
  if (!result.ok()) return Fail("retarget: " + result.message());
  const int frames = clip->frameCount();
  const double msPerFrame =
      std::chrono::duration<double, std::milli>(end - start).count() / std::max(1, frames);

  auto exported = ExportClip(in.targetAsset, in.target, *result, *outFormat, exportOptions);
  if (!exported.ok()) return Fail("retarget: " + args->Get("out") + ": " + exported.message());
  const std::string reportText =
      args->Has("report") ? ReportJson(in, *clip, *result, mode, msPerFrame) : std::string();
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
