// egomap batch MANIFEST.jsonl --out DIR [--jobs N] [--shard K/N] [--force] [--progress MODE]:
// every manifest line a retargeting job (batch_manifest.h), run on N threads. Outputs that exist
// are skipped (so a second run resumes), each is written through a temporary file and a rename, a
// bad line is reported and the others still run. Sharding (line i belongs to shard i mod N) lets an
// existing runner spread one manifest over machines (docs/batch.md).
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>
#include <utility>

#include "batch_manifest.h"
#include "cli_util.h"
#include "commands.h"
#include "egomap/clip_util.h"
#include "egomap/io.h"
#include "egomap/retargeter.h"

namespace egomap::cli {

namespace {

using Clock = std::chrono::steady_clock;

// CPU seconds of this process (all threads): frames per CPU second is frames per second per core
// whatever else the machine runs.
double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

// CPU seconds of the calling thread: the retargeting's own cost, whatever else runs.
double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Shard {
  int index = 0, count = 1;
};

Expected<Shard> ParseShard(const std::string& text) {
  Shard shard;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &shard.index, &shard.count, &extra) != 2 ||
      shard.count < 1 || shard.index < 0 || shard.index >= shard.count)
    return Status::Error("--shard must be K/N with 0 <= K < N, not '" + text + "'");
  return shard;
}

Expected<int> ParseJobs(const std::string& text) {
  char extra = 0;
  int jobs = 0;
  if (std::sscanf(text.c_str(), "%d%c", &jobs, &extra) != 1 || jobs < 1 || jobs > 1024)
    return Status::Error("--jobs must be a whole number from 1 to 1024, not '" + text + "'");
  return jobs;
}

// Characters and assets a worker has loaded, by file and options: a library retargets many
// motions onto few targets. One cache per worker thread, so no lock; bounded.
class WorkerCache {
 public:
  Expected<std::shared_ptr<const Asset>> GetAsset(const std::string& path) {
    auto it = assets_.find(path);
    if (it != assets_.end()) return it->second;
    auto asset = LoadAssetFile(path);
    if (!asset.ok()) return asset.status();
    if (assets_.size() >= kLimit) assets_.clear();
    auto shared = std::make_shared<const Asset>(std::move(*asset));
    assets_[path] = shared;
    return shared;
  }
  Expected<std::shared_ptr<const Character>> GetCharacter(const std::string& path,
                                                          const Asset& asset,
                                                          const std::string& measurements,
                                                          const std::string& calibration,
                                                          const std::string& mapping) {
    const std::string key = path + '\n' + measurements + '\n' + calibration + '\n' + mapping;
    auto it = characters_.find(key);
    if (it != characters_.end()) return it->second;
    auto c = LoadCharacterFile(path, asset, measurements, calibration, mapping);
    if (!c.ok()) return c.status();
    if (characters_.size() >= kLimit) characters_.clear();
    auto shared = std::make_shared<const Character>(std::move(*c));
    characters_[key] = shared;
    return shared;
  }

 private:
  static constexpr size_t kLimit = 32;
  std::map<std::string, std::shared_ptr<const Asset>> assets_;
  std::map<std::string, std::shared_ptr<const Character>> characters_;
};

struct JobResult {
  Status status;
  int frames = 0;
  double retargetSeconds = 0.0;  // CPU seconds of RetargetClip
};

// One line: load, retarget, write atomically.
JobResult RunJob(const BatchEntry& e, const std::string& outPath, WorkerCache* cache) {
  JobResult r;
  auto fail = [&](const std::string& message) {
    r.status = Status::Error(message);
    return r;
  };
  auto sourceAsset = cache->GetAsset(e.source);
  if (!sourceAsset.ok()) return fail(sourceAsset.message());
  auto targetAsset = cache->GetAsset(e.target);
  if (!targetAsset.ok()) return fail(targetAsset.message());
  auto source = cache->GetCharacter(e.source, **sourceAsset, e.sourceMeasurements,
                                    e.sourceCalibration, e.sourceMapping);
  if (!source.ok()) return fail(source.message());
  auto target = cache->GetCharacter(e.target, **targetAsset, e.targetMeasurements,
                                    e.targetCalibration, e.targetMapping);
  if (!target.ok()) return fail(target.message());
  AnimationClip clip;
  if (!e.motion.empty()) {
    auto motionAsset = LoadAssetFile(e.motion);
    if (!motionAsset.ok()) return fail(motionAsset.message());
    auto found = FindClip(motionAsset->clips, e.clip);
    if (!found.ok()) return fail(e.motion + ": " + found.message());
    auto remapped = RemapClipByName(motionAsset->skeleton, **found, (*source)->skeleton);
    if (!remapped.ok()) return fail(e.motion + ": " + remapped.message());
    clip = std::move(*remapped);
  } else {
    auto found = FindClip((*sourceAsset)->clips, e.clip);
    if (!found.ok()) return fail(e.source + ": " + found.message());
    clip = **found;
  }
  auto retargeter = Retargeter::Create(**source, **target, e.options);
  if (!retargeter.ok()) return fail(retargeter.message());
  const double start = ThreadCpuSeconds();
  auto result = (*retargeter)->RetargetClip(clip);
  r.retargetSeconds = ThreadCpuSeconds() - start;
  if (!result.ok()) return fail("retarget: " + result.message());
  r.frames = clip.frameCount();

  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(outPath).parent_path(), ec);
  if (ec) return fail(outPath + ": cannot create its folder: " + ec.message());
  // The same writer as `egomap retarget --out` (the target's own document with the clip).
  auto format = ParseOutputFormat(e.format);
  if (!format.ok()) return fail(format.message());
  auto exported = ExportClip(**targetAsset, **target, *result, *format, ExportOptionsFor(outPath));
  if (!exported.ok()) return fail("write: " + exported.message());
  r.status = WriteExported(outPath, *exported);
  return r;
}

// Progress: a bar redrawn on a terminal (stderr), JSON lines (stdout) otherwise.
class Progress {
 public:
  Progress(bool bar, int total, std::string manifest)
      : bar_(bar),
        total_(total),
        manifest_(std::move(manifest)),
        start_(Clock::now()),
        cpuStart_(CpuSeconds()) {}

  void Report(const char* event, int line, const std::string& out, const JobResult* result) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string what = event;
    if (what == "done") ++done_;
    if (what == "failed") ++failed_;
    if (what == "skipped") ++skipped_;
    if (result) frames_ += result->frames, retargetSeconds_ += result->retargetSeconds;
    if (what == "failed")
      std::fprintf(stderr, "%segomap: batch: %s:%d: %s\n", bar_ ? "\r\033[K" : "",
                   manifest_.c_str(), line, result ? result->status.message().c_str() : "");
    if (bar_) {
      DrawBar();
      return;
    }
    nlohmann::json j;
    j["event"] = what;
    j["line"] = line;
    if (!out.empty()) j["out"] = out;
    if (result && what == "done") j["frames"] = result->frames;
    if (result && what == "failed") j["error"] = result->status.message();
    j["finished"] = done_ + failed_ + skipped_;
    j["total"] = total_;
    std::printf("%s\n", j.dump().c_str());
    std::fflush(stdout);
  }

  // The summary: JSON on stdout without a terminal, a line on stderr with one.
  void Summary(int jobs) {
    std::lock_guard<std::mutex> lock(mutex_);
    const double wall = std::chrono::duration<double>(Clock::now() - start_).count();
    const double fps = wall > 0 ? frames_ / wall : 0.0;
    const double cpu = CpuSeconds() - cpuStart_;
    if (bar_) {
      std::fprintf(stderr,
                   "\r\033[Kegomap: batch: %d done, %d failed, %d skipped; %lld frames in %.2f s "
                   "(%.0f frames/s on %d threads)\n",
                   done_, failed_, skipped_, frames_, wall, fps, jobs);
      return;
    }
    nlohmann::json j;
    j["event"] = "summary";
    j["done"] = done_;
    j["failed"] = failed_;
    j["skipped"] = skipped_;
    j["frames"] = frames_;
    j["seconds"] = wall;
    j["framesPerSecond"] = fps;
    j["threads"] = jobs;
    // Per core: frames per CPU second of the whole run (loading, calibration, writing included).
    j["cpuSeconds"] = cpu;
    j["framesPerCpuSecond"] = cpu > 0 ? frames_ / cpu : 0.0;
    // Frames per CPU second of the retargeting alone (RetargetClip: no loading or writing).
    j["retargetFramesPerCpuSecond"] = retargetSeconds_ > 0 ? frames_ / retargetSeconds_ : 0.0;
    std::printf("%s\n", j.dump().c_str());
    std::fflush(stdout);
  }

  int failed() {
    std::lock_guard<std::mutex> lock(mutex_);
    return failed_;
  }

 private:
  void DrawBar() {
    const int finished = done_ + failed_ + skipped_;
    constexpr int kWidth = 30;
    const int filled = total_ > 0 ? kWidth * finished / total_ : kWidth;
    const double wall = std::chrono::duration<double>(Clock::now() - start_).count();
    std::string bar(static_cast<size_t>(filled), '#');
    bar.append(static_cast<size_t>(kWidth - filled), '-');
    std::fprintf(stderr, "\r[%s] %d/%d  done %d  failed %d  skipped %d  %.0f frames/s", bar.c_str(),
                 finished, total_, done_, failed_, skipped_, wall > 0 ? frames_ / wall : 0.0);
    std::fflush(stderr);
  }

  std::mutex mutex_;
  bool bar_;
  int total_;
  std::string manifest_;
  Clock::time_point start_;
  double cpuStart_;
  int done_ = 0, failed_ = 0, skipped_ = 0;
  long long frames_ = 0;
  double retargetSeconds_ = 0.0;
};

struct Pending {
  BatchEntry entry;
  std::string outPath;
};

}  // namespace

namespace {

struct BatchArgs {
  std::string manifestPath, outDir;
  int jobs = 1;
  Shard shard;
  bool bar = false;  // a progress bar, else JSON lines
  bool force = false;
};

// The command line; the messages carry the "batch: " prefix.
Expected<BatchArgs> ParseBatchArgs(int argc, char** argv) {
  auto args = ParseArgs(argc, argv, {"out", "jobs", "shard", "progress"}, {"force"});
  if (!args.ok()) return Status::Error("batch: " + args.message());
  if (args->positional.size() != 1) return Status::Error("batch: give exactly one MANIFEST.jsonl");
  if (!args->Has("out")) return Status::Error("batch: missing --out DIR");
  BatchArgs out;
  out.manifestPath = args->positional[0];
  out.outDir = args->Get("out");
  out.force = args->Has("force");
  out.jobs = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (args->Has("jobs")) {
    auto parsed = ParseJobs(args->Get("jobs"));
    if (!parsed.ok()) return Status::Error("batch: " + parsed.message());
    out.jobs = *parsed;
  }
  if (args->Has("shard")) {
    auto parsed = ParseShard(args->Get("shard"));
    if (!parsed.ok()) return Status::Error("batch: " + parsed.message());
    out.shard = *parsed;
  }
  const std::string progressMode = args->Get("progress", "auto");
  if (progressMode != "auto" && progressMode != "bar" && progressMode != "json")
    return Status::Error("batch: --progress must be auto, bar or json, not '" + progressMode + "'");
  out.bar = progressMode == "bar" || (progressMode == "auto" && isatty(fileno(stderr)));
  return out;
}

// This shard's lines: parse errors and duplicate outputs are failures of their line; a line
// whose output exists is skipped unless --force.
struct BatchLines {
  struct Bad {
    int line;
    std::string message;
  };
  std::vector<Bad> bad;
  std::vector<Pending> pending;
  std::vector<std::pair<int, std::string>> skipped;
};

BatchLines SortBatchLines(const std::string& manifest, const BatchArgs& args,
                          const std::string& manifestDir) {
  BatchLines out;
  std::error_code ec;
  std::map<std::string, int> lineOfOut;
  std::istringstream lines(manifest);
  std::string text;
  int lineNumber = 0;
  while (std::getline(lines, text)) {
    ++lineNumber;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    if ((lineNumber - 1) % args.shard.count != args.shard.index) continue;
    auto entry = ParseBatchLine(text, lineNumber, manifestDir);
    if (!entry.ok()) {
      out.bad.push_back({lineNumber, entry.message()});
      continue;
    }
    auto [it, inserted] = lineOfOut.emplace(entry->out, lineNumber);
    if (!inserted) {
      out.bad.push_back({lineNumber, "\"" + entry->out + "\" is also the output of line " +
                                         std::to_string(it->second)});
      continue;
    }
    const std::string outPath = args.outDir + "/" + entry->out;
    if (!args.force && std::filesystem::exists(outPath, ec)) {
      out.skipped.emplace_back(lineNumber, entry->out);
      continue;
    }
    out.pending.push_back({std::move(*entry), outPath});
  }
  return out;
}

// The pending lines on up to `jobs` threads, each with its own cache; returns the thread count.
int RunPending(const std::vector<Pending>& pending, int jobs, Progress* progress) {
  const int threads = std::max(1, std::min<int>(jobs, static_cast<int>(pending.size())));
  std::atomic<size_t> next{0};
  auto work = [&] {
    WorkerCache cache;
    for (size_t i = next.fetch_add(1); i < pending.size(); i = next.fetch_add(1)) {
      const Pending& p = pending[i];
      JobResult r = RunJob(p.entry, p.outPath, &cache);
      progress->Report(r.status.ok() ? "done" : "failed", p.entry.line, p.entry.out, &r);
    }
  };
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) workers.emplace_back(work);
  work();
  for (std::thread& w : workers) w.join();
  return threads;
}

}  // namespace

int RunBatch(int argc, char** argv) {
  auto args = ParseBatchArgs(argc, argv);
  if (!args.ok()) return Fail(args.message());
  auto manifest = ReadTextFile(args->manifestPath);
  if (!manifest.ok()) return Fail("batch: " + manifest.message());
  std::error_code ec;
  std::filesystem::create_directories(args->outDir, ec);
  if (ec) return Fail("batch: " + args->outDir + ": cannot create the folder: " + ec.message());
  const std::string manifestDir = std::filesystem::path(args->manifestPath).parent_path().string();
  const BatchLines lines = SortBatchLines(*manifest, *args, manifestDir);

  Progress progress(args->bar,
                    static_cast<int>(lines.bad.size() + lines.skipped.size() + lines.pending.size()),
                    args->manifestPath);
  for (const BatchLines::Bad& b : lines.bad) {
    JobResult r;
    r.status = Status::Error(b.message);
    progress.Report("failed", b.line, "", &r);
  }
  for (const auto& [line, out] : lines.skipped) progress.Report("skipped", line, out, nullptr);
  progress.Summary(RunPending(lines.pending, args->jobs, &progress));
  return progress.failed() == 0 ? 0 : 1;
}

}  // namespace egomap::cli
