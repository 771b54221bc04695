// The retargeting options: the one list every binding is made from. The C++ struct, its defaults,
// its range check, the Embind value object (wasm/bindings.cc), egomap.defaultOptions() in JS, the
// CLI flags (cli/retarget_flags.cc) and the demo page's Method folder all come from
// EGOMAP_RETARGET_OPTIONS below; tests/node/options.test.mjs checks the .d.ts files against it.
#pragma once
#include <limits>
#include <string>

#include "egomap/span.h"
#include "egomap/status.h"

namespace egomap {

enum class RetargetMode { kEgocentric, kBaseline };
const char* RetargetModeName(RetargetMode mode);  // "egocentric", "baseline"
// "egocentric" / "baseline" -> true and *out; anything else -> false, *out untouched.
bool ParseRetargetMode(const char* name, RetargetMode* out);

// X(Type, name, default, minimum, maximum, bounds, flag, help) for every option, in struct order.
// - minimum / maximum: the valid range (bool and mode: 0 and 1); bounds says which ends are open.
// - flag: the CLI flag without "--" ("" = not on the command line). A bool whose default is true
//   has a flag that turns it off ("no-planes"), one whose default is false a flag that turns it on.
// - help: one line; the docs/choices.md section holds the measurements.
#define EGOMAP_RETARGET_OPTIONS(X)                                                               \
  X(RetargetMode, mode, RetargetMode::kEgocentric, 0, 1, kClosed, "mode",                        \
    "egocentric (the paper's method) or baseline (rotation copy, METHOD.md section 6)")          \
  X(bool, debug, false, 0, 1, kClosed, "",                                                       \
    "fill the debug data (reference points, planes, surfaces) every frame")                      \
  X(bool, usePlanes, true, 0, 1, kClosed, "no-planes",                                           \
    "spatial-order half-space constraints between limbs (METHOD.md section 5)")                  \
  X(float, epsilon, 1e-3f, 0, kUnbounded, kOpen, "epsilon",                                      \
    "the Appendix A epsilon of the importance weights, metres")                                  \
  X(int, passes, 2, 1, 4, kClosed, "passes",                                                     \
    "denormalise-and-solve passes; 2 re-poses the target surface after the first IK")            \
  X(bool, surfaceGap, true, 0, 1, kClosed, "no-surface-gap",                                     \
    "scale the gap between limb surface and element, not the joint centre (\"Surface gap\")")    \
  X(bool, trunkClearance, true, 0, 1, kClosed, "no-trunk-clearance",                             \
    "move the elbow target so the upper arm stays out of the trunk (\"Trunk clearance\")")       \
  X(bool, contactAnchor, true, 0, 1, kClosed, "no-contact-anchor",                               \
    "a touching hand or foot keeps its distance to the element it touches (\"Contact anchoring\")") \
  X(float, passStep, 0.5f, 0, 1, kOpenMinimum, "pass-step",                                      \
    "fraction of the way later passes re-pose the capsules; 1 re-poses fully (\"Passes\")")      \
  X(float, importanceCutoff, 1e-4f, 0, 0.5, kOpenMaximum, "importance-cutoff",                   \
    "leave out blend entries below this share of a joint's importance; 0 = paper (\"Importance cutoff\")") \
  X(bool, armPair, true, 0, 1, kClosed, "no-arm-pair",                                           \
    "move the two arms together onto their mutual constraints after the IK (\"Arm pair refinement\")") \
  X(bool, handPair, false, 0, 1, kClosed, "hand-pair",                                           \
    "hands that touch each other on the source meet on the target (\"Hands that touch each other\")") \
  X(bool, effectorExtent, false, 0, 1, kClosed, "effector-extent",                               \
    "a hand's or foot's radius toward an element is its skin's extent that way (\"Effector extent\")") \
  X(bool, footPlanting, true, 0, 1, kClosed, "no-foot-planting",                                \
    "floor element, online foot planting and stride-scaled root motion (\"Floor and foot planting\")") \
  X(bool, legsFollowSource, true, 0, 1, kClosed, "no-legs-follow",                               \
    "legs far from every element follow the base retarget (\"Legs away from contact\")")          \
  X(bool, reachLean, true, 0, 1, kClosed, "no-reach-lean",                                     \
    "the trunk leans forward when a hand's target is beyond the arm's reach (\"Reach lean\")")  \
  X(bool, paper, false, 0, 1, kClosed, "paper",                                                  \
    "the paper's plain method: every extension off, one pass on the base pose (PaperOptions)")

// Defaults and fields from the list above; see docs/choices.md for each extension.
struct RetargetOptions {
#define EGOMAP_RETARGET_OPTION_FIELD(Type, Field, value, minimum, maximum, bounds, flag, help) \
  Type Field = value;
  EGOMAP_RETARGET_OPTIONS(EGOMAP_RETARGET_OPTION_FIELD)
#undef EGOMAP_RETARGET_OPTION_FIELD
};

enum class OptionType { kBool, kInt, kFloat, kMode };
const char* OptionTypeName(OptionType type);  // "bool", "int", "float", "mode"

// Which ends of [minimum, maximum] are valid values.
enum class OptionBounds { kClosed, kOpen, kOpenMinimum, kOpenMaximum };

// One option as the bindings see it. Values travel as double (bool: 0/1, mode: RetargetMode).
struct RetargetOptionInfo {
  const char* name;  // the field name, also the JS name
  OptionType type;
  double defaultValue;
  double minimum;
  double maximum;  // kUnbounded: no upper limit, but finite
  OptionBounds bounds;
  const char* flag;  // CLI flag without "--", "" = none
  const char* help;
};
constexpr double kUnbounded = std::numeric_limits<double>::infinity();

// Every option, in struct order.
Span<const RetargetOptionInfo> RetargetOptionInfos();
// The option named `name` (the field name), or null.
const RetargetOptionInfo* FindRetargetOption(const char* name);
double GetRetargetOption(const RetargetOptions& options, const RetargetOptionInfo& info);
// Stores `value` (converted to the field's type) without checking its range.
void SetRetargetOption(RetargetOptions* options, const RetargetOptionInfo& info, double value);
// "in (0, 1]", "1 to 4", "a positive finite number": the valid values in words.
std::string RetargetOptionRange(const RetargetOptionInfo& info);
bool RetargetOptionInRange(const RetargetOptionInfo& info, double value);
// Every option in its range; the message names the first one that is not ("passStep must be in
// (0, 1]"). Retargeter::Create runs it.
Status CheckRetargetOptions(const RetargetOptions& options);

// `options` with `paper` applied: surface gap, effector extent, trunk clearance, contact
// anchoring, arm pair refinement, foot planting, legs following the source, the reach lean and
// the importance cutoff off, one denormalise-and-solve pass on
// the base pose (docs/choices.md). Unchanged when paper is false; Retargeter::Create applies it.
RetargetOptions PaperOptions(const RetargetOptions& options);

}  // namespace egomap
