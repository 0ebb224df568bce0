// Which parts of a line a view shows: points on the surface facing the viewer, by the height
// raster (a z-buffer of the cloud's points), split into visible runs.
#include "export/illustration_internal.h"

#include <cmath>

namespace cloudcurves::illustration_detail {

bool visible(const ViewRaster& r, const Vec3d& p, double rim_merge) {
  if (!p.allFinite()) return false;
  int i = 0, j = 0;
  if (!r.grid.node(r.axes.project(p), i, j)) return false;
  const Grid& g = r.grid;
  std::size_t c = g.at(i, j);
  float reference = r.height[c];
  if (!r.mask[c]) {
    // Just outside the outline (a line point smoothed off the rim): the nearest inside node.
    bool found = false;
    for (int dj = -1; dj <= 1 && !found; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int ii = i + di, jj = j + dj;
        if (ii < 0 || jj < 0 || ii >= g.nx || jj >= g.ny) continue;
        const std::size_t cc = g.at(ii, jj);
        if (r.mask[cc] && r.height[cc] == r.height[cc]) {
          c = cc;
          reference = r.height[cc];
          found = true;
          break;
        }
      }
    if (!found) return false;
  }
  if (!(reference == reference)) return false;
  if (p.dot(r.axes.toward) < reference - r.depth_tolerance) return false;  // behind the surface
  if (rim_merge > 0 && r.rim_distance[c] < rim_merge) return false;        // left to the outline
  return true;
}

std::vector<std::vector<Vec2d>> visible_runs(const ViewRaster& r, const std::vector<Vec3d>& polyline,
                                             double rim_merge, std::size_t& skipped) {
  std::vector<std::vector<Vec2d>> runs;
  std::vector<Vec2d> run;
  auto finish = [&] {
    if (run.size() >= 2) runs.push_back(std::move(run));
    run.clear();
  };
  // The last visible point on the segment from a (visible) towards b (hidden), by bisection.
  auto edge = [&](const Vec3d& a, const Vec3d& b) {
    double lo = 0, hi = 1;
    for (int it = 0; it < 8; ++it) {
      const double mid = (lo + hi) / 2;
      if (visible(r, a + mid * (b - a), rim_merge)) lo = mid;
      else hi = mid;
    }
    return r.axes.project(a + lo * (b - a));
  };
  bool previous = false;
  for (std::size_t k = 0; k < polyline.size(); ++k) {
    const Vec3d& p = polyline[k];
    if (!p.allFinite()) {
      ++skipped;
      finish();
      previous = false;
      continue;
    }
    const bool now = visible(r, p, rim_merge);
    const bool have_previous = k > 0 && polyline[k - 1].allFinite();
    if (now) {
      if (!previous && have_previous) run.push_back(edge(p, polyline[k - 1]));
      run.push_back(r.axes.project(p));
    } else if (previous) {
      run.push_back(edge(polyline[k - 1], p));
      finish();
    }
    previous = now;
  }
  finish();
  return runs;
}

}  // namespace cloudcurves::illustration_detail
