// Body surface approximation (METHOD.md section 2): limb segment naming, the fixed trunk/head
// mesh topology, posing, and the calibration JSON.
#include "egomap/body_surface.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <glm/gtc/constants.hpp>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/body_surface_internal.h"

namespace egomap {
namespace internal {
namespace {

using B = HumanBone;
using L = TrunkLevel;

// One line per vertex: name, anchor bone, level, azimuth, elevation, mirror. Ids are part of the
// contract (same on every character): append only.
constexpr TrunkVertexSpec kSpecs[kTrunkVertexCount] = {
    // Hips ring (4), on hips, just above the hip joints.
    {"hipFront", B::kHips, L::kHips, 0, 0, 0},
    {"leftHip", B::kHips, L::kHips, 90, 0, 3},
    {"hipBack", B::kHips, L::kHips, 180, 0, 2},
    {"rightHip", B::kHips, L::kHips, -90, 0, 1},
    // Belly ring (6), on spine, at the navel.
    {"navel", B::kSpine, L::kBelly, 0, 0, 4},
    {"leftBellyFront", B::kSpine, L::kBelly, 65, 0, 9},
    {"leftBellyBack", B::kSpine, L::kBelly, 115, 0, 8},
    {"lowerBack", B::kSpine, L::kBelly, 180, 0, 7},
    {"rightBellyBack", B::kSpine, L::kBelly, -115, 0, 6},
    {"rightBellyFront", B::kSpine, L::kBelly, -65, 0, 5},
    // Chest ring (6), on chest.
    {"sternum", B::kChest, L::kChest, 0, 0, 10},
    {"leftChestFront", B::kChest, L::kChest, 65, 0, 15},
    {"leftChestBack", B::kChest, L::kChest, 115, 0, 14},
    {"upperBack", B::kChest, L::kChest, 180, 0, 13},
    {"rightChestBack", B::kChest, L::kChest, -115, 0, 12},
    {"rightChestFront", B::kChest, L::kChest, -65, 0, 11},
    // Shoulder tops (2), on chest, above the upperArm joints.
    {"leftShoulder", B::kChest, L::kLeftShoulder, 0, 90, 17},
    {"rightShoulder", B::kChest, L::kRightShoulder, 0, 90, 16},
    // Neck ring (4), on neck.
    {"throat", B::kNeck, L::kNeck, 0, 0, 18},
    {"leftNeck", B::kNeck, L::kNeck, 90, 0, 21},
    {"nape", B::kNeck, L::kNeck, 180, 0, 20},
    {"rightNeck", B::kNeck, L::kNeck, -90, 0, 19},
    // Head cage (9), on head, rays from the head centre.
    {"chin", B::kHead, L::kHead, 0, -55, 22},
    {"mouth", B::kHead, L::kHead, 0, -40, 23},
    {"forehead", B::kHead, L::kHead, 0, 35, 24},
    {"headTop", B::kHead, L::kHead, 0, 90, 25},
    {"backHead", B::kHead, L::kHead, 180, 0, 26},
    {"leftCheek", B::kHead, L::kHead, 45, -20, 28},
    {"rightCheek", B::kHead, L::kHead, -45, -20, 27},
    {"leftEar", B::kHead, L::kHead, 90, 0, 30},
    {"rightEar", B::kHead, L::kHead, -90, 0, 29},
};

enum V : uint8_t {
  hipFront,
  leftHip,
  hipBack,
  rightHip,
  navel,
  leftBellyFront,
  leftBellyBack,
  lowerBack,
  rightBellyBack,
  rightBellyFront,
  sternum,
  leftChestFront,
  leftChestBack,
  upperBack,
  rightChestBack,
  rightChestFront,
  leftShoulder,
  rightShoulder,
  throat,
  leftNeck,
  nape,
  rightNeck,
  chin,
  mouth,
  forehead,
  headTop,
  backHead,
  leftCheek,
  rightCheek,
  leftEar,
  rightEar,
};

// The left half and the midline-crossing triangles, counter-clockwise seen from outside. Triangle
// 2i is kLeftHalf[i], triangle 2i + 1 its mirror image.
constexpr uint8_t kLeftHalf[kTrunkTriangleCount / 2][3] = {
    // Bottom cap of the hips ring (normal down).
    {hipFront, hipBack, leftHip},
    // Hips ring -> belly ring.
    {hipFront, leftHip, leftBellyFront},
    {hipFront, leftBellyFront, navel},
    {leftHip, leftBellyBack, leftBellyFront},
    {leftHip, hipBack, leftBellyBack},
    {hipBack, lowerBack, leftBellyBack},
    // Belly ring -> chest ring.
    {navel, leftBellyFront, leftChestFront},
    {navel, leftChestFront, sternum},
    {leftBellyFront, leftBellyBack, leftChestBack},
    {leftBellyFront, leftChestBack, leftChestFront},
    {leftBellyBack, lowerBack, upperBack},
    {leftBellyBack, upperBack, leftChestBack},
    // Chest ring -> shoulder top -> neck ring.
    {sternum, leftChestFront, throat},
    {leftChestFront, leftNeck, throat},
    {leftChestFront, leftShoulder, leftNeck},
    {leftChestFront, leftChestBack, leftShoulder},
    {leftChestBack, leftNeck, leftShoulder},
    {leftChestBack, nape, leftNeck},
    {upperBack, nape, leftChestBack},
    // Neck ring -> lower head (chin, ears, back of the head).
    {throat, leftNeck, leftEar},
    {throat, leftEar, chin},
    {leftNeck, nape, backHead},
    {leftNeck, backHead, leftEar},
    // Face and skull.
    {chin, leftCheek, mouth},
    {chin, leftEar, leftCheek},
    {mouth, leftCheek, forehead},
    {leftCheek, leftEar, forehead},
    {leftEar, headTop, forehead},
    {leftEar, backHead, headTop},
};

TrunkTopology BuildTopology() {
  TrunkTopology t;
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    t.vertexAnchor[v] = kSpecs[v].anchor;
    t.vertexName[v] = kSpecs[v].name;
  }
  for (int i = 0; i < kTrunkTriangleCount / 2; ++i) {
    const uint8_t a = kLeftHalf[i][0], b = kLeftHalf[i][1], c = kLeftHalf[i][2];
    t.triangles[2 * i] = {a, b, c};
    t.triangles[2 * i + 1] = {static_cast<uint8_t>(kSpecs[a].mirror),
                              static_cast<uint8_t>(kSpecs[c].mirror),
                              static_cast<uint8_t>(kSpecs[b].mirror)};
  }
  // Anchor of a triangle: the bone most of its vertices ride on; if all three differ, the one
  // nearest the hips (HumanBone order follows the spine upward).
  for (int i = 0; i < kTrunkTriangleCount; ++i) {
    const HumanBone a = t.vertexAnchor[t.triangles[i][0]];
    const HumanBone b = t.vertexAnchor[t.triangles[i][1]];
    const HumanBone c = t.vertexAnchor[t.triangles[i][2]];
    HumanBone anchor;
    if (a == b || a == c) {
      anchor = a;
    } else if (b == c) {
      anchor = b;
    } else {
      anchor = Index(a) < Index(b) ? a : b;
      anchor = Index(anchor) < Index(c) ? anchor : c;
    }
    t.triangleAnchor[i] = anchor;
  }
  return t;
}

}  // namespace

const TrunkVertexSpec& GetTrunkVertexSpec(int vertex) {
  if (vertex < 0 || vertex >= kTrunkVertexCount) return kSpecs[0];
  return kSpecs[vertex];
}

glm::vec3 SpecDirectionBody(const TrunkVertexSpec& spec) {
  const float az = glm::radians(spec.azimuthDegrees);
  const float el = glm::radians(spec.elevationDegrees);
  const float horizontal = std::cos(el);
  // x = left, y = up, z = forward.
  glm::vec3 d(horizontal * std::sin(az), std::sin(el), horizontal * std::cos(az));
  return glm::normalize(d);
}

}  // namespace internal

// ---------------------------------------------------------------------------------------------
// Limb segments.

const char* LimbSegmentName(LimbSegment s) {
  switch (s) {
    case LimbSegment::kLeftUpperArm:
      return "leftUpperArm";
    case LimbSegment::kLeftLowerArm:
      return "leftLowerArm";
    case LimbSegment::kRightUpperArm:
      return "rightUpperArm";
    case LimbSegment::kRightLowerArm:
      return "rightLowerArm";
    case LimbSegment::kLeftUpperLeg:
      return "leftUpperLeg";
    case LimbSegment::kLeftLowerLeg:
      return "leftLowerLeg";
    case LimbSegment::kRightUpperLeg:
      return "rightUpperLeg";
    case LimbSegment::kRightLowerLeg:
      return "rightLowerLeg";
    case LimbSegment::kCount:
      break;
  }
  return "unknown";
}

Limb LimbOf(LimbSegment s) {
  const int i = Index(s);
  if (i < 0 || i >= kLimbSegmentCount) return Limb::kCount;
  return static_cast<Limb>(i / 2);
}

LimbSegment UpperSegment(Limb l) {
  const int i = Index(l);
  if (i < 0 || i >= kLimbCount) return LimbSegment::kCount;
  return static_cast<LimbSegment>(2 * i);
}

LimbSegment LowerSegment(Limb l) {
  const int i = Index(l);
  if (i < 0 || i >= kLimbCount) return LimbSegment::kCount;
  return static_cast<LimbSegment>(2 * i + 1);
}

namespace {
// Root, mid, end bone of each limb.
constexpr HumanBone kLimbBones[kLimbCount][3] = {
    {HumanBone::kLeftUpperArm, HumanBone::kLeftLowerArm, HumanBone::kLeftHand},
    {HumanBone::kRightUpperArm, HumanBone::kRightLowerArm, HumanBone::kRightHand},
    {HumanBone::kLeftUpperLeg, HumanBone::kLeftLowerLeg, HumanBone::kLeftFoot},
    {HumanBone::kRightUpperLeg, HumanBone::kRightLowerLeg, HumanBone::kRightFoot},
};
HumanBone LimbBone(Limb l, int k) {
  const int i = Index(l);
  if (i < 0 || i >= kLimbCount) return HumanBone::kCount;
  return kLimbBones[i][k];
}
}  // namespace

HumanBone LimbRootBone(Limb l) { return LimbBone(l, 0); }
HumanBone LimbMidBone(Limb l) { return LimbBone(l, 1); }
HumanBone LimbEndBone(Limb l) { return LimbBone(l, 2); }

HumanBone SegmentStartBone(LimbSegment s) {
  const Limb l = LimbOf(s);
  if (l == Limb::kCount) return HumanBone::kCount;
  return LimbBone(l, Index(s) % 2);
}

HumanBone SegmentEndBone(LimbSegment s) {
  const Limb l = LimbOf(s);
  if (l == Limb::kCount) return HumanBone::kCount;
  return LimbBone(l, Index(s) % 2 + 1);
}

LimbSegment MirroredSegment(LimbSegment s) {
  const int i = Index(s);
  if (i < 0 || i >= kLimbSegmentCount) return LimbSegment::kCount;
  // Limbs come in left/right pairs: arms 0,1 and legs 2,3, two segments each.
  return static_cast<LimbSegment>(i ^ 2);
}

// ---------------------------------------------------------------------------------------------
// Topology.

const TrunkTopology& GetTrunkTopology() {
  static const TrunkTopology topology = internal::BuildTopology();
  return topology;
}

int MirroredTrunkVertex(int v) {
  if (v < 0 || v >= kTrunkVertexCount) return -1;
  return internal::GetTrunkVertexSpec(v).mirror;
}

int MirroredTrunkTriangle(int t) {
  if (t < 0 || t >= kTrunkTriangleCount) return -1;
  return t ^ 1;
}

int FindTrunkVertex(const std::string& name) {
  for (int v = 0; v < kTrunkVertexCount; ++v)
    if (name == internal::GetTrunkVertexSpec(v).name) return v;
  return -1;
}

// ---------------------------------------------------------------------------------------------
// Posing (METHOD.md section 2): vertices ride on their anchor's canonical frame.

void PoseBodySurface(const BodySurfaceCalibration& calibration, const HumanoidPose& pose,
                     PosedSurface* out) {
  if (out == nullptr) return;
  const TrunkTopology& topology = GetTrunkTopology();
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    const int anchor = Index(topology.vertexAnchor[v]);
    out->verticesWorld[v] = pose.positionWorld[anchor] +
                            pose.rotationWorld[anchor] * calibration.vertexOffsetCanonical[v];
  }
  // R_e of every triangle at once (FramesFromAxes, bit for bit FrameFromAxes; issue 3): +Y along
  // the median from a to mid(b, c), +Z the normal, mirror-covariant (docs/egocentric-coordinates.md
  // "Element frames"). Zero-area triangles get the identity below.
  std::array<glm::vec3, kTrunkTriangleCount> median, normal;
  std::array<bool, kTrunkTriangleCount> zeroArea;
  for (int t = 0; t < kTrunkTriangleCount; ++t) {
    // The vertices read float by float and the triangle stored last: GCC copied each vec3 through
    // the stack as 8 + 4 bytes and read it back as overlapping 8-byte loads, which miss store
    // forwarding (three stalls per triangle, the hottest instructions of the loop; perf, issue 3).
    const auto vertex = [&](int k) {
      const glm::vec3& v = out->verticesWorld[topology.triangles[t][k]];
      return glm::vec3(v.x, v.y, v.z);
    };
    const glm::vec3 a = vertex(0);
    const glm::vec3 b = vertex(1);
    const glm::vec3 c = vertex(2);
    const glm::vec3 cross = glm::cross(b - a, c - a);
    const float crossLength = glm::length(cross);
    // Zero area (a zero edge gives a zero cross product): normal zero, area 0, identity frame;
    // users skip it.
    zeroArea[t] = !(crossLength > 1e-12f) || !std::isfinite(crossLength);
    glm::vec3 triangleNormal(0.0f);
    float area = 0.0f;
    if (zeroArea[t]) {
      median[t] = glm::vec3(0.0f, 1.0f, 0.0f);  // any axes: the frame is replaced
      normal[t] = glm::vec3(0.0f, 0.0f, 1.0f);
    } else {
      triangleNormal = cross / crossLength;
      area = 0.5f * crossLength;
      median[t] = 0.5f * (b + c) - a;
      normal[t] = triangleNormal;
    }
    SurfaceTriangle& tri = out->triangles[t];
    tri.aWorld = a;
    tri.bWorld = b;
    tri.cWorld = c;
    tri.normalWorld = triangleNormal;
    tri.area = area;
  }
  std::array<glm::quat, kTrunkTriangleCount> frames;
  FramesFromAxes(median.data(), normal.data(), kTrunkTriangleCount, frames.data());
  for (int t = 0; t < kTrunkTriangleCount; ++t)
    out->triangles[t].frameWorld = zeroArea[t] ? glm::quat(1, 0, 0, 0) : frames[t];
  PoseSurfaceCapsules(calibration, pose, out);
}

void PoseSurfaceCapsules(const BodySurfaceCalibration& calibration, const HumanoidPose& pose,
                         PosedSurface* out) {
  if (out == nullptr) return;
  for (int s = 0; s < kLimbSegmentCount; ++s) {
    const LimbSegment segment = static_cast<LimbSegment>(s);
    const int start = Index(SegmentStartBone(segment));
    const int end = Index(SegmentEndBone(segment));
    SurfaceCapsule& capsule = out->capsules[s];
    capsule.startWorld = pose.positionWorld[start];
    capsule.endWorld = pose.positionWorld[end];
    capsule.radius = calibration.capsuleRadius[s];
    capsule.frameWorld = pose.rotationWorld[start];
    capsule.length = glm::length(capsule.endWorld - capsule.startWorld);
  }
}

// ---------------------------------------------------------------------------------------------
// Calibration JSON.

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
    vertices[internal::GetTrunkVertexSpec(v).name] =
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

Expected<BodySurfaceCalibration> ParseCalibrationJson(const std::string& text) {
  const json root = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (root.is_discarded()) return Status::Error("calibration JSON: not valid JSON");
  if (!root.is_object()) return Status::Error("calibration JSON: the top level must be an object");
  std::ostringstream errors;
  BodySurfaceCalibration c;
  c.source = "file";
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string& key = it.key();
    if (key != "source" && key != "capsuleRadius" && key != "trunkVertices" && key != "warnings" &&
        key != "effectors" && key != "effectorWarnings")
      errors << "unknown key '" << key << "'; ";
  }
  if (root.contains("source")) {
    if (root["source"].is_string())
      c.source = root["source"].get<std::string>();
    else
      errors << "'source' must be a string; ";
  }
  if (root.contains("warnings")) {
    const json& w = root["warnings"];
    if (!w.is_array()) {
      errors << "'warnings' must be an array of strings; ";
    } else {
      for (size_t i = 0; i < w.size(); ++i) {
        if (w[i].is_string())
          c.warnings.push_back(w[i].get<std::string>());
        else
          errors << "warnings[" << i << "] must be a string; ";
      }
    }
  }
  // Capsule radii: all 8, positive finite numbers.
  if (!root.contains("capsuleRadius") || !root["capsuleRadius"].is_object()) {
    errors << "'capsuleRadius' must be an object of the 8 limb segment radii; ";
  } else {
    const json& radii = root["capsuleRadius"];
    for (auto it = radii.begin(); it != radii.end(); ++it) {
      bool known = false;
      for (int s = 0; s < kLimbSegmentCount; ++s)
        known = known || it.key() == LimbSegmentName(static_cast<LimbSegment>(s));
      if (!known) errors << "capsuleRadius: unknown limb segment '" << it.key() << "'; ";
    }
    for (int s = 0; s < kLimbSegmentCount; ++s) {
      const char* name = LimbSegmentName(static_cast<LimbSegment>(s));
      if (!radii.contains(name)) {
        errors << "capsuleRadius." << name << " is missing; ";
        continue;
      }
      float r = 0.0f;
      if (!ReadFiniteFloat(radii[name], &r))
        errors << "capsuleRadius." << name << " must be a finite number; ";
      else if (!(r > 0.0f))
        errors << "capsuleRadius." << name << " must be positive (got " << r << "); ";
      else
        c.capsuleRadius[s] = r;
    }
  }
  // Trunk vertices: all of them, [x, y, z] finite numbers in the anchor's canonical frame.
  if (!root.contains("trunkVertices") || !root["trunkVertices"].is_object()) {
    errors << "'trunkVertices' must be an object of the " << kTrunkVertexCount
           << " trunk/head vertex offsets; ";
  } else {
    const json& vertices = root["trunkVertices"];
    for (auto it = vertices.begin(); it != vertices.end(); ++it)
      if (FindTrunkVertex(it.key()) < 0)
        errors << "trunkVertices: unknown vertex '" << it.key() << "'; ";
    for (int v = 0; v < kTrunkVertexCount; ++v) {
      const char* name = internal::GetTrunkVertexSpec(v).name;
      if (!vertices.contains(name)) {
        errors << "trunkVertices." << name << " is missing; ";
        continue;
      }
      const json& a = vertices[name];
      glm::vec3 o(0.0f);
      if (!a.is_array() || a.size() != 3 || !ReadFiniteFloat(a[0], &o.x) ||
          !ReadFiniteFloat(a[1], &o.y) || !ReadFiniteFloat(a[2], &o.z)) {
        errors << "trunkVertices." << name << " must be an array of 3 finite numbers; ";
        continue;
      }
      c.vertexOffsetCanonical[v] = o;
    }
  }
  ParseEffectors(root, &c, &errors);
  std::string s = errors.str();
  if (!s.empty()) {
    s.resize(s.size() - 2);
    return Status::Error("calibration JSON: " + s);
  }
  return c;
}

}  // namespace egomap
