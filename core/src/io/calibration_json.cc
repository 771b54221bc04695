// The body surface calibration as JSON (written by `egomap calibrate`, read by --*-calibration;
// docs/body-surface.md): the loader and the writer.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "egomap/body_surface.h"
#include "egomap/io.h"

namespace egomap {

namespace {

using nlohmann::json;

// Shortest decimal text that reads back as the same float, as a double (so the JSON shows 0.045,
// not 0.04500000178813934, and still round-trips exactly).
double ShortestDouble(float value) {
  char buffer[64];
  for (int precision = 6; precision <= 9; ++precision) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", precision, static_cast<double>(value));
    if (std::strtof(buffer, nullptr) == value) return std::strtod(buffer, nullptr);
  }
  return static_cast<double>(value);
}

bool ReadFiniteFloat(const json& j, float* out) {
  if (!j.is_number()) return false;
  const double d = j.get<double>();
  if (!std::isfinite(d)) return false;
  const float f = static_cast<float>(d);
  if (!std::isfinite(f)) return false;
  *out = f;
  return true;
}

json Vec3Json(const glm::vec3& v) {
  return json::array({ShortestDouble(v.x), ShortestDouble(v.y), ShortestDouble(v.z)});
}

bool ReadVec3(const json& a, glm::vec3* out) {
  return a.is_array() && a.size() == 3 && ReadFiniteFloat(a[0], &out->x) &&
         ReadFiniteFloat(a[1], &out->y) && ReadFiniteFloat(a[2], &out->z);
}

// "effectors": {"leftHand": {"points": [26 x [x, y, z]], "palm": [...], ...}, ...}; written only
// when calibrated (a file from before effectors existed reads back the same).
void WriteEffectors(const BodySurfaceCalibration& c, json* root) {
  json effectors = json::object();
  for (int l = 0; l < kEffectorCount; ++l) {
    const EffectorShape& shape = c.effector[l];
    if (!shape.calibrated) continue;
    json e = json::object();
    json points = json::array();
    for (const glm::vec3& p : shape.pointCanonical) points.push_back(Vec3Json(p));
    e["points"] = points;
    for (int k = 0; k < kContactPointCount; ++k)
      e[ContactPointName(static_cast<Limb>(l), k)] = Vec3Json(shape.contactPointCanonical[k]);
    effectors[EffectorName(static_cast<Limb>(l))] = e;
  }
  if (!effectors.empty()) (*root)["effectors"] = effectors;
  if (!c.effectorWarnings.empty()) {
    json warnings = json::array();
    for (const std::string& w : c.effectorWarnings) warnings.push_back(w);
    (*root)["effectorWarnings"] = warnings;
  }
}

void ParseEffector(const json& e, Limb limb, EffectorShape* shape, std::ostringstream* errors) {
  const std::string where = std::string("effectors.") + EffectorName(limb);
  if (!e.is_object()) {
    *errors << where << " must be an object; ";
    return;
  }
  bool ok = true;
  for (auto it = e.begin(); it != e.end(); ++it) {
    bool known = it.key() == "points";
    for (int k = 0; k < kContactPointCount; ++k) known = known || it.key() == ContactPointName(limb, k);
    if (!known) {
      *errors << where << ": unknown key '" << it.key() << "'; ";
      ok = false;
    }
  }
  if (!e.contains("points") || !e["points"].is_array() ||
      e["points"].size() != static_cast<size_t>(kEffectorDirectionCount)) {
    *errors << where << ".points must be an array of " << kEffectorDirectionCount << " points; ";
    ok = false;
  } else {
    for (int k = 0; k < kEffectorDirectionCount; ++k)
      if (!ReadVec3(e["points"][k], &shape->pointCanonical[k])) {
        *errors << where << ".points[" << k << "] must be an array of 3 finite numbers; ";
        ok = false;
      }
  }
  for (int k = 0; k < kContactPointCount; ++k) {
    const char* name = ContactPointName(limb, k);
    if (!e.contains(name) || !ReadVec3(e[name], &shape->contactPointCanonical[k])) {
      *errors << where << "." << name << " must be an array of 3 finite numbers; ";
      ok = false;
    }
  }
  shape->calibrated = ok;
}

// Optional (files from before effectors existed); when given, all four.
void ParseEffectors(const json& root, BodySurfaceCalibration* c, std::ostringstream* errors) {
  if (root.contains("effectorWarnings")) {
    const json& w = root["effectorWarnings"];
    if (!w.is_array()) {
      *errors << "'effectorWarnings' must be an array of strings; ";
    } else {
      for (size_t i = 0; i < w.size(); ++i) {
        if (w[i].is_string())
          c->effectorWarnings.push_back(w[i].get<std::string>());
        else
          *errors << "effectorWarnings[" << i << "] must be a string; ";
      }
    }
  }
  if (!root.contains("effectors")) return;
  const json& effectors = root["effectors"];
  if (!effectors.is_object()) {
    *errors << "'effectors' must be an object of the 4 hands and feet; ";
    return;
  }
  for (auto it = effectors.begin(); it != effectors.end(); ++it) {
    bool known = false;
    for (int l = 0; l < kEffectorCount; ++l)
      known = known || it.key() == EffectorName(static_cast<Limb>(l));
    if (!known) *errors << "effectors: unknown effector '" << it.key() << "'; ";
  }
  for (int l = 0; l < kEffectorCount; ++l) {
    const char* name = EffectorName(static_cast<Limb>(l));
    if (!effectors.contains(name)) {
      *errors << "effectors." << name << " is missing; ";
      continue;
    }
    ParseEffector(effectors[name], static_cast<Limb>(l), &c->effector[l], errors);
  }
}

}  // namespace

std::string WriteCalibrationJson(const BodySurfaceCalibration& c) {
  json root = json::object();
  root["source"] = c.source;
  json radii = json::object();
  for (int s = 0; s < kLimbSegmentCount; ++s)
    radii[LimbSegmentName(static_cast<LimbSegment>(s))] = ShortestDouble(c.capsuleRadius[s]);
  root["capsuleRadius"] = radii;
  json vertices = json::object();
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    const glm::vec3& o = c.vertexOffsetCanonical[v];
    vertices[GetTrunkTopology().vertexName[v]] =
        json::array({ShortestDouble(o.x), ShortestDouble(o.y), ShortestDouble(o.z)});
  }
  root["trunkVertices"] = vertices;
  WriteEffectors(c, &root);
  if (!c.warnings.empty()) {
    json warnings = json::array();
    for (const std::string& w : c.warnings) warnings.push_back(w);
    root["warnings"] = warnings;
  }
  // Non-finite numbers are written as null and rejected on reading, never silently kept.
  return root.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

namespace {

// The top-level keys, the source and the warnings.
void ParseHeader(const json& root, BodySurfaceCalibration* c, std::ostringstream* errors) {
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string& key = it.key();
    if (key != "source" && key != "capsuleRadius" && key != "trunkVertices" && key != "warnings" &&
        key != "effectors" && key != "effectorWarnings")
      *errors << "unknown key '" << key << "'; ";
  }
  if (root.contains("source")) {
    if (root["source"].is_string())
      c->source = root["source"].get<std::string>();
    else
      *errors << "'source' must be a string; ";
  }
  if (!root.contains("warnings")) return;
  const json& w = root["warnings"];
  if (!w.is_array()) {
    *errors << "'warnings' must be an array of strings; ";
    return;
  }
  for (size_t i = 0; i < w.size(); ++i) {
    if (w[i].is_string())
      c->warnings.push_back(w[i].get<std::string>());
    else
      *errors << "warnings[" << i << "] must be a string; ";
  }
}

// Capsule radii: all 8, positive finite numbers.
void ParseCapsuleRadii(const json& root, BodySurfaceCalibration* c, std::ostringstream* errors) {
  if (!root.contains("capsuleRadius") || !root["capsuleRadius"].is_object()) {
    *errors << "'capsuleRadius' must be an object of the 8 limb segment radii; ";
    return;
  }
  const json& radii = root["capsuleRadius"];
  for (auto it = radii.begin(); it != radii.end(); ++it) {
    bool known = false;
    for (int s = 0; s < kLimbSegmentCount; ++s)
      known = known || it.key() == LimbSegmentName(static_cast<LimbSegment>(s));
    if (!known) *errors << "capsuleRadius: unknown limb segment '" << it.key() << "'; ";
  }
  for (int s = 0; s < kLimbSegmentCount; ++s) {
    const char* name = LimbSegmentName(static_cast<LimbSegment>(s));
    if (!radii.contains(name)) {
      *errors << "capsuleRadius." << name << " is missing; ";
      continue;
    }
    float r = 0.0f;
    if (!ReadFiniteFloat(radii[name], &r))
      *errors << "capsuleRadius." << name << " must be a finite number; ";
    else if (!(r > 0.0f))
      *errors << "capsuleRadius." << name << " must be positive (got " << r << "); ";
    else
      c->capsuleRadius[s] = r;
  }
}

// Trunk vertices: all of them, [x, y, z] finite numbers in the anchor's canonical frame.
void ParseTrunkVertices(const json& root, BodySurfaceCalibration* c, std::ostringstream* errors) {
  if (!root.contains("trunkVertices") || !root["trunkVertices"].is_object()) {
    *errors << "'trunkVertices' must be an object of the " << kTrunkVertexCount
            << " trunk/head vertex offsets; ";
    return;
  }
  const json& vertices = root["trunkVertices"];
  for (auto it = vertices.begin(); it != vertices.end(); ++it)
    if (FindTrunkVertex(it.key()) < 0)
      *errors << "trunkVertices: unknown vertex '" << it.key() << "'; ";
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    const char* name = GetTrunkTopology().vertexName[v];
    if (!vertices.contains(name)) {
      *errors << "trunkVertices." << name << " is missing; ";
      continue;
    }
    const json& a = vertices[name];
    glm::vec3 o(0.0f);
    if (!a.is_array() || a.size() != 3 || !ReadFiniteFloat(a[0], &o.x) ||
        !ReadFiniteFloat(a[1], &o.y) || !ReadFiniteFloat(a[2], &o.z)) {
      *errors << "trunkVertices." << name << " must be an array of 3 finite numbers; ";
      continue;
    }
    c->vertexOffsetCanonical[v] = o;
  }
}

}  // namespace

Expected<BodySurfaceCalibration> ParseCalibrationJson(const std::string& text) {
  const json root = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (root.is_discarded()) return Status::Error("calibration JSON: not valid JSON");
  if (!root.is_object()) return Status::Error("calibration JSON: the top level must be an object");
  std::ostringstream errors;
  BodySurfaceCalibration c;
  c.source = "file";
  ParseHeader(root, &c, &errors);
  ParseCapsuleRadii(root, &c, &errors);
  ParseTrunkVertices(root, &c, &errors);
  ParseEffectors(root, &c, &errors);
  std::string s = errors.str();
  if (!s.empty()) {
    s.resize(s.size() - 2);
    return Status::Error("calibration JSON: " + s);
  }
  return c;
}

}  // namespace egomap
