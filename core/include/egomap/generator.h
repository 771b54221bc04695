// Our own characters and motions: a skinned humanoid built from body measurements and
// a library of contact-rich keyframed motions authored on it. docs/generator.md explains how.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "egomap/asset.h"
#include "egomap/math.h"
#include "egomap/measurements.h"
#include "egomap/span.h"
#include "egomap/status.h"

namespace egomap {

struct GeneratorOptions {
  std::string name = "character";  // also seeds the colour when `color` is not given
  bool hasColor = false;
  glm::vec4 color{0.8f, 0.8f, 0.8f, 1.0f};  // linear RGBA, used when hasColor
};

// Skinned humanoid in metres, Y up, facing +Z (its left = +X), feet on y = 0, T-pose rest with
// identity rest rotations; joints named with the VRM humanoid names. The mesh is a union of closed
// body parts, one MeshPrimitive per part named after it ("torso", "head", "nose", "leftUpperArm",
// "leftHand", "leftFoot", ...), all skinned to the one skin. Deterministic.
Expected<Asset> GenerateCharacter(const BodyMeasurements& measurements,
                                  const GeneratorOptions& options);

// Default colour of a character: a hash of its name mapped to a pleasant hue.
glm::vec4 ColorFromName(const std::string& name);

// Linear blend skinning of one primitive: positionsOut[i] = sum_k w_k * (G_j * IBM_j) * p_i.
// `jointGlobal` holds the world matrix of every skeleton joint. No allocation when positionsOut
// already has the right size.
Status SkinPrimitive(const Asset& asset, const MeshPrimitive& primitive,
                     Span<const glm::mat4> jointGlobal, std::vector<glm::vec3>* positionsOut);

// The shipped characters (assets/measurements/<name>.json).
struct ShippedCharacter {
  std::string name;
  BodyMeasurements measurements;
  std::string description;
};
std::vector<ShippedCharacter> ShippedCharacters();

// A contact the motion library authored: at `frame`, the skin of `effectorParts` touches the skin
// of `bodyParts` (gap in [0, 1 cm], no interpenetration).
struct AuthoredContact {
  int frame = 0;
  std::vector<std::string> effectorParts;
  std::vector<std::string> bodyParts;
  float gap = 0.0f;  // as measured by the authoring solver
};

struct GeneratedMotion {
  std::string name;
  std::string description;
  AnimationClip clip;  // 30 fps, LINEAR keys on every frame
  std::vector<AuthoredContact> contacts;
};

// The names of the motion library, in order.
std::vector<std::string> MotionNames();
// Authors every motion of the library on `performer` (an asset from GenerateCharacter).
Expected<std::vector<GeneratedMotion>> GenerateMotions(const Asset& performer);

// Every shipped file, path relative to the assets folder ("characters/performer.glb",
// "measurements/child.json", "motions/clapping.bvh", ...). The CLI writes them; a test compares
// them with the committed files.
struct GeneratedFile {
  std::string path;
  std::vector<uint8_t> bytes;
};
Expected<std::vector<GeneratedFile>> GenerateAllAssets();

}  // namespace egomap
