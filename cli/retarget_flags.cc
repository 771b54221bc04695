#include "retarget_flags.h"

#include <cstdio>
#include <cstdlib>

namespace egomap::cli {
namespace {

bool Wanted(const RetargetOptionInfo& info, bool withMode) {
  return info.flag[0] != '\0' && (withMode || info.type != OptionType::kMode);
}

std::string ValueWords(const RetargetOptionInfo& info) {
  switch (info.type) {
    case OptionType::kInt: return "an integer from " + RetargetOptionRange(info);
    case OptionType::kFloat: {
      const std::string range = RetargetOptionRange(info);
      return range.rfind("in ", 0) == 0 ? "a number " + range : range;
    }
    default: return RetargetOptionRange(info);
  }
}

std::string DefaultText(const RetargetOptionInfo& info) {
  if (info.type == OptionType::kMode)
    return RetargetModeName(static_cast<RetargetMode>(static_cast<int>(info.defaultValue)));
  char text[32];
  std::snprintf(text, sizeof(text), "%g", info.defaultValue);
  return text;
}

}  // namespace

void AddRetargetOptionFlags(bool withMode, std::vector<std::string>* valueKeys,
                            std::vector<std::string>* bareFlags) {
  for (const RetargetOptionInfo& info : RetargetOptionInfos()) {
    if (!Wanted(info, withMode)) continue;
    (info.type == OptionType::kBool ? bareFlags : valueKeys)->push_back(info.flag);
  }
}

Status ReadRetargetOptionFlags(const Args& args, bool withMode, RetargetOptions* options) {
  for (const RetargetOptionInfo& info : RetargetOptionInfos()) {
    if (!Wanted(info, withMode) || !args.Has(info.flag)) continue;
    if (info.type == OptionType::kBool) {
      // The flag says the opposite of the default ("no-arm-pair" turns the default true off).
      SetRetargetOption(options, info, info.defaultValue != 0.0 ? 0.0 : 1.0);
      continue;
    }
    const std::string text = args.Get(info.flag);
    const std::string bad = std::string("--") + info.flag + " must be " + ValueWords(info) +
                            ", not '" + text + "'";
    if (info.type == OptionType::kMode) {
      RetargetMode mode;
      if (!ParseRetargetMode(text.c_str(), &mode)) return Status::Error(bad);
      options->mode = mode;
      continue;
    }
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !RetargetOptionInRange(info, value))
      return Status::Error(bad);
    SetRetargetOption(options, info, value);
  }
  return Status::Ok();
}

std::string RetargetOptionUsage(bool withMode) {
  std::string out;
  for (const RetargetOptionInfo& info : RetargetOptionInfos()) {
    if (!Wanted(info, withMode)) continue;
    std::string left = std::string("  --") + info.flag;
    if (info.type == OptionType::kMode) left += " egocentric|baseline";
    else if (info.type == OptionType::kInt) left += " N";
    else if (info.type == OptionType::kFloat) left += " F";
    if (left.size() < 26) left.resize(26, ' ');
    out += left + " " + info.help;
    if (info.type != OptionType::kBool) out += " (default " + DefaultText(info) + ")";
    out += "\n";
  }
  return out;
}

}  // namespace egomap::cli
