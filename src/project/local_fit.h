#pragma once
// The robust projection's second stage (beyond the paper, see docs/projection.md): intersect a
// ray with the cloud's surface as a local least-squares quadric fitted to the points around the
// current estimate, and iterate to a fixed point. Local frame coordinates throughout. Internal to
// the library; the options are public, in projection.h (ProjectionOptions::fit).
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/project/projection.h>  // LocalFitOptions
#include <cloudcurves/project/ray.h>

#include <cstddef>
#include <limits>

namespace cloudcurves {


enum class LocalFitStatus {
  converged,        // the estimate moved less than eps
  iteration_cap,    // max_iterations steps without converging; point is the last estimate
  no_intersection,  // the ray runs parallel to the fitted plane (tangent to the cloud); NaN
  degenerate,       // fewer than 3 points, or all on a line: nothing to fit; point is NaN
};

struct LocalFitResult {
  Vec3d point = Vec3d::Constant(std::numeric_limits<double>::quiet_NaN());  // on the ray
  double t = std::numeric_limits<double>::quiet_NaN();  // point = origin + t * unit direction
  int iterations = 0;
  std::size_t neighbours = 0;  // points in the last fit
  double residual_rms = 0;     // weighted RMS distance of those points from the fitted surface:
                               // about the cloud's local thickness / sqrt(3) on a thick cloud
  bool quadric = false;        // false: the last fit fell back to a plane (too few, or flat-line
                               // neighbourhoods)
  LocalFitStatus status = LocalFitStatus::degenerate;
};

// Starting at origin + t_start * direction, repeatedly: take the k nearest points of the current
// estimate x, fit by weighted least squares (weights (1 - d^2/R^2)^2 with R the k-th distance, so
// the fit changes continuously with x) a plane for the frame, then a quadric height field
// w = f(u, v) over it, and move x to the intersection of the ray with that surface nearest to x
// (with the plane where the ray passes beside the quadric; steps limited to R; secant steps once
// two are known); k grows on thick clouds (noise_ratio). `direction` need not be unit (it is
// normalised). Throws Error if it is zero or not finite, if the origin or t_start is not finite, or
// for neighbours < 3, max_neighbours < neighbours, a negative noise_ratio, max_iterations < 1 or
// eps not positive.
LocalFitResult intersect_local_fit(const KdTree& tree, const Ray& ray, double t_start,
                                   const LocalFitOptions& options = {});

// The same with a brute-force neighbour search over `cloud` (O(N) per step): ground truth for
// tests.
LocalFitResult intersect_local_fit_reference(const Cloud& cloud, const Ray& ray, double t_start,
                                             const LocalFitOptions& options = {});

}  // namespace cloudcurves
