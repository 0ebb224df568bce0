#include "feature_jobs.h"

#include <cloudcurves/core/error.h>

#include <chrono>

namespace cloudcurves::server {

const char* to_string(JobState state) {
  switch (state) {
    case JobState::running: return "running";
    case JobState::done: return "done";
    case JobState::failed: return "failed";
    case JobState::cancelled: return "cancelled";
  }
  return "failed";
}

struct FeatureJobs::Job {
  JobSnapshot snap;  // guarded by FeatureJobs::mutex_
  std::atomic<bool> cancelled{false};
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
};

FeatureJobs::FeatureJobs(std::unique_ptr<FeatureBackend> backend) : backend_(std::move(backend)) {
  if (!backend_) throw Error("FeatureJobs: no backend");
  worker_ = std::thread([this] { work(); });
}

FeatureJobs::~FeatureJobs() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    if (running_) running_->cancelled = true;
  }
  wake_.notify_all();
  worker_.join();
}

std::uint64_t FeatureJobs::start(const FeatureParams& params) {
  auto job = std::make_shared<Job>();
  std::uint64_t id;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    id = next_id_++;
    job->snap.id = id;
    job->snap.params = params;
    job->snap.stage = "queued";
    if (pending_) {  // never started: superseded
      pending_->snap.state = JobState::cancelled;
      pending_->cancelled = true;
    }
    if (running_) running_->cancelled = true;
    pending_ = job;
    jobs_[id] = job;
    while (jobs_.size() > 16) jobs_.erase(jobs_.begin());
  }
  wake_.notify_all();
  return id;
}

bool FeatureJobs::snapshot(std::uint64_t id, JobSnapshot& out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return false;
  out = it->second->snap;
  if (out.state == JobState::running)
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second->started).count();
  return true;
}

bool FeatureJobs::latest_done(JobSnapshot& out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!latest_done_) return false;
  out = latest_done_->snap;
  return true;
}

bool FeatureJobs::cancel(std::uint64_t id) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return false;
  it->second->cancelled = true;
  if (it->second == pending_) {
    pending_->snap.state = JobState::cancelled;
    pending_.reset();
  }
  return true;
}

void FeatureJobs::work() {
  for (;;) {
    std::shared_ptr<Job> job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || pending_; });
      if (stop_) return;
      job = std::move(pending_);
      pending_.reset();
      running_ = job;
      job->started = std::chrono::steady_clock::now();
      job->snap.stage = "starting";
    }
    auto progress = [this, &job](std::string_view stage, double fraction) {
      std::lock_guard<std::mutex> lock(mutex_);
      job->snap.stage = std::string(stage);
      // One fraction for the whole job that never goes back, whatever the backend reports.
      job->snap.progress = std::max(job->snap.progress, std::min(1.0, std::max(0.0, fraction)));
    };
    JobState state = JobState::done;
    std::string error;
    std::shared_ptr<const FeatureResult> result;
    try {
      result = std::make_shared<const FeatureResult>(backend_->extract(job->snap.params, progress, job->cancelled));
    } catch (const std::exception& e) {
      state = JobState::failed;
      error = e.what();
    }
    if (job->cancelled) state = JobState::cancelled;
    std::lock_guard<std::mutex> lock(mutex_);
    job->snap.state = state;
    job->snap.error = error;
    job->snap.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - job->started).count();
    if (state == JobState::done) {
      job->snap.result = std::move(result);
      job->snap.progress = 1;
      job->snap.stage = "done";
      latest_done_ = job;
    }
    running_.reset();
  }
}

}  // namespace cloudcurves::server
