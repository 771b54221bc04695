// egomap batch: one manifest line (JSON Lines) as a retargeting job (docs/batch.md).
#pragma once
#include <string>

#include "egomap/retargeter.h"
#include "egomap/status.h"

namespace egomap::cli {

struct BatchEntry {
  int line = 0;  // 1-based line number in the manifest
  // Paths as given, made relative to the manifest's folder when not absolute.
  std::string source, target, motion, clip;
  std::string sourceMeasurements, targetMeasurements, sourceCalibration, targetCalibration,
      sourceMapping, targetMapping;
  std::string format = "glb";  // an output format name: "glb", "gltf", "vrm", "vrma", "bvh"
  // The output, relative to --out DIR; by default <motion or source stem>-<target stem>.<format>.
  std::string out;
  RetargetOptions options;
};

// Parses one manifest line; the message names the key that is wrong. `manifestDir` is the folder
// relative paths are read from ("" for the current one).
Expected<BatchEntry> ParseBatchLine(const std::string& text, int line,
                                    const std::string& manifestDir);

}  // namespace egomap::cli
