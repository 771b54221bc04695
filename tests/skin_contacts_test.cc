// Contact measured on the skin (core/include/egomap/skin_contacts.h): hand-computed gaps and
// depths on cubes and a sphere, the skinning and part split of a generated character, and the
// invariant that a character measured against itself changes no gap.
#include "egomap/skin_contacts.h"

#include <gtest/gtest.h>

#include <cmath>

#include "egomap/generator.h"
#include "engine/geometry.h"
#include "egomap/io.h"
#include "test_util.h"

namespace egomap {
namespace {

constexpr int kHand = Index(BodyPart::kLeftHand);
constexpr int kHead = Index(BodyPart::kHead);

// An axis-aligned box [lo, hi] as 8 vertices and 12 outward triangles of `part`.
void AddBox(const glm::vec3& lo, const glm::vec3& hi, int part, PartMesh* mesh,
            std::vector<glm::vec3>* positions) {
  const uint32_t base = static_cast<uint32_t>(positions->size());
  for (int i = 0; i < 8; ++i) {
    positions->push_back(glm::vec3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z));
    mesh->vertexPart.push_back(static_cast<uint8_t>(part));
  }
  // Faces as corner quads (a, b, c, d) counter-clockwise seen from outside.
  const int faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& f : faces)
    for (int k : {f[0], f[1], f[2], f[0], f[2], f[3]}) mesh->triangles.push_back(base + k);
}

// A UV sphere of `part`, poles on the y axis (`rings` latitude rings, `around` per ring).
void AddSphere(const glm::vec3& centre, float radius, int part, PartMesh* mesh,
               std::vector<glm::vec3>* positions, int rings = 8, int around = 16) {
  const uint32_t base = static_cast<uint32_t>(positions->size());
  positions->push_back(centre + glm::vec3(0, radius, 0));
  for (int r = 1; r <= rings; ++r) {
    const float polar = 3.14159265f * r / (rings + 1);
    for (int i = 0; i < around; ++i) {
      const float phi = 6.2831853f * i / around;
      positions->push_back(centre + radius * glm::vec3(std::sin(polar) * std::cos(phi),
                                                       std::cos(polar),
                                                       -std::sin(polar) * std::sin(phi)));
    }
  }
  positions->push_back(centre - glm::vec3(0, radius, 0));
  for (size_t i = base; i < positions->size(); ++i) mesh->vertexPart.push_back(part);
  auto ring = [&](int r, int i) { return base + 1 + (r - 1) * around + (i % around); };
  const uint32_t south = static_cast<uint32_t>(positions->size() - 1);
  for (int i = 0; i < around; ++i) {
    mesh->triangles.insert(mesh->triangles.end(), {base, ring(1, i), ring(1, i + 1)});
    for (int r = 1; r < rings; ++r)
      mesh->triangles.insert(mesh->triangles.end(), {ring(r, i), ring(r + 1, i), ring(r + 1, i + 1),
                                                     ring(r, i), ring(r + 1, i + 1), ring(r, i + 1)});
    mesh->triangles.insert(mesh->triangles.end(), {south, ring(rings, i + 1), ring(rings, i)});
  }
}

PosedPartMesh Pose(const PartMesh& mesh, const std::vector<glm::vec3>& positions) {
  PosedPartMesh posed;
  ResizePosedPartMesh(mesh, &posed);
  posed.positionWorld = positions;
  FinishPosedPartMesh(mesh, &posed);
  return posed;
}

PartPairDistance Boxes(const glm::vec3& loB, const glm::vec3& hiB) {
  PartMesh mesh;
  std::vector<glm::vec3> x;
  AddBox(glm::vec3(0), glm::vec3(1), kHand, &mesh, &x);
  AddBox(loB, hiB, kHead, &mesh, &x);
  IndexPartMesh(&mesh);
  return MeasurePartPair(mesh, Pose(mesh, x), kHand, kHead);
}

TEST(SkinContacts, BoxGapIsTheFaceDistance) {
  // The unit cube's face x = 1 faces the other box's face x = 1.5: gap 0.5 (its corners are
  // sqrt(3) / 2 = 0.866 from the cube).
  const PartPairDistance d = Boxes(glm::vec3(1.5f, -0.5f, -0.5f), glm::vec3(2.5f, 1.5f, 1.5f));
  EXPECT_NEAR(d.gap, 0.5f, 1e-6f);
  EXPECT_EQ(d.depth, 0.0f);
}

TEST(SkinContacts, BoxDepthIsTheDeepestVertex) {
  // The cube's corners at x = 1 are 0.3 inside the box starting at x = 0.7 (0.5 from its y and
  // z faces); none of the box's corners is inside the cube.
  const PartPairDistance d = Boxes(glm::vec3(0.7f, -0.5f, -0.5f), glm::vec3(1.7f, 1.5f, 1.5f));
  EXPECT_EQ(d.gap, 0.0f);
  EXPECT_NEAR(d.depth, 0.3f, 1e-6f);
  // The nearest face decides: the corners (1, 1, 0) and (1, 1, 1) are 0.2 above the face y = 0.8,
  // 0.5 from x = 1.5 and 0.8 from x = 0.2.
  const PartPairDistance e = Boxes(glm::vec3(0.2f, 0.8f, -0.5f), glm::vec3(1.5f, 2.0f, 1.5f));
  EXPECT_NEAR(e.depth, 0.2f, 1e-6f);
}

TEST(SkinContacts, OpenPartsStillHaveAnInside) {
  // The box without its far face (x = 1.7): an open mesh, as a part cut from a skin is. The
  // cube's corners near x = 0.7 are still inside by the nearest surface's normal.
  PartMesh mesh;
  std::vector<glm::vec3> x;
  AddBox(glm::vec3(0), glm::vec3(1), kHand, &mesh, &x);
  AddBox(glm::vec3(0.7f, -0.5f, -0.5f), glm::vec3(1.7f, 1.5f, 1.5f), kHead, &mesh, &x);
  mesh.triangles.erase(mesh.triangles.begin() + 36 + 6, mesh.triangles.begin() + 36 + 12);
  IndexPartMesh(&mesh);
  const PartPairDistance d = MeasurePartPair(mesh, Pose(mesh, x), kHand, kHead);
  EXPECT_NEAR(d.depth, 0.3f, 1e-6f);
}

// A probe: one point of `part` (a zero-area triangle), measured against a unit UV sphere (8 rings,
// 16 around: facets pi/9 high and pi/8 wide).
PartPairDistance ProbeSphere(const glm::vec3& probe, float cutoff = 1e30f) {
  PartMesh mesh;
  std::vector<glm::vec3> x;
  AddSphere(glm::vec3(0), 1.0f, kHead, &mesh, &x);
  const uint32_t base = static_cast<uint32_t>(x.size());
  for (int k = 0; k < 3; ++k) {
    x.push_back(probe);
    mesh.vertexPart.push_back(kHand);
    mesh.triangles.push_back(base + k);
  }
  IndexPartMesh(&mesh);
  return MeasurePartPair(mesh, Pose(mesh, x), kHand, kHead, cutoff);
}

TEST(SkinContacts, SphereGapAboveThePole) {
  // 0.25 above the pole on its axis: the pole vertex is the nearest point (the facets slope away).
  const PartPairDistance d = ProbeSphere(glm::vec3(0, 1.25f, 0));
  EXPECT_NEAR(d.gap, 0.25f, 1e-6f);
  EXPECT_EQ(d.depth, 0.0f);
  // A cutoff below the parts' box distance (0.25) skips the search and reports that distance.
  EXPECT_NEAR(ProbeSphere(glm::vec3(0, 1.25f, 0), 0.1f).gap, 0.25f, 1e-6f);
}

TEST(SkinContacts, SphereDepthBelowThePoleAndAtTheCentre) {
  const float pi = 3.14159265f, theta = pi / 9, alpha = pi / 16;
  // delta below the pole: the distance to a pole fan's plane. In the plane of the pole axis and
  // the fan's mid-longitude, the fan runs from (0, 1) to (sin theta cos alpha, cos theta).
  const float delta = 0.01f;
  const float fan = delta * std::sin(theta) * std::cos(alpha) /
                    std::sqrt((1 - std::cos(theta)) * (1 - std::cos(theta)) +
                              std::sin(theta) * std::sin(theta) * std::cos(alpha) * std::cos(alpha));
  const PartPairDistance d = ProbeSphere(glm::vec3(0, 1 - delta, 0));
  EXPECT_EQ(d.gap, 0.0f);
  EXPECT_NEAR(d.depth, fan, 1e-6f);
  // At the centre: the nearest facets are the band across the equator (every other band's plane
  // is farther), at cos(alpha) cos(theta / 2).
  EXPECT_NEAR(ProbeSphere(glm::vec3(0)).depth, std::cos(alpha) * std::cos(theta / 2), 1e-6f);
}

TEST(SkinContacts, PairsAreEffectorsAgainstOtherLimbsAndTheTrunk) {
  const PartPairList& pairs = ContactPartPairs();
  // 6 effectors (hands, forearms, feet) x 14 parts off their own limb, minus the 13 pairs of two
  // effectors counted twice (4 between the arms, 8 arm-foot, 1 foot-foot).
  EXPECT_EQ(pairs.count, 6 * 14 - 13);
  for (int k = 0; k < pairs.count; ++k) EXPECT_NE(pairs.pairs[k].effector, pairs.pairs[k].body);
}

TEST(SkinContacts, AccumulatorCountsKeptFloatingAndSinkingPerPair) {
  // Three contacts of one pair, hand-made: kept, floating (gap 2 % H > 1.5 %), sinking (1.5 cm
  // deeper than the source's 0.5 cm, beyond the 1 cm allowed).
  const PartPair pair = ContactPartPairs().pairs[3];
  SkinContactFrame frame;
  frame.sourceHeight = 1.0f;
  frame.count = frame.measured = 3;
  for (int k = 0; k < 3; ++k) {
    frame.contacts[k].pair = pair;
    frame.contacts[k].measured = true;
  }
  frame.contacts[0].kept = true;
  frame.contacts[0].targetGapShare = 0.01f;
  frame.contacts[1].targetGapShare = 0.02f;
  frame.contacts[2].sourceDepth = 0.005f;
  frame.contacts[2].targetDepth = 0.02f;
  frame.kept = 1;
  SkinContactAccumulator accumulator;
  accumulator.Add(frame);
  const SkinContactSummary s = accumulator.Summary();
  EXPECT_EQ(s.measured, 3);
  EXPECT_EQ(s.kept, 1);
  EXPECT_NEAR(s.keptFraction, 1.0f / 3, 1e-6f);
  EXPECT_NEAR(s.meanGapShare, 0.01f, 1e-6f);  // (0.01 + 0.02 + 0) / 3
  EXPECT_NEAR(s.maxExtraDepth, 0.015f, 1e-6f);
  const SkinPairSummary& p = s.pairs[3];
  EXPECT_EQ(p.measured, 3);
  EXPECT_EQ(p.kept, 1);
  EXPECT_EQ(p.floating, 1);
  EXPECT_EQ(p.sinking, 1);
  EXPECT_NEAR(p.maxGapShare, 0.02f, 1e-6f);
  EXPECT_EQ(ContactPartPairIndex(pair), 3);
  EXPECT_EQ(ContactPartPairIndex(PartPair{0, 0}), -1);
  // No spot given: no share.
  EXPECT_EQ(p.sinkingSurfaceShare, 0.0f);
  EXPECT_EQ(p.floatingMappingShare, 0.0f);
}

TEST(SkinContacts, AccumulatorSplitsTheMissesIntoSurfaceAndMappingShares) {
  // Source 1.6 m, target 2 m. The sinking miss: the target's skin 3 cm outside its crude element
  // at the spot (1.5 % H), the source's 0.8 cm (0.5 %): surface share +1 %; the target's hand
  // 1 cm inside the crude element (-0.5 %), the source's 1.6 cm outside (+1 %): mapping +1.5 %.
  // The floating miss: the target's hand 6 cm outside (3 %): mapping -2 %.
  const PartPair pair = ContactPartPairs().pairs[5];
  SkinContactFrame frame;
  frame.sourceHeight = 1.6f;
  frame.targetHeight = 2.0f;
  frame.count = frame.measured = 2;
  for (int k = 0; k < 2; ++k) {
    SkinContact& c = frame.contacts[k];
    c.pair = pair;
    c.measured = true;
    c.sourceSpot = ContactSpot{0.008f, 0.016f};
  }
  frame.contacts[0].targetDepth = 0.02f;
  frame.contacts[0].targetSpot = ContactSpot{0.03f, -0.01f};
  frame.contacts[1].targetGapShare = 0.03f;
  frame.contacts[1].targetSpot = ContactSpot{0.01f, 0.06f};
  SkinContactOptions options;
  options.contactSpots = true;
  SkinContactAccumulator accumulator(options);
  accumulator.Add(frame);
  const SkinContactSummary summary = accumulator.Summary();
  EXPECT_TRUE(summary.contactSpots);
  const SkinPairSummary& p = summary.pairs[5];
  EXPECT_EQ(p.sinking, 1);
  EXPECT_EQ(p.floating, 1);
  EXPECT_NEAR(p.sinkingSurfaceShare, 0.01f, 1e-6f);
  EXPECT_NEAR(p.sinkingMappingShare, 0.015f, 1e-6f);
  EXPECT_NEAR(p.floatingSurfaceShare, 0.0f, 1e-6f);  // 0.5 % on both
  EXPECT_NEAR(p.floatingMappingShare, -0.02f, 1e-6f);
}

TEST(SkinContacts, CrudeCapsulesAreTessellatedOnTheirSurface) {
  // A posed crude surface made by hand: capsule s runs from (s, 0, 0) to (s, 0.3, 0.1), radius
  // 0.02 (s + 1); the hands' rotation is the identity, so each mitten runs up +Y from its wrist.
  PosedSurface surface{};
  HumanoidPose pose{};
  for (auto& q : pose.rotationWorld) q = glm::quat(1, 0, 0, 0);
  for (int v = 0; v < kTrunkVertexCount; ++v) surface.verticesWorld[v] = glm::vec3(0, -1, v);
  for (int c = 0; c < kLimbSegmentCount; ++c) {
    surface.capsules[c].startWorld = glm::vec3(c, 0, 0);
    surface.capsules[c].endWorld = glm::vec3(c, 0.3f, 0.1f);
    surface.capsules[c].radius = 0.02f * (c + 1);
  }
  PosedPartMesh posed;
  const float height = 1.5f;
  PoseCrudePartMesh(surface, pose, height, &posed);
  const PartMesh& mesh = CrudePartMesh();
  ASSERT_EQ(static_cast<int>(posed.positionWorld.size()), mesh.vertexCount());
  auto check = [&](int part, const glm::vec3& a, const glm::vec3& b, float r) {
    ASSERT_FALSE(mesh.partVertices[part].empty()) << part;
    for (uint32_t v : mesh.partVertices[part]) {
      const glm::vec3 p = posed.positionWorld[v];
      const glm::vec3 q = ClosestPointOnSegment(p, a, b).point;
      EXPECT_NEAR(glm::length(p - q), r, 1e-5f) << BodyPartName(static_cast<BodyPart>(part));
      EXPECT_GT(glm::dot(posed.normalWorld[v], p - q), 0.0f);  // outward
    }
  };
  check(Index(BodyPart::kLeftUpperArm), glm::vec3(0, 0, 0), glm::vec3(0, 0.3f, 0.1f), 0.02f);
  check(Index(BodyPart::kRightLowerLeg), glm::vec3(7, 0, 0), glm::vec3(7, 0.3f, 0.1f), 0.16f);
  // The left hand: from the forearm's end, 0.108 H to the fingertip including its end caps.
  const float r = 0.04f, length = 0.108f * height - 2 * r;
  check(Index(BodyPart::kLeftHand), glm::vec3(1, 0.3f, 0.1f), glm::vec3(1, 0.3f + length, 0.1f), r);
  // The left foot: a sphere at the shank's end.
  check(Index(BodyPart::kLeftFoot), glm::vec3(5, 0.3f, 0.1f), glm::vec3(5, 0.3f, 0.1f), 0.12f);
}

class SkinContactsOnCharacters : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    for (const ShippedCharacter& c : ShippedCharacters())
      if (c.name == "performer") {
        auto asset = GenerateCharacter(c.measurements, GeneratorOptions{c.name});
        ASSERT_TRUE(asset.ok()) << asset.message();
        performer_ = new Asset(*asset);
      }
    ASSERT_NE(performer_, nullptr);
    auto motions = GenerateMotions(*performer_);
    ASSERT_TRUE(motions.ok()) << motions.message();
    motions_ = new std::vector<GeneratedMotion>(*motions);
  }
  static void TearDownTestSuite() {
    delete performer_;
    delete motions_;
  }
  static Asset* performer_;
  static std::vector<GeneratedMotion>* motions_;
};
Asset* SkinContactsOnCharacters::performer_ = nullptr;
std::vector<GeneratedMotion>* SkinContactsOnCharacters::motions_ = nullptr;

TEST_F(SkinContactsOnCharacters, SkinningAtTheBindPoseGivesTheMeshBack) {
  auto character = BuildCharacter(*performer_, {});
  ASSERT_TRUE(character.ok()) << character.message();
  auto model = BuildSkinModel(*performer_, &*character);
  ASSERT_TRUE(model.ok()) << model.message();
  std::vector<glm::mat4> global(character->skeleton.jointCount()), skinning;
  ASSERT_OK(ComputeGlobalMatrices(character->skeleton, character->restLocal, global));
  std::vector<glm::vec3> posed;
  SkinPositions(*model, global, &skinning, &posed);
  ASSERT_EQ(posed.size(), model->bindPosition.size());
  float worst = 0.0f;
  for (size_t i = 0; i < posed.size(); ++i)
    worst = std::max(worst, glm::length(posed[i] - model->bindPosition[i]));
  EXPECT_LT(worst, 1e-5f);
  // The head and nose are rigid on the head (docs/generator.md): all theirs is head. Every part
  // has skin.
  size_t offset = 0;
  for (const MeshPrimitive& prim : performer_->meshes) {
    if (prim.name == "head" || prim.name == "nose") {
      for (size_t i = 0; i < prim.positions.size(); ++i)
        EXPECT_EQ(model->mesh.vertexPart[offset + i], kHead) << prim.name;
    }
    offset += prim.positions.size();
  }
  for (int part = 0; part < kBodyPartCount; ++part)
    EXPECT_FALSE(model->mesh.partTriangles[part].empty())
        << BodyPartName(static_cast<BodyPart>(part));
}

// The canonical parts a generator primitive lies on ("torso" spans three).
bool PrimitiveOnPart(const std::string& primitive, int part) {
  const std::string name = BodyPartName(static_cast<BodyPart>(part));
  if (primitive == "torso")
    return name == "chest" || name == "abdomen" || name == "pelvis";
  if (primitive == "nose") return name == "head";
  return primitive == name;
}

TEST_F(SkinContactsOnCharacters, TheSourceMeasuredAgainstItselfChangesNoGap) {
  auto character = BuildCharacter(*performer_, {});
  ASSERT_TRUE(character.ok()) << character.message();
  auto source = ContactSurface::Create(*character, performer_);
  auto target = ContactSurface::Create(*character, performer_);
  ASSERT_TRUE(source.ok() && target.ok());
  EXPECT_TRUE(source->isSkin());
  std::vector<Transform> local(character->skeleton.jointCount());
  int contacts = 0;
  for (const GeneratedMotion& m : *motions_) {
    for (const AuthoredContact& c : m.contacts) {
      ASSERT_OK(SampleClip(character->skeleton, m.clip, c.frame / 30.0f, local));
      ASSERT_OK(source->Pose(local));
      ASSERT_OK(target->Pose(local));
      SkinContactFrame frame;
      FindSourceContacts(*source, {}, &frame);
      MeasureTargetContacts(*target, {}, &frame);
      for (int k = 0; k < frame.count; ++k) {
        EXPECT_EQ(frame.contacts[k].gapChange, 0.0f);
        EXPECT_EQ(frame.contacts[k].targetDepth, frame.contacts[k].sourceDepth);
        EXPECT_TRUE(frame.contacts[k].kept);
      }
      EXPECT_EQ(frame.kept, frame.count);
      contacts += frame.count;
      // The authored contact itself (a hand part on a body part of the authoring solver) is
      // among the skin contacts found when it names one hand and one other part.
      if (c.effectorParts.size() == 1 && c.bodyParts.size() == 1) {
        bool found = false;
        for (int k = 0; k < frame.count; ++k) {
          const SkinContact& s = frame.contacts[k];
          const int e = s.pair.effector, b = s.pair.body;
          found = found ||
                  (PrimitiveOnPart(c.effectorParts[0], e) && PrimitiveOnPart(c.bodyParts[0], b)) ||
                  (PrimitiveOnPart(c.effectorParts[0], b) && PrimitiveOnPart(c.bodyParts[0], e));
        }
        EXPECT_TRUE(found) << m.name << " frame " << c.frame << ": " << c.effectorParts[0]
                           << " on " << c.bodyParts[0];
      }
    }
  }
  EXPECT_GT(contacts, 0);
}

TEST_F(SkinContactsOnCharacters, ContactSpotIsWhereTheCrudeSurfaceLiesAgainstTheSkin) {
  // The same skin and poses on two characters whose crude surfaces differ by hand: the target's
  // right upper arm capsule 1 cm thinner.
  // At a contact on the right upper arm, both spot distances grow by exactly 1 cm (a capsule's
  // signed distance is |p - c| - r); on parts that are not the changed elements nothing changes;
  // against a hand (no crude element) both are 0.
  auto source = BuildCharacter(*performer_, {});
  ASSERT_TRUE(source.ok()) << source.message();
  Character target = *source;
  target.surface.capsuleRadius[Index(LimbSegment::kRightUpperArm)] -= 0.01f;
  auto sourceSurface = ContactSurface::Create(*source, performer_);
  auto targetSurface = ContactSurface::Create(target, performer_);
  ASSERT_TRUE(sourceSurface.ok() && targetSurface.ok());
  std::vector<Transform> local(source->skeleton.jointCount());
  int onArm = 0, elsewhere = 0, onHand = 0;
  for (const GeneratedMotion& m : *motions_) {
    for (const AuthoredContact& c : m.contacts) {
      ASSERT_OK(SampleClip(source->skeleton, m.clip, c.frame / 30.0f, local));
      ASSERT_OK(sourceSurface->Pose(local));
      ASSERT_OK(targetSurface->Pose(local));
      SkinContactFrame frame;
      SkinContactOptions options;
      options.contactSpots = true;
      // Off by default (the per-frame readouts): no spot measured.
      FindSourceContacts(*sourceSurface, {}, &frame);
      for (int k = 0; k < frame.count; ++k)
        EXPECT_EQ(frame.contacts[k].sourceSpot.skinOutsideCrude, 0.0f);
      FindSourceContacts(*sourceSurface, options, &frame);
      for (int k = 0; k < frame.count; ++k) {
        const SkinContact& s = frame.contacts[k];
        const ContactSpot t = MeasureContactSpot(*targetSurface, s.pair);
        const BodyPart body = static_cast<BodyPart>(s.pair.body);
        const std::string what = m.name + " " + BodyPartName(body);
        ASSERT_TRUE(std::isfinite(s.sourceSpot.skinOutsideCrude)) << what;
        if (body == BodyPart::kRightUpperArm) {
          EXPECT_NEAR(t.skinOutsideCrude - s.sourceSpot.skinOutsideCrude, 0.01f, 1e-5f) << what;
          EXPECT_NEAR(t.effectorOutsideCrude - s.sourceSpot.effectorOutsideCrude, 0.01f, 1e-5f)
              << what;
          // A contact: the effector within 1 cm of the skin, the skin near its capsule.
          EXPECT_LT(std::fabs(s.sourceSpot.skinOutsideCrude), 0.03f) << what;
          ++onArm;
        } else if (body == BodyPart::kLeftHand || body == BodyPart::kRightHand) {
          EXPECT_EQ(s.sourceSpot.skinOutsideCrude, 0.0f) << what;
          EXPECT_EQ(s.sourceSpot.effectorOutsideCrude, 0.0f) << what;
          ++onHand;
        } else {
          EXPECT_EQ(t.skinOutsideCrude, s.sourceSpot.skinOutsideCrude) << what;
          EXPECT_EQ(t.effectorOutsideCrude, s.sourceSpot.effectorOutsideCrude) << what;
          ++elsewhere;
        }
      }
    }
  }
  EXPECT_GT(onArm, 0);
  EXPECT_GT(onHand, 0);
  EXPECT_GT(elsewhere, 0);
}

}  // namespace
}  // namespace egomap
