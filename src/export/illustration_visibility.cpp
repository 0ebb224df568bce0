// Which parts of a line a view shows: points on the surface facing the viewer, by the height
// raster (a z-buffer of the cloud's points), split into visible runs.
#include "export/illustration_internal.h"

#include <algorithm>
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
  if (rim_merge > 0 && r.rim_distance[c] < rim_merge) return false;  // left to the outline
  // On the rim a line belongs to every view: at a grazing silhouette the heights within one
  // cell span far more than any tolerance, so depth cannot tell front from back there.
  if (r.rim_distance[c] <= r.rim_band) return true;
  if (!(reference == reference)) return false;
  return p.dot(r.axes.toward) >= reference - r.depth_tolerance - r.slack[c];  // not behind the surface
}

std::vector<std::vector<Vec2d>> visible_runs(const ViewRaster& r, const std::vector<Vec3d>& polyline,
                                             const RunSettings& settings, std::size_t& skipped) {
  const std::size_t n = polyline.size();
  const double rim_merge = settings.rim_merge;
  // 0 hidden, 1 visible, 2 not finite (ends a run).
  std::vector<std::uint8_t> state(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (!polyline[k].allFinite()) {
      state[k] = 2;
      ++skipped;
    } else {
      state[k] = visible(r, polyline[k], rim_merge) ? 1 : 0;
    }
  }
  auto projected_length = [&](std::size_t from, std::size_t to) {
    double len = 0;
    for (std::size_t k = from; k < to; ++k) len += (r.axes.project(polyline[k + 1]) - r.axes.project(polyline[k])).norm();
    return len;
  };
  // Hidden stretches shorter than merge_gap between visible points are drawn through: at a
  // grazing slope the depth test flickers, and a line broken into dashes there is clutter.
  for (std::size_t k = 0; k < n;) {
    if (state[k] != 0 || k == 0 || state[k - 1] != 1) {
      ++k;
      continue;
    }
    std::size_t end = k;
    while (end < n && state[end] == 0) ++end;
    if (end < n && state[end] == 1 && projected_length(k - 1, end) < settings.merge_gap)
      for (std::size_t m = k; m < end; ++m) state[m] = 1;
    k = end;
  }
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
  std::vector<std::vector<Vec2d>> runs;
  std::vector<Vec2d> run;
  bool starts_at_first = false, ends_at_last = false;
  auto finish = [&] {
    if (run.size() >= 2) runs.push_back(std::move(run));
    run.clear();
  };
  for (std::size_t k = 0; k < n; ++k) {
    if (state[k] == 2) {
      finish();
      continue;
    }
    const bool now = state[k] == 1;
    const bool previous = k > 0 && state[k - 1] == 1;
    if (now) {
      if (k == 0) starts_at_first = true;
      if (!previous && k > 0 && state[k - 1] == 0) run.push_back(edge(polyline[k], polyline[k - 1]));
      run.push_back(r.axes.project(polyline[k]));
      if (k + 1 == n) ends_at_last = true;
    } else if (previous) {
      run.push_back(edge(polyline[k - 1], polyline[k]));
      finish();
    }
  }
  finish();
  // A closed line (first point repeated last) visible across its seam is one run.
  if (runs.size() >= 2 && starts_at_first && ends_at_last && n > 2 && polyline.front() == polyline.back()) {
    std::vector<Vec2d> joined = std::move(runs.back());
    joined.insert(joined.end(), runs.front().begin() + 1, runs.front().end());
    runs.pop_back();
    runs.front() = std::move(joined);
  }
  // Runs shorter than min_run are specks, not lines; with rim_merge, a run that stays within
  // twice rim_merge of the outline hugs it (a line just inside the outline, cut into pieces
  // where its distance wavers about rim_merge) and is left to the outline too.
  std::vector<std::vector<Vec2d>> kept;
  for (auto& rn : runs) {
    double len = 0, farthest = 0;
    for (std::size_t k = 0; k < rn.size(); ++k) {
      if (k > 0) len += (rn[k] - rn[k - 1]).norm();
      int i = 0, j = 0;
      if (r.grid.node(rn[k], i, j)) farthest = std::max(farthest, static_cast<double>(r.rim_distance[r.grid.at(i, j)]));
    }
    if (len < settings.min_run) continue;
    if (rim_merge > 0 && farthest < 2 * rim_merge) continue;
    kept.push_back(std::move(rn));
  }
  return kept;
}

}  // namespace cloudcurves::illustration_detail
