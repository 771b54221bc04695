// Body surface approximation: limb segments, the trunk/head topology, posing, calibration JSON.
#include "egomap/body_surface.h"
#include "egomap/io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <utility>

#include "engine/calibration.h"
#include "engine/geometry.h"
#include "test_util.h"
#include "tpose_character.h"

namespace egomap {
namespace {

void ExpectVec(const glm::vec3& actual, const glm::vec3& expected, float tol) {
  EXPECT_NEAR(actual.x, expected.x, tol);
  EXPECT_NEAR(actual.y, expected.y, tol);
  EXPECT_NEAR(actual.z, expected.z, tol);
}

// Same rotation (q and -q are equal).
void ExpectRotation(const glm::quat& actual, const glm::quat& expected, float tol) {
  EXPECT_GT(std::fabs(glm::dot(actual, expected)), 1.0f - tol);
}

int V(const char* name) {
  const int v = FindTrunkVertex(name);
  EXPECT_GE(v, 0) << name;
  return v;
}

BodySurfaceCalibration AdultCalibration() {
  const Character c = test::TPoseCharacter();
  BodyMeasurements m;  // the 1.75 m adult defaults
  m.height = c.height;
  Expected<BodySurfaceCalibration> cal = CalibrateFromMeasurements(c, m);
  EXPECT_TRUE(cal.ok()) << cal.message();
  return *cal;
}

PosedSurface PoseAdult() {
  PosedSurface posed;
  PoseBodySurface(AdultCalibration(), test::TPosePose(), &posed);
  return posed;
}

// ---------------------------------------------------------------------------------------------

TEST(BodySurfaceLimbs, SegmentsLimbsAndBones) {
  EXPECT_STREQ(LimbSegmentName(LimbSegment::kLeftUpperArm), "leftUpperArm");
  EXPECT_STREQ(LimbSegmentName(LimbSegment::kRightLowerLeg), "rightLowerLeg");
  EXPECT_STREQ(LimbSegmentName(LimbSegment::kCount), "unknown");
  EXPECT_EQ(LimbOf(LimbSegment::kRightLowerArm), Limb::kRightArm);
  EXPECT_EQ(LimbOf(LimbSegment::kLeftUpperLeg), Limb::kLeftLeg);
  EXPECT_EQ(UpperSegment(Limb::kRightLeg), LimbSegment::kRightUpperLeg);
  EXPECT_EQ(LowerSegment(Limb::kLeftArm), LimbSegment::kLeftLowerArm);
  EXPECT_EQ(LimbRootBone(Limb::kRightArm), HumanBone::kRightUpperArm);
  EXPECT_EQ(LimbMidBone(Limb::kLeftLeg), HumanBone::kLeftLowerLeg);
  EXPECT_EQ(LimbEndBone(Limb::kRightLeg), HumanBone::kRightFoot);
  EXPECT_EQ(SegmentStartBone(LimbSegment::kLeftLowerArm), HumanBone::kLeftLowerArm);
  EXPECT_EQ(SegmentEndBone(LimbSegment::kLeftLowerArm), HumanBone::kLeftHand);
  EXPECT_EQ(SegmentStartBone(LimbSegment::kRightUpperLeg), HumanBone::kRightUpperLeg);
  EXPECT_EQ(SegmentEndBone(LimbSegment::kRightUpperLeg), HumanBone::kRightLowerLeg);
  EXPECT_EQ(MirroredSegment(LimbSegment::kLeftUpperArm), LimbSegment::kRightUpperArm);
  EXPECT_EQ(MirroredSegment(LimbSegment::kRightLowerLeg), LimbSegment::kLeftLowerLeg);
  for (int s = 0; s < kLimbSegmentCount; ++s) {
    const LimbSegment seg = static_cast<LimbSegment>(s);
    const Limb limb = LimbOf(seg);
    EXPECT_TRUE(seg == UpperSegment(limb) || seg == LowerSegment(limb));
    // The segment's start bone is the segment's own name.
    EXPECT_STREQ(LimbSegmentName(seg), HumanBoneName(SegmentStartBone(seg)));
    EXPECT_EQ(MirroredSegment(MirroredSegment(seg)), seg);
    EXPECT_EQ(RequiredParent(SegmentEndBone(seg)), SegmentStartBone(seg));
  }
}

TEST(BodySurfaceTopology, CountsNamesAnchors) {
  const TrunkTopology& t = GetTrunkTopology();
  EXPECT_GE(kTrunkTriangleCount, 30);
  EXPECT_LE(kTrunkTriangleCount, 60);
  std::set<std::string> names;
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    EXPECT_TRUE(names.insert(t.vertexName[v]).second) << "duplicate " << t.vertexName[v];
    const HumanBone b = t.vertexAnchor[v];
    EXPECT_TRUE(b == HumanBone::kHips || b == HumanBone::kSpine || b == HumanBone::kChest ||
                b == HumanBone::kNeck || b == HumanBone::kHead)
        << t.vertexName[v];
    EXPECT_TRUE(IsRequired(b));
    EXPECT_EQ(FindTrunkVertex(t.vertexName[v]), v);
  }
  EXPECT_EQ(FindTrunkVertex("nose"), -1);
  for (int i = 0; i < kTrunkTriangleCount; ++i) {
    const auto& tri = t.triangles[i];
    EXPECT_TRUE(tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2]) << i;
    // The anchor is the bone of at least two of the vertices (no triangle spans three bones).
    int same = 0;
    for (int k = 0; k < 3; ++k) same += t.vertexAnchor[tri[k]] == t.triangleAnchor[i];
    EXPECT_GE(same, 2) << "triangle " << i;
  }
  EXPECT_EQ(t.vertexAnchor[V("mouth")], HumanBone::kHead);
  EXPECT_EQ(t.vertexAnchor[V("navel")], HumanBone::kSpine);
}

TEST(BodySurfaceTopology, ClosedAndConsistentlyOriented) {
  // Every directed edge appears once and its reverse once: a closed, oriented 2-manifold.
  const TrunkTopology& t = GetTrunkTopology();
  std::map<std::pair<int, int>, int> directed;
  for (const auto& tri : t.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{tri[k], tri[(k + 1) % 3]}];
  for (const auto& [edge, count] : directed) {
    EXPECT_EQ(count, 1) << t.vertexName[edge.first] << "-" << t.vertexName[edge.second];
    EXPECT_EQ(directed.count({edge.second, edge.first}), 1u)
        << "boundary edge " << t.vertexName[edge.first] << "-" << t.vertexName[edge.second];
  }
  // Euler characteristic of a sphere.
  EXPECT_EQ(kTrunkVertexCount - static_cast<int>(directed.size()) / 2 + kTrunkTriangleCount, 2);
}

TEST(BodySurfaceTopology, MirrorSymmetric) {
  const TrunkTopology& t = GetTrunkTopology();
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    const int m = MirroredTrunkVertex(v);
    ASSERT_GE(m, 0);
    EXPECT_EQ(MirroredTrunkVertex(m), v);
    EXPECT_EQ(t.vertexAnchor[m], t.vertexAnchor[v]);
    std::string name = t.vertexName[v], mirrored = t.vertexName[m];
    if (name.rfind("left", 0) == 0) {
      EXPECT_EQ(mirrored, "right" + name.substr(4));
    }
    if (name.rfind("left", 0) != 0 && name.rfind("right", 0) != 0) {
      EXPECT_EQ(m, v) << name;
    }
  }
  for (int i = 0; i < kTrunkTriangleCount; ++i) {
    const int m = MirroredTrunkTriangle(i);
    ASSERT_GE(m, 0);
    EXPECT_NE(m, i);
    EXPECT_EQ(MirroredTrunkTriangle(m), i);
    const auto& a = t.triangles[i];
    const auto& b = t.triangles[m];
    EXPECT_EQ(b[0], MirroredTrunkVertex(a[0]));
    EXPECT_EQ(b[1], MirroredTrunkVertex(a[2]));
    EXPECT_EQ(b[2], MirroredTrunkVertex(a[1]));
    EXPECT_EQ(t.triangleAnchor[m], t.triangleAnchor[i]);
  }
  EXPECT_EQ(MirroredTrunkVertex(-1), -1);
  EXPECT_EQ(MirroredTrunkTriangle(kTrunkTriangleCount), -1);
}

// Centre line of the standard character: from above the hips ring up to the head centre.
glm::vec3 NearestOnBodyAxis(const glm::vec3& p) {
  return ClosestPointOnSegment(p, {0, 1.0f, 0}, {0, 1.64f, 0}).point;
}

TEST(BodySurfaceTopology, NormalsPointOutwardOnTheStandardCharacter) {
  const PosedSurface posed = PoseAdult();
  const TrunkTopology& t = GetTrunkTopology();
  for (int i = 0; i < kTrunkTriangleCount; ++i) {
    const SurfaceTriangle& tri = posed.triangles[i];
    const glm::vec3 centroid = (tri.aWorld + tri.bWorld + tri.cWorld) / 3.0f;
    EXPECT_GT(tri.area, 1e-4f) << i;
    EXPECT_NEAR(glm::length(tri.normalWorld), 1.0f, 1e-5f);
    EXPECT_GT(glm::dot(tri.normalWorld, glm::normalize(centroid - NearestOnBodyAxis(centroid))),
              0.1f)
        << "triangle " << i << " (" << t.vertexName[t.triangles[i][0]] << ", "
        << t.vertexName[t.triangles[i][1]] << ", " << t.vertexName[t.triangles[i][2]] << ")";
  }
  // Closed and outward: the winding number is 1 inside the belly, the chest and the head, 0
  // outside.
  const glm::vec3 inside[] = {{0, 1.1f, 0}, {0, 1.3f, 0}, {0, 1.65f, 0.01f}};
  for (const glm::vec3& p : inside)
    EXPECT_NEAR(SignedDistanceToTrunk(p, posed).windingNumber, 1.0f, 1e-3f);
  EXPECT_NEAR(SignedDistanceToTrunk({0, 1.1f, 0.5f}, posed).windingNumber, 0.0f, 1e-3f);
  EXPECT_LT(SignedDistanceToTrunk({0, 1.1f, 0}, posed).signedDistance, 0.0f);
}

// Index of the trunk triangle nearest p.
int NearestTriangle(const PosedSurface& posed, const glm::vec3& p) {
  return SignedDistanceToTrunk(p, posed).triangle;
}

bool HasVertex(int triangle, int vertex) {
  const auto& tri = GetTrunkTopology().triangles[triangle];
  return tri[0] == vertex || tri[1] == vertex || tri[2] == vertex;
}

TEST(BodySurfaceTopology, ContactSpotsProjectOnTheRightTriangles) {
  const PosedSurface posed = PoseAdult();
  const glm::vec3 forward(0, 0, 1), up(0, 1, 0);
  // Hand over the mouth: 4 cm in front of the mouth vertex, on a face triangle facing forward.
  const glm::vec3 mouth = posed.verticesWorld[V("mouth")];
  int t = NearestTriangle(posed, mouth + 0.04f * forward);
  ASSERT_GE(t, 0);
  EXPECT_TRUE(HasVertex(t, V("mouth")));
  EXPECT_EQ(GetTrunkTopology().triangleAnchor[t], HumanBone::kHead);
  EXPECT_GT(glm::dot(posed.triangles[t].normalWorld, forward), 0.5f);
  // The mouth is in front of the head centre and below the eyes.
  EXPECT_GT(mouth.z, 0.07f);
  EXPECT_LT(mouth.y, 1.62f);
  EXPECT_GT(mouth.y, 1.5f);
  // Hand on top of the head.
  t = NearestTriangle(posed, posed.verticesWorld[V("headTop")] + 0.05f * up);
  EXPECT_TRUE(HasVertex(t, V("headTop")));
  EXPECT_GT(glm::dot(posed.triangles[t].normalWorld, up), 0.5f);
  // Hand on the belly.
  t = NearestTriangle(posed, posed.verticesWorld[V("navel")] + 0.05f * forward);
  EXPECT_TRUE(HasVertex(t, V("navel")));
  EXPECT_GT(glm::dot(posed.triangles[t].normalWorld, forward), 0.7f);
  // Hand on the left shoulder, from above.
  t = NearestTriangle(posed,
                      posed.verticesWorld[V("leftShoulder")] + glm::vec3(-0.02f, 0.05f, 0.02f));
  EXPECT_TRUE(HasVertex(t, V("leftShoulder")));
  EXPECT_TRUE(HasVertex(t, V("leftNeck")));  // the shoulder ridge runs from the neck to the tip
  EXPECT_GT(posed.triangles[t].normalWorld.y, 0.3f);
  // Hand scratching the back of the head.
  t = NearestTriangle(posed, posed.verticesWorld[V("backHead")] - 0.05f * forward);
  EXPECT_TRUE(HasVertex(t, V("backHead")));
  EXPECT_LT(posed.triangles[t].normalWorld.z, -0.3f);
}

TEST(BodySurfacePose, VerticesRideOnTheirAnchors) {
  BodySurfaceCalibration cal;
  for (int v = 0; v < kTrunkVertexCount; ++v) cal.vertexOffsetCanonical[v] = {0.01f * v, 0.1f, 0};
  for (int s = 0; s < kLimbSegmentCount; ++s) cal.capsuleRadius[s] = 0.01f * (s + 1);
  HumanoidPose pose = test::TPosePose();
  const glm::quat turn = glm::angleAxis(0.7f, glm::normalize(glm::vec3(1, 2, 3)));
  pose.rotationWorld[Index(HumanBone::kHead)] = turn;
  PosedSurface posed;
  PoseBodySurface(cal, pose, &posed);
  const int mouth = V("mouth");
  ExpectVec(posed.verticesWorld[mouth],
            pose.positionWorld[Index(HumanBone::kHead)] + turn * cal.vertexOffsetCanonical[mouth],
            1e-6f);
  // Capsules: from the segment's joint to its child, the start bone's frame.
  const SurfaceCapsule& forearm = posed.capsules[Index(LimbSegment::kLeftLowerArm)];
  ExpectVec(forearm.startWorld, test::TPosePosition(HumanBone::kLeftLowerArm), 1e-6f);
  ExpectVec(forearm.endWorld, test::TPosePosition(HumanBone::kLeftHand), 1e-6f);
  EXPECT_NEAR(forearm.length, 0.26f, 1e-6f);
  EXPECT_EQ(forearm.radius, cal.capsuleRadius[Index(LimbSegment::kLeftLowerArm)]);
  ExpectRotation(forearm.frameWorld, pose.rotationWorld[Index(HumanBone::kLeftLowerArm)], 1e-6f);
}

TEST(BodySurfacePose, TriangleFramesNormalsAndAreas) {
  const PosedSurface posed = PoseAdult();
  for (int i = 0; i < kTrunkTriangleCount; ++i) {
    // Frame: y along the median from a to mid(b, c), z the normal, right-handed; area and normal
    // from the cross product.
    const SurfaceTriangle& tri = posed.triangles[i];
    const glm::mat3 frame = glm::mat3_cast(tri.frameWorld);
    const glm::vec3 cross = glm::cross(tri.bWorld - tri.aWorld, tri.cWorld - tri.aWorld);
    const glm::vec3 median = 0.5f * (tri.bWorld + tri.cWorld) - tri.aWorld;
    ExpectVec(frame[1], glm::normalize(median), 1e-5f);
    ExpectVec(frame[2], tri.normalWorld, 1e-5f);
    ExpectVec(tri.normalWorld, glm::normalize(cross), 1e-5f);
    EXPECT_NEAR(tri.area, 0.5f * glm::length(cross), 1e-7f);
    EXPECT_NEAR(glm::dot(glm::cross(frame[0], frame[1]), frame[2]), 1.0f, 1e-5f);
    const auto& ids = GetTrunkTopology().triangles[i];
    ExpectVec(tri.aWorld, posed.verticesWorld[ids[0]], 0.0f);
    ExpectVec(tri.cWorld, posed.verticesWorld[ids[2]], 0.0f);
  }
}

TEST(BodySurfacePose, DegenerateTriangleHasZeroAreaAndNormal) {
  BodySurfaceCalibration cal;  // all offsets zero: vertices sit on their anchor joints
  PosedSurface posed;
  PoseBodySurface(cal, test::TPosePose(), &posed);
  const TrunkTopology& t = GetTrunkTopology();
  int degenerate = 0;
  for (int i = 0; i < kTrunkTriangleCount; ++i) {
    const auto& tri = t.triangles[i];
    if (t.vertexAnchor[tri[0]] == t.vertexAnchor[tri[1]] &&
        t.vertexAnchor[tri[1]] == t.vertexAnchor[tri[2]]) {
      ++degenerate;
      EXPECT_EQ(posed.triangles[i].area, 0.0f);
      ExpectVec(posed.triangles[i].normalWorld, glm::vec3(0.0f), 0.0f);
      EXPECT_TRUE(IsFinite(posed.triangles[i].frameWorld));
    }
  }
  EXPECT_GT(degenerate, 10);
}

void ExpectSameUpTo(const PosedSurface& actual, const PosedSurface& base,
                    const std::function<glm::vec3(const glm::vec3&)>& point,
                    const glm::quat& rotation, float scale) {
  for (int v = 0; v < kTrunkVertexCount; ++v)
    ExpectVec(actual.verticesWorld[v], point(base.verticesWorld[v]), 1e-4f);
  for (int i = 0; i < kTrunkTriangleCount; ++i) {
    ExpectVec(actual.triangles[i].normalWorld, rotation * base.triangles[i].normalWorld, 1e-4f);
    EXPECT_NEAR(actual.triangles[i].area, scale * scale * base.triangles[i].area, 1e-5f);
    ExpectRotation(actual.triangles[i].frameWorld, rotation * base.triangles[i].frameWorld, 1e-5f);
  }
  for (int s = 0; s < kLimbSegmentCount; ++s) {
    ExpectVec(actual.capsules[s].startWorld, point(base.capsules[s].startWorld), 1e-4f);
    ExpectVec(actual.capsules[s].endWorld, point(base.capsules[s].endWorld), 1e-4f);
    EXPECT_NEAR(actual.capsules[s].radius, scale * base.capsules[s].radius, 1e-6f);
    EXPECT_NEAR(actual.capsules[s].length, scale * base.capsules[s].length, 1e-5f);
  }
}

TEST(BodySurfacePose, RigidMotionMovesEverything) {
  const BodySurfaceCalibration cal = AdultCalibration();
  const HumanoidPose pose = test::TPosePose();
  PosedSurface base;
  PoseBodySurface(cal, pose, &base);
  const glm::quat r = glm::angleAxis(1.1f, glm::normalize(glm::vec3(0.3f, 1, -0.2f)));
  const glm::vec3 shift(2.0f, -0.5f, 3.0f);
  HumanoidPose moved = pose;
  for (int b = 0; b < kHumanBoneCount; ++b) {
    moved.positionWorld[b] = r * pose.positionWorld[b] + shift;
    moved.rotationWorld[b] = r * pose.rotationWorld[b];
  }
  PosedSurface posed;
  PoseBodySurface(cal, moved, &posed);
  ExpectSameUpTo(
      posed, base, [&](const glm::vec3& p) { return r * p + shift; }, r, 1.0f);
  for (int s = 0; s < kLimbSegmentCount; ++s)
    ExpectRotation(posed.capsules[s].frameWorld, r * base.capsules[s].frameWorld, 1e-5f);
}

TEST(BodySurfacePose, UniformScaleScalesEverything) {
  BodySurfaceCalibration cal = AdultCalibration();
  const HumanoidPose pose = test::TPosePose();
  PosedSurface base;
  PoseBodySurface(cal, pose, &base);
  const float k = 0.6f;
  HumanoidPose scaled = pose;
  for (int b = 0; b < kHumanBoneCount; ++b) scaled.positionWorld[b] = k * pose.positionWorld[b];
  for (auto& o : cal.vertexOffsetCanonical) o *= k;
  for (auto& r : cal.capsuleRadius) r *= k;
  PosedSurface posed;
  PoseBodySurface(cal, scaled, &posed);
  ExpectSameUpTo(
      posed, base, [&](const glm::vec3& p) { return k * p; }, glm::quat(1, 0, 0, 0), k);
}

HumanBone MirroredBone(HumanBone b) {
  std::string name = HumanBoneName(b);
  if (name.rfind("left", 0) == 0)
    name = "right" + name.substr(4);
  else if (name.rfind("right", 0) == 0)
    name = "left" + name.substr(5);
  HumanBone out = b;
  EXPECT_TRUE(ParseHumanBoneName(name, &out));
  return out;
}

TEST(BodySurfacePose, MirroredPoseGivesTheMirroredSurface) {
  // Reflection through x = 0 (the sagittal plane): positions flip x, canonical frames are
  // conjugated by the reflection (q -> (w, x, -y, -z)), left and right swap.
  const BodySurfaceCalibration cal = AdultCalibration();
  HumanoidPose pose = test::TPosePose();
  // An asymmetric pose so the test can fail: turn the chest and the head, raise one arm.
  pose.rotationWorld[Index(HumanBone::kChest)] = glm::angleAxis(0.4f, glm::vec3(0, 1, 0));
  pose.rotationWorld[Index(HumanBone::kHead)] =
      glm::angleAxis(0.3f, glm::normalize(glm::vec3(1, 1, 0)));
  pose.positionWorld[Index(HumanBone::kLeftHand)] = {0.5f, 1.7f, 0.2f};
  const auto mirrorPoint = [](const glm::vec3& p) { return glm::vec3(-p.x, p.y, p.z); };
  HumanoidPose mirrored = pose;
  for (int b = 0; b < kHumanBoneCount; ++b) {
    const int m = Index(MirroredBone(static_cast<HumanBone>(b)));
    const glm::quat q = pose.rotationWorld[b];
    mirrored.positionWorld[m] = mirrorPoint(pose.positionWorld[b]);
    mirrored.rotationWorld[m] = glm::quat(q.w, q.x, -q.y, -q.z);
  }
  BodySurfaceCalibration mirroredCal = cal;
  for (int v = 0; v < kTrunkVertexCount; ++v)
    mirroredCal.vertexOffsetCanonical[MirroredTrunkVertex(v)] =
        mirrorPoint(cal.vertexOffsetCanonical[v]);
  for (int s = 0; s < kLimbSegmentCount; ++s)
    mirroredCal.capsuleRadius[Index(MirroredSegment(static_cast<LimbSegment>(s)))] =
        cal.capsuleRadius[s];
  PosedSurface base, posed;
  PoseBodySurface(cal, pose, &base);
  PoseBodySurface(mirroredCal, mirrored, &posed);
  for (int v = 0; v < kTrunkVertexCount; ++v)
    ExpectVec(posed.verticesWorld[MirroredTrunkVertex(v)], mirrorPoint(base.verticesWorld[v]),
              1e-5f);
  for (int i = 0; i < kTrunkTriangleCount; ++i) {
    const int m = MirroredTrunkTriangle(i);
    ExpectVec(posed.triangles[m].normalWorld, mirrorPoint(base.triangles[i].normalWorld), 1e-5f);
    EXPECT_NEAR(posed.triangles[m].area, base.triangles[i].area, 1e-6f);
  }
  for (int s = 0; s < kLimbSegmentCount; ++s) {
    const int m = Index(MirroredSegment(static_cast<LimbSegment>(s)));
    ExpectVec(posed.capsules[m].startWorld, mirrorPoint(base.capsules[s].startWorld), 1e-6f);
    ExpectVec(posed.capsules[m].endWorld, mirrorPoint(base.capsules[s].endWorld), 1e-6f);
    EXPECT_EQ(posed.capsules[m].radius, base.capsules[s].radius);
  }
  // The calibration itself is symmetric: the standard character's mirrored calibration is the
  // same calibration.
  for (int v = 0; v < kTrunkVertexCount; ++v)
    ExpectVec(mirroredCal.vertexOffsetCanonical[v], cal.vertexOffsetCanonical[v], 1e-5f);
}

// ---------------------------------------------------------------------------------------------
// Calibration JSON.

TEST(BodySurfaceJson, RoundTripIsExact) {
  BodySurfaceCalibration cal = AdultCalibration();
  cal.capsuleRadius[3] = 0.0123456789f;
  cal.vertexOffsetCanonical[5] = {-1e-7f, 3.14159265f, 123.456f};
  cal.warnings = {"trunk vertex chin: the ray missed the skin"};
  const std::string text = WriteCalibrationJson(cal);
  Expected<BodySurfaceCalibration> back = ParseCalibrationJson(text);
  ASSERT_OK(back);
  EXPECT_EQ(back->source, "measurements");
  EXPECT_EQ(back->warnings, cal.warnings);
  for (int s = 0; s < kLimbSegmentCount; ++s)
    EXPECT_EQ(back->capsuleRadius[s], cal.capsuleRadius[s]);
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    EXPECT_EQ(back->vertexOffsetCanonical[v].x, cal.vertexOffsetCanonical[v].x);
    EXPECT_EQ(back->vertexOffsetCanonical[v].y, cal.vertexOffsetCanonical[v].y);
    EXPECT_EQ(back->vertexOffsetCanonical[v].z, cal.vertexOffsetCanonical[v].z);
  }
  EXPECT_EQ(WriteCalibrationJson(*back), text);
  // Short decimals stay short.
  EXPECT_NE(text.find("\"leftUpperArm\": 0.045"), std::string::npos) << text;
}

std::string GoodJson() { return WriteCalibrationJson(AdultCalibration()); }

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

void ExpectError(const std::string& json, const std::string& fragment) {
  Expected<BodySurfaceCalibration> c = ParseCalibrationJson(json);
  EXPECT_FALSE(c.ok()) << json;
  EXPECT_NE(c.message().find(fragment), std::string::npos) << c.message();
}

TEST(BodySurfaceJson, EachBadFieldIsAClearError) {
  const std::string good = GoodJson();
  ASSERT_OK(ParseCalibrationJson(good));
  ExpectError("{not json", "not valid JSON");
  ExpectError("[1, 2]", "top level must be an object");
  ExpectError(Replace(good, "\"source\"", "\"colour\": 1, \"source\""), "unknown key 'colour'");
  ExpectError(Replace(good, "\"source\": \"measurements\"", "\"source\": 3"),
              "'source' must be a string");
  ExpectError(Replace(good, "\"leftUpperArm\": 0.045", "\"leftUpperArm\": \"thin\""),
              "capsuleRadius.leftUpperArm must be a finite number");
  ExpectError(Replace(good, "\"leftUpperArm\": 0.045", "\"leftUpperArm\": 0"),
              "capsuleRadius.leftUpperArm must be positive");
  ExpectError(Replace(good, "\"leftUpperArm\": 0.045", "\"leftUpperArm\": -0.1"),
              "capsuleRadius.leftUpperArm must be positive");
  ExpectError(Replace(good, "\"leftUpperArm\": 0.045", "\"leftUpperArm\": 1e39"),
              "capsuleRadius.leftUpperArm must be a finite number");
  ExpectError(Replace(good, "\"leftUpperArm\": 0.045", "\"leftUpperArm\": null"),
              "capsuleRadius.leftUpperArm must be a finite number");
  ExpectError(Replace(good, "\"leftUpperArm\": 0.045", "\"leftElbow\": 0.045"),
              "unknown limb segment 'leftElbow'");
  ExpectError(Replace(good, "\"leftUpperArm\": 0.045", "\"leftElbow\": 0.045"),
              "capsuleRadius.leftUpperArm is missing");
  ExpectError(Replace(good, "\"navel\"", "\"bellyButton\""), "unknown vertex 'bellyButton'");
  ExpectError(Replace(good, "\"navel\"", "\"bellyButton\""), "trunkVertices.navel is missing");
  ExpectError(Replace(good, "\"navel\": [", "\"navel\": [\"x\", "),
              "trunkVertices.navel must be an array of 3 finite numbers");
  ExpectError(Replace(good, "\"navel\": [", "\"navel\": [1, "),
              "trunkVertices.navel must be an array of 3 finite numbers");
  ExpectError(Replace(good, "\"capsuleRadius\": {", "\"capsuleRadius\": 3, \"x\": {"),
              "'capsuleRadius' must be an object");
  ExpectError("{\"source\": \"file\"}", "'trunkVertices' must be an object");
  ExpectError(Replace(good, "\"source\"", "\"warnings\": [1], \"source\""),
              "warnings[0] must be a string");
  // Deep nesting is refused cleanly (no recursion on the input's depth).
  const std::string deep(100000, '[');
  ExpectError(deep + std::string(100000, ']'), "top level must be an object");
  ExpectError("{\"capsuleRadius\": " + deep + std::string(100000, ']') + "}",
              "'capsuleRadius' must be an object");
  ExpectError("", "not valid JSON");
}

}  // namespace
}  // namespace egomap
