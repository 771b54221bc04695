// glTF 2.0 / GLB / VRM 0.x / VRM 1.0 / VRMA loader (docs/io-gltf.md).
//
// The JSON is read with nlohmann json without exceptions and every byte range is checked here,
// so a malformed file gives an error naming the accessor / bufferView / node, never a crash.
// tinygltf is not used for reading: 2.7 copies the GLB BIN chunk into every uri-less buffer
// (breaking EXT_meshopt_compression fallback buffers) and opens external files itself.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "egomap/humanoid.h"
#include "egomap/io.h"
#include "egomap/skeleton.h"
#include "io/gltf_internal.h"
#ifndef EGOMAP_NO_MESHOPT
#include <meshoptimizer.h>
#endif
#ifndef EGOMAP_NO_DRACO
#include <draco/compression/decode.h>
#include <draco/mesh/mesh.h>
#endif
#include <map>

namespace egomap {
namespace {

using json = nlohmann::json;

using gltf::DecodeBase64;
using gltf::kFloat;
using gltf::kGlbMagic;
using gltf::ReadU32;

std::string S(uint64_t v) { return std::to_string(v); }

const json* Find(const json& o, const char* key) {
  if (!o.is_object()) return nullptr;
  auto it = o.find(key);
  return it == o.end() ? nullptr : &*it;
}

// Records where the JSON text stops parsing (nlohmann's SAX interface, no exceptions).
struct JsonErrorLocator {
  size_t position = 0;
  std::string token;
  bool null() { return true; }
  bool boolean(bool) { return true; }
  bool number_integer(json::number_integer_t) { return true; }
  bool number_unsigned(json::number_unsigned_t) { return true; }
  bool number_float(json::number_float_t, const std::string&) { return true; }
  bool string(std::string&) { return true; }
  bool binary(json::binary_t&) { return true; }
  bool start_object(size_t) { return true; }
  bool key(std::string&) { return true; }
  bool end_object() { return true; }
  bool start_array(size_t) { return true; }
  bool end_array() { return true; }
  bool parse_error(size_t pos, const std::string& last, const nlohmann::detail::exception&) {
    position = pos;
    token = last;
    return false;
  }
};

int ComponentSize(int componentType) {
  switch (componentType) {
    case 5120:
    case 5121:
      return 1;
    case 5122:
    case 5123:
      return 2;
    case 5125:
    case 5126:
      return 4;
    default:
      return 0;
  }
}

// Number of components and matrix size (0 for non-matrices) of an accessor type.
int TypeComponents(const std::string& type, int* matrixN) {
  *matrixN = 0;
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT2") return *matrixN = 2, 4;
  if (type == "MAT3") return *matrixN = 3, 9;
  if (type == "MAT4") return *matrixN = 4, 16;
  return 0;
}

// One component as a number; normalized integers map to [0, 1] / [-1, 1] (glTF 2.0 3.11).
double ReadComponent(const uint8_t* p, int componentType, bool normalized) {
  switch (componentType) {
    case 5120: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case 5121:
      return normalized ? p[0] / 255.0 : p[0];
    case 5122: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case 5123: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case 5125: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

struct Doc {
  const LoadOptions* options = nullptr;
  std::string file;
  json root;
  bool isGlb = false;
  bool haveBin = false;
  Span<const uint8_t> bin;
  const json* nodes = nullptr;
  const json* accessors = nullptr;
  const json* bufferViews = nullptr;
  const json* buffers = nullptr;
  size_t nodeCount = 0, accessorCount = 0, viewCount = 0, bufferCount = 0;
  std::vector<char> bufferResolved;
  std::vector<std::vector<uint8_t>> bufferOwned;
  std::vector<Span<const uint8_t>> bufferData;
  std::vector<char> viewResolved;
  std::vector<std::vector<uint8_t>> viewDecoded;
  std::vector<Span<const uint8_t>> viewData;
  std::vector<uint64_t> viewStride;
  uint64_t decodedBytes = 0;
  // KHR_draco_mesh_compression: the decoded elements of each accessor a Draco primitive fills,
  // tightly packed in the accessor's componentType; read like a bufferView.
  std::map<int, std::vector<uint8_t>> dracoAccessors;
  std::vector<std::string>* warnings = nullptr;

  Status Error(const std::string& message) const { return Status::Error(file + ": " + message); }
  void Warn(const std::string& message) const { warnings->push_back(message); }
};

// A non-negative integer property; absent leaves *out unchanged unless required.
Status GetUint(const Doc& d, const json& o, const char* key, const std::string& where,
               uint64_t* out, bool required) {
  const json* v = Find(o, key);
  if (v == nullptr) {
    if (required) return d.Error(where + " has no '" + key + "'");
    return Status::Ok();
  }
  if (v->is_number_unsigned()) {
    *out = v->get<uint64_t>();
    return Status::Ok();
  }
  if (v->is_number_float()) {
    double x = v->get<double>();
    if (x >= 0.0 && x < 9.0e15 && std::floor(x) == x) {
      *out = static_cast<uint64_t>(x);
      return Status::Ok();
    }
  }
  return d.Error(where + ": '" + key + "' must be a non-negative integer");
}

// An index property that must be < count.
Status GetIndex(const Doc& d, const json& o, const char* key, const std::string& where,
                size_t count, const char* what, int* out, bool required) {
  uint64_t v = 0;
  bool present = Find(o, key) != nullptr;
  EGOMAP_RETURN_IF_ERROR(GetUint(d, o, key, where, &v, required));
  if (!present) return Status::Ok();
  if (v >= count)
    return d.Error(where + ": '" + key + "' = " + S(v) + " is out of range (the file has " +
                   S(count) + " " + what + ")");
  *out = static_cast<int>(v);
  return Status::Ok();
}

Status GetString(const Doc& d, const json& o, const char* key, const std::string& where,
                 std::string* out) {
  const json* v = Find(o, key);
  if (v == nullptr) return Status::Ok();
  if (!v->is_string()) return d.Error(where + ": '" + key + "' must be a string");
  *out = v->get<std::string>();
  return Status::Ok();
}

// A fixed-size array of numbers (translation, rotation, matrix, baseColorFactor...).
Status GetNumbers(const Doc& d, const json& o, const char* key, const std::string& where, size_t n,
                  float* out, bool* present) {
  const json* v = Find(o, key);
  if (present) *present = v != nullptr;
  if (v == nullptr) return Status::Ok();
  if (!v->is_array() || v->size() != n)
    return d.Error(where + ": '" + key + "' must be an array of " + S(n) + " numbers");
  for (size_t i = 0; i < n; ++i) {
    const json& e = (*v)[i];
    if (!e.is_number()) return d.Error(where + ": '" + key + "' must contain numbers only");
    double x = e.get<double>();
    if (!std::isfinite(x) || std::fabs(x) > 3.0e38)
      return d.Error(where + ": '" + key + "' has a non-finite value");
    out[i] = static_cast<float>(x);
  }
  return Status::Ok();
}

Status TopArray(const Doc& d, const char* key, const json** out, size_t* count) {
  const json* v = Find(d.root, key);
  *out = nullptr;
  *count = 0;
  if (v == nullptr) return Status::Ok();
  if (!v->is_array()) return d.Error("'" + std::string(key) + "' must be an array");
  *out = v;
  *count = v->size();
  return Status::Ok();
}

bool IsMeshoptFallback(const json& buffer) {
  const json* ext = Find(buffer, "extensions");
  const json* meshopt = ext ? Find(*ext, "EXT_meshopt_compression") : nullptr;
  const json* fallback = meshopt ? Find(*meshopt, "fallback") : nullptr;
  return fallback && fallback->is_boolean() && fallback->get<bool>();
}

Status ResolveBuffer(Doc& d, int index, Span<const uint8_t>* out) {
  if (d.bufferResolved[index]) {
    *out = d.bufferData[index];
    return Status::Ok();
  }
  const std::string where = "buffer " + S(index);
  const json& b = (*d.buffers)[index];
  if (!b.is_object()) return d.Error(where + " is not an object");
  uint64_t byteLength = 0;
  EGOMAP_RETURN_IF_ERROR(GetUint(d, b, "byteLength", where, &byteLength, true));
  std::string uri;
  EGOMAP_RETURN_IF_ERROR(GetString(d, b, "uri", where, &uri));
  Span<const uint8_t> data;
  if (!uri.empty()) {
    if (uri.compare(0, 5, "data:") == 0) {
      size_t comma = uri.find(',');
      if (comma == std::string::npos || uri.rfind(";base64", comma) == std::string::npos)
        return d.Error(where + ": only base64 data: URIs are supported");
      if (!DecodeBase64(uri.data() + comma + 1, uri.size() - comma - 1, &d.bufferOwned[index]))
        return d.Error(where + ": the data: URI is not valid base64");
      data = Span<const uint8_t>(d.bufferOwned[index]);
    } else {
      const std::vector<uint8_t>* found = gltf::FindResource(d.options->resources, uri);
      if (found == nullptr)
        return d.Error(where + " refers to the external file '" + uri +
                       "', which was not supplied (pass it in LoadOptions::resources, embed it "
                       "as a data: URI, or use the .glb)");
      data = Span<const uint8_t>(*found);
    }
  } else if (d.isGlb && index == 0) {
    if (!d.haveBin) return d.Error(where + " has no uri and the GLB has no BIN chunk");
    data = d.bin;
  } else if (IsMeshoptFallback(b)) {
    return d.Error(where +
                   " has no data (it is an EXT_meshopt_compression fallback buffer) "
                   "but a bufferView without EXT_meshopt_compression reads it");
  } else {
    return d.Error(where + " has no uri (only buffer 0 of a .glb may use the BIN chunk)");
  }
  if (data.size() < byteLength)
    return d.Error(where + ": byteLength is " + S(byteLength) + " but only " + S(data.size()) +
                   " bytes are present");
  d.bufferData[index] = Span<const uint8_t>(data.data(), static_cast<size_t>(byteLength));
  d.bufferResolved[index] = 1;
  *out = d.bufferData[index];
  return Status::Ok();
}

#ifndef EGOMAP_NO_MESHOPT
// EXT_meshopt_compression: decodes the compressed range into the bufferView's bytes.
Status DecodeMeshopt(Doc& d, int viewIndex, const json& ext, const std::string& where,
                     uint64_t viewLength) {
  const std::string w = where + " (EXT_meshopt_compression)";
  int buffer = -1;
  uint64_t offset = 0, length = 0, stride = 0, count = 0;
  EGOMAP_RETURN_IF_ERROR(GetIndex(d, ext, "buffer", w, d.bufferCount, "buffers", &buffer, true));
  EGOMAP_RETURN_IF_ERROR(GetUint(d, ext, "byteOffset", w, &offset, false));
  EGOMAP_RETURN_IF_ERROR(GetUint(d, ext, "byteLength", w, &length, true));
  EGOMAP_RETURN_IF_ERROR(GetUint(d, ext, "byteStride", w, &stride, true));
  EGOMAP_RETURN_IF_ERROR(GetUint(d, ext, "count", w, &count, true));
  std::string mode, filter = "NONE";
  EGOMAP_RETURN_IF_ERROR(GetString(d, ext, "mode", w, &mode));
  EGOMAP_RETURN_IF_ERROR(GetString(d, ext, "filter", w, &filter));
  Span<const uint8_t> source;
  EGOMAP_RETURN_IF_ERROR(ResolveBuffer(d, buffer, &source));
  if (offset > source.size() || length > source.size() - offset)
    return d.Error(w + ": byteOffset " + S(offset) + " + byteLength " + S(length) +
                   " exceeds buffer " + S(buffer) + "'s " + S(source.size()) + " bytes");
  if (stride == 0 || stride > 256 || count == 0 || count > (1ull << 32))
    return d.Error(w + ": invalid byteStride " + S(stride) + " or count " + S(count));
  const uint64_t size = stride * count;
  const uint64_t cap = d.options->limits.maxBytes;
  if (size > cap || d.decodedBytes + size > 4 * cap)
    return d.Error(w + ": decoding needs " + S(size) + " bytes, over the limit (maxBytes " +
                   S(cap) + ")");
  if (size < viewLength)
    return d.Error(w + ": decodes to " + S(size) + " bytes but the bufferView's byteLength is " +
                   S(viewLength));
  std::vector<uint8_t>& out = d.viewDecoded[viewIndex];
  out.assign(static_cast<size_t>(size), 0);
  const uint8_t* src = source.data() + offset;
  int rc = 0;
  if (mode == "ATTRIBUTES") {
    if (stride % 4 != 0) return d.Error(w + ": ATTRIBUTES byteStride must be a multiple of 4");
    rc = meshopt_decodeVertexBuffer(out.data(), count, stride, src, length);
  } else if (mode == "TRIANGLES" || mode == "INDICES") {
    if (stride != 2 && stride != 4) return d.Error(w + ": index byteStride must be 2 or 4");
    if (mode == "TRIANGLES") {
      if (count % 3 != 0) return d.Error(w + ": TRIANGLES count is not a multiple of 3");
      rc = meshopt_decodeIndexBuffer(out.data(), count, stride, src, length);
    } else {
      rc = meshopt_decodeIndexSequence(out.data(), count, stride, src, length);
    }
  } else {
    return d.Error(w + ": unknown mode '" + mode + "'");
  }
  if (rc != 0)
    return d.Error(w + ": compressed data is corrupt (" + mode + " decoder returned " +
                   std::to_string(rc) + ")");
  if (filter != "NONE" && mode != "ATTRIBUTES")
    return d.Error(w + ": filter " + filter + " is only allowed with ATTRIBUTES");
  if (filter == "OCTAHEDRAL") {
    if (stride != 4 && stride != 8) return d.Error(w + ": OCTAHEDRAL needs byteStride 4 or 8");
    meshopt_decodeFilterOct(out.data(), count, stride);
  } else if (filter == "QUATERNION") {
    if (stride != 8) return d.Error(w + ": QUATERNION needs byteStride 8");
    meshopt_decodeFilterQuat(out.data(), count, stride);
  } else if (filter == "EXPONENTIAL") {
    meshopt_decodeFilterExp(out.data(), count, stride);
  } else if (filter != "NONE") {
    return d.Error(w + ": unknown filter '" + filter + "'");
  }
  d.decodedBytes += size;
  return Status::Ok();
}
#endif

// The bytes of a bufferView (decoded when EXT_meshopt_compression) and its byteStride (0 = tight).
Status ResolveView(Doc& d, int viewIndex, const std::string& user, Span<const uint8_t>* out,
                   uint64_t* strideOut) {
  if (d.viewResolved[viewIndex]) {
    *out = d.viewData[viewIndex];
    *strideOut = d.viewStride[viewIndex];
    return Status::Ok();
  }
  const std::string where = "bufferView " + S(viewIndex) + " (used by " + user + ")";
  const json& v = (*d.bufferViews)[viewIndex];
  if (!v.is_object()) return d.Error(where + " is not an object");
  int buffer = -1;
  uint64_t offset = 0, length = 0, stride = 0;
  EGOMAP_RETURN_IF_ERROR(GetIndex(d, v, "buffer", where, d.bufferCount, "buffers", &buffer, true));
  EGOMAP_RETURN_IF_ERROR(GetUint(d, v, "byteOffset", where, &offset, false));
  EGOMAP_RETURN_IF_ERROR(GetUint(d, v, "byteLength", where, &length, true));
  EGOMAP_RETURN_IF_ERROR(GetUint(d, v, "byteStride", where, &stride, false));
  if (stride > 252) return d.Error(where + ": byteStride " + S(stride) + " is over 252");
  const json* extensions = Find(v, "extensions");
  const json* meshopt = extensions ? Find(*extensions, "EXT_meshopt_compression") : nullptr;
  if (meshopt != nullptr) {
#ifndef EGOMAP_NO_MESHOPT
    EGOMAP_RETURN_IF_ERROR(DecodeMeshopt(d, viewIndex, *meshopt, where, length));
    d.viewData[viewIndex] =
        Span<const uint8_t>(d.viewDecoded[viewIndex].data(), static_cast<size_t>(length));
    d.viewStride[viewIndex] = stride;
    d.viewResolved[viewIndex] = 1;
    *out = d.viewData[viewIndex];
    *strideOut = stride;
    return Status::Ok();
#else
    // Without the decoder the uncompressed fallback data is usable only if the file has it.
    Span<const uint8_t> fallback;
    if (!ResolveBuffer(d, buffer, &fallback).ok())
      return d.Error(where +
                     " is compressed with EXT_meshopt_compression, which this build "
                     "(WebAssembly) cannot decode; load it through egomap.js loadAsset with "
                     "decoders.meshopt (npm meshoptimizer), or decompress the file first");
#endif
  }
  Span<const uint8_t> data;
  EGOMAP_RETURN_IF_ERROR(ResolveBuffer(d, buffer, &data));
  if (offset > data.size() || length > data.size() - offset)
    return d.Error(where + ": byteOffset " + S(offset) + " + byteLength " + S(length) +
                   " exceeds buffer " + S(buffer) + "'s " + S(data.size()) + " bytes");
  d.viewData[viewIndex] = Span<const uint8_t>(data.data() + offset, static_cast<size_t>(length));
  d.viewStride[viewIndex] = stride;
  d.viewResolved[viewIndex] = 1;
  *out = d.viewData[viewIndex];
  *strideOut = stride;
  return Status::Ok();
}

struct AccessorRequest {
  AccessorRequest(std::string useText, int componentCount, uint64_t limit, bool floats, bool ints,
                  uint64_t limitWithoutView = 0)
      : use(std::move(useText)),
        components(componentCount),
        maxCount(limit),
        allowFloat(floats),
        allowInteger(ints),
        maxCountWithoutView(limitWithoutView) {}
  std::string use;           // for messages, e.g. "POSITION of mesh 0 primitive 1"
  int components = 1;        // required number of components
  uint64_t maxCount = 0;     // limit on the element count
  bool allowFloat = true;    // FLOAT component type accepted
  bool allowInteger = true;  // integer component types accepted
  // Limit when the accessor has no bufferView (zeros, maybe sparse), whose count no byte range
  // bounds; 0 = maxCount.
  uint64_t maxCountWithoutView = 0;
  std::string limitNote;  // appended to the over-the-limit message
};

// An accessor's checked header: what its elements are and where they start.
struct AccessorLayout {
  std::string where;
  int componentType = 0;
  int components = 0;
  int matrixN = 0;  // columns of a MATn type, else 0
  int componentSize = 0;
  uint64_t columnStride = 0;
  uint64_t elementSize = 0;
  uint64_t count = 0;
  uint64_t offset = 0;
  bool normalized = false;

  uint64_t ComponentOffset(int c) const {
    if (!matrixN) return static_cast<uint64_t>(c) * componentSize;
    return (c / matrixN) * columnStride + (c % matrixN) * componentSize;
  }
};

// The accessor's fields checked against the request.
Status ReadAccessorLayout(Doc& d, const json& a, const AccessorRequest& req, AccessorLayout* l) {
  const std::string& where = l->where;
  uint64_t componentType = 0;
  std::string type;
  EGOMAP_RETURN_IF_ERROR(GetUint(d, a, "componentType", where, &componentType, true));
  EGOMAP_RETURN_IF_ERROR(GetUint(d, a, "count", where, &l->count, true));
  EGOMAP_RETURN_IF_ERROR(GetUint(d, a, "byteOffset", where, &l->offset, false));
  EGOMAP_RETURN_IF_ERROR(GetString(d, a, "type", where, &type));
  if (const json* n = Find(a, "normalized")) {
    if (!n->is_boolean()) return d.Error(where + ": 'normalized' must be a boolean");
    l->normalized = n->get<bool>();
  }
  const int ct = static_cast<int>(componentType);
  const int compSize = componentType <= 5126 ? ComponentSize(ct) : 0;
  if (compSize == 0) return d.Error(where + ": invalid componentType " + S(componentType));
  if (ct == kFloat ? !req.allowFloat : !req.allowInteger)
    return d.Error(where + ": componentType " + S(componentType) + " is not allowed here");
  int matrixN = 0;
  const int comps = TypeComponents(type, &matrixN);
  if (comps == 0) return d.Error(where + ": invalid type '" + type + "'");
  if (comps != req.components)
    return d.Error(where + ": type " + type + " has " + std::to_string(comps) +
                   " components, expected " + std::to_string(req.components));
  const uint64_t count = l->count;
  if (count == 0) return d.Error(where + ": count is 0");
  if (count > req.maxCount)
    return d.Error(where + ": count " + S(count) + " is over the limit of " + S(req.maxCount) +
                   req.limitNote);
  l->componentType = ct;
  l->components = comps;
  l->matrixN = matrixN;
  l->componentSize = compSize;
  // Matrix columns start on 4-byte boundaries (glTF 2.0 3.6.2.4).
  l->columnStride = matrixN ? (static_cast<uint64_t>(matrixN * compSize) + 3) / 4 * 4 : 0;
  l->elementSize = matrixN ? l->columnStride * matrixN : static_cast<uint64_t>(comps) * compSize;
  return Status::Ok();
}

// One element's components into out[element * components ...], each checked finite.
template <class T>
Status DecodeElement(Doc& d, const AccessorLayout& l, const uint8_t* p, size_t element,
                     std::vector<T>* out) {
  for (int c = 0; c < l.components; ++c) {
    double value = ReadComponent(p + l.ComponentOffset(c), l.componentType, l.normalized);
    if (!std::isfinite(value))
      return d.Error(l.where + ": element " + S(element) + " is not finite (" +
                     (std::isnan(value) ? "NaN" : "infinite") + ")");
    (*out)[element * l.components + c] = static_cast<T>(value);
  }
  return Status::Ok();
}

// The dense values: Draco-decoded, from the bufferView, or zeros when there is neither.
template <class T>
Status ReadDenseElements(Doc& d, int index, const json& a, const AccessorRequest& req,
                         const AccessorLayout& l, std::vector<T>* out) {
  const std::string& where = l.where;
  const uint64_t count = l.count, offset = l.offset, elementSize = l.elementSize;
  const size_t values = static_cast<size_t>(count * l.components);
  int viewIndex = -1;
  EGOMAP_RETURN_IF_ERROR(
      GetIndex(d, a, "bufferView", where, d.viewCount, "bufferViews", &viewIndex, false));
  if (viewIndex < 0 && req.maxCountWithoutView != 0 && count > req.maxCountWithoutView)
    return d.Error(where + ": count " + S(count) + " without a bufferView is over the limit of " +
                   S(req.maxCountWithoutView));
  auto draco = d.dracoAccessors.find(index);
  if (viewIndex < 0 && draco != d.dracoAccessors.end()) {
    if (draco->second.size() != count * elementSize)
      return d.Error(where + ": count " + S(count) + " does not match its Draco data (" +
                     S(draco->second.size() / elementSize) + " elements)");
    out->assign(values, T(0));
    for (uint64_t e = 0; e < count; ++e)
      EGOMAP_RETURN_IF_ERROR(DecodeElement(d, l, draco->second.data() + e * elementSize, e, out));
  } else if (viewIndex >= 0) {
    Span<const uint8_t> view;
    uint64_t stride = 0;
    EGOMAP_RETURN_IF_ERROR(ResolveView(d, viewIndex, "accessor " + S(index), &view, &stride));
    if (stride == 0) stride = elementSize;
    if (stride < elementSize)
      return d.Error(where + ": bufferView " + S(viewIndex) + " byteStride " + S(stride) +
                     " is smaller than the element size " + S(elementSize));
    // count <= maxCount (< 2^40) and stride <= 252 keep this product far from overflow.
    const uint64_t needed = offset + (count - 1) * stride + elementSize;
    if (offset > view.size() || needed > view.size())
      return d.Error(where + ": byteOffset " + S(offset) + " + " + S(count) + " elements of " +
                     S(elementSize) + " bytes (stride " + S(stride) + ") need " + S(needed) +
                     " bytes, but bufferView " + S(viewIndex) + " has only " + S(view.size()));
    out->assign(values, T(0));  // after the range check
    for (uint64_t e = 0; e < count; ++e)
      EGOMAP_RETURN_IF_ERROR(DecodeElement(d, l, view.data() + offset + e * stride, e, out));
  } else {
    out->assign(values, T(0));  // no bufferView: zeros (+ sparse)
  }
  return Status::Ok();
}

// The sparse substitution over the dense values (glTF 2.0 3.6.2.3).
template <class T>
Status ApplySparse(Doc& d, int index, const json& sparse, const AccessorLayout& l,
                   std::vector<T>* out) {
  const std::string sw = l.where + " sparse";
  const uint64_t count = l.count, elementSize = l.elementSize;
  uint64_t sparseCount = 0;
  EGOMAP_RETURN_IF_ERROR(GetUint(d, sparse, "count", sw, &sparseCount, true));
  if (sparseCount == 0 || sparseCount > count)
    return d.Error(sw + ": count " + S(sparseCount) + " must be in [1, " + S(count) + "]");
  const json* indices = Find(sparse, "indices");
  const json* values = Find(sparse, "values");
  if (!indices || !indices->is_object() || !values || !values->is_object())
    return d.Error(sw + ": needs 'indices' and 'values' objects");
  int iView = -1, vView = -1;
  uint64_t iOffset = 0, vOffset = 0, iType = 0;
  EGOMAP_RETURN_IF_ERROR(GetIndex(d, *indices, "bufferView", sw + " indices", d.viewCount,
                                  "bufferViews", &iView, true));
  EGOMAP_RETURN_IF_ERROR(GetUint(d, *indices, "byteOffset", sw, &iOffset, false));
  EGOMAP_RETURN_IF_ERROR(GetUint(d, *indices, "componentType", sw, &iType, true));
  EGOMAP_RETURN_IF_ERROR(GetIndex(d, *values, "bufferView", sw + " values", d.viewCount,
                                  "bufferViews", &vView, true));
  EGOMAP_RETURN_IF_ERROR(GetUint(d, *values, "byteOffset", sw, &vOffset, false));
  if (iType != 5121 && iType != 5123 && iType != 5125)
    return d.Error(sw + ": indices componentType " + S(iType) + " is not an unsigned integer");
  const int iSize = ComponentSize(static_cast<int>(iType));
  Span<const uint8_t> iData, vData;
  uint64_t unusedStride = 0;
  EGOMAP_RETURN_IF_ERROR(ResolveView(d, iView, "accessor " + S(index), &iData, &unusedStride));
  EGOMAP_RETURN_IF_ERROR(ResolveView(d, vView, "accessor " + S(index), &vData, &unusedStride));
  if (iOffset > iData.size() || sparseCount * iSize > iData.size() - iOffset)
    return d.Error(sw + ": indices need " + S(sparseCount * iSize) + " bytes at offset " +
                   S(iOffset) + ", bufferView " + S(iView) + " has " + S(iData.size()));
  if (vOffset > vData.size() || sparseCount * elementSize > vData.size() - vOffset)
    return d.Error(sw + ": values need " + S(sparseCount * elementSize) + " bytes at offset " +
                   S(vOffset) + ", bufferView " + S(vView) + " has " + S(vData.size()));
  for (uint64_t s = 0; s < sparseCount; ++s) {
    uint64_t target = static_cast<uint64_t>(
        ReadComponent(iData.data() + iOffset + s * iSize, static_cast<int>(iType), false));
    if (target >= count)
      return d.Error(sw + ": index " + S(target) + " is out of range (count " + S(count) + ")");
    EGOMAP_RETURN_IF_ERROR(DecodeElement(d, l, vData.data() + vOffset + s * elementSize, target, out));
  }
  return Status::Ok();
}

// Reads an accessor into count * components values (sparse applied, normalized converted).
template <class T>
Status ReadAccessor(Doc& d, int index, const AccessorRequest& req, std::vector<T>* out,
                    uint64_t* countOut) {
  AccessorLayout layout;
  layout.where = "accessor " + S(index) + " (" + req.use + ")";
  if (index < 0 || static_cast<size_t>(index) >= d.accessorCount)
    return d.Error(layout.where + " does not exist (the file has " + S(d.accessorCount) +
                   " accessors)");
  const json& a = (*d.accessors)[index];
  if (!a.is_object()) return d.Error(layout.where + " is not an object");
  EGOMAP_RETURN_IF_ERROR(ReadAccessorLayout(d, a, req, &layout));
  EGOMAP_RETURN_IF_ERROR(ReadDenseElements(d, index, a, req, layout, out));
  if (const json* sparse = Find(a, "sparse"))
    EGOMAP_RETURN_IF_ERROR(ApplySparse(d, index, *sparse, layout, out));
  *countOut = layout.count;
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------

Status ParseGlbContainer(Doc& d, Span<const uint8_t> bytes, std::string* jsonText) {
  gltf::GlbChunks chunks;
  Status st = gltf::SplitGlb(bytes, &chunks);
  if (!st.ok()) return d.Error(st.message());
  *jsonText = std::move(chunks.jsonText);
  d.bin = chunks.bin;
  d.haveBin = chunks.haveBin;
  return Status::Ok();
}

Status ParseJson(Doc& d, const std::string& text) {
  d.root = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (d.root.is_discarded()) {
    JsonErrorLocator locator;
    json::sax_parse(text, &locator, json::input_format_t::json, /*strict=*/true);
    size_t line = 1, column = 1;
    for (size_t i = 0; i + 1 < locator.position && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    return d.Error("invalid JSON at line " + S(line) + " column " + S(column) + " (byte " +
                   S(locator.position) + ", near '" + locator.token.substr(0, 40) + "')");
  }
  if (!d.root.is_object()) return d.Error("the glTF JSON is not an object");
  return Status::Ok();
}

// Extensions we can ignore safely: images, textures and materials are never decoded.
bool IsIgnorableExtension(const std::string& name) {
  static const char* const kPrefixes[] = {"KHR_materials_", "KHR_texture_",  "EXT_texture_",
                                          "KHR_lights_",    "MSFT_texture_", "KHR_xmp"};
  for (const char* prefix : kPrefixes)
    if (name.compare(0, std::strlen(prefix), prefix) == 0) return true;
  return name == "KHR_mesh_quantization" || name == "EXT_meshopt_compression" ||
         name == "KHR_draco_mesh_compression" ||
         name == "EXT_mesh_gpu_instancing" || name == "VRM" || name == "VRMC_vrm" ||
         name == "VRMC_vrm_animation" || name == "VRMC_springBone" ||
         name == "VRMC_node_constraint" || name == "VRMC_materials_mtoon";
}

Status CheckHeader(Doc& d) {
  const json* asset = Find(d.root, "asset");
  if (asset == nullptr || !asset->is_object()) {
    d.Warn("no 'asset' object; assuming glTF 2.0");
  } else {
    std::string version;
    EGOMAP_RETURN_IF_ERROR(GetString(d, *asset, "version", "asset", &version));
    if (!version.empty() && version[0] != '2')
      return d.Error("glTF version " + version + " is not supported (only 2.0)");
  }
  if (const json* required = Find(d.root, "extensionsRequired")) {
    if (!required->is_array()) return d.Error("'extensionsRequired' must be an array");
    for (const json& e : *required) {
      if (!e.is_string()) return d.Error("'extensionsRequired' must contain strings");
      const std::string name = e.get<std::string>();
      if (!IsIgnorableExtension(name))
        return d.Error("the file requires extension " + name + ", which egomap does not support");
    }
  }
  return Status::Ok();
}

// Parent of every node; fails on bad child indices, two parents and cycles.
Status BuildParents(Doc& d, std::vector<int>* parents) {
  const size_t n = d.nodeCount;
  parents->assign(n, -1);
  for (size_t i = 0; i < n; ++i) {
    const json& node = (*d.nodes)[i];
    const std::string where = "node " + S(i);
    if (!node.is_object()) return d.Error(where + " is not an object");
    const json* children = Find(node, "children");
    if (children == nullptr) continue;
    if (!children->is_array()) return d.Error(where + ": 'children' must be an array");
    for (const json& c : *children) {
      if (!c.is_number_unsigned() && !c.is_number_integer())
        return d.Error(where + ": 'children' must contain node indices");
      if (c.is_number_integer() && !c.is_number_unsigned())
        return d.Error(where + ": child index " + std::to_string(c.get<int64_t>()) +
                       " is negative");
      const uint64_t child = c.get<uint64_t>();
      if (child >= n)
        return d.Error(where + ": child " + S(child) + " is out of range (the file has " + S(n) +
                       " nodes)");
      if (child == i)
        return d.Error(where + " lists itself as a child: the node graph has a cycle");
      if ((*parents)[child] != -1)
        return d.Error("node " + S(child) + " has two parents (node " + S((*parents)[child]) +
                       " and node " + S(i) + ")");
      (*parents)[child] = static_cast<int>(i);
    }
  }
  // With one parent each, a cycle is a parent chain that comes back to itself.
  std::vector<int> walk(n, -1);
  std::vector<char> done(n, 0);
  for (size_t i = 0; i < n; ++i) {
    int j = static_cast<int>(i);
    while (j != -1 && !done[j]) {
      if (walk[j] == static_cast<int>(i))
        return d.Error("the node graph has a cycle through node " + S(j));
      walk[j] = static_cast<int>(i);
      j = (*parents)[j];
    }
    for (j = static_cast<int>(i); j != -1 && !done[j]; j = (*parents)[j]) done[j] = 1;
  }
  return Status::Ok();
}

Status ReadNodeTransform(Doc& d, size_t index, Transform* out) {
  const json& node = (*d.nodes)[index];
  const std::string where = "node " + S(index);
  float m[16];
  bool hasMatrix = false;
  EGOMAP_RETURN_IF_ERROR(GetNumbers(d, node, "matrix", where, 16, m, &hasMatrix));
  if (hasMatrix) {
    glm::mat4 matrix;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) matrix[c][r] = m[c * 4 + r];
    *out = FromMatrix(matrix);
    if (!IsFinite(out->rotation)) out->rotation = glm::quat(1, 0, 0, 0);
    return Status::Ok();
  }
  float t[3] = {0, 0, 0}, r[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
  EGOMAP_RETURN_IF_ERROR(GetNumbers(d, node, "translation", where, 3, t, nullptr));
  EGOMAP_RETURN_IF_ERROR(GetNumbers(d, node, "rotation", where, 4, r, nullptr));
  EGOMAP_RETURN_IF_ERROR(GetNumbers(d, node, "scale", where, 3, s, nullptr));
  out->translation = glm::vec3(t[0], t[1], t[2]);
  out->rotation = QuatFromXyzw(r);
  out->scale = glm::vec3(s[0], s[1], s[2]);
  if (glm::length(out->rotation) < 1e-6f) return d.Error(where + ": rotation is a zero quaternion");
  return Status::Ok();
}

// The nodes of the default scene (or every root node) as a Skeleton with sourceIndex = node.
Status BuildSceneSkeleton(Doc& d, Asset* asset) {
  std::vector<int> parents;
  EGOMAP_RETURN_IF_ERROR(BuildParents(d, &parents));
  std::vector<int> roots;
  const json* scenes = nullptr;
  size_t sceneCount = 0;
  EGOMAP_RETURN_IF_ERROR(TopArray(d, "scenes", &scenes, &sceneCount));
  if (sceneCount > 0) {
    int scene = 0;
    EGOMAP_RETURN_IF_ERROR(
        GetIndex(d, d.root, "scene", "the file", sceneCount, "scenes", &scene, false));
    const json& s = (*scenes)[scene];
    const std::string where = "scene " + S(scene);
    const json* nodes = Find(s, "nodes");
    if (nodes != nullptr && !nodes->is_array())
      return d.Error(where + ": 'nodes' must be an array");
    std::vector<char> listed(d.nodeCount, 0);
    for (size_t k = 0; nodes && k < nodes->size(); ++k) {
      const json& e = (*nodes)[k];
      if (!e.is_number_unsigned() || e.get<uint64_t>() >= d.nodeCount)
        return d.Error(where + ": node entry " + S(k) +
                       " is not a valid node index (the file has " + S(d.nodeCount) + " nodes)");
      const int node = static_cast<int>(e.get<uint64_t>());
      if (parents[node] != -1)
        return d.Error(where + " lists node " + S(node) + ", which is a child of node " +
                       S(parents[node]) + " (scene nodes must be roots)");
      if (listed[node]) {
        d.Warn(where + " lists node " + S(node) + " twice");
        continue;
      }
      listed[node] = 1;
      roots.push_back(node);
    }
  } else {
    for (size_t i = 0; i < d.nodeCount; ++i)
      if (parents[i] == -1) roots.push_back(static_cast<int>(i));
  }

  // Pre-order walk (iterative), then RawJoints built children-first in reverse order.
  std::vector<int> order;
  std::vector<int> stack(roots.rbegin(), roots.rend());
  while (!stack.empty()) {
    int node = stack.back();
    stack.pop_back();
    order.push_back(node);
    const json* children = Find((*d.nodes)[node], "children");
    if (children)
      for (size_t k = children->size(); k-- > 0;)
        stack.push_back(static_cast<int>((*children)[k].get<uint64_t>()));
  }
  std::vector<RawJoint> raw(d.nodeCount);
  for (size_t k = order.size(); k-- > 0;) {
    const int node = order[k];
    RawJoint& joint = raw[node];
    joint.sourceIndex = node;
    EGOMAP_RETURN_IF_ERROR(GetString(d, (*d.nodes)[node], "name", "node " + S(node), &joint.name));
    if (joint.name.empty()) joint.name = "node" + S(node);
    EGOMAP_RETURN_IF_ERROR(ReadNodeTransform(d, node, &joint.restLocal));
    const json* children = Find((*d.nodes)[node], "children");
    if (children)
      for (const json& c : *children) joint.children.push_back(std::move(raw[c.get<uint64_t>()]));
  }
  RawSkeleton rawSkeleton;
  for (int r : roots) rawSkeleton.roots.push_back(std::move(raw[r]));
  Expected<Skeleton> skeleton = BuildSkeleton(rawSkeleton, d.options->limits.maxNodes);
  // Tear the tree down iteratively: the nested destructors would recurse as deep as the file.
  std::vector<RawJoint> trash = std::move(rawSkeleton.roots);
  while (!trash.empty()) {
    RawJoint j = std::move(trash.back());
    trash.pop_back();
    for (RawJoint& c : j.children) trash.push_back(std::move(c));
    j.children.clear();
  }
  if (!skeleton.ok()) return d.Error(skeleton.message());
  asset->skeleton = std::move(skeleton.value());
  return Status::Ok();
}

struct SkinInfo {
  glm::mat4 correction{1.0f};  // file skin space -> scene space (see docs/io-gltf.md)
  bool corrected = false;
};

float MaxAbsDiff(const glm::mat4& a, const glm::mat4& b) {
  float m = 0.0f;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m = std::max(m, std::fabs(a[c][r] - b[c][r]));
  return m;
}

// The transform C = restGlobal(r) * IBM(r) of the skin's top-most joint r: the space the vertices
// are stored in relative to the scene. Identity for most files; a Z-up root node left out of the
// IBMs (COLLADA2GLTF) or the KHR_mesh_quantization dequantization folded into the IBMs otherwise.
// It is trusted only when most joints share it (rest pose = bind pose): a posed rest pose would
// otherwise look like a change of space. Returns false when there is nothing to correct.
bool SkinSpaceCorrection(const Skeleton& skeleton, const std::vector<glm::mat4>& restGlobal,
                         const Skin& skin, glm::mat4* correction) {
  size_t best = 0;
  int bestDepth = std::numeric_limits<int>::max();
  for (size_t k = 0; k < skin.joints.size(); ++k) {
    int depth = 0;
    for (int j = skin.joints[k]; j >= 0; j = skeleton.parents[j]) ++depth;
    if (depth < bestDepth) {
      bestDepth = depth;
      best = k;
    }
  }
  const glm::mat4 c = restGlobal[skin.joints[best]] * skin.inverseBindMatrices[best];
  if (!IsFinite(c) || MaxAbsDiff(c, glm::mat4(1.0f)) <= 1e-5f ||
      std::fabs(glm::determinant(c)) < 1e-12f)
    return false;
  const float tolerance = 1e-3f * std::max(1.0f, MaxAbsDiff(c, glm::mat4(0.0f)));
  size_t agree = 0;
  for (size_t k = 0; k < skin.joints.size(); ++k)
    agree += MaxAbsDiff(restGlobal[skin.joints[k]] * skin.inverseBindMatrices[k], c) <= tolerance;
  if (2 * agree <= skin.joints.size()) return false;
  *correction = c;
  return true;
}

// One skin's name, joints (as joint indices) and inverse bind matrices.
Status ReadSkin(Doc& d, const json& js, size_t s, const std::vector<int>& nodeToJoint, Skin* skin) {
  const std::string where = "skin " + S(s);
  if (!js.is_object()) return d.Error(where + " is not an object");
  EGOMAP_RETURN_IF_ERROR(GetString(d, js, "name", where, &skin->name));
  if (skin->name.empty()) skin->name = "skin" + S(s);
  const json* joints = Find(js, "joints");
  if (!joints || !joints->is_array() || joints->empty())
    return d.Error(where + ": 'joints' must be a non-empty array");
  if (joints->size() > static_cast<size_t>(d.options->limits.maxJoints))
    return d.Error(where + " has " + S(joints->size()) + " joints, over the limit of " +
                   S(d.options->limits.maxJoints));
  for (size_t k = 0; k < joints->size(); ++k) {
    const json& e = (*joints)[k];
    if (!e.is_number_unsigned() || e.get<uint64_t>() >= d.nodeCount)
      return d.Error(where + ": joint " + S(k) + " is not a valid node index");
    const int joint = nodeToJoint[e.get<uint64_t>()];
    if (joint < 0)
      return d.Error(where + ": joint " + S(k) + " is node " + S(e.get<uint64_t>()) +
                     ", which is not in the scene");
    skin->joints.push_back(joint);
  }
  int ibm = -1;
  EGOMAP_RETURN_IF_ERROR(
      GetIndex(d, js, "inverseBindMatrices", where, d.accessorCount, "accessors", &ibm, false));
  skin->inverseBindMatrices.assign(skin->joints.size(), glm::mat4(1.0f));
  if (ibm < 0) return Status::Ok();
  std::vector<float> values;
  uint64_t count = 0;
  AccessorRequest req{"inverseBindMatrices of " + where, 16,
                      static_cast<uint64_t>(d.options->limits.maxJoints), true, false};
  EGOMAP_RETURN_IF_ERROR(ReadAccessor(d, ibm, req, &values, &count));
  if (count < skin->joints.size())
    return d.Error("accessor " + S(ibm) + " (inverseBindMatrices of " + where + ") has " +
                   S(count) + " matrices for " + S(skin->joints.size()) + " joints");
  for (size_t k = 0; k < skin->joints.size(); ++k)
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        skin->inverseBindMatrices[k][c][r] = values[k * 16 + c * 4 + r];
  return Status::Ok();
}

// A skin stored in another space than the scene's is moved to the scene's, with a warning.
void CorrectSkinSpace(Doc& d, const Skeleton& skeleton, const std::vector<glm::mat4>& restGlobal,
                      const std::string& where, Skin* skin, SkinInfo* info) {
  glm::mat4 correction(1.0f);
  if (!SkinSpaceCorrection(skeleton, restGlobal, *skin, &correction)) return;
  info->correction = correction;
  info->corrected = true;
  Transform c = FromMatrix(correction);
  d.Warn(where +
         ": vertices are stored in a space other than the scene's (Z-up root or "
         "quantized positions); moved to scene space (scale " +
         std::to_string(c.scale.x) + ", rotation " +
         std::to_string(AngleOf(c.rotation) * 57.2957795f) + " deg, translation " +
         std::to_string(glm::length(c.translation)) + ")");
  const glm::mat4 inverse = glm::inverse(correction);
  for (glm::mat4& m : skin->inverseBindMatrices) m = m * inverse;
}

// The bind pose's local transforms: the skins' bind globals, the rest elsewhere.
Status BindLocalOf(const Skeleton& skeleton, std::vector<glm::mat4>* bindGlobal,
                   const std::vector<char>& haveBind, Asset* asset) {
  const int n = skeleton.jointCount();
  for (int j = 0; j < n; ++j) {
    if (haveBind[j]) continue;
    const int p = skeleton.parents[j];
    (*bindGlobal)[j] = (p >= 0 ? (*bindGlobal)[p] : glm::mat4(1.0f)) * ToMatrix(skeleton.restLocal[j]);
  }
  asset->bindLocal.assign(n, Transform());
  EGOMAP_RETURN_IF_ERROR(ComputeLocalFromGlobal(skeleton, *bindGlobal, asset->bindLocal));
  // Joints whose bind equals the rest keep the file's exact values.
  for (int j = 0; j < n; ++j) {
    const Transform& a = asset->bindLocal[j];
    const Transform& b = skeleton.restLocal[j];
    if (glm::length(a.translation - b.translation) < 1e-5f * (1.0f + glm::length(b.translation)) &&
        std::fabs(glm::dot(a.rotation, b.rotation)) > 1.0f - 1e-7f &&
        glm::length(a.scale - b.scale) < 1e-5f)
      asset->bindLocal[j] = b;
  }
  return Status::Ok();
}

Status ReadSkins(Doc& d, Asset* asset, std::vector<SkinInfo>* infos) {
  const json* skins = nullptr;
  size_t skinCount = 0;
  EGOMAP_RETURN_IF_ERROR(TopArray(d, "skins", &skins, &skinCount));
  const Skeleton& skeleton = asset->skeleton;
  const int n = skeleton.jointCount();
  std::vector<glm::mat4> restGlobal(n);
  EGOMAP_RETURN_IF_ERROR(ComputeGlobalMatrices(skeleton, skeleton.restLocal, restGlobal));
  std::vector<int> nodeToJoint(d.nodeCount, -1);
  for (int j = 0; j < n; ++j) nodeToJoint[skeleton.sourceIndex[j]] = j;
  infos->assign(skinCount, SkinInfo());
  std::vector<glm::mat4> bindGlobal(n);
  std::vector<char> haveBind(n, 0);
  for (size_t s = 0; s < skinCount; ++s) {
    const std::string where = "skin " + S(s);
    Skin skin;
    EGOMAP_RETURN_IF_ERROR(ReadSkin(d, (*skins)[s], s, nodeToJoint, &skin));
    CorrectSkinSpace(d, skeleton, restGlobal, where, &skin, &(*infos)[s]);
    // Bind pose: global(joint) = inverse(IBM), in scene space after the correction.
    for (size_t k = 0; k < skin.joints.size(); ++k) {
      const int j = skin.joints[k];
      if (haveBind[j]) continue;
      glm::mat4 g = glm::inverse(skin.inverseBindMatrices[k]);
      if (!IsFinite(g))
        return d.Error(where + ": inverse bind matrix " + S(k) + " is not invertible");
      bindGlobal[j] = g;
      haveBind[j] = 1;
    }
    asset->skins.push_back(std::move(skin));
  }
  if (skinCount == 0) {
    asset->bindLocal = skeleton.restLocal;
    return Status::Ok();
  }
  return BindLocalOf(skeleton, &bindGlobal, haveBind, asset);
}

Status ReadMaterialColor(Doc& d, int material, glm::vec4* color) {
  const json* materials = nullptr;
  size_t count = 0;
  EGOMAP_RETURN_IF_ERROR(TopArray(d, "materials", &materials, &count));
  if (material < 0 || static_cast<size_t>(material) >= count) return Status::Ok();
  const json* pbr = Find((*materials)[material], "pbrMetallicRoughness");
  if (!pbr) return Status::Ok();
  float c[4];
  bool present = false;
  EGOMAP_RETURN_IF_ERROR(
      GetNumbers(d, *pbr, "baseColorFactor", "material " + S(material), 4, c, &present));
  if (present) *color = glm::vec4(c[0], c[1], c[2], c[3]);
  return Status::Ok();
}

#ifndef EGOMAP_NO_DRACO
template <typename T>
void StoreDracoValues(const draco::PointAttribute& attribute, const draco::Mesh& mesh, int comps,
                      std::vector<uint8_t>* out) {
  const uint32_t points = mesh.num_points();
  out->assign(static_cast<size_t>(points) * comps * sizeof(T), 0);
  std::vector<T> value(static_cast<size_t>(comps));
  for (uint32_t p = 0; p < points; ++p) {
    attribute.ConvertValue<T>(attribute.mapped_index(draco::PointIndex(p)),
                              static_cast<int8_t>(comps), value.data());
    std::memcpy(out->data() + static_cast<size_t>(p) * comps * sizeof(T), value.data(),
                comps * sizeof(T));
  }
}
#endif

// KHR_draco_mesh_compression: decodes the primitive's Draco bufferView with Debian's libdraco
// and fills the accessors it names (ReadAccessor reads them from Doc::dracoAccessors).
Status DecodeDraco(Doc& d, const json& prim, const json& ext, const std::string& where) {
#ifdef EGOMAP_NO_DRACO
  (void)prim;
  (void)ext;
  return d.Error(where + " is compressed with KHR_draco_mesh_compression, which this build "
                     "(WebAssembly) cannot decode; load it through egomap.js "
                     "loadAsset with decoders.draco (npm draco3d), or decompress the file first");
#else
  const std::string w = where + " (KHR_draco_mesh_compression)";
  int view = -1;
  EGOMAP_RETURN_IF_ERROR(GetIndex(d, ext, "bufferView", w, d.viewCount, "bufferViews", &view, true));
  Span<const uint8_t> data;
  uint64_t stride = 0;
  EGOMAP_RETURN_IF_ERROR(ResolveView(d, view, w, &data, &stride));
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(data.data()), data.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok())
    return d.Error(w + ": the Draco data is corrupt (" + decoded.status().error_msg_string() + ")");
  std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  if (!mesh) return d.Error(w + ": the Draco data holds no mesh");
  if (mesh->num_points() > d.options->limits.maxVertices)
    return d.Error(w + ": " + S(mesh->num_points()) + " vertices, over the limit of " +
                   S(d.options->limits.maxVertices));
  const json* names = Find(ext, "attributes");
  const json* attributes = Find(prim, "attributes");
  if (!names || !names->is_object() || !attributes || !attributes->is_object())
    return d.Error(w + ": needs 'attributes' objects");
  for (auto it = names->begin(); it != names->end(); ++it) {
    const std::string aw = w + " attribute " + it.key();
    int accessor = -1, id = -1;
    EGOMAP_RETURN_IF_ERROR(
        GetIndex(d, *attributes, it.key().c_str(), aw, d.accessorCount, "accessors", &accessor, true));
    EGOMAP_RETURN_IF_ERROR(GetIndex(d, *names, it.key().c_str(), aw, 1u << 20, "ids", &id, true));
    const draco::PointAttribute* attribute = mesh->GetAttributeByUniqueId(static_cast<uint32_t>(id));
    if (attribute == nullptr) return d.Error(aw + ": no Draco attribute with id " + S(id));
    const json& a = (*d.accessors)[accessor];
    uint64_t componentType = 0;
    std::string type;
    EGOMAP_RETURN_IF_ERROR(GetUint(d, a, "componentType", aw, &componentType, true));
    EGOMAP_RETURN_IF_ERROR(GetString(d, a, "type", aw, &type));
    int matrixN = 0;
    const int comps = TypeComponents(type, &matrixN);
    if (comps == 0 || matrixN != 0 || comps > 4) return d.Error(aw + ": invalid accessor type");
    std::vector<uint8_t>& out = d.dracoAccessors[accessor];
    switch (componentType) {
      case 5120: StoreDracoValues<int8_t>(*attribute, *mesh, comps, &out); break;
      case 5121: StoreDracoValues<uint8_t>(*attribute, *mesh, comps, &out); break;
      case 5122: StoreDracoValues<int16_t>(*attribute, *mesh, comps, &out); break;
      case 5123: StoreDracoValues<uint16_t>(*attribute, *mesh, comps, &out); break;
      case 5125: StoreDracoValues<uint32_t>(*attribute, *mesh, comps, &out); break;
      case 5126: StoreDracoValues<float>(*attribute, *mesh, comps, &out); break;
      default: return d.Error(aw + ": invalid componentType " + S(componentType));
    }
  }
  int indices = -1;
  EGOMAP_RETURN_IF_ERROR(GetIndex(d, prim, "indices", w, d.accessorCount, "accessors", &indices, false));
  if (indices >= 0) {
    uint64_t componentType = 0;
    EGOMAP_RETURN_IF_ERROR(
        GetUint(d, (*d.accessors)[indices], "componentType", w + " indices", &componentType, true));
    const int size = ComponentSize(static_cast<int>(componentType));
    if (size == 0 || componentType == 5126) return d.Error(w + ": invalid index componentType");
    std::vector<uint8_t>& out = d.dracoAccessors[indices];
    out.assign(static_cast<size_t>(mesh->num_faces()) * 3 * size, 0);
    for (uint32_t f = 0; f < mesh->num_faces(); ++f) {
      const draco::Mesh::Face& face = mesh->face(draco::FaceIndex(f));
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = face[k].value();
        std::memcpy(out.data() + (static_cast<size_t>(f) * 3 + k) * size, &v, size);  // little endian
      }
    }
  }
  return Status::Ok();
#endif
}

// The accessors (and material) one primitive names; -1 where absent.
struct PrimitiveAccessors {
  int position = -1, normal = -1, joints = -1, weights = -1, indices = -1, material = -1;
};

// The primitive's mode, Draco payload and attribute indices. `skipped`: not a triangle mesh, or
// no POSITION (warned, not an error).
Status FindPrimitiveAccessors(Doc& d, const json& prim, const std::string& where,
                              PrimitiveAccessors* a, bool* skipped) {
  uint64_t mode = 4;
  EGOMAP_RETURN_IF_ERROR(GetUint(d, prim, "mode", where, &mode, false));
  if (mode != 4) {
    d.Warn(where + ": mode " + S(mode) + " is not TRIANGLES; primitive skipped");
    *skipped = true;
    return Status::Ok();
  }
  if (const json* ext = Find(prim, "extensions"))
    if (const json* draco = Find(*ext, "KHR_draco_mesh_compression"))
      EGOMAP_RETURN_IF_ERROR(DecodeDraco(d, prim, *draco, where));
  const json* attributes = Find(prim, "attributes");
  if (!attributes || !attributes->is_object())
    return d.Error(where + ": 'attributes' must be an object");
  const std::string aw = where + " attributes";
  EGOMAP_RETURN_IF_ERROR(
      GetIndex(d, *attributes, "POSITION", aw, d.accessorCount, "accessors", &a->position, false));
  if (a->position < 0) {
    d.Warn(where + " has no POSITION; primitive skipped");
    *skipped = true;
    return Status::Ok();
  }
  EGOMAP_RETURN_IF_ERROR(
      GetIndex(d, *attributes, "NORMAL", aw, d.accessorCount, "accessors", &a->normal, false));
  EGOMAP_RETURN_IF_ERROR(
      GetIndex(d, *attributes, "JOINTS_0", aw, d.accessorCount, "accessors", &a->joints, false));
  EGOMAP_RETURN_IF_ERROR(
      GetIndex(d, *attributes, "WEIGHTS_0", aw, d.accessorCount, "accessors", &a->weights, false));
  EGOMAP_RETURN_IF_ERROR(
      GetIndex(d, prim, "indices", where, d.accessorCount, "accessors", &a->indices, false));
  EGOMAP_RETURN_IF_ERROR(
      GetIndex(d, prim, "material", where, 1u << 30, "materials", &a->material, false));
  if (Find(*attributes, "JOINTS_1"))
    d.Warn(where + ": more than 4 joint influences (JOINTS_1) ignored");
  return Status::Ok();
}

// An attribute accessor must have one element per vertex.
Status SameCount(Doc& d, int accessor, uint64_t count, uint64_t vertexCount, const char* what,
                 const std::string& where) {
  if (count == vertexCount) return Status::Ok();
  return d.Error("accessor " + S(accessor) + " (" + what + " of " + where + ") has " + S(count) +
                 " elements, POSITION has " + S(vertexCount));
}

// POSITION (within what is left of the vertex budget) and NORMAL.
Status ReadPositionsAndNormals(Doc& d, const PrimitiveAccessors& a, const std::string& where,
                               uint64_t* vertexBudget, MeshPrimitive* out) {
  std::vector<float> values;
  uint64_t count = 0;
  AccessorRequest req{"POSITION of " + where, 3, *vertexBudget, true, true};
  if (*vertexBudget < d.options->limits.maxVertices)
    req.limitNote =
        " (vertices left of LoadLimits::maxVertices = " + S(d.options->limits.maxVertices) +
        ", shared by all primitives)";
  EGOMAP_RETURN_IF_ERROR(ReadAccessor(d, a.position, req, &values, &count));
  const uint64_t vertexCount = count;
  *vertexBudget -= vertexCount;
  out->positions.resize(vertexCount);
  for (size_t v = 0; v < vertexCount; ++v)
    out->positions[v] = glm::vec3(values[3 * v], values[3 * v + 1], values[3 * v + 2]);
  if (a.normal < 0) return Status::Ok();
  AccessorRequest nreq{"NORMAL of " + where, 3, vertexCount, true, true};
  EGOMAP_RETURN_IF_ERROR(ReadAccessor(d, a.normal, nreq, &values, &count));
  EGOMAP_RETURN_IF_ERROR(SameCount(d, a.normal, count, vertexCount, "NORMAL", where));
  out->normals.resize(vertexCount);
  for (size_t v = 0; v < vertexCount; ++v)
    out->normals[v] = glm::vec3(values[3 * v], values[3 * v + 1], values[3 * v + 2]);
  return Status::Ok();
}

// JOINTS_0 / WEIGHTS_0 of a skinned primitive: weights normalised (zero weights bound to joint 0
// with a warning), joints checked against the skin, and the skin's bind correction applied to
// the positions and normals.
Status ReadSkinWeights(Doc& d, const PrimitiveAccessors& a, const std::string& where,
                       int skinIndex, const Asset& asset, const std::vector<SkinInfo>& infos,
                       MeshPrimitive* out) {
  const uint64_t vertexCount = out->positions.size();
  const size_t skinJoints = asset.skins[skinIndex].joints.size();
  std::vector<uint32_t> jointValues;
  std::vector<float> values;
  uint64_t count = 0;
  AccessorRequest jreq{"JOINTS_0 of " + where, 4, vertexCount, false, true};
  EGOMAP_RETURN_IF_ERROR(ReadAccessor(d, a.joints, jreq, &jointValues, &count));
  EGOMAP_RETURN_IF_ERROR(SameCount(d, a.joints, count, vertexCount, "JOINTS_0", where));
  AccessorRequest wreq{"WEIGHTS_0 of " + where, 4, vertexCount, true, true};
  EGOMAP_RETURN_IF_ERROR(ReadAccessor(d, a.weights, wreq, &values, &count));
  EGOMAP_RETURN_IF_ERROR(SameCount(d, a.weights, count, vertexCount, "WEIGHTS_0", where));
  out->jointIndices.resize(vertexCount);
  out->weights.resize(vertexCount);
  size_t unweighted = 0;
  for (size_t v = 0; v < vertexCount; ++v) {
    glm::vec4 w(values[4 * v], values[4 * v + 1], values[4 * v + 2], values[4 * v + 3]);
    glm::u16vec4 ji(0);
    for (int k = 0; k < 4; ++k) {
      if (w[k] < 0.0f)
        return d.Error("accessor " + S(a.weights) + " (WEIGHTS_0 of " + where + "): vertex " +
                       S(v) + " has a negative weight");
      const uint32_t joint = jointValues[4 * v + k];
      if (w[k] == 0.0f) continue;  // unused slots may hold anything; keep them at joint 0
      if (joint >= skinJoints)
        return d.Error("accessor " + S(a.joints) + " (JOINTS_0 of " + where + "): vertex " +
                       S(v) + " uses joint " + S(joint) + " but skin " + S(skinIndex) + " has " +
                       S(skinJoints) + " joints");
      ji[k] = static_cast<uint16_t>(joint);
    }
    float sum = w.x + w.y + w.z + w.w;
    if (sum > 0.0f) {
      w /= sum;
    } else {
      w = glm::vec4(1, 0, 0, 0);
      ji = glm::u16vec4(0);
      ++unweighted;
    }
    out->jointIndices[v] = ji;
    out->weights[v] = w;
  }
  if (unweighted)
    d.Warn(where + ": " + S(unweighted) + " vertices had zero weights; bound to joint 0");
  out->skin = skinIndex;
  if (infos[skinIndex].corrected) {
    const glm::mat4& c = infos[skinIndex].correction;
    const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(c)));
    for (glm::vec3& p : out->positions) p = glm::vec3(c * glm::vec4(p, 1.0f));
    for (glm::vec3& nrm : out->normals) {
      glm::vec3 t = normalMatrix * nrm;
      float len = glm::length(t);
      nrm = len > 0.0f ? t / len : nrm;
    }
  }
  return Status::Ok();
}

// The triangle list: the indices accessor checked against the vertices, or 0 .. n-1.
Status ReadTriangleIndices(Doc& d, int indices, const std::string& where, MeshPrimitive* out) {
  const uint64_t vertexCount = out->positions.size();
  if (indices < 0) {
    if (vertexCount % 3 != 0)
      return d.Error(where + ": no indices and " + S(vertexCount) +
                     " vertices is not a multiple of 3");
    out->indices.resize(vertexCount);
    for (size_t i = 0; i < vertexCount; ++i) out->indices[i] = static_cast<uint32_t>(i);
    return Status::Ok();
  }
  // Index counts are bounded by their bufferView's bytes (<= maxBytes), not by maxVertices: a
  // mesh may reuse its vertices many times.
  AccessorRequest ireq{"indices of " + where,
                       1,
                       0xFFFFFFFFull,
                       false,
                       true,
                       3 * d.options->limits.maxVertices + 3};
  uint64_t count = 0;
  EGOMAP_RETURN_IF_ERROR(ReadAccessor(d, indices, ireq, &out->indices, &count));
  if (count % 3 != 0)
    return d.Error("accessor " + S(indices) + " (indices of " + where + "): " + S(count) +
                   " indices is not a multiple of 3");
  for (size_t i = 0; i < out->indices.size(); ++i)
    if (out->indices[i] >= vertexCount)
      return d.Error("accessor " + S(indices) + " (indices of " + where + "): index " + S(i) +
                     " = " + S(out->indices[i]) + " is out of range (" + S(vertexCount) +
                     " vertices)");
  return Status::Ok();
}

Status ReadPrimitive(Doc& d, const json& prim, const std::string& where, int skinIndex,
                     const Asset& asset, const std::vector<SkinInfo>& infos, uint64_t* vertexBudget,
                     MeshPrimitive* out, bool* skipped) {
  *skipped = false;
  PrimitiveAccessors a;
  EGOMAP_RETURN_IF_ERROR(FindPrimitiveAccessors(d, prim, where, &a, skipped));
  if (*skipped) return Status::Ok();
  EGOMAP_RETURN_IF_ERROR(ReadPositionsAndNormals(d, a, where, vertexBudget, out));
  out->skin = -1;
  if (skinIndex >= 0 && (a.joints < 0 || a.weights < 0)) {
    d.Warn(where +
           ": the node has a skin but the primitive has no JOINTS_0/WEIGHTS_0; treated "
           "as not skinned");
  } else if (skinIndex >= 0) {
    EGOMAP_RETURN_IF_ERROR(ReadSkinWeights(d, a, where, skinIndex, asset, infos, out));
  }
  EGOMAP_RETURN_IF_ERROR(ReadTriangleIndices(d, a.indices, where, out));
  return ReadMaterialColor(d, a.material, &out->baseColor);
}

Status ReadMeshes(Doc& d, Asset* asset, const std::vector<SkinInfo>& infos) {
  const json* meshes = nullptr;
  size_t meshCount = 0;
  EGOMAP_RETURN_IF_ERROR(TopArray(d, "meshes", &meshes, &meshCount));
  uint64_t budget = d.options->limits.maxVertices;
  const Skeleton& skeleton = asset->skeleton;
  // Primitives in glTF mesh order (then joint order for instanced meshes), as the writer emits.
  struct Use {
    int mesh, joint, skin;
  };
  std::vector<Use> uses;
  for (int j = 0; j < skeleton.jointCount(); ++j) {
    const int node = skeleton.sourceIndex[j];
    const json& jn = (*d.nodes)[node];
    int mesh = -1, skin = -1;
    const std::string nw = "node " + S(node);
    EGOMAP_RETURN_IF_ERROR(GetIndex(d, jn, "mesh", nw, meshCount, "meshes", &mesh, false));
    EGOMAP_RETURN_IF_ERROR(GetIndex(d, jn, "skin", nw, asset->skins.size(), "skins", &skin, false));
    if (mesh >= 0) uses.push_back({mesh, j, skin});
  }
  std::stable_sort(uses.begin(), uses.end(),
                   [](const Use& a, const Use& b) { return a.mesh < b.mesh; });
  for (const Use& use : uses) {
    const int mesh = use.mesh, skin = use.skin, j = use.joint;
    const json& jm = (*meshes)[mesh];
    const json* primitives = Find(jm, "primitives");
    if (!primitives || !primitives->is_array())
      return d.Error("mesh " + S(mesh) + ": 'primitives' must be an array");
    std::string meshName;
    EGOMAP_RETURN_IF_ERROR(GetString(d, jm, "name", "mesh " + S(mesh), &meshName));
    if (meshName.empty()) meshName = "mesh" + S(mesh);
    for (size_t p = 0; p < primitives->size(); ++p) {
      const std::string where = "mesh " + S(mesh) + " primitive " + S(p);
      MeshPrimitive prim;
      bool skipped = false;
      EGOMAP_RETURN_IF_ERROR(
          ReadPrimitive(d, (*primitives)[p], where, skin, *asset, infos, &budget, &prim, &skipped));
      if (skipped) continue;
      prim.name = primitives->size() > 1 ? meshName + "." + S(p) : meshName;
      prim.node = j;
      asset->meshes.push_back(std::move(prim));
    }
  }
  return Status::Ok();
}

// Median key spacing, snapped to a common rate when within 2%; else 30 fps.
float DetectFrameRate(std::vector<float>& deltas) {
  if (deltas.empty()) return 30.0f;
  std::nth_element(deltas.begin(), deltas.begin() + deltas.size() / 2, deltas.end());
  const float median = deltas[deltas.size() / 2];
  if (!(median > 0.0f)) return 30.0f;
  const float fps = 1.0f / median;
  static const float kRates[] = {12, 15, 24, 25, 30, 48, 50, 60, 72, 90, 100, 120, 144, 240};
  for (float rate : kRates)
    if (std::fabs(fps - rate) <= 0.02f * rate) return rate;
  return 30.0f;
}

// What one animation's channels share while they are read.
struct AnimationContext {
  const std::vector<int>& nodeToJoint;
  std::string where;                // "animation N 'name'"
  std::vector<char> targeted;       // joint x path already animated
  std::vector<float> deltas;        // key time steps, for DetectFrameRate
  bool warnedWeights = false;
};

// The channel's target node and path into `track`. `use` is false for a channel that is skipped
// with a warning (morph weights, unknown paths, nodes outside the scene, repeated targets) or
// without one (a target defined by an extension). `tw` gets the channel's name for messages.
Status ReadChannelTarget(Doc& d, const json& jc, const std::string& cw, size_t samplerCount,
                         AnimationContext* a, Track* track, int* sampler, std::string* tw,
                         bool* use) {
  *use = false;
  int node = -1;
  EGOMAP_RETURN_IF_ERROR(GetIndex(d, jc, "sampler", cw, samplerCount, "samplers", sampler, true));
  const json* target = Find(jc, "target");
  if (!target || !target->is_object()) return d.Error(cw + ": 'target' must be an object");
  EGOMAP_RETURN_IF_ERROR(GetIndex(d, *target, "node", cw, d.nodeCount, "nodes", &node, false));
  std::string path;
  EGOMAP_RETURN_IF_ERROR(GetString(d, *target, "path", cw, &path));
  if (path == "translation") {
    track->path = TrackPath::kTranslation;
  } else if (path == "rotation") {
    track->path = TrackPath::kRotation;
  } else if (path == "scale") {
    track->path = TrackPath::kScale;
  } else {
    if (path == "weights" && !a->warnedWeights) {
      d.Warn(a->where + ": morph target weights channels ignored");
      a->warnedWeights = true;
    } else if (path != "weights") {
      d.Warn(cw + ": path '" + path + "' ignored");
    }
    return Status::Ok();
  }
  if (node < 0) return Status::Ok();  // targets defined by an extension
  track->joint = a->nodeToJoint[node];
  if (track->joint < 0) {
    d.Warn(cw + ": node " + S(node) + " is not in the scene; channel ignored");
    return Status::Ok();
  }
  *tw = cw + " (node " + S(node) + " " + path + ")";
  char& seen = a->targeted[static_cast<size_t>(track->joint) * 3 + static_cast<int>(track->path)];
  if (seen) {
    d.Warn(*tw + " repeats a target of the same animation; ignored");
    return Status::Ok();
  }
  seen = 1;
  *use = true;
  return Status::Ok();
}

// The sampler's interpolation and key times (non-negative, non-decreasing; a repeated time is
// accepted with a warning), then its output values, one per key (three for CUBICSPLINE), with
// the rotation keys normalised.
Status ReadChannelSampler(Doc& d, const json& js, const std::string& sw, const std::string& tw,
                          uint64_t maxKeys, AnimationContext* a, Track* track) {
  int input = -1, output = -1;
  EGOMAP_RETURN_IF_ERROR(GetIndex(d, js, "input", sw, d.accessorCount, "accessors", &input, true));
  EGOMAP_RETURN_IF_ERROR(
      GetIndex(d, js, "output", sw, d.accessorCount, "accessors", &output, true));
  std::string interpolation = "LINEAR";
  EGOMAP_RETURN_IF_ERROR(GetString(d, js, "interpolation", sw, &interpolation));
  if (interpolation == "LINEAR") {
    track->interpolation = Interpolation::kLinear;
  } else if (interpolation == "STEP") {
    track->interpolation = Interpolation::kStep;
  } else if (interpolation == "CUBICSPLINE") {
    track->interpolation = Interpolation::kCubicSpline;
  } else {
    return d.Error(sw + ": unknown interpolation '" + interpolation + "'");
  }
  uint64_t keys = 0, outCount = 0;
  AccessorRequest ireq{tw + " input", 1, maxKeys, true, false};
  EGOMAP_RETURN_IF_ERROR(ReadAccessor(d, input, ireq, &track->times, &keys));
  const std::vector<float>& times = track->times;
  bool warnedRepeat = false;
  for (size_t k = 0; k < times.size(); ++k) {
    if (times[k] < 0.0f) return d.Error(tw + ": key " + S(k) + " has a negative time");
    if (k > 0 && times[k] == times[k - 1] && !warnedRepeat) {
      // Accepted (a jump); WriteGlb refuses it, as the spec wants strictly increasing times.
      d.Warn(tw + ": key time " + std::to_string(times[k]) + " repeats at key " + S(k));
      warnedRepeat = true;
    }
    if (k > 0 && times[k] < times[k - 1])
      return d.Error(tw + ": key times are not increasing at key " + S(k) + " (" +
                     std::to_string(times[k]) + " after " + std::to_string(times[k - 1]) + ")");
    if (k > 0 && times[k] > times[k - 1] && a->deltas.size() < 100000)
      a->deltas.push_back(times[k] - times[k - 1]);
  }
  const int comps = track->path == TrackPath::kRotation ? 4 : 3;
  const uint64_t perKey = track->interpolation == Interpolation::kCubicSpline ? 3 : 1;
  std::vector<float> values;
  AccessorRequest oreq{tw + " output", comps, maxKeys * 3, true, true};
  EGOMAP_RETURN_IF_ERROR(ReadAccessor(d, output, oreq, &values, &outCount));
  if (outCount != keys * perKey)
    return d.Error(tw + ": output accessor " + S(output) + " has " + S(outCount) +
                   " values for " + S(keys) + " keys (" + interpolation + " needs " +
                   S(keys * perKey) + ")");
  track->values.resize(outCount);
  for (size_t v = 0; v < outCount; ++v) {
    glm::vec4 value(values[comps * v], values[comps * v + 1], values[comps * v + 2],
                    comps == 4 ? values[comps * v + 3] : 0.0f);
    const bool isKeyValue = perKey == 1 || v % 3 == 1;
    if (track->path == TrackPath::kRotation && isKeyValue) {
      float len = glm::length(value);
      if (len < 1e-6f) return d.Error(tw + ": key " + S(v / perKey) + " is a zero quaternion");
      value /= len;
    }
    track->values[v] = value;
  }
  return Status::Ok();
}

// Animation `index` as a clip on the skeleton's joints, its frame rate from the key steps.
Status ReadAnimation(Doc& d, const json& ja, size_t index, const std::vector<int>& nodeToJoint,
                     int jointCount, AnimationClip* clip) {
  const uint64_t maxKeys = static_cast<uint64_t>(std::max(d.options->limits.maxFrames, 1));
  EGOMAP_RETURN_IF_ERROR(GetString(d, ja, "name", "animation " + S(index), &clip->name));
  if (clip->name.empty()) clip->name = "animation" + S(index);
  AnimationContext a{nodeToJoint, "animation " + S(index) + " '" + clip->name + "'",
                     std::vector<char>(static_cast<size_t>(jointCount) * 3, 0), {}, false};
  const json* channels = Find(ja, "channels");
  const json* samplers = Find(ja, "samplers");
  if (!channels || !channels->is_array() || !samplers || !samplers->is_array())
    return d.Error(a.where + ": 'channels' and 'samplers' must be arrays");
  for (size_t c = 0; c < channels->size(); ++c) {
    const std::string cw = a.where + " channel " + S(c);
    Track track;
    int sampler = -1;
    std::string tw;
    bool use = false;
    EGOMAP_RETURN_IF_ERROR(ReadChannelTarget(d, (*channels)[c], cw, samplers->size(), &a, &track,
                                             &sampler, &tw, &use));
    if (!use) continue;
    const std::string sw = a.where + " sampler " + S(sampler);
    EGOMAP_RETURN_IF_ERROR(
        ReadChannelSampler(d, (*samplers)[sampler], sw, tw, maxKeys, &a, &track));
    clip->duration = std::max(clip->duration, track.times.back());
    clip->tracks.push_back(std::move(track));
  }
  clip->frameRate = DetectFrameRate(a.deltas);
  if (clip->frameCount() > d.options->limits.maxFrames)
    return d.Error(a.where + ": " + std::to_string(clip->frameCount()) + " frames at " +
                   std::to_string(clip->frameRate) + " fps, over the limit of " +
                   std::to_string(d.options->limits.maxFrames));
  return Status::Ok();
}

Status ReadAnimations(Doc& d, Asset* asset) {
  const json* animations = nullptr;
  size_t count = 0;
  EGOMAP_RETURN_IF_ERROR(TopArray(d, "animations", &animations, &count));
  const Skeleton& skeleton = asset->skeleton;
  std::vector<int> nodeToJoint(d.nodeCount, -1);
  for (int j = 0; j < skeleton.jointCount(); ++j) nodeToJoint[skeleton.sourceIndex[j]] = j;
  for (size_t a = 0; a < count; ++a) {
    AnimationClip clip;
    EGOMAP_RETURN_IF_ERROR(
        ReadAnimation(d, (*animations)[a], a, nodeToJoint, skeleton.jointCount(), &clip));
    asset->clips.push_back(std::move(clip));
  }
  return Status::Ok();
}

// VRM 0.x (VRM), VRM 1.0 (VRMC_vrm) and VRMA (VRMC_vrm_animation) humanoid bone lists.
Status ReadHumanoid(Doc& d, Asset* asset) {
  const json* extensions = Find(d.root, "extensions");
  if (!extensions) return Status::Ok();
  const char* name = nullptr;
  const json* ext = nullptr;
  if ((ext = Find(*extensions, "VRMC_vrm_animation"))) {
    name = "VRMC_vrm_animation";
    asset->format = Format::kVrma;
  } else if ((ext = Find(*extensions, "VRMC_vrm"))) {
    name = "VRMC_vrm";
    asset->format = Format::kVrm;
  } else if ((ext = Find(*extensions, "VRM"))) {
    name = "VRM";
    asset->format = Format::kVrm;
    d.Warn("VRM 0.x model: it faces -Z (retargeting uses canonical frames, so this is fine)");
  } else {
    return Status::Ok();
  }
  const json* humanoid = Find(*ext, "humanoid");
  const json* bones = humanoid ? Find(*humanoid, "humanBones") : nullptr;
  if (!bones) {
    d.Warn(std::string(name) + " has no humanoid.humanBones");
    return Status::Ok();
  }
  std::vector<int> nodeToJoint(d.nodeCount, -1);
  for (int j = 0; j < asset->skeleton.jointCount(); ++j)
    nodeToJoint[asset->skeleton.sourceIndex[j]] = j;
  std::vector<std::pair<std::string, const json*>> entries;
  const std::string where = std::string(name) + " humanoid";
  if (bones->is_object()) {  // VRM 1.0 / VRMA: {"hips": {"node": 3}, ...}
    for (auto it = bones->begin(); it != bones->end(); ++it) entries.push_back({it.key(), &*it});
  } else if (bones->is_array()) {  // VRM 0.x: [{"bone": "hips", "node": 3}, ...]
    for (const json& e : *bones) {
      std::string bone;
      EGOMAP_RETURN_IF_ERROR(GetString(d, e, "bone", where, &bone));
      entries.push_back({bone, &e});
    }
  } else {
    return d.Error(where + ": 'humanBones' must be an object or an array");
  }
  int mapped = 0;
  for (const auto& entry : entries) {
    const json* nodeValue = Find(*entry.second, "node");
    if (!nodeValue) continue;
    if (nodeValue->is_number_integer() && !nodeValue->is_number_unsigned()) continue;  // -1
    int node = -1;
    EGOMAP_RETURN_IF_ERROR(GetIndex(d, *entry.second, "node", where + " bone '" + entry.first + "'",
                                    d.nodeCount, "nodes", &node, true));
    HumanBone bone;
    if (!ParseHumanBoneName(entry.first, &bone)) continue;  // fingers, eyes, jaw: not canonical
    const int joint = nodeToJoint[node];
    if (joint < 0) {
      d.Warn(where + ": bone '" + entry.first + "' is node " + S(node) + ", not in the scene");
      continue;
    }
    asset->humanoidHint[bone] = joint;
    ++mapped;
  }
  asset->hasHumanoidHint = true;
  d.Warn(where + ": " + S(entries.size()) + " humanBones, " + std::to_string(mapped) +
         " mapped to canonical bones (the others, e.g. fingers, are not used)");
  return Status::Ok();
}

}  // namespace

Expected<Asset> LoadGltf(Span<const uint8_t> bytes, const LoadOptions& options) {
  Doc d;
  d.options = &options;
  d.file = options.name.empty() ? std::string("glTF") : options.name;
  Asset asset;
  asset.format = Format::kGltf;
  asset.units = "m";
  asset.unitScale = 1.0f;
  d.warnings = &asset.warnings;
  if (bytes.size() > options.limits.maxBytes)
    return d.Error("the file has " + S(bytes.size()) + " bytes, over the limit of " +
                   S(options.limits.maxBytes));
  if (bytes.empty()) return d.Error("empty input");
  std::string text;
  if (bytes.size() >= 4 && ReadU32(bytes.data()) == kGlbMagic) {
    d.isGlb = true;
    EGOMAP_RETURN_IF_ERROR(ParseGlbContainer(d, bytes, &text));
  } else {
    size_t i = 0;
    if (bytes.size() >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF) i = 3;
    while (i < bytes.size() && std::strchr(" \t\r\n", bytes[i]) != nullptr && bytes[i] != 0) ++i;
    if (i == bytes.size() || bytes[i] != '{') {
      std::string magic;
      for (size_t k = 0; k < 4 && k < bytes.size(); ++k)
        magic += (bytes[k] >= 32 && bytes[k] < 127) ? static_cast<char>(bytes[k]) : '?';
      return d.Error("neither a GLB (wrong magic '" + magic + "', expected 'glTF') nor glTF JSON");
    }
    text.assign(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  }
  if (text.size() >= 3 && static_cast<uint8_t>(text[0]) == 0xEF &&
      static_cast<uint8_t>(text[1]) == 0xBB && static_cast<uint8_t>(text[2]) == 0xBF)
    text.erase(0, 3);  // UTF-8 byte order mark
  EGOMAP_RETURN_IF_ERROR(ParseJson(d, text));
  text.clear();
  EGOMAP_RETURN_IF_ERROR(CheckHeader(d));
  EGOMAP_RETURN_IF_ERROR(TopArray(d, "nodes", &d.nodes, &d.nodeCount));
  EGOMAP_RETURN_IF_ERROR(TopArray(d, "accessors", &d.accessors, &d.accessorCount));
  EGOMAP_RETURN_IF_ERROR(TopArray(d, "bufferViews", &d.bufferViews, &d.viewCount));
  EGOMAP_RETURN_IF_ERROR(TopArray(d, "buffers", &d.buffers, &d.bufferCount));
  if (d.nodeCount > static_cast<size_t>(options.limits.maxNodes))
    return d.Error("the file has " + S(d.nodeCount) + " nodes, over the limit of " +
                   S(options.limits.maxNodes));
  if (d.nodeCount == 0) return d.Error("the file has no nodes");
  d.bufferResolved.assign(d.bufferCount, 0);
  d.bufferOwned.resize(d.bufferCount);
  d.bufferData.resize(d.bufferCount);
  d.viewResolved.assign(d.viewCount, 0);
  d.viewDecoded.resize(d.viewCount);
  d.viewData.resize(d.viewCount);
  d.viewStride.assign(d.viewCount, 0);

  EGOMAP_RETURN_IF_ERROR(BuildSceneSkeleton(d, &asset));
  std::vector<SkinInfo> infos;
  EGOMAP_RETURN_IF_ERROR(ReadSkins(d, &asset, &infos));
  EGOMAP_RETURN_IF_ERROR(ReadMeshes(d, &asset, infos));
  EGOMAP_RETURN_IF_ERROR(ReadAnimations(d, &asset));
  EGOMAP_RETURN_IF_ERROR(ReadHumanoid(d, &asset));
  auto document = std::make_shared<SourceDocument>();
  document->bytes.assign(bytes.begin(), bytes.end());
  document->resources = options.resources;
  asset.document = std::move(document);
  return asset;
}

}  // namespace egomap
