// LoadLimits (docs/limits.md): each limit, lowered below what a shipped file needs, gives
// a clear error naming the count and the limit; at the defaults the same files load.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "egomap/io.h"
#include "test_util.h"

namespace egomap {
namespace {

Expected<Asset> Load(const std::string& relative, const LoadLimits& limits) {
  const std::vector<uint8_t> bytes = test::ReadBytes(test::SourcePath(relative));
  LoadOptions options;
  options.name = "limited";
  options.limits = limits;
  return LoadAsset(Span<const uint8_t>(bytes.data(), bytes.size()), options);
}

void ExpectError(const std::string& file, const LoadLimits& limits, const std::string& part) {
  Expected<Asset> a = Load(file, limits);
  ASSERT_FALSE(a.ok()) << file << " loaded despite the limit";
  EXPECT_NE(a.message().find(part), std::string::npos) << file << ": " << a.message();
  EXPECT_EQ(a.message().rfind("limited", 0), 0u) << "the message names the file: " << a.message();
}

const char* kGlb = "assets/motions/clapping.glb";  // 23 nodes, 22 skin joints, 702 vertices in the
                                                   // first of several primitives
const char* kBvh = "assets/motions/clapping.bvh";  // 21 joints, 154 frames

TEST(LoadLimits, DefaultsLoadTheShippedFiles) {
  EXPECT_OK(Load(kGlb, LoadLimits{}));
  EXPECT_OK(Load(kBvh, LoadLimits{}));
}

TEST(LoadLimits, MaxBytes) {
  LoadLimits l;
  l.maxBytes = 1000;
  ExpectError(kGlb, l, "bytes, over the limit of 1000");
  ExpectError(kBvh, l, "bytes exceed the limit of 1000 (LoadLimits::maxBytes)");
  // The limit is inclusive: a file of exactly maxBytes loads.
  l.maxBytes = test::ReadBytes(test::SourcePath(kBvh)).size();
  EXPECT_OK(Load(kBvh, l));
}

TEST(LoadLimits, MaxNodes) {
  LoadLimits l;
  l.maxNodes = 5;
  ExpectError(kGlb, l, "the file has 23 nodes, over the limit of 5");
  l.maxNodes = 23;
  EXPECT_OK(Load(kGlb, l));
}

TEST(LoadLimits, MaxJoints) {
  LoadLimits l;
  l.maxJoints = 5;
  ExpectError(kGlb, l, "skin 0 has 22 joints, over the limit of 5");
  ExpectError(kBvh, l, "more than 5 joints (LoadLimits::maxJoints)");
  l.maxJoints = 22;
  EXPECT_OK(Load(kGlb, l));
}

TEST(LoadLimits, MaxFrames) {
  LoadLimits l;
  l.maxFrames = 5;
  ExpectError(kGlb, l, "count 154 is over the limit of 5");
  ExpectError(kBvh, l, "Frames: 154 exceeds the limit of 5 frames (LoadLimits::maxFrames)");
  l.maxFrames = 154;
  EXPECT_OK(Load(kBvh, l));
}

TEST(LoadLimits, MaxVertices) {
  LoadLimits l;
  l.maxVertices = 10;
  ExpectError(kGlb, l, "(POSITION of mesh 0 primitive 0): count 702 is over the limit of 10");
  // The budget is shared by all primitives: one vertex fewer than their sum fails on the last.
  Expected<Asset> full = Load(kGlb, LoadLimits{});
  ASSERT_OK(full);
  uint64_t total = 0;
  for (const MeshPrimitive& p : full->meshes) total += p.positions.size();
  ASSERT_GT(full->meshes.size(), 1u);
  const uint64_t last = full->meshes.back().positions.size();
  l.maxVertices = total - 1;
  ExpectError(kGlb, l,
              "count " + std::to_string(last) + " is over the limit of " +
                  std::to_string(last - 1) + " (vertices left of LoadLimits::maxVertices = " +
                  std::to_string(total - 1) + ", shared by all primitives)");
  l.maxVertices = total;
  EXPECT_OK(Load(kGlb, l));
}

// A million-frame header without the rows: the count of rows actually present is reported.
TEST(LoadLimits, FrameCountFromTheHeaderIsNotTrusted) {
  const std::vector<uint8_t> bytes =
      test::ReadBytes(test::SourcePath("tests/corpus/bad/bvh_million_frames_no_data.bvh"));
  Expected<Asset> a = LoadBvh(Span<const uint8_t>(bytes.data(), bytes.size()));
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.message().find("the file ends after 1 of the 1000000 frame rows"), std::string::npos)
      << a.message();
}

}  // namespace
}  // namespace egomap
