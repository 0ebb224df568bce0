#include <cloudcurves/features/feature_pipeline.h>

#include <cloudcurves/core/error.h>

#include <cmath>
#include <string>

namespace cloudcurves {

namespace {

bool same(const CurvatureOptions& a, const CurvatureOptions& b) {
  const SmoothingOptions &s = a.smoothing, &t = b.smoothing;
  return a.neighbours == b.neighbours && a.adaptive_smoothing == b.adaptive_smoothing && a.select_angle_deg == b.select_angle_deg && s.iterations == t.iterations &&
         s.method == t.method && s.lambda == t.lambda && s.mu == t.mu && s.sigma_ratio == t.sigma_ratio &&
         a.fit_normals == b.fit_normals && a.orientation.method == b.orientation.method &&
         a.orientation.viewpoint == b.orientation.viewpoint && a.fit.min_neighbours == b.fit.min_neighbours &&
         a.fit.min_normal_cos == b.fit.min_normal_cos;
}

}  // namespace

FeaturePipeline::FeaturePipeline(const Cloud& cloud, const KdTree& tree, const FeatureCleaning& cleaning)
    : cloud_(cloud), tree_(tree) {
  if (&tree.cloud() != &cloud) throw Error("FeaturePipeline: the k-d tree was built over another cloud");
  if (cleaning.remove_outliers) validate(cleaning.outliers, "features");
  const std::size_t n = cloud.size();
  const double all_spacing = n >= 2 ? median_spacing(tree) : 0;
  if (!(all_spacing > 0))
    throw Error("features: the cloud has no point spacing (" + std::to_string(n) +
                " points, all at one place?): no lines can be found");
  std::vector<std::uint8_t> drop(n, 0);
  if (cleaning.remove_outliers) drop = find_outliers(tree, all_spacing, cleaning.outliers);
  kept_index_.assign(n, kDropped);
  for (std::uint32_t i = 0; i < n; ++i)
    if (!drop[i]) {
      kept_index_[i] = static_cast<std::uint32_t>(kept_.size());
      kept_.push_back(i);
    }
  if (kept_.size() < 2) throw Error("features: fewer than 2 points are left after leaving out stray points");
  if (kept_.size() == n) {
    spacing_ = all_spacing;
    return;
  }
  // The kept points keep the cloud's (spatial) order, so their tree is as fast.
  kept_cloud_ = std::make_unique<Cloud>();
  kept_cloud_->origin = cloud.origin;
  kept_cloud_->points.reserve(kept_.size());
  for (std::uint32_t i : kept_) kept_cloud_->points.push_back(cloud.points[i]);
  if (cloud.has_normals()) {
    kept_cloud_->normals.reserve(kept_.size());
    for (std::uint32_t i : kept_) kept_cloud_->normals.push_back(cloud.normals[i]);
  }
  kept_tree_ = std::make_unique<KdTree>(*kept_cloud_);
  spacing_ = median_spacing(*kept_tree_);
  if (!(spacing_ > 0)) spacing_ = all_spacing;
}

FeaturePipeline::~FeaturePipeline() = default;

const CurvatureField& FeaturePipeline::field(const CurvatureOptions& options, const ProgressFn& progress) {
  if (!field_ || !field_options_ || !same(*field_options_, options)) {
    field_.reset();
    field_ = estimate_curvature(working_cloud(), working_tree(), options, progress);
    field_options_ = options;
  }
  return *field_;
}

FeatureLines FeaturePipeline::extract(const CurvatureOptions& estimate, const FeatureLineOptions& lines,
                                      const ProgressFn& progress) {
  validate(lines, "features");
  const CurvatureField& f = field(estimate, progress);
  const Cloud& work = working_cloud();
  const FeatureInput input{work.size(), work.points.data(), f.k1.data(), f.k2.data(),
                           f.d1.data(), f.d2.data(), f.kept.spacing.data()};
  FeatureLines result = extract_feature_lines(input, working_tree(), spacing_, lines, progress);
  if (kept_cloud_)
    for (FeatureLine& line : result.lines)
      for (std::uint32_t& p : line.points) p = kept_[p];
  return result;
}

std::vector<float> FeaturePipeline::curvature_per_point() const {
  std::vector<float> out(cloud_.size(), NAN);
  if (!field_) return out;
  for (std::size_t k = 0; k < kept_.size(); ++k) out[kept_[k]] = feature_curvature(field_->k1[k], field_->k2[k]);
  return out;
}

std::vector<Vec3f> FeaturePipeline::normals_per_point() const {
  std::vector<Vec3f> out(cloud_.size(), Vec3f::Constant(NAN));
  if (!field_) return out;
  for (std::size_t k = 0; k < kept_.size(); ++k) out[kept_[k]] = field_->normals[k];
  return out;
}

}  // namespace cloudcurves
