// The feature panel's backend over the library (method.md B.1-B.8). The per-point estimates are the
// slow part (about 1 s per 200k points) and depend only on M, the angle and the smoothing, so
// they are kept between jobs and recomputed only when those change; sigma, the slices and the
// axes rerun the line extraction alone.
#include <cloudcurves/core/error.h>
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/features/feature_pipeline.h>

#include <mutex>
#include <memory>

#include "feature_jobs.h"
#include "feature_progress.h"

namespace cloudcurves::server {

namespace {

class LibraryFeatureBackend : public FeatureBackend {
 public:
  LibraryFeatureBackend(const Cloud& cloud, const KdTree& tree) : cloud_(cloud), tree_(tree) {}

  FeatureResult extract(const FeatureParams& p, const ProgressFn& progress, const std::atomic<bool>& cancelled) override {
    CurvatureOptions estimate;
    estimate.neighbours = p.neighbours;
    estimate.select_angle_deg = p.angle_deg;
    estimate.adaptive_smoothing = p.smoothing_iterations < 0;
    if (p.smoothing_iterations >= 0) estimate.smoothing.iterations = p.smoothing_iterations;
    validate(estimate, "features");
    if (cloud_.size() <= static_cast<std::size_t>(p.neighbours))
      throw Error("features: the cloud has " + std::to_string(cloud_.size()) + " points, fewer than neighbours + 1 = " +
                  std::to_string(p.neighbours + 1));
    StageProgress estimates = estimate_progress(/*with_preparation=*/!pipeline_);
    bool estimated = false;  // false: the estimates were kept from the last job
    const ProgressFn estimate_stage = [&](std::string_view stage, double f) {
      estimated = true;
      report(progress, stage, estimates(stage, f));
    };
    if (!pipeline_) {  // the points' cleaning, seconds at 200k points, with the neighbours' queries
      estimate_stage("preparing", 0);
      pipeline_ = std::make_unique<FeaturePipeline>(cloud_, tree_, FeatureCleaning{}, estimate_stage);
      estimate_stage("preparing", 1);
    }
    pipeline_->field(estimate, estimate_stage);
    {
      auto kappa = std::make_shared<std::vector<float>>(pipeline_->curvature_per_point());
      std::lock_guard<std::mutex> lock(kappa_mutex_);
      kappa_ = std::move(kappa);
    }
    FeatureResult result;
    if (cancelled) return result;
    FeatureLineOptions o;
    if (!p.local_axes) {
      o.axes.clear();
      for (int a = 0; a < 3; ++a)
        if (p.axes[a]) o.axes += static_cast<char>('x' + a);
    }
    o.slice_spacings = p.slice_spacings;
    if (p.min_length_spacings > 0) o.min_line_spacings = p.min_length_spacings;
    if (p.sigma > 0) {
      o.sigma = p.sigma;
    } else {
      // Automatic, scaled by the panel's factor: the slider needs no units.
      const SigmaChoice auto_sigma = pipeline_->automatic_sigma(estimate, o.automatic);
      o.sigma = auto_sigma.sigma * p.sigma_factor;
      result.automatic_sigma = auto_sigma.sigma;
    }
    StageProgress lines = lines_progress(estimated ? kEstimatesShare : 0.0);
    result.lines = pipeline_->extract(estimate, o, [&](std::string_view stage, double f) {
      report(progress, stage, lines(stage, f));
    });
    result.parameters = pipeline_->parameters(estimate, o, result.lines);
    result.sigma = result.lines.report.sigma;
    return result;
  }

  std::shared_ptr<const std::vector<float>> curvature() const override {
    std::lock_guard<std::mutex> lock(kappa_mutex_);
    return kappa_;
  }

 private:
  const Cloud& cloud_;
  const KdTree& tree_;
  std::unique_ptr<FeaturePipeline> pipeline_;
  mutable std::mutex kappa_mutex_;
  std::shared_ptr<const std::vector<float>> kappa_;
};

}  // namespace

FeatureBackendFactory make_feature_backend() {
  return [](const Cloud& cloud, const KdTree& tree) -> std::unique_ptr<FeatureBackend> {
    return std::make_unique<LibraryFeatureBackend>(cloud, tree);
  };
}

}  // namespace cloudcurves::server
