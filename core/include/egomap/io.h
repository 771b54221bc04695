// Loaders and writers. They read and write bytes, never files, so the browser can pass an
// ArrayBuffer.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "egomap/asset.h"
#include "egomap/body_surface.h"
#include "egomap/span.h"
#include "egomap/status.h"

namespace egomap {

// Resource limits; every one gives a clear error when exceeded.
struct LoadLimits {
  uint64_t maxBytes = 512ull << 20;
  int maxNodes = 10000;
  int maxJoints = 4096;
  int maxFrames = 1000000;
  uint64_t maxVertices = 10000000;
};

enum class BvhRestPose {
  kAuto,         // zero-rotation pose if it is a usable T-pose, else frame 0 if it is one (documented)
  kZeroRotation, // the OFFSETs with zero rotations
  kFirstFrame,   // frame 0's rotations
};

struct LoadOptions {
  std::string formatHint;  // "", "gltf", "glb", "vrm", "vrma", "bvh": "" = detect from the bytes
  std::string name;        // file name, for messages only
  LoadLimits limits;
  BvhRestPose bvhRestPose = BvhRestPose::kAuto;
  float bvhUnitScale = 0.0f;  // metres per BVH unit; 0 = detect
  // BVH root channels: 0 = detect, 1 = absolute positions, 2 = relative to the root OFFSET.
  int bvhRootMode = 0;
  // Extra files a .gltf refers to by relative URI (its .bin buffers), as {uri, bytes}: the
  // library never opens files, so the caller supplies siblings. Embedded data: URIs need nothing.
  std::vector<std::pair<std::string, std::vector<uint8_t>>> resources;
};

// Detects glb / gltf JSON / BVH from the bytes (and the hint), then loads.
Expected<Asset> LoadAsset(Span<const uint8_t> bytes, const LoadOptions& options = {});
Expected<Asset> LoadGltf(Span<const uint8_t> bytes, const LoadOptions& options = {});
Expected<Asset> LoadBvh(Span<const uint8_t> bytes, const LoadOptions& options = {});

struct WriteOptions {
  std::string generator = "egomap";
  bool includeMeshes = true;
};

// Writes a .glb with the asset's nodes (names kept), skins, meshes and the given clips (sampled
// clips are written as LINEAR keys). Passes the Khronos validator.
Expected<std::vector<uint8_t>> WriteGlb(const Asset& asset, const std::vector<AnimationClip>& clips,
                                        const WriteOptions& options = {});

// --- Export: what the CLI, the npm package and the page write (docs/io-gltf.md "Export") ---

enum class OutputFormat { kGlb, kGltf, kVrm, kVrma, kBvh };
const char* OutputFormatName(OutputFormat f);  // "glb", "gltf", "vrm", "vrma", "bvh"
// From a path's extension (.glb .gltf .vrm .vrma .bvh, any case); other extensions are an error.
Expected<OutputFormat> OutputFormatForPath(const std::string& path);
// From a format name ("glb", "gltf", "vrm", "vrma", "bvh").
Expected<OutputFormat> ParseOutputFormat(const std::string& name);

struct ExportOptions {
  bool keepAnimations = false;  // keep the file's own animations beside the new clip
  bool animationOnly = false;   // glTF family: the nodes and the clip, no mesh, skin or material
  std::string bufferUri = "scene.bin";  // .gltf: name of the buffer file written beside it
  float bvhUnitScale = 0.01f;           // .bvh: metres per unit
};

struct ExportedFiles {
  std::vector<uint8_t> bytes;  // the main file
  // .gltf only: the files its URIs name, {uri, bytes}, to be written beside it.
  std::vector<std::pair<std::string, std::vector<uint8_t>>> beside;
};

// The asset's own document with the clips added (glb, gltf or vrm; vrm needs a VRM asset):
// everything of the file is kept (materials, images byte for byte, samplers, morph targets,
// extensions, extras, cameras, unused nodes, mesh compression); buffers are packed into one, the
// file's animations are dropped unless keepAnimations. Assets without a document (BVH, generated
// characters) and animationOnly are written by WriteGlb.
Expected<ExportedFiles> ExportGltf(const Asset& asset, const std::vector<AnimationClip>& clips,
                                   OutputFormat format, const ExportOptions& options = {});

struct Character;
// VRMC_vrm_animation 1.0: one node per mapped humanoid bone with identity rest rotations at the
// character's rest positions (facing +Z), rotation tracks relative to the rest pose in world
// axes, and the hips translation. Sampled at clip.frameRate.
Expected<std::vector<uint8_t>> WriteVrma(const Character& character, const AnimationClip& clip);

// One retargeted clip on the target in any output format: ExportGltf, WriteVrma or WriteBvh.
Expected<ExportedFiles> ExportClip(const Asset& targetAsset, const Character& target,
                                   const AnimationClip& clip, OutputFormat format,
                                   const ExportOptions& options = {});

// The relative URIs (buffers and images, not data: URIs) of a .gltf JSON document, so that a
// caller with file access can supply them as LoadOptions::resources. Empty for a GLB. A buffer
// is needed to load; an image only to export.
struct ExternalUri {
  std::string uri;
  bool isBuffer = false;
  bool operator==(const ExternalUri& o) const { return uri == o.uri && isBuffer == o.isBuffer; }
};
std::vector<ExternalUri> ExternalUris(Span<const uint8_t> gltfBytes);

// Writes a BVH of the skeleton with the clip sampled at clip.frameRate (6 channels on the root,
// 3 on the others, ZXY order), in `unitScale` metres per unit (0.01 = centimetres).
Expected<std::string> WriteBvh(const Skeleton& skeleton, const AnimationClip& clip,
                               float unitScale = 0.01f);

// The body surface calibration as JSON (written by `egomap calibrate`, read by --*-calibration):
// every field is checked, and every failure named.
Expected<BodySurfaceCalibration> ParseCalibrationJson(const std::string& json);
std::string WriteCalibrationJson(const BodySurfaceCalibration& calibration);

// The rltonoli surface points file (measurements.h SurfacePoints): every line checked, the first
// bad one named.
Expected<SurfacePoints> ParseSurfacePoints(const std::string& text);

// Reads a whole file into bytes (CLI and tests only; the library itself never opens files).
Expected<std::vector<uint8_t>> ReadFileBytes(const std::string& path, uint64_t maxBytes = 1ull << 31);

}  // namespace egomap
