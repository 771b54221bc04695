// Embind bindings of the egomap core for the browser and Node (wasm/README.md documents the JS API
// that wasm/egomap.js builds on top of these).
//
// Conventions:
// - No exceptions: a failing call returns null / false and leaves its message in LastError(); the
//   JS wrapper turns that into a JS Error with the same text as the native CLI prints.
// - Bulk data lives in buffers allocated once per object; JS reads and writes them through
//   Float32Array / Int32Array views on the wasm heap (addresses from the *Ptr() methods), so the
//   per-frame path allocates nothing on either side.
#include <emscripten/bind.h>
#include <emscripten/val.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "egomap/asset.h"
#include "egomap/body_surface.h"
#include "egomap/character.h"
#include "egomap/clip_util.h"
#include "egomap/humanoid.h"
#include "egomap/io.h"
#include "egomap/math.h"
#include "egomap/measurements.h"
#include "egomap/metrics.h"
#include "egomap/retarget_options.h"
#include "egomap/skin_contacts.h"
#include "egomap/retargeter.h"
#include "egomap/rig.h"
#include "egomap/skeleton.h"

namespace egomap::wasm {
namespace {

using emscripten::val;

std::string& LastErrorStorage() {
  static std::string message;
  return message;
}

void SetLastError(const std::string& message) { LastErrorStorage() = message; }

// True when `status` is Ok; else false with its message left in LastError() (the shape of every
// bool-returning binding).
bool Succeeded(const Status& status) {
  if (status.ok()) return true;
  SetLastError(status.message());
  return false;
}

// The message for a clip index outside [0, count), as every clip-taking binding says it.
std::string ClipIndexError(int index, size_t count) {
  return "clip index " + std::to_string(index) + " out of range (the file has " +
         std::to_string(count) + " clips)";
}

uint32_t Address(const void* p) { return static_cast<uint32_t>(reinterpret_cast<uintptr_t>(p)); }

// Copies a JS Uint8Array (or any array-like of bytes) into wasm memory. The wrapper checks the
// type; a JS string would arrive UTF-8 encoded, which is why bytes never travel as strings.
std::vector<uint8_t> BytesFromJs(const val& array) {
  const size_t size = array["length"].as<size_t>();
  std::vector<uint8_t> bytes(size);
  // The view is made after the vector exists: allocation may grow (and move) the heap.
  val heapView(emscripten::typed_memory_view(size, bytes.data()));
  heapView.call<void>("set", array);
  return bytes;
}

// Copies wasm bytes into a fresh JS Uint8Array that owns its memory.
val BytesToJs(const std::vector<uint8_t>& bytes) {
  val heapView(emscripten::typed_memory_view(bytes.size(), bytes.data()));
  return val::global("Uint8Array").new_(heapView);
}

void WriteTransform(const Transform& t, int joint, float* rotationXyzw, float* translation,
                    float* scale) {
  QuatToXyzw(t.rotation, rotationXyzw + 4 * joint);
  for (int k = 0; k < 3; ++k) {
    translation[3 * joint + k] = t.translation[k];
    scale[3 * joint + k] = t.scale[k];
  }
}

Transform ReadTransform(int joint, const float* rotationXyzw, const float* translation,
                        const float* scale) {
  Transform t;
  t.rotation = QuatFromXyzw(rotationXyzw + 4 * joint);
  t.translation =
      glm::vec3(translation[3 * joint], translation[3 * joint + 1], translation[3 * joint + 2]);
  t.scale = glm::vec3(scale[3 * joint], scale[3 * joint + 1], scale[3 * joint + 2]);
  return t;
}

// Local pose buffers of one skeleton as flat float arrays (rotation xyzw, translation, scale).
struct PoseBuffers {
  std::vector<float> rotationXyzw;
  std::vector<float> translation;
  std::vector<float> scale;

  void Resize(int jointCount) {
    rotationXyzw.assign(4 * static_cast<size_t>(jointCount), 0.0f);
    translation.assign(3 * static_cast<size_t>(jointCount), 0.0f);
    scale.assign(3 * static_cast<size_t>(jointCount), 1.0f);
  }
  void Store(Span<const Transform> local) {
    for (size_t i = 0; i < local.size(); ++i) {
      WriteTransform(local[i], static_cast<int>(i), rotationXyzw.data(), translation.data(),
                     scale.data());
    }
  }
  void Load(Span<Transform> localOut) const {
    for (size_t i = 0; i < localOut.size(); ++i) {
      localOut[i] =
          ReadTransform(static_cast<int>(i), rotationXyzw.data(), translation.data(), scale.data());
    }
  }
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Clips

class ClipHandle {
 public:
  explicit ClipHandle(AnimationClip clip) : clip_(std::move(clip)) {}
  std::string name() const { return clip_.name; }
  float duration() const { return clip_.duration; }
  float frameRate() const { return clip_.frameRate; }
  int frameCount() const { return clip_.frameCount(); }
  int trackCount() const { return static_cast<int>(clip_.tracks.size()); }
  const AnimationClip& clip() const { return clip_; }

 private:
  AnimationClip clip_;
};

class ClipList {
 public:
  void push(const ClipHandle& clip) { clips_.push_back(clip.clip()); }
  int size() const { return static_cast<int>(clips_.size()); }
  const std::vector<AnimationClip>& clips() const { return clips_; }

 private:
  std::vector<AnimationClip> clips_;
};

// ---------------------------------------------------------------------------------------------
// Assets

class AssetHandle {
 public:
  AssetHandle(Asset asset, std::string name)
      : asset_(std::make_shared<Asset>(std::move(asset))), name_(std::move(name)) {
    const int n = asset_->skeleton.jointCount();
    pose_.Resize(n);
    local_.resize(static_cast<size_t>(n));
    pose_.Store(asset_->skeleton.restLocal);
  }

  std::string format() const { return FormatName(asset_->format); }
  // The name given at load time ("" = none); messages about this asset start with "name: ".
  const std::string& name() const { return name_; }
  std::string Prefixed(const std::string& message) const {
    return name_.empty() ? message : name_ + ": " + message;
  }
  int jointCount() const { return asset_->skeleton.jointCount(); }
  std::string jointName(int i) const { return InRange(i) ? asset_->skeleton.names[i] : ""; }
  int parent(int i) const { return InRange(i) ? asset_->skeleton.parents[i] : -1; }
  int sourceIndex(int i) const { return InRange(i) ? asset_->skeleton.sourceIndex[i] : -1; }
  int clipCount() const { return static_cast<int>(asset_->clips.size()); }
  int meshCount() const { return static_cast<int>(asset_->meshes.size()); }
  int skinCount() const { return static_cast<int>(asset_->skins.size()); }
  std::string units() const { return asset_->units; }
  float unitScale() const { return asset_->unitScale; }
  int warningCount() const { return static_cast<int>(asset_->warnings.size()); }
  std::string warning(int i) const {
    return i >= 0 && i < warningCount() ? asset_->warnings[i] : "";
  }
  bool hasHumanoidHint() const { return asset_->hasHumanoidHint; }

  // A copy of clip `i` (null + LastError when out of range).
  ClipHandle* clip(int i) const {
    if (i < 0 || i >= clipCount()) {
      SetLastError(ClipIndexError(i, asset_->clips.size()));
      return nullptr;
    }
    return new ClipHandle(asset_->clips[i]);
  }

  // Samples clip `clipIndex` at `time` seconds into the pose buffers (no allocation).
  bool sampleClip(int clipIndex, float time) {
    if (clipIndex < 0 || clipIndex >= clipCount()) {
      SetLastError(ClipIndexError(clipIndex, asset_->clips.size()));
      return false;
    }
    if (!Succeeded(SampleClip(asset_->skeleton, asset_->clips[clipIndex], time, local_)))
      return false;
    pose_.Store(local_);
    return true;
  }
  // Resets the pose buffers to the file's rest (default) local transforms.
  void resetPose() { pose_.Store(asset_->skeleton.restLocal); }

  uint32_t rotationsPtr() const { return Address(pose_.rotationXyzw.data()); }
  uint32_t translationsPtr() const { return Address(pose_.translation.data()); }
  uint32_t scalesPtr() const { return Address(pose_.scale.data()); }

  const std::shared_ptr<Asset>& shared() const { return asset_; }

 private:
  bool InRange(int i) const { return i >= 0 && i < jointCount(); }
  std::shared_ptr<Asset> asset_;
  std::string name_;
  PoseBuffers pose_;
  std::vector<Transform> local_;
};

// resourceUris / resourceBytes: the files a .gltf names (its .bin, its images), same length.
AssetHandle* LoadAssetJs(const val& bytes, const std::string& formatHint, const std::string& name,
                         const val& resourceUris, const val& resourceBytes) {
  std::vector<uint8_t> data = BytesFromJs(bytes);
  LoadOptions options;
  options.formatHint = formatHint;
  options.name = name;
  const int resources = resourceUris.isArray() ? resourceUris["length"].as<int>() : 0;
  for (int i = 0; i < resources; ++i)
    options.resources.push_back(
        {resourceUris[i].as<std::string>(), BytesFromJs(resourceBytes[i])});
  Expected<Asset> asset = LoadAsset(Span<const uint8_t>(data.data(), data.size()), options);
  if (!asset.ok()) {
    // The loader's message already names the file (options.name), as the CLI's does.
    SetLastError(asset.message());
    return nullptr;
  }
  return new AssetHandle(std::move(asset.value()), name);
}

// ---------------------------------------------------------------------------------------------
// Characters

class CharacterHandle {
 public:
  // `asset`: the file (or a rig's one-skin Asset) the character was built from: its skin for the
  // skin contact metrics; none: measured on the body surface (skin_contacts.h).
  CharacterHandle(Character character, std::shared_ptr<const Asset> asset = nullptr)
      : character_(std::make_shared<const Character>(std::move(character))),
        asset_(std::move(asset)) {}
  std::string name() const { return character_->name; }
  int jointCount() const { return character_->skeleton.jointCount(); }
  std::string jointName(int i) const {
    return i >= 0 && i < jointCount() ? character_->skeleton.names[i] : "";
  }
  int parent(int i) const {
    return i >= 0 && i < jointCount() ? character_->skeleton.parents[i] : -1;
  }
  // Joint of canonical bone `bone` (HumanBone order), -1 when not present.
  int humanoidJoint(int bone) const {
    return bone >= 0 && bone < kHumanBoneCount ? character_->humanoid.joint[bone] : -1;
  }
  int resolvedJoint(int bone) const {
    return bone >= 0 && bone < kHumanBoneCount ? character_->resolvedJoint[bone] : -1;
  }
  float height() const { return character_->height; }
  float hipsHeight() const { return character_->hipsHeight; }
  // The body's facing at rest (unit, horizontal), in the rig's space: axis 0, 1, 2 = x, y, z.
  float forward(int axis) const {
    return axis >= 0 && axis < 3 ? character_->forwardWorld[axis] : 0.0f;
  }
  std::string surfaceSource() const { return character_->surface.source; }
  float capsuleRadius(int segment) const {
    return segment >= 0 && segment < kLimbSegmentCount ? character_->surface.capsuleRadius[segment]
                                                       : 0.0f;
  }
  const std::shared_ptr<const Character>& shared() const { return character_; }
  const std::shared_ptr<const Asset>& asset() const { return asset_; }

 private:
  std::shared_ptr<const Character> character_;
  std::shared_ptr<const Asset> asset_;
};

// mappingJson / measurementsJson: "" = none.
// Parses the optional mapping / measurements JSON into `options` (false + LastError on bad JSON).
bool ParseCharacterInputs(const std::string& mappingJson, const std::string& measurementsJson,
                          UserMapping* mapping, BodyMeasurements* measurements,
                          CharacterOptions* options) {
  if (!mappingJson.empty()) {
    Expected<UserMapping> parsed = ParseUserMapping(mappingJson);
    if (!parsed.ok()) {
      SetLastError(parsed.message());
      return false;
    }
    *mapping = parsed.value();
    options->mapping = mapping;
  }
  if (!measurementsJson.empty()) {
    Expected<BodyMeasurements> parsed = ParseMeasurementsJson(measurementsJson);
    if (!parsed.ok()) {
      SetLastError(parsed.message());
      return false;
    }
    *measurements = parsed.value();
    options->measurements = measurements;
  }
  return true;
}

CharacterHandle* BuildCharacterJs(const AssetHandle& asset, const std::string& name,
                                  const std::string& mappingJson,
                                  const std::string& measurementsJson) {
  CharacterOptions options;
  options.name = name;
  UserMapping mapping;
  BodyMeasurements measurements;
  if (!ParseCharacterInputs(mappingJson, measurementsJson, &mapping, &measurements, &options))
    return nullptr;
  Expected<Character> character = BuildCharacter(*asset.shared(), options);
  if (!character.ok()) {
    SetLastError(asset.Prefixed(character.message()));
    return nullptr;
  }
  return new CharacterHandle(std::move(character.value()), asset.shared());
}

// The fields of a JS rig object: absent (undefined or null) reads as empty.
struct RigArrays {
  const val& input;
  bool Has(const char* key) const {
    const val v = input[key];
    return !v.isUndefined() && !v.isNull();
  }
  std::vector<float> Floats(const char* key) const {
    return Has(key) ? emscripten::convertJSArrayToNumberVector<float>(input[key])
                    : std::vector<float>();
  }
  std::vector<int> Ints(const char* key) const {
    return Has(key) ? emscripten::convertJSArrayToNumberVector<int>(input[key]) : std::vector<int>();
  }
};

// One pose's transforms (rest or bind) of n joints; none given leaves *out empty. False +
// LastError on a wrong length.
bool ReadRigTransforms(const RigArrays& in, const char* t, const char* r, const char* sc, size_t n,
                       std::vector<Transform>* out, const char* what) {
  const std::vector<float> translation = in.Floats(t), rotation = in.Floats(r),
                           scale = in.Floats(sc);
  if (translation.empty() && rotation.empty() && scale.empty()) return true;
  if (translation.size() != 3 * n || rotation.size() != 4 * n ||
      (!scale.empty() && scale.size() != 3 * n)) {
    SetLastError("rig: " + std::string(what) + " needs 3 translation, 4 rotation (and 3 scale) "
                 "values per joint for " + std::to_string(n) + " joints, got " +
                 std::to_string(translation.size()) + ", " + std::to_string(rotation.size()) +
                 " and " + std::to_string(scale.size()));
    return false;
  }
  out->resize(n);
  for (size_t j = 0; j < n; ++j) {
    Transform& x = (*out)[j];
    x.translation = glm::vec3(translation[3 * j], translation[3 * j + 1], translation[3 * j + 2]);
    x.rotation = QuatFromXyzw(&rotation[4 * j]);
    if (!scale.empty()) x.scale = glm::vec3(scale[3 * j], scale[3 * j + 1], scale[3 * j + 2]);
  }
  return true;
}

// The optional skin: positions, 4 joints and 4 weights per vertex, triangles, bound joints.
bool ReadRigSkin(const RigArrays& in, Rig* rig) {
  const std::vector<float> positions = in.Floats("skinPositions");
  const std::vector<int> joints = in.Ints("skinJoints");
  const std::vector<float> weights = in.Floats("skinWeights");
  const size_t vertices = positions.size() / 3;
  if (positions.size() % 3 != 0 || joints.size() != 4 * vertices ||
      weights.size() != 4 * vertices) {
    SetLastError("rig: the skin needs 3 position, 4 joint and 4 weight values per vertex, got " +
                 std::to_string(positions.size()) + ", " + std::to_string(joints.size()) +
                 " and " + std::to_string(weights.size()));
    return false;
  }
  rig->skinPositions.resize(vertices);
  rig->skinJoints.resize(vertices);
  rig->skinWeights.resize(vertices);
  for (size_t v = 0; v < vertices; ++v) {
    rig->skinPositions[v] = glm::vec3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
    rig->skinJoints[v] = glm::ivec4(joints[4 * v], joints[4 * v + 1], joints[4 * v + 2],
                                    joints[4 * v + 3]);
    rig->skinWeights[v] = glm::vec4(weights[4 * v], weights[4 * v + 1], weights[4 * v + 2],
                                    weights[4 * v + 3]);
  }
  if (in.Has("skinTriangles"))
    rig->skinTriangles = emscripten::convertJSArrayToNumberVector<uint32_t>(in.input["skinTriangles"]);
  rig->skinBoundJoints = in.Ints("skinBoundJoints");
  return true;
}

// A Character from a rig given as typed arrays (rig.h; the JS wrapper documents the fields):
// names, parents, restTranslations / restRotations (xyzw) / restScales, optional bind* of the
// same shapes, optional skinPositions (3 per vertex), skinJoints (4 per vertex, -1 = none),
// skinWeights (4 per vertex), skinTriangles (3 per triangle), skinBoundJoints.
CharacterHandle* BuildCharacterFromRigJs(const val& input, const std::string& name,
                                         const std::string& mappingJson,
                                         const std::string& measurementsJson) {
  const RigArrays in{input};
  Rig rig;
  if (in.Has("names")) rig.names = emscripten::vecFromJSArray<std::string>(input["names"]);
  rig.parents = in.Ints("parents");
  const size_t n = rig.names.size();
  if (!ReadRigTransforms(in, "restTranslations", "restRotations", "restScales", n, &rig.restLocal,
                         "rest"))
    return nullptr;
  if (!ReadRigTransforms(in, "bindTranslations", "bindRotations", "bindScales", n, &rig.bindLocal,
                         "bind"))
    return nullptr;
  if (!ReadRigSkin(in, &rig)) return nullptr;

  CharacterOptions options;
  options.name = name;
  UserMapping mapping;
  BodyMeasurements measurements;
  if (!ParseCharacterInputs(mappingJson, measurementsJson, &mapping, &measurements, &options))
    return nullptr;
  // The rig's one-skin Asset is kept with the character: its skin for the skin contact metrics.
  Expected<Asset> asset = AssetFromRig(rig);
  Expected<Character> character =
      asset.ok() ? BuildCharacter(asset.value(), options) : Expected<Character>(asset.status());
  if (!character.ok()) {
    SetLastError(name.empty() ? character.message() : name + ": " + character.message());
    return nullptr;
  }
  return new CharacterHandle(std::move(character.value()),
                             std::make_shared<const Asset>(std::move(asset.value())));
}

// Clip `clipIndex` of `motion` moved onto the same-named joints of `character` (the CLI's
// --motion path), null + LastError when no animated joint matches.
ClipHandle* RemapClipJs(const AssetHandle& motion, int clipIndex,
                        const CharacterHandle& character) {
  const Asset& a = *motion.shared();
  if (clipIndex < 0 || clipIndex >= static_cast<int>(a.clips.size())) {
    SetLastError(motion.Prefixed(ClipIndexError(clipIndex, a.clips.size())));
    return nullptr;
  }
  Expected<AnimationClip> clip =
      RemapClipByName(a.skeleton, a.clips[clipIndex], character.shared()->skeleton);
  if (!clip.ok()) {
    SetLastError(motion.Prefixed(clip.message()));
    return nullptr;
  }
  return new ClipHandle(std::move(clip.value()));
}

// ---------------------------------------------------------------------------------------------
// Retargeter

namespace {

// Debug data of the last frame as flat arrays (layout documented in wasm/README.md).
struct DebugBuffers {
  int referencePointCount = 0;
  int referencePointCapacity = 0;
  int generation = 0;  // bumped when the reference point arrays move (JS rebuilds its views)
  std::vector<float> referenceSourceWorld, referenceTargetWorld, referenceCandidateWorld;
  std::vector<float> referenceImportance;
  std::vector<int32_t> referenceJoint, referenceElement;
  std::vector<float> targetPositionWorld = std::vector<float>(kEgocentricJointCount * 3, 0.0f);
  std::vector<float> solvedPositionWorld = std::vector<float>(kEgocentricJointCount * 3, 0.0f);
  int planeCount = 0;
  std::vector<float> planePointWorld, planeNormalWorld, planeSigma;
  std::vector<int32_t> planeConstrainedSegment, planeReferenceSegment;
  // [0] source, [1] target posed surfaces.
  std::array<std::vector<float>, 2> trunkVerticesWorld;
  std::array<std::vector<float>, 2> capsuleStartWorld, capsuleEndWorld, capsuleRadius;

  DebugBuffers() {
    ReserveReferencePoints(1024);  // the engine reports up to 8 joints x 64 points
    ReservePlanes(48);
    for (int s = 0; s < 2; ++s) {
      trunkVerticesWorld[s].assign(kTrunkVertexCount * 3, 0.0f);
      capsuleStartWorld[s].assign(kLimbSegmentCount * 3, 0.0f);
      capsuleEndWorld[s].assign(kLimbSegmentCount * 3, 0.0f);
      capsuleRadius[s].assign(kLimbSegmentCount, 0.0f);
    }
  }
  void ReserveReferencePoints(int capacity) {
    referencePointCapacity = capacity;
    const size_t n = static_cast<size_t>(capacity);
    referenceSourceWorld.assign(3 * n, 0.0f);
    referenceTargetWorld.assign(3 * n, 0.0f);
    referenceCandidateWorld.assign(3 * n, 0.0f);
    referenceImportance.assign(n, 0.0f);
    referenceJoint.assign(n, 0);
    referenceElement.assign(n, 0);
    ++generation;
  }
  void ReservePlanes(int capacity) {
    const size_t n = static_cast<size_t>(capacity);
    planePointWorld.assign(3 * n, 0.0f);
    planeNormalWorld.assign(3 * n, 0.0f);
    planeSigma.assign(n, 0.0f);
    planeConstrainedSegment.assign(n, 0);
    planeReferenceSegment.assign(n, 0);
    ++generation;
  }

  static void Put(std::vector<float>& v, size_t i, const glm::vec3& p) {
    v[3 * i] = p.x;
    v[3 * i + 1] = p.y;
    v[3 * i + 2] = p.z;
  }

  void Store(const RetargetDebug& d) {
    const int points = static_cast<int>(d.referencePoints.size());
    // Grows only if the engine ever reports more points than 8 joints x all elements.
    if (points > referencePointCapacity) ReserveReferencePoints(points);
    referencePointCount = points;
    for (int i = 0; i < points; ++i) {
      const ReferencePointDebug& r = d.referencePoints[i];
      Put(referenceSourceWorld, i, r.sourceWorld);
      Put(referenceTargetWorld, i, r.targetWorld);
      Put(referenceCandidateWorld, i, r.candidateWorld);
      referenceImportance[i] = r.importance;
      referenceJoint[i] = r.joint;
      referenceElement[i] = r.element;
    }
    for (int j = 0; j < kEgocentricJointCount; ++j) {
      Put(targetPositionWorld, j, d.targetPositionWorld[j]);
      Put(solvedPositionWorld, j, d.solvedPositionWorld[j]);
    }
    const int planes = static_cast<int>(d.planes.size());
    if (planes > static_cast<int>(planeSigma.size())) ReservePlanes(planes);
    planeCount = planes;
    for (int i = 0; i < planes; ++i) {
      const PlaneDebug& p = d.planes[i];
      Put(planePointWorld, i, p.pointWorld);
      Put(planeNormalWorld, i, p.normalWorld);
      planeSigma[i] = p.sigma;
      planeConstrainedSegment[i] = p.constrainedSegment;
      planeReferenceSegment[i] = p.referenceSegment;
    }
    const PosedSurface* surfaces[2] = {&d.sourceSurface, &d.targetSurface};
    for (int s = 0; s < 2; ++s) {
      for (int v = 0; v < kTrunkVertexCount; ++v) {
        Put(trunkVerticesWorld[s], v, surfaces[s]->verticesWorld[v]);
      }
      for (int c = 0; c < kLimbSegmentCount; ++c) {
        Put(capsuleStartWorld[s], c, surfaces[s]->capsules[c].startWorld);
        Put(capsuleEndWorld[s], c, surfaces[s]->capsules[c].endWorld);
        capsuleRadius[s][c] = surfaces[s]->capsules[c].radius;
      }
    }
  }
};

}  // namespace

class RetargeterHandle {
 public:
  RetargeterHandle(std::unique_ptr<Retargeter> retargeter, std::shared_ptr<const Character> source,
                   std::shared_ptr<const Character> target, bool debugEnabled,
                   std::shared_ptr<const Asset> sourceAsset, std::shared_ptr<const Asset> targetAsset)
      : retargeter_(std::move(retargeter)),
        source_(std::move(source)),
        target_(std::move(target)),
        debugEnabled_(debugEnabled) {
    sourceAsset_ = std::move(sourceAsset);
    targetAsset_ = std::move(targetAsset);
    const int ns = source_->skeleton.jointCount();
    const int nt = target_->skeleton.jointCount();
    sourceLocal_.resize(static_cast<size_t>(ns));
    targetLocal_.resize(static_cast<size_t>(nt));
    sourcePose_.Resize(ns);
    targetPose_.Resize(nt);
    // Joints the caller does not animate keep the file's rest transforms, as SampleClip does.
    sourcePose_.Store(source_->skeleton.restLocal);
    targetPose_.Store(target_->skeleton.restLocal);
  }

  int sourceJointCount() const { return source_->skeleton.jointCount(); }
  int targetJointCount() const { return target_->skeleton.jointCount(); }
  // The joint whose local translation is "the root translation": the humanoid hips.
  int sourceRootJoint() const { return source_->humanoid[HumanBone::kHips]; }
  int targetRootJoint() const { return target_->humanoid[HumanBone::kHips]; }
  std::string mode() const { return RetargetModeName(retargeter_->options().mode); }
  RetargetOptions options() const { return retargeter_->options(); }
  // The foot planting's temporal state: forget it (a seek), and whether a foot is planted.
  void reset() { retargeter_->Reset(); }
  bool footPlanted(int side) const { return retargeter_->FootPlanted(side); }
  bool setMode(const std::string& mode) {
    RetargetMode parsed;
    if (!ParseMode(mode, &parsed)) return false;
    retargeter_->SetMode(parsed);
    return true;
  }

  // Retargets the pose in the source buffers into the target buffers (no allocation);
  // frameSeconds: time since the previous frame (the foot planting, docs/choices.md).
  bool retarget(float frameSeconds) {
    sourcePose_.Load(sourceLocal_);
    if (!Succeeded(retargeter_->Retarget(sourceLocal_, targetLocal_, frameSeconds))) return false;
    targetPose_.Store(targetLocal_);
    if (debugEnabled_) debug_.Store(retargeter_->debug());
    return true;
  }

  // Fills the source buffers from the clip of `asset` at `time` (the asset must have the source's
  // skeleton: same joint count).
  bool sampleSource(const AssetHandle& asset, int clipIndex, float time) {
    const Asset& a = *asset.shared();
    if (a.skeleton.jointCount() != sourceJointCount()) {
      SetLastError("motion has " + std::to_string(a.skeleton.jointCount()) +
                   " joints but the source character has " + std::to_string(sourceJointCount()));
      return false;
    }
    if (clipIndex < 0 || clipIndex >= static_cast<int>(a.clips.size())) {
      SetLastError(ClipIndexError(clipIndex, a.clips.size()));
      return false;
    }
    if (!Succeeded(SampleClip(a.skeleton, a.clips[clipIndex], time, sourceLocal_))) return false;
    sourcePose_.Store(sourceLocal_);
    return true;
  }

  // Fills the source buffers from a clip on the source skeleton (e.g. from remapClip) at `time`.
  bool sampleClip(const ClipHandle& clip, float time) {
    if (!Succeeded(SampleClip(source_->skeleton, clip.clip(), time, sourceLocal_))) return false;
    sourcePose_.Store(sourceLocal_);
    return true;
  }

  ClipHandle* retargetClip(const ClipHandle& sourceClip) {
    Expected<AnimationClip> clip = retargeter_->RetargetClip(sourceClip.clip());
    if (!clip.ok()) {
      SetLastError("retarget: " + clip.message());  // as the CLI says it
      return nullptr;
    }
    return new ClipHandle(std::move(clip.value()));
  }

  // Contact metrics of the last frame (METHOD.md section 8, core/include/egomap/metrics.h), as
  // the CLI's eval measures them. The evaluator is made on first use; measuring allocates nothing.
  bool measureContacts() {
    if (!evaluator_) evaluator_ = std::make_unique<FrameEvaluator>(*source_, *target_);
    if (!Succeeded(evaluator_->Measure(sourceLocal_, targetLocal_, &metrics_))) return false;
    return true;
  }
  // The same frame on the skin (skin_contacts.h): source contacts, measured, kept, worst gap (share
  // of the target height) and worst depth beyond the source's (metres). Made on first use.
  bool measureSkinContacts() {
    if (!skinEvaluator_) {
      Expected<SkinContactEvaluator> e = SkinContactEvaluator::Create(
          *source_, sourceAsset_.get(), *target_, targetAsset_.get());
      if (!e.ok()) {
        SetLastError(e.message());
        return false;
      }
      skinEvaluator_ = std::make_unique<SkinContactEvaluator>(std::move(e.value()));
    }
    if (!Succeeded(skinEvaluator_->Measure(sourceLocal_, targetLocal_, &skinFrame_))) return false;
    return true;
  }
  int skinContactCount() const { return skinFrame_.count; }
  int skinMeasuredCount() const { return skinFrame_.measured; }
  int skinKeptCount() const { return skinFrame_.kept; }
  float skinMaxGap() const { return skinFrame_.maxGapShare; }
  float skinMaxExtraDepth() const { return skinFrame_.maxExtraDepth; }
  bool sourceIsSkin() const { return skinEvaluator_ && skinEvaluator_->source().isSkin(); }
  bool targetIsSkin() const { return skinEvaluator_ && skinEvaluator_->target().isSkin(); }

  int contactCount() const { return metrics_.contactCount; }
  float maxContactError() const { return metrics_.maxContactError; }
  // Mean over the joints in contact; -1 when none is.
  float meanContactError() const {
    if (metrics_.contactCount == 0) return -1.0f;
    float sum = 0.0f;
    for (int j = 0; j < kEgocentricJointCount; ++j) {
      if (metrics_.inContact[j]) sum += metrics_.contactError[j];
    }
    return sum / static_cast<float>(metrics_.contactCount);
  }
  // Per egocentric joint of the last measure: in contact on the source, the element it touches,
  // and the gap of the limb's surface to that element on the source and the target (metres).
  bool jointInContact(int j) const { return InJoints(j) && metrics_.inContact[j]; }
  int jointElement(int j) const { return InJoints(j) ? metrics_.element[j] : -1; }
  float jointSourceGap(int j) const { return InJoints(j) ? metrics_.sourceGap[j] : 0.0f; }
  float jointTargetGap(int j) const { return InJoints(j) ? metrics_.targetGap[j] : 0.0f; }
  float sourceHeight() const { return source_->height; }
  float targetHeight() const { return target_->height; }
  float trunkPenetration() const { return metrics_.trunkPenetration; }
  float capsulePenetration() const { return metrics_.capsulePenetration; }
  int orderViolations() const { return metrics_.orderViolations; }

  uint32_t sourceRotationsPtr() const { return Address(sourcePose_.rotationXyzw.data()); }
  uint32_t sourceTranslationsPtr() const { return Address(sourcePose_.translation.data()); }
  uint32_t sourceScalesPtr() const { return Address(sourcePose_.scale.data()); }
  uint32_t targetRotationsPtr() const { return Address(targetPose_.rotationXyzw.data()); }
  uint32_t targetTranslationsPtr() const { return Address(targetPose_.translation.data()); }
  uint32_t targetScalesPtr() const { return Address(targetPose_.scale.data()); }

  bool debugEnabled() const { return debugEnabled_; }
  int debugGeneration() const { return debug_.generation; }
  int referencePointCount() const { return debug_.referencePointCount; }
  int referencePointCapacity() const { return debug_.referencePointCapacity; }
  int planeCount() const { return debug_.planeCount; }
  int planeCapacity() const { return static_cast<int>(debug_.planeSigma.size()); }
  // Addresses of the debug arrays, by name (layout in wasm/README.md).
  val debugLayout() const {
    val layout = val::object();
    layout.set("referenceSourceWorld", Address(debug_.referenceSourceWorld.data()));
    layout.set("referenceTargetWorld", Address(debug_.referenceTargetWorld.data()));
    layout.set("referenceCandidateWorld", Address(debug_.referenceCandidateWorld.data()));
    layout.set("referenceImportance", Address(debug_.referenceImportance.data()));
    layout.set("referenceJoint", Address(debug_.referenceJoint.data()));
    layout.set("referenceElement", Address(debug_.referenceElement.data()));
    layout.set("targetPositionWorld", Address(debug_.targetPositionWorld.data()));
    layout.set("solvedPositionWorld", Address(debug_.solvedPositionWorld.data()));
    layout.set("planePointWorld", Address(debug_.planePointWorld.data()));
    layout.set("planeNormalWorld", Address(debug_.planeNormalWorld.data()));
    layout.set("planeSigma", Address(debug_.planeSigma.data()));
    layout.set("planeConstrainedSegment", Address(debug_.planeConstrainedSegment.data()));
    layout.set("planeReferenceSegment", Address(debug_.planeReferenceSegment.data()));
    layout.set("sourceTrunkVerticesWorld", Address(debug_.trunkVerticesWorld[0].data()));
    layout.set("targetTrunkVerticesWorld", Address(debug_.trunkVerticesWorld[1].data()));
    layout.set("sourceCapsuleStartWorld", Address(debug_.capsuleStartWorld[0].data()));
    layout.set("targetCapsuleStartWorld", Address(debug_.capsuleStartWorld[1].data()));
    layout.set("sourceCapsuleEndWorld", Address(debug_.capsuleEndWorld[0].data()));
    layout.set("targetCapsuleEndWorld", Address(debug_.capsuleEndWorld[1].data()));
    layout.set("sourceCapsuleRadius", Address(debug_.capsuleRadius[0].data()));
    layout.set("targetCapsuleRadius", Address(debug_.capsuleRadius[1].data()));
    return layout;
  }

  static bool InJoints(int j) { return j >= 0 && j < kEgocentricJointCount; }

  static bool ParseMode(const std::string& mode, RetargetMode* out) {
    if (ParseRetargetMode(mode.empty() ? "egocentric" : mode.c_str(), out)) return true;
    SetLastError("unknown retarget mode '" + mode + "' (expected egocentric or baseline)");
    return false;
  }

 private:
  std::unique_ptr<Retargeter> retargeter_;
  std::shared_ptr<const Character> source_;
  std::shared_ptr<const Character> target_;
  bool debugEnabled_ = false;
  std::vector<Transform> sourceLocal_, targetLocal_;
  std::unique_ptr<FrameEvaluator> evaluator_;
  FrameContactMetrics metrics_;
  std::shared_ptr<const Asset> sourceAsset_, targetAsset_;
  std::unique_ptr<SkinContactEvaluator> skinEvaluator_;
  SkinContactFrame skinFrame_;
  PoseBuffers sourcePose_, targetPose_;
  DebugBuffers debug_;
};

// options: the RetargetOptions value object (every field; egomap.js merges the caller's options
// over defaultOptions()).
RetargeterHandle* CreateRetargeterJs(const CharacterHandle& source, const CharacterHandle& target,
                                     const RetargetOptions& options) {
  Expected<std::unique_ptr<Retargeter>> retargeter =
      Retargeter::Create(*source.shared(), *target.shared(), options);
  if (!retargeter.ok()) {
    SetLastError(retargeter.message());
    return nullptr;
  }
  return new RetargeterHandle(std::move(retargeter.value()), source.shared(), target.shared(),
                              options.debug, source.asset(), target.asset());
}

RetargetOptions DefaultOptions() { return RetargetOptions(); }

// The option list (retarget_options.h) for the JS wrapper's checks and the page's Method folder.
val OptionInfos() {
  val list = val::array();
  for (const RetargetOptionInfo& info : RetargetOptionInfos()) {
    val entry = val::object();
    entry.set("name", std::string(info.name));
    entry.set("type", std::string(OptionTypeName(info.type)));
    if (info.type == OptionType::kBool)
      entry.set("default", info.defaultValue != 0.0);
    else if (info.type == OptionType::kMode)
      entry.set("default", std::string(RetargetModeName(
                               static_cast<RetargetMode>(static_cast<int>(info.defaultValue)))));
    else
      entry.set("default", info.defaultValue);
    entry.set("min", info.minimum);
    entry.set("max", info.maximum);
    entry.set("minExclusive", info.bounds == OptionBounds::kOpen ||
                                  info.bounds == OptionBounds::kOpenMinimum);
    entry.set("maxExclusive", info.bounds == OptionBounds::kOpen ||
                                  info.bounds == OptionBounds::kOpenMaximum);
    entry.set("range", RetargetOptionRange(info));
    entry.set("flag", std::string(info.flag));
    entry.set("help", std::string(info.help));
    list.call<void>("push", entry);
  }
  return list;
}

std::string OptionsModeName(const RetargetOptions& options) {
  return RetargetModeName(options.mode);
}
// An unknown name leaves a value CheckRetargetOptions refuses ("mode must be egocentric or
// baseline"); the wrapper names the bad string before it gets here.
void SetOptionsMode(RetargetOptions& options, std::string name) {
  if (!ParseRetargetMode(name.c_str(), &options.mode)) options.mode = static_cast<RetargetMode>(-1);
}

template <class T>
void AddOptionField(emscripten::value_object<RetargetOptions>& object, const char* name,
                    T RetargetOptions::*field) {
  object.field(name, field);
}
void AddOptionField(emscripten::value_object<RetargetOptions>& object, const char* name,
                    RetargetMode RetargetOptions::*) {
  object.field(name, &OptionsModeName, &SetOptionsMode);
}

// ---------------------------------------------------------------------------------------------
// Writers and tables

// What the CLI writes (ExportGltf: the asset's own document with the clips), as a Uint8Array, or
// null + LastError. includeMeshes false = --animation-only.
val WriteGlbJs(const AssetHandle& asset, const ClipList& clips, bool includeMeshes,
               bool keepAnimations) {
  ExportOptions options;
  options.animationOnly = !includeMeshes;
  options.keepAnimations = keepAnimations;
  Expected<ExportedFiles> files = ExportGltf(*asset.shared(), clips.clips(), OutputFormat::kGlb, options);
  if (!files.ok()) {
    SetLastError(files.message());
    return val::null();
  }
  return BytesToJs(files->bytes);
}

// ExportClip, as `egomap retarget --out file.<format>` writes it: {bytes, files: [{uri, bytes}]}
// (files: what a .gltf names beside it), or null + LastError.
val ExportClipJs(const AssetHandle& asset, const CharacterHandle& character, const ClipHandle& clip,
                 const std::string& format, bool keepAnimations, bool animationOnly,
                 const std::string& bufferUri) {
  Expected<OutputFormat> f = ParseOutputFormat(format);
  if (!f.ok()) {
    SetLastError(f.message());
    return val::null();
  }
  ExportOptions options;
  options.keepAnimations = keepAnimations;
  options.animationOnly = animationOnly;
  if (!bufferUri.empty()) options.bufferUri = bufferUri;
  Expected<ExportedFiles> files =
      ExportClip(*asset.shared(), *character.shared(), clip.clip(), *f, options);
  if (!files.ok()) {
    SetLastError(files.message());
    return val::null();
  }
  val out = val::object();
  out.set("bytes", BytesToJs(files->bytes));
  val beside = val::array();
  for (size_t i = 0; i < files->beside.size(); ++i) {
    val file = val::object();
    file.set("uri", files->beside[i].first);
    file.set("bytes", BytesToJs(files->beside[i].second));
    beside.call<void>("push", file);
  }
  out.set("files", beside);
  return out;
}

std::string LastError() { return LastErrorStorage(); }
int HumanBoneCount() { return kHumanBoneCount; }
std::string HumanBoneNameJs(int bone) {
  return bone >= 0 && bone < kHumanBoneCount ? HumanBoneName(static_cast<HumanBone>(bone)) : "";
}
int TrunkVertexCount() { return kTrunkVertexCount; }
int EgocentricJointCount() { return kEgocentricJointCount; }
// The canonical bone of egocentric joint `joint` ("leftLowerArm", "leftHand", ...).
std::string EgocentricJointBoneJs(int joint) {
  return joint >= 0 && joint < kEgocentricJointCount ? HumanBoneName(EgocentricJointBone(joint))
                                                     : "";
}
int TrunkTriangleCount() { return kTrunkTriangleCount; }
int LimbSegmentCount() { return kLimbSegmentCount; }
std::string LimbSegmentNameJs(int segment) {
  return segment >= 0 && segment < kLimbSegmentCount
             ? LimbSegmentName(static_cast<LimbSegment>(segment))
             : "";
}
// The fixed trunk/head triangles as a flat Uint32Array of vertex ids (3 per triangle).
val TrunkTriangles() {
  const TrunkTopology& topology = GetTrunkTopology();
  std::array<uint32_t, kTrunkTriangleCount * 3> indices{};
  for (int t = 0; t < kTrunkTriangleCount; ++t) {
    for (int k = 0; k < 3; ++k) indices[3 * t + k] = topology.triangles[t][k];
  }
  val heapView(emscripten::typed_memory_view(indices.size(), indices.data()));
  return val::global("Uint32Array").new_(heapView);
}

}  // namespace egomap::wasm

EMSCRIPTEN_BINDINGS(egomap) {
  using namespace emscripten;
  using namespace egomap::wasm;

  {
    using egomap::RetargetOptions;
    value_object<RetargetOptions> options("RetargetOptions");
#define EGOMAP_BIND_OPTION(Type, Field, value, minimum, maximum, bounds, flag, help) \
  AddOptionField(options, #Field, &RetargetOptions::Field);
    EGOMAP_RETARGET_OPTIONS(EGOMAP_BIND_OPTION)
#undef EGOMAP_BIND_OPTION
  }

  class_<ClipHandle>("Clip")
      .function("name", &ClipHandle::name)
      .function("duration", &ClipHandle::duration)
      .function("frameRate", &ClipHandle::frameRate)
      .function("frameCount", &ClipHandle::frameCount)
      .function("trackCount", &ClipHandle::trackCount);

  class_<ClipList>("ClipList")
      .constructor<>()
      .function("push", &ClipList::push)
      .function("size", &ClipList::size);

  class_<AssetHandle>("Asset")
      .function("format", &AssetHandle::format)
      .function("name", &AssetHandle::name)
      .function("jointCount", &AssetHandle::jointCount)
      .function("jointName", &AssetHandle::jointName)
      .function("parent", &AssetHandle::parent)
      .function("sourceIndex", &AssetHandle::sourceIndex)
      .function("clipCount", &AssetHandle::clipCount)
      .function("meshCount", &AssetHandle::meshCount)
      .function("skinCount", &AssetHandle::skinCount)
      .function("units", &AssetHandle::units)
      .function("unitScale", &AssetHandle::unitScale)
      .function("warningCount", &AssetHandle::warningCount)
      .function("warning", &AssetHandle::warning)
      .function("hasHumanoidHint", &AssetHandle::hasHumanoidHint)
      .function("clip", &AssetHandle::clip, allow_raw_pointers())
      .function("sampleClip", &AssetHandle::sampleClip)
      .function("resetPose", &AssetHandle::resetPose)
      .function("rotationsPtr", &AssetHandle::rotationsPtr)
      .function("translationsPtr", &AssetHandle::translationsPtr)
      .function("scalesPtr", &AssetHandle::scalesPtr);

  class_<CharacterHandle>("Character")
      .function("name", &CharacterHandle::name)
      .function("jointCount", &CharacterHandle::jointCount)
      .function("jointName", &CharacterHandle::jointName)
      .function("parent", &CharacterHandle::parent)
      .function("humanoidJoint", &CharacterHandle::humanoidJoint)
      .function("resolvedJoint", &CharacterHandle::resolvedJoint)
      .function("height", &CharacterHandle::height)
      .function("hipsHeight", &CharacterHandle::hipsHeight)
      .function("forward", &CharacterHandle::forward)
      .function("surfaceSource", &CharacterHandle::surfaceSource)
      .function("capsuleRadius", &CharacterHandle::capsuleRadius);

  class_<RetargeterHandle>("Retargeter")
      .function("sourceJointCount", &RetargeterHandle::sourceJointCount)
      .function("targetJointCount", &RetargeterHandle::targetJointCount)
      .function("sourceRootJoint", &RetargeterHandle::sourceRootJoint)
      .function("targetRootJoint", &RetargeterHandle::targetRootJoint)
      .function("options", &RetargeterHandle::options)
      .function("mode", &RetargeterHandle::mode)
      .function("setMode", &RetargeterHandle::setMode)
      .function("retarget", &RetargeterHandle::retarget)
      .function("reset", &RetargeterHandle::reset)
      .function("footPlanted", &RetargeterHandle::footPlanted)
      .function("sampleSource", &RetargeterHandle::sampleSource)
      .function("sampleClip", &RetargeterHandle::sampleClip)
      .function("retargetClip", &RetargeterHandle::retargetClip, allow_raw_pointers())
      .function("measureContacts", &RetargeterHandle::measureContacts)
      .function("contactCount", &RetargeterHandle::contactCount)
      .function("measureSkinContacts", &RetargeterHandle::measureSkinContacts)
      .function("skinContactCount", &RetargeterHandle::skinContactCount)
      .function("skinMeasuredCount", &RetargeterHandle::skinMeasuredCount)
      .function("skinKeptCount", &RetargeterHandle::skinKeptCount)
      .function("skinMaxGap", &RetargeterHandle::skinMaxGap)
      .function("skinMaxExtraDepth", &RetargeterHandle::skinMaxExtraDepth)
      .function("sourceIsSkin", &RetargeterHandle::sourceIsSkin)
      .function("targetIsSkin", &RetargeterHandle::targetIsSkin)
      .function("maxContactError", &RetargeterHandle::maxContactError)
      .function("meanContactError", &RetargeterHandle::meanContactError)
      .function("jointInContact", &RetargeterHandle::jointInContact)
      .function("jointElement", &RetargeterHandle::jointElement)
      .function("jointSourceGap", &RetargeterHandle::jointSourceGap)
      .function("jointTargetGap", &RetargeterHandle::jointTargetGap)
      .function("sourceHeight", &RetargeterHandle::sourceHeight)
      .function("targetHeight", &RetargeterHandle::targetHeight)
      .function("trunkPenetration", &RetargeterHandle::trunkPenetration)
      .function("capsulePenetration", &RetargeterHandle::capsulePenetration)
      .function("orderViolations", &RetargeterHandle::orderViolations)
      .function("sourceRotationsPtr", &RetargeterHandle::sourceRotationsPtr)
      .function("sourceTranslationsPtr", &RetargeterHandle::sourceTranslationsPtr)
      .function("sourceScalesPtr", &RetargeterHandle::sourceScalesPtr)
      .function("targetRotationsPtr", &RetargeterHandle::targetRotationsPtr)
      .function("targetTranslationsPtr", &RetargeterHandle::targetTranslationsPtr)
      .function("targetScalesPtr", &RetargeterHandle::targetScalesPtr)
      .function("debugEnabled", &RetargeterHandle::debugEnabled)
      .function("debugGeneration", &RetargeterHandle::debugGeneration)
      .function("referencePointCount", &RetargeterHandle::referencePointCount)
      .function("referencePointCapacity", &RetargeterHandle::referencePointCapacity)
      .function("planeCount", &RetargeterHandle::planeCount)
      .function("planeCapacity", &RetargeterHandle::planeCapacity)
      .function("debugLayout", &RetargeterHandle::debugLayout);

  function("loadAsset", &LoadAssetJs, allow_raw_pointers());
  function("buildCharacter", &BuildCharacterJs, allow_raw_pointers());
  function("buildCharacterFromRig", &BuildCharacterFromRigJs, allow_raw_pointers());
  function("defaultOptions", &DefaultOptions);
  function("optionInfos", &OptionInfos);
  function("egocentricJointCount", &EgocentricJointCount);
  function("egocentricJointBone", &EgocentricJointBoneJs);
  function("remapClip", &RemapClipJs, allow_raw_pointers());
  function("createRetargeter", &CreateRetargeterJs, allow_raw_pointers());
  function("writeGlb", &WriteGlbJs);
  function("exportClip", &ExportClipJs);
  function("lastError", &LastError);
  function("humanBoneCount", &HumanBoneCount);
  function("humanBoneName", &HumanBoneNameJs);
  function("trunkVertexCount", &TrunkVertexCount);
  function("trunkTriangleCount", &TrunkTriangleCount);
  function("limbSegmentCount", &LimbSegmentCount);
  function("limbSegmentName", &LimbSegmentNameJs);
  function("trunkTriangles", &TrunkTriangles);
}
