// The canonical humanoid (METHOD.md section 1) and the automatic mapping of a file's joints onto
// it. Names give candidates; the joint tree then decides (docs/humanoid-mapping.md).
#include "egomap/humanoid.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace egomap {

namespace {

constexpr const char* kBoneNames[kHumanBoneCount] = {
    "hips",          "spine",         "chest",         "upperChest",    "neck",
    "head",          "leftShoulder",  "leftUpperArm",  "leftLowerArm",  "leftHand",
    "rightShoulder", "rightUpperArm", "rightLowerArm", "rightHand",     "leftUpperLeg",
    "leftLowerLeg",  "leftFoot",      "leftToes",      "rightUpperLeg", "rightLowerLeg",
    "rightFoot",     "rightToes"};

std::string Lower(const std::string& s) {
  std::string out = s;
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// ---------------------------------------------------------------------------------------------
// Name analysis: tokens -> prefix removal -> side -> core word -> class.

enum class Side { kNone, kLeft, kRight };

enum class NameClass {
  kNone,
  kHips,
  kSpine,
  kChest,
  kUpperChest,
  kNeck,
  kHead,
  kShoulder,
  kUpperArm,
  kLowerArm,
  kHand,
  kUpperLeg,
  kLowerLeg,
  kFoot,
  kToes,
  kArmChain,  // Khronos "arm_joint_L_1..3": the order in the tree decides
  kLegChain,  // Khronos "leg_joint_L_1..5"
};

struct JointName {
  Side side = Side::kNone;
  NameClass cls = NameClass::kNone;
  std::string core;       // e.g. "upperarm", "forearm", "leg"
  long number = -1;       // first number in the name (spine01 -> 1), -1 if none
  bool excluded = false;  // end / socket / IK / pole target joints are never chosen
  bool weak = false;      // an ambiguous word (a sided "hip"): tried after the specific ones
  bool middle = false;  // core starts with "middle" (hand tie-break: the palm of the middle finger)
};

bool IsAlpha(char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0; }
bool IsDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }
bool IsUpper(char c) { return std::isupper(static_cast<unsigned char>(c)) != 0; }
bool IsLowerCase(char c) { return std::islower(static_cast<unsigned char>(c)) != 0; }

// Splits at separators, camelCase humps and letter/digit changes, lowercased:
// "CC_Base_L_UpperarmTwist01" -> cc base l upperarm twist 01; "LHipJoint" -> l hip joint.
std::vector<std::string> Tokenize(const std::string& raw) {
  // Character-name prefixes ("mixamorig:", "Alice|") end at the last ':' or '|'.
  size_t cut = raw.find_last_of(":|");
  std::string s = (cut == std::string::npos || cut + 1 >= raw.size()) ? raw : raw.substr(cut + 1);
  std::vector<std::string> tokens;
  std::string current;
  auto flush = [&]() {
    if (!current.empty()) tokens.push_back(current);
    current.clear();
  };
  for (size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (!IsAlpha(c) && !IsDigit(c)) {
      flush();
      continue;
    }
    if (!current.empty()) {
      char p = s[i - 1];
      bool boundary = IsDigit(p) != IsDigit(c) || (IsLowerCase(p) && IsUpper(c)) ||
                      (IsUpper(p) && IsUpper(c) && i + 1 < s.size() && IsLowerCase(s[i + 1]));
      if (boundary) flush();
    }
    current += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  flush();
  return tokens;
}

bool AllDigits(const std::string& t) {
  return !t.empty() && std::all_of(t.begin(), t.end(), [](char c) { return IsDigit(c); });
}

bool OneOf(const std::string& t, std::initializer_list<const char*> words) {
  for (const char* w : words)
    if (t == w) return true;
  return false;
}

struct CoreEntry {
  const char* core;
  NameClass cls;
};

// Core words per class. "leg" is the Mixamo/CMU lower leg, "arm" the Mixamo upper arm; a sided
// "hip" is the descriptive upper leg (l_hip), an unsided one the hips (CC_Base_Hip).
constexpr CoreEntry kCoreTable[] = {
    {"hips", NameClass::kHips},
    {"pelvis", NameClass::kHips},
    {"spine", NameClass::kSpine},
    {"waist", NameClass::kSpine},
    {"abdomen", NameClass::kSpine},
    {"lowerback", NameClass::kSpine},
    {"back", NameClass::kSpine},
    {"torsojoint", NameClass::kSpine},
    {"spinejoint", NameClass::kSpine},
    {"lowerspine", NameClass::kSpine},
    {"upperspine", NameClass::kSpine},
    {"belly", NameClass::kSpine},
    {"chest", NameClass::kChest},
    {"torso", NameClass::kChest},
    {"ribcage", NameClass::kChest},
    {"thorax", NameClass::kChest},
    {"upperchest", NameClass::kUpperChest},
    {"neck", NameClass::kNeck},
    {"necktwist", NameClass::kNeck},
    {"neckjoint", NameClass::kNeck},
    {"head", NameClass::kHead},
    {"skull", NameClass::kHead},
    {"shoulder", NameClass::kShoulder},
    {"clavicle", NameClass::kShoulder},
    {"collar", NameClass::kShoulder},
    {"collarbone", NameClass::kShoulder},
    {"clav", NameClass::kShoulder},
    {"upperarm", NameClass::kUpperArm},
    {"arm", NameClass::kUpperArm},
    {"uparm", NameClass::kUpperArm},
    {"armupper", NameClass::kUpperArm},
    {"humerus", NameClass::kUpperArm},
    {"forearm", NameClass::kLowerArm},
    {"lowerarm", NameClass::kLowerArm},
    {"lowarm", NameClass::kLowerArm},
    {"loarm", NameClass::kLowerArm},
    {"elbow", NameClass::kLowerArm},
    {"armlower", NameClass::kLowerArm},
    {"hand", NameClass::kHand},
    {"wrist", NameClass::kHand},
    {"palm", NameClass::kHand},
    {"fist", NameClass::kHand},
    {"upleg", NameClass::kUpperLeg},
    {"upperleg", NameClass::kUpperLeg},
    {"thigh", NameClass::kUpperLeg},
    {"legupper", NameClass::kUpperLeg},
    {"femur", NameClass::kUpperLeg},
    {"uleg", NameClass::kUpperLeg},
    {"leg", NameClass::kLowerLeg},
    {"lowerleg", NameClass::kLowerLeg},
    {"lowleg", NameClass::kLowerLeg},
    {"loleg", NameClass::kLowerLeg},
    {"calf", NameClass::kLowerLeg},
    {"shin", NameClass::kLowerLeg},
    {"knee", NameClass::kLowerLeg},
    {"leglower", NameClass::kLowerLeg},
    {"tibia", NameClass::kLowerLeg},
    {"foot", NameClass::kFoot},
    {"ankle", NameClass::kFoot},
    {"toes", NameClass::kToes},
    {"toe", NameClass::kToes},
    {"toebase", NameClass::kToes},
    {"ball", NameClass::kToes},
    // Daz Genesis: the first of each bend/twist pair.
    {"abdomenlower", NameClass::kSpine},
    {"abdomenupper", NameClass::kSpine},
    {"chestlower", NameClass::kChest},
    {"chestupper", NameClass::kUpperChest},
    {"necklower", NameClass::kNeck},
    {"neckupper", NameClass::kNeck},
    {"shldr", NameClass::kUpperArm},
    {"shldrbend", NameClass::kUpperArm},
    {"forearmbend", NameClass::kLowerArm},
    {"thighbend", NameClass::kUpperLeg},
    {"armjoint", NameClass::kArmChain},
    {"legjoint", NameClass::kLegChain},
};

JointName AnalyzeName(const std::string& name) {
  JointName out;
  std::vector<std::string> tokens = Tokenize(name);
  // Exporter and rig prefixes (mixamorig, CC_Base_, Bip01, J_Bip_, DEF-, Armature, Skeleton_,
  // Fox's b_), each optionally followed by a number; at least one token always stays.
  size_t first = 0;
  bool strippedPrefix = false;
  while (tokens.size() - first > 1) {
    const std::string& t = tokens[first];
    bool prefix = OneOf(t, {"mixamorig", "bip", "character", "def", "org", "mch", "armature",
                            "skeleton", "b", "bn", "j", "jnt", "valve", "biped", "rig"}) ||
                  (t == "cc" && tokens.size() - first > 2 && tokens[first + 1] == "base") ||
                  (t == "base" && strippedPrefix) || (AllDigits(t) && strippedPrefix);
    if (!prefix) break;
    strippedPrefix = true;
    ++first;
  }
  tokens.erase(tokens.begin(), tokens.begin() + static_cast<long>(first));
  for (const std::string& t : tokens)
    if (OneOf(t, {"end", "socket", "pole", "target", "ik", "nub", "tip", "site", "ctrl", "control",
                  "helper", "dummy", "effector", "goal"}))
      out.excluded = true;
  // Side marker: a whole token (L, Left, l_, _r, .R), else a glued "left"/"right" at the start.
  for (size_t i = 0; i < tokens.size() && out.side == Side::kNone; ++i) {
    if (tokens.size() < 2) break;
    if (OneOf(tokens[i], {"l", "left"})) out.side = Side::kLeft;
    if (OneOf(tokens[i], {"r", "right"})) out.side = Side::kRight;
    if (out.side != Side::kNone) tokens.erase(tokens.begin() + static_cast<long>(i));
  }
  if (out.side == Side::kNone && !tokens.empty()) {
    std::string& t = tokens.front();
    if (t.size() > 4 && t.compare(0, 4, "left") == 0) {
      out.side = Side::kLeft;
      t = t.substr(4);
    } else if (t.size() > 5 && t.compare(0, 5, "right") == 0) {
      out.side = Side::kRight;
      t = t.substr(5);
    }
  }
  // VRoid's "C" (centre) marker carries nothing.
  if (tokens.size() > 1 && OneOf(tokens.front(), {"c", "center", "centre"}))
    tokens.erase(tokens.begin());
  for (const std::string& t : tokens) {
    if (AllDigits(t)) {
      if (out.number < 0) out.number = std::strtol(t.c_str(), nullptr, 10);
    } else {
      out.core += t;
    }
  }
  out.middle = out.core.compare(0, 6, "middle") == 0;
  for (const CoreEntry& e : kCoreTable) {
    if (out.core == e.core) {
      out.cls = e.cls;
      break;
    }
  }
  if (out.core == "hip") {
    out.cls = out.side == Side::kNone ? NameClass::kHips : NameClass::kUpperLeg;
    out.weak = out.side != Side::kNone;
  }
  // A sided pelvis (MakeHuman pelvis.L) is an extra joint above the upper leg.
  if (out.cls == NameClass::kHips && out.side != Side::kNone && out.core != "hip")
    out.cls = NameClass::kNone;
  return out;
}

// ---------------------------------------------------------------------------------------------
// The tree-driven resolver.

struct Limb {
  HumanBone shoulder, upper, lower, end, toes;
  NameClass upperClass, lowerClass, endClass, chainClass;
  Side side;
};

class Resolver {
 public:
  static constexpr size_t kMaxTries = 64;

  Resolver(const Skeleton& skeleton, const std::vector<int>& candidates, const HumanoidMap& pinned)
      : sk_(skeleton), pinned_(pinned) {
    const int n = sk_.jointCount();
    names_.resize(static_cast<size_t>(n));
    depth_.assign(static_cast<size_t>(n), 0);
    children_.resize(static_cast<size_t>(n));
    allowed_.assign(static_cast<size_t>(n), candidates.empty() ? 1 : 0);
    for (int c : candidates)
      if (c >= 0 && c < n) allowed_[c] = 1;
    for (int i = 0; i < n; ++i) {
      names_[i] = AnalyzeName(sk_.names[i]);
      if (names_[i].excluded) allowed_[i] = 0;
      int p = sk_.parents[i];
      if (p >= 0 && p < i) {
        depth_[i] = depth_[p] + 1;
        children_[p].push_back(i);
      }
    }
    // Entry/exit numbers of an iterative depth-first walk (no recursion: depth is the file's).
    enter_.assign(static_cast<size_t>(n), 0);
    exit_.assign(static_cast<size_t>(n), 0);
    int clock = 0;
    std::vector<std::pair<int, size_t>> stack;
    for (int root = 0; root < n; ++root) {
      if (sk_.parents[root] >= 0) continue;
      stack.push_back({root, 0});
      enter_[root] = clock++;
      while (!stack.empty()) {
        auto& [j, next] = stack.back();
        if (next < children_[j].size()) {
          int c = children_[j][next++];
          enter_[c] = clock++;
          stack.push_back({c, 0});
        } else {
          exit_[j] = clock++;
          stack.pop_back();
        }
      }
    }
  }

  HumanoidMap Run() {
    map_ = pinned_;
    const Limb limbs[4] = {
        {HumanBone::kLeftShoulder, HumanBone::kLeftUpperArm, HumanBone::kLeftLowerArm,
         HumanBone::kLeftHand, HumanBone::kCount, NameClass::kUpperArm, NameClass::kLowerArm,
         NameClass::kHand, NameClass::kArmChain, Side::kLeft},
        {HumanBone::kRightShoulder, HumanBone::kRightUpperArm, HumanBone::kRightLowerArm,
         HumanBone::kRightHand, HumanBone::kCount, NameClass::kUpperArm, NameClass::kLowerArm,
         NameClass::kHand, NameClass::kArmChain, Side::kRight},
        {HumanBone::kCount, HumanBone::kLeftUpperLeg, HumanBone::kLeftLowerLeg,
         HumanBone::kLeftFoot, HumanBone::kLeftToes, NameClass::kUpperLeg, NameClass::kLowerLeg,
         NameClass::kFoot, NameClass::kLegChain, Side::kLeft},
        {HumanBone::kCount, HumanBone::kRightUpperLeg, HumanBone::kRightLowerLeg,
         HumanBone::kRightFoot, HumanBone::kRightToes, NameClass::kUpperLeg, NameClass::kLowerLeg,
         NameClass::kFoot, NameClass::kLegChain, Side::kRight}};
    for (const Limb& limb : limbs) ResolveLimb(limb);
    ResolveHeadAndNeck();
    ResolveHips();
    for (int k = 2; k < 4; ++k) ResolveDetachedFoot(limbs[k]);
    ResolveSpineChain();
    for (int k = 0; k < 2; ++k) ResolveShoulder(limbs[k]);
    for (int k = 2; k < 4; ++k) ResolveToes(limbs[k]);
    RejectFrontLegs();
    return map_;
  }

 private:
  bool Pinned(HumanBone b) const { return pinned_[b] >= 0; }
  bool Usable(int j) const { return j >= 0 && j < sk_.jointCount() && allowed_[j]; }
  const JointName& N(int j) const { return names_[j]; }

  // Proper ancestor test in O(1) from the depth-first entry/exit numbers.
  bool IsAncestor(int ancestor, int joint) const {
    if (ancestor < 0 || joint < 0 || ancestor == joint) return false;
    return enter_[ancestor] < enter_[joint] && exit_[joint] <= exit_[ancestor];
  }

  int Lca(int a, int b) const {
    if (a < 0) return b;
    if (b < 0) return a;
    while (depth_[a] > depth_[b]) a = sk_.parents[a];
    while (depth_[b] > depth_[a]) b = sk_.parents[b];
    while (a != b && a >= 0 && b >= 0) {
      a = sk_.parents[a];
      b = sk_.parents[b];
    }
    return a == b ? a : -1;
  }

  // Better of two candidates at the same depth: the palm of the middle finger, then the lower
  // number (toe1 before toe2, first of a twist pair), then file order.
  bool Preferred(int a, int b) const {
    auto hasMiddleChild = [&](int j) {
      for (int c : children_[j])
        if (names_[c].middle) return true;
      return false;
    };
    bool ma = hasMiddleChild(a), mb = hasMiddleChild(b);
    if (ma != mb) return ma;
    long na = N(a).number < 0 ? 1000000 : N(a).number;
    long nb = N(b).number < 0 ? 1000000 : N(b).number;
    if (na != nb) return na < nb;
    return a < b;
  }

  // The shallowest usable proper descendant of `root` of class `cls` on `side`.
  int FirstDescendant(int root, NameClass cls, Side side) const {
    int best = -1;
    for (int j = 0; j < sk_.jointCount(); ++j) {
      if (!Usable(j) || N(j).cls != cls || N(j).side != side || !IsAncestor(root, j)) continue;
      if (best < 0 || depth_[j] < depth_[best] || (depth_[j] == depth_[best] && Preferred(j, best)))
        best = j;
    }
    return best;
  }

  // Usable joints of a class and side, shallowest first.
  std::vector<int> JointsOf(NameClass cls, Side side) const {
    std::vector<int> out;
    for (int j = 0; j < sk_.jointCount(); ++j)
      if (Usable(j) && N(j).cls == cls && N(j).side == side) out.push_back(j);
    std::stable_sort(out.begin(), out.end(), [&](int a, int b) {
      return depth_[a] != depth_[b] ? depth_[a] < depth_[b] : Preferred(a, b);
    });
    return out;
  }

  // Follows same-class descendants from the shallowest joint of `cls`: the Khronos numbered
  // chains, whose numbers do not follow the tree (CesiumMan: arm_joint_L__4_, __3_, __2_).
  std::vector<int> ClassChain(NameClass cls, Side side) const {
    std::vector<int> all = JointsOf(cls, side);
    std::vector<int> chain;
    if (all.empty()) return chain;
    chain.push_back(all.front());
    while (chain.size() < 5) {  // a limb uses at most four
      int next = FirstDescendant(chain.back(), cls, side);
      if (next < 0) break;
      chain.push_back(next);
    }
    return chain;
  }

  void Set(HumanBone b, int joint) {
    if (b == HumanBone::kCount || Pinned(b) || joint < 0) return;
    map_[b] = joint;
  }

  // The limb as the names and the tree give it, ignoring pins: upper, lower, end (and for the
  // Khronos leg chains, toes).
  void FindLimb(const Limb& limb, int* upperOut, int* lowerOut, int* endOut, int* toesOut) const {
    int upper = -1, lower = -1, end = -1, toes = -1;
    // Named chain: the topmost upper joint with a lower joint below it (first of a twist pair:
    // upperarm01 before upperarm02; twist bones have other core words).
    std::vector<int> uppers = JointsOf(limb.upperClass, limb.side);
    // "LeftHip -> LeftUpLeg -> LeftLeg": the specific word wins over the shallower ambiguous one.
    std::stable_partition(uppers.begin(), uppers.end(), [&](int j) { return !N(j).weak; });
    // A bounded number of tries keeps hostile files (thousands of "arm" joints) cheap.
    for (size_t k = 0; k < uppers.size() && k < kMaxTries; ++k) {
      int u = uppers[k];
      int l = FirstDescendant(u, limb.lowerClass, limb.side);
      if (l >= 0) {
        upper = u;
        lower = l;
        break;
      }
    }
    if (upper < 0) {
      std::vector<int> chain = ClassChain(limb.chainClass, limb.side);
      // Fox-style "Leg01 -> Leg02" with no upper-leg name: the first is the upper leg.
      if (chain.size() < 2 && limb.lowerClass == NameClass::kLowerLeg && uppers.empty()) {
        chain.clear();
        for (int j : ClassChain(limb.lowerClass, limb.side))
          if (N(j).core == "leg") chain.push_back(j);
      }
      if (chain.size() >= 2) {
        upper = chain[0];
        lower = chain[1];
        if (chain.size() >= 3 && N(chain[2]).cls == limb.chainClass) {
          end = chain[2];
          if (chain.size() >= 4) toes = chain[3];
        }
      }
    }
    if (upper < 0) {
      // Descriptive joints ("R_Shoulder" -> "r_elbow"): the elbow's parent is the upper arm.
      std::vector<int> lowers = JointsOf(limb.lowerClass, limb.side);
      if (!lowers.empty()) {
        int p = sk_.parents[lowers.front()];
        if (Usable(p) && N(p).side == limb.side) {
          upper = p;
          lower = lowers.front();
        }
      }
    }
    // An upper joint alone still tells which part is missing (the elbow, not the whole arm).
    if (upper < 0 && !uppers.empty()) upper = uppers.front();
    if (end < 0 && lower >= 0) end = FirstDescendant(lower, limb.endClass, limb.side);
    *upperOut = upper;
    *lowerOut = lower;
    *endOut = end;
    *toesOut = toes;
  }

  // Pins first; the rest is completed around them (a pinned elbow finds its hand below it).
  void ResolveLimb(const Limb& limb) {
    int upper, lower, end, toes;
    FindLimb(limb, &upper, &lower, &end, &toes);
    if (Pinned(limb.lower) && !Pinned(limb.upper)) {
      for (int p = sk_.parents[map_[limb.lower]]; p >= 0; p = sk_.parents[p]) {
        if (Usable(p) && N(p).cls == limb.upperClass && N(p).side == limb.side) {
          upper = p;
          break;
        }
      }
    }
    Set(limb.upper, upper);
    if (Pinned(limb.upper) && !Pinned(limb.lower)) {
      // Below the pinned upper joint; the name search's own answer if it lies there too
      // (Khronos chains have no lower-arm word).
      int l = FirstDescendant(map_[limb.upper], limb.lowerClass, limb.side);
      lower = l >= 0 ? l : IsAncestor(map_[limb.upper], lower) ? lower : -1;
    }
    Set(limb.lower, lower);
    if (map_[limb.lower] != lower || lower < 0)
      end = map_[limb.lower] < 0 ? -1 : FirstDescendant(map_[limb.lower], limb.endClass, limb.side);
    Set(limb.end, end);
    if (map_[limb.end] == end) Set(limb.toes, toes);
  }

  void ResolveHeadAndNeck() {
    int head = map_[HumanBone::kHead];
    if (head < 0) {
      // Prefer a head below a neck joint (a mesh node called "Head" is not the head).
      int best = -1;
      bool bestHasNeck = false;
      std::vector<int> heads = JointsOf(NameClass::kHead, Side::kNone);
      if (heads.size() > kMaxTries) heads.resize(kMaxTries);
      for (int j : heads) {
        bool hasNeck = false;
        for (int p = sk_.parents[j]; p >= 0 && !hasNeck; p = sk_.parents[p])
          hasNeck = N(p).cls == NameClass::kNeck && Usable(p);
        if (best < 0 || (hasNeck && !bestHasNeck)) {
          best = j;
          bestHasNeck = hasNeck;
        }
      }
      Set(HumanBone::kHead, best);
      head = map_[HumanBone::kHead];
    }
    if (map_[HumanBone::kNeck] < 0 && head >= 0) {
      int neck = -1;  // the topmost neck joint above the head (Neck before Neck1, neck01..03)
      for (int p = sk_.parents[head]; p >= 0; p = sk_.parents[p])
        if (Usable(p) && N(p).cls == NameClass::kNeck && N(p).side == Side::kNone) neck = p;
      Set(HumanBone::kNeck, neck);
    }
    if (map_[HumanBone::kNeck] >= 0 && map_[HumanBone::kHead] >= 0) return;
    // No names: the unsided trunk chain that continues above the arms' branch point ends at the
    // head (Khronos neck_joint_1 -> neck_joint_2; rigify spine.004 .. spine.006).
    int attach = Lca(map_[HumanBone::kLeftUpperArm], map_[HumanBone::kRightUpperArm]);
    if (map_[HumanBone::kLeftUpperArm] < 0 || map_[HumanBone::kRightUpperArm] < 0) attach = -1;
    std::vector<int> chain;
    for (int cur = attach; cur >= 0;) {
      int next = -1;
      for (int c : children_[cur]) {
        NameClass k = N(c).cls;
        bool trunk = k == NameClass::kSpine || k == NameClass::kChest ||
                     k == NameClass::kUpperChest || k == NameClass::kNeck || k == NameClass::kHead;
        if (Usable(c) && N(c).side == Side::kNone && trunk) {
          next = c;
          break;
        }
      }
      if (next >= 0) chain.push_back(next);
      cur = next;
    }
    if (map_[HumanBone::kHead] < 0 && chain.size() >= 2) Set(HumanBone::kHead, chain.back());
    head = map_[HumanBone::kHead];
    if (map_[HumanBone::kNeck] < 0 && !chain.empty() && chain.front() != head &&
        IsAncestor(chain.front(), head))
      Set(HumanBone::kNeck, chain.front());
    if (map_[HumanBone::kNeck] < 0 && head >= 0) {
      // An unnamed neck: the head's parent, when the arms branch off below it.
      int p = sk_.parents[head];
      bool armsBelow = attach >= 0 && attach != p && IsAncestor(attach, p);
      if (Usable(p) && N(p).side == Side::kNone && armsBelow) Set(HumanBone::kNeck, p);
    }
  }

  void ResolveHips() {
    if (map_[HumanBone::kHips] >= 0) return;
    int top = map_[HumanBone::kNeck] >= 0 ? map_[HumanBone::kNeck] : map_[HumanBone::kHead];
    int left = map_[HumanBone::kLeftUpperLeg], right = map_[HumanBone::kRightUpperLeg];
    int hips = -1;
    if (left >= 0 && right >= 0) {
      // The hips carry both legs and the spine: their lowest common ancestor (CC_Base_Hip above
      // CC_Base_Pelvis; quaternius "Body" above its "Hips" spine bone).
      hips = Lca(left, right);
      if (top >= 0) hips = Lca(hips, top);
      // 3ds Max Biped hangs the thighs on "Bip01 Spine": prefer a hips-named joint just above.
      if (hips >= 0 && N(hips).cls != NameClass::kHips) {
        int p = hips;
        for (int k = 0; k < 2 && p >= 0; ++k) {
          p = sk_.parents[p];
          if (p >= 0 && Usable(p) && N(p).cls == NameClass::kHips) {
            hips = p;
            break;
          }
        }
      }
      if (hips == left || hips == right || hips == top) hips = -1;
    } else if (top >= 0) {
      for (int p = sk_.parents[top]; p >= 0 && hips < 0; p = sk_.parents[p])
        if (Usable(p) && N(p).cls == NameClass::kHips) hips = p;
    }
    if (hips >= 0 && Usable(hips)) Set(HumanBone::kHips, hips);
  }

  // Quaternius rigs drive the feet by IK: Foot.L hangs from the root, not from the lower leg.
  // Accept a foot outside the hips' subtree whose rest position is about one shin below the
  // knee.
  void ResolveDetachedFoot(const Limb& limb) {
    int hips = map_[HumanBone::kHips], upper = map_[limb.upper], lower = map_[limb.lower];
    if (map_[limb.end] >= 0 || hips < 0 || upper < 0 || lower < 0 || !RestGlobals()) return;
    glm::vec3 knee = PositionOf(global_[lower]);
    float thigh = glm::length(knee - PositionOf(global_[upper]));
    glm::vec3 hipsPos = PositionOf(global_[hips]);
    int best = -1;
    float bestDistance = 0.0f;
    for (int j : JointsOf(limb.endClass, limb.side)) {
      if (IsAncestor(hips, j) || j == hips || IsAncestor(j, hips)) continue;
      glm::vec3 p = PositionOf(global_[j]);
      float d = glm::length(p - knee);
      bool belowKnee = glm::length(p - hipsPos) > glm::length(knee - hipsPos);
      if (d < 0.4f * thigh || d > 2.0f * thigh || !belowKnee) continue;
      if (best < 0 || d < bestDistance) {
        best = j;
        bestDistance = d;
      }
    }
    Set(limb.end, best);
  }

  bool PinnedJoint(int j) const {
    for (int i = 0; i < kHumanBoneCount; ++i)
      if (pinned_.joint[i] == j) return true;
    return false;
  }

  void ResolveSpineChain() {
    int hips = map_[HumanBone::kHips], neck = map_[HumanBone::kNeck];
    if (hips < 0 || neck < 0 || !IsAncestor(hips, neck)) return;
    std::vector<int> chain;  // strictly between hips and neck, bottom-up, without pinned joints
    int pathLength = 0;
    for (int p = sk_.parents[neck]; p >= 0 && p != hips; p = sk_.parents[p]) {
      ++pathLength;
      if (Usable(p) && !PinnedJoint(p)) chain.push_back(p);
    }
    std::reverse(chain.begin(), chain.end());
    int pinnedChest = Pinned(HumanBone::kChest) ? map_[HumanBone::kChest] : -1;
    for (int j : chain) {
      if (pinnedChest < 0 || IsAncestor(j, pinnedChest)) {
        Set(HumanBone::kSpine, j);
        break;
      }
    }
    int spine = map_[HumanBone::kSpine];
    std::vector<int> rest;  // chain joints above the spine
    for (int j : chain)
      if (IsAncestor(spine, j)) rest.push_back(j);
    if (!Pinned(HumanBone::kChest) && !rest.empty()) {
      // The chest must carry the arms: limit it to joints at or below their branch point.
      int l = map_[HumanBone::kLeftUpperArm], r = map_[HumanBone::kRightUpperArm];
      int attach = static_cast<int>(rest.size()) - 1;
      for (int k = attach; k >= 0; --k) {
        bool carriesLeft = l < 0 || IsAncestor(rest[k], l);
        bool carriesRight = r < 0 || IsAncestor(rest[k], r);
        if (carriesLeft && carriesRight) {
          attach = k;
          break;
        }
      }
      int chest = -1;
      for (int k = 0; k <= attach && chest < 0; ++k)
        if (N(rest[k]).cls == NameClass::kChest) chest = rest[k];
      if (chest < 0) {
        // Two or more joints above the spine: the chest is the one under the top one.
        int k = rest.size() == 1 ? 0 : std::min(static_cast<int>(rest.size()) - 2, attach);
        chest = rest[k];
      }
      Set(HumanBone::kChest, chest);
    }
    int chest = map_[HumanBone::kChest];
    std::vector<int> above;
    for (int j : rest)
      if (IsAncestor(chest, j)) above.push_back(j);
    if (above.empty() || pathLength < 3) return;
    int upperChest = above.back();  // the one below the neck
    for (int j : above)
      if (N(j).cls == NameClass::kUpperChest) upperChest = j;
    Set(HumanBone::kUpperChest, upperChest);
  }

  bool InTrunk(int j) const {
    if (j < 0) return false;
    for (HumanBone b : {HumanBone::kHips, HumanBone::kSpine, HumanBone::kChest,
                        HumanBone::kUpperChest, HumanBone::kNeck, HumanBone::kHead})
      if (map_[b] == j) return true;
    int hips = map_[HumanBone::kHips], neck = map_[HumanBone::kNeck];
    // Every joint on the path from the hips to the neck belongs to the spine chain.
    return hips >= 0 && neck >= 0 && IsAncestor(hips, j) && IsAncestor(j, neck);
  }

  void ResolveShoulder(const Limb& limb) {
    int upper = map_[limb.upper];
    if (upper < 0 || map_[limb.shoulder] >= 0) return;
    int p = sk_.parents[upper];
    Side other = limb.side == Side::kLeft ? Side::kRight : Side::kLeft;
    if (Usable(p) && !InTrunk(p) && N(p).side != other) Set(limb.shoulder, p);
  }

  void ResolveToes(const Limb& limb) {
    int foot = map_[limb.end];
    if (foot < 0 || map_[limb.toes] >= 0) return;
    Set(limb.toes, FirstDescendant(foot, NameClass::kToes, limb.side));
  }

  bool RestGlobals() {
    if (globalsTried_) return globalsOk_;
    globalsTried_ = true;
    global_.resize(static_cast<size_t>(sk_.jointCount()));
    globalsOk_ = ComputeGlobalMatrices(sk_, sk_.restLocal, global_).ok();
    return globalsOk_;
  }

  // A quadruped's front legs carry arm names (Khronos Fox: b_LeftUpperArm_09). Arms hang from
  // the shoulders, which stand well above the hips: the upper arm joints must be at least 40 % of
  // the hips-to-neck distance above the hips, "above" being world +Y (glTF and our BVH loader
  // are Y-up) when the legs agree with it within 45 degrees, else the legs' own direction.
  void RejectFrontLegs() {
    int hips = map_[HumanBone::kHips], neck = map_[HumanBone::kNeck];
    if (hips < 0 || neck < 0 || !RestGlobals()) return;
    glm::vec3 hipsPos = PositionOf(global_[hips]);
    glm::vec3 feet(0.0f);
    int count = 0;
    for (HumanBone b : {HumanBone::kLeftFoot, HumanBone::kRightFoot, HumanBone::kLeftLowerLeg,
                        HumanBone::kRightLowerLeg}) {
      if (map_[b] >= 0 && count < 2) {
        feet += PositionOf(global_[map_[b]]);
        ++count;
      }
    }
    float torso = glm::length(PositionOf(global_[neck]) - hipsPos);
    if (count == 0 || !(torso > 1e-6f)) return;
    glm::vec3 legsUp = hipsPos - feet / static_cast<float>(count);
    if (!(glm::length(legsUp) > 1e-6f)) return;
    legsUp = glm::normalize(legsUp);
    glm::vec3 torsoDir = (PositionOf(global_[neck]) - hipsPos) / torso;
    // Legs and spine pointing the same way is a degenerate zero-rotation rest: no judgement.
    if (glm::dot(torsoDir, legsUp) < -0.5f) return;
    glm::vec3 up = legsUp.y > std::cos(glm::radians(45.0f)) ? glm::vec3(0, 1, 0) : legsUp;
    bool front = false;
    for (HumanBone b : {HumanBone::kLeftUpperArm, HumanBone::kRightUpperArm}) {
      if (map_[b] < 0 || Pinned(b)) continue;
      float above = glm::dot(PositionOf(global_[map_[b]]) - hipsPos, up);
      if (above < 0.4f * torso) front = true;
    }
    if (!front) return;
    for (HumanBone b :
         {HumanBone::kLeftShoulder, HumanBone::kLeftUpperArm, HumanBone::kLeftLowerArm,
          HumanBone::kLeftHand, HumanBone::kRightShoulder, HumanBone::kRightUpperArm,
          HumanBone::kRightLowerArm, HumanBone::kRightHand})
      if (!Pinned(b)) map_[b] = -1;
  }

  const Skeleton& sk_;
  HumanoidMap pinned_;
  HumanoidMap map_;
  std::vector<JointName> names_;
  std::vector<int> depth_;
  std::vector<int> enter_, exit_;
  std::vector<std::vector<int>> children_;
  std::vector<char> allowed_;
  std::vector<glm::mat4> global_;
  bool globalsTried_ = false;
  bool globalsOk_ = false;
};

bool IsFootBone(HumanBone b) { return b == HumanBone::kLeftFoot || b == HumanBone::kRightFoot; }

}  // namespace

const char* HumanBoneName(HumanBone bone) {
  int i = Index(bone);
  return i >= 0 && i < kHumanBoneCount ? kBoneNames[i] : "none";
}

bool ParseHumanBoneName(const std::string& name, HumanBone* out) {
  const std::string lower = Lower(name);
  for (int i = 0; i < kHumanBoneCount; ++i) {
    if (Lower(kBoneNames[i]) == lower) {
      if (out) *out = static_cast<HumanBone>(i);
      return true;
    }
  }
  return false;
}

bool IsRequired(HumanBone bone) {
  switch (bone) {
    case HumanBone::kUpperChest:
    case HumanBone::kLeftShoulder:
    case HumanBone::kRightShoulder:
    case HumanBone::kLeftToes:
    case HumanBone::kRightToes:
    case HumanBone::kCount:
      return false;
    default:
      return true;
  }
}

HumanBone RequiredParent(HumanBone bone) {
  switch (bone) {
    case HumanBone::kHips:
      return HumanBone::kCount;
    case HumanBone::kSpine:
      return HumanBone::kHips;
    case HumanBone::kChest:
      return HumanBone::kSpine;
    case HumanBone::kUpperChest:
    case HumanBone::kNeck:
    case HumanBone::kLeftShoulder:
    case HumanBone::kLeftUpperArm:
    case HumanBone::kRightShoulder:
    case HumanBone::kRightUpperArm:
      return HumanBone::kChest;
    case HumanBone::kHead:
      return HumanBone::kNeck;
    case HumanBone::kLeftLowerArm:
      return HumanBone::kLeftUpperArm;
    case HumanBone::kLeftHand:
      return HumanBone::kLeftLowerArm;
    case HumanBone::kRightLowerArm:
      return HumanBone::kRightUpperArm;
    case HumanBone::kRightHand:
      return HumanBone::kRightLowerArm;
    case HumanBone::kLeftUpperLeg:
    case HumanBone::kRightUpperLeg:
      return HumanBone::kHips;
    case HumanBone::kLeftLowerLeg:
      return HumanBone::kLeftUpperLeg;
    case HumanBone::kLeftFoot:
      return HumanBone::kLeftLowerLeg;
    case HumanBone::kLeftToes:
      return HumanBone::kLeftFoot;
    case HumanBone::kRightLowerLeg:
      return HumanBone::kRightUpperLeg;
    case HumanBone::kRightFoot:
      return HumanBone::kRightLowerLeg;
    case HumanBone::kRightToes:
      return HumanBone::kRightFoot;
    case HumanBone::kCount:
      return HumanBone::kCount;
  }
  return HumanBone::kCount;
}

std::vector<std::string> HumanoidMap::MissingRequired() const {
  std::vector<std::string> missing;
  for (int i = 0; i < kHumanBoneCount; ++i) {
    HumanBone b = static_cast<HumanBone>(i);
    if (IsRequired(b) && joint[i] < 0) missing.push_back(HumanBoneName(b));
  }
  return missing;
}

Expected<UserMapping> ParseUserMapping(const std::string& json) {
  nlohmann::json doc = nlohmann::json::parse(json, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return Status::Error("humanoid mapping: not valid JSON");
  if (!doc.is_object())
    return Status::Error("humanoid mapping: expected a JSON object {\"leftUpperArm\": \"joint\"}");
  UserMapping mapping;
  std::vector<std::string> seen(kHumanBoneCount);
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    HumanBone bone;
    if (!ParseHumanBoneName(it.key(), &bone))
      return Status::Error("humanoid mapping: unknown humanoid bone '" + it.key() + "'");
    if (!seen[Index(bone)].empty())
      return Status::Error("humanoid mapping: '" + seen[Index(bone)] + "' and '" + it.key() +
                           "' both name " + HumanBoneName(bone));
    seen[Index(bone)] = it.key();
    if (!it.value().is_string())
      return Status::Error("humanoid mapping: the value of '" + it.key() +
                           "' must be a joint name string");
    mapping.entries.emplace_back(HumanBoneName(bone), it.value().get<std::string>());
  }
  return mapping;
}

namespace {

// The parents' and rest arrays match the joints, and every parent comes before its child.
Status CheckJointOrder(const Skeleton& skeleton) {
  const int n = skeleton.jointCount();
  if (skeleton.parents.size() != static_cast<size_t>(n) ||
      skeleton.restLocal.size() != static_cast<size_t>(n))
    return Status::Error("not a humanoid: the skeleton is inconsistent (" +
                         skeleton.Validate().message() + ")");
  for (int i = 0; i < n; ++i)
    if (skeleton.parents[i] >= i || skeleton.parents[i] < Skeleton::kNoParent)
      return Status::Error("not a humanoid: joint " + std::to_string(i) +
                           " has a parent that does not come before it");
  return Status::Ok();
}

// Pinned bones: the file's own humanoid (VRM), then the user's mapping entry by entry.
Status PinnedBones(const Skeleton& skeleton, const HumanoidMap* hint, const UserMapping* user,
                   HumanoidMap* pinned, std::vector<char>* fromUser) {
  const int n = skeleton.jointCount();
  if (hint) {
    for (int i = 0; i < kHumanBoneCount; ++i) {
      int j = hint->joint[i];
      if (j < -1 || j >= n)
        return Status::Error(std::string("humanoid hint: ") + kBoneNames[i] + " has joint index " +
                             std::to_string(j) + " outside the skeleton");
      pinned->joint[i] = j;
    }
  }
  if (!user) return Status::Ok();
  for (const auto& entry : user->entries) {
    HumanBone bone;
    if (!ParseHumanBoneName(entry.first, &bone))
      return Status::Error("humanoid mapping: unknown humanoid bone '" + entry.first + "'");
    int j = -1;
    if (!entry.second.empty()) {
      j = skeleton.FindJoint(entry.second);
      if (j < 0)
        return Status::Error("humanoid mapping: " + entry.first + ": no joint named '" +
                             entry.second + "' in the skeleton");
    }
    (*pinned)[bone] = j;
    (*fromUser)[Index(bone)] = 1;
  }
  return Status::Ok();
}

bool IsAncestorJoint(const Skeleton& skeleton, int ancestor, int joint) {
  for (int p = skeleton.parents[joint]; p >= 0; p = skeleton.parents[p])
    if (p == ancestor) return true;
  return false;
}

// Tree validity, parents first (RequiredParent always precedes in the enum order): a found
// joint that is not below its canonical parent's joint is dropped, a pinned one is an error.
Status DropOffTreeBones(const Skeleton& skeleton, const HumanoidMap& pinned, HumanoidMap* map) {
  auto isAncestor = [&](int ancestor, int joint) { return IsAncestorJoint(skeleton, ancestor, joint); };
  std::vector<char> dropped(kHumanBoneCount, 0);
  for (int i = 0; i < kHumanBoneCount; ++i) {
    HumanBone b = static_cast<HumanBone>(i);
    int j = map->joint[i];
    if (j < 0) continue;
    std::string problem;
    bool conflict = false;  // a pinned bone shares its joint: the user's (or file's) mistake
    for (int k = 0; k < i && problem.empty(); ++k) {
      if (map->joint[k] == j) {
        problem = std::string("is also ") + kBoneNames[k];
        conflict = pinned.joint[k] == j;
      }
    }
    HumanBone parent = RequiredParent(b);
    int pj = parent == HumanBone::kCount ? -1 : (*map)[parent];
    if (problem.empty() && pj >= 0 && !isAncestor(pj, j)) {
      // An IK-driven foot outside the hips' subtree (quaternius rigs) stays.
      int hips = (*map)[HumanBone::kHips];
      bool detachedFoot =
          IsFootBone(b) && hips >= 0 && j != hips && !isAncestor(hips, j) && !isAncestor(j, hips);
      if (!detachedFoot)
        problem = std::string("is not below ") + HumanBoneName(parent) + " '" + skeleton.names[pj] +
                  "' in the joint tree";
    }
    // Below a dropped bone, a found bone goes too (its chain is broken).
    if (problem.empty() && parent != HumanBone::kCount && dropped[Index(parent)] &&
        pinned.joint[i] != j)
      problem = "dropped";
    if (problem.empty()) continue;
    if (pinned.joint[i] == j || conflict)
      return Status::Error(std::string("not a humanoid: ") + kBoneNames[i] + " '" +
                           skeleton.names[j] + "' " + problem);
    map->joint[i] = -1;
    dropped[i] = 1;
  }
  return Status::Ok();
}

}  // namespace

Expected<HumanoidMap> MapHumanoidPartial(const Skeleton& skeleton, const HumanoidMap* hint,
                                         const UserMapping* user,
                                         const std::vector<int>& candidates) {
  EGOMAP_RETURN_IF_ERROR(CheckJointOrder(skeleton));
  HumanoidMap pinned;
  std::vector<char> fromUser(kHumanBoneCount, 0);
  EGOMAP_RETURN_IF_ERROR(PinnedBones(skeleton, hint, user, &pinned, &fromUser));
  Resolver resolver(skeleton, candidates, pinned);
  HumanoidMap map = resolver.Run();
  // A user entry "" removes the bone, even if the names would find it.
  for (int i = 0; i < kHumanBoneCount; ++i)
    if (fromUser[i] && pinned.joint[i] < 0) map.joint[i] = -1;
  EGOMAP_RETURN_IF_ERROR(DropOffTreeBones(skeleton, pinned, &map));
  return map;
}

Expected<HumanoidMap> MapHumanoid(const Skeleton& skeleton, const HumanoidMap* hint,
                                  const UserMapping* user, const std::vector<int>& candidates) {
  Expected<HumanoidMap> partial = MapHumanoidPartial(skeleton, hint, user, candidates);
  if (!partial.ok()) return partial.status();
  const HumanoidMap& map = *partial;
  std::vector<std::string> missing = map.MissingRequired();
  if (!missing.empty()) {
    std::string message = "not a humanoid: missing ";
    for (size_t k = 0; k < missing.size(); ++k) message += (k ? ", " : "") + missing[k];
    return Status::Error(message);
  }
  return map;
}

}  // namespace egomap
