// glTF / GLB / VRM / VRMA loading, malformed inputs and the GLB writer.
#include <sys/stat.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "egomap/io.h"
#include "test_util.h"

namespace egomap {
namespace {

using json = nlohmann::json;
using test::SharedData;

Expected<Asset> LoadShared(const std::string& relative) {
  std::vector<uint8_t> bytes = test::ReadBytes(SharedData(relative));
  LoadOptions options;
  options.name = relative;
  return LoadAsset(bytes, options);
}

bool HasWarning(const Asset& asset, const std::string& part) {
  for (const std::string& w : asset.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

int CountMapped(const HumanoidMap& map) {
  int n = 0;
  for (int j : map.joint) n += j >= 0;
  return n;
}

std::vector<glm::mat4> Globals(const Skeleton& skeleton, const std::vector<Transform>& local) {
  std::vector<glm::mat4> global(skeleton.jointCount());
  EXPECT_OK(ComputeGlobalMatrices(skeleton, local, global));
  return global;
}

// ---------------------------------------------------------------------------------------------
// A small glTF assembled in the test: 2 joints (root, child at +1 y), a skinned triangle and one
// animation, so each malformed variant changes exactly one thing.
struct TestGltf {
  json doc;
  std::vector<uint8_t> bin;

  int AddView(const void* data, size_t size, int stride = 0) {
    while (bin.size() % 4) bin.push_back(0);
    json view = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", size}};
    if (stride) view["byteStride"] = stride;
    const uint8_t* p = static_cast<const uint8_t*>(data);
    bin.insert(bin.end(), p, p + size);
    doc["bufferViews"].push_back(view);
    return static_cast<int>(doc["bufferViews"].size() - 1);
  }
  int AddAccessor(int view, int componentType, size_t count, const char* type,
                  bool normalized = false, size_t byteOffset = 0) {
    json a = {
        {"bufferView", view}, {"componentType", componentType}, {"count", count}, {"type", type}};
    if (normalized) a["normalized"] = true;
    if (byteOffset) a["byteOffset"] = byteOffset;
    doc["accessors"].push_back(a);
    return static_cast<int>(doc["accessors"].size() - 1);
  }
  template <class T>
  int Add(const std::vector<T>& values, int componentType, const char* type) {
    int components = std::strcmp(type, "SCALAR") == 0 ? 1
                     : std::strcmp(type, "VEC3") == 0 ? 3
                     : std::strcmp(type, "VEC4") == 0 ? 4
                     : std::strcmp(type, "MAT4") == 0 ? 16
                                                      : 2;
    int view = AddView(values.data(), values.size() * sizeof(T));
    return AddAccessor(view, componentType, values.size() / components, type);
  }

  TestGltf() {
    doc = {{"asset", {{"version", "2.0"}}}, {"scene", 0}, {"scenes", {{{"nodes", {0, 2}}}}}};
    doc["nodes"] = json::array({{{"name", "root"}, {"children", {1}}},
                                {{"name", "child"}, {"translation", {0.0, 1.0, 0.0}}},
                                {{"name", "body"}, {"mesh", 0}, {"skin", 0}}});
    doc["accessors"] = json::array();
    doc["bufferViews"] = json::array();
    std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 2, 0};
    std::vector<uint16_t> joints = {0, 0, 0, 0, 0, 1, 0, 0, 1, 0, 0, 0};
    std::vector<float> weights = {1, 0, 0, 0, 0.25f, 0.25f, 0, 0, 1, 0, 0, 0};
    std::vector<uint16_t> indices = {0, 1, 2};
    std::vector<float> ibm = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0,  0, 1,
                              1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1};
    int pos = Add(positions, 5126, "VEC3");
    int jnt = Add(joints, 5123, "VEC4");
    int wgt = Add(weights, 5126, "VEC4");
    int idx = Add(indices, 5123, "SCALAR");
    int inv = Add(ibm, 5126, "MAT4");
    json primitive;
    primitive["attributes"] = {{"POSITION", pos}, {"JOINTS_0", jnt}, {"WEIGHTS_0", wgt}};
    primitive["indices"] = idx;
    json mesh;
    mesh["primitives"] = json::array({primitive});
    doc["meshes"] = json::array({mesh});
    json skin;
    skin["joints"] = {0, 1};
    skin["inverseBindMatrices"] = inv;
    doc["skins"] = json::array({skin});
    std::vector<float> times = {0.0f, 1.0f / 30, 2.0f / 30};
    const float s = std::sqrt(0.5f);
    std::vector<float> rotations = {0, 0, 0, 1, 0, s, 0, s, 0, 1, 0, 0};
    int in = Add(times, 5126, "SCALAR");
    int out = Add(rotations, 5126, "VEC4");
    json channel, sampler, animation;
    channel["sampler"] = 0;
    channel["target"] = {{"node", 1}, {"path", "rotation"}};
    sampler["input"] = in;
    sampler["output"] = out;
    animation["name"] = "turn";
    animation["channels"] = json::array({channel});
    animation["samplers"] = json::array({sampler});
    doc["animations"] = json::array({animation});
  }

  std::vector<uint8_t> Glb() {
    while (bin.size() % 4) bin.push_back(0);
    json d = doc;
    d["buffers"] = json::array({{{"byteLength", bin.size()}}});
    std::string text = d.dump();
    while (text.size() % 4) text.push_back(' ');
    std::vector<uint8_t> out;
    auto u32 = [&](uint32_t v) {
      for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
    };
    u32(0x46546C67);
    u32(2);
    u32(static_cast<uint32_t>(28 + text.size() + bin.size()));
    u32(static_cast<uint32_t>(text.size()));
    u32(0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    u32(static_cast<uint32_t>(bin.size()));
    u32(0x004E4942);
    out.insert(out.end(), bin.begin(), bin.end());
    return out;
  }
};

Expected<Asset> LoadBytes(const std::vector<uint8_t>& bytes, LoadOptions options = {}) {
  if (options.name.empty()) options.name = "test.glb";
  return LoadAsset(bytes, options);
}

template <class T>
void ExpectError(const Expected<T>& result, const std::string& part) {
  ASSERT_FALSE(result.ok()) << "expected an error containing: " << part;
  EXPECT_NE(result.message().find(part), std::string::npos) << result.message();
}

TEST(GltfLoader, SyntheticFileLoads) {
  TestGltf g;
  Expected<Asset> asset = LoadBytes(g.Glb());
  ASSERT_OK(asset);
  EXPECT_EQ(asset->format, Format::kGltf);
  EXPECT_EQ(asset->units, "m");
  ASSERT_EQ(asset->skeleton.jointCount(), 3);
  EXPECT_EQ(asset->skeleton.names[0], "root");
  EXPECT_EQ(asset->skeleton.names[1], "child");
  EXPECT_EQ(asset->skeleton.parents[1], 0);
  EXPECT_EQ(asset->skeleton.sourceIndex[2], 2);
  EXPECT_FLOAT_EQ(asset->skeleton.restLocal[1].translation.y, 1.0f);
  ASSERT_EQ(asset->skins.size(), 1u);
  EXPECT_EQ(asset->skins[0].joints, (std::vector<int>{0, 1}));
  EXPECT_FLOAT_EQ(asset->skins[0].inverseBindMatrices[1][3][1], -1.0f);
  ASSERT_EQ(asset->meshes.size(), 1u);
  const MeshPrimitive& m = asset->meshes[0];
  EXPECT_EQ(m.node, 2);
  EXPECT_EQ(m.skin, 0);
  ASSERT_EQ(m.positions.size(), 3u);
  EXPECT_FLOAT_EQ(m.positions[2].y, 2.0f);
  EXPECT_TRUE(m.normals.empty());
  // Weights (0.25, 0.25) are normalised to (0.5, 0.5).
  EXPECT_FLOAT_EQ(m.weights[1].x, 0.5f);
  EXPECT_FLOAT_EQ(m.weights[1].y, 0.5f);
  EXPECT_EQ(m.jointIndices[1].y, 1);
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2}));
  ASSERT_EQ(asset->clips.size(), 1u);
  const AnimationClip& clip = asset->clips[0];
  EXPECT_EQ(clip.name, "turn");
  EXPECT_FLOAT_EQ(clip.duration, 2.0f / 30);
  EXPECT_FLOAT_EQ(clip.frameRate, 30.0f);
  ASSERT_EQ(clip.tracks.size(), 1u);
  EXPECT_EQ(clip.tracks[0].joint, 1);
  EXPECT_EQ(clip.tracks[0].path, TrackPath::kRotation);
  // Rotation stored as (x, y, z, w).
  EXPECT_NEAR(clip.tracks[0].values[1].y, std::sqrt(0.5f), 1e-7);
  EXPECT_NEAR(clip.tracks[0].values[1].w, std::sqrt(0.5f), 1e-7);
  // IBMs equal the inverse rest globals: bind = rest.
  for (int j = 0; j < 3; ++j)
    EXPECT_NEAR(
        glm::length(asset->bindLocal[j].translation - asset->skeleton.restLocal[j].translation),
        0.0f, 1e-6f);
}

TEST(GltfLoader, NodeMatrixIsDecomposed) {
  TestGltf g;
  // 90 degrees about z, scale 2, translation (1, 2, 3), column-major.
  g.doc["nodes"][1] = {{"name", "child"},
                       {"matrix", {0, 2, 0, 0, -2, 0, 0, 0, 0, 0, 2, 0, 1, 2, 3, 1}}};
  Expected<Asset> asset = LoadBytes(g.Glb());
  ASSERT_OK(asset);
  const Transform& t = asset->skeleton.restLocal[1];
  EXPECT_NEAR(t.translation.x, 1.0f, 1e-6f);
  EXPECT_NEAR(t.translation.z, 3.0f, 1e-6f);
  EXPECT_NEAR(t.scale.x, 2.0f, 1e-6f);
  EXPECT_NEAR(AngleOf(t.rotation), glm::half_pi<float>(), 1e-5f);
  EXPECT_NEAR(std::fabs(t.rotation.z), std::sqrt(0.5f), 1e-6f);
}

TEST(GltfLoader, UnnamedNodesAndNoScene) {
  TestGltf g;
  g.doc.erase("scene");
  g.doc.erase("scenes");
  g.doc["nodes"][1].erase("name");
  Expected<Asset> asset = LoadBytes(g.Glb());
  ASSERT_OK(asset);
  // Without scenes every root node is used, in index order.
  ASSERT_EQ(asset->skeleton.jointCount(), 3);
  EXPECT_EQ(asset->skeleton.names[1], "node1");
}

TEST(GltfLoader, NormalizedSparseAndStridedAccessors) {
  TestGltf g;
  // Interleaved POSITION as normalized shorts (KHR_mesh_quantization style), stride 8.
  std::vector<int16_t> packed = {0, 0, 0, 0, 32767, 0, 0, 0, 0, -32767, 0, 0};
  int view = g.AddView(packed.data(), packed.size() * 2, 8);
  int pos = g.AddAccessor(view, 5122, 3, "VEC3", true);
  // Sparse: vertex 2 gets position (0, 0.5, 0) through a sparse override on top of the view.
  std::vector<uint8_t> sparseIndices = {2, 0, 0, 0};
  std::vector<int16_t> sparseValues = {0, 16384, 0, 0};
  int iView = g.AddView(sparseIndices.data(), 1);
  int vView = g.AddView(sparseValues.data(), 6);
  g.doc["accessors"][pos]["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", iView}, {"componentType", 5121}}},
      {"values", {{"bufferView", vView}}}};
  g.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = pos;
  Expected<Asset> asset = LoadBytes(g.Glb());
  ASSERT_OK(asset);
  const auto& p = asset->meshes[0].positions;
  EXPECT_FLOAT_EQ(p[1].x, 1.0f);
  EXPECT_NEAR(p[2].y, 16384.0f / 32767.0f, 1e-7f);
  EXPECT_FLOAT_EQ(p[0].x, 0.0f);
}

TEST(GltfLoader, DataUriAndExternalBuffers) {
  TestGltf g;
  std::vector<uint8_t> glb = g.Glb();
  // The same document as .gltf JSON with the buffer as a data: URI.
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string base64;
  for (size_t i = 0; i < g.bin.size(); i += 3) {
    uint32_t v = g.bin[i] << 16 | (i + 1 < g.bin.size() ? g.bin[i + 1] << 8 : 0) |
                 (i + 2 < g.bin.size() ? g.bin[i + 2] : 0);
    base64 += kAlphabet[(v >> 18) & 63];
    base64 += kAlphabet[(v >> 12) & 63];
    base64 += i + 1 < g.bin.size() ? kAlphabet[(v >> 6) & 63] : '=';
    base64 += i + 2 < g.bin.size() ? kAlphabet[v & 63] : '=';
  }
  json d = g.doc;
  d["buffers"] = json::array(
      {{{"byteLength", g.bin.size()}, {"uri", "data:application/octet-stream;base64," + base64}}});
  std::string text = d.dump();
  Expected<Asset> embedded = LoadBytes(std::vector<uint8_t>(text.begin(), text.end()));
  ASSERT_OK(embedded);
  EXPECT_FLOAT_EQ(embedded->meshes[0].positions[2].y, 2.0f);

  d["buffers"][0]["uri"] = "my%20mesh.bin";
  text = d.dump();
  std::vector<uint8_t> bytes(text.begin(), text.end());
  ExpectError(LoadBytes(bytes), "buffer 0 refers to the external file 'my%20mesh.bin'");
  LoadOptions options;
  options.resources.push_back({"my mesh.bin", g.bin});
  Expected<Asset> external = LoadBytes(bytes, options);
  ASSERT_OK(external);
  EXPECT_FLOAT_EQ(external->meshes[0].positions[1].x, 1.0f);
}

TEST(GltfLoader, CubicSplineAndStepAnimations) {
  TestGltf g;
  std::vector<float> times = {0.0f, 2.0f};
  // in, value, out per key: x goes 0 -> 1 with out-tangent 2 at key 0.
  std::vector<float> values = {0, 0, 0, 0, 0, 0, 2, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0};
  int in = g.Add(times, 5126, "SCALAR");
  int out = g.Add(values, 5126, "VEC3");
  g.doc["animations"][0]["samplers"].push_back(
      {{"input", in}, {"output", out}, {"interpolation", "CUBICSPLINE"}});
  g.doc["animations"][0]["channels"].push_back(
      {{"sampler", 1}, {"target", {{"node", 0}, {"path", "translation"}}}});
  std::vector<float> scales = {1, 1, 1, 3, 3, 3};
  int sOut = g.Add(scales, 5126, "VEC3");
  g.doc["animations"][0]["samplers"].push_back(
      {{"input", in}, {"output", sOut}, {"interpolation", "STEP"}});
  g.doc["animations"][0]["channels"].push_back(
      {{"sampler", 2}, {"target", {{"node", 1}, {"path", "scale"}}}});
  Expected<Asset> asset = LoadBytes(g.Glb());
  ASSERT_OK(asset);
  const AnimationClip& clip = asset->clips[0];
  ASSERT_EQ(clip.tracks.size(), 3u);
  EXPECT_EQ(clip.tracks[1].interpolation, Interpolation::kCubicSpline);
  EXPECT_EQ(clip.tracks[1].values.size(), 6u);
  EXPECT_EQ(clip.tracks[2].interpolation, Interpolation::kStep);
  EXPECT_FLOAT_EQ(clip.duration, 2.0f);
  std::vector<Transform> local(3);
  ASSERT_OK(SampleClip(asset->skeleton, clip, 1.0f, local));
  // Hermite at u = 0.5: 0.125 * (2 * dt) + 0.5 * 1 = 1.0 with dt = 2.
  EXPECT_NEAR(local[0].translation.x, 1.0f, 1e-6f);
  EXPECT_FLOAT_EQ(local[1].scale.x, 1.0f);  // STEP holds key 0 until t = 2
  ASSERT_OK(SampleClip(asset->skeleton, clip, 2.0f, local));
  EXPECT_FLOAT_EQ(local[1].scale.x, 3.0f);
}

TEST(GltfLoader, VrmHumanoidExtensions) {
  TestGltf g;
  g.doc["extensions"]["VRMC_vrm"] = {{"specVersion", "1.0"},
                                     {"humanoid",
                                      {{"humanBones",
                                        {{"hips", {{"node", 0}}},
                                         {"spine", {{"node", 1}}},
                                         {"leftThumbProximal", {{"node", 1}}}}}}}};
  Expected<Asset> vrm1 = LoadBytes(g.Glb());
  ASSERT_OK(vrm1);
  EXPECT_EQ(vrm1->format, Format::kVrm);
  ASSERT_TRUE(vrm1->hasHumanoidHint);
  EXPECT_EQ(vrm1->humanoidHint[HumanBone::kHips], 0);
  EXPECT_EQ(vrm1->humanoidHint[HumanBone::kSpine], 1);
  EXPECT_EQ(CountMapped(vrm1->humanoidHint), 2);

  TestGltf g0;
  g0.doc["extensions"]["VRM"] = {
      {"humanoid",
       {{"humanBones", {{{"bone", "hips"}, {"node", 0}}, {{"bone", "chest"}, {"node", 1}}}}}}};
  Expected<Asset> vrm0 = LoadBytes(g0.Glb());
  ASSERT_OK(vrm0);
  EXPECT_EQ(vrm0->format, Format::kVrm);
  EXPECT_EQ(vrm0->humanoidHint[HumanBone::kChest], 1);
  EXPECT_TRUE(HasWarning(*vrm0, "faces -Z"));

  TestGltf ga;
  ga.doc["extensions"]["VRMC_vrm_animation"] = {
      {"humanoid", {{"humanBones", {{"rightUpperArm", {{"node", 1}}}}}}}};
  Expected<Asset> vrma = LoadBytes(ga.Glb());
  ASSERT_OK(vrma);
  EXPECT_EQ(vrma->format, Format::kVrma);
  EXPECT_EQ(vrma->humanoidHint[HumanBone::kRightUpperArm], 1);

  ga.doc["extensions"]["VRMC_vrm_animation"]["humanoid"]["humanBones"]["hips"] = {{"node", 40}};
  ExpectError(LoadBytes(ga.Glb()), "'node' = 40 is out of range");
}

// --- Malformed inputs: each gives a clear message. ---------------------------------------------

TEST(GltfLoaderErrors, TruncatedGlb) {
  TestGltf g;
  std::vector<uint8_t> glb = g.Glb();
  glb.resize(glb.size() - 10);
  ExpectError(LoadBytes(glb), "truncated GLB: the header says");
  std::vector<uint8_t> header(glb.begin(), glb.begin() + 8);
  ExpectError(LoadBytes(header), "truncated GLB: 8 bytes");
}

TEST(GltfLoaderErrors, WrongMagic) {
  TestGltf g;
  std::vector<uint8_t> glb = g.Glb();
  glb[3] = 'X';
  ExpectError(LoadGltf(glb), "wrong magic 'glTX'");
  ExpectError(LoadBytes(glb), "unrecognised format");
}

TEST(GltfLoaderErrors, BadJson) {
  std::string text = "{\n  \"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [ {,] }";
  ExpectError(LoadBytes(std::vector<uint8_t>(text.begin(), text.end())), "invalid JSON at line 3");
  std::string wrongType = "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": {\"a\": 1}}";
  ExpectError(LoadBytes(std::vector<uint8_t>(wrongType.begin(), wrongType.end())),
              "'nodes' must be an array");
}

TEST(GltfLoaderErrors, AccessorOutOfRange) {
  TestGltf g;
  g.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 99;
  ExpectError(LoadBytes(g.Glb()), "'POSITION' = 99 is out of range");
  TestGltf h;
  h.doc["accessors"][0]["count"] = 4;  // 4 VEC3 floats do not fit the 36-byte view
  ExpectError(LoadBytes(h.Glb()),
              "accessor 0 (POSITION of mesh 0 primitive 0): byteOffset 0 + 4 elements of 12 bytes");
  TestGltf k;
  k.doc["accessors"][0]["byteOffset"] = 1ull << 62;  // overflow attempt
  ExpectError(LoadBytes(k.Glb()), "accessor 0 (POSITION of mesh 0 primitive 0)");
}

TEST(GltfLoaderErrors, LyingBufferViewLength) {
  TestGltf g;
  g.doc["bufferViews"][0]["byteLength"] = 1000000;
  ExpectError(LoadBytes(g.Glb()),
              "bufferView 0 (used by accessor 0): byteOffset 0 + byteLength "
              "1000000 exceeds buffer 0's");
  TestGltf h;
  std::vector<uint8_t> glb = h.Glb();
  // The buffer claims more bytes than the BIN chunk has.
  json d = h.doc;
  h.doc["bufferViews"][0]["byteOffset"] = 4000000000ull;
  ExpectError(LoadBytes(h.Glb()), "bufferView 0 (used by accessor 0): byteOffset 4000000000");
}

TEST(GltfLoaderErrors, NanInKeyframe) {
  TestGltf g;
  // Overwrite the second rotation key with NaN in the BIN chunk.
  const int output = g.doc["animations"][0]["samplers"][0]["output"].get<int>();
  const int view = g.doc["accessors"][output]["bufferView"].get<int>();
  const size_t offset = g.doc["bufferViews"][view]["byteOffset"].get<size_t>() + 16;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&g.bin[offset], &nan, 4);
  ExpectError(LoadBytes(g.Glb()),
              "animation 0 'turn' channel 0 (node 1 rotation) output): element 1 is not finite "
              "(NaN)");
}

TEST(GltfLoaderErrors, KeyTimesMustIncrease) {
  TestGltf g;
  const int input = g.doc["animations"][0]["samplers"][0]["input"].get<int>();
  const int view = g.doc["accessors"][input]["bufferView"].get<int>();
  const size_t offset = g.doc["bufferViews"][view]["byteOffset"].get<size_t>() + 8;
  const float early = -0.5f;
  std::memcpy(&g.bin[offset], &early, 4);
  ExpectError(LoadBytes(g.Glb()), "channel 0 (node 1 rotation): key 2 has a negative time");
  const float back = 0.01f;
  std::memcpy(&g.bin[offset], &back, 4);
  ExpectError(LoadBytes(g.Glb()), "key times are not increasing at key 2");
  const float same = 1.0f / 30;  // equal to key 1: accepted with a warning
  std::memcpy(&g.bin[offset], &same, 4);
  Expected<Asset> repeated = LoadBytes(g.Glb());
  ASSERT_OK(repeated);
  EXPECT_TRUE(HasWarning(*repeated, "repeats at key 2"));
  EXPECT_FALSE(WriteGlb(*repeated, repeated->clips).ok());
}

TEST(GltfLoaderErrors, CyclicNodesAndTwoParents) {
  TestGltf g;
  g.doc["nodes"][1]["children"] = {0};
  g.doc["scenes"][0]["nodes"] = {2};
  ExpectError(LoadBytes(g.Glb()), "the node graph has a cycle through node");
  TestGltf h;
  h.doc["nodes"][2]["children"] = {1};
  ExpectError(LoadBytes(h.Glb()), "node 1 has two parents (node 0 and node 2)");
  TestGltf k;
  k.doc["nodes"][1]["children"] = {1};
  ExpectError(LoadBytes(k.Glb()), "node 1 lists itself as a child");
  TestGltf m;
  m.doc["nodes"][0]["children"] = {1, 7};
  ExpectError(LoadBytes(m.Glb()), "node 0: child 7 is out of range (the file has 3 nodes)");
}

TEST(GltfLoaderErrors, JointIndexBeyondSkin) {
  TestGltf g;
  std::vector<uint16_t> joints = {0, 0, 0, 0, 5, 1, 0, 0, 1, 0, 0, 0};
  g.doc["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = g.Add(joints, 5123, "VEC4");
  ExpectError(LoadBytes(g.Glb()), "vertex 1 uses joint 5 but skin 0 has 2 joints");
}

TEST(GltfLoaderErrors, UnsupportedRequiredExtensionAndLimits) {
  TestGltf g;
  g.doc["extensionsRequired"] = {"EXT_texture_webp", "EXT_unknown_compression"};
  ExpectError(LoadBytes(g.Glb()), "requires extension EXT_unknown_compression");
  TestGltf h;
  h.doc["extensionsRequired"] = {"EXT_texture_webp", "KHR_mesh_quantization",
                                 "KHR_texture_transform"};
  EXPECT_OK(LoadBytes(h.Glb()));
  LoadOptions options;
  options.limits.maxNodes = 2;
  ExpectError(LoadBytes(h.Glb(), options), "3 nodes, over the limit of 2");
  options = LoadOptions();
  options.limits.maxVertices = 2;
  ExpectError(LoadBytes(h.Glb(), options), "count 3 is over the limit of 2");
  options = LoadOptions();
  options.limits.maxBytes = 100;
  ExpectError(LoadBytes(h.Glb(), options), "over the limit of 100");
  options = LoadOptions();
  options.limits.maxFrames = 2;
  ExpectError(LoadBytes(h.Glb(), options), "count 3 is over the limit of 2");
}

TEST(GltfLoaderErrors, LoadAssetRejectsUnknownBytes) {
  std::string text = "PLY format";
  ExpectError(LoadBytes(std::vector<uint8_t>(text.begin(), text.end())),
              "unrecognised format (expected GLB, glTF JSON, VRM, VRMA or BVH; the data starts "
              "with 'PLY form')");
  ExpectError(LoadBytes({}), "empty input");
}

// --- The shared third-party files (SOURCES.md gives the expected counts). ----------------------

TEST(GltfSharedData, CesiumMan) {
  EGOMAP_REQUIRE_SHARED_DATA();
  Expected<Asset> asset = LoadShared("characters/khronos_CesiumMan.glb");
  ASSERT_OK(asset);
  EXPECT_EQ(asset->format, Format::kGltf);
  EXPECT_EQ(asset->skeleton.jointCount(), 22);
  ASSERT_EQ(asset->skins.size(), 1u);
  EXPECT_EQ(asset->skins[0].joints.size(), 19u);
  ASSERT_EQ(asset->clips.size(), 1u);
  EXPECT_NEAR(asset->clips[0].duration, 2.0f, 1e-3f);
  EXPECT_EQ(asset->meshes.size(), 1u);
  EXPECT_EQ(asset->meshes[0].positions.size(), 3273u);
  // The Z-up skin space is moved to the scene (Y-up): the mesh stands on y = 0, ~1.5 m tall.
  float top = 0.0f, bottom = 1e9f;
  for (const glm::vec3& p : asset->meshes[0].positions) {
    top = std::max(top, p.y);
    bottom = std::min(bottom, p.y);
  }
  EXPECT_NEAR(bottom, 0.0f, 0.02f);
  EXPECT_GT(top, 1.3f);
  EXPECT_LT(top, 1.7f);
  // Skinning the stored positions with the bind pose gives them back: global(bind) * IBM = I.
  std::vector<glm::mat4> bind = Globals(asset->skeleton, asset->bindLocal);
  for (size_t k = 0; k < asset->skins[0].joints.size(); ++k) {
    glm::mat4 m = bind[asset->skins[0].joints[k]] * asset->skins[0].inverseBindMatrices[k];
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) EXPECT_NEAR(m[c][r], c == r ? 1.0f : 0.0f, 1e-4f);
  }
}

TEST(GltfSharedData, RiggedFigureFoxGreenmanGirlRobot) {
  EGOMAP_REQUIRE_SHARED_DATA();
  struct Expect {
    const char* file;
    int nodes, joints, clips;
  };
  const Expect expected[] = {{"characters/khronos_RiggedFigure.glb", 22, 19, 1},
                             {"characters/khronos_Fox_nonhumanoid.glb", 28, 24, 3},
                             {"characters/ipzaur_greenman.glb", 14, 12, 4},
                             {"characters/stamenov_girl.glb", 26, 23, 2},
                             {"characters/quaternius_Robot.glb", 58, 43, 14}};
  for (const Expect& e : expected) {
    SCOPED_TRACE(e.file);
    Expected<Asset> asset = LoadShared(e.file);
    ASSERT_OK(asset);
    EXPECT_EQ(asset->skeleton.jointCount(), e.nodes);
    ASSERT_EQ(asset->skins.size(), 1u);
    EXPECT_EQ(static_cast<int>(asset->skins[0].joints.size()), e.joints);
    EXPECT_EQ(static_cast<int>(asset->clips.size()), e.clips);
    EXPECT_EQ(static_cast<int>(asset->SkinJoints().size()), e.joints);
    for (const AnimationClip& clip : asset->clips) {
      EXPECT_GT(clip.duration, 0.0f);
      EXPECT_FALSE(clip.tracks.empty());
    }
  }
  Expected<Asset> figure = LoadShared("characters/khronos_RiggedFigure.glb");
  ASSERT_OK(figure);
  EXPECT_NEAR(figure->clips[0].duration, 1.25f, 1e-3f);
  Expected<Asset> fox = LoadShared("characters/khronos_Fox_nonhumanoid.glb");
  ASSERT_OK(fox);
  EXPECT_EQ(fox->clips[0].name, "Survey");
  EXPECT_NEAR(fox->clips[0].duration, 3.42f, 0.01f);
  EXPECT_NEAR(fox->clips[1].duration, 0.71f, 0.01f);
  EXPECT_NEAR(fox->clips[2].duration, 1.16f, 0.01f);
  Expected<Asset> girl = LoadShared("characters/stamenov_girl.glb");
  ASSERT_OK(girl);
  EXPECT_NEAR(girl->clips[0].duration, 1.67f, 0.01f);
  EXPECT_NEAR(girl->clips[1].duration, 1.0f, 0.01f);
  // Head joint at 1.18 m in the bind pose (SOURCES.md).
  std::vector<glm::mat4> bind = Globals(girl->skeleton, girl->bindLocal);
  int head = girl->skeleton.FindJoint("Head");
  ASSERT_GE(head, 0);
  EXPECT_NEAR(bind[head][3].y, 1.18f, 0.02f);
  Expected<Asset> robot = LoadShared("characters/quaternius_Robot.glb");
  ASSERT_OK(robot);
  EXPECT_EQ(robot->meshes.size(), 19u);  // 14 meshes, some with several primitives
  for (const MeshPrimitive& m : robot->meshes) EXPECT_EQ(m.skin, 0) << m.name;
}

TEST(GltfSharedData, WizardBindIsTPoseRestHasArmsDown) {
  EGOMAP_REQUIRE_SHARED_DATA();
  Expected<Asset> asset = LoadShared("characters/quaternius_Wizard.glb");
  ASSERT_OK(asset);
  ASSERT_EQ(asset->skins.size(), 1u);
  EXPECT_EQ(asset->skins[0].joints.size(), 32u);
  EXPECT_EQ(asset->clips.size(), 11u);
  const Skeleton& s = asset->skeleton;
  std::vector<glm::mat4> rest = Globals(s, s.restLocal);
  std::vector<glm::mat4> bind = Globals(s, asset->bindLocal);
  for (const char* side : {"L", "R"}) {
    const int upper = s.FindJoint(std::string("UpperArm.") + side);
    const int fist = s.FindJoint(std::string("Fist.") + side);
    ASSERT_GE(upper, 0);
    ASSERT_GE(fist, 0);
    // Bind: the arm is horizontal (T-pose); rest: it hangs down (~72 degrees).
    glm::vec3 bindArm = glm::vec3(bind[fist][3] - bind[upper][3]);
    glm::vec3 restArm = glm::vec3(rest[fist][3] - rest[upper][3]);
    EXPECT_LT(std::fabs(bindArm.y), 0.05f * glm::length(bindArm)) << side;
    EXPECT_LT(restArm.y, -0.8f * glm::length(restArm)) << side;
    EXPECT_GT(glm::length(asset->bindLocal[upper].rotation - s.restLocal[upper].rotation), 0.1f);
  }
  const int head = s.FindJoint("Head");
  ASSERT_GE(head, 0);
  EXPECT_NEAR(bind[head][3].y, 2.13f, 0.02f);
}

TEST(GltfSharedData, ValidAvatarsMeshoptQuantizedWebp) {
  EGOMAP_REQUIRE_SHARED_DATA();
  struct Expect {
    const char* file;
    float jointTop;
  };
  for (const Expect& e : {Expect{"characters/valid_White_F_2_Busi.glb", 1.90f},
                          Expect{"characters/valid_White_M_2_Medi.glb", 2.02f}}) {
    SCOPED_TRACE(e.file);
    Expected<Asset> asset = LoadShared(e.file);
#if defined(EGOMAP_NO_MESHOPT) || defined(__EMSCRIPTEN__)
    ExpectError(asset, "EXT_meshopt_compression");
    continue;
#endif
    ASSERT_OK(asset);
    EXPECT_EQ(asset->skeleton.jointCount(), 91);
    ASSERT_EQ(asset->skins.size(), 7u);
    for (const Skin& skin : asset->skins) EXPECT_EQ(skin.joints.size(), 84u);
    EXPECT_EQ(asset->SkinJoints().size(), 84u);
    EXPECT_TRUE(asset->clips.empty());
    size_t vertices = 0;
    glm::vec3 lo(1e9f), hi(-1e9f);
    for (const MeshPrimitive& m : asset->meshes) {
      vertices += m.positions.size();
      for (const glm::vec3& p : m.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
      for (const glm::vec3& n : m.normals) EXPECT_NEAR(glm::length(n), 1.0f, 0.02f);
    }
    EXPECT_EQ(vertices, 32044u);
    // Decoded and dequantized: an adult standing on the floor, 1.6-1.9 m to the top of the head.
    EXPECT_NEAR(lo.y, 0.0f, 0.02f);
    EXPECT_GT(hi.y, 1.6f);
    EXPECT_LT(hi.y, 1.9f);
    EXPECT_GT(hi.x - lo.x, 1.4f);  // T-pose arm span
    std::vector<glm::mat4> bind = Globals(asset->skeleton, asset->bindLocal);
    float top = 0.0f;
    for (const glm::mat4& g : bind) top = std::max(top, g[3].y);
    EXPECT_NEAR(top, e.jointTop, 0.02f);
    const int hips = asset->skeleton.FindJoint("Hips");
    ASSERT_GE(hips, 0);
    EXPECT_NEAR(bind[hips][3].y, 0.975f, 0.02f);
  }
}

TEST(GltfSharedData, VrmHumanoidHint) {
  EGOMAP_REQUIRE_SHARED_DATA();
  Expected<Asset> asset = LoadShared("characters/vrmc_isBinary_Overrides.vrm");
  ASSERT_OK(asset);
  EXPECT_EQ(asset->format, Format::kVrm);
  EXPECT_EQ(asset->skeleton.jointCount(), 27);
  EXPECT_TRUE(asset->skins.empty());
  ASSERT_TRUE(asset->hasHumanoidHint);
  EXPECT_EQ(CountMapped(asset->humanoidHint), 22);
  const int hips = asset->humanoidHint[HumanBone::kHips];
  ASSERT_GE(hips, 0);
  EXPECT_EQ(asset->skeleton.names[hips], "Hips");
  EXPECT_EQ(asset->skeleton.names[asset->humanoidHint[HumanBone::kLeftUpperArm]], "UpperArm.L");
  EXPECT_EQ(asset->skeleton.names[asset->humanoidHint[HumanBone::kRightToes]], "Toes.R");
  std::vector<glm::mat4> rest = Globals(asset->skeleton, asset->skeleton.restLocal);
  EXPECT_NEAR(rest[hips][3].y, 0.5f, 1e-4f);
}

TEST(GltfSharedData, VrmaClipAndHint) {
  EGOMAP_REQUIRE_SHARED_DATA();
  Expected<Asset> asset = LoadShared("motions/three-vrm_test.vrma");
  ASSERT_OK(asset);
  EXPECT_EQ(asset->format, Format::kVrma);
  EXPECT_EQ(asset->skeleton.jointCount(), 53);
  ASSERT_TRUE(asset->hasHumanoidHint);
  EXPECT_TRUE(HasWarning(*asset, "51 humanBones"));
  // Every canonical bone (VRM names) of the 51 is mapped; fingers, eyes and jaw are not canonical.
  EXPECT_GE(CountMapped(asset->humanoidHint), 20);
  EXPECT_GE(asset->humanoidHint[HumanBone::kRightUpperArm], 0);
  ASSERT_EQ(asset->clips.size(), 1u);
  EXPECT_NEAR(asset->clips[0].duration, 3.0f, 1e-4f);
  bool armTrack = false;
  for (const Track& t : asset->clips[0].tracks)
    armTrack |=
        t.joint == asset->humanoidHint[HumanBone::kRightUpperArm] && t.path == TrackPath::kRotation;
  EXPECT_TRUE(armTrack);
}

// --- Writer ------------------------------------------------------------------------------------

void ExpectSameAsset(const Asset& a, const Asset& b, const std::vector<AnimationClip>& clips) {
  const float eps = 1e-6f;
  ASSERT_EQ(a.skeleton.jointCount(), b.skeleton.jointCount());
  for (int j = 0; j < a.skeleton.jointCount(); ++j) {
    EXPECT_EQ(a.skeleton.names[j], b.skeleton.names[j]);
    EXPECT_EQ(a.skeleton.parents[j], b.skeleton.parents[j]);
    const Transform& x = a.skeleton.restLocal[j];
    const Transform& y = b.skeleton.restLocal[j];
    EXPECT_LE(glm::length(x.translation - y.translation), eps * (1 + glm::length(x.translation)));
    EXPECT_LE(glm::length(x.rotation - y.rotation), eps);
    EXPECT_LE(glm::length(x.scale - y.scale), eps);
  }
  ASSERT_EQ(a.skins.size(), b.skins.size());
  for (size_t s = 0; s < a.skins.size(); ++s) {
    EXPECT_EQ(a.skins[s].joints, b.skins[s].joints);
    for (size_t k = 0; k < a.skins[s].joints.size(); ++k)
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
          EXPECT_NEAR(a.skins[s].inverseBindMatrices[k][c][r],
                      b.skins[s].inverseBindMatrices[k][c][r],
                      1e-6f * (1 + std::fabs(a.skins[s].inverseBindMatrices[k][c][r])));
  }
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (size_t m = 0; m < a.meshes.size(); ++m) {
    const MeshPrimitive& p = a.meshes[m];
    const MeshPrimitive& q = b.meshes[m];
    EXPECT_EQ(p.node, q.node);
    EXPECT_EQ(p.skin, q.skin);
    ASSERT_EQ(p.positions.size(), q.positions.size());
    for (size_t v = 0; v < p.positions.size(); ++v)
      ASSERT_LE(glm::length(p.positions[v] - q.positions[v]), eps);
    ASSERT_EQ(p.normals.size(), q.normals.size());
    for (size_t v = 0; v < p.normals.size(); ++v)
      ASSERT_LE(glm::length(glm::normalize(p.normals[v]) - q.normals[v]), eps);
    ASSERT_EQ(p.weights.size(), q.weights.size());
    for (size_t v = 0; v < p.weights.size(); ++v) {
      ASSERT_LE(glm::length(p.weights[v] - q.weights[v]), eps);
      for (int k = 0; k < 4; ++k)
        if (p.weights[v][k] > 0.0f) {
          ASSERT_EQ(p.jointIndices[v][k], q.jointIndices[v][k]);
        }
    }
    EXPECT_EQ(p.indices, q.indices);
    EXPECT_LE(glm::length(p.baseColor - q.baseColor), eps);
  }
  ASSERT_EQ(clips.size(), b.clips.size());
  for (size_t c = 0; c < clips.size(); ++c) {
    EXPECT_EQ(clips[c].name, b.clips[c].name);
    EXPECT_FLOAT_EQ(clips[c].duration, b.clips[c].duration);
    ASSERT_EQ(clips[c].tracks.size(), b.clips[c].tracks.size());
    for (size_t t = 0; t < clips[c].tracks.size(); ++t) {
      const Track& x = clips[c].tracks[t];
      const Track& y = b.clips[c].tracks[t];
      EXPECT_EQ(x.joint, y.joint);
      EXPECT_EQ(x.path, y.path);
      EXPECT_EQ(x.interpolation, y.interpolation);
      EXPECT_EQ(x.times, y.times);
      ASSERT_EQ(x.values.size(), y.values.size());
      for (size_t v = 0; v < x.values.size(); ++v)
        ASSERT_LE(glm::length(x.values[v] - y.values[v]), eps * (1 + glm::length(x.values[v])));
    }
  }
}

// A hand-built asset with every interpolation and a non-identity bind pose.
Asset MakeWriterAsset() {
  Asset asset;
  RawSkeleton raw;
  RawJoint root;
  root.name = "hips";
  root.restLocal.translation = glm::vec3(0, 1, 0);
  RawJoint arm;
  arm.name = "arm";
  arm.restLocal.translation = glm::vec3(0.3f, 0.4f, 0);
  arm.restLocal.rotation = glm::angleAxis(0.5f, glm::vec3(0, 0, 1));
  RawJoint hand;
  hand.name = "hand";
  hand.restLocal.translation = glm::vec3(0.25f, 0, 0);
  hand.restLocal.scale = glm::vec3(1, 2, 1);
  arm.children.push_back(hand);
  root.children.push_back(arm);
  RawJoint mesh;
  mesh.name = "body";
  raw.roots = {root, mesh};
  asset.skeleton = *BuildSkeleton(raw);
  asset.bindLocal = asset.skeleton.restLocal;
  std::vector<glm::mat4> global = Globals(asset.skeleton, asset.skeleton.restLocal);
  Skin skin;
  skin.name = "skin";
  skin.joints = {0, 1, 2};
  for (int j : skin.joints) skin.inverseBindMatrices.push_back(glm::inverse(global[j]));
  asset.skins.push_back(skin);
  MeshPrimitive prim;
  prim.name = "body";
  prim.node = 3;
  prim.skin = 0;
  prim.positions = {{0, 1, 0}, {0.3f, 1.4f, 0}, {0.5f, 1.4f, 0.1f}, {0, 1.5f, 0.2f}};
  prim.normals = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}, {0, 0.6f, 0.8f}};
  prim.jointIndices = {{0, 0, 0, 0}, {1, 0, 0, 0}, {2, 1, 0, 0}, {0, 1, 2, 0}};
  prim.weights = {{1, 0, 0, 0}, {1, 0, 0, 0}, {0.75f, 0.25f, 0, 0}, {0.5f, 0.25f, 0.25f, 0}};
  prim.indices = {0, 1, 2, 0, 2, 3};
  prim.baseColor = glm::vec4(0.2f, 0.4f, 0.6f, 1.0f);
  asset.meshes.push_back(prim);
  MeshPrimitive plain = prim;
  plain.name = "hat";
  plain.node = 2;
  plain.skin = -1;
  plain.jointIndices.clear();
  plain.weights.clear();
  plain.normals.clear();
  asset.meshes.push_back(plain);
  return asset;
}

std::vector<AnimationClip> MakeWriterClips() {
  AnimationClip clip;
  clip.name = "wave";
  clip.duration = 1.0f;
  Track rotation;
  rotation.joint = 1;
  rotation.times = {0.0f, 0.5f, 1.0f};
  glm::quat q = glm::angleAxis(1.0f, glm::normalize(glm::vec3(1, 2, 3)));
  rotation.values = {{0, 0, 0, 1}, {q.x, q.y, q.z, q.w}, {0, 0, 0, 1}};
  Track step;
  step.joint = 0;
  step.path = TrackPath::kTranslation;
  step.interpolation = Interpolation::kStep;
  step.times = {0.0f, 0.5f};
  step.values = {{0, 1, 0, 0}, {0, 1.1f, 0, 0}};
  Track cubic;
  cubic.joint = 2;
  cubic.path = TrackPath::kScale;
  cubic.interpolation = Interpolation::kCubicSpline;
  cubic.times = {0.0f, 1.0f};
  cubic.values = {{0, 0, 0, 0},    {1, 1, 1, 0}, {0.5f, 0, 0, 0},
                  {0, 0.5f, 0, 0}, {2, 2, 2, 0}, {0, 0, 0, 0}};
  clip.tracks = {rotation, step, cubic};
  AnimationClip second;
  second.name = "idle";
  second.duration = 2.0f / 60;
  Track t = rotation;
  t.joint = 0;
  t.times = {0.0f, 1.0f / 60, 2.0f / 60};
  second.tracks = {t};
  return {clip, second};
}

TEST(GltfWriter, RoundTripPreservesEverything) {
  Asset asset = MakeWriterAsset();
  std::vector<AnimationClip> clips = MakeWriterClips();
  Expected<std::vector<uint8_t>> glb = WriteGlb(asset, clips);
  ASSERT_OK(glb);
  Expected<std::vector<uint8_t>> again = WriteGlb(asset, clips);
  ASSERT_OK(again);
  EXPECT_EQ(*glb, *again) << "output must be deterministic";
  EXPECT_EQ(glb->size() % 4, 0u);
  Expected<Asset> back = LoadBytes(*glb);
  ASSERT_OK(back);
  ExpectSameAsset(asset, *back, clips);
  // Key spacing 0.5 s is no common rate (30 fps fallback); 1/60 s snaps to 60 fps.
  EXPECT_FLOAT_EQ(back->clips[0].frameRate, 30.0f);
  EXPECT_FLOAT_EQ(back->clips[1].frameRate, 60.0f);
}

TEST(GltfWriter, RejectsInvalidInput) {
  Asset asset = MakeWriterAsset();
  std::vector<AnimationClip> clips = MakeWriterClips();
  clips[0].tracks[0].times = {0.0f, 0.5f, 0.5f};
  ExpectError(WriteGlb(asset, clips), "not strictly increasing at key 2");
  clips = MakeWriterClips();
  clips[0].tracks[1].values[0].x = std::numeric_limits<float>::quiet_NaN();
  ExpectError(WriteGlb(asset, clips), "track 1: non-finite value 0");
  asset.meshes[0].jointIndices[2].x = 9;
  ExpectError(WriteGlb(asset, {}), "uses joint 9 of a 3-joint skin");
  EXPECT_FALSE(WriteGlb(Asset(), {}).ok());
}

TEST(GltfWriter, SharedFilesRoundTrip) {
  EGOMAP_REQUIRE_SHARED_DATA();
  for (const char* file : {"characters/khronos_CesiumMan.glb", "characters/quaternius_Wizard.glb",
                           "characters/valid_White_F_2_Busi.glb", "motions/three-vrm_test.vrma",
                           "motions/cmu_05_03_folding_arms_iclone-ccrig.bvh"}) {
    SCOPED_TRACE(file);
    Expected<Asset> asset = LoadShared(file);
#if defined(EGOMAP_NO_MESHOPT) || defined(__EMSCRIPTEN__)
    if (!asset.ok()) continue;
#endif
    ASSERT_OK(asset);
    Expected<std::vector<uint8_t>> glb = WriteGlb(*asset, asset->clips);
    ASSERT_OK(glb);
    Expected<Asset> back = LoadBytes(*glb);
    ASSERT_OK(back);
    ExpectSameAsset(*asset, *back, asset->clips);
    // The bind pose survives too (rebuilt from the written IBMs).
    for (int j = 0; j < asset->skeleton.jointCount(); ++j)
      EXPECT_LE(glm::length(asset->bindLocal[j].translation - back->bindLocal[j].translation),
                1e-4f * (1 + glm::length(asset->bindLocal[j].translation)));
  }
}

// Writes the files that tests/node/validate_glb.mjs runs the Khronos glTF validator on.
TEST(GltfWriter, WritesFilesForValidator) {
  const char* override = std::getenv("EGOMAP_VALIDATOR_DIR");
  const std::string dir = override ? override : std::string(EGOMAP_BINARY_DIR) + "/validator";
  mkdir(dir.c_str(), 0755);
  auto write = [&](const std::string& name, const std::vector<uint8_t>& bytes) {
    std::ofstream f(dir + "/" + name, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
    ASSERT_TRUE(f.good()) << dir << "/" << name;
  };
  Expected<std::vector<uint8_t>> synthetic = WriteGlb(MakeWriterAsset(), MakeWriterClips());
  ASSERT_OK(synthetic);
  write("synthetic.glb", *synthetic);
  if (!test::HaveSharedData()) return;
  for (const char* file :
       {"characters/khronos_CesiumMan.glb", "characters/quaternius_Wizard.glb",
        "characters/quaternius_Robot.glb", "characters/stamenov_girl.glb",
        "characters/valid_White_M_2_Medi.glb", "characters/vrmc_isBinary_Overrides.vrm",
        "motions/three-vrm_test.vrma", "motions/cmu_05_03_folding_arms_iclone-ccrig.bvh"}) {
    Expected<Asset> asset = LoadShared(file);
    if (!asset.ok()) continue;  // a build without meshopt cannot read the VALID avatars
    Expected<std::vector<uint8_t>> glb = WriteGlb(*asset, asset->clips);
    ASSERT_OK(glb);
    std::string name = file;
    name = name.substr(name.find('/') + 1);
    write(name.substr(0, name.rfind('.')) + ".glb", *glb);
  }
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

// Random corruptions of a valid file must give an error or a usable asset, never a crash (run
// under the sanitizers in scripts/test.d/20-sanitizers.sh).
TEST(GltfLoaderRobustness, MutatedBytesNeverCrash) {
  TestGltf g;
  std::vector<uint8_t> base = g.Glb();
  Expected<std::vector<uint8_t>> written = WriteGlb(MakeWriterAsset(), MakeWriterClips());
  ASSERT_OK(written);
  uint32_t state = 12345;
  auto next = [&]() {
    state = state * 1664525u + 1013904223u;
    return state >> 8;
  };
  const char kJsonNoise[] = "-9e{}[],\":0.1234567890";
  int loaded = 0, rejected = 0;
  for (int iteration = 0; iteration < 4000; ++iteration) {
    std::vector<uint8_t> bytes = iteration % 2 ? base : *written;
    const int kind = iteration % 5;
    if (kind == 4) {
      bytes.resize(next() % bytes.size());
    } else {
      const int edits = 1 + static_cast<int>(next() % 4);
      for (int e = 0; e < edits; ++e) {
        size_t at = 20 + next() % (bytes.size() - 20);  // keep the GLB header mostly intact
        if (kind == 3) at = next() % bytes.size();
        bytes[at] = kind == 0 ? static_cast<uint8_t>(next())
                              : static_cast<uint8_t>(kJsonNoise[next() % (sizeof(kJsonNoise) - 1)]);
      }
    }
    Expected<Asset> asset = LoadBytes(bytes);
    if (!asset.ok()) {
      EXPECT_FALSE(asset.message().empty());
      ++rejected;
      continue;
    }
    ++loaded;
    std::vector<Transform> local(asset->skeleton.jointCount());
    for (const AnimationClip& clip : asset->clips)
      EXPECT_OK(SampleClip(asset->skeleton, clip, clip.duration * 0.5f, local));
    (void)WriteGlb(*asset, asset->clips);  // may refuse, must not crash
  }
  EXPECT_GT(rejected, 100);
  EXPECT_GT(loaded, 10);
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

// Depth comes from the file: nothing may recurse on it (a 5000-node chain, deeply nested JSON).
TEST(GltfLoaderRobustness, DeepHierarchiesAndNesting) {
  json doc = {{"asset", {{"version", "2.0"}}}};
  doc["nodes"] = json::array();
  const int n = 5000;
  for (int i = 0; i < n; ++i) {
    json node = {{"translation", {0.0, 0.001, 0.0}}};
    if (i + 1 < n) node["children"] = {i + 1};
    doc["nodes"].push_back(node);
  }
  std::string text = doc.dump();
  Expected<Asset> asset = LoadBytes(std::vector<uint8_t>(text.begin(), text.end()));
  ASSERT_OK(asset);
  ASSERT_EQ(asset->skeleton.jointCount(), n);
  EXPECT_EQ(asset->skeleton.parents[n - 1], n - 2);
  std::vector<glm::mat4> global = Globals(asset->skeleton, asset->skeleton.restLocal);
  EXPECT_NEAR(global[n - 1][3].y, 0.001f * n, 1e-3f);

  std::string nested = "{\"a\":" + std::string(100000, '[') + std::string(100000, ']') + "}";
  ExpectError(LoadBytes(std::vector<uint8_t>(nested.begin(), nested.end())), "has no nodes");
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

#if !defined(EGOMAP_NO_MESHOPT) && !defined(__EMSCRIPTEN__)
// Corrupt or lying EXT_meshopt_compression data gives an error naming the bufferView.
TEST(GltfLoaderErrors, CorruptMeshoptData) {
  EGOMAP_REQUIRE_SHARED_DATA();
  std::vector<uint8_t> bytes = test::ReadBytes(SharedData("characters/valid_White_F_2_Busi.glb"));
  ASSERT_GT(bytes.size(), 20u);
  uint32_t jsonLength = 0;
  std::memcpy(&jsonLength, &bytes[12], 4);
  json doc = json::parse(bytes.begin() + 20, bytes.begin() + 20 + jsonLength, nullptr, false);
  ASSERT_FALSE(doc.is_discarded());
  int view = -1;
  for (size_t v = 0; v < doc["bufferViews"].size() && view < 0; ++v) {
    const json& ext = doc["bufferViews"][v]["extensions"];
    if (ext.is_object() && ext.contains("EXT_meshopt_compression") &&
        ext["EXT_meshopt_compression"]["mode"] == "ATTRIBUTES")
      view = static_cast<int>(v);
  }
  ASSERT_GE(view, 0);
  const json& ext = doc["bufferViews"][view]["extensions"]["EXT_meshopt_compression"];
  const size_t binStart = 20 + jsonLength + 8;
  const size_t offset = binStart + ext.value("byteOffset", 0u);
  std::vector<uint8_t> corrupt = bytes;
  corrupt[offset] = 0x00;  // the vertex codec header byte
  ExpectError(LoadBytes(corrupt), "bufferView " + std::to_string(view));
  ExpectError(LoadBytes(corrupt), "(EXT_meshopt_compression): compressed data is corrupt");
}
#endif

}  // namespace
}  // namespace egomap
