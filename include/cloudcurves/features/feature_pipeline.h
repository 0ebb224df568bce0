#pragma once
// Feature lines from a cloud, end to end (method.md B.1-B.8): stray points left out, the spacing, the
// per-point estimates and the lines. The front ends (CLI, server, benches) call this and only
// parse, call and print. The estimates are the slow part and depend only on the
// CurvatureOptions, so the pipeline keeps them while those stay the same.
#include <cloudcurves/core/progress.h>
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/estimate/denoise.h>
#include <cloudcurves/estimate/outliers.h>
#include <cloudcurves/features/feature_lines.h>
#include <cloudcurves/features/feature_points.h>
#include <cloudcurves/index/kdtree.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace cloudcurves {

struct FeatureCleaning {
  bool remove_outliers = true;  // leave out stray points (find_outliers) before anything else
  OutlierOptions outliers;
  bool denoise = true;          // measure the noise of the kept points (noise_sigma) and, where
  double denoise_min_spacings = 0.25;  // it is above this x spacing, move each point onto its
                                       // face's plane first (denoise_on_planes)
  double noise_sigma = 0;       // the noise, cloud units; 0: measured
  double denoise_min_radius_spacings = 6;  // the denoising disc: at least this x spacing
  DenoiseOptions denoising;     // its sigma is the noise above
};

// What a run used, as lines.json's "parameters" records it (feature_export.h writes it): the
// options asked for and the values the pipeline chose (spacing-derived slice, automatic sigma,
// smoothing from the noise, stray points left out). Every front end takes it from
// FeaturePipeline::parameters, so their lines.json files agree.
struct FeatureParameters {
  std::string cloud;  // the cloud as the caller names it (a path, a file name)
  int neighbours = 0;
  bool own_sheet = true;       // estimates on the point's own sheet (estimate/sheets.h)
  std::size_t sheet_cuts = 0;  // points whose neighbours on another sheet were left out
  double select_angle_deg = 0;
  int smoothing_iterations = 0;
  bool smoothing_adaptive = false;
  double noise_ratio = 0;
  double sigma = 0;
  bool sigma_automatic = false;
  bool prominence = true;  // "strength": prominence or curvature
  double ring_inner = 0, ring_outer = 0;  // the prominence's surroundings used, cloud units
  std::size_t outliers_removed = 0;
  double noise_sigma = 0;
  bool denoised = false;
  std::string axes;
  double slice = 0;
  double slice_spacings = 0;
  double max_axis_angle_deg = 0;
  double sharp = 0;            // the K(l) threshold (the paper's rule; for lines without a turn)
  double sharp_turn_deg = 0;   // the turn rule's threshold
  bool sharp_by_turn = true;   // false: the paper's K(l) rule (FeatureLineOptions::sharp > 0)
  bool close_open_ends = true;
  JunctionRule junctions = JunctionRule::continue_;
  // The local mode's stages beyond the paper (features.md, stages 3, 5, 5b and 6), as run.
  bool place_on_crease = true;
  bool trim_off_crease = true;
  bool split_lands = true;
  double duplicate_spacings = 0;  // 0: copies kept
  double face_turn_sigmas = 0;    // 0: flat lines kept
  bool drop_open_borders = true;
};

class FeaturePipeline {
 public:
  // `cloud` and `tree` (built over it) must outlive the pipeline and stay unchanged: when no
  // point is left out or moved, the estimates run on them. Finds the stray points, the median
  // spacing of the rest and their noise, and denoises them where the noise asks for it. The
  // stray test's neighbour queries are the estimates' too (progress stage "neighbours"). Throws
  // Error for a tree over another cloud, a cloud of fewer than 2 distinct points, or bad options.
  FeaturePipeline(const Cloud& cloud, const KdTree& tree, const FeatureCleaning& cleaning = {},
                  const ProgressFn& progress = {});
  ~FeaturePipeline();
  FeaturePipeline(const FeaturePipeline&) = delete;
  FeaturePipeline& operator=(const FeaturePipeline&) = delete;

  const Cloud& cloud() const { return cloud_; }
  double spacing() const { return spacing_; }    // median spacing of the kept points
  std::size_t outliers() const { return dropped_; }
  const NoiseSigma& noise() const { return noise_; }  // sigma 0 with cleaning.denoise off
  bool denoised() const { return denoised_; }

  // The kept points as the estimates see them, with the map back to cloud() indices: cloud()
  // itself when no point was left out or moved; otherwise a copy of the kept points (moved onto
  // their planes when denoised) in its own tree's order, whose input_order is the canonical one
  // (by distance from their centroid), so that its samples depend neither on the input's order
  // nor on the pose.
  const Cloud& working_cloud() const { return *estimated_cloud_; }
  const std::vector<std::uint32_t>& kept_to_cloud() const { return kept_; }

  // The estimates of the working cloud's points, computed on first use and again only when
  // `options` differ from the last call's.
  const CurvatureField& field(const CurvatureOptions& options, const ProgressFn& progress = {});

  // The automatic threshold (automatic_sigma of feature_points.h) over the working cloud's
  // estimates for `estimate`, without extracting lines: for a front end that scales it.
  SigmaChoice automatic_sigma(const CurvatureOptions& estimate, const AutomaticSigmaOptions& options = {});

  // The lines; their point indices refer to cloud(). Progress: the estimate's stages (when they
  // run), then the lines'.
  FeatureLines extract(const CurvatureOptions& estimate, const FeatureLineOptions& lines,
                       const ProgressFn& progress = {});

  // The parameters of a run: `estimate` and `lines` as passed to extract(), `result` what it
  // returned (its report holds the sigma, slice and sharp threshold used).
  FeatureParameters parameters(const CurvatureOptions& estimate, const FeatureLineOptions& lines,
                               const FeatureLines& result);

  // Per point of cloud(), from the last field: kappa (feature_curvature; NaN for stray points and
  // failed estimates) and the oriented normals (NaN likewise).
  std::vector<float> curvature_per_point() const;
  std::vector<Vec3f> normals_per_point() const;

 private:
  FeatureLineOptions with_noise_ring(const FeatureLineOptions& lines) const;
  const Cloud& cloud_;
  Cloud work_;                             // the kept points in their tree's order
  std::unique_ptr<KdTree> work_tree_;
  const Cloud* estimated_cloud_ = nullptr;  // work_ and its tree, or the caller's cloud and tree
  const KdTree* estimated_tree_ = nullptr;  // when no point was left out or moved
  std::vector<std::uint32_t> kept_;        // working index -> cloud index
  std::vector<std::uint32_t> canonical_;   // canonical rank -> cloud index (see extract)
  std::vector<std::uint32_t> work_of_rank_;  // canonical rank -> working index
  Cloud canonical_cloud_;                  // the working points in canonical order, and their tree
  std::vector<Vec3f> canonical_scanned_;   // where they were scanned, when denoised
  std::unique_ptr<KdTree> canonical_tree_;
  std::size_t dropped_ = 0;
  double spacing_ = 0;
  double estimate_spacing_ = 0;  // the estimated cloud's median spacing, unrounded
  double extent_ = 0;            // the kept points' extent (a chord), for rounding lengths
  NoiseSigma noise_;
  bool denoised_ = false;
  NeighbourIndices shared_neighbours_;  // the working points' neighbours, found with the stray
                                        // test's; taken by the first estimate (empty: none)
  std::optional<CurvatureOptions> field_options_;
  std::optional<CurvatureField> field_;
};

}  // namespace cloudcurves
