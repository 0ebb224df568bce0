#include <cloudcurves/estimate/smoothing.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>

#include <cmath>
#include <string>

#include "core/huge_pages.h"
#include "parallel_chunks.h"

namespace cloudcurves {

void validate(const SmoothingOptions& o, const char* function) {
  const std::string f = function;
  if (o.iterations < 0) throw Error(f + ": smoothing iterations=" + std::to_string(o.iterations) + " is negative");
  if (!(o.lambda > 0 && o.lambda < 1))
    throw Error(f + ": smoothing lambda=" + format_number(o.lambda) + " is outside (0, 1)");
  if (!(o.sigma_ratio > 0) || !std::isfinite(o.sigma_ratio))
    throw Error(f + ": smoothing sigma_ratio=" + format_number(o.sigma_ratio) + " must be positive");
  if (o.method == SmoothingMethod::taubin) {
    if (!std::isfinite(o.mu) || !(o.mu < -o.lambda))
      throw Error(f + ": smoothing mu=" + format_number(o.mu) + " must be below -lambda=" + format_number(-o.lambda) +
                  " (Taubin: otherwise the pair shrinks)");
  }
}

std::vector<Vec3f> smooth_points(const std::vector<Vec3f>& points, const KeptNeighbours& kept,
                                 const SmoothingOptions& options, const ProgressFn& progress) {
  validate(options, "smooth_points");
  const std::size_t n = points.size();
  if (kept.size() != n || kept.spacing.size() != n)
    throw Error("smooth_points: the kept neighbours have " + std::to_string(kept.size()) + " rows for " +
                std::to_string(n) + " points");
  std::vector<Vec3f> current;
  current.reserve(n);
  core_detail::advise_huge_pages(current);
  current.assign(points.begin(), points.end());
  if (options.iterations == 0 || n == 0) return current;
  std::vector<Vec3f> next;
  core_detail::assign_large(next, n, Vec3f(Vec3f::Zero()));
  const int steps_per_iteration = options.method == SmoothingMethod::taubin ? 2 : 1;
  const int steps = options.iterations * steps_per_iteration;
  const float ratio2 = static_cast<float>(options.sigma_ratio * options.sigma_ratio);
  for (int step = 0; step < steps; ++step) {
    const float factor = static_cast<float>(step % steps_per_iteration == 0 ? options.lambda : options.mu);
    estimate_detail::for_chunks(n, {}, "smoothing", [&](std::size_t, std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        const std::size_t count = kept.count(i);
        const Vec3f here = current[i];
        const float s = kept.spacing[i];
        if (count == 0 || !(s > 0)) {
          next[i] = here;
          continue;
        }
        // exp(-d^2 / (2 sigma^2)) with sigma = ratio * s, on the input points: a fixed operator.
        // Relative to the nearest kept neighbour (row[0]), whose weight is 1, so that the sum
        // cannot underflow for a small sigma; the normalisation cancels the common factor.
        const float scale = -0.5f / (ratio2 * s * s);
        const Vec3f q = points[i];
        const std::uint32_t* row = kept.row(i);
        const float nearest2 = (points[row[0]] - q).squaredNorm();
        Vec3f sum = Vec3f::Zero();
        float wsum = 0;
        for (std::size_t j = 0; j < count; ++j) {
          const float w = std::exp(scale * ((points[row[j]] - q).squaredNorm() - nearest2));
          sum += w * (current[row[j]] - here);
          wsum += w;
        }
        next[i] = here + (factor / wsum) * sum;
      }
    });
    current.swap(next);
    report(progress, "smoothing", static_cast<double>(step + 1) / steps);
  }
  return current;
}

}  // namespace cloudcurves
