// Character generator: a T-pose humanoid skeleton from body measurements and a skin made
// of closed swept-ellipse body parts (generalised cylinders with elliptic cross-sections and
// rounded caps). docs/generator.md describes the construction; docs/measurements.md the ratios.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "egomap/generator.h"
#include "proportions.h"

namespace egomap {
namespace {

namespace p = proportions;
constexpr float kPi = 3.14159265358979f;

// Joint order of the generated skeleton: parents before children, VRM humanoid names.
enum Joint : int {
  kHips = 0,
  kSpine,
  kChest,
  kUpperChest,
  kNeck,
  kHead,
  kLeftShoulder,
  kLeftUpperArm,
  kLeftLowerArm,
  kLeftHand,
  kRightShoulder,
  kRightUpperArm,
  kRightLowerArm,
  kRightHand,
  kLeftUpperLeg,
  kLeftLowerLeg,
  kLeftFoot,
  kLeftToes,
  kRightUpperLeg,
  kRightLowerLeg,
  kRightFoot,
  kRightToes,
  kJointCount
};
const char* const kJointNames[kJointCount] = {
    "hips",          "spine",         "chest",         "upperChest",    "neck",
    "head",          "leftShoulder",  "leftUpperArm",  "leftLowerArm",  "leftHand",
    "rightShoulder", "rightUpperArm", "rightLowerArm", "rightHand",     "leftUpperLeg",
    "leftLowerLeg",  "leftFoot",      "leftToes",      "rightUpperLeg", "rightLowerLeg",
    "rightFoot",     "rightToes"};
const int kJointParents[kJointCount] = {-1,
                                        kHips,
                                        kSpine,
                                        kChest,
                                        kUpperChest,
                                        kNeck,
                                        kUpperChest,
                                        kLeftShoulder,
                                        kLeftUpperArm,
                                        kLeftLowerArm,
                                        kUpperChest,
                                        kRightShoulder,
                                        kRightUpperArm,
                                        kRightLowerArm,
                                        kHips,
                                        kLeftUpperLeg,
                                        kLeftLowerLeg,
                                        kLeftFoot,
                                        kHips,
                                        kRightUpperLeg,
                                        kRightLowerLeg,
                                        kRightFoot};

float SmoothStep(float edge0, float edge1, float x) {
  float t = (x - edge0) / (edge1 - edge0);
  t = std::min(1.0f, std::max(0.0f, t));
  return t * t * (3.0f - 2.0f * t);
}

// Cosine ease between keyed values: C1, never overshoots the keys.
struct Profile {
  std::vector<float> t, v;
  float operator()(float x) const {
    if (x <= t.front()) return v.front();
    for (size_t i = 1; i < t.size(); ++i) {
      if (x <= t[i]) {
        const float s = (x - t[i - 1]) / (t[i] - t[i - 1]);
        const float e = 0.5f - 0.5f * std::cos(kPi * s);
        return v[i - 1] + (v[i] - v[i - 1]) * e;
      }
    }
    return v.back();
  }
};

// An elliptic cross-section: points c + u*ru*cos(a) + v*rv*sin(a), with u x v = the sweep axis.
struct Ring {
  glm::vec3 center, u, v;
  float ru, rv;
};

// Skin weights as a partition of unity along a chain of bones laid on one straight axis at rest:
// bone i owns [start_i, start_{i+1}], blended over +-band_i around each start (smoothstep).
struct ChainWeights {
  glm::vec3 origin, axis;
  std::vector<int> joints;
  std::vector<float> starts;  // starts[0] is ignored (the first bone owns everything below)
  std::vector<float> bands;
  void Evaluate(const glm::vec3& x, glm::u16vec4* jointsOut, glm::vec4* weightsOut) const {
    const float d = glm::dot(x - origin, axis);
    const size_t n = joints.size();
    float w[8] = {0};
    for (size_t i = 0; i < n; ++i) {
      const float lower = i == 0 ? 1.0f : SmoothStep(starts[i] - bands[i], starts[i] + bands[i], d);
      const float upper =
          i + 1 < n ? SmoothStep(starts[i + 1] - bands[i + 1], starts[i + 1] + bands[i + 1], d)
                    : 0.0f;
      w[i] = std::max(0.0f, lower - upper);
    }
    // Keep the four largest (a chain blends at most two bones at once with these bands).
    int order[8];
    for (size_t i = 0; i < n; ++i) order[i] = static_cast<int>(i);
    std::stable_sort(order, order + n, [&w](int a, int b) { return w[a] > w[b]; });
    float sum = 0.0f;
    *jointsOut = glm::u16vec4(0);
    *weightsOut = glm::vec4(0.0f);
    for (size_t k = 0; k < 4 && k < n; ++k) {
      (*jointsOut)[k] = static_cast<uint16_t>(joints[order[k]]);
      (*weightsOut)[k] = w[order[k]];
      sum += w[order[k]];
    }
    if (sum <= 0.0f) {
      (*jointsOut)[0] = static_cast<uint16_t>(joints[0]);
      *weightsOut = glm::vec4(1, 0, 0, 0);
      return;
    }
    *weightsOut /= sum;
  }
};

// Builds one closed part: rings along an axis, closed by two poles.
struct PartBuilder {
  std::string name;
  int segments = 16;
  std::vector<Ring> rings;
  glm::vec3 startPole{0.0f}, endPole{0.0f};

  // Elliptic cap from the last/first ring towards `direction` over `length`.
  void CapRings(const Ring& end, const glm::vec3& direction, float length, int count,
                bool atStart) {
    std::vector<Ring> cap;
    for (int k = 1; k < count; ++k) {
      const float a = 0.5f * kPi * static_cast<float>(k) / static_cast<float>(count);
      Ring r = end;
      r.center = end.center + direction * (length * std::sin(a));
      r.ru = end.ru * std::cos(a);
      r.rv = end.rv * std::cos(a);
      cap.push_back(r);
    }
    if (atStart) {
      std::reverse(cap.begin(), cap.end());
      rings.insert(rings.begin(), cap.begin(), cap.end());
      startPole = end.center + direction * length;
    } else {
      rings.insert(rings.end(), cap.begin(), cap.end());
      endPole = end.center + direction * length;
    }
  }

  MeshPrimitive Build(const ChainWeights& weights, int fixedJoint) const {
    MeshPrimitive m;
    m.name = name;
    const int n = segments;
    for (const Ring& r : rings) {
      for (int j = 0; j < n; ++j) {
        const float a = 2.0f * kPi * static_cast<float>(j) / static_cast<float>(n);
        m.positions.push_back(r.center + r.u * (r.ru * std::cos(a)) + r.v * (r.rv * std::sin(a)));
      }
    }
    const uint32_t start = static_cast<uint32_t>(m.positions.size());
    m.positions.push_back(startPole);
    const uint32_t end = start + 1;
    m.positions.push_back(endPole);
    // Counter-clockwise seen from outside: (ring k, j) -> (k, j+1) -> (k+1, j) has normal u for
    // u x v = axis (docs/generator.md).
    const uint32_t ringCount = static_cast<uint32_t>(rings.size());
    const uint32_t un = static_cast<uint32_t>(n);
    for (uint32_t k = 0; k + 1 < ringCount; ++k) {
      for (uint32_t j = 0; j < un; ++j) {
        const uint32_t a = k * un + j, b = k * un + (j + 1) % un;
        const uint32_t c = (k + 1) * un + j, d = (k + 1) * un + (j + 1) % un;
        m.indices.insert(m.indices.end(), {a, b, c, b, d, c});
      }
    }
    for (uint32_t j = 0; j < un; ++j) {
      const uint32_t a = j, b = (j + 1) % un;
      m.indices.insert(m.indices.end(), {start, b, a});
      const uint32_t c = (ringCount - 1) * un + j, d = (ringCount - 1) * un + (j + 1) % un;
      m.indices.insert(m.indices.end(), {end, c, d});
    }
    // Area-weighted vertex normals.
    m.normals.assign(m.positions.size(), glm::vec3(0.0f));
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
      const glm::vec3& pa = m.positions[m.indices[t]];
      const glm::vec3& pb = m.positions[m.indices[t + 1]];
      const glm::vec3& pc = m.positions[m.indices[t + 2]];
      const glm::vec3 nrm = glm::cross(pb - pa, pc - pa);
      for (int i = 0; i < 3; ++i) m.normals[m.indices[t + i]] += nrm;
    }
    for (glm::vec3& nrm : m.normals) {
      const float len = glm::length(nrm);
      nrm = len > 0.0f ? nrm / len : glm::vec3(0, 1, 0);
    }
    m.jointIndices.resize(m.positions.size());
    m.weights.resize(m.positions.size());
    for (size_t i = 0; i < m.positions.size(); ++i) {
      if (fixedJoint >= 0) {
        m.jointIndices[i] = glm::u16vec4(static_cast<uint16_t>(fixedJoint), 0, 0, 0);
        m.weights[i] = glm::vec4(1, 0, 0, 0);
      } else {
        weights.Evaluate(m.positions[i], &m.jointIndices[i], &m.weights[i]);
      }
    }
    return m;
  }
};

glm::vec3 Perpendicular(const glm::vec3& axis) {
  const glm::vec3 helper = std::fabs(axis.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(0, 0, 1);
  return glm::normalize(helper - axis * glm::dot(helper, axis));
}

// A limb segment from joint a to joint b: round ball-joint caps centred on the joints (so a rigid
// rotation about the joint keeps the cap in place), radius rA at a, rMid over the middle half,
// rB at b.
PartBuilder Limb(const std::string& name, const glm::vec3& a, const glm::vec3& b, float rA,
                 float rMid, float rB, int segments) {
  PartBuilder part;
  part.name = name;
  part.segments = segments;
  const glm::vec3 axis = glm::normalize(b - a);
  const glm::vec3 u = Perpendicular(axis);
  const glm::vec3 v = glm::cross(axis, u);
  Profile radius{{0.0f, 0.25f, 0.75f, 1.0f}, {rA, rMid, rMid, rB}};
  const float ts[] = {0.0f, 0.1f, 0.25f, 0.5f, 0.75f, 0.9f, 1.0f};
  for (float t : ts) {
    const float r = radius(t);
    part.rings.push_back(Ring{a + (b - a) * t, u, v, r, r});
  }
  const Ring first = part.rings.front();
  const Ring last = part.rings.back();
  part.CapRings(first, -axis, rA, 4, true);
  part.CapRings(last, axis, rB, 4, false);
  return part;
}

// Rest layout of a character: joint positions and the part sizes derived from the measurements.
struct Layout {
  BodyMeasurements m;
  glm::vec3 joint[kJointCount];
  float ankleY, upperLegY, hipsY, neckY, headY, upperArmY;
  float elbowRadius, wristRadius, kneeRadius, ankleRadius, neckRadius;
};

Layout MakeLayout(const BodyMeasurements& m) {
  Layout l;
  l.m = m;
  const float h = m.height;
  l.ankleY = p::kAnkleHeight * h;
  l.upperLegY = l.ankleY + m.legLength;
  l.hipsY = l.upperLegY + p::kHipsAboveLegs * h;
  l.neckY = l.hipsY + m.torsoLength;
  l.headY = l.neckY + m.neckLength;
  l.upperArmY = l.neckY - p::kShoulderBelowNeck * h;
  const float tl = m.torsoLength;
  l.joint[kHips] = {0, l.hipsY, 0};
  l.joint[kSpine] = {0, l.hipsY + p::kSpineAt * tl, 0};
  l.joint[kChest] = {0, l.hipsY + p::kChestAt * tl, 0};
  l.joint[kUpperChest] = {0, l.hipsY + p::kUpperChestAt * tl, 0};
  l.joint[kNeck] = {0, l.neckY, 0};
  l.joint[kHead] = {0, l.headY, 0};
  const float upperArm = p::kUpperArmFraction * m.armLength;
  const float upperLeg = p::kUpperLegFraction * m.legLength;
  for (int side = 0; side < 2; ++side) {
    const float s = side == 0 ? 1.0f : -1.0f;  // left = +X
    const int o = side == 0 ? 0 : 4;
    const float shoulderX = 0.5f * m.shoulderWidth;
    l.joint[kLeftShoulder + o] = {s * 0.25f * shoulderX, l.upperArmY, 0};
    l.joint[kLeftUpperArm + o] = {s * shoulderX, l.upperArmY, 0};
    l.joint[kLeftLowerArm + o] = {s * (shoulderX + upperArm), l.upperArmY, 0};
    l.joint[kLeftHand + o] = {s * (shoulderX + m.armLength), l.upperArmY, 0};
    const float hipX = 0.5f * m.hipWidth;
    l.joint[kLeftUpperLeg + o] = {s * hipX, l.upperLegY, 0};
    l.joint[kLeftLowerLeg + o] = {s * hipX, l.upperLegY - upperLeg, 0};
    l.joint[kLeftFoot + o] = {s * hipX, l.ankleY, 0};
    l.joint[kLeftToes + o] = {s * hipX, 0.4f * l.ankleY, 0.55f * m.footLength};
  }
  l.elbowRadius = 0.5f * (m.upperArmRadius + m.lowerArmRadius) * 0.95f;
  l.wristRadius = 0.85f * m.lowerArmRadius;
  l.kneeRadius = 0.5f * (m.upperLegRadius + m.lowerLegRadius) * 0.95f;
  l.ankleRadius = 0.75f * m.lowerLegRadius;
  l.neckRadius = 0.27f * m.headSize;
  return l;
}

// Head profile along y from the chin (t = 0) to the top (t = 1): an ellipsoid whose lower half is
// narrower and pushed forward (jaw and chin), so the face is on the +Z side.
struct HeadShape {
  float chinY, size, centerZ;
  float HalfWidth(float t) const {
    const float e = std::sqrt(std::max(0.0f, 1.0f - (2.0f * t - 1.0f) * (2.0f * t - 1.0f)));
    const float jaw = t < 0.5f ? 1.0f - 0.3f * (1.0f - 2.0f * t) * (1.0f - 2.0f * t) : 1.0f;
    return 0.335f * size * e * jaw;
  }
  float HalfDepth(float t) const {
    const float e = std::sqrt(std::max(0.0f, 1.0f - (2.0f * t - 1.0f) * (2.0f * t - 1.0f)));
    const float jaw = t < 0.5f ? 1.0f - 0.12f * (1.0f - 2.0f * t) : 1.0f;
    return 0.42f * size * e * jaw;
  }
  float CenterZ(float t) const { return centerZ + (t < 0.5f ? 0.1f * size * (0.5f - t) : 0.0f); }
  float FrontZ(float t) const { return CenterZ(t) + HalfDepth(t); }
};

uint32_t Fnv1a(const std::string& s) {
  uint32_t h = 2166136261u;
  for (unsigned char c : s) {
    h ^= c;
    h *= 16777619u;
  }
  return h;
}

}  // namespace

glm::vec4 ColorFromName(const std::string& name) {
  const float hue = static_cast<float>(Fnv1a(name) % 360u) / 60.0f;  // [0, 6)
  const float s = 0.45f, v = 0.85f;
  const float c = v * s;
  const float x = c * (1.0f - std::fabs(std::fmod(hue, 2.0f) - 1.0f));
  glm::vec3 rgb;
  if (hue < 1)
    rgb = {c, x, 0};
  else if (hue < 2)
    rgb = {x, c, 0};
  else if (hue < 3)
    rgb = {0, c, x};
  else if (hue < 4)
    rgb = {0, x, c};
  else if (hue < 5)
    rgb = {x, 0, c};
  else
    rgb = {c, 0, x};
  rgb += glm::vec3(v - c);
  return glm::vec4(rgb, 1.0f);
}

namespace {

// The mesh parts in build order, each with its weight chain and the joint it is fixed to (-1:
// weighted along the chain).
struct GeneratedParts {
  std::vector<std::pair<PartBuilder, ChainWeights>> parts;
  std::vector<int> fixedJoint;
  void Add(const PartBuilder& part, const ChainWeights& weights, int fixed) {
    parts.push_back({part, weights});
    fixedJoint.push_back(fixed);
  }
};

// The joints at their layout positions (rest rotations identity), the body node holding the
// skinned mesh, and the skin whose inverse binds undo the joint positions.
void BuildSkeletonAndSkin(const Layout& l, const GeneratorOptions& options, Asset* asset) {
  Skeleton& sk = asset->skeleton;
  for (int j = 0; j < kJointCount; ++j) {
    sk.names.push_back(kJointNames[j]);
    sk.parents.push_back(kJointParents[j]);
    Transform t;
    t.translation = kJointParents[j] < 0 ? l.joint[j] : l.joint[j] - l.joint[kJointParents[j]];
    sk.restLocal.push_back(t);
    sk.sourceIndex.push_back(j);
  }
  // The node holding the skinned mesh (glTF ignores its transform), a second root.
  const int bodyNode = kJointCount;
  sk.names.push_back("body");
  sk.parents.push_back(Skeleton::kNoParent);
  sk.restLocal.push_back(Transform());
  sk.sourceIndex.push_back(bodyNode);
  asset->bindLocal = sk.restLocal;

  Skin skin;
  skin.name = options.name + "_skin";
  for (int j = 0; j < kJointCount; ++j) {
    skin.joints.push_back(j);
    glm::mat4 inverseBind(1.0f);
    inverseBind[3] = glm::vec4(-l.joint[j], 1.0f);  // rest rotations are identity
    skin.inverseBindMatrices.push_back(inverseBind);
  }
  asset->skins.push_back(skin);
}

// Trunk: torso and neck share one vertical weight chain hips .. head.
ChainWeights TrunkWeights(const Layout& l) {
  ChainWeights trunkWeights;
  trunkWeights.origin = glm::vec3(0.0f);
  trunkWeights.axis = glm::vec3(0, 1, 0);
  trunkWeights.joints = {kHips, kSpine, kChest, kUpperChest, kNeck, kHead};
  for (int j : trunkWeights.joints) trunkWeights.starts.push_back(l.joint[j].y);
  for (size_t i = 0; i < trunkWeights.joints.size(); ++i) {
    const float below = i > 0 ? trunkWeights.starts[i] - trunkWeights.starts[i - 1] : 1.0f;
    const float above = i + 1 < trunkWeights.joints.size()
                            ? trunkWeights.starts[i + 1] - trunkWeights.starts[i]
                            : 1.0f;
    trunkWeights.bands.push_back(0.35f * std::min(below, above));
  }
  return trunkWeights;
}

// Torso: elliptic sections keyed at the crotch, hip joints, navel (= spine joint, depth =
// bellyThickness), upper chest, shoulders and neck base.
PartBuilder TorsoPart(const BodyMeasurements& m, const Layout& l) {
  const float h = m.height;
  PartBuilder torso;
  torso.name = "torso";
  torso.segments = 28;
  const float chestHalfDepth = 0.5f * m.chestThickness;
  const float pelvisHalfDepth = 0.5f * std::max(0.9f * m.bellyThickness, 0.11f * h);
  const float navelBack = -std::min(0.8f * chestHalfDepth, 0.45f * m.bellyThickness);
  struct Key {
    float y, halfWidth, halfDepth, centerZ;
    int rings;  // rings from the previous key to this one
  };
  const float crotchY = l.upperLegY - 0.6f * m.upperLegRadius;
  const Key keys[] = {
      {crotchY, 0.5f * m.hipWidth + 0.5f * m.upperLegRadius, 0.8f * pelvisHalfDepth, 0.0f, 0},
      {l.upperLegY, 0.5f * m.hipWidth + 0.95f * m.upperLegRadius, pelvisHalfDepth, 0.0f, 3},
      {l.joint[kSpine].y, 0.5f * m.bellyWidth, 0.5f * m.bellyThickness,
       navelBack + 0.5f * m.bellyThickness, 4},
      {l.joint[kUpperChest].y, 0.47f * m.shoulderWidth, chestHalfDepth, 0.0f, 5},
      {l.upperArmY, 0.5f * m.shoulderWidth, 0.84f * chestHalfDepth, -0.05f * chestHalfDepth, 3},
      {l.neckY, std::max(0.3f * m.shoulderWidth, 1.2f * l.neckRadius),
       std::max(0.55f * chestHalfDepth, 1.1f * l.neckRadius), -0.1f * chestHalfDepth, 3},
  };
  const int keyCount = static_cast<int>(sizeof(keys) / sizeof(keys[0]));
  const glm::vec3 u(0, 0, 1), v(1, 0, 0);  // u x v = +Y
  auto ring = [&](const Key& k) {
    return Ring{{0, k.y, k.centerZ}, u, v, k.halfDepth, k.halfWidth};
  };
  torso.rings.push_back(ring(keys[0]));
  for (int i = 1; i < keyCount; ++i) {
    const Key& a = keys[i - 1];
    const Key& b = keys[i];
    for (int r = 1; r <= b.rings; ++r) {
      const float s = static_cast<float>(r) / static_cast<float>(b.rings);
      const float e = 0.5f - 0.5f * std::cos(kPi * s);
      Key k{a.y + (b.y - a.y) * s, a.halfWidth + (b.halfWidth - a.halfWidth) * e,
            a.halfDepth + (b.halfDepth - a.halfDepth) * e,
            a.centerZ + (b.centerZ - a.centerZ) * e, 0};
      torso.rings.push_back(ring(k));
    }
  }
  const Ring bottom = torso.rings.front();
  const Ring top = torso.rings.back();
  torso.CapRings(bottom, glm::vec3(0, -1, 0), 0.6f * m.upperLegRadius, 4, true);
  torso.CapRings(top, glm::vec3(0, 1, 0), 0.5f * top.ru, 4, false);
  return torso;
}

PartBuilder HeadPart(const HeadShape& head, float height) {
  PartBuilder part;
  part.name = "head";
  part.segments = 24;
  const int n = 14;
  const glm::vec3 u(0, 0, 1), v(1, 0, 0);
  for (int k = 1; k < n; ++k) {
    const float t = 0.5f - 0.5f * std::cos(kPi * static_cast<float>(k) / static_cast<float>(n));
    part.rings.push_back(Ring{{0, head.chinY + t * head.size, head.CenterZ(t)},
                              u,
                              v,
                              head.HalfDepth(t),
                              head.HalfWidth(t)});
  }
  part.startPole = {0, head.chinY, head.CenterZ(0.0f)};
  part.endPole = {0, height, head.CenterZ(1.0f)};
  return part;
}

// Nose: from inside the face to a tip in front of it, between the eyes and the mouth.
PartBuilder NosePart(const HeadShape& head) {
  const float rootT = 0.45f, tipT = 0.36f;
  const glm::vec3 root(0, head.chinY + rootT * head.size, head.FrontZ(rootT) - 0.05f * head.size);
  const glm::vec3 tip(0, head.chinY + tipT * head.size, head.FrontZ(tipT) + 0.07f * head.size);
  return Limb("nose", root, tip, 0.07f * head.size, 0.06f * head.size, 0.04f * head.size, 10);
}

// Torso, neck, head and nose on the trunk's weight chain.
void AddTrunkParts(const BodyMeasurements& m, const Layout& l, GeneratedParts* parts) {
  const ChainWeights trunkWeights = TrunkWeights(l);
  parts->Add(TorsoPart(m, l), trunkWeights, -1);
  parts->Add(Limb("neck", l.joint[kNeck] - glm::vec3(0, 0.3f * m.neckLength, 0),
                  l.joint[kHead] + glm::vec3(0, 0.1f * m.headSize, 0), l.neckRadius, l.neckRadius,
                  l.neckRadius, 14),
             trunkWeights, -1);
  const HeadShape head{m.height - m.headSize, m.headSize, 0.06f * m.headSize};
  parts->Add(HeadPart(head, m.height), trunkWeights, kHead);
  parts->Add(NosePart(head), trunkWeights, kHead);
}

// Hand: palm down (-Y), fingers along the arm (s = +-1 on X), width along Z; a mitten.
PartBuilder HandPart(const BodyMeasurements& m, const Layout& l, float s, int o,
                     const std::string& prefix) {
  PartBuilder hand;
  hand.name = prefix + "Hand";
  hand.segments = 14;
  const glm::vec3 axis(s, 0, 0), u(0, 1, 0);
  const glm::vec3 v = glm::cross(axis, u);
  const float hl = m.handLength;
  const float lar = m.lowerArmRadius;
  const Profile width{
      {0.0f, 0.15f, 0.4f, 0.65f, 0.85f, 0.95f},
      {0.9f * lar, std::max(0.22f * hl, lar), 0.25f * hl, 0.24f * hl, 0.21f * hl, 0.17f * hl}};
  const Profile thick{{0.0f, 0.15f, 0.4f, 0.65f, 0.85f, 0.95f},
                      {0.75f * lar, std::min(0.075f * hl, 0.8f * lar), 0.075f * hl, 0.06f * hl,
                       0.05f * hl, 0.045f * hl}};
  const float ts[] = {0.0f, 0.08f, 0.15f, 0.28f, 0.4f, 0.52f, 0.65f, 0.75f, 0.85f, 0.95f};
  const glm::vec3 wrist = l.joint[kLeftHand + o];
  for (float t : ts) hand.rings.push_back(Ring{wrist + axis * (t * hl), u, v, thick(t), width(t)});
  const Ring first = hand.rings.front();
  const Ring last = hand.rings.back();
  hand.CapRings(first, -axis, 0.9f * first.ru, 3, true);
  hand.CapRings(last, axis, 0.05f * hl, 3, false);
  return hand;
}

// Arm of one side (0 left, 1 right): one weight chain upperArm, lowerArm, hand along +-X.
void AddArmParts(const BodyMeasurements& m, const Layout& l, int side, GeneratedParts* parts) {
  const float s = side == 0 ? 1.0f : -1.0f;
  const int o = side == 0 ? 0 : 4;
  const std::string prefix = side == 0 ? "left" : "right";
  ChainWeights arm;
  arm.origin = l.joint[kLeftUpperArm + o];
  arm.axis = glm::vec3(s, 0, 0);
  arm.joints = {kLeftUpperArm + o, kLeftLowerArm + o, kLeftHand + o};
  const float upperArm = p::kUpperArmFraction * m.armLength;
  arm.starts = {0.0f, upperArm, m.armLength};
  arm.bands = {0.0f, 0.8f * l.elbowRadius, 0.8f * l.wristRadius};
  parts->Add(Limb(prefix + "UpperArm", l.joint[kLeftUpperArm + o], l.joint[kLeftLowerArm + o],
                  1.05f * m.upperArmRadius, m.upperArmRadius, l.elbowRadius, 14),
             arm, -1);
  parts->Add(Limb(prefix + "LowerArm", l.joint[kLeftLowerArm + o], l.joint[kLeftHand + o],
                  l.elbowRadius, m.lowerArmRadius, l.wristRadius, 14),
             arm, -1);
  parts->Add(HandPart(m, l, s, o, prefix), arm, -1);
}

// Foot: sole on y = 0, from the heel (behind the ankle) to the toe tip, footLength long, on its
// own weight chain foot, toes.
void AddFootPart(const BodyMeasurements& m, const Layout& l, int o, const std::string& prefix,
                 GeneratedParts* parts) {
  PartBuilder foot;
  foot.name = prefix + "Foot";
  foot.segments = 14;
  const float fl = m.footLength;
  const glm::vec3 ankle = l.joint[kLeftFoot + o];
  const float heelZ = ankle.z - 0.22f * fl;
  const glm::vec3 axis(0, 0, 1), u(0, 1, 0);
  const glm::vec3 v = glm::cross(axis, u);
  const float ay = l.ankleY;
  const Profile width{{0.0f, 0.15f, 0.35f, 0.6f, 0.8f, 1.0f},
                      {0.11f * fl, 0.14f * fl, 0.17f * fl, 0.2f * fl, 0.19f * fl, 0.14f * fl}};
  const Profile height{{0.0f, 0.15f, 0.3f, 0.6f, 0.8f, 1.0f},
                       {0.45f * ay, 0.58f * ay, 0.55f * ay, 0.33f * ay, 0.26f * ay, 0.22f * ay}};
  const float capLength = 0.06f;
  const float ts[] = {0.06f, 0.15f, 0.25f, 0.35f, 0.48f, 0.6f, 0.7f, 0.8f, 0.9f, 0.94f};
  for (float t : ts) {
    const float hh = height(t);
    foot.rings.push_back(
        Ring{{ankle.x, hh, heelZ + t * fl}, u, v, hh, std::max(width(t), ay * 0.1f)});
  }
  const Ring first = foot.rings.front();
  const Ring last = foot.rings.back();
  foot.CapRings(first, -axis, capLength * fl, 3, true);
  foot.CapRings(last, axis, capLength * fl, 3, false);
  ChainWeights footWeights;
  footWeights.origin = ankle;
  footWeights.axis = axis;
  footWeights.joints = {kLeftFoot + o, kLeftToes + o};
  const float ballZ = l.joint[kLeftToes + o].z - ankle.z;
  footWeights.starts = {0.0f, ballZ};
  footWeights.bands = {0.0f, 0.12f * fl};
  parts->Add(foot, footWeights, -1);
}

// Leg of one side (0 left, 1 right): one weight chain upperLeg, lowerLeg, foot along -Y.
void AddLegParts(const BodyMeasurements& m, const Layout& l, int side, GeneratedParts* parts) {
  const int o = side == 0 ? 0 : 4;
  const std::string prefix = side == 0 ? "left" : "right";
  ChainWeights leg;
  leg.origin = l.joint[kLeftUpperLeg + o];
  leg.axis = glm::vec3(0, -1, 0);
  leg.joints = {kLeftUpperLeg + o, kLeftLowerLeg + o, kLeftFoot + o};
  const float upperLeg = p::kUpperLegFraction * m.legLength;
  leg.starts = {0.0f, upperLeg, m.legLength};
  leg.bands = {0.0f, 0.8f * l.kneeRadius, 0.6f * l.ankleRadius};
  parts->Add(Limb(prefix + "UpperLeg", l.joint[kLeftUpperLeg + o], l.joint[kLeftLowerLeg + o],
                  m.upperLegRadius, m.upperLegRadius, l.kneeRadius, 14),
             leg, -1);
  parts->Add(Limb(prefix + "LowerLeg", l.joint[kLeftLowerLeg + o], l.joint[kLeftFoot + o],
                  l.kneeRadius, m.lowerLegRadius, l.ankleRadius, 14),
             leg, -1);
  AddFootPart(m, l, o, prefix, parts);
}

}  // namespace

Expected<Asset> GenerateCharacter(const BodyMeasurements& measurements,
                                  const GeneratorOptions& options) {
  Expected<BodyMeasurements> complete = CompleteMeasurements(measurements);
  if (!complete.ok()) return complete.status();
  if (options.hasColor) {
    for (int i = 0; i < 4; ++i)
      if (!std::isfinite(options.color[i]) || options.color[i] < 0.0f || options.color[i] > 1.0f)
        return Status::Error("character colour components must be in [0, 1]");
  }
  const BodyMeasurements& m = *complete;
  const Layout l = MakeLayout(m);

  Asset asset;
  asset.format = Format::kGltf;
  BuildSkeletonAndSkin(l, options, &asset);
  const int bodyNode = kJointCount;  // BuildSkeletonAndSkin's node holding the mesh

  GeneratedParts parts;
  AddTrunkParts(m, l, &parts);
  for (int side = 0; side < 2; ++side) AddArmParts(m, l, side, &parts);
  for (int side = 0; side < 2; ++side) AddLegParts(m, l, side, &parts);

  const glm::vec4 color = options.hasColor ? options.color : ColorFromName(options.name);
  for (size_t i = 0; i < parts.parts.size(); ++i) {
    MeshPrimitive prim = parts.parts[i].first.Build(parts.parts[i].second, parts.fixedJoint[i]);
    prim.node = bodyNode;
    prim.skin = 0;
    prim.baseColor = color;
    asset.meshes.push_back(std::move(prim));
  }
  return asset;
}

Status SkinPrimitive(const Asset& asset, const MeshPrimitive& primitive,
                     Span<const glm::mat4> jointGlobal, std::vector<glm::vec3>* positionsOut) {
  if (primitive.skin < 0 || primitive.skin >= static_cast<int>(asset.skins.size()))
    return Status::Error("SkinPrimitive: primitive '" + primitive.name + "' is not skinned");
  const Skin& skin = asset.skins[primitive.skin];
  if (jointGlobal.size() != static_cast<size_t>(asset.skeleton.jointCount()))
    return Status::Error("SkinPrimitive: jointGlobal has the wrong size");
  if (primitive.jointIndices.size() != primitive.positions.size() ||
      primitive.weights.size() != primitive.positions.size())
    return Status::Error("SkinPrimitive: primitive '" + primitive.name +
                         "' lacks joints or weights");
  positionsOut->resize(primitive.positions.size());
  for (size_t i = 0; i < primitive.positions.size(); ++i) {
    glm::vec3 sum(0.0f);
    const glm::vec4 p(primitive.positions[i], 1.0f);
    for (int k = 0; k < 4; ++k) {
      const float w = primitive.weights[i][k];
      if (w == 0.0f) continue;
      const size_t j = primitive.jointIndices[i][k];
      if (j >= skin.joints.size()) return Status::Error("SkinPrimitive: joint index out of range");
      const int node = skin.joints[j];
      if (node < 0 || node >= asset.skeleton.jointCount())
        return Status::Error("SkinPrimitive: skin joint out of range");
      sum += w * glm::vec3(jointGlobal[node] * (skin.inverseBindMatrices[j] * p));
    }
    (*positionsOut)[i] = sum;
  }
  return Status::Ok();
}

}  // namespace egomap
