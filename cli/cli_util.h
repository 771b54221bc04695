// Helpers shared by the CLI subcommands: argument parsing, loading, atomic file output.
#pragma once
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "egomap/asset.h"
#include "egomap/character.h"
#include "egomap/io.h"
#include "egomap/skin_contacts.h"
#include "egomap/status.h"

namespace egomap::cli {

// --key value pairs and bare flags. Unknown keys are errors.
struct Args {
  std::map<std::string, std::string> values;
  std::vector<std::string> positional;
  bool Has(const std::string& key) const { return values.count(key) != 0; }
  std::string Get(const std::string& key, const std::string& fallback = "") const {
    auto it = values.find(key);
    return it == values.end() ? fallback : it->second;
  }
};
Expected<Args> ParseArgs(int argc, char** argv, const std::vector<std::string>& allowedKeys,
                         const std::vector<std::string>& allowedFlags = {});

// "<path>: <message>", the file named once even when the io layer named it already.
std::string NamedError(const std::string& path, std::string message);
// Reads and loads a glTF/VRM/BVH file, a .gltf with the files beside it; the message names the
// file once.
Expected<Asset> LoadAssetFile(const std::string& path);
Expected<std::string> ReadTextFile(const std::string& path);
// Writes through a temporary file and a rename, so no partial file is left on failure.
Status WriteFileAtomic(const std::string& path, const void* data, size_t size);
// Export options for an output path: a .gltf's buffer is named after it (out.gltf -> out.bin).
ExportOptions ExportOptionsFor(const std::string& outPath);
// Writes an export: the files beside a .gltf (in the same folder), then the main file.
Status WriteExported(const std::string& path, const ExportedFiles& files);

// Builds a character from a file with optional measurements / calibration / mapping files.
Expected<Character> LoadCharacterFile(const std::string& path, const Asset& asset,
                                      const std::string& measurementsPath,
                                      const std::string& calibrationPath,
                                      const std::string& mappingPath,
                                      bool fitTrunkFaces = false);

// The part pairs with measured skin contacts ("leftHand-head": measured, kept, floating, sinking,
// maxGapShare, maxExtraDepth), for `eval` and `sweep` JSON.
nlohmann::json SkinPairsJson(const SkinContactSummary& summary);

// Prints "egomap: <message>" on stderr and returns 1.
int Fail(const std::string& message);

}  // namespace egomap::cli
