// Motion library: contact-rich keyframed motions authored on the performer.
//
// Each motion is a list of key poses. A key pose starts from joint rotations given here (degrees
// about world-aligned axes: every rest rotation of the generated skeleton is the identity) and
// then places hands / feet ON THE SKIN with a small authoring solver:
//  1. the target point is where a ray from a bone-attached origin leaves the posed skin of a part
//     (ray cast on the skinned mesh), with the surface normal there;
//  2. the effector (palm centre or sole) is oriented to face the surface (palm normal = -normal,
//     fingers along a hint), and analytic two-bone IK with a pole direction reaches it;
//  3. a 1-D bisection along the surface normal finds the closest offset at which the effector
//     skin does not penetrate the body skin (parity test), then backs off 2 mm: the gap between
//     the effector skin and the body skin is then in [0, 1 cm] (checked; failure is an error).
// Keys are interpolated with slerp (smoothstep-eased) and sampled at 30 fps. docs/generator.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "egomap/generator.h"
#include "egomap/skeleton.h"
#include "generator/body_geometry.h"

namespace egomap {
namespace {

using generator::FindPart;
using generator::MeasureGap;
using generator::PosedParts;
using generator::PoseParts;
using generator::SkinGap;

constexpr float kFps = 30.0f;
constexpr float kBackOff = 0.002f;  // final clearance added past the first non-penetrating offset
constexpr float kMaxGap = 0.01f;

glm::quat Euler(float xDeg, float yDeg, float zDeg) {
  // Intrinsic Z then Y then X about world-aligned axes (q = qz * qy * qx).
  const float r = 3.14159265358979f / 180.0f;
  return glm::angleAxis(zDeg * r, glm::vec3(0, 0, 1)) *
         glm::angleAxis(yDeg * r, glm::vec3(0, 1, 0)) *
         glm::angleAxis(xDeg * r, glm::vec3(1, 0, 0));
}

// Everything the authoring needs to know about the performer, read back from its geometry.
struct Body {
  const Asset* asset = nullptr;
  int joint[32];
  glm::vec3 restWorld[32];
  float height = 0, headSize = 0, chinY = 0, headCenterZ = 0;
  float handLength = 0, palmDepth = 0;
  float footLength = 0, ankleY = 0, heelBack = 0;
  // Parts that already overlap at rest are joined by design (a limb root inside the torso, two
  // segments sharing a ball joint): their overlap is not interpenetration.
  std::vector<std::vector<char>> joinedAtRest;
  int J(const char* name) const { return asset->skeleton.FindJoint(name); }
};

enum class LimbKind { kLeftArm, kRightArm, kLeftLeg, kRightLeg };

struct LimbJoints {
  int root, mid, end;
  glm::vec3 restDir, flexDir;      // bone direction at rest; the direction the child folds towards
  glm::vec3 contactLocal;          // palm centre / sole centre, in the end joint's frame
  glm::vec3 normalLocal;           // palm / sole outward normal, end joint frame
  glm::vec3 alongLocal;            // fingers / toes direction, end joint frame
  std::vector<std::string> parts;  // effector parts
};

LimbJoints GetLimb(const Body& b, LimbKind kind) {
  LimbJoints l;
  const bool left = kind == LimbKind::kLeftArm || kind == LimbKind::kLeftLeg;
  const std::string side = left ? "left" : "right";
  const float s = left ? 1.0f : -1.0f;
  if (kind == LimbKind::kLeftArm || kind == LimbKind::kRightArm) {
    l.root = b.J((side + "UpperArm").c_str());
    l.mid = b.J((side + "LowerArm").c_str());
    l.end = b.J((side + "Hand").c_str());
    l.restDir = {s, 0, 0};
    l.flexDir = {0, 0, 1};
    l.contactLocal = {s * 0.45f * b.handLength, -b.palmDepth, 0};
    l.normalLocal = {0, -1, 0};
    l.alongLocal = {s, 0, 0};
    l.parts = {side + "Hand"};
  } else {
    l.root = b.J((side + "UpperLeg").c_str());
    l.mid = b.J((side + "LowerLeg").c_str());
    l.end = b.J((side + "Foot").c_str());
    l.restDir = {0, -1, 0};
    l.flexDir = {0, 0, -1};
    l.contactLocal = {0, -b.ankleY, 0.4f * b.footLength - b.heelBack};
    l.normalLocal = {0, -1, 0};
    l.alongLocal = {0, 0, 1};
    l.parts = {side + "Foot"};
  }
  return l;
}

// A pose: local transforms of every skeleton node.
using Pose = std::vector<Transform>;

struct Evaluated {
  std::vector<glm::mat4> global;
  PosedParts parts;
};

Status Evaluate(const Body& b, const Pose& pose, Evaluated* out) {
  out->global.resize(pose.size());
  EGOMAP_RETURN_IF_ERROR(ComputeGlobalMatrices(b.asset->skeleton, pose, out->global));
  return PoseParts(*b.asset, out->global, &out->parts);
}

glm::quat WorldRotation(const std::vector<glm::mat4>& global, int joint) {
  return RotationOf(global[joint]);
}

// Sets joint's local rotation so that its world rotation becomes `world`.
void SetWorldRotation(const Body& b, Pose* pose, const std::vector<glm::mat4>& global, int joint,
                      const glm::quat& world) {
  const int parent = b.asset->skeleton.parents[joint];
  const glm::quat parentWorld = parent >= 0 ? WorldRotation(global, parent) : glm::quat(1, 0, 0, 0);
  (*pose)[joint].rotation = glm::normalize(glm::inverse(parentWorld) * world);
}

// Rotation taking the orthonormal pair (a0, b0) to (a1, b1).
glm::quat MapPair(const glm::vec3& a0, const glm::vec3& b0, const glm::vec3& a1,
                  const glm::vec3& b1) {
  return FrameFromAxes(a1, b1) * glm::inverse(FrameFromAxes(a0, b0));
}

// Where the effector must go: target point and outward surface normal there, a hint for the
// fingers/toes and a pole for the elbow/knee.
struct Placement {
  LimbKind limb;
  glm::vec3 pointWorld, normalWorld;
  glm::vec3 alongHintWorld;
  glm::vec3 poleWorld;
};

// Analytic two-bone IK: puts the effector contact point at point + normal * offset with the
// effector facing the surface. Modifies root/mid/end rotations of `pose`.
Status PlaceLimb(const Body& b, const Placement& pl, float offset, Pose* pose) {
  const LimbJoints l = GetLimb(b, pl.limb);
  std::vector<glm::mat4> global(pose->size());
  EGOMAP_RETURN_IF_ERROR(ComputeGlobalMatrices(b.asset->skeleton, *pose, global));
  // Effector orientation: local normal -> -N, local along -> hint made tangent.
  const glm::vec3 n = glm::normalize(pl.normalWorld);
  glm::vec3 along = pl.alongHintWorld - n * glm::dot(pl.alongHintWorld, n);
  if (glm::length(along) < 1e-4f) along = glm::cross(n, glm::vec3(0, 0, 1));
  along = glm::normalize(along);
  const glm::quat endWorld = MapPair(l.alongLocal, l.normalLocal, along, -n);
  const glm::vec3 effector = pl.pointWorld + n * offset;
  const glm::vec3 endPos = effector - endWorld * l.contactLocal;

  const glm::vec3 rootPos = PositionOf(global[l.root]);
  const float l1 = glm::length(b.restWorld[l.mid] - b.restWorld[l.root]);
  const float l2 = glm::length(b.restWorld[l.end] - b.restWorld[l.mid]);
  glm::vec3 toEnd = endPos - rootPos;
  float d = glm::length(toEnd);
  const glm::vec3 u = toEnd / std::max(d, 1e-6f);
  d = std::min(std::max(d, std::fabs(l1 - l2) + 1e-4f), l1 + l2 - 1e-4f);
  const float cosA = (l1 * l1 + d * d - l2 * l2) / (2.0f * l1 * d);
  const float sinA = std::sqrt(std::max(0.0f, 1.0f - cosA * cosA));
  glm::vec3 w = pl.poleWorld - u * glm::dot(pl.poleWorld, u);
  if (glm::length(w) < 1e-5f) w = glm::cross(u, glm::vec3(0, 0, 1));
  w = glm::normalize(w);
  const glm::vec3 midPos = rootPos + l1 * (cosA * u + sinA * w);
  const glm::vec3 upperDir = glm::normalize(midPos - rootPos);
  const glm::vec3 lowerDir = glm::normalize(rootPos + u * d - midPos);
  // Hinge mapping: the rest (bone, hinge) pair goes to the posed one, so the mid joint is a hinge.
  const glm::vec3 hingeRest = glm::normalize(glm::cross(l.restDir, l.flexDir));
  glm::vec3 hinge = glm::cross(upperDir, lowerDir);
  if (glm::length(hinge) < 1e-5f) hinge = glm::cross(upperDir, w);
  hinge = glm::normalize(hinge);
  const glm::quat upperWorld = MapPair(l.restDir, hingeRest, upperDir, hinge);
  glm::quat lowerWorld = MapPair(l.restDir, hingeRest, lowerDir, hinge);
  // The twist of the end about the lower bone goes to the lower bone (forearm pronation), the
  // swing stays in the wrist/ankle.
  const glm::quat rel = glm::inverse(lowerWorld) * endWorld;
  const glm::vec3 axis = l.restDir;
  const glm::vec3 r(rel.x, rel.y, rel.z);
  const glm::vec3 proj = axis * glm::dot(r, axis);
  glm::quat twist(rel.w, proj.x, proj.y, proj.z);
  if (glm::length(twist) < 1e-6f) twist = glm::quat(1, 0, 0, 0);
  twist = glm::normalize(twist);
  const bool arm = pl.limb == LimbKind::kLeftArm || pl.limb == LimbKind::kRightArm;
  if (arm) lowerWorld = lowerWorld * twist;
  SetWorldRotation(b, pose, global, l.root, upperWorld);
  EGOMAP_RETURN_IF_ERROR(ComputeGlobalMatrices(b.asset->skeleton, *pose, global));
  SetWorldRotation(b, pose, global, l.mid, lowerWorld);
  EGOMAP_RETURN_IF_ERROR(ComputeGlobalMatrices(b.asset->skeleton, *pose, global));
  SetWorldRotation(b, pose, global, l.end, endWorld);
  return Status::Ok();
}

// A point on the skin: where the ray from a bone-attached origin leaves the union of `parts`.
struct Anchor {
  const char* joint;
  glm::vec3 originRest;     // world position at rest of the ray origin (inside the parts)
  glm::vec3 directionRest;  // direction at rest (turns with the joint unless worldDirection)
  std::vector<std::string> parts;
  bool worldDirection = false;
};

Status Resolve(const Body& b, const Evaluated& ev, const Anchor& a, glm::vec3* point,
               glm::vec3* normal) {
  const int j = b.J(a.joint);
  if (j < 0) return Status::Error(std::string("motion library: no joint ") + a.joint);
  const glm::vec3 originLocal = a.originRest - b.restWorld[j];
  const glm::vec3 origin = glm::vec3(ev.global[j] * glm::vec4(originLocal, 1.0f));
  const glm::vec3 dir =
      a.worldDirection ? glm::normalize(a.directionRest)
                       : glm::normalize(glm::mat3(ev.global[j]) * glm::normalize(a.directionRest));
  float best = -1.0f;
  for (const std::string& name : a.parts) {
    const int part = FindPart(*b.asset, name);
    if (part < 0) return Status::Error("motion library: no part " + name);
    if (!generator::InsidePart(*b.asset, ev.parts, part, origin)) continue;
    float t;
    glm::vec3 n;
    if (generator::RayCastPart(*b.asset, ev.parts, part, origin, dir, &t, &n) && t > best) {
      best = t;
      *normal = n;
    }
  }
  if (best < 0.0f)
    return Status::Error(std::string("motion library: anchor on ") + a.joint +
                         " does not start inside its parts");
  *point = origin + dir * best;
  return Status::Ok();
}

// Gap between two part sets, skipping the pairs joined at rest.
SkinGap MeasurePairs(const Body& b, const PosedParts& posed, const std::vector<int>& effector,
                     const std::vector<int>& body, float searchRadius) {
  SkinGap total;
  total.distance = searchRadius;
  for (int e : effector) {
    for (int o : body) {
      if (e == o || b.joinedAtRest[e][o]) continue;
      const SkinGap g = MeasureGap(*b.asset, posed, {e}, {o}, searchRadius);
      total.distance = std::min(total.distance, g.distance);
      total.insideCount += g.insideCount;
    }
  }
  total.penetrating = total.insideCount > 0;
  return total;
}

std::vector<int> PartIds(const Body& b, const std::vector<std::string>& names) {
  std::vector<int> ids;
  for (const std::string& n : names) {
    const int id = FindPart(*b.asset, n);
    if (id >= 0) ids.push_back(id);
  }
  return ids;
}

struct ContactResult {
  std::vector<std::string> effector, body;
  float gap = 0;
};

// Moves every placement by the same offset along its normal; bisection finds the smallest offset
// without interpenetration between effector and body parts, then backs off kBackOff.
Status SolveContact(const Body& b, const std::vector<Placement>& placements,
                    const std::vector<std::string>& effectorNames,
                    const std::vector<std::string>& bodyNames, Pose* pose, ContactResult* result,
                    const std::string& where, float startOffset = 0.12f) {
  const std::vector<int> effector = PartIds(b, effectorNames);
  const std::vector<int> body = PartIds(b, bodyNames);
  Evaluated ev;
  auto at = [&](float offset, Pose* out, SkinGap* gap) -> Status {
    *out = *pose;
    for (const Placement& pl : placements) EGOMAP_RETURN_IF_ERROR(PlaceLimb(b, pl, offset, out));
    EGOMAP_RETURN_IF_ERROR(Evaluate(b, *out, &ev));
    *gap = MeasurePairs(b, ev.parts, effector, body, 0.05f);
    return Status::Ok();
  };
  Pose trial;
  SkinGap gap;
  // Walk in from 12 cm in 1 cm steps until the skins first interpenetrate (small steps so thin
  // parts cannot pass through each other between two steps), then bisect that centimetre.
  float hi = startOffset;
  EGOMAP_RETURN_IF_ERROR(at(hi, &trial, &gap));
  if (gap.penetrating) {
    std::string which;
    for (size_t k = 0; k < body.size(); ++k)
      if (MeasurePairs(b, ev.parts, effector, {body[k]}, 0.01f).penetrating)
        which += " " + bodyNames[k];
    return Status::Error(where + ": " + effectorNames[0] + " penetrating" + which +
                         " even when backed off");
  }
  float lo = hi;
  for (;;) {
    lo = hi - 0.01f;
    if (lo < -0.06f) return Status::Error(where + ": target unreachable (no contact at -6 cm)");
    EGOMAP_RETURN_IF_ERROR(at(lo, &trial, &gap));
    if (gap.penetrating) break;
    hi = lo;
  }
  for (int i = 0; i < 12; ++i) {
    const float mid = 0.5f * (lo + hi);
    EGOMAP_RETURN_IF_ERROR(at(mid, &trial, &gap));
    (gap.penetrating ? lo : hi) = mid;
  }
  EGOMAP_RETURN_IF_ERROR(at(hi + kBackOff, &trial, &gap));
  if (gap.penetrating || gap.distance > kMaxGap) {
    char buffer[160];
    std::snprintf(buffer, sizeof(buffer), ": contact not achieved (gap %.4f m, %d inside)",
                  static_cast<double>(gap.distance), gap.insideCount);
    return Status::Error(where + buffer);
  }
  *pose = trial;
  result->effector = effectorNames;
  result->body = bodyNames;
  result->gap = gap.distance;
  return Status::Ok();
}

// ---- Key poses ----------------------------------------------------------------------------

struct Key {
  float time;
  Pose pose;
  std::vector<ContactResult> contacts;
};

struct Author {
  const Body& b;
  std::string motion;
  std::vector<Key> keys;
  Status status;

  Pose Rest() const { return b.asset->skeleton.restLocal; }
  void Rot(Pose* p, const char* joint, float x, float y, float z) const {
    (*p)[b.J(joint)].rotation = Euler(x, y, z);
  }
  // Arms hanging at the sides (the neutral pose).
  Pose Neutral() const {
    Pose p = Rest();
    Rot(&p, "leftUpperArm", 0, 0, -72);
    Rot(&p, "rightUpperArm", 0, 0, 72);
    Rot(&p, "leftLowerArm", 0, -12, 0);
    Rot(&p, "rightLowerArm", 0, 12, 0);
    return p;
  }
  // Adds a key; its contacts are measured again on this pose (a later solve of another limb may
  // have moved what an earlier contact touched).
  void Add(float time, const Pose& p, std::vector<ContactResult> contacts = {}) {
    if (!status.ok()) return;
    if (!contacts.empty()) {
      Evaluated ev;
      status = Evaluate(b, p, &ev);
      if (!status.ok()) return;
      for (ContactResult& c : contacts) {
        const SkinGap gap =
            MeasurePairs(b, ev.parts, PartIds(b, c.effector), PartIds(b, c.body), 0.05f);
        if (gap.penetrating || gap.distance > kMaxGap) {
          char buffer[200];
          std::snprintf(buffer, sizeof(buffer),
                        "%s: contact of %s lost in the final key pose (gap %.4f m, %d inside)",
                        motion.c_str(), c.effector[0].c_str(), static_cast<double>(gap.distance),
                        gap.insideCount);
          status = Status::Error(buffer);
          return;
        }
        c.gap = gap.distance;
      }
    }
    keys.push_back(Key{time, p, std::move(contacts)});
  }
  // Places limbs on anchors; `offset` > 0 gives an approach pose instead of a contact.
  struct Touch {
    LimbKind limb;
    Anchor anchor;
    glm::vec3 alongHint, pole;
  };
  bool Contact(Pose* p, const std::vector<Touch>& touches, const std::vector<std::string>& effector,
               const std::vector<std::string>& body, std::vector<ContactResult>* contacts,
               float approach = 0.0f, int iterations = 1, float startOffset = 0.12f) {
    if (!status.ok()) return false;
    for (int it = 0; it < iterations; ++it) {
      Evaluated ev;
      status = Evaluate(b, *p, &ev);
      if (!status.ok()) return false;
      std::vector<Placement> placements;
      for (const Touch& t : touches) {
        Placement pl;
        pl.limb = t.limb;
        status = Resolve(b, ev, t.anchor, &pl.pointWorld, &pl.normalWorld);
        if (!status.ok()) {
          status = Status::Error(motion + ": " + status.message());
          return false;
        }
        pl.alongHintWorld = t.alongHint;
        pl.poleWorld = t.pole;
        placements.push_back(pl);
      }
      if (approach > 0.0f) {
        for (const Placement& pl : placements) {
          status = PlaceLimb(b, pl, approach, p);
          if (!status.ok()) return false;
        }
        continue;
      }
      ContactResult r;
      status = SolveContact(b, placements, effector, body, p, &r, motion, startOffset);
      if (!status.ok()) return false;
      if (it + 1 == iterations && contacts != nullptr) contacts->push_back(r);
    }
    return true;
  }
};

std::vector<std::string> Concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

const std::vector<std::string> kHead = {"head", "nose", "neck"};
const std::vector<std::string> kTrunk = {"torso", "neck", "head", "nose"};

// Every motion: a function filling the author's keys.
struct MotionDef {
  const char* name;
  const char* description;
  void (*build)(Author* a);
};

// Neutral start shared by all: rest T-pose at 0 s, arms down at 0.6 s.
void Start(Author* a) {
  a->Add(0.0f, a->Rest());
  a->Add(0.6f, a->Neutral());
}

glm::vec3 HeadPoint(const Body& b, float heightFraction, float z = 0.0f) {
  return {0, b.chinY + heightFraction * b.headSize, z};
}

void HandOverMouth(Author* a) {
  const Body& b = a->b;
  Start(a);
  Author::Touch t{LimbKind::kRightArm,
                  {"head", HeadPoint(b, 0.22f, b.headCenterZ), {0, 0, 1}, {"head"}},
                  {1, 0.25f, 0},
                  {-0.4f, -1, -0.2f}};
  Pose approach = a->Neutral();
  a->Contact(&approach, {t}, {}, {}, nullptr, 0.1f);
  Pose touch = a->Neutral();
  std::vector<ContactResult> c;
  a->Contact(&touch, {t}, {"rightHand"}, kHead, &c);
  a->Add(1.4f, approach);
  a->Add(1.9f, touch, c);
  a->Add(2.9f, touch, c);
  a->Add(3.4f, approach);
  a->Add(4.2f, a->Neutral());
}

void HandsOnHead(Author* a) {
  const Body& b = a->b;
  Start(a);
  const glm::vec3 center = HeadPoint(b, 0.55f, b.headCenterZ);
  Author::Touch left{LimbKind::kLeftArm,
                     {"head", center, {0.5f, 1, 0.15f}, {"head"}},
                     {-1, 0, -0.5f},
                     {1, 0.1f, -0.2f}};
  Author::Touch right{LimbKind::kRightArm,
                      {"head", center, {-0.5f, 1, -0.15f}, {"head"}},
                      {1, 0, -0.5f},
                      {-1, 0.1f, -0.2f}};
  Pose approach = a->Neutral();
  a->Contact(&approach, {left, right}, {}, {}, nullptr, 0.1f);
  Pose touch = a->Neutral();
  std::vector<ContactResult> c;
  a->Contact(&touch, {left}, {"leftHand"}, kHead, &c);
  a->Contact(&touch, {right}, {"rightHand"}, Concat(kHead, {"leftHand"}), &c);
  a->Add(1.4f, approach);
  a->Add(2.0f, touch, c);
  a->Add(3.0f, touch, c);
  a->Add(3.6f, approach);
  a->Add(4.4f, a->Neutral());
}

void HandsOnBelly(Author* a) {
  const Body& b = a->b;
  Start(a);
  const glm::vec3 spine = b.restWorld[b.J("spine")];
  Author::Touch left{LimbKind::kLeftArm,
                     {"spine", spine + glm::vec3(0.04f, -0.01f, 0), {0.35f, 0, 1}, {"torso"}},
                     {-1, -0.3f, 0},
                     {1, -0.6f, -0.6f}};
  Author::Touch right{LimbKind::kRightArm,
                      {"spine", spine + glm::vec3(-0.04f, -0.05f, 0), {-0.35f, 0, 1}, {"torso"}},
                      {1, -0.3f, 0},
                      {-1, -0.6f, -0.6f}};
  Pose approach = a->Neutral();
  a->Contact(&approach, {left, right}, {}, {}, nullptr, 0.08f);
  Pose touch = a->Neutral();
  std::vector<ContactResult> c;
  a->Contact(&touch, {left}, {"leftHand"}, {"torso"}, &c);
  a->Contact(&touch, {right}, {"rightHand"}, {"torso", "leftHand"}, &c);
  a->Add(1.3f, approach);
  a->Add(1.8f, touch, c);
  a->Add(3.0f, touch, c);
  a->Add(3.5f, approach);
  a->Add(4.2f, a->Neutral());
}

void HandsOnHips(Author* a) {
  const Body& b = a->b;
  Start(a);
  const glm::vec3 hips = b.restWorld[b.J("hips")] + glm::vec3(0, 0.03f, 0);
  Author::Touch left{
      LimbKind::kLeftArm, {"hips", hips, {1, 0, 0.1f}, {"torso"}}, {0, -0.6f, 1}, {1, 0, -0.8f}};
  Author::Touch right{
      LimbKind::kRightArm, {"hips", hips, {-1, 0, 0.1f}, {"torso"}}, {0, -0.6f, 1}, {-1, 0, -0.8f}};
  Pose approach = a->Neutral();
  a->Contact(&approach, {left, right}, {}, {}, nullptr, 0.08f);
  Pose touch = a->Neutral();
  std::vector<ContactResult> c;
  a->Contact(&touch, {left}, {"leftHand"}, {"torso", "leftUpperLeg"}, &c);
  a->Contact(&touch, {right}, {"rightHand"}, {"torso", "rightUpperLeg"}, &c);
  a->Add(1.3f, approach);
  a->Add(1.8f, touch, c);
  a->Add(3.0f, touch, c);
  a->Add(3.5f, approach);
  a->Add(4.2f, a->Neutral());
}

// Folded arms: both forearms across the front of the chest, the right one in front of (and
// below) the left one, each palm on the opposite upper arm (the right hand on the left biceps near
// the elbow, the left hand higher on the right upper arm, fingers wrapping outwards). Each hand's
// target is a ray exit on the other upper arm, which that arm's own IK moves: alternating
// (Gauss-Seidel) placements converge to a few tenths of a millimetre. The IK alone cannot close
// the last centimetre here (SolveContact's 1-D search stops at the first touch of any arm part),
// so the palm is put at a clearance off the arm skin and the whole pose is then checked: both
// hands within 1 cm of the arm they rest on, no two parts of the arms and trunk interpenetrating.
void ArmsCrossed(Author* a) {
  const Body& b = a->b;
  Start(a);
  const glm::vec3 lua = b.restWorld[b.J("leftUpperArm")];
  const glm::vec3 rua = b.restWorld[b.J("rightUpperArm")];
  const float l1 = glm::length(b.restWorld[b.J("leftLowerArm")] - lua);
  // Front face of the left biceps at 0.8 of the upper arm, fingers outwards and back around it;
  // the elbow pole forward-out-down keeps the right forearm in front of the left one.
  Author::Touch right{
      LimbKind::kRightArm,
      {"leftUpperArm", lua + glm::vec3(0.8f * l1, 0, 0), {0.3f, 0.2f, 1}, {"leftUpperArm"}, true},
      {1, 0, -0.5f},
      {-1, -0.88f, 0.6f}};
  // Front face of the right upper arm at half its length, fingers outwards; the elbow pole stays
  // closer to the body so the left forearm lies behind the right one, just off the chest.
  Author::Touch left{
      LimbKind::kLeftArm,
      {"rightUpperArm", rua + glm::vec3(-0.5f * l1, 0, 0), {0, 0.5f, 0.85f}, {"rightUpperArm"},
       true},
      {-1, 0, 0},
      {0.79f, -1, 0.25f}};
  // Seed: each palm at a point in front of the opposite arm (relative to the shoulders), so the
  // upper arms are already forward when the targets are first cast on them.
  Pose base = a->Neutral();
  if (!a->status.ok()) return;
  const Placement seedRight{LimbKind::kRightArm, lua + glm::vec3(0.006f, -0.195f, 0.17f),
                            glm::normalize(right.anchor.directionRest), right.alongHint,
                            right.pole};
  const Placement seedLeft{LimbKind::kLeftArm, rua + glm::vec3(0.024f, -0.125f, 0.14f),
                           glm::normalize(left.anchor.directionRest), left.alongHint, left.pole};
  a->status = PlaceLimb(b, seedRight, 0.0f, &base);
  if (a->status.ok()) a->status = PlaceLimb(b, seedLeft, 0.0f, &base);
  auto alternate = [&](Pose* p, float clearance, int passes) {
    for (int it = 0; it < passes; ++it) {
      a->Contact(p, {right}, {}, {}, nullptr, clearance);
      a->Contact(p, {left}, {}, {}, nullptr, clearance);
    }
  };
  Pose approach = base;
  alternate(&approach, 0.08f, 3);
  const std::vector<std::string> rightHand = {"rightHand"}, leftUpper = {"leftUpperArm"};
  const std::vector<std::string> leftHand = {"leftHand"}, rightUpper = {"rightUpperArm"};
  const std::vector<int> every =
      PartIds(b, Concat(kTrunk, {"leftHand", "leftLowerArm", "leftUpperArm", "rightHand",
                                 "rightLowerArm", "rightUpperArm"}));
  // The smallest clearance (2, 4, 6, 8 mm) at which the pose is free of interpenetration.
  Pose touch = base;
  bool found = false;
  for (int step = 1; step <= 4 && !found && a->status.ok(); ++step) {
    touch = base;
    alternate(&touch, 0.002f * static_cast<float>(step), 6);
    Evaluated ev;
    if (a->status.ok()) a->status = Evaluate(b, touch, &ev);
    if (!a->status.ok()) return;
    int inside = 0;
    for (size_t i = 0; i < every.size(); ++i)
      for (size_t j = i + 1; j < every.size(); ++j)
        inside += MeasurePairs(b, ev.parts, {every[i]}, {every[j]}, 0.01f).insideCount;
    const SkinGap r =
        MeasurePairs(b, ev.parts, PartIds(b, rightHand), PartIds(b, leftUpper), 0.05f);
    const SkinGap l =
        MeasurePairs(b, ev.parts, PartIds(b, leftHand), PartIds(b, rightUpper), 0.05f);
    found = inside == 0 && r.distance < kMaxGap && l.distance < kMaxGap;
  }
  if (!a->status.ok()) return;
  if (!found) {
    a->status = Status::Error(a->motion + ": no crossed-arms pose with both hands on the arms");
    return;
  }
  // Add() measures both hand contacts again on the final pose.
  const std::vector<ContactResult> c = {ContactResult{rightHand, leftUpper, 0.0f},
                                        ContactResult{leftHand, rightUpper, 0.0f}};
  a->Add(1.3f, approach);
  a->Add(1.9f, touch, c);
  a->Add(3.1f, touch, c);
  a->Add(3.6f, approach);
  a->Add(4.3f, a->Neutral());
}

void Clapping(Author* a) {
  const Body& b = a->b;
  Start(a);
  const glm::vec3 chest = b.restWorld[b.J("upperChest")];
  // Both palms meet on the mid-sagittal plane 35 cm in front of the chest: the "surface" of each
  // placement is that plane (normal towards the hand), moved together by the solver.
  Placement left{LimbKind::kLeftArm,
                 chest + glm::vec3(0, -0.05f, 0.35f),
                 {1, 0, 0},
                 {0, 0.5f, 1},
                 {1, -1, -0.3f}};
  Placement right{LimbKind::kRightArm,
                  chest + glm::vec3(0, -0.05f, 0.35f),
                  {-1, 0, 0},
                  {0, 0.5f, 1},
                  {-1, -1, -0.3f}};
  Pose apart = a->Neutral();
  if (!a->status.ok()) return;
  a->status = PlaceLimb(b, left, 0.12f, &apart);
  if (a->status.ok()) a->status = PlaceLimb(b, right, 0.12f, &apart);
  Pose clap = a->Neutral();
  ContactResult r;
  if (a->status.ok())
    a->status = SolveContact(b, {left, right}, {"leftHand"}, {"rightHand"}, &clap, &r, a->motion);
  if (!a->status.ok()) return;
  float t = 1.2f;
  for (int i = 0; i < 3; ++i) {
    a->Add(t, apart);
    a->Add(t + 0.3f, clap, {r});
    a->Add(t + 0.8f, clap, {r});
    t += 1.1f;
  }
  a->Add(t, apart);
  a->Add(t + 0.6f, a->Neutral());
}

void HandOnOppositeShoulder(Author* a) {
  const Body& b = a->b;
  Start(a);
  const glm::vec3 lua = b.restWorld[b.J("leftUpperArm")];
  Author::Touch t{
      LimbKind::kRightArm,
      {"leftUpperArm", lua + glm::vec3(-0.02f, 0, 0), {-0.15f, 1, 0.1f}, {"leftUpperArm", "torso"}},
      {0.4f, 0, -1},
      {0, -1, 0.6f}};
  Pose approach = a->Neutral();
  a->Contact(&approach, {t}, {}, {}, nullptr, 0.08f);
  Pose touch = a->Neutral();
  std::vector<ContactResult> c;
  a->Contact(&touch, {t}, {"rightHand"}, Concat(kTrunk, {"leftUpperArm"}), &c);
  a->Add(1.4f, approach);
  a->Add(2.0f, touch, c);
  a->Add(3.1f, touch, c);
  a->Add(3.6f, approach);
  a->Add(4.3f, a->Neutral());
}

void ScratchBackOfHead(Author* a) {
  const Body& b = a->b;
  Start(a);
  auto touch = [&](float height) {
    return Author::Touch{
        LimbKind::kRightArm,
        {"head", HeadPoint(b, height, b.headCenterZ), {-0.2f, 0.15f, -1}, {"head"}},
        {0.3f, 1, 0},
        {-1, 0.4f, 0.3f}};
  };
  Pose approach = a->Neutral();
  a->Contact(&approach, {touch(0.55f)}, {}, {}, nullptr, 0.08f);
  Pose up = a->Neutral(), down = a->Neutral();
  std::vector<ContactResult> cu, cd;
  a->Contact(&up, {touch(0.6f)}, {"rightHand"}, kHead, &cu);
  a->Contact(&down, {touch(0.48f)}, {"rightHand"}, kHead, &cd);
  a->Add(1.4f, approach);
  a->Add(2.0f, up, cu);
  a->Add(2.4f, down, cd);
  a->Add(2.8f, up, cu);
  a->Add(3.2f, down, cd);
  a->Add(3.6f, up, cu);
  a->Add(4.1f, approach);
  a->Add(4.8f, a->Neutral());
}

// Sitting on an invisible chair: thighs horizontal, shins vertical, feet flat where they stood.
Pose Sitting(const Author& a) {
  const Body& b = a.b;
  Pose p = a.Neutral();
  const float thigh =
      glm::length(b.restWorld[b.J("leftLowerLeg")] - b.restWorld[b.J("leftUpperLeg")]);
  const float shin = glm::length(b.restWorld[b.J("leftFoot")] - b.restWorld[b.J("leftLowerLeg")]);
  const int hips = b.J("hips");
  const float hipsAboveLegs = b.restWorld[hips].y - b.restWorld[b.J("leftUpperLeg")].y;
  p[hips].translation = {0, b.ankleY + shin + hipsAboveLegs, -thigh};
  a.Rot(&p, "leftUpperLeg", -90, 0, 0);
  a.Rot(&p, "rightUpperLeg", -90, 0, 0);
  a.Rot(&p, "leftLowerLeg", 90, 0, 0);
  a.Rot(&p, "rightLowerLeg", 90, 0, 0);
  a.Rot(&p, "spine", 8, 0, 0);
  a.Rot(&p, "leftUpperArm", 0, 0, -72);
  a.Rot(&p, "rightUpperArm", 0, 0, 72);
  return p;
}

void SittingHandsOnKnees(Author* a) {
  const Body& b = a->b;
  Start(a);
  const int lul = b.J("leftUpperLeg"), rul = b.J("rightUpperLeg");
  const float thigh = glm::length(b.restWorld[b.J("leftLowerLeg")] - b.restWorld[lul]);
  Author::Touch left{LimbKind::kLeftArm,
                     {"leftUpperLeg",
                      b.restWorld[lul] + glm::vec3(0, -0.82f * thigh, 0),
                      {0, 0, 1},
                      {"leftUpperLeg"}},
                     {0, -0.3f, 1},
                     {1, 0, -0.6f}};
  Author::Touch right{LimbKind::kRightArm,
                      {"rightUpperLeg",
                       b.restWorld[rul] + glm::vec3(0, -0.82f * thigh, 0),
                       {0, 0, 1},
                       {"rightUpperLeg"}},
                      {0, -0.3f, 1},
                      {-1, 0, -0.6f}};
  const Pose sit = Sitting(*a);
  Pose approach = sit;
  a->Contact(&approach, {left, right}, {}, {}, nullptr, 0.1f);
  Pose touch = sit;
  std::vector<ContactResult> c;
  a->Contact(&touch, {left}, {"leftHand"}, {"leftUpperLeg", "leftLowerLeg", "torso"}, &c);
  a->Contact(&touch, {right}, {"rightHand"}, {"rightUpperLeg", "rightLowerLeg", "torso"}, &c);
  a->Add(1.8f, approach);
  a->Add(2.4f, touch, c);
  a->Add(3.6f, touch, c);
  a->Add(4.2f, approach);
  a->Add(5.2f, a->Neutral());
}

void FootTouchingKnee(Author* a) {
  const Body& b = a->b;
  Start(a);
  const int rll = b.J("rightLowerLeg");
  // The left sole against the inner side of the right knee (tree pose), arms out for balance.
  Author::Touch foot{LimbKind::kLeftLeg,
                     {"rightLowerLeg",
                      b.restWorld[rll] + glm::vec3(0, 0.02f, 0),
                      {1, 0, 0.1f},
                      {"rightLowerLeg", "rightUpperLeg"}},
                     {0, -1, 0.4f},
                     {1, 0, 1}};
  Pose base = a->Neutral();
  a->Rot(&base, "leftUpperArm", 0, 0, -40);
  a->Rot(&base, "rightUpperArm", 0, 0, 40);
  Pose approach = base;
  a->Contact(&approach, {foot}, {}, {}, nullptr, 0.1f);
  Pose touch = base;
  std::vector<ContactResult> c;
  a->Contact(&touch, {foot}, {"leftFoot"}, {"rightLowerLeg", "rightUpperLeg", "rightFoot"}, &c);
  a->Add(1.4f, approach);
  a->Add(2.0f, touch, c);
  a->Add(3.2f, touch, c);
  a->Add(3.8f, approach);
  a->Add(4.6f, a->Neutral());
}

const MotionDef kMotions[] = {
    {"hand_over_mouth", "the right palm covers the mouth", HandOverMouth},
    {"hands_on_head", "both palms on top of the head", HandsOnHead},
    {"hands_on_belly", "both palms on the belly", HandsOnBelly},
    {"hands_on_hips", "both hands on the hips, elbows out", HandsOnHips},
    {"arms_crossed", "arms folded: forearms across the chest, each hand on the other upper arm",
     ArmsCrossed},
    {"clapping", "three claps in front of the chest", Clapping},
    {"hand_on_opposite_shoulder", "the right hand on the left shoulder", HandOnOppositeShoulder},
    {"scratch_back_of_head", "the right hand scratches the back of the head", ScratchBackOfHead},
    {"sitting_hands_on_knees", "sits down and puts both hands on the knees", SittingHandsOnKnees},
    {"foot_touching_knee", "the left sole touches the inner side of the right knee",
     FootTouchingKnee},
};

Status MakeBody(const Asset& performer, Body* b) {
  b->asset = &performer;
  const Skeleton& sk = performer.skeleton;
  if (sk.jointCount() > 32) return Status::Error("motion library: unexpected skeleton");
  std::vector<glm::mat4> global(sk.jointCount());
  EGOMAP_RETURN_IF_ERROR(ComputeGlobalMatrices(sk, sk.restLocal, global));
  for (int j = 0; j < sk.jointCount(); ++j) b->restWorld[j] = PositionOf(global[j]);
  const char* needed[] = {"hips",         "spine",        "upperChest", "head",
                          "leftUpperArm", "leftLowerArm", "leftHand",   "rightHand",
                          "leftUpperLeg", "leftLowerLeg", "leftFoot",   "rightLowerLeg"};
  for (const char* n : needed)
    if (sk.FindJoint(n) < 0)
      return Status::Error(std::string("motion library: the performer has no joint ") + n);
  {
    PosedParts rest;
    EGOMAP_RETURN_IF_ERROR(PoseParts(performer, global, &rest));
    const size_t n = performer.meshes.size();
    b->joinedAtRest.assign(n, std::vector<char>(n, 0));
    for (size_t i = 0; i < n; ++i)
      for (size_t j = i + 1; j < n; ++j)
        if (MeasureGap(performer, rest, {static_cast<int>(i)}, {static_cast<int>(j)}, 0.001f)
                .penetrating)
          b->joinedAtRest[i][j] = b->joinedAtRest[j][i] = 1;
  }
  const char* parts[] = {"head", "leftHand", "leftFoot", "torso"};
  for (const char* n : parts)
    if (FindPart(performer, n) < 0)
      return Status::Error(std::string("motion library: the performer has no part ") + n);
  const MeshPrimitive& head = performer.meshes[FindPart(performer, "head")];
  float minY = 1e9f, maxY = -1e9f, minZ = 1e9f, maxZ = -1e9f;
  for (const glm::vec3& p : head.positions) {
    minY = std::min(minY, p.y);
    maxY = std::max(maxY, p.y);
    minZ = std::min(minZ, p.z);
    maxZ = std::max(maxZ, p.z);
  }
  b->chinY = minY;
  b->height = maxY;
  b->headSize = maxY - minY;
  b->headCenterZ = 0.5f * (minZ + maxZ) - 0.05f * b->headSize;
  // Hand length and palm depth from the left hand's skin (the hand joint is the wrist).
  const glm::vec3 wrist = b->restWorld[sk.FindJoint("leftHand")];
  const MeshPrimitive& hand = performer.meshes[FindPart(performer, "leftHand")];
  float tip = 0.0f;
  for (const glm::vec3& p : hand.positions) tip = std::max(tip, p.x - wrist.x);
  b->handLength = tip;
  float palm = 0.0f;
  for (const glm::vec3& p : hand.positions)
    if (std::fabs(p.x - wrist.x - 0.45f * tip) < 0.1f * tip) palm = std::max(palm, wrist.y - p.y);
  b->palmDepth = palm;
  const glm::vec3 ankle = b->restWorld[sk.FindJoint("leftFoot")];
  const MeshPrimitive& foot = performer.meshes[FindPart(performer, "leftFoot")];
  float back = 0.0f, front = 0.0f;
  for (const glm::vec3& p : foot.positions) {
    back = std::max(back, ankle.z - p.z);
    front = std::max(front, p.z - ankle.z);
  }
  b->heelBack = back;
  b->footLength = back + front;
  b->ankleY = ankle.y;
  return Status::Ok();
}

float SmoothStep01(float x) { return x * x * (3.0f - 2.0f * x); }

// Samples keys at 30 fps into LINEAR tracks for every joint (rotation) and the hips translation.
AnimationClip Sample(const Body& b, const std::string& name, const std::vector<Key>& keys,
                     std::vector<AuthoredContact>* contacts) {
  AnimationClip clip;
  clip.name = name;
  clip.frameRate = kFps;
  const float duration = keys.back().time;
  const int frames = static_cast<int>(std::lround(duration * kFps)) + 1;
  clip.duration = static_cast<float>(frames - 1) / kFps;
  const int hips = b.J("hips");
  const int joints = b.asset->skeleton.jointCount() - 1;  // all but the "body" mesh node
  for (int j = 0; j < joints; ++j) {
    Track t;
    t.joint = j;
    t.path = TrackPath::kRotation;
    clip.tracks.push_back(t);
  }
  Track translation;
  translation.joint = hips;
  translation.path = TrackPath::kTranslation;
  clip.tracks.push_back(translation);
  std::vector<glm::quat> previous(joints, glm::quat(1, 0, 0, 0));
  for (int f = 0; f < frames; ++f) {
    const float time = static_cast<float>(f) / kFps;
    size_t k = 0;
    while (k + 2 < keys.size() && keys[k + 1].time <= time) ++k;
    const Key& a = keys[k];
    const Key& c = keys[std::min(k + 1, keys.size() - 1)];
    float s = c.time > a.time ? (time - a.time) / (c.time - a.time) : 0.0f;
    s = SmoothStep01(std::min(1.0f, std::max(0.0f, s)));
    for (int j = 0; j < joints; ++j) {
      const glm::quat qa = a.pose[j].rotation;
      const glm::quat qc = SameHemisphere(c.pose[j].rotation, qa);
      glm::quat q = glm::normalize(glm::slerp(qa, qc, s));
      q = SameHemisphere(q, previous[j]);  // continuous quaternion tracks
      previous[j] = q;
      clip.tracks[j].times.push_back(time);
      clip.tracks[j].values.push_back(glm::vec4(q.x, q.y, q.z, q.w));
    }
    const glm::vec3 p = glm::mix(a.pose[hips].translation, c.pose[hips].translation, s);
    clip.tracks.back().times.push_back(time);
    clip.tracks.back().values.push_back(glm::vec4(p, 0.0f));
  }
  for (const Key& key : keys) {
    for (const ContactResult& r : key.contacts) {
      AuthoredContact c;
      c.frame = static_cast<int>(std::lround(key.time * kFps));
      c.effectorParts = r.effector;
      c.bodyParts = r.body;
      c.gap = r.gap;
      contacts->push_back(c);
    }
  }
  return clip;
}

}  // namespace

std::vector<std::string> MotionNames() {
  std::vector<std::string> names;
  for (const MotionDef& m : kMotions) names.push_back(m.name);
  return names;
}

Expected<std::vector<GeneratedMotion>> GenerateMotions(const Asset& performer) {
  Body b;
  EGOMAP_RETURN_IF_ERROR(MakeBody(performer, &b));
  std::vector<GeneratedMotion> out;
  for (const MotionDef& def : kMotions) {
    Author author{b, def.name, {}, Status::Ok()};
    def.build(&author);
    if (!author.status.ok()) return author.status;
    for (size_t k = 0; k < author.keys.size(); ++k) {
      // Keys sit exactly on frames so the contact frames are the solved poses.
      author.keys[k].time = std::round(author.keys[k].time * kFps) / kFps;
      if (k > 0 && author.keys[k].time <= author.keys[k - 1].time)
        return Status::Error(std::string(def.name) + ": key times must increase");
    }
    GeneratedMotion m;
    m.name = def.name;
    m.description = def.description;
    m.clip = Sample(b, def.name, author.keys, &m.contacts);
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace egomap
