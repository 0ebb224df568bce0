#include <cloudcurves/estimate/outliers.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/median.h>
#include <cloudcurves/core/format.h>
#include <cloudcurves/estimate/normals.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

namespace cloudcurves {

void validate(const OutlierOptions& o, const char* function) {
  const std::string f = function;
  if (o.neighbours < 3 || o.neighbours > 256)
    throw Error(f + ": outlier neighbours=" + std::to_string(o.neighbours) + " is outside [3, 256]");
  if (!(o.isolation > 1) || !std::isfinite(o.isolation))
    throw Error(f + ": outlier isolation=" + format_number(o.isolation) + " must be above 1");
  if (!(o.off_surface > 0) || !std::isfinite(o.off_surface))
    throw Error(f + ": outlier off_surface=" + format_number(o.off_surface) + " must be positive");
}

namespace {

// Per point: the k-th neighbour's distance, the distance off its neighbours' plane and the
// distance to the nearest point at a positive distance (-1: none among the k).
struct Scan {
  std::vector<float> kth, off_plane, nearest;
};

// The three measures of point i from its k nearest other points (nearest first).
void measure(const std::vector<Vec3f>& points, std::size_t i, const std::uint32_t* others, std::size_t k, Scan& out) {
  const Vec3f& p = points[i];
  // Squared distances summed axis by axis in float, as the tree's queries sum them.
  const auto dist2 = [&](std::uint32_t j) {
    float d = 0;
    for (int a = 0; a < 3; ++a) {
      const float e = p[a] - points[j][a];
      d += e * e;
    }
    return d;
  };
  out.kth[i] = std::sqrt(dist2(others[k - 1]));
  for (std::size_t m = 0; m < k; ++m)
    if (const float d = dist2(others[m]); d > 0) {
      out.nearest[i] = std::sqrt(d);
      break;
    }
  // The plane of the neighbours without the point itself.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t m = 0; m < k; ++m) mean += points[others[m]].cast<double>();
  mean /= static_cast<double>(k);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t m = 0; m < k; ++m) {
    const Eigen::Vector3d d = points[others[m]].cast<double>() - mean;
    cov += d * d.transpose();
  }
  // The closed-form solver (pca_normal): the iterative one took half of this pass's time.
  const PlaneFit fit = pca_normal(cov);
  out.off_plane[i] = fit.degenerate || !fit.normal.allFinite()
                         ? 0.f  // neighbours on a line or a point: no plane to hover over
                         : static_cast<float>(std::abs((p.cast<double>() - mean).dot(fit.normal)));
}

// The measures of every point from the first k of its neighbours in `table`.
Scan scan(const KdTree& tree, const NeighbourIndices& table, std::size_t k) {
  const std::size_t n = tree.size();
  Scan out;
  out.kth.resize(n);
  out.off_plane.resize(n);
  out.nearest.assign(n, -1.f);  // -1: no neighbour at a positive distance
#pragma omp parallel for schedule(static)
  for (std::int64_t s = 0; s < static_cast<std::int64_t>(n); ++s) {
    const auto i = static_cast<std::size_t>(s);
    measure(tree.cloud().points, i, table.row(i), k, out);
  }
  return out;
}

float median(std::vector<float> v) { return upper_median(v); }

std::vector<std::uint8_t> flags(const Scan& s, double spacing, const OutlierOptions& o) {
  const double isolated = o.isolation * static_cast<double>(median(s.kth));
  const double hovering = o.off_surface * spacing;
  std::vector<std::uint8_t> out(s.kth.size(), 0);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = s.kth[i] > isolated || s.off_plane[i] > hovering;
  return out;
}

}  // namespace

std::vector<std::uint8_t> find_outliers(const KdTree& tree, double spacing, const OutlierOptions& o) {
  validate(o, "find_outliers");
  if (!(spacing > 0) || !std::isfinite(spacing))
    throw Error("find_outliers: spacing=" + format_number(spacing) + " must be positive and finite");
  const std::size_t n = tree.size();
  const auto k = static_cast<std::size_t>(o.neighbours);
  if (n <= k) return std::vector<std::uint8_t>(n, 0);
  return flags(scan(tree, find_neighbours(tree, k), k), spacing, o);
}

namespace {

StrayPoints from_scan(const Scan& s, const OutlierOptions& o) {
  StrayPoints out;
  std::vector<float> nearest;
  nearest.reserve(s.nearest.size());
  for (float d : s.nearest)
    if (d >= 0) nearest.push_back(d);
  if (nearest.empty()) {  // every point on copies of itself: no spacing, nothing to judge by
    out.outlier.assign(s.nearest.size(), 0);
    return out;
  }
  out.spacing = median(std::move(nearest));
  out.outlier = flags(s, out.spacing, o);
  return out;
}

StrayPoints too_few(const KdTree& tree) {
  StrayPoints out;
  out.outlier.assign(tree.size(), 0);
  out.spacing = tree.size() >= 2 ? median_spacing(tree) : 0;
  return out;
}

}  // namespace

StrayPoints find_stray_points(const KdTree& tree, const OutlierOptions& o) {
  validate(o, "find_stray_points");
  const auto k = static_cast<std::size_t>(o.neighbours);
  if (tree.size() <= k) return too_few(tree);
  return from_scan(scan(tree, find_neighbours(tree, k), k), o);
}

StrayPoints find_stray_points(const KdTree& tree, const NeighbourIndices& neighbours, const OutlierOptions& o) {
  validate(o, "find_stray_points");
  const auto k = static_cast<std::size_t>(o.neighbours);
  if (tree.size() <= k) return too_few(tree);
  if (neighbours.size() != tree.size() || neighbours.k < k)
    throw Error("find_stray_points: a table of " + std::to_string(neighbours.size()) + " rows of " +
                std::to_string(neighbours.k) + " neighbours for " + std::to_string(tree.size()) + " points and k=" +
                std::to_string(k));
  return from_scan(scan(tree, neighbours, k), o);
}

}  // namespace cloudcurves
