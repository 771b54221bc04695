// What loaders produce: plain structs; no JSON or file format type above core/src/io/.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "egomap/humanoid.h"
#include "egomap/skeleton.h"

namespace egomap {

enum class Format { kGltf, kVrm, kBvh, kVrma };
const char* FormatName(Format f);  // "gltf", "vrm", "bvh", "vrma"

struct Skin {
  std::string name;
  std::vector<int> joints;                     // skeleton joint indices
  std::vector<glm::mat4> inverseBindMatrices;  // one per joint (identity when the file has none)
};

// One triangle list of a mesh; vertex data already dequantized / decoded, in the space of the
// skin (bind pose, as the file stores it: skinning with bind globals gives these positions back).
struct MeshPrimitive {
  std::string name;
  int node = -1;  // skeleton joint index of the mesh node
  int skin = -1;  // index into Asset::skins, -1 = not skinned
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;          // empty when absent
  std::vector<glm::u16vec4> jointIndices;  // indices into the skin's joint list; empty if unskinned
  std::vector<glm::vec4> weights;          // normalised to sum 1; empty if unskinned
  std::vector<uint32_t> indices;           // triangle list (generated 0..n-1 when absent)
  glm::vec4 baseColor{0.8f, 0.8f, 0.8f, 1.0f};
};

enum class TrackPath { kTranslation, kRotation, kScale };
enum class Interpolation { kLinear, kStep, kCubicSpline };

// One animated property of one joint. Rotations are stored as glm::vec4(x, y, z, w).
// CUBICSPLINE stores three values per key: in-tangent, value, out-tangent.
struct Track {
  int joint = -1;
  TrackPath path = TrackPath::kRotation;
  Interpolation interpolation = Interpolation::kLinear;
  std::vector<float> times;
  std::vector<glm::vec4> values;
};

struct AnimationClip {
  std::string name;
  float duration = 0.0f;
  float frameRate = 30.0f;  // BVH: 1 / Frame Time; glTF: detected from key spacing, else 30
  std::vector<Track> tracks;
  // Number of frames when sampled at frameRate over [0, duration] (both ends included).
  int frameCount() const;
};

// Samples the clip at `time` (clamped to [0, duration]) into local transforms; joints without a
// track keep skeleton.restLocal. No allocation. Fails if the span does not fit the skeleton.
Status SampleClip(const Skeleton& skeleton, const AnimationClip& clip, float time,
                  Span<Transform> localOut);

// The bytes a glTF/GLB/VRM asset was loaded from and the external files it was given, so that the
// export can write the user's whole document back (materials, images, morph targets, extensions).
struct SourceDocument {
  std::vector<uint8_t> bytes;
  std::vector<std::pair<std::string, std::vector<uint8_t>>> resources;  // {uri, bytes}
};

struct Asset {
  Format format = Format::kGltf;
  Skeleton skeleton;  // every node of the scene (glTF) or every joint (BVH), metres
  // Local transforms of the bind pose (from the inverse bind matrices for skin joints, restLocal
  // otherwise). Equal to skeleton.restLocal when not skinned.
  std::vector<Transform> bindLocal;
  std::vector<Skin> skins;
  std::vector<MeshPrimitive> meshes;
  std::vector<AnimationClip> clips;
  bool hasHumanoidHint = false;  // VRM / VRMA humanoid extension found
  HumanoidMap humanoidHint;
  std::string units = "m";   // units of the file as detected: "m", "cm", "cmu", "inch", ...
  float unitScale = 1.0f;    // metres per file unit, already applied
  std::vector<std::string> warnings;
  std::shared_ptr<const SourceDocument> document;  // glTF family only; copies share it
  // Joint indices used by skins (union, in first-seen order); all joints when not skinned.
  std::vector<int> SkinJoints() const;
};

}  // namespace egomap
