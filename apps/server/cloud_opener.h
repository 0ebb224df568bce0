#pragma once
// Opening another cloud while the server runs (POST /api/cloud/open and /api/cloud/upload): a job
// on its own thread reads the file, indexes it and builds its projection context (ServedCloud),
// reporting one progress fraction that never decreases, and hands the finished cloud to
// `install`, which swaps it in at once. A file that cannot be read, is not a cloud or has no
// points fails the job with a message naming the file; the cloud being served stays. One job at
// a time; the last 16 are kept for their status.
#include <cloudcurves/core/progress.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "served_cloud.h"

namespace cloudcurves::server {

struct CloudJobSnapshot {
  std::uint64_t id = 0;
  std::string state = "running";  // running, done, failed
  std::string stage = "queued";   // reading, indexing, projection context, done
  double progress = 0;            // 0..1 over all stages, never decreasing
  std::string name;               // the file name shown (an upload's name, the path's file name)
  std::string error;              // when failed: names the file and the fault
  std::vector<std::string> warnings;  // the reader's (e.g. points dropped for NaN coordinates)
  std::uint64_t cloud_id = 0;     // when done: GET /api/info's new cloud_id
  std::size_t points = 0;         // when done
  double seconds = 0;
};

class CloudOpener {
 public:
  // Reads `path` into a ServedCloud named `name` with the given cloud id, reporting (stage,
  // fraction of that stage) and appending the reader's warnings; throws Error on failure. Runs on
  // the job's thread.
  using Build = std::function<std::shared_ptr<ServedCloud>(const std::string& path, const std::string& name,
                                                           std::uint64_t cloud_id, const ProgressFn& progress,
                                                           std::vector<std::string>& warnings)>;
  using Install = std::function<void(std::shared_ptr<ServedCloud>)>;
  CloudOpener(Build build, Install install);
  ~CloudOpener();  // waits for the running job (whose reading stops at its next progress report)
  CloudOpener(const CloudOpener&) = delete;
  CloudOpener& operator=(const CloudOpener&) = delete;

  // Starts a job that opens `path`, shown as `name`, as cloud `cloud_id`; `temporary` (may be
  // empty) is a folder removed when the job ends (an upload's). Throws HttpError 409 while
  // another job runs (and then removes `temporary` itself).
  std::uint64_t start(const std::string& path, const std::string& name, std::uint64_t cloud_id,
                      const std::string& temporary);
  bool snapshot(std::uint64_t id, CloudJobSnapshot& out) const;

 private:
  struct Job;
  void run(const std::shared_ptr<Job>& job, const std::string& path, const std::string& temporary);
  Build build_;
  Install install_;
  mutable std::mutex mutex_;
  std::map<std::uint64_t, std::shared_ptr<Job>> jobs_;
  bool running_ = false;
  std::atomic<bool> stopping_{false};
  std::uint64_t next_id_ = 1;
  std::thread worker_;
};

// Stage weights of opening a cloud, measured on a 1M-point cloud (docs/web.md): reading, indexing,
// building the projection context. Maps (stage, fraction of that stage) onto 0..1.
double open_progress(std::string_view stage, double fraction);

}  // namespace cloudcurves::server
