#include "cloud_opener.h"

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "http_error.h"

namespace cloudcurves::server {

namespace {

// Thrown from the progress callback to end a read when the server stops.
struct Stopping {};

}  // namespace

double open_progress(std::string_view stage, double fraction) {
  // (start, share) of each stage; the reader's own stage names all count as reading. A 1M-point
  // cloud on the busy 2-core build machine: binary PLY read 0.25 s, indexed 1.0 s, context 1.1 s;
  // XYZ read 1.1 s, 0.8 s, 1.4 s.
  fraction = std::clamp(fraction, 0.0, 1.0);
  if (stage == "indexing") return 0.35 + 0.25 * fraction;
  if (stage == "projection context") return 0.60 + 0.40 * fraction;
  return 0.35 * fraction;
}

struct CloudOpener::Job {
  CloudJobSnapshot snap;  // guarded by CloudOpener::mutex_
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
};

CloudOpener::CloudOpener(Build build, Install install) : build_(std::move(build)), install_(std::move(install)) {}

CloudOpener::~CloudOpener() {
  stopping_ = true;
  if (worker_.joinable()) worker_.join();
}

std::uint64_t CloudOpener::start(const std::string& path, const std::string& name, std::uint64_t cloud_id,
                                 const std::string& temporary) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (running_) {
    std::error_code ec;
    if (!temporary.empty()) std::filesystem::remove_all(temporary, ec);
    throw HttpError(409, "another cloud is being opened: wait for its job to finish");
  }
  if (worker_.joinable()) worker_.join();  // finished: running_ is false
  auto job = std::make_shared<Job>();
  const std::uint64_t id = next_id_++;
  job->snap.id = id;
  job->snap.name = name;
  job->snap.cloud_id = cloud_id;
  jobs_[id] = job;
  while (jobs_.size() > 16) jobs_.erase(jobs_.begin());
  running_ = true;
  worker_ = std::thread([this, job, path, temporary] { run(job, path, temporary); });
  return id;
}

bool CloudOpener::snapshot(std::uint64_t id, CloudJobSnapshot& out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return false;
  out = it->second->snap;
  if (out.state == "running")
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second->started).count();
  return true;
}

void CloudOpener::run(const std::shared_ptr<Job>& job, const std::string& path, const std::string& temporary) {
  const ProgressFn progress = [this, &job](std::string_view stage, double fraction) {
    if (stopping_) throw Stopping{};
    std::lock_guard<std::mutex> lock(mutex_);
    const bool reading = stage != "indexing" && stage != "projection context";
    job->snap.stage = reading ? "reading" : std::string(stage);
    job->snap.progress = std::max(job->snap.progress, open_progress(stage, fraction));
  };
  std::shared_ptr<ServedCloud> cloud;
  std::vector<std::string> warnings;
  std::string error;
  try {
    cloud = build_(path, job->snap.name, job->snap.cloud_id, progress, warnings);
  } catch (const Stopping&) {
    error = job->snap.name + ": the server stopped while reading it";
  } catch (const std::bad_alloc&) {
    error = job->snap.name + ": out of memory while reading it";
  } catch (const std::exception& e) {
    error = e.what();
  }
  std::error_code ec;
  if (!temporary.empty()) std::filesystem::remove_all(temporary, ec);
  std::size_t points = cloud ? cloud->cloud().size() : 0;
  if (cloud && !stopping_) install_(std::move(cloud));  // the old cloud goes with its last request
  std::lock_guard<std::mutex> lock(mutex_);
  job->snap.warnings = std::move(warnings);
  job->snap.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - job->started).count();
  if (error.empty() && points > 0) {
    job->snap.state = "done";
    job->snap.stage = "done";
    job->snap.progress = 1;
    job->snap.points = points;
  } else {
    job->snap.state = "failed";
    job->snap.error = error.empty() ? job->snap.name + ": not opened" : error;
  }
  running_ = false;
}

}  // namespace cloudcurves::server
