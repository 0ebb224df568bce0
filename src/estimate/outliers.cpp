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

Scan scan(const KdTree& tree, std::size_t k) {
  const std::size_t n = tree.size();
  const auto& points = tree.cloud().points;
  Scan out;
  out.kth.resize(n);
  out.off_plane.resize(n);
  out.nearest.assign(n, -1.f);
#pragma omp parallel
  {
    std::vector<std::uint32_t> idx(k + 1);
    std::vector<float> d2(k + 1);
#pragma omp for schedule(static)
    for (std::int64_t s = 0; s < static_cast<std::int64_t>(n); ++s) {
      const auto i = static_cast<std::size_t>(s);
      const std::size_t found = tree.knn(points[i], k + 1, idx.data(), d2.data());
      out.kth[i] = std::sqrt(d2[found - 1]);
      for (std::size_t m = 0; m < found; ++m)
        if (d2[m] > 0) {
          out.nearest[i] = std::sqrt(d2[m]);
          break;
        }
      // The plane of the neighbours without the point itself.
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      std::size_t used = 0;
      for (std::size_t m = 0; m < found; ++m)
        if (idx[m] != i) {
          mean += points[idx[m]].cast<double>();
          ++used;
        }
      if (used < 3) {
        out.off_plane[i] = 0;
        continue;
      }
      mean /= static_cast<double>(used);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (std::size_t m = 0; m < found; ++m)
        if (idx[m] != i) {
          const Eigen::Vector3d d = points[idx[m]].cast<double>() - mean;
          cov += d * d.transpose();
        }
      // The closed-form solver (pca_normal): the iterative one took half of this pass's time.
      const PlaneFit fit = pca_normal(cov);
      out.off_plane[i] = fit.degenerate || !fit.normal.allFinite()
                             ? 0.f  // neighbours on a line or a point: no plane to hover over
                             : static_cast<float>(std::abs((points[i].cast<double>() - mean).dot(fit.normal)));
    }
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
  return flags(scan(tree, k), spacing, o);
}

StrayPoints find_stray_points(const KdTree& tree, const OutlierOptions& o) {
  validate(o, "find_stray_points");
  const std::size_t n = tree.size();
  const auto k = static_cast<std::size_t>(o.neighbours);
  StrayPoints out;
  if (n <= k) {
    out.outlier.assign(n, 0);
    out.spacing = n >= 2 ? median_spacing(tree) : 0;
    return out;
  }
  const Scan s = scan(tree, k);
  std::vector<float> nearest;
  nearest.reserve(n);
  for (float d : s.nearest)
    if (d >= 0) nearest.push_back(d);
  if (nearest.empty()) {  // every point on copies of itself: no spacing, nothing to judge by
    out.outlier.assign(n, 0);
    return out;
  }
  out.spacing = median(std::move(nearest));
  out.outlier = flags(s, out.spacing, o);
  return out;
}

}  // namespace cloudcurves
