#pragma once
// The robust method (method.md A.3 and docs/projection.md): march along the line to where it
// meets the cloud, then intersect it with the local quadric fit; and project_with, the driver of
// either method over either implementation (fast or reference), which come in as callables so
// that both run this same code. Templates: the callables sit in the inner loops.
#include <cloudcurves/estimate/normals.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

#include "projection_detail.h"

namespace cloudcurves::project_detail {

// Where the line first meets the cloud, each way from the vertex, by sphere tracing on the
// distance to the nearest point (1-Lipschitz, so a step of dist - target never passes within
// target of a point). Entering the `band` (the miss distance) only says a point is near; the
// trace goes on inside it to the line's closest approach to the cloud. An approach within `tight`
// (a crossing: the line pierces the sampled surface) ends the search that way; a wider one (the
// line grazes an edge or passes a sheet nearby) is kept as a fallback and the trace goes on, so a
// surface behind an edge is still found. The band is wide because random samples have holes a
// few spacings across; `tight` is small enough that a nearby sheet the line does not cross loses
// to the one it does.
struct CloudApproach {
  double t = 0;           // signed parameter along the line
  double distance = 0;    // from the line's point there to the nearest cloud point
  bool crossing = false;  // the line pierces the sampled surface there
};

template <class Nearest, class Pierces>
std::optional<CloudApproach> trace_one_way(const Vec3d& p, const Vec3d& d, double t_end, double band, double tight,
                                           Nearest nearest, Pierces pierces) {
  std::optional<CloudApproach> graze;
  double t = 0;
  int steps = 0;
  while (t <= t_end && steps++ < 2000) {
    double dist = nearest(p + t * d);
    if (dist > band) {
      t += std::max(dist - band, 0.25 * band);
      continue;
    }
    // Inside the band: follow the distance down to its minimum along the line.
    CloudApproach best{t, dist};
    while (steps++ < 2000 && dist <= band && t <= t_end + band) {
      if (dist <= tight) {
        // A crossing: on to the closest approach, where the fit starts.
        for (int k = 0; k < 64 && steps++ < 2000; ++k) {
          const double next_t = t + std::max(0.5 * dist, 0.05 * tight);
          const double next = nearest(p + next_t * d);
          if (next >= dist) break;
          t = next_t;
          dist = next;
        }
        return CloudApproach{t, dist, true};
      }
      t += std::max(dist - tight, 0.25 * tight);
      dist = nearest(p + t * d);
      if (dist < best.distance) best = {t, dist};
      if (dist > best.distance + tight) break;  // moving away: that was the closest approach
    }
    // A wide approach is still a crossing when the line passes through the local tangent plane
    // there: a hole in the sample, not a sheet beside the line.
    if (pierces(p + best.t * d, d)) return CloudApproach{best.t, best.distance, true};
    if (!graze || best.distance < graze->distance) graze = best;
  }
  return graze;
}

// The approach nearest the vertex, either way along the line: a crossing beats a graze; among
// equals the smaller |t| wins (the sheet the paper's weights favour). nullopt if the line never
// comes within the band inside the cloud's box.
template <class Nearest>
std::optional<double> march_to_cloud(const Vec3d& p, const Vec3d& n, const ProjectionContext& context, double band,
                                     Nearest nearest) {
  const MomentNode& root = context.moments().nodes()[0];  // the cloud's box, local frame
  const Vec3d lo(root.box_min[0], root.box_min[1], root.box_min[2]), hi(root.box_max[0], root.box_max[1], root.box_max[2]);
  const double spacing = context.spacing();
  const double tight = spacing > 0 ? std::min(band, 2.0 * spacing) : band;
  // The PCA plane of the 16 points nearest x: does the line cross it within their radius?
  const auto pierces = [&](const Vec3d& x, const Vec3d& d) {
    std::uint32_t index[16];
    float dist2[16];
    const std::size_t k = context.tree().knn(x.cast<float>(), 16, index, dist2);
    const LocalPlane plane = fit_local_plane(context.cloud().points.data(), index, k);
    if (plane.fit.degenerate) return false;
    const Vec3d& normal = plane.fit.normal;
    const Vec3d& mean = plane.centroid;
    const double along = d.dot(normal);
    if (std::abs(along) < 0.1) return false;  // nearly parallel: a graze
    const Vec3d hit = x + ((mean - x).dot(normal) / along) * d;
    return (hit - mean).norm() <= std::sqrt(static_cast<double>(dist2[k - 1]));
  };
  std::optional<CloudApproach> chosen;
  for (double sign : {1.0, -1.0}) {
    const Vec3d d = sign * n;
    double t_end = -kInf;  // beyond this the whole box lies behind
    for (int c = 0; c < 8; ++c) {
      const Vec3d corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
      t_end = std::max(t_end, (corner - p).dot(d) + band);
    }
    if (chosen && chosen->crossing) t_end = std::min(t_end, std::abs(chosen->t));  // only nearer matters
    auto found = trace_one_way(p, d, t_end, band, tight, nearest, pierces);
    if (!found) continue;
    found->t *= sign;
    if (!chosen || (found->crossing && !chosen->crossing) ||
        (found->crossing == chosen->crossing && std::abs(found->t) < std::abs(chosen->t)))
      chosen = found;
    if (chosen->t == 0 && chosen->crossing) break;
  }
  if (!chosen) return std::nullopt;
  return chosen->t;
}

template <class Paper, class Fit, class Nearest>
ProjectionResult project_with(const ProjectionContext& context, const ProjectionOptions& options, const Vec3d& ray_origin,
                              const Vec3d& ray_direction, Paper paper, Fit fit, Nearest nearest) {
  const double miss = context.miss_distance(options);
  if (options.method == ProjectionMethod::paper) {
    const PaperOutcome o = paper(options.h, options.eps);
    return finish(o, nearest(o.point), miss);
  }
  // Robust: start where the line comes nearest the vertex within the miss distance of the cloud
  // (the crossing nearest the vertex, either way along the line: the sheet the paper's weights
  // favour, found without its failures from far vertices), then intersect the line with the local
  // quadric fit, which averages a few spacings on thin clouds and the thickness on thick ones.
  const auto t_start = march_to_cloud(ray_origin, ray_direction, context, miss, nearest);
  if (!t_start) {
    ProjectionResult r;  // no estimate at all: nearest_distance stays NaN
    r.status = ProjectionStatus::miss;
    return r;
  }
  LocalFitOptions fo = options.fit;
  fo.eps = options.eps;
  LocalFitResult f = fit(*t_start, fo);
  // On coarse or strongly curved scans a quadric over k points can lead the iteration away from
  // the crossing the march found (to another sheet, or around in circles until the cap). A result
  // far from the crossing, beyond what the cloud's thickness explains, is refitted with a smaller
  // neighbourhood; the better-behaved of the two is kept.
  const auto strays = [&](const LocalFitResult& g) {
    const double reach = std::max(4 * context.spacing(), 6 * g.residual_rms);
    return g.status == LocalFitStatus::iteration_cap ||
           (g.status == LocalFitStatus::converged && !(std::abs(g.t - *t_start) <= reach));
  };
  if (strays(f) && fo.neighbours > 8) {
    LocalFitOptions small = fo;
    small.neighbours = std::max(8, fo.neighbours / 3);
    const LocalFitResult g = fit(*t_start, small);
    if (!strays(g) && g.status == LocalFitStatus::converged) f = g;
  }
  if (f.status == LocalFitStatus::degenerate) {
    // Nothing to fit (one point, or all on a line): the paper's answer.
    const PaperOutcome o = paper(options.h, options.eps);
    return finish(o, nearest(o.point), miss);
  }
  PaperOutcome o;
  o.iterations = f.iterations;
  o.subcloud = f.neighbours;
  o.point = f.point;
  o.t = f.t;
  o.status = f.status == LocalFitStatus::converged ? ProjectionStatus::converged : ProjectionStatus::iteration_cap;
  if (f.status == LocalFitStatus::no_intersection) {
    ProjectionResult r = finish(o, kNaN, miss);
    r.status = ProjectionStatus::miss;
    return r;
  }
  return finish(o, nearest(o.point), miss);
}

}  // namespace cloudcurves::project_detail
