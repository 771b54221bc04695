// Character generator and measurements: the generated skin is measured back and compared
// with the measurements it was built from.
#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "egomap/generator.h"
#include "egomap/measurements.h"
#include "egomap/skeleton.h"
#include "test_util.h"

namespace egomap {
namespace {

const MeshPrimitive* FindPart(const Asset& asset, const std::string& name) {
  for (const MeshPrimitive& m : asset.meshes)
    if (m.name == name) return &m;
  return nullptr;
}

glm::vec3 RestJoint(const Asset& asset, const std::string& name) {
  std::vector<glm::mat4> global(asset.skeleton.jointCount());
  EXPECT_OK(ComputeGlobalMatrices(asset.skeleton, asset.skeleton.restLocal, global));
  const int j = asset.skeleton.FindJoint(name);
  EXPECT_GE(j, 0) << name;
  return j >= 0 ? glm::vec3(global[j][3]) : glm::vec3(0.0f);
}

// Median distance to the segment axis of the part's vertices over the middle half of the segment.
float MedianRadius(const Asset& asset, const std::string& part, const std::string& from,
                   const std::string& to) {
  const MeshPrimitive* prim = FindPart(asset, part);
  EXPECT_NE(prim, nullptr) << part;
  if (prim == nullptr) return 0.0f;
  const glm::vec3 a = RestJoint(asset, from), b = RestJoint(asset, to);
  const float length = glm::length(b - a);
  const glm::vec3 axis = (b - a) / length;
  std::vector<float> d;
  for (const glm::vec3& p : prim->positions) {
    const float t = glm::dot(p - a, axis) / length;
    if (t < 0.25f || t > 0.75f) continue;
    d.push_back(glm::length((p - a) - axis * glm::dot(p - a, axis)));
  }
  EXPECT_GT(d.size(), 10u) << part;
  if (d.empty()) return 0.0f;
  std::sort(d.begin(), d.end());
  return d[d.size() / 2];
}

TEST(GeneratorMeasurements, ParsesWritesAndRoundTrips) {
  Expected<BodyMeasurements> m = ParseMeasurementsJson(
      R"({"height": 1.2, "armLength": 0.38, "upperArmRadius": 0.05, "lowerArmRadius": 0.04,
          "legLength": 0.48, "upperLegRadius": 0.06, "lowerLegRadius": 0.05,
          "bellyThickness": 0.17, "headSize": 0.2})");
  ASSERT_OK(m);
  EXPECT_FLOAT_EQ(m->height, 1.2f);
  EXPECT_FLOAT_EQ(m->headSize, 0.2f);
  EXPECT_EQ(m->shoulderWidth, 0.0f);  // optional, left to its default
  Expected<BodyMeasurements> again = ParseMeasurementsJson(WriteMeasurementsJson(*m));
  ASSERT_OK(again);
  EXPECT_FLOAT_EQ(again->armLength, 0.38f);
  EXPECT_FLOAT_EQ(again->headSize, 0.2f);
  EXPECT_EQ(again->hipWidth, 0.0f);
}

TEST(GeneratorMeasurements, CompletesWithDocumentedRatios) {
  BodyMeasurements m;  // performer defaults, every optional at 0
  Expected<BodyMeasurements> c = CompleteMeasurements(m);
  ASSERT_OK(c);
  EXPECT_NEAR(c->shoulderWidth, 0.21f * 1.75f, 1e-5f);
  EXPECT_NEAR(c->hipWidth, 0.10f * 1.75f, 1e-5f);
  EXPECT_NEAR(c->headSize, 0.13f * 1.75f, 1e-5f);
  EXPECT_NEAR(c->neckLength, 0.05f * 1.75f, 1e-5f);
  // The vertical chain adds up: ankle 0.039 H + legs + 0.02 H + torso + neck + 0.85 headSize.
  const float sum = 0.039f * 1.75f + c->legLength + 0.02f * 1.75f + c->torsoLength + c->neckLength +
                    0.85f * c->headSize;
  EXPECT_NEAR(sum, 1.75f, 1e-5f);
  EXPECT_NEAR(c->bellyWidth, std::max(0.16f * 1.75f, 1.15f * 0.22f), 1e-5f);
}

TEST(GeneratorMeasurements, RejectsBadInputNamingTheKey) {
  const std::string base =
      R"("height": 1.75, "armLength": 0.58, "upperArmRadius": 0.045, "lowerArmRadius": 0.035,
         "legLength": 0.84, "upperLegRadius": 0.075, "lowerLegRadius": 0.05)";
  struct Case {
    std::string json, mustMention;
  };
  const Case cases[] = {
      {"{" + base + R"(, "bellyThickness": 0.22, "wingSpan": 2})", "wingSpan"},
      {"{" + base + "}", "bellyThickness"},
      {"{" + base + R"(, "bellyThickness": "big"})", "bellyThickness"},
      {"{" + base + R"(, "bellyThickness": 0})", "bellyThickness"},
      {"{" + base + R"(, "bellyThickness": -0.2})", "bellyThickness"},
      {R"({"height": 1.75, "armLength": 0.58, "upperArmRadius": 0.045, "lowerArmRadius": 0.035,
           "legLength": 1.6, "upperLegRadius": 0.075, "lowerLegRadius": 0.05,
           "bellyThickness": 0.22})",
       "legLength"},
      {"{" + base + R"(, "bellyThickness": 0.22, "torsoLength": 0.3, "neckLength": 0.3})",
       "torsoLength"},
      {R"({"height": 1.75, "armLength": 0.58, "upperArmRadius": 0.2, "lowerArmRadius": 0.035,
           "legLength": 0.84, "upperLegRadius": 0.075, "lowerLegRadius": 0.05,
           "bellyThickness": 0.22})",
       "upperArmRadius"},
      {"[1, 2]", "object"},
      {"{not json", "JSON"},
  };
  for (const Case& c : cases) {
    Expected<BodyMeasurements> m = ParseMeasurementsJson(c.json);
    ASSERT_FALSE(m.ok()) << c.json;
    EXPECT_NE(m.message().find(c.mustMention), std::string::npos) << m.message();
  }
  // An arm longer than the body is allowed.
  Expected<BodyMeasurements> ok = ParseMeasurementsJson(
      R"({"height": 1.75, "armLength": 1.9, "upperArmRadius": 0.045, "lowerArmRadius": 0.035,
          "legLength": 0.84, "upperLegRadius": 0.075, "lowerLegRadius": 0.05,
          "bellyThickness": 0.22})");
  EXPECT_OK(ok);
}

void ExpectMatchesMeasurements(const std::string& name, const BodyMeasurements& given) {
  SCOPED_TRACE(name);
  Expected<Asset> asset = GenerateCharacter(given, GeneratorOptions{name});
  ASSERT_OK(asset);
  Expected<BodyMeasurements> m = CompleteMeasurements(given);
  ASSERT_OK(m);
  float minY = 1e9f, maxY = -1e9f;
  size_t triangles = 0;
  for (const MeshPrimitive& prim : asset->meshes) {
    triangles += prim.indices.size() / 3;
    for (const glm::vec3& p : prim.positions) {
      minY = std::min(minY, p.y);
      maxY = std::max(maxY, p.y);
    }
  }
  EXPECT_GT(triangles, 2000u);
  EXPECT_LT(triangles, 9000u);
  EXPECT_NEAR(minY, 0.0f, 1e-3f);  // feet on the floor
  EXPECT_NEAR(maxY - minY, m->height, 0.02f * m->height);
  for (const char* side : {"left", "right"}) {
    const std::string s = side;
    const float arm =
        glm::length(RestJoint(*asset, s + "Hand") - RestJoint(*asset, s + "UpperArm"));
    EXPECT_NEAR(arm, m->armLength, 0.02f * m->armLength);
    const float leg =
        glm::length(RestJoint(*asset, s + "Foot") - RestJoint(*asset, s + "UpperLeg"));
    EXPECT_NEAR(leg, m->legLength, 0.02f * m->legLength);
    EXPECT_NEAR(MedianRadius(*asset, s + "UpperArm", s + "UpperArm", s + "LowerArm"),
                m->upperArmRadius, 0.1f * m->upperArmRadius);
    EXPECT_NEAR(MedianRadius(*asset, s + "LowerArm", s + "LowerArm", s + "Hand"), m->lowerArmRadius,
                0.1f * m->lowerArmRadius);
    EXPECT_NEAR(MedianRadius(*asset, s + "UpperLeg", s + "UpperLeg", s + "LowerLeg"),
                m->upperLegRadius, 0.1f * m->upperLegRadius);
    EXPECT_NEAR(MedianRadius(*asset, s + "LowerLeg", s + "LowerLeg", s + "Foot"), m->lowerLegRadius,
                0.1f * m->lowerLegRadius);
  }
  // Belly thickness: front-to-back extent of the torso skin at the navel (the spine joint).
  const float navelY = RestJoint(*asset, "spine").y;
  const MeshPrimitive* torso = FindPart(*asset, "torso");
  ASSERT_NE(torso, nullptr);
  float minZ = 1e9f, maxZ = -1e9f;
  for (const glm::vec3& p : torso->positions) {
    if (std::fabs(p.y - navelY) > 0.01f) continue;
    minZ = std::min(minZ, p.z);
    maxZ = std::max(maxZ, p.z);
  }
  EXPECT_NEAR(maxZ - minZ, m->bellyThickness, 0.1f * m->bellyThickness);
  // The face is on the front: the nose is ahead of the head.
  const MeshPrimitive* head = FindPart(*asset, "head");
  const MeshPrimitive* nose = FindPart(*asset, "nose");
  ASSERT_NE(head, nullptr);
  ASSERT_NE(nose, nullptr);
  float headFront = -1e9f, noseFront = -1e9f, headBack = 1e9f;
  for (const glm::vec3& p : head->positions) {
    headFront = std::max(headFront, p.z);
    headBack = std::min(headBack, p.z);
  }
  for (const glm::vec3& p : nose->positions) noseFront = std::max(noseFront, p.z);
  EXPECT_GT(noseFront, headFront + 0.01f);
  EXPECT_GT(headFront, -headBack);
}

TEST(CharacterGenerator, DefaultPerformerMatchesItsMeasurements) {
  ExpectMatchesMeasurements("performer", BodyMeasurements());
}

TEST(CharacterGenerator, ShippedCharactersMatchTheirMeasurements) {
  const std::vector<ShippedCharacter> shipped = ShippedCharacters();
  EXPECT_GE(shipped.size(), 6u);
  for (const ShippedCharacter& c : shipped) ExpectMatchesMeasurements(c.name, c.measurements);
}

TEST(CharacterGenerator, TableOneCharactersUseTheAppendixValues) {
  std::map<std::string, BodyMeasurements> byName;
  for (const ShippedCharacter& c : ShippedCharacters()) byName[c.name] = c.measurements;
  ASSERT_EQ(byName.count("child"), 1u);
  ASSERT_EQ(byName.count("alien"), 1u);
  ASSERT_EQ(byName.count("woman"), 1u);
  // Appendix E, Table 1 (cm): C 120 38 5 4 48 6 5 17, A 152 42 3 2 66 5 2 27, W 168 51 5 4 80 8
  // 4 16.
  const float table[3][8] = {
      {120, 38, 5, 4, 48, 6, 5, 17}, {152, 42, 3, 2, 66, 5, 2, 27}, {168, 51, 5, 4, 80, 8, 4, 16}};
  const char* names[3] = {"child", "alien", "woman"};
  for (int i = 0; i < 3; ++i) {
    const BodyMeasurements& m = byName[names[i]];
    const float got[8] = {m.height,    m.armLength,      m.upperArmRadius, m.lowerArmRadius,
                          m.legLength, m.upperLegRadius, m.lowerLegRadius, m.bellyThickness};
    for (int k = 0; k < 8; ++k) EXPECT_NEAR(got[k], table[i][k] / 100.0f, 1e-6f) << names[i] << k;
  }
}

TEST(CharacterGenerator, PartsAreClosedOutwardAndSkinned) {
  Expected<Asset> asset = GenerateCharacter(BodyMeasurements(), GeneratorOptions{"performer"});
  ASSERT_OK(asset);
  ASSERT_EQ(asset->skins.size(), 1u);
  EXPECT_OK(asset->skeleton.Validate());
  const char* required[] = {"hips",          "spine",     "chest",         "upperChest",
                            "neck",          "head",      "leftShoulder",  "leftUpperArm",
                            "leftLowerArm",  "leftHand",  "rightShoulder", "rightUpperArm",
                            "rightLowerArm", "rightHand", "leftUpperLeg",  "leftLowerLeg",
                            "leftFoot",      "leftToes",  "rightUpperLeg", "rightLowerLeg",
                            "rightFoot",     "rightToes"};
  for (const char* n : required) EXPECT_GE(asset->skeleton.FindJoint(n), 0) << n;
  int blended = 0;
  for (const MeshPrimitive& prim : asset->meshes) {
    SCOPED_TRACE(prim.name);
    // Closed: every undirected edge is used by exactly two triangles, once in each direction.
    std::map<std::pair<uint32_t, uint32_t>, int> directed;
    for (size_t t = 0; t < prim.indices.size(); t += 3)
      for (int e = 0; e < 3; ++e) directed[{prim.indices[t + e], prim.indices[t + (e + 1) % 3]}]++;
    for (const auto& kv : directed) {
      EXPECT_EQ(kv.second, 1);
      EXPECT_EQ(directed.count({kv.first.second, kv.first.first}), 1u);
    }
    // Outward: positive enclosed volume (divergence theorem).
    double volume = 0.0;
    for (size_t t = 0; t < prim.indices.size(); t += 3) {
      const glm::dvec3 a(prim.positions[prim.indices[t]]), b(prim.positions[prim.indices[t + 1]]),
          c(prim.positions[prim.indices[t + 2]]);
      volume += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
    EXPECT_GT(volume, 1e-6);
    ASSERT_EQ(prim.weights.size(), prim.positions.size());
    ASSERT_EQ(prim.normals.size(), prim.positions.size());
    for (size_t i = 0; i < prim.weights.size(); ++i) {
      const glm::vec4 w = prim.weights[i];
      EXPECT_NEAR(w.x + w.y + w.z + w.w, 1.0f, 1e-5f);
      if (w.y > 0.05f) ++blended;
    }
  }
  EXPECT_GT(blended, 200);  // vertices near joints blend two bones
}

TEST(CharacterGenerator, IsDeterministicAndColoursByName) {
  Expected<Asset> a = GenerateCharacter(BodyMeasurements(), GeneratorOptions{"x"});
  Expected<Asset> b = GenerateCharacter(BodyMeasurements(), GeneratorOptions{"x"});
  Expected<Asset> c = GenerateCharacter(BodyMeasurements(), GeneratorOptions{"y"});
  ASSERT_OK(a);
  ASSERT_OK(b);
  ASSERT_OK(c);
  ASSERT_EQ(a->meshes.size(), b->meshes.size());
  for (size_t i = 0; i < a->meshes.size(); ++i) {
    EXPECT_EQ(a->meshes[i].positions, b->meshes[i].positions);
    EXPECT_EQ(a->meshes[i].weights, b->meshes[i].weights);
  }
  EXPECT_NE(a->meshes[0].baseColor, c->meshes[0].baseColor);
  GeneratorOptions given{"x", true, glm::vec4(0.1f, 0.2f, 0.3f, 1.0f)};
  Expected<Asset> d = GenerateCharacter(BodyMeasurements(), given);
  ASSERT_OK(d);
  EXPECT_EQ(d->meshes[0].baseColor, given.color);
}

}  // namespace
}  // namespace egomap
