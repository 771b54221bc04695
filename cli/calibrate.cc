// egomap calibrate FILE [--measurements M.json] [--calibration C.json] [--mapping M.json]
//                       [--out C.json]
// Builds the character as `retarget` would (calibration file > skin > measurements > bones) and
// writes its body surface calibration JSON (docs/body-surface.md) for inspection or editing.
#include <cstdio>
#include <string>

#include "cli_util.h"
#include "commands.h"
#include "egomap/body_surface.h"
#include "egomap/character.h"
#include "egomap/io.h"

namespace egomap::cli {

int RunCalibrate(int argc, char** argv) {
  auto args =
      ParseArgs(argc, argv, {"measurements", "calibration", "mapping", "out"}, {"fit-trunk-faces"});
  if (!args.ok()) return Fail("calibrate: " + args.message());
  if (args->positional.size() != 1) {
    std::fprintf(stderr,
                 "usage: egomap calibrate FILE [--measurements M.json] [--calibration C.json]\n"
                 "                        [--mapping M.json] [--out C.json] [--fit-trunk-faces]\n");
    return 1;
  }
  const std::string path = args->positional[0];
  auto asset = LoadAssetFile(path);
  if (!asset.ok()) return Fail("calibrate: " + asset.message());
  auto character = LoadCharacterFile(path, *asset, args->Get("measurements"),
                                     args->Get("calibration"), args->Get("mapping"),
                                     args->Has("fit-trunk-faces"));
  if (!character.ok()) return Fail("calibrate: " + character.message());
  const std::string json = WriteCalibrationJson(character->surface);
  if (!args->Has("out")) {
    std::fwrite(json.data(), 1, json.size(), stdout);
    return 0;
  }
  Status written = WriteFileAtomic(args->Get("out"), json.data(), json.size());
  if (!written.ok()) return Fail("calibrate: " + written.message());
  return 0;
}

}  // namespace egomap::cli
