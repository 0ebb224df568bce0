#pragma once
// Smooth projection (method.md A.6, the paper's Definition 4): moves a chain of nodes along their
// projection rays at once, trading closeness to each node's own projection against the length of
// the chain, by one symmetric positive definite tridiagonal solve per free run of nodes, O(K).
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/project/ray.h>

#include <vector>

namespace cloudcurves {

struct SmoothProjection {
  std::vector<double> t;       // q_k = origin_k + t_k * unit(direction_k); t_k = t*_k where fixed
  std::vector<Vec3d> points;   // q_k, the frame of the rays (cloud local for drawn curves)
};

// Minimises E = (1 - gamma) sum_k (t_k - t*_k)^2 + gamma sum_k |q_k - q_k+1|^2 over the free t_k,
// with q_k = p_k + t_k n_k (n_k = the unit direction of rays[k]). Fixed nodes keep t_k = t*_k; the
// first and the last node are always fixed, and `fixed` (empty, or one flag per node) fixes more
// (the design vertices). Each run of free nodes between two fixed ones solves method.md eq. 17,
// ((1 - g) I + g A) t = (1 - g) t* + g c, where the fixed neighbours' terms move to c.
// gamma = 0 returns the projections p_k + t*_k n_k; gamma = 1 the shortest chain (in the sum of
// squared lengths) on the rays between the fixed nodes.
// Throws Error (naming the argument and index) for gamma outside [0, 1] or NaN, sizes that differ,
// fewer than 2 nodes, a non-finite origin or t*, or a zero or non-finite direction. The system is
// positive definite for every such input (|n_k . n_k+1| <= 1, strictly dominant end rows), so no
// numerical failure is possible beyond overflow.
SmoothProjection smooth_projection(const std::vector<Ray>& rays, const std::vector<double>& t_star, double gamma,
                                   const std::vector<bool>& fixed = {});

// The same energy around a closed loop of K >= 3 nodes: the last node's neighbour is the first,
// E = (1 - gamma) sum_k (t_k - t*_k)^2 + gamma sum_k |q_k - q_(k+1) mod K|^2, so eq. 17 is a
// cyclic tridiagonal system. No node is fixed unless `fixed` says so. With a fixed node the cycle
// splits exactly into open runs, solved as smooth_projection's; without one it is solved whole
// (Sherman-Morrison on the Thomas algorithm, O(K)), except at gamma = 1, where E alone may not
// fix the loop's position on parallel rays: node 0 is then held at t*_0. The same errors as
// smooth_projection, and fewer than 3 nodes.
SmoothProjection smooth_projection_closed(const std::vector<Ray>& rays, const std::vector<double>& t_star,
                                          double gamma, const std::vector<bool>& fixed = {});

}  // namespace cloudcurves
