// The option table and its generic access, expanded from EGOMAP_RETARGET_OPTIONS.
#include "egomap/retarget_options.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <type_traits>

namespace egomap {
namespace {

template <class T>
constexpr OptionType TypeOf() {
  if constexpr (std::is_same_v<T, bool>) return OptionType::kBool;
  if constexpr (std::is_same_v<T, int>) return OptionType::kInt;
  if constexpr (std::is_same_v<T, float>) return OptionType::kFloat;
  static_assert(std::is_same_v<T, bool> || std::is_same_v<T, int> || std::is_same_v<T, float> ||
                    std::is_same_v<T, RetargetMode>,
                "a retarget option is a bool, an int, a float or the mode");
  return OptionType::kMode;
}

template <class T>
constexpr double ToDouble(T value) {
  if constexpr (std::is_enum_v<T>)
    return static_cast<double>(static_cast<int>(value));
  else
    return static_cast<double>(value);
}

#define EGOMAP_RETARGET_OPTION_INFO(Type, Field, value, minimum, maximum, bounds, flag, help) \
  RetargetOptionInfo{#Field,                                                                  \
                     TypeOf<Type>(),                                                         \
                     ToDouble(value),                                                        \
                     static_cast<double>(minimum),                                           \
                     static_cast<double>(maximum),                                           \
                     OptionBounds::bounds,                                                   \
                     flag,                                                                   \
                     help},
const RetargetOptionInfo kInfos[] = {EGOMAP_RETARGET_OPTIONS(EGOMAP_RETARGET_OPTION_INFO)};
#undef EGOMAP_RETARGET_OPTION_INFO

template <class T>
void Assign(T* field, double v) {
  if constexpr (std::is_same_v<T, bool>)
    *field = v != 0.0;
  else if constexpr (std::is_same_v<T, int>)
    *field = static_cast<int>(std::lround(v));
  else if constexpr (std::is_enum_v<T>)
    *field = static_cast<T>(static_cast<int>(std::lround(v)));
  else
    *field = static_cast<T>(v);
}

std::string Number(double value) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

}  // namespace

const char* RetargetModeName(RetargetMode mode) {
  return mode == RetargetMode::kBaseline ? "baseline" : "egocentric";
}

bool ParseRetargetMode(const char* name, RetargetMode* out) {
  if (std::strcmp(name, "egocentric") == 0) {
    *out = RetargetMode::kEgocentric;
    return true;
  }
  if (std::strcmp(name, "baseline") == 0) {
    *out = RetargetMode::kBaseline;
    return true;
  }
  return false;
}

const char* OptionTypeName(OptionType type) {
  switch (type) {
    case OptionType::kBool: return "bool";
    case OptionType::kInt: return "int";
    case OptionType::kFloat: return "float";
    case OptionType::kMode: return "mode";
  }
  return "?";
}

Span<const RetargetOptionInfo> RetargetOptionInfos() {
  return Span<const RetargetOptionInfo>(kInfos, sizeof(kInfos) / sizeof(kInfos[0]));
}

const RetargetOptionInfo* FindRetargetOption(const char* name) {
  for (const RetargetOptionInfo& info : kInfos)
    if (std::strcmp(info.name, name) == 0) return &info;
  return nullptr;
}

double GetRetargetOption(const RetargetOptions& options, const RetargetOptionInfo& info) {
#define EGOMAP_RETARGET_OPTION_GET(Type, Field, value, minimum, maximum, bounds, flag, help) \
  if (std::strcmp(info.name, #Field) == 0) return ToDouble(options.Field);
  EGOMAP_RETARGET_OPTIONS(EGOMAP_RETARGET_OPTION_GET)
#undef EGOMAP_RETARGET_OPTION_GET
  return 0.0;
}

void SetRetargetOption(RetargetOptions* options, const RetargetOptionInfo& info, double v) {
#define EGOMAP_RETARGET_OPTION_SET(Type, Field, value, minimum, maximum, bounds, flag, help) \
  if (std::strcmp(info.name, #Field) == 0) {                                                \
    Assign(&options->Field, v);                                                             \
    return;                                                                                 \
  }
  EGOMAP_RETARGET_OPTIONS(EGOMAP_RETARGET_OPTION_SET)
#undef EGOMAP_RETARGET_OPTION_SET
}

std::string RetargetOptionRange(const RetargetOptionInfo& info) {
  switch (info.type) {
    case OptionType::kBool: return "true or false";
    case OptionType::kMode: return "egocentric or baseline";
    case OptionType::kInt: return Number(info.minimum) + " to " + Number(info.maximum);
    case OptionType::kFloat: break;
  }
  const bool openMin = info.bounds == OptionBounds::kOpen || info.bounds == OptionBounds::kOpenMinimum;
  const bool openMax = info.bounds == OptionBounds::kOpen || info.bounds == OptionBounds::kOpenMaximum;
  if (std::isinf(info.maximum) && info.minimum == 0.0 && openMin) return "a positive finite number";
  return std::string("in ") + (openMin ? "(" : "[") + Number(info.minimum) + ", " +
         Number(info.maximum) + (openMax ? ")" : "]");
}

bool RetargetOptionInRange(const RetargetOptionInfo& info, double value) {
  if (!std::isfinite(value)) return false;
  if (info.type == OptionType::kInt && value != std::floor(value)) return false;
  const bool openMin = info.bounds == OptionBounds::kOpen || info.bounds == OptionBounds::kOpenMinimum;
  const bool openMax = info.bounds == OptionBounds::kOpen || info.bounds == OptionBounds::kOpenMaximum;
  if (openMin ? !(value > info.minimum) : !(value >= info.minimum)) return false;
  if (openMax ? !(value < info.maximum) : !(value <= info.maximum)) return false;
  return true;
}

Status CheckRetargetOptions(const RetargetOptions& options) {
  for (const RetargetOptionInfo& info : kInfos) {
    if (!RetargetOptionInRange(info, GetRetargetOption(options, info))) {
      return Status::Error(std::string(info.name) + " must be " + RetargetOptionRange(info));
    }
  }
  return Status::Ok();
}

}  // namespace egomap
