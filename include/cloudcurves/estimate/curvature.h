#pragma once
// Per-point estimation for feature lines (method.md B.1-B.4) in one call: neighbours, PCA normals,
// the neighbours on the point's own sheet, angle-criterion selection, smoothing, normals again,
// orientation, cubic fit. Each stage is also a function of its own (neighbours.h ... cubic_fit.h);
// estimate_curvature calls exactly those, in this order, so its result equals theirs.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/progress.h>
#include <cloudcurves/estimate/cubic_fit.h>
#include <cloudcurves/estimate/neighbours.h>
#include <cloudcurves/estimate/noise.h>
#include <cloudcurves/estimate/normals.h>
#include <cloudcurves/estimate/orientation.h>
#include <cloudcurves/estimate/selection.h>
#include <cloudcurves/estimate/smoothing.h>
#include <cloudcurves/index/kdtree.h>

#include <cstddef>
#include <vector>

namespace cloudcurves {

struct CurvatureOptions {
  int neighbours = 30;              // M of method.md B.1: nearest neighbours for normals and selection;
                                    // >= 3 (the cubic fit needs 3 kept neighbours)
  double select_angle_deg = 35;     // alpha of method.md B.2; 0 keeps all M neighbours
  bool own_sheet = true;            // keep_own_sheet (sheets.h): the estimates leave out the
                                    // neighbours on another sheet (the far face of a thin wall);
                                    // false: all M, as the paper
  SmoothingOptions smoothing;       // method.md B.3: 5 Gaussian iterations, lambda 0.5
  bool adaptive_smoothing = true;   // iterations from the scan's noise (smoothing_for_noise of
                                    // noise_ratio: 0 on a clean scan, 5 on a noisy one) instead of
                                    // smoothing.iterations; false: smoothing.iterations as given
  NormalMethod fit_normals = NormalMethod::quadric;  // normals on the smoothed cloud, for the
                                    // orientation and the fit. quadric: refine_normals of the first
                                    // PCA normals; pca: PCA again (method.md B.1 as written, but the
                                    // cubic fit is far off with PCA normals: docs/curvature.md)
  OrientationOptions orientation;   // method.md B.1: visibility by default (see orientation.h)
  CubicFitOptions fit;              // method.md B.4
  double spacing = 0;               // the cloud's median spacing (median_spacing), which the noise
                                    // ratio is measured in, when the caller knows it; 0: measured
};

// Wall seconds of each stage. The curvature stage is neighbours + normals + selection
// + renormals + fit; smoothing and orientation are listed apart.
struct StageSeconds {
  double neighbours = 0, normals = 0, selection = 0, smoothing = 0, renormals = 0, orientation = 0, fit = 0;
  double curvature() const { return neighbours + normals + selection + renormals + fit; }
  double total() const { return curvature() + smoothing + orientation; }
};

// Everything per point, in the cloud's (spatial) order; positions in the cloud's local frame.
struct CurvatureField {
  std::vector<Vec3f> normals;    // unit, oriented out of the object; of the smoothed cloud (the
                                 // ones the fit used); NaN where status is degenerate_normal
  std::vector<float> k1, k2;     // principal curvatures, 1/length, k1 >= k2, convex positive;
                                 // NaN where status is not ok
  std::vector<Vec3f> d1, d2;     // unit principal directions (d1 x d2 = normal); NaN where not ok
  std::vector<PointStatus> status;
  KeptNeighbours kept;           // angle-criterion neighbours (CSR) and s_p (kept.spacing)
  std::vector<Vec3f> smoothed;   // smoothed positions the curvature was estimated on (equal to
                                 // the cloud's points when smoothing is off)
  double noise_ratio = 0;        // noise_ratio of the cloud (computed with adaptive smoothing)
  int smoothing_iterations = 0;  // the iterations used
  std::size_t sheet_cuts = 0;    // points whose neighbours on another sheet were left out
  std::size_t components = 0;    // orientation: connected components of the neighbour graph
  std::size_t ambiguous_components = 0;
  StageSeconds seconds;
  std::size_t size() const { return status.size(); }
  std::size_t count(PointStatus s) const;
};

// Throws Error naming `function` and the field for any bad option (neighbours < 3, an angle
// outside [0, 180), see also validate(SmoothingOptions) and validate(CubicFitOptions)).
void validate(const CurvatureOptions& options, const char* function);

// Runs method.md B.1-B.4 on `cloud` with its k-d tree (built over this very cloud; index_cloud's
// spatial order makes it about 3x faster). Curvature is estimated on the smoothed cloud and
// reported per point of the cloud (same indices). Stages run in parallel except the orientation's
// traversal; the result does not depend on the thread count. Progress stages: "neighbours",
// "normals", "selection", "smoothing", "renormals", "orientation", "curvature".
// Throws Error for bad options, a tree over another cloud, fewer than neighbours + 1 points, or
// input_normals orientation on a cloud without normals. Per-point failures are data (status).
CurvatureField estimate_curvature(const Cloud& cloud, const KdTree& tree, const CurvatureOptions& options = {},
                                  const ProgressFn& progress = {});
// The same with the neighbour table found already (find_neighbours over `tree`, at least
// options.neighbours per row; the first options.neighbours of each row are used), which it takes
// over and frees when done with it. Throws Error also for a table of another size or with too
// few neighbours.
CurvatureField estimate_curvature(const Cloud& cloud, const KdTree& tree, const CurvatureOptions& options,
                                  NeighbourIndices neighbours, const ProgressFn& progress = {});

}  // namespace cloudcurves
