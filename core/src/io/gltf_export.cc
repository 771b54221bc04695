// ExportGltf: the user's own glTF document with the retargeted clip added (docs/io-gltf.md
// "Export"). The JSON is kept as parsed, so every material, image, morph target, extension and
// extra survives; only buffers (packed into one), bufferViews (re-pointed), images with external
// URIs (embedded in a .glb) and animations change.
#include <algorithm>
#include <cctype>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "egomap/io.h"
#include "io/gltf_internal.h"

namespace egomap {
namespace {

using gltf::json;
using Resources = std::vector<std::pair<std::string, std::vector<uint8_t>>>;

std::string S(uint64_t v) { return std::to_string(v); }

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string ExtensionOf(const std::string& path) {
  const size_t slash = path.find_last_of("/\\");
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return Lower(path.substr(dot + 1));
}

bool IsMeshoptFallback(const json& buffer) {
  auto ext = buffer.find("extensions");
  if (ext == buffer.end() || !ext->is_object()) return false;
  auto meshopt = ext->find("EXT_meshopt_compression");
  if (meshopt == ext->end() || !meshopt->is_object()) return false;
  auto fallback = meshopt->find("fallback");
  return fallback != meshopt->end() && fallback->is_boolean() && fallback->get<bool>();
}

bool GetUint(const json& o, const char* key, uint64_t* out) {
  auto it = o.find(key);
  if (it == o.end()) return false;
  if (!it->is_number_unsigned()) return false;
  *out = it->get<uint64_t>();
  return true;
}

// The parsed document and the bytes of each of its buffers (fallback buffers have none).
struct SourceParts {
  json root;
  bool isGlb = false;
  std::vector<std::vector<uint8_t>> bufferBytes;
  std::vector<char> bufferIsFallback;
};

Status ReadSource(const SourceDocument& document, SourceParts* out) {
  Span<const uint8_t> bytes(document.bytes);
  gltf::GlbChunks chunks;
  std::string text;
  if (bytes.size() >= 4 && gltf::ReadU32(bytes.data()) == gltf::kGlbMagic) {
    EGOMAP_RETURN_IF_ERROR(gltf::SplitGlb(bytes, &chunks));
    out->isGlb = true;
    text = std::move(chunks.jsonText);
  } else {
    text.assign(document.bytes.begin(), document.bytes.end());
  }
  if (text.size() >= 3 && static_cast<uint8_t>(text[0]) == 0xEF &&
      static_cast<uint8_t>(text[1]) == 0xBB && static_cast<uint8_t>(text[2]) == 0xBF)
    text.erase(0, 3);  // UTF-8 byte order mark
  out->root = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (out->root.is_discarded() || !out->root.is_object())
    return Status::Error("the source document's JSON does not parse");
  auto buffers = out->root.find("buffers");
  if (buffers == out->root.end()) return Status::Ok();
  if (!buffers->is_array()) return Status::Error("'buffers' is not an array");
  out->bufferBytes.resize(buffers->size());
  out->bufferIsFallback.assign(buffers->size(), 0);
  for (size_t i = 0; i < buffers->size(); ++i) {
    const json& b = (*buffers)[i];
    const std::string where = "buffer " + S(i);
    uint64_t byteLength = 0;
    if (!b.is_object() || !GetUint(b, "byteLength", &byteLength))
      return Status::Error(where + " has no valid byteLength");
    auto uriIt = b.find("uri");
    std::vector<uint8_t>& data = out->bufferBytes[i];
    if (uriIt != b.end() && uriIt->is_string()) {
      const std::string uri = uriIt->get<std::string>();
      if (uri.compare(0, 5, "data:") == 0) {
        const size_t comma = uri.find(',');
        if (comma == std::string::npos ||
            !gltf::DecodeBase64(uri.data() + comma + 1, uri.size() - comma - 1, &data))
          return Status::Error(where + ": the data: URI is not valid base64");
      } else {
        const std::vector<uint8_t>* found = gltf::FindResource(document.resources, uri);
        if (found == nullptr)
          return Status::Error(where + " refers to the external file '" + uri +
                               "', which was not supplied");
        data = *found;
      }
    } else if (out->isGlb && i == 0 && chunks.haveBin) {
      data.assign(chunks.bin.begin(), chunks.bin.end());
    } else if (IsMeshoptFallback(b)) {
      out->bufferIsFallback[i] = 1;
      continue;
    } else {
      return Status::Error(where + " has no data");
    }
    if (data.size() < byteLength)
      return Status::Error(where + ": byteLength is " + S(byteLength) + " but only " +
                           S(data.size()) + " bytes are present");
    data.resize(static_cast<size_t>(byteLength));
  }
  return Status::Ok();
}

// Buffers with data become one buffer 0 (each start 16-byte aligned, so every view keeps its
// alignment); EXT_meshopt_compression fallback buffers, which have no data, follow unchanged.
Status PackBuffers(SourceParts& parts, std::vector<uint8_t>* packed, json* buffersOut) {
  const size_t count = parts.bufferBytes.size();
  std::vector<int> newIndex(count, 0);
  std::vector<uint64_t> base(count, 0);
  json buffers = json::array({json::object()});
  for (size_t i = 0; i < count; ++i) {
    if (parts.bufferIsFallback[i]) {
      newIndex[i] = static_cast<int>(buffers.size());
      buffers.push_back(parts.root["buffers"][i]);
      continue;
    }
    while (packed->size() % 16 != 0) packed->push_back(0);
    base[i] = packed->size();
    packed->insert(packed->end(), parts.bufferBytes[i].begin(), parts.bufferBytes[i].end());
    std::vector<uint8_t>().swap(parts.bufferBytes[i]);
  }
  auto remap = [&](json& o, const std::string& where) -> Status {
    uint64_t buffer = 0, offset = 0;
    if (!GetUint(o, "buffer", &buffer) || buffer >= count)
      return Status::Error(where + ": 'buffer' is missing or out of range");
    GetUint(o, "byteOffset", &offset);
    o["buffer"] = newIndex[buffer];
    if (!parts.bufferIsFallback[buffer]) o["byteOffset"] = offset + base[buffer];
    return Status::Ok();
  };
  auto views = parts.root.find("bufferViews");
  if (views != parts.root.end() && views->is_array()) {
    for (size_t v = 0; v < views->size(); ++v) {
      json& view = (*views)[v];
      if (!view.is_object()) return Status::Error("bufferView " + S(v) + " is not an object");
      EGOMAP_RETURN_IF_ERROR(remap(view, "bufferView " + S(v)));
      auto ext = view.find("extensions");
      if (ext != view.end() && ext->is_object()) {
        auto meshopt = ext->find("EXT_meshopt_compression");
        if (meshopt != ext->end() && meshopt->is_object())
          EGOMAP_RETURN_IF_ERROR(
              remap(*meshopt, "bufferView " + S(v) + " EXT_meshopt_compression"));
      }
    }
  }
  *buffersOut = std::move(buffers);
  return Status::Ok();
}

const char* MimeTypeFor(const std::string& extension) {
  if (extension == "png") return "image/png";
  if (extension == "jpg" || extension == "jpeg") return "image/jpeg";
  if (extension == "webp") return "image/webp";
  if (extension == "ktx2") return "image/ktx2";
  return nullptr;
}

// Images with external URIs: embedded as bufferViews in a .glb; in a .gltf written beside it
// under a plain file name (never a path, so nothing lands outside the output folder).
Status PlaceImages(json& root, const Resources& resources, OutputFormat format,
                   gltf::BinBuilder* bin, ExportedFiles* files) {
  auto images = root.find("images");
  if (images == root.end() || !images->is_array()) return Status::Ok();
  for (size_t i = 0; i < images->size(); ++i) {
    json& image = (*images)[i];
    auto uriIt = image.find("uri");
    if (uriIt == image.end() || !uriIt->is_string()) continue;
    const std::string uri = uriIt->get<std::string>();
    if (uri.compare(0, 5, "data:") == 0) continue;
    const std::string where = "image " + S(i) + " ('" + uri + "')";
    const std::vector<uint8_t>* bytes = gltf::FindResource(resources, uri);
    if (bytes == nullptr)
      return Status::Error(where + " is an external file that was not supplied");
    const std::string extension = ExtensionOf(gltf::PercentDecode(uri));
    if (format == OutputFormat::kGltf) {
      std::string name = gltf::PercentDecode(uri);
      name = name.substr(name.find_last_of("/\\") == std::string::npos
                             ? 0
                             : name.find_last_of("/\\") + 1);
      const bool plain = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
      });
      if (!plain || name[0] == '.') name = "image" + S(i) + (extension.empty() ? "" : "." + extension);
      for (const auto& f : files->beside)
        if (f.first == name) name = "image" + S(i) + "_" + name;
      image["uri"] = name;
      files->beside.push_back({name, *bytes});
      continue;
    }
    const char* mime = MimeTypeFor(extension);
    std::string mimeType = mime ? mime : "";
    auto given = image.find("mimeType");
    if (given != image.end() && given->is_string()) mimeType = given->get<std::string>();
    if (mimeType.empty())
      return Status::Error(where + ": unknown image type (give it a mimeType or a .png, .jpg, "
                                   ".webp or .ktx2 name)");
    image.erase("uri");
    image["bufferView"] = bin->AddView(bytes->data(), bytes->size(), 0);
    image["mimeType"] = mimeType;
  }
  return Status::Ok();
}

// Animated nodes must use TRS (glTF 2.0 5.25): a node given by `matrix` gets the skeleton's
// decomposition of it.
void MatrixNodesToTrs(json& nodes, const Skeleton& skeleton, const std::vector<AnimationClip>& clips,
                      const std::vector<int>& nodeOfJoint) {
  for (const AnimationClip& clip : clips) {
    for (const Track& track : clip.tracks) {
      if (track.joint < 0 || track.joint >= skeleton.jointCount()) continue;
      json& node = nodes[nodeOfJoint[track.joint]];
      if (!node.contains("matrix")) continue;
      node.erase("matrix");
      const Transform& t = skeleton.restLocal[track.joint];
      float r[4];
      QuatToXyzw(glm::normalize(t.rotation), r);
      node["translation"] = gltf::Array(&t.translation.x, 3);
      node["rotation"] = gltf::Array(r, 4);
      node["scale"] = gltf::Array(&t.scale.x, 3);
    }
  }
}

Status BuildDocument(const Asset& asset, const std::vector<AnimationClip>& clips,
                     OutputFormat format, const ExportOptions& options, json* rootOut,
                     std::vector<uint8_t>* binOut, ExportedFiles* files) {
  SourceParts parts;
  EGOMAP_RETURN_IF_ERROR(ReadSource(*asset.document, &parts));
  json& root = parts.root;
  std::vector<uint8_t> packed;
  json buffers;
  EGOMAP_RETURN_IF_ERROR(PackBuffers(parts, &packed, &buffers));

  auto nodes = root.find("nodes");
  if (nodes == root.end() || !nodes->is_array())
    return Status::Error("the source document has no nodes");
  const Skeleton& skeleton = asset.skeleton;
  std::vector<int> nodeOfJoint(static_cast<size_t>(skeleton.jointCount()));
  for (int j = 0; j < skeleton.jointCount(); ++j) {
    const int node = j < static_cast<int>(skeleton.sourceIndex.size()) ? skeleton.sourceIndex[j] : -1;
    if (node < 0 || node >= static_cast<int>(nodes->size()) || !(*nodes)[node].is_object())
      return Status::Error("joint " + S(j) + " '" + skeleton.names[j] +
                           "' is not a node of the source document");
    nodeOfJoint[j] = node;
  }
  // A skinned mesh ignores its node's transform, and the validator flags animating that node
  // (ANIMATION_CHANNEL_TARGET_NODE_SKIN): such tracks are left out.
  std::vector<AnimationClip> written = clips;
  for (AnimationClip& clip : written) {
    clip.tracks.erase(std::remove_if(clip.tracks.begin(), clip.tracks.end(),
                                     [&](const Track& track) {
                                       return track.joint >= 0 &&
                                              track.joint < skeleton.jointCount() &&
                                              (*nodes)[nodeOfJoint[track.joint]].contains("skin");
                                     }),
                      clip.tracks.end());
  }
  MatrixNodesToTrs(*nodes, skeleton, written, nodeOfJoint);

  json views = root.contains("bufferViews") ? root["bufferViews"] : json::array();
  json accessors = root.contains("accessors") ? root["accessors"] : json::array();
  if (!views.is_array() || !accessors.is_array())
    return Status::Error("'bufferViews' or 'accessors' is not an array");
  gltf::BinBuilder bin(0, std::move(packed), std::move(views), std::move(accessors));
  EGOMAP_RETURN_IF_ERROR(PlaceImages(root, asset.document->resources, format, &bin, files));

  json animations = json::array();
  if (options.keepAnimations && root.contains("animations") && root["animations"].is_array())
    animations = root["animations"];
  root.erase("animations");
  std::map<std::vector<float>, int> inputs;
  for (size_t c = 0; c < written.size(); ++c)
    EGOMAP_RETURN_IF_ERROR(gltf::WriteClip(written[c], c, nodeOfJoint, &bin, &inputs, &animations));
  if (!animations.empty()) root["animations"] = std::move(animations);

  while (bin.bin().size() % 4 != 0) bin.bin().push_back(0);
  if (!bin.views().empty()) root["bufferViews"] = std::move(bin.views());
  if (!bin.accessors().empty()) root["accessors"] = std::move(bin.accessors());
  if (bin.bin().empty() && buffers.size() == 1) {
    root.erase("buffers");
  } else {
    buffers[0]["byteLength"] = bin.bin().size();
    root["buffers"] = std::move(buffers);
  }
  *rootOut = std::move(root);
  *binOut = std::move(bin.bin());
  return Status::Ok();
}

// WriteGlb's rebuild of the asset (no source document, or only the nodes and the clips).
Status BuildRebuilt(const Asset& asset, const std::vector<AnimationClip>& clips,
                    const ExportOptions& options, json* rootOut, std::vector<uint8_t>* binOut) {
  Asset stripped;
  const Asset* from = &asset;
  WriteOptions write;
  if (options.animationOnly) {
    stripped.format = asset.format;
    stripped.skeleton = asset.skeleton;
    stripped.bindLocal = asset.bindLocal;
    from = &stripped;
    write.includeMeshes = false;
  }
  std::vector<AnimationClip> all;
  if (options.keepAnimations && !options.animationOnly) all = asset.clips;
  all.insert(all.end(), clips.begin(), clips.end());
  auto glb = WriteGlb(*from, all, write);
  if (!glb.ok()) return glb.status();
  gltf::GlbChunks chunks;
  EGOMAP_RETURN_IF_ERROR(gltf::SplitGlb(*glb, &chunks));
  *rootOut = json::parse(chunks.jsonText, nullptr, false);
  binOut->assign(chunks.bin.begin(), chunks.bin.end());
  return Status::Ok();
}

}  // namespace

const char* OutputFormatName(OutputFormat f) {
  switch (f) {
    case OutputFormat::kGlb:
      return "glb";
    case OutputFormat::kGltf:
      return "gltf";
    case OutputFormat::kVrm:
      return "vrm";
    case OutputFormat::kVrma:
      return "vrma";
    case OutputFormat::kBvh:
      return "bvh";
  }
  return "glb";
}

Expected<OutputFormat> ParseOutputFormat(const std::string& name) {
  const std::string n = Lower(name);
  for (OutputFormat f : {OutputFormat::kGlb, OutputFormat::kGltf, OutputFormat::kVrm,
                         OutputFormat::kVrma, OutputFormat::kBvh})
    if (n == OutputFormatName(f)) return f;
  return Status::Error("unknown output format '" + name +
                       "' (expected glb, gltf, vrm, vrma or bvh)");
}

Expected<OutputFormat> OutputFormatForPath(const std::string& path) {
  const std::string extension = ExtensionOf(path);
  if (extension.empty())
    return Status::Error(path + ": the output has no extension (use .glb, .gltf, .vrm, .vrma or .bvh)");
  auto f = ParseOutputFormat(extension);
  if (!f.ok())
    return Status::Error(path + ": unknown output extension '." + extension +
                         "' (use .glb, .gltf, .vrm, .vrma or .bvh)");
  return f;
}

Expected<ExportedFiles> ExportGltf(const Asset& asset, const std::vector<AnimationClip>& clips,
                                   OutputFormat format, const ExportOptions& options) {
  if (format != OutputFormat::kGlb && format != OutputFormat::kGltf && format != OutputFormat::kVrm)
    return Status::Error(std::string("ExportGltf: cannot write ") + OutputFormatName(format));
  if (format == OutputFormat::kVrm && asset.format != Format::kVrm)
    return Status::Error(std::string("a .vrm output needs a VRM target (this target is ") +
                         FormatName(asset.format) + "; write .glb instead)");
  ExportedFiles files;
  json root;
  std::vector<uint8_t> bin;
  Status st = asset.document && !options.animationOnly
                  ? BuildDocument(asset, clips, format, options, &root, &bin, &files)
                  : BuildRebuilt(asset, clips, options, &root, &bin);
  if (!st.ok()) return Status::Error("export: " + st.message());
  if (format == OutputFormat::kGltf) {
    if (!bin.empty()) {
      root["buffers"][0]["uri"] = options.bufferUri;
      files.beside.insert(files.beside.begin(), {options.bufferUri, std::move(bin)});
    }
    std::string text = root.dump(1, ' ', false, json::error_handler_t::replace);
    text.push_back('\n');
    files.bytes.assign(text.begin(), text.end());
    return files;
  }
  auto glb = gltf::AssembleGlb(root.dump(-1, ' ', false, json::error_handler_t::replace),
                               std::move(bin));
  if (!glb.ok()) return Status::Error("export: " + glb.message());
  files.bytes = std::move(*glb);
  return files;
}

std::vector<ExternalUri> ExternalUris(Span<const uint8_t> bytes) {
  std::vector<ExternalUri> uris;
  if (bytes.size() >= 4 && gltf::ReadU32(bytes.data()) == gltf::kGlbMagic) return uris;
  json root = json::parse(bytes.begin(), bytes.end(), nullptr, false);
  if (root.is_discarded() || !root.is_object()) return uris;
  for (const char* key : {"buffers", "images"}) {
    auto list = root.find(key);
    if (list == root.end() || !list->is_array()) continue;
    for (const json& item : *list) {
      if (!item.is_object()) continue;
      auto uri = item.find("uri");
      if (uri == item.end() || !uri->is_string()) continue;
      const std::string text = uri->get<std::string>();
      if (text.empty() || text.compare(0, 5, "data:") == 0) continue;
      const bool isBuffer = std::string(key) == "buffers";
      auto same = std::find_if(uris.begin(), uris.end(),
                               [&](const ExternalUri& u) { return u.uri == text; });
      if (same == uris.end())
        uris.push_back({text, isBuffer});
      else
        same->isBuffer |= isBuffer;
    }
  }
  return uris;
}

}  // namespace egomap
