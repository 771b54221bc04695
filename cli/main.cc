// egomap command-line program: dispatches to the subcommands.
#include <cstdio>
#include <cstring>
#include <string>

#include "commands.h"
#include "retarget_flags.h"

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* usage;  // printed by `egomap <command> --help` and in the overview
  bool methodOptions = false;  // takes the RetargetOptions flags (listed under its --help)
  bool withMode = false;       // ... including --mode
};

const Command kCommands[] = {
    {"info", egomap::cli::RunInfo,
     "  info FILE [--mapping M]  describe a glTF/VRM/BVH file as JSON\n"},
    {"retarget", egomap::cli::RunRetarget,
     "  retarget --source S --target T [--motion M] [--clip NAME] --out OUT\n"
     "           OUT: .glb / .gltf (the target's whole document with the clip; a .gltf writes\n"
     "           its .bin and images beside it), .vrm (VRM targets), .vrma (VRMC_vrm_animation),\n"
     "           .bvh (the target skeleton and motion)\n"
     "           [--keep-animations] [--animation-only] [--mode egocentric|baseline]\n"
     "           [--source-measurements J] [--target-measurements J] [--source-calibration C]\n"
     "           [--target-calibration C] [--source-mapping M] [--target-mapping M]\n"
     "           [--report R.json] [--fit-trunk-faces] [method options]\n"
     "           (--fit-trunk-faces: the crude mesh's faces fitted to the skin; --paper: the\n"
     "           paper's plain method, every extension off)\n",
     /*methodOptions=*/true, /*withMode=*/true},
    {"character", egomap::cli::RunCharacter,
     "  character --measurements M.json --out OUT.glb [--name N] [--color R,G,B]\n"},
    {"assets", egomap::cli::RunAssets,
     "  assets --out DIR      regenerate every shipped character and motion\n"},
    {"calibrate", egomap::cli::RunCalibrate,
     "  calibrate FILE [--measurements J] [--calibration C] [--mapping M] [--out C.json]\n"
     "                 [--fit-trunk-faces]\n"
     "                        write the body surface calibration JSON\n"},
    {"eval", egomap::cli::RunEval,
     "  eval [--source S] [--motion M [--motion M2 ...]] --target T [--target T2 ...]\n"
     "       [--json OUT.json] [--csv-dir D] [--svg-dir D] [--max-frames N] [--no-threejs]\n"
     "                        contact metrics: egocentric vs baseline vs three.js; without\n"
     "                        --motion the source's own clip\n"
     "       [method options except --mode]\n",
     /*methodOptions=*/true, /*withMode=*/false},
    {"batch", egomap::cli::RunBatch,
     "  batch MANIFEST.jsonl --out DIR [--jobs N] [--shard K/N] [--force]\n"
     "        [--progress auto|bar|json]   one retargeting per manifest line (docs/batch.md)\n"},
    {"sweep", egomap::cli::RunSweep,
     "  sweep --motion M [--motion M2 ...] [--character C ...] --json OUT.json\n"
     "        [--per-class N] [--stride S] [--[no-]fit-trunk-faces] [method options]\n"
     "                        contacts kept on the skin of the sweep bodies (method options:\n"
     "                        the egocentric run's)\n",
     /*methodOptions=*/true, /*withMode=*/false},
};

void PrintUsage(std::FILE* to) {
  std::fprintf(to, "usage: egomap <command> [options]   (egomap <command> --help, egomap --version)\n"
                   "commands:\n");
  for (const Command& c : kCommands) std::fputs(c.usage, to);
  std::fprintf(to, "method options (the library's RetargetOptions):\n%s",
               egomap::cli::RetargetOptionUsage(/*withMode=*/true).c_str());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage(stderr);
    return 1;
  }
  const std::string command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") {
    PrintUsage(stdout);
    return 0;
  }
  if (command == "--version") {
    std::printf("egomap %s\n", EGOMAP_VERSION);
    return 0;
  }
  for (const Command& c : kCommands) {
    if (command != c.name) continue;
    for (int i = 2; i < argc; ++i) {
      if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
        std::printf("usage:\n%s", c.usage);
        if (c.methodOptions)
          std::printf("method options (the library's RetargetOptions):\n%s",
                      egomap::cli::RetargetOptionUsage(c.withMode).c_str());
        return 0;
      }
    }
    return c.run(argc - 2, argv + 2);
  }
  std::fprintf(stderr, "egomap: unknown command '%s'\n", command.c_str());
  PrintUsage(stderr);
  return 1;
}
