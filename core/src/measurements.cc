// Body measurements (appendix E, Table 1) parsing, writing and completion with the documented
// default ratios of docs/measurements.md.
#include "egomap/measurements.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "proportions.h"

namespace egomap {
namespace {

struct Field {
  const char* key;
  float BodyMeasurements::*member;
  bool required;
};

// Order of this table is the order of the JSON written by WriteMeasurementsJson.
const Field kFields[] = {
    {"height", &BodyMeasurements::height, true},
    {"armLength", &BodyMeasurements::armLength, true},
    {"upperArmRadius", &BodyMeasurements::upperArmRadius, true},
    {"lowerArmRadius", &BodyMeasurements::lowerArmRadius, true},
    {"legLength", &BodyMeasurements::legLength, true},
    {"upperLegRadius", &BodyMeasurements::upperLegRadius, true},
    {"lowerLegRadius", &BodyMeasurements::lowerLegRadius, true},
    {"bellyThickness", &BodyMeasurements::bellyThickness, true},
    {"shoulderWidth", &BodyMeasurements::shoulderWidth, false},
    {"hipWidth", &BodyMeasurements::hipWidth, false},
    {"headSize", &BodyMeasurements::headSize, false},
    {"neckLength", &BodyMeasurements::neckLength, false},
    {"torsoLength", &BodyMeasurements::torsoLength, false},
    {"handLength", &BodyMeasurements::handLength, false},
    {"footLength", &BodyMeasurements::footLength, false},
    {"bellyWidth", &BodyMeasurements::bellyWidth, false},
    {"chestThickness", &BodyMeasurements::chestThickness, false},
};

std::string Metres(float v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.4g m", static_cast<double>(v));
  return buffer;
}

// Every error of a measurements check in one message.
Status MeasurementsError(const std::vector<std::string>& errors) {
  std::string s = "measurements: ";
  for (size_t i = 0; i < errors.size(); ++i) s += (i ? "; " : "") + errors[i];
  return Status::Error(s);
}

}  // namespace

namespace p = proportions;

Expected<BodyMeasurements> ParseMeasurementsJson(const std::string& text) {
  nlohmann::json json = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (json.is_discarded()) return Status::Error("measurements: not valid JSON");
  if (!json.is_object()) return Status::Error("measurements: expected a JSON object of numbers");
  BodyMeasurements m;
  for (const Field& f : kFields)
    if (!f.required) m.*f.member = 0.0f;
  std::vector<std::string> errors;
  for (auto it = json.begin(); it != json.end(); ++it) {
    const Field* field = nullptr;
    for (const Field& f : kFields)
      if (it.key() == f.key) field = &f;
    if (field == nullptr) {
      errors.push_back("unknown key '" + it.key() + "'");
      continue;
    }
    if (!it.value().is_number()) {
      errors.push_back("'" + it.key() + "' must be a number (metres)");
      continue;
    }
    const double v = it.value().get<double>();
    if (!std::isfinite(v) || v <= 0.0 || v > 100.0) {
      errors.push_back("'" + it.key() + "' must be a positive length in metres, got " +
                       it.value().dump());
      continue;
    }
    m.*field->member = static_cast<float>(v);
  }
  for (const Field& f : kFields)
    if (f.required && !json.contains(f.key))
      errors.push_back(std::string("missing required key '") + f.key + "'");
  if (!errors.empty()) return MeasurementsError(errors);
  Expected<BodyMeasurements> complete = CompleteMeasurements(m);
  if (!complete.ok()) return complete.status();
  return m;  // optional keys stay 0 (= default) so that writing gives back the input
}

std::string WriteMeasurementsJson(const BodyMeasurements& m) {
  std::string out = "{\n";
  bool first = true;
  for (const Field& f : kFields) {
    const float v = m.*f.member;
    if (!f.required && v == 0.0f) continue;
    char buffer[96];
    std::snprintf(buffer, sizeof(buffer), "%s  \"%s\": %.6g", first ? "" : ",\n", f.key,
                  static_cast<double>(v));
    out += buffer;
    first = false;
  }
  out += "\n}\n";
  return out;
}

namespace {

// The optional widths and sizes not given: their share of the height.
void FillProportions(BodyMeasurements* m) {
  const float h = m->height;
  auto fill = [h](float* v, float ratio) {
    if (*v == 0.0f) *v = ratio * h;
  };
  fill(&m->shoulderWidth, p::kShoulderWidth);
  fill(&m->hipWidth, p::kHipWidth);
  fill(&m->headSize, p::kHeadSize);
  fill(&m->handLength, p::kHandLength);
  fill(&m->footLength, p::kFootLength);
  fill(&m->chestThickness, p::kChestThickness);
  if (m->bellyWidth == 0.0f)
    m->bellyWidth = std::fmax(p::kBellyWidth * h, p::kBellyWidthPerThickness * m->bellyThickness);
}

// The vertical chain must add up to the height: ankle + legLength + hips offset + torso + neck
// + head part above the head joint. torsoLength and neckLength, when not given, take the rest.
void FillVerticalChain(BodyMeasurements* m, std::vector<std::string>* errors) {
  const float h = m->height;
  const float fixed = p::kAnkleHeight * h + m->legLength + p::kHipsAboveLegs * h +
                      p::kHeadJointBelowTop * m->headSize;
  const float rest = h - fixed;
  if (m->neckLength == 0.0f && m->torsoLength == 0.0f) {
    m->neckLength = p::kNeckLength * h;
    m->torsoLength = rest - m->neckLength;
  } else if (m->torsoLength == 0.0f) {
    m->torsoLength = rest - m->neckLength;
  } else if (m->neckLength == 0.0f) {
    m->neckLength = rest - m->torsoLength;
  } else if (std::fabs(rest - m->neckLength - m->torsoLength) > 0.01f) {
    errors->push_back("'torsoLength' + 'neckLength' = " + Metres(m->torsoLength + m->neckLength) +
                      " but the height leaves " + Metres(rest) +
                      " above the legs and below the head: give at most one of them");
  }
}

// The completed body's proportions a humanoid can have.
void CheckProportions(const BodyMeasurements& m, std::vector<std::string>* errors) {
  std::vector<std::string>& e = *errors;
  const float h = m.height;
  if (h < 0.3f || h > 4.0f)
    e.push_back("'height' must be between 0.3 m and 4 m, got " + Metres(h));
  if (m.legLength > 0.8f * h)
    e.push_back("'legLength' " + Metres(m.legLength) +
                " leaves no room for the torso and head in 'height' " + Metres(h));
  if (m.headSize > 0.5f * h)
    e.push_back("'headSize' " + Metres(m.headSize) + " is more than half the height");
  if (e.empty() && m.torsoLength < 0.1f * h)
    e.push_back("'torsoLength' would be " + Metres(m.torsoLength) +
                ": 'height' is too small for 'legLength', 'headSize' and 'neckLength'");
  if (e.empty() && m.neckLength < 0.01f * h)
    e.push_back("'neckLength' would be " + Metres(m.neckLength) + ", too short");
  if (m.armLength > 3.0f * h)
    e.push_back("'armLength' " + Metres(m.armLength) + " is more than 3 times the height");
  const float upperArm = p::kUpperArmFraction * m.armLength;
  const float lowerArm = m.armLength - upperArm;
  const float upperLeg = p::kUpperLegFraction * m.legLength;
  const float lowerLeg = m.legLength - upperLeg;
  auto radiusCheck = [&e](const char* key, float r, float segment, const char* what) {
    if (r > 0.5f * segment)
      e.push_back(std::string("'") + key + "' " + Metres(r) + " is more than half the " + what +
                  " length " + Metres(segment));
  };
  radiusCheck("upperArmRadius", m.upperArmRadius, upperArm, "upper arm");
  radiusCheck("lowerArmRadius", m.lowerArmRadius, lowerArm, "lower arm");
  radiusCheck("upperLegRadius", m.upperLegRadius, upperLeg, "upper leg");
  radiusCheck("lowerLegRadius", m.lowerLegRadius, lowerLeg, "lower leg");
  if (m.bellyThickness > 0.6f * h)
    e.push_back("'bellyThickness' " + Metres(m.bellyThickness) +
                " is more than 0.6 times the height");
  if (m.upperArmRadius * 2.0f > m.shoulderWidth)
    e.push_back("'upperArmRadius' " + Metres(m.upperArmRadius) +
                " is wider than half the shoulder width " + Metres(m.shoulderWidth));
}

}  // namespace

Expected<BodyMeasurements> CompleteMeasurements(const BodyMeasurements& input) {
  BodyMeasurements m = input;
  std::vector<std::string> errors;
  for (const Field& f : kFields) {
    const float v = m.*f.member;
    if (!std::isfinite(v) || v < 0.0f || (f.required && v == 0.0f))
      errors.push_back(std::string("'") + f.key + "' must be a positive length in metres");
  }
  if (!errors.empty()) return MeasurementsError(errors);
  FillProportions(&m);
  FillVerticalChain(&m, &errors);
  CheckProportions(m, &errors);
  if (!errors.empty()) return MeasurementsError(errors);
  return m;
}

}  // namespace egomap
