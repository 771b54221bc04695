// egomap eval: retargets motions onto targets with the egocentric mode, the baseline mode and
// three.js SkeletonUtils.retargetClip (run in Node by tools/threejs_retarget.mjs), measures all
// three with the same FrameEvaluator and ClipMetricsAccumulator, prints a table and writes JSON,
// per-frame CSV and SVG plots (docs/RESULTS.md).
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "retarget_flags.h"
#include "egomap/clip_metrics.h"
#include "egomap/clip_util.h"
#include "egomap/foot_metrics.h"
#include "egomap/io.h"
#include "egomap/metrics.h"
#include "egomap/retargeter.h"
#include "egomap/skin_contacts.h"

namespace egomap::cli {
namespace {

struct EvalArgs {
  std::string source, json, csvDir, svgDir, node = "node", threejsScript;
  std::vector<std::string> motions, targets;
  int maxFrames = 0;  // 0 = every frame
  bool threejs = true;
  RetargetOptions options;  // the method flags; the mode is set per run
};

Expected<EvalArgs> ParseEvalArgs(int argc, char** argv) {
  EvalArgs a;
  std::vector<std::string> optionKeys, optionFlags;
  AddRetargetOptionFlags(/*withMode=*/false, &optionKeys, &optionFlags);
  const auto listed = [](const std::vector<std::string>& list, const std::string& key) {
    return key.rfind("--", 0) == 0 && std::find(list.begin(), list.end(), key.substr(2)) != list.end();
  };
  Args optionArgs;
  for (int i = 0; i < argc; ++i) {
    const std::string key = argv[i];
    if (key == "--no-threejs") {
      a.threejs = false;
      continue;
    }
    if (listed(optionFlags, key)) {
      optionArgs.values[key.substr(2)] = "1";
      continue;
    }
    if (key.rfind("--", 0) != 0) return Status::Error("unexpected argument '" + key + "'");
    if (i + 1 >= argc) return Status::Error(key + " needs a value");
    const std::string value = argv[++i];
    if (listed(optionKeys, key))
      optionArgs.values[key.substr(2)] = value;
    else if (key == "--source")
      a.source = value;
    else if (key == "--motion")
      a.motions.push_back(value);
    else if (key == "--target")
      a.targets.push_back(value);
    else if (key == "--json")
      a.json = value;
    else if (key == "--csv-dir")
      a.csvDir = value;
    else if (key == "--svg-dir")
      a.svgDir = value;
    else if (key == "--node")
      a.node = value;
    else if (key == "--threejs-script")
      a.threejsScript = value;
    else if (key == "--max-frames") {
      char* end = nullptr;
      const long n = std::strtol(value.c_str(), &end, 10);
      if (!end || *end != '\0' || n < 2 || n > 1000000)
        return Status::Error("--max-frames must be an integer >= 2, not '" + value + "'");
      a.maxFrames = static_cast<int>(n);
    } else {
      return Status::Error("unknown option " + key);
    }
  }
  EGOMAP_RETURN_IF_ERROR(ReadRetargetOptionFlags(optionArgs, /*withMode=*/false, &a.options));
  if (a.motions.empty() && !a.source.empty()) {
    // Like retarget: the source's own clip, the source file being its own character.
    a.motions.push_back(a.source);
    a.source.clear();
  }
  if (a.motions.empty()) return Status::Error("missing --motion (or --source with a clip)");
  if (a.targets.empty()) return Status::Error("missing --target");
  return a;
}

bool FileExists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

// tools/threejs_retarget.mjs of the source tree holding this binary (build/<x>/bin/egomap), else
// of the working directory.
std::string FindThreejsScript() {
  const std::string relative = "tools/threejs_retarget.mjs";
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
  if (n > 0) {
    std::string dir(exe, static_cast<size_t>(n));
    for (int up = 0; up < 6; ++up) {
      const size_t slash = dir.rfind('/');
      if (slash == std::string::npos || slash == 0) break;
      dir.resize(slash);
      if (FileExists(dir + "/" + relative)) return dir + "/" + relative;
    }
  }
  return relative;
}

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string Stem(const std::string& path) {
  size_t slash = path.rfind('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  size_t dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

double CpuMilliseconds() { return 1000.0 * static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

// One method's target local transforms for every evaluated frame.
struct MethodResult {
  std::string name;
  std::vector<std::vector<Transform>> frames;
  double cpuMsPerFrame = 0.0;
};

Expected<MethodResult> RunEgomap(const Character& source, const Character& target,
                                 const AnimationClip& clip, RetargetOptions options,
                                 RetargetMode mode, int frames) {
  options.mode = mode;
  auto retargeter = Retargeter::Create(source, target, options);
  if (!retargeter.ok()) return retargeter.status();
  MethodResult out;
  out.name = RetargetModeName(mode);
  std::vector<Transform> sourceLocal(source.skeleton.jointCount());
  std::vector<Transform> targetLocal(target.skeleton.jointCount());
  // Frame by frame (the same as RetargetClip), timing the retargeting alone in CPU time.
  double cpu = 0.0;
  for (int f = 0; f < frames; ++f) {
    EGOMAP_RETURN_IF_ERROR(SampleClip(source.skeleton, clip, f / clip.frameRate, sourceLocal));
    const double start = CpuMilliseconds();
    EGOMAP_RETURN_IF_ERROR((*retargeter)->Retarget(sourceLocal, targetLocal, 1.0f / clip.frameRate));
    cpu += CpuMilliseconds() - start;
    out.frames.push_back(targetLocal);
  }
  out.cpuMsPerFrame = cpu / std::max(1, frames);
  return out;
}

nlohmann::json BoneNames(const Character& c) {
  nlohmann::json names = nlohmann::json::object();
  for (int b = 0; b < kHumanBoneCount; ++b) {
    const int joint = c.humanoid.joint[b];
    if (joint >= 0) names[HumanBoneName(static_cast<HumanBone>(b))] = c.skeleton.names[joint];
  }
  return names;
}

// three.js PropertyBinding.sanitizeNodeName: whitespace to '_', drops [ ] . : /.
std::string SanitizeNodeName(const std::string& name) {
  std::string out;
  for (char c : name) {
    if (c == '[' || c == ']' || c == '.' || c == ':' || c == '/') continue;
    out += (c == ' ' || c == '\t' || c == '\n' || c == '\r') ? '_' : c;
  }
  return out;
}

Expected<MethodResult> RunThreejs(const EvalArgs& args, const std::string& sourcePath,
                                  const std::string& motionPath, const std::string& targetPath,
                                  const Character& source, const Character& target,
                                  const AnimationClip& clip, int frames,
                                  const std::string& workDir) {
  nlohmann::json request;
  request["source"] = sourcePath;
  request["motion"] = motionPath;
  request["target"] = targetPath;
  request["frames"] = frames;
  request["duration"] = (frames - 1) / clip.frameRate;
  request["sourceBones"] = BoneNames(source);
  request["targetBones"] = BoneNames(target);
  const std::string requestPath = workDir + "/threejs_request.json";
  const std::string outPath = workDir + "/threejs_out.json";
  const std::string text = request.dump();
  EGOMAP_RETURN_IF_ERROR(WriteFileAtomic(requestPath, text.data(), text.size()));
  const std::string script = args.threejsScript.empty() ? FindThreejsScript() : args.threejsScript;
  const std::string command = ShellQuote(args.node) + " " + ShellQuote(script) + " " +
                              ShellQuote(requestPath) + " " + ShellQuote(outPath);
  const int status = std::system(command.c_str());
  if (status != 0)
    return Status::Error("three.js: '" + command + "' failed (see its message above); " +
                         "--no-threejs skips this method");
  auto outText = ReadTextFile(outPath);
  if (!outText.ok()) return outText.status();
  std::remove(requestPath.c_str());
  std::remove(outPath.c_str());
  nlohmann::json out = nlohmann::json::parse(*outText, nullptr, false);
  if (out.is_discarded() || !out.is_object() || !out.contains("bones") ||
      !out["bones"].is_object() || !out.contains("frames") || !out["frames"].is_number_integer())
    return Status::Error("three.js: " + outPath + " is not the expected JSON");
  const int threeFrames = out["frames"].get<int>();
  if (threeFrames < frames)
    return Status::Error("three.js: retargetClip produced " + std::to_string(threeFrames) +
                         " frames, expected " + std::to_string(frames));
  MethodResult result;
  result.name = "threejs";
  if (out.contains("cpuMilliseconds") && out["cpuMilliseconds"].is_number())
    result.cpuMsPerFrame = out["cpuMilliseconds"].get<double>() / std::max(1, frames);
  const Skeleton& skel = target.skeleton;
  result.frames.assign(frames, target.restLocal);
  const nlohmann::json& bones = out["bones"];
  for (int j = 0; j < skel.jointCount(); ++j) {
    const std::string key = SanitizeNodeName(skel.names[j]);
    if (!bones.contains(key) || !bones[key].is_object()) continue;
    const nlohmann::json& bone = bones[key];
    for (const char* field : {"rotation", "translation"}) {
      if (!bone.contains(field)) continue;
      const nlohmann::json& values = bone[field];
      const size_t width = std::string(field) == "rotation" ? 4 : 3;
      if (!values.is_array() || values.size() < width * static_cast<size_t>(frames))
        return Status::Error("three.js: bone '" + key + "' " + field + " has too few values");
      for (int f = 0; f < frames; ++f) {
        float v[4] = {0, 0, 0, 1};
        for (size_t k = 0; k < width; ++k) {
          const nlohmann::json& x = values[f * width + k];
          if (!x.is_number()) return Status::Error("three.js: non-number in bone '" + key + "'");
          v[k] = x.get<float>();
        }
        Transform& t = result.frames[f][j];
        if (width == 4) {
          t.rotation = glm::normalize(QuatFromXyzw(v));
        } else {
          t.translation = glm::vec3(v[0], v[1], v[2]);
        }
      }
    }
  }
  return result;
}

struct FrameRow {
  FrameContactMetrics contacts;
  ClipFrameMetrics clip;
};

nlohmann::json SummaryJson(const ClipMetrics& m, double cpuMsPerFrame) {
  nlohmann::json j;
  j["frames"] = m.frameCount;
  j["contactFrames"] = m.contactFrames;
  j["contactSamples"] = m.contactSamples;
  j["meanContactError"] = m.meanContactError;
  j["maxContactError"] = m.maxContactError;
  j["meanTrunkPenetration"] = m.meanTrunkPenetration;
  j["maxTrunkPenetration"] = m.maxTrunkPenetration;
  j["meanCapsulePenetration"] = m.meanCapsulePenetration;
  j["maxCapsulePenetration"] = m.maxCapsulePenetration;
  j["meanOrderViolations"] = m.meanOrderViolations;
  j["noContactFrames"] = m.noContactFrames;
  j["fidelityMeanDegrees"] = m.fidelityMeanDegrees;
  j["fidelityMaxDegrees"] = m.fidelityMaxDegrees;
  j["maxJump"] = m.maxJump;
  j["sourceMaxJump"] = m.sourceMaxJump;
  j["plantedSamples"] = m.plantedSamples;
  j["meanFootHeight"] = m.meanFootHeight;
  j["maxFootHeight"] = m.maxFootHeight;
  j["meanFootSlide"] = m.meanFootSlide;
  j["sourceMeanFootSlide"] = m.sourceMeanFootSlide;
  j["cpuMsPerFrame"] = cpuMsPerFrame;
  return j;
}

std::string Num(float v) {
  if (v < 0.0f) return "";  // not applicable to this frame
  char b[32];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

std::string Csv(const std::vector<std::string>& methods,
                const std::vector<std::vector<FrameRow>>& rows, float frameRate) {
  std::string s = "frame,time";
  for (const std::string& m : methods)
    for (const char* c :
         {"contact_error_mean", "contact_error_max", "contacts", "trunk_penetration_m",
          "capsule_penetration_m", "order_violations", "fidelity_mean_deg", "fidelity_max_deg",
          "jump", "foot_height_left", "foot_height_right", "foot_slide_left", "foot_slide_right"})
      s += "," + m + "_" + c;
  s += "\n";
  const size_t frames = rows.empty() ? 0 : rows[0].size();
  for (size_t f = 0; f < frames; ++f) {
    s += std::to_string(f) + "," + Num(f / frameRate);
    for (size_t m = 0; m < methods.size(); ++m) {
      const FrameRow& r = rows[m][f];
      s += "," + Num(r.clip.meanContactError) + "," +
           (r.contacts.contactCount ? Num(r.clip.maxContactError) : std::string()) + "," +
           std::to_string(r.contacts.contactCount) + "," + Num(r.contacts.trunkPenetration) + "," +
           Num(r.contacts.capsulePenetration) + "," + std::to_string(r.contacts.orderViolations) +
           "," + Num(r.clip.fidelityMeanDegrees) + "," + Num(r.clip.fidelityMaxDegrees) + "," +
           Num(r.clip.jump) + "," + Num(r.clip.footHeight[0]) + "," + Num(r.clip.footHeight[1]) +
           "," + Num(r.clip.footSlide[0]) + "," + Num(r.clip.footSlide[1]);
    }
    s += "\n";
  }
  return s;
}

// The contact error plot's layout in pixels and its axes.
struct SvgPlot {
  double width = 720, height = 300, left = 60, right = 150, top = 30, bottom = 45;
  double plotW = width - left - right, plotH = height - top - bottom;
  double step = 1.0, axisMax = 1.0, duration = 1.0;
  size_t frames = 0;
  double X(double t) const { return left + plotW * t / duration; }
  double Y(double v) const { return top + plotH * (1.0 - v / axisMax); }
};

SvgPlot PlotAxes(const std::vector<std::vector<FrameRow>>& rows, float frameRate) {
  SvgPlot plot;
  plot.frames = rows.empty() ? 0 : rows[0].size();
  double yMax = 0.0;
  for (const auto& method : rows)
    for (const FrameRow& r : method)
      if (r.contacts.contactCount) yMax = std::max(yMax, 100.0 * r.clip.maxContactError);
  // A round axis maximum: 1, 2 or 5 times a power of ten.
  if (yMax > 0) {
    const double raw = yMax / 4.0, p = std::pow(10.0, std::floor(std::log10(raw)));
    plot.step = raw <= p ? p : raw <= 2 * p ? 2 * p : raw <= 5 * p ? 5 * p : 10 * p;
  }
  plot.axisMax = std::max(plot.step, std::ceil(yMax / plot.step) * plot.step);
  plot.duration = plot.frames > 1 ? (plot.frames - 1) / frameRate : 1.0;
  return plot;
}

// The SVG header, the title, the grid with its labels and the plot frame.
void AppendSvgAxes(const SvgPlot& plot, const std::string& title, std::string* s) {
  const double left = plot.left, top = plot.top, plotW = plot.plotW, plotH = plot.plotH;
  char b[512];
  std::snprintf(b, sizeof(b),
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
                "viewBox=\"0 0 %.0f %.0f\" font-family=\"sans-serif\" font-size=\"12\">\n"
                "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
                plot.width, plot.height, plot.width, plot.height);
  *s += b;
  std::string escaped;
  for (char c : title) escaped += c == '<' ? "&lt;" : c == '&' ? "&amp;" : std::string(1, c);
  std::snprintf(b, sizeof(b), "<text x=\"%.0f\" y=\"18\" font-size=\"14\">%s</text>\n", left,
                escaped.c_str());
  *s += b;
  for (double v = 0; v <= plot.axisMax + 1e-9; v += plot.step) {
    std::snprintf(b, sizeof(b),
                  "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>"
                  "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%g</text>\n",
                  left, plot.Y(v), left + plotW, plot.Y(v), left - 6, plot.Y(v) + 4, v);
    *s += b;
  }
  const double duration = plot.duration;
  const double tStep = duration > 20 ? 5 : duration > 8 ? 2 : duration > 3 ? 1 : 0.5;
  for (double t = 0; t <= duration + 1e-9; t += tStep) {
    std::snprintf(b, sizeof(b), "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%g</text>\n",
                  plot.X(t), top + plotH + 16, t);
    *s += b;
  }
  std::snprintf(b, sizeof(b),
                "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" "
                "stroke=\"#333\"/>\n<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">time (s)"
                "</text>\n<text x=\"14\" y=\"%.1f\" transform=\"rotate(-90 14 %.1f)\" "
                "text-anchor=\"middle\">contact error (%% of height)</text>\n",
                left, top, plotW, plotH, left + plotW / 2, plot.height - 8, top + plotH / 2,
                top + plotH / 2);
  *s += b;
}

// One polyline per method, broken where the source has no contact, and its legend entry.
void AppendSvgSeries(const SvgPlot& plot, const std::vector<std::string>& methods,
                     const std::vector<std::vector<FrameRow>>& rows, float frameRate,
                     std::string* s) {
  const char* colors[] = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a"};
  const double left = plot.left, top = plot.top, plotW = plot.plotW;
  char b[512];
  for (size_t m = 0; m < methods.size(); ++m) {
    const char* color = colors[m % 4];
    std::string points;
    auto flush = [&]() {
      if (!points.empty())
        *s += std::string("<polyline fill=\"none\" stroke-width=\"1.5\" stroke=\"") + color +
              "\" points=\"" + points + "\"/>\n";
      points.clear();
    };
    for (size_t f = 0; f < plot.frames; ++f) {
      const FrameRow& r = rows[m][f];
      if (!r.contacts.contactCount) {
        flush();
        continue;
      }
      std::snprintf(b, sizeof(b), "%.1f,%.1f ", plot.X(f / frameRate),
                    plot.Y(100.0 * r.clip.maxContactError));
      points += b;
    }
    flush();
    std::snprintf(b, sizeof(b),
                  "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" "
                  "stroke-width=\"3\"/><text x=\"%.1f\" y=\"%.1f\">%s</text>\n",
                  left + plotW + 12, top + 12 + 18.0 * m, left + plotW + 32, top + 12 + 18.0 * m,
                  color, left + plotW + 38, top + 16 + 18.0 * m, methods[m].c_str());
    *s += b;
  }
}

// Contact error (max over joints in contact, % of target height) over time, one polyline per
// method, broken where the source has no contact. Hand-written SVG.
std::string Svg(const std::string& title, const std::vector<std::string>& methods,
                const std::vector<std::vector<FrameRow>>& rows, float frameRate) {
  const SvgPlot plot = PlotAxes(rows, frameRate);
  std::string s;
  AppendSvgAxes(plot, title, &s);
  AppendSvgSeries(plot, methods, rows, frameRate, &s);
  s += "</svg>\n";
  return s;
}

struct LoadedCharacter {
  std::string path;
  Asset asset;
  Character character;
};

Expected<LoadedCharacter> LoadOne(const std::string& path) {
  LoadedCharacter out;
  out.path = path;
  auto asset = LoadAssetFile(path);
  if (!asset.ok()) return asset.status();
  out.asset = std::move(*asset);
  auto character = LoadCharacterFile(path, out.asset, "", "", "");
  if (!character.ok()) return Status::Error(path + ": " + character.message());
  out.character = std::move(*character);
  return out;
}

nlohmann::json SkinJson(const SkinContactSummary& s, bool sourceIsSkin, bool targetIsSkin) {
  nlohmann::json j;
  j["sourceSurface"] = sourceIsSkin ? "skin" : "crude";
  j["targetSurface"] = targetIsSkin ? "skin" : "crude";
  j["contactFrames"] = s.contactFrames;
  j["contacts"] = s.contacts;
  j["measured"] = s.measured;
  j["kept"] = s.kept;
  j["keptFraction"] = s.keptFraction < 0 ? nlohmann::json(nullptr) : nlohmann::json(s.keptFraction);
  j["meanGap"] = s.meanGapShare;
  j["maxGap"] = s.maxGapShare;
  j["meanExtraDepth_m"] = s.meanExtraDepth;
  j["maxExtraDepth_m"] = s.maxExtraDepth;
  j["meanAbsGapChange"] = s.meanAbsGapChange;
  j["pairs"] = SkinPairsJson(s);
  return j;
}

// The feet and legs (foot_metrics.h), one line under the method's row.
void PrintFeetRow(const FootMetrics& f) {
  std::printf("    feet (%s): planted %d, height %.3f %% H (max %.3f), below floor max %.2f cm, "
              "slide %.4f H/s (source %.4f), leg drift %.2f deg (max %.1f) on %d leg-free frames\n",
              f.onSkin ? "skin" : "heel/toe points", f.plantedSamples, 100.0f * f.meanPlantedHeight,
              100.0f * f.maxPlantedHeight, 100.0f * f.maxDepthBelowFloor, f.slidePerSecond,
              f.sourceSlidePerSecond, f.legDriftMeanDegrees, f.legDriftMaxDegrees, f.legFreeFrames);
}

nlohmann::json FeetJson(const FootMetrics& f) {
  nlohmann::json j;
  j["onSkin"] = f.onSkin;
  j["plantedSamples"] = f.plantedSamples;
  j["meanPlantedHeight"] = f.meanPlantedHeight;
  j["maxPlantedHeight"] = f.maxPlantedHeight;
  j["maxDepthBelowFloor_m"] = f.maxDepthBelowFloor;
  j["slidePerSecond"] = f.slidePerSecond;
  j["sourceSlidePerSecond"] = f.sourceSlidePerSecond;
  j["legFreeFrames"] = f.legFreeFrames;
  j["legDriftMeanDegrees"] = f.legDriftMeanDegrees;
  j["legDriftMaxDegrees"] = f.legDriftMaxDegrees;
  return j;
}

void PrintRow(const std::string& method, const ClipMetrics& m, double ms) {
  std::printf("  %-11s %8.4f %8.4f %8.4f %8.4f %6.2f %7.2f %7.2f %8.4f %8.4f %8.4f %8.3f\n",
              method.c_str(), m.meanContactError, m.maxContactError, m.maxTrunkPenetration,
              m.maxCapsulePenetration, m.meanOrderViolations, m.fidelityMeanDegrees,
              m.fidelityMaxDegrees, m.maxJump, m.meanFootHeight, m.meanFootSlide, ms);
}

// The motion of one run: its clip on the source skeleton, sampled every stride-th frame for
// long clips (a lower frame rate over the same duration). The source is the motion's own
// character when there is no --source (BVH mocap, our motion glbs): loaded into `ownSource`.
struct EvalMotion {
  const LoadedCharacter* source = nullptr;
  AnimationClip clip;
  int fullFrames = 0, stride = 1, frames = 0;
};

Expected<EvalMotion> LoadEvalMotion(const EvalArgs& args, const std::string& motionPath,
                                    const LoadedCharacter& sharedSource,
                                    LoadedCharacter* ownSource) {
  EvalMotion motion;
  motion.source = &sharedSource;
  if (args.source.empty()) {
    auto s = LoadOne(motionPath);
    if (!s.ok()) return s.status();
    *ownSource = std::move(*s);
    motion.source = ownSource;
    auto found = FindClip(ownSource->asset.clips, "");
    if (!found.ok()) return Status::Error(motionPath + ": " + found.message());
    motion.clip = **found;
  } else {
    auto motionAsset = LoadAssetFile(motionPath);
    if (!motionAsset.ok()) return motionAsset.status();
    auto found = FindClip(motionAsset->clips, "");
    if (!found.ok()) return Status::Error(motionPath + ": " + found.message());
    auto remapped =
        RemapClipByName(motionAsset->skeleton, **found, sharedSource.character.skeleton);
    if (!remapped.ok()) return Status::Error(motionPath + ": " + remapped.message());
    motion.clip = std::move(*remapped);
  }
  motion.fullFrames = motion.clip.frameCount();
  if (args.maxFrames > 0 && motion.fullFrames > args.maxFrames)
    motion.stride = (motion.fullFrames + args.maxFrames - 1) / args.maxFrames;
  motion.clip.frameRate /= static_cast<float>(motion.stride);
  motion.frames = motion.clip.frameCount();
  return motion;
}

// egomap in both modes, then three.js when asked: methods[1] is the baseline.
Expected<std::vector<MethodResult>> RunMethods(const EvalArgs& args, const EvalMotion& motion,
                                               const std::string& motionPath,
                                               const LoadedCharacter& target,
                                               const std::string& workDir) {
  const Character& src = motion.source->character;
  const Character& tgt = target.character;
  std::vector<MethodResult> methods;
  for (RetargetMode mode : {RetargetMode::kEgocentric, RetargetMode::kBaseline}) {
    auto r = RunEgomap(src, tgt, motion.clip, args.options, mode, motion.frames);
    if (!r.ok()) return r.status();
    methods.push_back(std::move(*r));
  }
  if (args.threejs) {
    auto r = RunThreejs(args, motion.source->path, motionPath, target.path, src, tgt, motion.clip,
                        motion.frames, workDir);
    if (!r.ok()) return r.status();
    methods.push_back(std::move(*r));
  }
  return methods;
}

// Every frame of one method measured (contacts, clip metrics against the baseline, skin
// contacts, feet); prints its rows and fills its JSON. Errors name the frame.
Status MeasureMethod(const EvalMotion& motion, const std::string& motionPath,
                     const LoadedCharacter& target, const MethodResult& method,
                     const MethodResult& baselineResult, SkinContactEvaluator* skinEvaluator,
                     std::vector<FrameRow>* rows, SkinContactSummary* skinSummary,
                     nlohmann::json* methodJson) {
  const Character& src = motion.source->character;
  const Character& tgt = target.character;
  const AnimationClip& clip = motion.clip;
  std::vector<Transform> sourceLocal(src.skeleton.jointCount());
  SkinContactFrame skinFrame;
  FrameEvaluator evaluator(src, tgt);
  SkinContactAccumulator skinAccumulator;
  ClipMetricsOptions clipOptions;
  clipOptions.frameRate = clip.frameRate;
  ClipMetricsAccumulator accumulator(src, tgt, clipOptions);
  FootMetricsAccumulator feet(src, tgt, &target.asset, clip.frameRate);
  std::vector<glm::mat4> sourceGlobal(src.skeleton.jointCount());
  std::vector<glm::mat4> baselineGlobal(tgt.skeleton.jointCount());
  for (int f = 0; f < motion.frames; ++f) {
    const auto frameError = [&](const Status& st) {
      return Status::Error(motionPath + " frame " + std::to_string(f) + ": " + st.message());
    };
    FrameRow& row = (*rows)[f];
    Status st = SampleClip(src.skeleton, clip, f / clip.frameRate, sourceLocal);
    if (st.ok()) st = evaluator.Measure(sourceLocal, method.frames[f], &row.contacts);
    if (!st.ok()) return frameError(st);
    accumulator.AddFrame(evaluator.sourcePose(), evaluator.targetPose(), method.frames[f],
                         baselineResult.frames[f], row.contacts, &row.clip);
    st = skinEvaluator->Measure(sourceLocal, method.frames[f], &skinFrame);
    if (!st.ok()) return frameError(st);
    skinAccumulator.Add(skinFrame);
    st = ComputeGlobalMatrices(src.skeleton, sourceLocal, sourceGlobal);
    if (st.ok()) st = ComputeGlobalMatrices(tgt.skeleton, baselineResult.frames[f], baselineGlobal);
    if (!st.ok()) return frameError(st);
    feet.AddFrame(sourceGlobal, evaluator.targetGlobal(), baselineGlobal, row.contacts);
  }
  const ClipMetrics summary = accumulator.Summary();
  const FootMetrics feetSummary = feet.Summary();
  PrintRow(method.name, summary, method.cpuMsPerFrame);
  PrintFeetRow(feetSummary);
  nlohmann::json& json = (*methodJson)[method.name];
  json = SummaryJson(summary, method.cpuMsPerFrame);
  json["feet"] = FeetJson(feetSummary);
  *skinSummary = skinAccumulator.Summary();
  json["skin"] =
      SkinJson(*skinSummary, skinEvaluator->source().isSkin(), skinEvaluator->target().isSkin());
  return Status::Ok();
}

// The same contacts on the skins (the target's crude surface when it has none).
void PrintSkinContacts(const SkinContactEvaluator& skinEvaluator,
                       const std::vector<MethodResult>& methods,
                       const std::vector<SkinContactSummary>& skinSummaries) {
  std::printf("  skin contacts (%s source, %s target): kept / measured, max gap %% H, max "
              "depth beyond the source's cm\n",
              skinEvaluator.source().isSkin() ? "skin" : "crude",
              skinEvaluator.target().isSkin() ? "skin" : "crude");
  for (size_t m = 0; m < methods.size(); ++m) {
    const SkinContactSummary& k = skinSummaries[m];
    std::printf("  %-11s %5d / %5d  %6.2f  %6.2f\n", methods[m].name.c_str(), k.kept, k.measured,
                100 * k.maxGapShare, 100 * k.maxExtraDepth);
  }
}

// --csv-dir and --svg-dir files of one run, their paths recorded in `run`.
Status WriteRunFiles(const EvalArgs& args, const std::string& motionPath,
                     const std::string& targetPath, const std::vector<std::string>& names,
                     const std::vector<std::vector<FrameRow>>& rows, float frameRate,
                     nlohmann::json* run) {
  const std::string base = Stem(motionPath) + "__" + Stem(targetPath);
  if (!args.csvDir.empty()) {
    const std::string path = args.csvDir + "/" + base + ".csv";
    const std::string text = Csv(names, rows, frameRate);
    EGOMAP_RETURN_IF_ERROR(WriteFileAtomic(path, text.data(), text.size()));
    (*run)["csv"] = path;
  }
  if (!args.svgDir.empty()) {
    const std::string path = args.svgDir + "/" + base + ".svg";
    const std::string text =
        Svg(Stem(motionPath) + " -> " + Stem(targetPath), names, rows, frameRate);
    EGOMAP_RETURN_IF_ERROR(WriteFileAtomic(path, text.data(), text.size()));
    (*run)["svg"] = path;
  }
  return Status::Ok();
}

// One motion onto one target, every method: the table on stdout and the run's JSON. Errors are
// prefixed "motion -> target: " except the files' (as the CLI reported them).
Status EvaluateRun(const EvalArgs& args, const EvalMotion& motion, const std::string& motionPath,
                   const LoadedCharacter& target, const std::string& workDir,
                   nlohmann::json* runs) {
  const Character& src = motion.source->character;
  const Character& tgt = target.character;
  const std::string pair = motionPath + " -> " + target.path + ": ";
  auto methods = RunMethods(args, motion, motionPath, target, workDir);
  if (!methods.ok()) return Status::Error(pair + methods.message());
  std::vector<std::string> names;
  for (const MethodResult& m : *methods) names.push_back(m.name);
  std::vector<std::vector<FrameRow>> rows(methods->size(), std::vector<FrameRow>(motion.frames));
  nlohmann::json methodJson = nlohmann::json::object();
  std::printf("\n%s -> %s (%d frames%s)\n", Stem(motionPath).c_str(), Stem(target.path).c_str(),
              motion.frames,
              motion.stride > 1 ? (", one in " + std::to_string(motion.stride)).c_str() : "");
  std::printf("  %-11s %8s %8s %8s %8s %6s %7s %7s %8s %8s %8s %8s\n", "method", "contErr",
              "maxErr", "trunkPen", "capsPen", "order", "fidMean", "fidMax", "maxJump", "footH",
              "slide", "cpu ms");
  auto skinEvaluator = SkinContactEvaluator::Create(src, &motion.source->asset, tgt, &target.asset);
  if (!skinEvaluator.ok()) return Status::Error(pair + skinEvaluator.message());
  // Fidelity is measured against the baseline (methods[1]).
  std::vector<SkinContactSummary> skinSummaries(methods->size());
  for (size_t m = 0; m < methods->size(); ++m)
    EGOMAP_RETURN_IF_ERROR(MeasureMethod(motion, motionPath, target, (*methods)[m], (*methods)[1],
                                         &*skinEvaluator, &rows[m], &skinSummaries[m],
                                         &methodJson));
  PrintSkinContacts(*skinEvaluator, *methods, skinSummaries);
  nlohmann::json run;
  run["motion"] = motionPath;
  run["source"] = motion.source->path;
  run["target"] = target.path;
  run["sourceHeight"] = src.height;
  run["targetHeight"] = tgt.height;
  run["frames"] = motion.frames;
  run["sourceFrames"] = motion.fullFrames;
  run["stride"] = motion.stride;
  run["frameRate"] = motion.clip.frameRate;
  run["methods"] = methodJson;
  EGOMAP_RETURN_IF_ERROR(
      WriteRunFiles(args, motionPath, target.path, names, rows, motion.clip.frameRate, &run));
  runs->push_back(run);
  std::fflush(stdout);
  return Status::Ok();
}

}  // namespace

int RunEval(int argc, char** argv) {
  auto args = ParseEvalArgs(argc, argv);
  if (!args.ok()) return Fail("eval: " + args.message());
  std::vector<LoadedCharacter> targets;
  for (const std::string& path : args->targets) {
    auto t = LoadOne(path);
    if (!t.ok()) return Fail("eval: " + t.message());
    targets.push_back(std::move(*t));
  }
  LoadedCharacter sharedSource;
  if (!args->source.empty()) {
    auto s = LoadOne(args->source);
    if (!s.ok()) return Fail("eval: " + s.message());
    sharedSource = std::move(*s);
  }
  std::string workDir = "/tmp/egomap_eval_XXXXXX";
  if (!mkdtemp(&workDir[0])) return Fail("eval: cannot create a temporary directory");

  nlohmann::json runs = nlohmann::json::array();
  std::printf("lengths in heights (H), angles in degrees, cost in CPU ms per frame\n");
  for (const std::string& motionPath : args->motions) {
    LoadedCharacter ownSource;
    auto motion = LoadEvalMotion(*args, motionPath, sharedSource, &ownSource);
    if (!motion.ok()) return Fail("eval: " + motion.message());
    for (const LoadedCharacter& target : targets) {
      Status st = EvaluateRun(*args, *motion, motionPath, target, workDir, &runs);
      if (!st.ok()) return Fail("eval: " + st.message());
    }
  }
  rmdir(workDir.c_str());
  if (!args->json.empty()) {
    nlohmann::json doc;
    doc["units"] = "lengths in target heights unless named _m; angles in degrees";
    doc["contactThreshold"] = ContactMetricsOptions().contactThreshold;
    doc["runs"] = runs;
    const std::string text = doc.dump(1);
    Status st = WriteFileAtomic(args->json, text.data(), text.size());
    if (!st.ok()) return Fail("eval: " + st.message());
  }
  return 0;
}

}  // namespace egomap::cli
