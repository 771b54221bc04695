// RetargetMany: jobs grouped by retargeter, groups handed out to worker threads from one atomic
// counter. Each result slot is written by exactly one thread, and the threads are joined before
// the results are returned, so no other synchronisation is needed.
#include "egomap/retarget_many.h"

#include <algorithm>
#include <atomic>
#include <string>
#include <thread>
#include <unordered_map>

#if defined(__EMSCRIPTEN__) && !defined(__EMSCRIPTEN_PTHREADS__)
#define EGOMAP_NO_THREADS 1
#endif

namespace egomap {

namespace {

// The jobs of each distinct retargeter, in job order; groups in order of first appearance.
std::vector<std::vector<size_t>> GroupByRetargeter(Span<const RetargetJob> jobs) {
  std::vector<std::vector<size_t>> groups;
  std::unordered_map<const Retargeter*, size_t> groupOf;
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (jobs[i].retargeter == nullptr || jobs[i].sourceClip == nullptr) continue;
    auto [it, inserted] = groupOf.emplace(jobs[i].retargeter, groups.size());
    if (inserted) groups.emplace_back();
    groups[it->second].push_back(i);
  }
  return groups;
}

int ThreadCount(const RetargetManyOptions& options, size_t groupCount) {
#ifdef EGOMAP_NO_THREADS
  (void)options;
  (void)groupCount;
  return 1;
#else
  int n = options.threadCount > 0 ? options.threadCount
                                  : static_cast<int>(std::thread::hardware_concurrency());
  n = std::max(1, n);
  return static_cast<int>(std::min<size_t>(static_cast<size_t>(n), std::max<size_t>(1, groupCount)));
#endif
}

}  // namespace

std::vector<Expected<AnimationClip>> RetargetMany(Span<const RetargetJob> jobs,
                                                  const RetargetManyOptions& options) {
  std::vector<Expected<AnimationClip>> results;
  results.reserve(jobs.size());
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (jobs[i].retargeter == nullptr)
      results.emplace_back(Status::Error("retarget many: job " + std::to_string(i) +
                                         " has no retargeter"));
    else if (jobs[i].sourceClip == nullptr)
      results.emplace_back(Status::Error("retarget many: job " + std::to_string(i) +
                                         " has no clip"));
    else
      results.emplace_back(Status::Error("retarget many: job " + std::to_string(i) +
                                         " was not run"));
  }
  const std::vector<std::vector<size_t>> groups = GroupByRetargeter(jobs);
  std::atomic<size_t> nextGroup{0};
  auto work = [&] {
    for (size_t g = nextGroup.fetch_add(1); g < groups.size(); g = nextGroup.fetch_add(1))
      for (size_t i : groups[g]) results[i] = jobs[i].retargeter->RetargetClip(*jobs[i].sourceClip);
  };
  const int threadCount = ThreadCount(options, groups.size());
#ifndef EGOMAP_NO_THREADS
  std::vector<std::thread> workers;
  workers.reserve(static_cast<size_t>(threadCount - 1));
  // The calling thread is one of the workers; if a thread cannot be started the others (at least
  // the caller) take its share from the same counter.
  for (int t = 1; t < threadCount; ++t) {
#if defined(__cpp_exceptions)
    try {
      workers.emplace_back(work);
    } catch (...) {
      break;
    }
#else
    workers.emplace_back(work);
#endif
  }
  work();
  for (std::thread& w : workers) w.join();
#else
  (void)threadCount;
  work();
#endif
  return results;
}

}  // namespace egomap
