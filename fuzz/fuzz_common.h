// Shared by the libFuzzer targets (docs/hardening.md): limits small enough that one input can
// never take the fuzzer past its RSS limit or its per-input timeout, and the checks every target
// applies to a result (a failure must say what is wrong).
#pragma once
#include <cstdint>
#include <cstdlib>

#include "egomap/io.h"
#include "egomap/status.h"

namespace egomap::fuzz {

inline LoadOptions FuzzLoadOptions() {
  LoadOptions options;
  options.name = "fuzz input";
  options.limits.maxBytes = 4u << 20;
  options.limits.maxNodes = 2000;
  options.limits.maxJoints = 1000;
  options.limits.maxFrames = 20000;
  options.limits.maxVertices = 200000;
  return options;
}

// An error without a message is a bug too ("bad input must say what is wrong").
inline void CheckStatus(const Status& status) {
  if (!status.ok() && status.message().empty()) std::abort();
}

}  // namespace egomap::fuzz
