// Pieces shared by the glTF loader, the rebuild writer (WriteGlb) and the document export
// (ExportGltf). Private to core/src/io (docs/io-gltf.md).
#pragma once
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "egomap/asset.h"
#include "egomap/span.h"
#include "egomap/status.h"

namespace egomap::gltf {

using json = nlohmann::json;

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;
constexpr uint32_t kChunkBin = 0x004E4942;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;
constexpr int kFloat = 5126;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

uint32_t ReadU32(const uint8_t* p);
// RFC 4648 base64 and base64url; white space skipped, stops at '='. False on a bad character.
bool DecodeBase64(const char* text, size_t size, std::vector<uint8_t>* out);
std::string PercentDecode(const std::string& s);

// The chunks of a GLB container, checked against the header (messages without the file name).
struct GlbChunks {
  std::string jsonText;
  Span<const uint8_t> bin;
  bool haveBin = false;
};
Status SplitGlb(Span<const uint8_t> bytes, GlbChunks* out);
// A GLB from JSON text and BIN bytes: JSON padded with spaces, BIN with zeros.
Expected<std::vector<uint8_t>> AssembleGlb(std::string jsonText, std::vector<uint8_t> bin);

// The file a relative URI names among the supplied resources (exact, then percent-decoded).
const std::vector<uint8_t>* FindResource(
    const std::vector<std::pair<std::string, std::vector<uint8_t>>>& resources,
    const std::string& uri);

// Appends 4-byte aligned bufferViews and accessors to buffer `buffer`, after `bin`'s bytes.
class BinBuilder {
 public:
  BinBuilder(int buffer, std::vector<uint8_t> bin, json views, json accessors)
      : buffer_(buffer), bin_(std::move(bin)), views_(std::move(views)),
        accessors_(std::move(accessors)) {}
  BinBuilder() : BinBuilder(0, {}, json::array(), json::array()) {}
  int AddView(const void* data, size_t bytes, int target);
  int AddAccessor(const void* data, size_t count, int componentType, const char* type,
                  int components, int target, json min = nullptr, json max = nullptr);
  std::vector<uint8_t>& bin() { return bin_; }
  json& views() { return views_; }
  json& accessors() { return accessors_; }

 private:
  int buffer_;
  std::vector<uint8_t> bin_;
  json views_;
  json accessors_;
};

json Array(const float* v, size_t n);

// Writes one clip as a glTF animation (nothing when it has no track). Track joint j animates node
// nodeOfJoint[j]. Refuses non-finite values, non-increasing times, two tracks on a joint and path.
Status WriteClip(const AnimationClip& clip, size_t clipIndex, const std::vector<int>& nodeOfJoint,
                 BinBuilder* bin, std::map<std::vector<float>, int>* inputs, json* animations);

}  // namespace egomap::gltf
