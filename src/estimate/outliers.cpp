#include <cloudcurves/estimate/outliers.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>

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

std::vector<std::uint8_t> find_outliers(const KdTree& tree, double spacing, const OutlierOptions& o) {
  validate(o, "find_outliers");
  if (!(spacing > 0) || !std::isfinite(spacing))
    throw Error("find_outliers: spacing=" + format_number(spacing) + " must be positive and finite");
  const std::size_t n = tree.size();
  std::vector<std::uint8_t> out(n, 0);
  const auto k = static_cast<std::size_t>(o.neighbours);
  if (n <= k) return out;
  const auto& points = tree.cloud().points;
  std::vector<float> kth(n);
  std::vector<float> off_plane(n);
#pragma omp parallel
  {
    std::vector<std::uint32_t> idx(k + 1);
    std::vector<float> d2(k + 1);
#pragma omp for schedule(static)
    for (std::int64_t s = 0; s < static_cast<std::int64_t>(n); ++s) {
      const auto i = static_cast<std::size_t>(s);
      const std::size_t found = tree.knn(points[i], k + 1, idx.data(), d2.data());
      kth[i] = std::sqrt(d2[found - 1]);
      // The plane of the neighbours without the point itself.
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      std::size_t used = 0;
      for (std::size_t m = 0; m < found; ++m)
        if (idx[m] != i) {
          mean += points[idx[m]].cast<double>();
          ++used;
        }
      if (used < 3) {
        off_plane[i] = 0;
        continue;
      }
      mean /= static_cast<double>(used);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (std::size_t m = 0; m < found; ++m)
        if (idx[m] != i) {
          const Eigen::Vector3d d = points[idx[m]].cast<double>() - mean;
          cov += d * d.transpose();
        }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      const Eigen::Vector3d normal = eig.eigenvectors().col(0);
      off_plane[i] = static_cast<float>(std::abs((points[i].cast<double>() - mean).dot(normal)));
    }
  }
  std::vector<float> sorted = kth;
  const auto mid = sorted.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(sorted.begin(), mid, sorted.end());
  const double isolated = o.isolation * static_cast<double>(*mid);
  const double hovering = o.off_surface * spacing;
  for (std::size_t i = 0; i < n; ++i) out[i] = kth[i] > isolated || off_plane[i] > hovering;
  return out;
}

}  // namespace cloudcurves
