#pragma once
// Smoothing of the cloud before curvature estimation (method.md B.3): Gaussian-weighted Laplacian
// smoothing over the kept neighbours, and Taubin's lambda|mu variant, which does not shrink.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/progress.h>
#include <cloudcurves/estimate/selection.h>

#include <vector>

namespace cloudcurves {

enum class SmoothingMethod {
  gaussian,  // p <- p + lambda * L(p), `iterations` times (shrinks curved surfaces slowly)
  taubin,    // p <- p + lambda * L(p), then p <- p + mu * L(p); `iterations` such pairs
};

struct SmoothingOptions {
  int iterations = 5;         // method.md B.3 (the paper's 5); 0: no smoothing. Taubin: lambda|mu pairs
  SmoothingMethod method = SmoothingMethod::gaussian;
  double lambda = 0.5;        // step towards the weighted mean of the kept neighbours, 0 < lambda < 1
  double mu = -0.53;          // Taubin's inflating step: mu < -lambda (pass band k = 1/lambda + 1/mu
                              // = 0.11 by default)
  double sigma_ratio = 0.5;   // Gaussian width sigma = sigma_ratio x s_p (the point's distance to
                              // its farthest kept neighbour), so it follows the local spacing
};

// Throws Error naming `function` for iterations < 0, lambda outside (0, 1), a non-finite or
// positive mu, mu > -lambda (taubin only: it would shrink) or a sigma_ratio that is not positive.
void validate(const SmoothingOptions& options, const char* function);

// Smoothed copy of `points`. Each step is L(p_i) = sum_j w_ij (p_j - p_i) / sum_j w_ij over the
// kept neighbours j of i, with w_ij = exp(-|q_j - q_i|^2 / (2 sigma_i^2)) computed on the input
// points q (the operator stays fixed, as Taubin's analysis assumes; neighbour sets are fixed too),
// and all points move at once (Jacobi). A point without kept neighbours does not move.
// Parallel; the result does not depend on the thread count. Throws Error (see validate) or for
// `kept` of another size than `points`.
std::vector<Vec3f> smooth_points(const std::vector<Vec3f>& points, const KeptNeighbours& kept,
                                 const SmoothingOptions& options = {}, const ProgressFn& progress = {});

}  // namespace cloudcurves
