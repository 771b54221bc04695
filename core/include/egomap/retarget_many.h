// Many characters at once: RetargetClip of many (retargeter, clip) jobs spread over threads. A
// Retargeter owns copies of both characters and every per-frame buffer, and the library keeps no
// mutable state outside it, so retargeters run on different threads without locks
// (docs/scaling.md).
#pragma once
#include <vector>

#include "egomap/asset.h"
#include "egomap/retargeter.h"
#include "egomap/span.h"
#include "egomap/status.h"

namespace egomap {

struct RetargetJob {
  Retargeter* retargeter = nullptr;            // not owned
  const AnimationClip* sourceClip = nullptr;  // not owned; a clip on the retargeter's source
};

struct RetargetManyOptions {
  // Worker threads; 0 takes std::thread::hardware_concurrency(). Never more than there are
  // distinct retargeters. A build without threads (WebAssembly without pthreads) runs serially.
  int threadCount = 0;
};

// Result i is jobs[i]'s RetargetClip, the same bit for bit as the serial loop: a retargeter has no
// temporal state and its buffers are its own. Jobs that share a retargeter run one after the
// other on one thread (a retargeter is not to be used by two threads at once). A job's error (a
// null pointer, a bad clip) is its own result and does not stop the others.
std::vector<Expected<AnimationClip>> RetargetMany(Span<const RetargetJob> jobs,
                                                  const RetargetManyOptions& options = {});

}  // namespace egomap
