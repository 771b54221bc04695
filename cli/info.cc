#include <cstdio>

#include "commands.h"

namespace egomap::cli {

int RunInfo(int argc, char** argv) {
  (void)argv;
  if (argc < 1) {
    std::fprintf(stderr, "egomap info: missing FILE\n");
    return 1;
  }
  std::fprintf(stderr, "egomap info: not implemented yet\n");
  return 1;
}

}  // namespace egomap::cli
