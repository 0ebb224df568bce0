#include <cloudcurves/estimate/curvature.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/input_order.h>
#include <cloudcurves/core/format.h>
#include <cloudcurves/estimate/neighbours.h>
#include <cloudcurves/estimate/normals.h>
#include <cloudcurves/estimate/sheets.h>

#include <chrono>
#include <cmath>
#include <string>


namespace cloudcurves {

namespace {

class Stopwatch {
 public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

std::size_t CurvatureField::count(PointStatus s) const {
  std::size_t c = 0;
  for (PointStatus x : status) c += x == s;
  return c;
}

void validate(const CurvatureOptions& o, const char* function) {
  const std::string f = function;
  if (o.neighbours < 3)
    throw Error(f + ": neighbours=" + std::to_string(o.neighbours) + " is below 3 (the cubic fit needs 3 kept neighbours)");
  if (!(o.select_angle_deg >= 0 && o.select_angle_deg < 180))
    throw Error(f + ": select_angle_deg=" + format_number(o.select_angle_deg) + " is outside [0, 180)");
  validate(o.smoothing, function);
  validate(o.fit, function);
  if (!(o.spacing >= 0) || !std::isfinite(o.spacing))
    throw Error(f + ": spacing=" + format_number(o.spacing) + " must be >= 0 and finite (0: measured)");
  if (o.orientation.method == OrientationMethod::viewpoint && !o.orientation.viewpoint.allFinite())
    throw Error(f + ": the orientation viewpoint is not finite");
}

namespace {

std::size_t checked_neighbours(const Cloud& cloud, const KdTree& tree, const CurvatureOptions& options) {
  validate(options, "estimate_curvature");
  if (&tree.cloud() != &cloud) throw Error("estimate_curvature: the k-d tree was built over another cloud");
  const std::size_t n = cloud.size();
  const auto m = static_cast<std::size_t>(options.neighbours);
  if (m + 1 > n)
    throw Error("estimate_curvature: neighbours=" + std::to_string(m) + " needs at least " + std::to_string(m + 1) +
                " points, the cloud has " + std::to_string(n));
  if (options.orientation.method == OrientationMethod::input_normals && cloud.normals.size() != n)
    throw Error("estimate_curvature: orientation by input normals, but the cloud has no normals");
  return m;
}

CurvatureField estimate(const Cloud& cloud, const KdTree& tree, const CurvatureOptions& options,
                        NeighbourIndices neighbours, double neighbour_seconds, const ProgressFn& progress) {
  CurvatureField out;
  Stopwatch clock;
  const std::vector<Vec3f>& points = cloud.points;
  out.seconds.neighbours = neighbour_seconds;
  out.normals = estimate_normals(points, neighbours, NormalMethod::pca, progress);
  if (options.own_sheet) out.sheet_cuts = keep_own_sheet(points, out.normals, neighbours, progress);
  out.seconds.normals = clock.lap();
  out.kept = select_neighbours(points, out.normals, neighbours, options.select_angle_deg, progress);
  out.seconds.selection = clock.lap();
  SmoothingOptions smoothing = options.smoothing;
  if (options.adaptive_smoothing) {
    const double spacing = options.spacing > 0 ? options.spacing : median_spacing(tree);
    out.noise_ratio = spacing > 0 ? noise_ratio(points, neighbours, spacing, in_input_order(cloud)) : 0;
    smoothing.iterations = smoothing_for_noise(out.noise_ratio);
  }
  out.smoothing_iterations = smoothing.iterations;
  out.smoothed = smooth_points(points, out.kept, smoothing, progress);
  out.seconds.smoothing = clock.lap();
  {
    const ProgressFn renormal_progress = [&progress](std::string_view, double f) { report(progress, "renormals", f); };
    if (options.fit_normals == NormalMethod::quadric) {
      out.normals = refine_normals(out.smoothed, neighbours, out.normals, renormal_progress);
    } else if (smoothing.iterations > 0) {
      out.normals = estimate_normals(out.smoothed, neighbours, NormalMethod::pca, renormal_progress);
    }
  }
  out.seconds.renormals = clock.lap();
  neighbours = NeighbourIndices{};  // 4 M bytes per point: freed before the rest
  const OrientationReport orientation =
      orient_normals(out.smoothed, out.normals, out.kept, options.orientation, &cloud.normals, progress, &tree);
  out.components = orientation.components;
  out.ambiguous_components = orientation.ambiguous_components;
  out.seconds.orientation = clock.lap();
  PrincipalCurvatures pc = fit_curvature(out.smoothed, out.normals, out.kept, options.fit, progress);
  out.k1 = std::move(pc.k1);
  out.k2 = std::move(pc.k2);
  out.d1 = std::move(pc.d1);
  out.d2 = std::move(pc.d2);
  out.status = std::move(pc.status);
  out.seconds.fit = clock.lap();
  return out;
}

}  // namespace

CurvatureField estimate_curvature(const Cloud& cloud, const KdTree& tree, const CurvatureOptions& options,
                                  const ProgressFn& progress) {
  const std::size_t m = checked_neighbours(cloud, tree, options);
  Stopwatch clock;
  // Three passes rather than one fused pass: fusing them (one point's query, normal and selection
  // at a time) measured no faster, the queries lose the tree's nodes from cache in between.
  NeighbourIndices neighbours = find_neighbours(tree, m, progress);
  const double seconds = clock.lap();
  return estimate(cloud, tree, options, std::move(neighbours), seconds, progress);
}

CurvatureField estimate_curvature(const Cloud& cloud, const KdTree& tree, const CurvatureOptions& options,
                                  NeighbourIndices neighbours, const ProgressFn& progress) {
  const std::size_t m = checked_neighbours(cloud, tree, options);
  if (neighbours.size() != cloud.size() || neighbours.k < m || !neighbours.own.empty())
    throw Error("estimate_curvature: a neighbour table of " + std::to_string(neighbours.size()) + " rows of " +
                std::to_string(neighbours.k) + " for " + std::to_string(cloud.size()) + " points and neighbours=" +
                std::to_string(m));
  if (neighbours.k > m) {  // each row's nearest m, in place
    for (std::size_t i = 0; i < cloud.size(); ++i)
      std::copy_n(neighbours.indices.begin() + static_cast<std::ptrdiff_t>(i * neighbours.k), m,
                  neighbours.indices.begin() + static_cast<std::ptrdiff_t>(i * m));
    neighbours.indices.resize(cloud.size() * m);
    neighbours.k = m;
  }
  return estimate(cloud, tree, options, std::move(neighbours), 0, progress);
}

}  // namespace cloudcurves
