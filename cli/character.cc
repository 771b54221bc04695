// `egomap character --measurements M.json --out OUT.glb [--name N] [--color r,g,b]` and
// `egomap assets --out DIR`.
#include <sys/stat.h>

#include <cstdio>
#include <string>

#include "cli_util.h"
#include "commands.h"
#include "egomap/generator.h"
#include "egomap/io.h"

namespace egomap::cli {
namespace {

// Creates every missing folder of `path`'s parent.
Status MakeParentDirs(const std::string& path) {
  for (size_t i = 1; i < path.size(); ++i) {
    if (path[i] != '/') continue;
    const std::string dir = path.substr(0, i);
    struct stat st;
    if (stat(dir.c_str(), &st) == 0) continue;
    if (mkdir(dir.c_str(), 0755) != 0) return Status::Error("cannot create folder '" + dir + "'");
  }
  return Status::Ok();
}

std::string BaseName(const std::string& path) {
  size_t slash = path.find_last_of('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  size_t dot = name.find_last_of('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

}  // namespace

int RunCharacter(int argc, char** argv) {
  Expected<Args> args = ParseArgs(argc, argv, {"measurements", "out", "name", "color"});
  if (!args.ok()) return Fail("character: " + args.message());
  if (!args->Has("measurements") || !args->Has("out"))
    return Fail(
        "character: usage: egomap character --measurements M.json --out OUT.glb "
        "[--name NAME] [--color R,G,B]");
  const std::string path = args->Get("measurements");
  Expected<std::string> text = ReadTextFile(path);
  if (!text.ok()) return Fail(text.message());
  Expected<BodyMeasurements> m = ParseMeasurementsJson(*text);
  if (!m.ok()) return Fail(path + ": " + m.message());
  GeneratorOptions options;
  options.name = args->Get("name", BaseName(args->Get("out")));
  if (args->Has("color")) {
    float r, g, b;
    char extra;
    if (std::sscanf(args->Get("color").c_str(), "%f,%f,%f%c", &r, &g, &b, &extra) != 3)
      return Fail("character: --color must be R,G,B with components in [0, 1]");
    options.hasColor = true;
    options.color = glm::vec4(r, g, b, 1.0f);
  }
  Expected<Asset> asset = GenerateCharacter(*m, options);
  if (!asset.ok()) return Fail("character: " + asset.message());
  WriteOptions writeOptions;
  writeOptions.generator = "egomap character generator";
  Expected<std::vector<uint8_t>> glb = WriteGlb(*asset, {}, writeOptions);
  if (!glb.ok()) return Fail("character: " + glb.message());
  Status s = WriteFileAtomic(args->Get("out"), glb->data(), glb->size());
  if (!s.ok()) return Fail(s.message());
  return 0;
}

int RunAssets(int argc, char** argv) {
  Expected<Args> args = ParseArgs(argc, argv, {"out"});
  if (!args.ok()) return Fail("assets: " + args.message());
  if (!args->Has("out")) return Fail("assets: usage: egomap assets --out DIR");
  Expected<std::vector<GeneratedFile>> files = GenerateAllAssets();
  if (!files.ok()) return Fail("assets: " + files.message());
  for (const GeneratedFile& f : *files) {
    const std::string path = args->Get("out") + "/" + f.path;
    Status s = MakeParentDirs(path);
    if (s.ok()) s = WriteFileAtomic(path, f.bytes.data(), f.bytes.size());
    if (!s.ok()) return Fail("assets: " + s.message());
    std::printf("%s (%zu bytes)\n", path.c_str(), f.bytes.size());
  }
  return 0;
}

}  // namespace egomap::cli
