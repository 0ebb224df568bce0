#pragma once
// The feature-line panel's extension point (method.md Part B over HTTP). The server runs feature
// extraction as background jobs (newest parameters win: starting a job cancels the one running),
// reports their progress and keeps the last finished result for display and export. What a job
// computes is a FeatureBackend; a build without one answers the /api/features endpoints with 501.
// feature_backend.cpp is this build's backend, over FeaturePipeline; tests may pass another in
// ServerOptions.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/progress.h>
#include <cloudcurves/features/feature_lines.h>
#include <cloudcurves/features/feature_pipeline.h>
#include <cloudcurves/index/kdtree.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "feature_params.h"

namespace cloudcurves::server {

struct FeatureResult {
  FeatureLines lines;              // the library's lines (local frame) and report
  FeatureParameters parameters;    // as lines.json records them (cloud: the server fills it in)
  double sigma = 0;            // the threshold used
  double automatic_sigma = 0;  // the automatic threshold, when sigma was automatic
};

// One computation over one cloud. extract() runs on a job thread; it calls progress (stage,
// fraction) now and then and returns early (anything) once `cancelled` is true. Errors in the
// parameters throw cloudcurves::Error (the job then fails with that message).
class FeatureBackend {
 public:
  virtual ~FeatureBackend() = default;
  virtual FeatureResult extract(const FeatureParams& params, const ProgressFn& progress,
                                const std::atomic<bool>& cancelled) = 0;
  // The signed feature curvature (method.md B.5's kappa) per cloud point from the last estimate, for
  // colouring the points; null before the first job. Called from request threads while a job may
  // run: implementations hand out an immutable snapshot.
  virtual std::shared_ptr<const std::vector<float>> curvature() const { return nullptr; }
};

// Builds a backend for a loaded cloud (local frame; world = cloud.origin + point) and its tree,
// which outlive it.
using FeatureBackendFactory = std::function<std::unique_ptr<FeatureBackend>(const Cloud& cloud, const KdTree& tree)>;

// The factory of this build: the library's FeaturePipeline (feature_backend.cpp).
FeatureBackendFactory make_feature_backend();

enum class JobState { running, done, failed, cancelled };
const char* to_string(JobState state);

struct JobSnapshot {
  std::uint64_t id = 0;
  JobState state = JobState::running;
  std::string stage;
  double progress = 0;
  std::string error;
  double seconds = 0;
  FeatureParams params;
  std::shared_ptr<const FeatureResult> result;  // when done
};

// Runs jobs one at a time, in order, on one worker thread, so a backend never sees two extract()
// calls at once; start() never waits. Thread-safe.
class FeatureJobs {
 public:
  explicit FeatureJobs(std::unique_ptr<FeatureBackend> backend);
  ~FeatureJobs();  // cancels and joins the running job
  FeatureJobs(const FeatureJobs&) = delete;
  FeatureJobs& operator=(const FeatureJobs&) = delete;

  // Cancels the running job, if any, and starts one; returns its id.
  std::uint64_t start(const FeatureParams& params);
  // The job `id` (kept: the last 16), or false when unknown.
  bool snapshot(std::uint64_t id, JobSnapshot& out) const;
  // The most recent job that finished with a result, or false.
  bool latest_done(JobSnapshot& out) const;
  bool cancel(std::uint64_t id);
  // The backend's curvature snapshot (see FeatureBackend::curvature).
  std::shared_ptr<const std::vector<float>> curvature() const { return backend_->curvature(); }

 private:
  struct Job;
  void work();
  std::unique_ptr<FeatureBackend> backend_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::map<std::uint64_t, std::shared_ptr<Job>> jobs_;
  std::shared_ptr<Job> pending_, running_, latest_done_;
  std::uint64_t next_id_ = 1;
  bool stop_ = false;
  std::thread worker_;
};

}  // namespace cloudcurves::server
