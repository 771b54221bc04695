#include "cli_util.h"

#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <string>
#include <fstream>
#include <sstream>

#include "egomap/body_surface.h"
#include "egomap/humanoid.h"
#include "egomap/io.h"
#include "egomap/measurements.h"

namespace egomap::cli {

Expected<Args> ParseArgs(int argc, char** argv, const std::vector<std::string>& allowedKeys,
                         const std::vector<std::string>& allowedFlags) {
  Args args;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) == 0) {
      std::string key = a.substr(2);
      bool isFlag = false, isKey = false;
      for (const auto& f : allowedFlags) isFlag |= f == key;
      for (const auto& k : allowedKeys) isKey |= k == key;
      if (isFlag) {
        args.values[key] = "1";
      } else if (isKey) {
        if (i + 1 >= argc) return Status::Error("option --" + key + " needs a value");
        args.values[key] = argv[++i];
      } else {
        return Status::Error("unknown option " + a);
      }
    } else {
      args.positional.push_back(a);
    }
  }
  return args;
}

std::string NamedError(const std::string& path, std::string message) {
  // The io layer names what it read (the path, or the file's name given as LoadOptions::name),
  // so that prefix is dropped before the path is put in front once.
  const size_t slash = path.find_last_of('/');
  const std::string name = path.substr(slash == std::string::npos ? 0 : slash + 1);
  for (const std::string& prefix : {path + ": ", name + ": "})
    if (message.rfind(prefix, 0) == 0) {
      message = message.substr(prefix.size());
      break;
    }
  return path + ": " + message;
}

namespace {

std::string PercentDecoded(const std::string& uri) {
  std::string file;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
      file.push_back(static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16)));
      i += 2;
    } else {
      file.push_back(uri[i]);
    }
  }
  return file;
}

// A .gltf names its buffers and images by relative URI; the library never opens files, so the
// siblings are read here (docs/io-gltf.md). A buffer that cannot be read is the error; a missing
// image is reported by the export, the only step that needs it.
Status AddSiblingFiles(const std::vector<uint8_t>& bytes, const std::string& path,
                       LoadOptions* options) {
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
  for (const ExternalUri& external : ExternalUris(bytes)) {
    const std::string& uri = external.uri;
    if (uri.find("://") != std::string::npos || uri[0] == '/') continue;
    auto sibling = ReadFileBytes(dir + uri);
    if (!sibling.ok() && PercentDecoded(uri) != uri) sibling = ReadFileBytes(dir + PercentDecoded(uri));
    if (sibling.ok()) {
      options->resources.emplace_back(uri, std::move(*sibling));
    } else if (external.isBuffer) {
      return Status::Error("buffer '" + uri + "': " + sibling.message());
    }
  }
  return Status::Ok();
}

}  // namespace

Expected<Asset> LoadAssetFile(const std::string& path) {
  auto bytes = ReadFileBytes(path);
  if (!bytes.ok()) return Status::Error(NamedError(path, bytes.message()));
  LoadOptions options;
  const size_t slash = path.find_last_of('/');
  options.name = path.substr(slash == std::string::npos ? 0 : slash + 1);
  Status siblings = AddSiblingFiles(*bytes, path, &options);
  if (!siblings.ok()) return Status::Error(NamedError(path, siblings.message()));
  auto asset = LoadAsset(*bytes, options);
  if (!asset.ok()) return Status::Error(NamedError(path, asset.message()));
  return asset;
}

Expected<std::string> ReadTextFile(const std::string& path) {
  auto bytes = ReadFileBytes(path, 64ull << 20);
  if (!bytes.ok()) return Status::Error(NamedError(path, bytes.message()));
  return std::string(bytes->begin(), bytes->end());
}

Status WriteFileAtomic(const std::string& path, const void* data, size_t size) {
  // A name of our own beside the target, so the rename stays on one file system.
  const std::string tmp = path + ".egomap-tmp-" + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) return Status::Error(path + ": cannot open for writing");
    f.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!f) {
      std::remove(tmp.c_str());
      return Status::Error(path + ": write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return Status::Error(path + ": cannot rename the temporary file into place");
  }
  return Status::Ok();
}

Expected<Character> LoadCharacterFile(const std::string& path, const Asset& asset,
                                      const std::string& measurementsPath,
                                      const std::string& calibrationPath,
                                      const std::string& mappingPath, bool fitTrunkFaces) {
  CharacterOptions options;
  options.fitTrunkFaces = fitTrunkFaces;
  std::string base = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
  options.name = base.substr(0, base.find_last_of('.'));
  BodyMeasurements measurements;
  BodySurfaceCalibration calibration;
  SurfacePoints surfacePoints;
  UserMapping mapping;
  if (!measurementsPath.empty()) {
    auto text = ReadTextFile(measurementsPath);
    if (!text.ok()) return text.status();
    auto m = ParseMeasurementsJson(*text);
    if (!m.ok()) return Status::Error(measurementsPath + ": " + m.message());
    measurements = *m;
    options.measurements = &measurements;
  }
  if (!calibrationPath.empty()) {
    auto text = ReadTextFile(calibrationPath);
    if (!text.ok()) return text.status();
    // egomap's calibration JSON, or a performer's touched surface points (the rltonoli format).
    const size_t first = text->find_first_not_of(" \t\r\n");
    if (first != std::string::npos && (*text)[first] == '{') {
      auto c = ParseCalibrationJson(*text);
      if (!c.ok()) return Status::Error(calibrationPath + ": " + c.message());
      calibration = *c;
      options.calibration = &calibration;
    } else {
      auto points = ParseSurfacePoints(*text);
      if (!points.ok()) return Status::Error(calibrationPath + ": " + points.message());
      surfacePoints = *points;
      options.surfacePoints = &surfacePoints;
    }
  }
  if (!mappingPath.empty()) {
    auto text = ReadTextFile(mappingPath);
    if (!text.ok()) return text.status();
    auto m = ParseUserMapping(*text);
    if (!m.ok()) return Status::Error(mappingPath + ": " + m.message());
    mapping = *m;
    options.mapping = &mapping;
  }
  auto c = BuildCharacter(asset, options);
  if (!c.ok()) return Status::Error(path + ": " + c.message());
  return c;
}

ExportOptions ExportOptionsFor(const std::string& outPath) {
  ExportOptions options;
  const size_t slash = outPath.find_last_of('/');
  std::string base = outPath.substr(slash == std::string::npos ? 0 : slash + 1);
  base = base.substr(0, base.find_last_of('.'));
  if (!base.empty()) options.bufferUri = base + ".bin";
  return options;
}

Status WriteExported(const std::string& path, const ExportedFiles& files) {
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
  // The files beside a .gltf first, so the main file never names a missing one.
  for (const auto& f : files.beside)
    EGOMAP_RETURN_IF_ERROR(WriteFileAtomic(dir + f.first, f.second.data(), f.second.size()));
  return WriteFileAtomic(path, files.bytes.data(), files.bytes.size());
}

int Fail(const std::string& message) {
  std::fprintf(stderr, "egomap: %s\n", message.c_str());
  return 1;
}

nlohmann::json SkinPairsJson(const SkinContactSummary& summary) {
  nlohmann::json pairs = nlohmann::json::object();
  const PartPairList& list = ContactPartPairs();
  for (int k = 0; k < list.count; ++k) {
    const SkinPairSummary& p = summary.pairs[k];
    if (p.measured == 0) continue;
    nlohmann::json q;
    q["measured"] = p.measured;
    q["kept"] = p.kept;
    q["floating"] = p.floating;
    q["sinking"] = p.sinking;
    q["maxGapShare"] = p.maxGapShare;
    q["maxExtraDepth"] = p.maxExtraDepth;
    pairs[std::string(BodyPartName(static_cast<BodyPart>(list.pairs[k].effector))) + "-" +
          BodyPartName(static_cast<BodyPart>(list.pairs[k].body))] = q;
  }
  return pairs;
}

}  // namespace egomap::cli
