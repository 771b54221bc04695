// The rltonoli body-surface calibration files (../shared/data/SOURCES.md section 4): a mocap
// performer's touched surface points and limb radii, one line per entry in a fixed order.
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "egomap/io.h"

namespace egomap {
namespace {

// The fixed order of the file, with the source joint each entry rides on; limbs have a radius.
struct EntrySpec {
  const char* name;
  const char* joint;
  bool limb;
};
constexpr EntrySpec kEntries[kSurfacePointCount] = {
    {"chestRight", "Spine3", false},     {"chestLeft", "Spine3", false},
    {"abdomenRight", "Spine", false},    {"abdomenLeft", "Spine", false},
    {"hipRight", "Hips", false},         {"hipLeft", "Hips", false},
    {"thightRight", "RightUpLeg", true}, {"thightLeft", "LeftUpLeg", true},
    {"shinRight", "RightLeg", true},     {"shinLeft", "LeftLeg", true},
    {"abdomenUp", "Spine2", false},      {"armRight", "RightArm", true},
    {"foreRight", "RightForeArm", true}, {"armLeft", "LeftArm", true},
    {"foreLeft", "LeftForeArm", true},   {"headRight", "Head", false},
    {"headLeft", "Head", false},         {"earRight", "Head", false},
    {"earLeft", "Head", false},          {"chinRight", "Head", false},
    {"chinLeft", "Head", false},         {"cheekRight", "Head", false},
    {"cheekLeft", "Head", false},        {"mouth", "Head", false},
    {"foreHead", "Head", false},         {"backHeadRight", "Head", false},
    {"backHeadLeft", "Head", false},     {"backHead", "Head", false},
    {"loinRight", "Hips", false},        {"loinLeft", "Hips", false},
    {"loinUp", "Spine1", false},
};

// Comma-separated finite numbers; false on anything else.
bool ParseNumbers(const std::string& line, std::vector<double>* out) {
  out->clear();
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) {
    const char* begin = field.c_str();
    while (*begin == ' ' || *begin == '\t') ++begin;
    char* end = nullptr;
    const double v = std::strtod(begin, &end);
    if (end == begin) return false;
    while (*end == ' ' || *end == '\t' || *end == '\r') ++end;
    if (*end != '\0' || !std::isfinite(v)) return false;
    out->push_back(v);
  }
  return true;
}

}  // namespace

Expected<SurfacePoints> ParseSurfacePoints(const std::string& text) {
  SurfacePoints out;
  std::stringstream in(text);
  std::string line;
  int entry = 0;
  int lineNumber = 0;
  std::vector<double> values;
  while (std::getline(in, line)) {
    ++lineNumber;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (entry == kSurfacePointCount)
      return Status::Error("surface points: line " + std::to_string(lineNumber) + ": more than " +
                           std::to_string(kSurfacePointCount) + " entries");
    const EntrySpec& spec = kEntries[entry];
    const std::string where = "surface points: line " + std::to_string(lineNumber) + " (" +
                              spec.name + ")";
    if (!ParseNumbers(line, &values)) return Status::Error(where + ": not comma-separated numbers");
    SurfacePoint& p = out.entries[entry];
    p.name = spec.name;
    p.joint = spec.joint;
    p.limb = spec.limb;
    if (spec.limb) {
      if (values.size() != 1 || !(values[0] > 0.0))
        return Status::Error(where + ": a limb line is one positive radius, got " +
                             std::to_string(values.size()) + " value(s)");
      p.radius = static_cast<float>(values[0]);
    } else {
      if (values.size() != 16)
        return Status::Error(where + ": a mesh line is a 4x4 row-major matrix (16 values), got " +
                             std::to_string(values.size()));
      // Only the translation is used: p_world = G_joint * M * (0, 0, 0, 1).
      p.offsetJoint = glm::vec3(static_cast<float>(values[3]), static_cast<float>(values[7]),
                                static_cast<float>(values[11]));
    }
    ++entry;
  }
  if (entry != kSurfacePointCount)
    return Status::Error("surface points: " + std::to_string(entry) + " entries, expected " +
                         std::to_string(kSurfacePointCount) + " (SOURCES.md section 4 order)");
  return out;
}

}  // namespace egomap
