#include <cloudcurves/features/feature_pipeline.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>
#include <cloudcurves/core/octave_steps.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace cloudcurves {

namespace {

// The kept points (cloud indices) by distance from their centroid, nearest first; equal
// distances (copies of a point, symmetric samplings) in input order. Rotating, moving or scaling the cloud, or
// reading its points in another order, gives the same order, where any order following the
// world axes (a sort by x, a k-d tree's leaves) changes with the pose.
std::vector<std::uint32_t> canonical_order(const Cloud& cloud, const std::vector<std::uint8_t>& drop) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::size_t count = 0;
  for (std::uint32_t i = 0; i < cloud.size(); ++i)
    if (!drop[i]) {
      centre += cloud.points[i].cast<double>();
      ++count;
    }
  if (count == 0) return {};
  centre /= static_cast<double>(count);
  // (distance, position in the input, stored index): ties in distance go by the input's order,
  // which the tree's reordering does not change.
  const bool read_order = !cloud.input_order.empty();
  std::vector<std::pair<std::pair<double, std::uint32_t>, std::uint32_t>> keyed;
  keyed.reserve(count);
  for (std::uint32_t i = 0; i < cloud.size(); ++i)
    if (!drop[i])
      keyed.push_back({{(cloud.points[i].cast<double>() - centre).squaredNorm(), read_order ? cloud.input_order[i] : i}, i});
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> out(count);
  for (std::size_t r = 0; r < count; ++r) out[r] = keyed[r].second;
  return out;
}

// The cloud's extent: the length of a chord between two of its points, each the farthest from
// the other as far as a few rounds of "farthest from the last" find. A distance between two
// points, so rotating, moving or scaling the cloud moves it only by rounding, and adding points
// changes it only if one of them becomes an extreme.
double extent(const Cloud& cloud, const std::vector<std::uint32_t>& points) {
  auto farthest = [&](const Vec3f& from) {
    std::uint32_t best = points.front();
    float best_d2 = -1;
    for (std::uint32_t i : points) {
      const float d2 = (cloud.points[i] - from).squaredNorm();
      if (d2 > best_d2 || (d2 == best_d2 && i < best)) {
        best_d2 = d2;
        best = i;
      }
    }
    return std::make_pair(best, best_d2);
  };
  std::uint32_t a = farthest(cloud.points[points.front()]).first;
  float length2 = 0;
  for (int round = 0; round < 8; ++round) {
    const auto [b, d2] = farthest(cloud.points[a]);
    if (!(d2 > length2)) break;
    length2 = d2;
    a = b;
  }
  return std::sqrt(static_cast<double>(length2));
}

// A length measured from the cloud (the spacing, the noise), rounded in octave steps of its ratio
// to the extent (core/octave_steps.h). Every length of the lines is a multiple of the spacing,
// and each is a threshold somewhere (a radius, a slice): a few stray points left in move the
// median spacing by about 2e-4, which, unrounded, moved every radius and tipped choices all over
// the cloud; rounded, it almost never changes, and it still scales with the cloud.
double in_steps(double length, double extent) {
  if (!(extent > 0) || !(length > 0)) return length;
  return extent * in_octave_steps(length / extent);
}

bool same(const CurvatureOptions& a, const CurvatureOptions& b) {
  const SmoothingOptions &s = a.smoothing, &t = b.smoothing;
  return a.neighbours == b.neighbours && a.adaptive_smoothing == b.adaptive_smoothing && a.select_angle_deg == b.select_angle_deg && s.iterations == t.iterations &&
         s.method == t.method && s.lambda == t.lambda && s.mu == t.mu && s.sigma_ratio == t.sigma_ratio &&
         a.fit_normals == b.fit_normals && a.orientation.method == b.orientation.method &&
         a.orientation.viewpoint == b.orientation.viewpoint && a.fit.min_neighbours == b.fit.min_neighbours &&
         a.fit.min_normal_cos == b.fit.min_normal_cos && a.spacing == b.spacing && a.own_sheet == b.own_sheet;
}

}  // namespace

FeaturePipeline::FeaturePipeline(const Cloud& cloud, const KdTree& tree, const FeatureCleaning& cleaning,
                                 const ProgressFn& progress)
    : cloud_(cloud) {
  if (&tree.cloud() != &cloud) throw Error("FeaturePipeline: the k-d tree was built over another cloud");
  if (cleaning.remove_outliers) validate(cleaning.outliers, "features");
  const std::size_t n = cloud.size();
  // The spacing of all points comes with the stray-point test's neighbours, and so do the
  // estimates' (as many as they take by default): one pass of queries for both, where the
  // estimates run on these points.
  std::vector<std::uint8_t> drop(n, 0);
  double all_spacing = 0;
  NeighbourIndices shared;
  if (cleaning.remove_outliers && n >= 2) {
    const auto k = static_cast<std::size_t>(std::max(CurvatureOptions{}.neighbours, cleaning.outliers.neighbours));
    if (n > k) shared = find_neighbours(tree, k, progress);
    StrayPoints stray = shared.k > 0 ? find_stray_points(tree, shared, cleaning.outliers)
                                     : find_stray_points(tree, cleaning.outliers);
    drop = std::move(stray.outlier);
    all_spacing = stray.spacing;
  } else if (n >= 2) {
    all_spacing = median_spacing(tree);
  }
  if (!(all_spacing > 0))
    throw Error("features: the cloud has no point spacing (" + std::to_string(n) +
                " points, all at one place?): no lines can be found");
  canonical_ = canonical_order(cloud, drop);
  extent_ = canonical_.empty() ? 0 : extent(cloud, canonical_);
  dropped_ = n - canonical_.size();
  if (canonical_.size() < 2) throw Error("features: fewer than 2 points are left after leaving out stray points");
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
      noise_ = noise_sigma(tree, all_spacing, drop, canonical_);
      // In steps too: the rounding of a rotated cloud's coordinates moved it by about 3e-4, which
      // moved every denoised point a little and tipped crest choices all over a noisy cloud.
      noise_.sigma = in_steps(noise_.sigma, extent_);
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
  if (dropped_ == 0 && !denoised_) {
    // Nothing left out or moved: the estimates run on the caller's cloud and tree.
    estimated_cloud_ = &cloud;
    estimated_tree_ = &tree;
    kept_.resize(n);
    std::iota(kept_.begin(), kept_.end(), 0u);
    work_of_rank_ = canonical_;
    estimate_spacing_ = all_spacing;
    spacing_ = in_steps(all_spacing, extent_);
    shared_neighbours_ = std::move(shared);
    return;
  }
  // The working cloud is stored in its tree's order, for speed; its input order is the canonical
  // one, so that its strided samples are canonical too.
  work_.origin = cloud.origin;
  work_.points.reserve(canonical_.size());
  for (std::uint32_t i : canonical_) work_.points.push_back(source->points[i]);
  if (cloud.has_normals()) {
    work_.normals.reserve(canonical_.size());
    for (std::uint32_t i : canonical_) work_.normals.push_back(cloud.normals[i]);
  }
  work_tree_ = std::make_unique<KdTree>(index_cloud(work_));
  estimated_cloud_ = &work_;
  estimated_tree_ = work_tree_.get();
  kept_.resize(work_.size());
  work_of_rank_.resize(work_.size());
  for (std::size_t w = 0; w < work_.size(); ++w) {
    kept_[w] = canonical_[work_.input_order[w]];
    work_of_rank_[work_.input_order[w]] = static_cast<std::uint32_t>(w);
  }
  if (!denoised_ && shared.k > 0 && kept_.size() > shared.k)
    shared_neighbours_ = neighbours_of_kept(shared, *work_tree_, kept_);
  estimate_spacing_ = median_spacing(*work_tree_);
  if (!(estimate_spacing_ > 0)) estimate_spacing_ = all_spacing;
  spacing_ = in_steps(estimate_spacing_, extent_);
}

FeaturePipeline::~FeaturePipeline() = default;

const CurvatureField& FeaturePipeline::field(const CurvatureOptions& options, const ProgressFn& progress) {
  if (!field_ || !field_options_ || !same(*field_options_, options)) {
    field_.reset();
    CurvatureOptions known = options;
    if (!(known.spacing > 0)) known.spacing = estimate_spacing_;  // measured already
    if (shared_neighbours_.k >= static_cast<std::size_t>(known.neighbours))
      field_ = estimate_curvature(*estimated_cloud_, *estimated_tree_, known, std::move(shared_neighbours_), progress);
    else
      field_ = estimate_curvature(*estimated_cloud_, *estimated_tree_, known, progress);
    shared_neighbours_ = NeighbourIndices{};
    field_options_ = options;
  }
  return *field_;
}

SigmaChoice FeaturePipeline::automatic_sigma(const CurvatureOptions& estimate, const AutomaticSigmaOptions& options) {
  const CurvatureField& f = field(estimate);
  const FeatureInput input{estimated_cloud_->size(), estimated_cloud_->points.data(), f.k1.data(), f.k2.data(),
                           f.d1.data(), f.d2.data(), f.kept.spacing.data()};
  return cloudcurves::automatic_sigma(input, spacing_, options);
}

FeatureLineOptions FeaturePipeline::with_noise_ring(const FeatureLineOptions& lines) const {
  // Under noise the estimates see a crease over a band that grows with the noise (the denoising
  // plane, the smoothing), not with the spacing: the surroundings it is compared with start
  // beyond that band. Ring distances are in units of max(spacing, noise).
  FeatureLineOptions out = lines;
  const double scale = denoised_ && spacing_ > 0 ? std::max(1.0, noise_.sigma / spacing_) : 1.0;
  out.ring.inner_spacings *= scale;
  out.ring.outer_spacings = std::min(50.0, out.ring.outer_spacings * scale);
  if (!(out.ring.outer_spacings > out.ring.inner_spacings)) out.ring = lines.ring;
  if (denoised_) out.noise = noise_.sigma;
  return out;
}

FeatureLines FeaturePipeline::extract(const CurvatureOptions& estimate, const FeatureLineOptions& lines,
                                      const ProgressFn& progress) {
  validate(lines, "features");
  const CurvatureField& f = field(estimate, progress);
  // The lines are grown over the points in canonical order, with a tree of their own: every
  // choice the growing and cleaning make between equals (which crest point, which edge of a
  // short cycle, which end is extended first) goes by index, so it must be an index that does
  // not follow the pose.
  const Cloud& work = *estimated_cloud_;
  const std::size_t m = work.size();
  if (!canonical_tree_) {
    canonical_cloud_.origin = work.origin;
    canonical_cloud_.points.resize(m);
    for (std::size_t r = 0; r < m; ++r) canonical_cloud_.points[r] = work.points[work_of_rank_[r]];
    canonical_tree_ = std::make_unique<KdTree>(canonical_cloud_);
  }
  std::vector<float> k1(m), k2(m), reach(m);
  std::vector<Vec3f> d1(m), d2(m);
  for (std::size_t r = 0; r < m; ++r) {
    const std::uint32_t w = work_of_rank_[r];
    k1[r] = f.k1[w];
    k2[r] = f.k2[w];
    d1[r] = f.d1[w];
    d2[r] = f.d2[w];
    reach[r] = f.kept.spacing[w];
  }
  // Where the points were denoised, the land split reads them as scanned too.
  if (denoised_ && canonical_scanned_.empty()) {
    canonical_scanned_.resize(m);
    for (std::size_t r = 0; r < m; ++r) canonical_scanned_[r] = cloud_.points[canonical_[r]];
  }
  FeatureInput input{m, canonical_cloud_.points.data(), k1.data(), k2.data(), d1.data(), d2.data(), reach.data()};
  if (denoised_) input.scanned = canonical_scanned_.data();
  FeatureLines result = extract_feature_lines(input, *canonical_tree_, spacing_, with_noise_ring(lines), progress);
  for (FeatureLine& line : result.lines)
    for (std::uint32_t& p : line.points) p = canonical_[p];
  return result;
}

FeatureParameters FeaturePipeline::parameters(const CurvatureOptions& estimate, const FeatureLineOptions& lines,
                                              const FeatureLines& result) {
  const CurvatureField& f = field(estimate);
  FeatureParameters p;
  p.neighbours = estimate.neighbours;
  p.own_sheet = estimate.own_sheet;
  p.sheet_cuts = f.sheet_cuts;
  p.select_angle_deg = estimate.select_angle_deg;
  p.smoothing_iterations = f.smoothing_iterations;
  p.smoothing_adaptive = estimate.adaptive_smoothing;
  p.noise_ratio = f.noise_ratio;
  p.sigma = result.report.sigma;
  p.sigma_automatic = result.report.automatic_sigma;
  p.prominence = lines.prominence;
  const FeatureLineOptions used = with_noise_ring(lines);
  p.ring_inner = used.ring.inner_spacings * spacing_;
  p.ring_outer = used.ring.outer_spacings * spacing_;
  p.outliers_removed = dropped_;
  p.noise_sigma = noise_.sigma;
  p.denoised = denoised_;
  p.axes = lines.axes;
  p.slice = result.report.slice;
  p.slice_spacings = lines.slice_spacings;
  p.max_axis_angle_deg = lines.max_axis_angle_deg;
  p.sharp = result.report.sharp;
  p.sharp_turn_deg = lines.sharp_turn_deg;
  p.sharp_by_turn = !(lines.sharp > 0);
  p.close_open_ends = lines.close_open_ends;
  p.junctions = lines.junctions;
  const bool local = lines.axes == "local";
  p.place_on_crease = local && lines.place_on_crease;
  p.trim_off_crease = p.place_on_crease && lines.trim_off_crease;
  p.split_lands = local && lines.split_lands;
  p.duplicate_spacings = local ? lines.duplicate_spacings : 0;
  p.face_turn_sigmas = p.place_on_crease ? lines.face_turn_sigmas : 0;
  p.drop_open_borders = local && lines.drop_open_borders;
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
