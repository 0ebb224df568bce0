#include <cloudcurves/features/feature_pipeline.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>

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
    : cloud_(cloud) {
  if (&tree.cloud() != &cloud) throw Error("FeaturePipeline: the k-d tree was built over another cloud");
  if (cleaning.remove_outliers) validate(cleaning.outliers, "features");
  const std::size_t n = cloud.size();
  const double all_spacing = n >= 2 ? median_spacing(tree) : 0;
  if (!(all_spacing > 0))
    throw Error("features: the cloud has no point spacing (" + std::to_string(n) +
                " points, all at one place?): no lines can be found");
  std::vector<std::uint8_t> drop(n, 0);
  if (cleaning.remove_outliers) drop = find_outliers(tree, all_spacing, cleaning.outliers);
  const Cloud* source = &cloud;
  Cloud moved;
  if (cleaning.denoise) {
    if (!(cleaning.noise_sigma >= 0) || !std::isfinite(cleaning.noise_sigma))
      throw Error("features: noise_sigma=" + format_number(cleaning.noise_sigma) + " must be >= 0 and finite");
    if (!(cleaning.denoise_min_spacings >= 0) || !std::isfinite(cleaning.denoise_min_spacings))
      throw Error("features: denoise_min_spacings=" + format_number(cleaning.denoise_min_spacings) +
                  " must be >= 0 and finite");
    if (cleaning.noise_sigma > 0) {
      noise_.sigma = cleaning.noise_sigma;
    } else {
      noise_ = noise_sigma(tree, all_spacing, drop);
    }
    if (noise_.sigma > cleaning.denoise_min_spacings * all_spacing) {
      DenoiseOptions denoising = cleaning.denoising;
      denoising.sigma = noise_.sigma;
      denoising.min_radius = cleaning.denoise_min_radius_spacings * all_spacing;
      moved.points = denoise_on_planes(tree, denoising, drop);
      source = &moved;
      denoised_ = true;
    }
  }
  std::vector<std::uint32_t> sorted;
  for (std::uint32_t i = 0; i < n; ++i)
    if (!drop[i]) sorted.push_back(i);
  dropped_ = n - sorted.size();
  if (sorted.size() < 2) throw Error("features: fewer than 2 points are left after leaving out stray points");
  // The working cloud holds the kept points in an order of their own, sorted by position and
  // then indexed, so that the lines depend on the points alone: not on their order in the file,
  // nor on how a stray point reshaped the caller's tree.
  std::stable_sort(sorted.begin(), sorted.end(), [&](std::uint32_t a, std::uint32_t b) {
    const Vec3f &p = cloud.points[a], &q = cloud.points[b];
    return p.x() != q.x() ? p.x() < q.x() : p.y() != q.y() ? p.y() < q.y() : p.z() < q.z();
  });
  work_.origin = cloud.origin;
  work_.points.reserve(sorted.size());
  for (std::uint32_t i : sorted) work_.points.push_back(source->points[i]);
  if (cloud.has_normals()) {
    work_.normals.reserve(sorted.size());
    for (std::uint32_t i : sorted) work_.normals.push_back(cloud.normals[i]);
  }
  work_tree_ = std::make_unique<KdTree>(index_cloud(work_));
  kept_.resize(work_.size());
  for (std::size_t w = 0; w < work_.size(); ++w) kept_[w] = sorted[work_.input_order[w]];
  work_.input_order.clear();  // the map back is kept_
  // The same points give the same spacing; only dropping or moving some can change it.
  spacing_ = dropped_ == 0 && !denoised_ ? all_spacing : median_spacing(*work_tree_);
  if (!(spacing_ > 0)) spacing_ = all_spacing;
}

FeaturePipeline::~FeaturePipeline() = default;

const CurvatureField& FeaturePipeline::field(const CurvatureOptions& options, const ProgressFn& progress) {
  if (!field_ || !field_options_ || !same(*field_options_, options)) {
    field_.reset();
    field_ = estimate_curvature(work_, *work_tree_, options, progress);
    field_options_ = options;
  }
  return *field_;
}

SigmaChoice FeaturePipeline::automatic_sigma(const CurvatureOptions& estimate, const AutomaticSigmaOptions& options) {
  const CurvatureField& f = field(estimate);
  const FeatureInput input{work_.size(), work_.points.data(), f.k1.data(), f.k2.data(),
                           f.d1.data(), f.d2.data(), f.kept.spacing.data()};
  return cloudcurves::automatic_sigma(input, spacing_, options);
}

FeatureLines FeaturePipeline::extract(const CurvatureOptions& estimate, const FeatureLineOptions& lines,
                                      const ProgressFn& progress) {
  validate(lines, "features");
  const CurvatureField& f = field(estimate, progress);
  const FeatureInput input{work_.size(), work_.points.data(), f.k1.data(), f.k2.data(),
                           f.d1.data(), f.d2.data(), f.kept.spacing.data()};
  FeatureLines result = extract_feature_lines(input, *work_tree_, spacing_, lines, progress);
  for (FeatureLine& line : result.lines)
    for (std::uint32_t& p : line.points) p = kept_[p];
  return result;
}

FeatureParameters FeaturePipeline::parameters(const CurvatureOptions& estimate, const FeatureLineOptions& lines,
                                              const FeatureLines& result) {
  const CurvatureField& f = field(estimate);
  FeatureParameters p;
  p.neighbours = estimate.neighbours;
  p.select_angle_deg = estimate.select_angle_deg;
  p.smoothing_iterations = f.smoothing_iterations;
  p.smoothing_adaptive = estimate.adaptive_smoothing;
  p.noise_ratio = f.noise_ratio;
  p.sigma = result.report.sigma;
  p.sigma_automatic = result.report.automatic_sigma;
  p.prominence = lines.prominence;
  p.outliers_removed = dropped_;
  p.noise_sigma = noise_.sigma;
  p.denoised = denoised_;
  p.axes = lines.axes;
  p.slice = result.report.slice;
  p.slice_spacings = lines.slice_spacings;
  p.max_axis_angle_deg = lines.max_axis_angle_deg;
  p.sharp = result.report.sharp;
  p.close_open_ends = lines.close_open_ends;
  p.junctions = lines.junctions;
  return p;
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
