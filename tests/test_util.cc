#include "test_util.h"

#include "egomap/io.h"

#include <fstream>
#include <sstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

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

std::string UniqueTempPath(const std::string& name) {
  static const std::string dir = [] {
    std::string d = ::testing::TempDir() + "egomap_test_" + std::to_string(getpid());
    mkdir(d.c_str(), 0700);
    return d + "/";
  }();
  return dir + name;
}

std::string CliBinary() { return std::string(EGOMAP_BINARY_DIR) + "/bin/egomap"; }

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

CliRun RunCli(const std::string& args) {
  CliRun r;
  static int counter = 0;
  const std::string errPath = UniqueTempPath("cli_stderr_" + std::to_string(counter++) + ".txt");
  const std::string command = ShellQuote(CliBinary()) + " " + args + " 2>" + ShellQuote(errPath);
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) r.out.append(buffer, n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = ReadText(errPath);
  std::remove(errPath.c_str());
  return r;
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

Asset LoadFile(const std::string& path) {
  LoadOptions options;
  options.name = path;
  auto asset = LoadAsset(ReadBytes(path), options);
  EXPECT_TRUE(asset.ok()) << path << ": " << asset.message();
  return asset.ok() ? *asset : Asset();
}

}  // namespace egomap::test

#include <glm/gtc/constants.hpp>

#include "egomap/skeleton.h"

namespace egomap::test {
namespace {

// Adds a child joint at `offsetWorld` from its parent, with a rest frame turned by `twist` about
// the bone; the local translation is expressed in the parent's (possibly twisted) frame.
struct Builder {
  std::vector<glm::vec3> positionWorld;
  std::vector<glm::quat> rotationWorld;
  std::vector<int> parent;
  std::vector<std::string> names;
  int Add(const std::string& name, int parentIndex, glm::vec3 positionW, glm::quat rotationW) {
    names.push_back(name);
    parent.push_back(parentIndex);
    positionWorld.push_back(positionW);
    rotationWorld.push_back(rotationW);
    return static_cast<int>(names.size()) - 1;
  }
};

}  // namespace

Asset MakeSyntheticHumanoid(const SyntheticHumanoidOptions& o) {
  const float s = o.scale;
  const float twist = glm::radians(o.jointAxisTwistDegrees);
  auto frame = [&](glm::vec3 axis) {
    // A joint frame whose x axis is along the bone, twisted about it.
    glm::quat along = RotationBetween(glm::vec3(1, 0, 0), glm::normalize(axis));
    return glm::normalize(along * glm::angleAxis(twist, glm::vec3(1, 0, 0)));
  };
  Builder b;
  const glm::vec3 up(0, 1, 0);
  const float legL = o.legLengthFactor, armL = o.armLengthFactor;
  glm::vec3 hips(0, (0.08f + 0.86f * legL) * s, 0);
  int hipsI = b.Add("hips", -1, hips, frame(up));
  glm::vec3 spine = hips + glm::vec3(0, 0.12f, 0) * s;
  int spineI = b.Add("spine", hipsI, spine, frame(up));
  glm::vec3 chest = spine + glm::vec3(0, 0.15f, 0) * s;
  int chestI = b.Add("chest", spineI, chest, frame(up));
  glm::vec3 neck = chest + glm::vec3(0, 0.22f, 0) * s;
  int neckI = b.Add("neck", chestI, neck, frame(up));
  glm::vec3 head = neck + glm::vec3(0, 0.1f, 0) * s;
  b.Add("head", neckI, head, frame(up));
  for (int side = 0; side < 2; ++side) {
    const float x = side == 0 ? 1.0f : -1.0f;  // character's left is +X when facing +Z
    const std::string L = side == 0 ? "left" : "right";
    glm::vec3 shoulder = chest + glm::vec3(0.03f * x, 0.19f, 0) * s;
    int shoulderI = b.Add(L + "Shoulder", chestI, shoulder, frame(glm::vec3(x, 0, 0)));
    glm::vec3 down = glm::vec3(x * std::cos(glm::radians(o.armDownDegrees)),
                               -std::sin(glm::radians(o.armDownDegrees)), 0);
    glm::vec3 upperArm = shoulder + glm::vec3(0.15f * x, 0, 0) * s;
    int upperArmI = b.Add(L + "UpperArm", shoulderI, upperArm, frame(down));
    int parentOfLower = upperArmI;
    glm::vec3 lowerArm = upperArm + down * (0.29f * armL * s);
    if (o.withTwistBones)
      parentOfLower = b.Add(L + "UpperArmTwist", upperArmI, upperArm + down * (0.145f * armL * s),
                            frame(down));
    int lowerArmI = b.Add(L + "LowerArm", parentOfLower, lowerArm, frame(down));
    glm::vec3 hand = lowerArm + down * (0.27f * armL * s);
    int handI = b.Add(L + "Hand", lowerArmI, hand, frame(down));
    b.Add(L + "Hand_end", handI, hand + down * (0.18f * s), frame(down));
    glm::vec3 upperLeg = hips + glm::vec3(0.09f * x, -0.06f, 0) * s;
    int upperLegI = b.Add(L + "UpperLeg", hipsI, upperLeg, frame(-up));
    glm::vec3 lowerLeg = upperLeg + glm::vec3(0, -0.42f * legL, 0) * s;
    int lowerLegI = b.Add(L + "LowerLeg", upperLegI, lowerLeg, frame(-up));
    glm::vec3 foot = lowerLeg + glm::vec3(0, -0.40f * legL, 0) * s;
    int footI = b.Add(L + "Foot", lowerLegI, foot, frame(-up));
    b.Add(L + "Toes", footI, glm::vec3(foot.x, 0.0f, foot.z + 0.14f * s), frame(glm::vec3(0, 0, 1)));
  }
  // World rest transforms -> local, as a RawSkeleton tree.
  const int n = static_cast<int>(b.names.size());
  std::vector<RawJoint> joints(n);
  for (int i = 0; i < n; ++i) {
    joints[i].name = b.names[i];
    joints[i].sourceIndex = i;
    glm::quat parentR = b.parent[i] < 0 ? glm::quat(1, 0, 0, 0) : b.rotationWorld[b.parent[i]];
    glm::vec3 parentP = b.parent[i] < 0 ? glm::vec3(0) : b.positionWorld[b.parent[i]];
    joints[i].restLocal.translation = glm::inverse(parentR) * (b.positionWorld[i] - parentP);
    joints[i].restLocal.rotation = glm::normalize(glm::inverse(parentR) * b.rotationWorld[i]);
  }
  // Assemble children bottom-up (children always come after parents).
  for (int i = n - 1; i > 0; --i) {
    RawJoint& p = joints[b.parent[i]];
    p.children.insert(p.children.begin(), joints[i]);
  }
  RawSkeleton raw;
  raw.roots.push_back(joints[0]);
  Asset asset;
  asset.format = Format::kBvh;
  auto skel = BuildSkeleton(raw);
  asset.skeleton = *skel;
  asset.bindLocal = asset.skeleton.restLocal;
  return asset;
}

}  // namespace egomap::test
