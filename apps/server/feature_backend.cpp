// The feature panel's backend over the library (SPEC B.1-B.8). The per-point estimates are the
// slow part (about 1 s per 200k points) and depend only on M, the angle and the smoothing, so
// they are kept between jobs and recomputed only when those change; sigma, the slices and the
// axes rerun the line extraction alone.
#include <cloudcurves/core/error.h>
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/features/feature_lines.h>

#include <mutex>
#include <optional>

#include "feature_jobs.h"

namespace cloudcurves::server {

namespace {

class LibraryFeatureBackend : public FeatureBackend {
 public:
  LibraryFeatureBackend(const Cloud& cloud, const KdTree& tree) : cloud_(cloud), tree_(tree) {}

  FeatureResult extract(const FeatureParams& p, const ProgressFn& progress, const std::atomic<bool>& cancelled) override {
    CurvatureOptions estimate;
    estimate.neighbours = p.neighbours;
    estimate.select_angle_deg = p.angle_deg;
    estimate.smoothing.iterations = p.smoothing_iterations;
    validate(estimate, "features");
    if (cloud_.size() <= static_cast<std::size_t>(p.neighbours))
      throw Error("features: the cloud has " + std::to_string(cloud_.size()) + " points, fewer than neighbours + 1 = " +
                  std::to_string(p.neighbours + 1));
    const Key key{p.neighbours, p.angle_deg, p.smoothing_iterations};
    if (!field_ || !(key_ == key)) {
      field_.reset();
      if (spacing_ == 0) spacing_ = mean_distinct_spacing(tree_);
      field_ = estimate_curvature(cloud_, tree_, estimate, [&](std::string_view stage, double f) {
        report(progress, stage, 0.8 * f);
      });
      key_ = key;
      auto kappa = std::make_shared<std::vector<float>>(cloud_.size());
      for (std::size_t i = 0; i < cloud_.size(); ++i) (*kappa)[i] = feature_curvature(field_->k1[i], field_->k2[i]);
      std::lock_guard<std::mutex> lock(kappa_mutex_);
      kappa_ = std::move(kappa);
    }
    FeatureResult result;
    if (cancelled) return result;
    FeatureLineOptions o;
    o.axes.clear();
    for (int a = 0; a < 3; ++a)
      if (p.axes[a]) o.axes += static_cast<char>('x' + a);
    o.slice_spacings = p.slice_spacings;
    if (p.min_length_spacings > 0) o.min_line_spacings = p.min_length_spacings;
    const FeatureInput input{cloud_.size(), cloud_.points.data(), field_->k1.data(), field_->k2.data(),
                             field_->d1.data(), field_->d2.data(), field_->kept.spacing.data()};
    if (p.sigma > 0) {
      o.sigma = p.sigma;
    } else {
      // Automatic, scaled by the panel's factor: the slider needs no units.
      const SigmaChoice auto_sigma = automatic_sigma(input, bounding_box(cloud_).diagonal(), o.automatic);
      o.sigma = auto_sigma.sigma * p.sigma_factor;
      result.automatic_sigma = auto_sigma.sigma;
    }
    const FeatureLines lines = extract_feature_lines(input, tree_, spacing_, o, [&](std::string_view stage, double f) {
      report(progress, stage, 0.8 + 0.2 * f);
    });
    result.sigma = lines.report.sigma;
    for (const auto& l : lines.lines) {
      server::FeatureLine out;
      out.kind = to_string(l.type);
      out.sharp = l.sharp;
      out.strength = l.mean_curvature;
      for (const Vec3d& q : l.polyline) out.points.push_back(cloud_.origin + q);
      if (out.points.size() >= 2) result.lines.push_back(std::move(out));
    }
    return result;
  }

  std::shared_ptr<const std::vector<float>> curvature() const override {
    std::lock_guard<std::mutex> lock(kappa_mutex_);
    return kappa_;
  }

 private:
  struct Key {
    int neighbours = 0;
    double angle = 0;
    int smoothing = 0;
    bool operator==(const Key& k) const { return neighbours == k.neighbours && angle == k.angle && smoothing == k.smoothing; }
  };
  const Cloud& cloud_;
  const KdTree& tree_;
  double spacing_ = 0;
  Key key_;
  std::optional<CurvatureField> field_;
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
