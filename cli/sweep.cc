// egomap sweep: the body sweep (docs/evaluation.md "Body sweep"). Retargets every given motion
// onto the generated sweep bodies and onto given skinned characters, egocentric and baseline,
// measures the contacts on each target's skin (core/include/egomap/skin_contacts.h) and writes
// JSON: per run, per body, per class, per character and overall.
#include <algorithm>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "egomap/body_sweep.h"
#include "egomap/clip_util.h"
#include "egomap/generator.h"
#include "retarget_flags.h"

namespace egomap::cli {
namespace {

struct SweepArgs {
  std::vector<std::string> motions, characters;
  std::string json;
  int perClass = 16;
  int stride = 1;
  // Every source, body and character built with it (--fit-trunk-faces / --no-fit-trunk-faces).
  bool fitTrunkFaces = CharacterOptions{}.fitTrunkFaces;
  RetargetOptions options;     // the egocentric run's method flags (the baseline's mode only)
};

Expected<int> ParseCount(const std::string& key, const std::string& value, int lo, int hi) {
  char* end = nullptr;
  const long n = std::strtol(value.c_str(), &end, 10);
  if (!end || *end != '\0' || n < lo || n > hi)
    return Status::Error(key + " must be an integer in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "], not '" + value + "'");
  return static_cast<int>(n);
}

Expected<SweepArgs> ParseSweepArgs(int argc, char** argv) {
  SweepArgs a;
  std::vector<std::string> optionKeys, optionFlags;
  AddRetargetOptionFlags(/*withMode=*/false, &optionKeys, &optionFlags);
  const auto among = [](const std::vector<std::string>& list, const std::string& name) {
    return std::find(list.begin(), list.end(), name) != list.end();
  };
  Args optionArgs;
  for (int i = 0; i < argc; ++i) {
    const std::string key = argv[i];
    if (key.rfind("--", 0) != 0) return Status::Error("unexpected argument '" + key + "'");
    const std::string name = key.substr(2);
    if (name == "fit-trunk-faces" || name == "no-fit-trunk-faces") {
      a.fitTrunkFaces = name == "fit-trunk-faces";
      continue;
    }
    if (among(optionFlags, name)) {
      optionArgs.values[name] = "";
      continue;
    }
    if (i + 1 >= argc) return Status::Error(key + " needs a value");
    const std::string value = argv[++i];
    if (key == "--motion") {
      a.motions.push_back(value);
    } else if (key == "--character") {
      a.characters.push_back(value);
    } else if (key == "--json") {
      a.json = value;
    } else if (key == "--per-class") {
      auto n = ParseCount(key, value, 0, 1000);
      if (!n.ok()) return n.status();
      a.perClass = *n;
    } else if (key == "--stride") {
      auto n = ParseCount(key, value, 1, 1000);
      if (!n.ok()) return n.status();
      a.stride = *n;
    } else if (among(optionKeys, name)) {
      optionArgs.values[name] = value;
    } else {
      return Status::Error("unknown option " + key);
    }
  }
  EGOMAP_RETURN_IF_ERROR(ReadRetargetOptionFlags(optionArgs, /*withMode=*/false, &a.options));
  if (a.motions.empty()) return Status::Error("missing --motion");
  if (a.json.empty()) return Status::Error("missing --json");
  return a;
}

std::string Stem(const std::string& path) {
  const size_t slash = path.rfind('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

nlohmann::json Fraction(double f) { return f < 0 ? nlohmann::json(nullptr) : nlohmann::json(f); }

nlohmann::json ModeJson(const SweepModeScore& s) {
  nlohmann::json j;
  j["contacts"] = s.skin.contacts;
  j["measured"] = s.skin.measured;
  j["kept"] = s.skin.kept;
  j["keptFraction"] = Fraction(s.skin.keptFraction);
  j["meanGapShare"] = s.skin.meanGapShare;
  j["maxGapShare"] = s.skin.maxGapShare;
  j["meanExtraDepth"] = s.skin.meanExtraDepth;
  j["maxExtraDepth"] = s.skin.maxExtraDepth;
  j["crudeContacts"] = s.crudeContacts;
  j["crudeKept"] = s.crudeKept;
  j["crudeMeanError"] = s.crudeMeanError;
  j["pairs"] = SkinPairsJson(s.skin);
  return j;
}

nlohmann::json TallyJson(const SweepTally& ego, const SweepTally& base) {
  nlohmann::json j;
  j["measured"] = ego.measured;
  j["egocentricKept"] = ego.kept;
  j["baselineKept"] = base.kept;
  j["egocentric"] = Fraction(ego.KeptFraction());
  j["baseline"] = Fraction(base.KeptFraction());
  j["crudeContacts"] = ego.crudeContacts;
  j["crudeEgocentric"] = Fraction(ego.CrudeKeptFraction());
  j["crudeBaseline"] = Fraction(base.CrudeKeptFraction());
  return j;
}

// The sweep measures each miss's ContactSpot (the surface / mapping split of its JSON pairs).
SkinContactOptions SweepContactOptions() {
  SkinContactOptions o;
  o.contactSpots = true;
  return o;
}

struct Motion {
  std::string path;
  Asset asset;
  Character character;
  AnimationClip clip;
  SweepClip sweep;
};

// Scores every motion onto one target; adds to the tallies; returns the runs' JSON.
Expected<nlohmann::json> ScoreTarget(const std::vector<Motion>& motions, const Character& target,
                                     const Asset& asset, const RetargetOptions& options,
                                     SweepTally* ego, SweepTally* base, bool* skinned) {
  auto surface = ContactSurface::Create(target, &asset);
  if (!surface.ok()) return surface.status();
  *skinned = surface->isSkin();
  nlohmann::json runs = nlohmann::json::array();
  for (const Motion& m : motions) {
    auto score = ScoreSweepTarget(m.sweep, target, &*surface, SweepContactOptions(), options);
    if (!score.ok()) return Status::Error(Stem(m.path) + ": " + score.message());
    ego->Add(score->egocentric);
    base->Add(score->baseline);
    nlohmann::json run;
    run["motion"] = Stem(m.path);
    run["egocentric"] = ModeJson(score->egocentric);
    run["baseline"] = ModeJson(score->baseline);
    runs.push_back(run);
  }
  return runs;
}

// Motions first: their source contacts are found once. Errors without the "sweep: " prefix.
Status LoadSweepMotions(const SweepArgs& args, std::vector<Motion>* motions) {
  motions->resize(args.motions.size());
  for (size_t i = 0; i < motions->size(); ++i) {
    Motion& m = (*motions)[i];
    m.path = args.motions[i];
    auto asset = LoadAssetFile(m.path);
    if (!asset.ok()) return asset.status();
    m.asset = std::move(*asset);
    auto character = LoadCharacterFile(m.path, m.asset, "", "", "", args.fitTrunkFaces);
    if (!character.ok()) return Status::Error(m.path + ": " + character.message());
    m.character = std::move(*character);
    auto clip = FindClip(m.asset.clips, "");
    if (!clip.ok()) return Status::Error(m.path + ": " + clip.message());
    m.clip = **clip;
  }
  for (Motion& m : *motions) {
    auto sweep = PrepareSweepClip(Stem(m.path), m.character, &m.asset, m.clip, args.stride,
                                  SweepContactOptions());
    if (!sweep.ok()) return sweep.status();
    m.sweep = std::move(*sweep);
    int contacts = 0;
    for (const SkinContactFrame& f : m.sweep.sourceContacts) contacts += f.count;
    std::fprintf(stderr, "%s: %d source contacts on the %s\n", m.sweep.name.c_str(), contacts,
                 m.sweep.sourceIsSkin ? "skin" : "crude surface");
  }
  return Status::Ok();
}

// The document's settings: what the sweep ran with and what "kept" means.
nlohmann::json SweepSettingsJson(const SweepArgs& args, const std::vector<Motion>& motions) {
  nlohmann::json doc;
  doc["perClass"] = args.perClass;
  doc["stride"] = args.stride;
  doc["fitTrunkFaces"] = args.fitTrunkFaces;
  doc["effectorExtent"] = args.options.effectorExtent;
  const SkinContactOptions options;
  doc["keptGapShare"] = options.keptGapShare;
  doc["keptExtraDepth"] = options.keptExtraDepth;
  doc["sourceContactDistance"] = options.sourceContactDistance;
  doc["motions"] = nlohmann::json::array();
  for (const Motion& m : motions) doc["motions"].push_back(Stem(m.path));
  return doc;
}

// The sweep bodies, each generated and scored: per body, per class and overall into *doc.
Status ScoreSweepBodies(const SweepArgs& args, const std::vector<Motion>& motions,
                        nlohmann::json* doc, SweepTally* allEgo, SweepTally* allBase,
                        int* belowBaseline) {
  std::map<std::string, std::pair<SweepTally, SweepTally>> classes;
  nlohmann::json bodies = nlohmann::json::array();
  for (const SweepBody& body : SweepBodies(args.perClass)) {
    auto asset = GenerateCharacter(body.measurements, GeneratorOptions{body.name});
    if (!asset.ok()) return Status::Error(body.name + ": " + asset.message());
    CharacterOptions characterOptions{body.name};
    characterOptions.fitTrunkFaces = args.fitTrunkFaces;
    auto character = BuildCharacter(*asset, characterOptions);
    if (!character.ok()) return Status::Error(body.name + ": " + character.message());
    SweepTally ego, base;
    bool skinned = false;
    auto runs = ScoreTarget(motions, *character, *asset, args.options, &ego, &base, &skinned);
    if (!runs.ok()) return Status::Error(body.name + ": " + runs.message());
    classes[body.bodyClass].first.Add(ego);
    classes[body.bodyClass].second.Add(base);
    allEgo->Add(ego);
    allBase->Add(base);
    if (ego.kept < base.kept) ++*belowBaseline;
    nlohmann::json b;
    b["name"] = body.name;
    b["class"] = body.bodyClass;
    b["measurements"] = nlohmann::json::parse(WriteMeasurementsJson(body.measurements));
    b["summary"] = TallyJson(ego, base);
    b["runs"] = *runs;
    bodies.push_back(b);
    std::fprintf(stderr, "%-16s kept egocentric %5.1f %%, baseline %5.1f %% of %ld\n",
                 body.name.c_str(), 100 * ego.KeptFraction(), 100 * base.KeptFraction(),
                 ego.measured);
  }
  (*doc)["bodies"] = bodies;
  nlohmann::json classJson = nlohmann::json::object();
  for (const std::string& name : SweepClassNames())
    if (classes.count(name)) classJson[name] = TallyJson(classes[name].first, classes[name].second);
  (*doc)["classes"] = classJson;
  (*doc)["overall"] = TallyJson(*allEgo, *allBase);
  (*doc)["bodiesBelowBaseline"] = *belowBaseline;
  return Status::Ok();
}

// The given characters, each scored; one that cannot be loaded or run is reported, not fatal.
nlohmann::json ScoreCharacters(const SweepArgs& args, const std::vector<Motion>& motions) {
  nlohmann::json characters = nlohmann::json::array();
  for (const std::string& path : args.characters) {
    nlohmann::json c;
    c["path"] = path;
    c["name"] = Stem(path);
    auto asset = LoadAssetFile(path);
    Expected<Character> character = asset.ok() ? LoadCharacterFile(path, *asset, "", "", "", args.fitTrunkFaces)
                                               : Expected<Character>(asset.status());
    if (!character.ok()) {
      c["loaded"] = false;
      c["error"] = character.message();
      std::fprintf(stderr, "%s: not measured: %s\n", path.c_str(), character.message().c_str());
      characters.push_back(c);
      continue;
    }
    SweepTally ego, base;
    bool skinned = false;
    auto runs = ScoreTarget(motions, *character, *asset, args.options, &ego, &base, &skinned);
    c["loaded"] = runs.ok();
    if (!runs.ok()) {
      c["error"] = runs.message();
      std::fprintf(stderr, "%s: not measured: %s\n", path.c_str(), runs.message().c_str());
    } else {
      c["skin"] = skinned;
      c["height"] = character->height;
      c["summary"] = TallyJson(ego, base);
      c["runs"] = *runs;
      std::fprintf(stderr, "%-16s kept egocentric %5.1f %%, baseline %5.1f %% of %ld\n",
                   Stem(path).c_str(), 100 * ego.KeptFraction(), 100 * base.KeptFraction(),
                   ego.measured);
    }
    characters.push_back(c);
  }
  return characters;
}

}  // namespace

int RunSweep(int argc, char** argv) {
  auto args = ParseSweepArgs(argc, argv);
  if (!args.ok()) return Fail("sweep: " + args.message());
  std::vector<Motion> motions;
  Status loaded = LoadSweepMotions(*args, &motions);
  if (!loaded.ok()) return Fail("sweep: " + loaded.message());
  nlohmann::json doc = SweepSettingsJson(*args, motions);
  SweepTally allEgo, allBase;
  int belowBaseline = 0;
  Status scored = ScoreSweepBodies(*args, motions, &doc, &allEgo, &allBase, &belowBaseline);
  if (!scored.ok()) return Fail("sweep: " + scored.message());
  doc["characters"] = ScoreCharacters(*args, motions);
  const std::string text = doc.dump(1);
  Status st = WriteFileAtomic(args->json, text.data(), text.size());
  if (!st.ok()) return Fail("sweep: " + st.message());
  std::printf("overall kept: egocentric %.1f %%, baseline %.1f %% of %ld contacts; %d bodies "
              "below the baseline\n",
              100 * allEgo.KeptFraction(), 100 * allBase.KeptFraction(), allEgo.measured,
              belowBaseline);
  return 0;
}

}  // namespace egomap::cli
