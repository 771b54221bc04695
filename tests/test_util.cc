#include "test_util.h"

#include <fstream>
#include <sstream>
#include <sys/stat.h>

namespace egomap::test {

std::string SharedData(const std::string& relative) {
  return std::string(EGOMAP_SHARED_DIR) + "/data/" + relative;
}

bool HaveSharedData() {
  struct stat st;
  return stat((std::string(EGOMAP_SHARED_DIR) + "/data/SOURCES.md").c_str(), &st) == 0;
}

std::string SourcePath(const std::string& relative) {
  return std::string(EGOMAP_SOURCE_DIR) + "/" + relative;
}

std::vector<uint8_t> ReadBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

std::string ReadText(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace egomap::test
