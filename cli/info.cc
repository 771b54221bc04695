// egomap info FILE [--mapping M.json]: describes a glTF / VRM / VRMA / BVH file as JSON on stdout
// (format, joints, humanoid mapping, units, standing height, clips, warnings).
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "egomap/character.h"
#include "egomap/humanoid.h"
#include "egomap/io.h"

namespace egomap::cli {

namespace {

// Vertical extent of a set of points (0 when empty or not finite).
float VerticalExtent(const std::vector<glm::vec3>& points) {
  float lo = std::numeric_limits<float>::max(), hi = -std::numeric_limits<float>::max();
  for (const glm::vec3& p : points) {
    if (!IsFinite(p)) continue;
    lo = std::min(lo, p.y);
    hi = std::max(hi, p.y);
  }
  return hi >= lo ? hi - lo : 0.0f;
}

// Height when the file is not a usable humanoid: the skinned vertices' vertical extent in the
// bind pose, else the joints' extent in the rest pose (docs/humanoid-mapping.md).
float EstimateHeight(const Asset& asset, std::string* source) {
  std::vector<glm::vec3> points;
  for (const MeshPrimitive& m : asset.meshes)
    if (m.skin >= 0) points.insert(points.end(), m.positions.begin(), m.positions.end());
  if (!points.empty()) {
    *source = "skin";
    return VerticalExtent(points);
  }
  const Skeleton& s = asset.skeleton;
  std::vector<glm::mat4> global(static_cast<size_t>(s.jointCount()));
  if (s.jointCount() == 0 || !ComputeGlobalMatrices(s, s.restLocal, global).ok()) {
    *source = "none";
    return 0.0f;
  }
  for (const glm::mat4& g : global) points.push_back(PositionOf(g));
  *source = "joints";
  return VerticalExtent(points);
}

// The --mapping file, parsed into *mapping; *have says whether there was one.
Status ReadInfoMapping(const Args& args, UserMapping* mapping, bool* have) {
  *have = false;
  if (!args.Has("mapping")) return Status::Ok();
  const std::string mappingPath = args.Get("mapping");
  auto text = ReadTextFile(mappingPath);
  if (!text.ok()) return text.status();
  auto parsed = ParseUserMapping(*text);
  if (!parsed.ok()) return Status::Error(mappingPath + ": " + parsed.message());
  *mapping = *parsed;
  *have = true;
  return Status::Ok();
}

// The humanoid map: the bones found (partial), whether it is complete (strict) and by what.
nlohmann::json HumanoidJson(const Asset& asset, const HumanoidMap& partial,
                            const Expected<HumanoidMap>& strict, const UserMapping* user) {
  const Skeleton& skeleton = asset.skeleton;
  nlohmann::json mapped = nlohmann::json::object();
  for (int i = 0; i < kHumanBoneCount; ++i) {
    int j = partial.joint[i];
    if (j >= 0 && j < skeleton.jointCount())
      mapped[HumanBoneName(static_cast<HumanBone>(i))] = skeleton.names[j];
  }
  nlohmann::json humanoid;
  humanoid["ok"] = strict.ok();
  humanoid["mapped"] = mapped;
  humanoid["missing"] = partial.MissingRequired();
  humanoid["source"] = user ? "user" : asset.hasHumanoidHint ? "file" : "names";
  if (!strict.ok()) humanoid["error"] = strict.message();
  return humanoid;
}

// The height, from the character where one can be built, else estimated; a character that
// cannot be built adds a warning.
void AddHeightJson(const Asset& asset, const UserMapping* user, bool humanoid,
                   std::vector<std::string>* warnings, nlohmann::json* out) {
  float height = 0.0f;
  std::string heightSource;
  if (humanoid) {
    CharacterOptions options;
    options.mapping = user;
    auto character = BuildCharacter(asset, options);
    if (character.ok()) {
      height = character->height;
      heightSource = "character";
    } else {
      warnings->push_back("character: " + character.message());
    }
  }
  if (heightSource.empty()) height = EstimateHeight(asset, &heightSource);
  (*out)["height"] = height;
  (*out)["heightSource"] = heightSource;
}

nlohmann::json ClipsJson(const Asset& asset) {
  nlohmann::json clips = nlohmann::json::array();
  for (const AnimationClip& clip : asset.clips) {
    nlohmann::json c;
    c["name"] = clip.name;
    c["frames"] = clip.frameCount();
    c["fps"] = clip.frameRate;
    c["duration"] = clip.duration;
    clips.push_back(c);
  }
  return clips;
}

}  // namespace

int RunInfo(int argc, char** argv) {
  auto args = ParseArgs(argc, argv, {"mapping"});
  if (!args.ok()) return Fail("info: " + args.message());
  if (args->positional.size() != 1) {
    std::fprintf(stderr, "usage: egomap info FILE [--mapping M.json]\n");
    return 1;
  }
  const std::string path = args->positional[0];
  UserMapping mapping;
  bool haveMapping = false;
  if (Status st = ReadInfoMapping(*args, &mapping, &haveMapping); !st.ok()) return Fail(st.message());
  const UserMapping* user = haveMapping ? &mapping : nullptr;
  auto asset = LoadAssetFile(path);
  if (!asset.ok()) return Fail(asset.message());

  const Skeleton& skeleton = asset->skeleton;
  const bool skinned = !asset->skins.empty();
  // Skin joints when skinned (the scene's other nodes are meshes and helpers), else all joints.
  std::vector<int> joints = asset->SkinJoints();
  std::vector<int> candidates = skinned ? joints : std::vector<int>();
  auto partial = MapHumanoidPartial(
      skeleton, asset->hasHumanoidHint ? &asset->humanoidHint : nullptr, user, candidates);
  if (!partial.ok()) return Fail(path + ": " + partial.message());
  auto strict = MapHumanoid(skeleton, asset->hasHumanoidHint ? &asset->humanoidHint : nullptr, user,
                            candidates);

  nlohmann::json out;
  out["file"] = path;
  out["format"] = FormatName(asset->format);
  out["joints"] = joints.size();
  nlohmann::json names = nlohmann::json::array();
  for (int j : joints)
    if (j >= 0 && j < skeleton.jointCount()) names.push_back(skeleton.names[j]);
  out["jointNames"] = names;
  out["humanoid"] = HumanoidJson(*asset, *partial, strict, user);
  out["skinned"] = skinned;
  out["units"] = asset->units;
  out["unitScale"] = asset->unitScale;
  std::vector<std::string> warnings = asset->warnings;
  AddHeightJson(*asset, user, strict.ok(), &warnings, &out);
  out["clips"] = ClipsJson(*asset);
  out["warnings"] = warnings;
  std::string text = out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fputc('\n', stdout);
  return 0;
}

}  // namespace egomap::cli
