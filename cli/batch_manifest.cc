#include "batch_manifest.h"

#include <nlohmann/json.hpp>

#include "egomap/io.h"
#include "egomap/retarget_options.h"

namespace egomap::cli {

namespace {

using nlohmann::json;

std::string Stem(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = base.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

std::string Resolve(const std::string& path, const std::string& dir) {
  if (path.empty() || path[0] == '/' || dir.empty()) return path;
  return dir + "/" + path;
}

// An output path must stay inside --out DIR: relative, no ".." component, not empty.
Status CheckOutPath(const std::string& out) {
  if (out.empty()) return Status::Error("\"out\" is empty");
  if (out[0] == '/') return Status::Error("\"out\" must be relative to --out DIR, not '" + out + "'");
  size_t start = 0;
  while (start <= out.size()) {
    size_t end = out.find('/', start);
    if (end == std::string::npos) end = out.size();
    const std::string part = out.substr(start, end - start);
    if (part == "..") return Status::Error("\"out\" must not leave --out DIR ('" + out + "')");
    if (part.empty() && end == out.size())
      return Status::Error("\"out\" names a folder, not a file ('" + out + "')");
    start = end + 1;
  }
  return Status::Ok();
}

Status ReadString(const json& object, const char* key, std::string* value) {
  auto it = object.find(key);
  if (it == object.end()) return Status::Ok();
  if (!it->is_string()) return Status::Error(std::string("\"") + key + "\" must be a string");
  *value = it->get<std::string>();
  return Status::Ok();
}

// The RetargetOptions fields by their C++ names (the same names as the JavaScript options), from
// the one option list (retarget_options.h); ranges are checked by Retargeter::Create.
Status ReadOptions(const json& object, RetargetOptions* options) {
  if (!object.is_object()) return Status::Error("\"options\" must be an object");
  for (auto it = object.begin(); it != object.end(); ++it) {
    const std::string& key = it.key();
    const json& v = it.value();
    const std::string where = "options." + key;
    const RetargetOptionInfo* info = FindRetargetOption(key.c_str());
    if (info == nullptr) return Status::Error("unknown option \"" + key + "\"");
    double value = 0.0;
    switch (info->type) {
      case OptionType::kMode: {
        RetargetMode mode;
        const std::string name = v.is_string() ? v.get<std::string>() : "";
        if (!ParseRetargetMode(name.c_str(), &mode))
          return Status::Error(where + " must be \"egocentric\" or \"baseline\"");
        value = static_cast<double>(static_cast<int>(mode));
        break;
      }
      case OptionType::kBool:
        if (!v.is_boolean()) return Status::Error(where + " must be true or false");
        value = v.get<bool>() ? 1.0 : 0.0;
        break;
      case OptionType::kInt:
        if (!v.is_number_integer()) return Status::Error(where + " must be an integer");
        value = static_cast<double>(v.get<int>());
        break;
      case OptionType::kFloat:
        if (!v.is_number()) return Status::Error(where + " must be a number");
        value = v.get<double>();
        break;
    }
    SetRetargetOption(options, *info, value);
  }
  return Status::Ok();
}

}  // namespace

Expected<BatchEntry> ParseBatchLine(const std::string& text, int line,
                                    const std::string& manifestDir) {
  BatchEntry entry;
  entry.line = line;
  json object = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (object.is_discarded()) return Status::Error("not valid JSON");
  if (!object.is_object()) return Status::Error("a line must be a JSON object");
  static const char* const kKeys[] = {
      "source", "target", "motion", "clip", "format", "out", "options", "sourceMeasurements",
      "targetMeasurements", "sourceCalibration", "targetCalibration", "sourceMapping",
      "targetMapping"};
  for (auto it = object.begin(); it != object.end(); ++it) {
    bool known = false;
    for (const char* k : kKeys) known |= it.key() == k;
    if (!known) return Status::Error("unknown key \"" + it.key() + "\"");
  }
  struct Field {
    const char* key;
    std::string* value;
  };
  const Field fields[] = {{"source", &entry.source},
                          {"target", &entry.target},
                          {"motion", &entry.motion},
                          {"clip", &entry.clip},
                          {"format", &entry.format},
                          {"out", &entry.out},
                          {"sourceMeasurements", &entry.sourceMeasurements},
                          {"targetMeasurements", &entry.targetMeasurements},
                          {"sourceCalibration", &entry.sourceCalibration},
                          {"targetCalibration", &entry.targetCalibration},
                          {"sourceMapping", &entry.sourceMapping},
                          {"targetMapping", &entry.targetMapping}};
  for (const Field& f : fields) EGOMAP_RETURN_IF_ERROR(ReadString(object, f.key, f.value));
  if (entry.source.empty()) return Status::Error("\"source\" is missing");
  if (entry.target.empty()) return Status::Error("\"target\" is missing");
  if (!ParseOutputFormat(entry.format).ok())
    return Status::Error("\"format\" must be \"glb\", \"gltf\", \"vrm\", \"vrma\" or \"bvh\", not \"" +
                         entry.format + "\"");
  if (auto it = object.find("options"); it != object.end())
    EGOMAP_RETURN_IF_ERROR(ReadOptions(*it, &entry.options));
  if (entry.out.empty()) {
    entry.out = Stem(entry.motion.empty() ? entry.source : entry.motion);
    if (!entry.clip.empty()) entry.out += "-" + entry.clip;
    entry.out += "-" + Stem(entry.target) + "." + entry.format;
  }
  EGOMAP_RETURN_IF_ERROR(CheckOutPath(entry.out));
  for (std::string* path : {&entry.source, &entry.target, &entry.motion, &entry.sourceMeasurements,
                            &entry.targetMeasurements, &entry.sourceCalibration,
                            &entry.targetCalibration, &entry.sourceMapping, &entry.targetMapping})
    *path = Resolve(*path, manifestDir);
  return entry;
}

}  // namespace egomap::cli
