// egomap command-line program: dispatches to the subcommands.
#include <cstdio>
#include <cstring>
#include <string>

#include "commands.h"

namespace {

void PrintUsage() {
  std::fprintf(stderr,
               "usage: egomap <command> [options]\n"
               "commands:\n"
               "  info FILE             describe a glTF/VRM/BVH file as JSON\n"
               "  retarget --source S --target T [--motion M] [--clip NAME] --out OUT.glb\n"
               "           [--mode egocentric|baseline] [--source-measurements J]\n"
               "           [--target-measurements J] [--source-calibration C]\n"
               "           [--target-calibration C] [--source-mapping M] [--target-mapping M]\n"
               "           [--report R.json] [--no-planes] [--no-surface-gap]\n"
               "           [--no-trunk-clearance] [--no-contact-anchor] [--pass-step F]\n"
               "           [--no-arm-pair] [--importance-cutoff C]\n"
               "           [--no-foot-planting] [--no-legs-follow]\n"
               "  character --measurements M.json --out OUT.glb [--name N] [--color R,G,B]\n"
               "  assets --out DIR      regenerate every shipped character and motion\n"
               "  calibrate FILE [--measurements J] [--calibration C] [--mapping M] [--out C.json]\n"
               "                        write the body surface calibration JSON\n"
               "  eval [--source S] --motion M [--motion M2 ...] --target T [--target T2 ...]\n"
               "       [--json OUT.json] [--csv-dir D] [--svg-dir D] [--max-frames N] [--no-threejs]\n"
               "                        contact metrics: egocentric vs baseline vs three.js\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage();
    return 1;
  }
  std::string command = argv[1];
  if (command == "info") return egomap::cli::RunInfo(argc - 2, argv + 2);
  if (command == "retarget") return egomap::cli::RunRetarget(argc - 2, argv + 2);
  if (command == "character") return egomap::cli::RunCharacter(argc - 2, argv + 2);
  if (command == "assets") return egomap::cli::RunAssets(argc - 2, argv + 2);
  if (command == "calibrate") return egomap::cli::RunCalibrate(argc - 2, argv + 2);
  if (command == "eval") return egomap::cli::RunEval(argc - 2, argv + 2);
  if (command == "--help" || command == "-h" || command == "help") {
    PrintUsage();
    return 0;
  }
  std::fprintf(stderr, "egomap: unknown command '%s'\n", command.c_str());
  PrintUsage();
  return 1;
}
