// The views of an illustration: which points are rasterised, their spacing, the principal frame
// (alignment), the axes of each named view, and the per-view height raster.
#include "export/illustration_internal.h"

#include <cloudcurves/core/error.h>
#include <cloudcurves/index/kdtree.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace cloudcurves::illustration_detail {

namespace {

std::uint64_t mix(std::uint64_t z) {  // splitmix64's finaliser
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Signs for a principal axis: positive third moment, else the largest component positive.
Vec3d orient(const Vec3d& axis, const std::vector<Vec3f>& points, const Vec3d& centre, double variance) {
  double m3 = 0;
  for (const Vec3f& p : points) {
    const double d = (p.cast<double>() - centre).dot(axis);
    m3 += d * d * d;
  }
  m3 /= static_cast<double>(points.size());
  const double sigma3 = std::pow(std::max(variance, 0.0), 1.5);
  if (sigma3 > 0 && std::abs(m3) > 1e-3 * sigma3) return m3 > 0 ? axis : Vec3d(-axis);
  int largest = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(axis[k]) > std::abs(axis[largest]) + 1e-12) largest = k;
  return axis[largest] >= 0 ? axis : Vec3d(-axis);
}

}  // namespace

RasterPoints raster_points(const Cloud& cloud, std::size_t max_points, bool with_normals) {
  RasterPoints r;
  const std::size_t n = cloud.size();
  r.source_size = n;
  const bool normals = with_normals && cloud.has_normals();
  if (n <= max_points) {
    r.points = cloud.points;
    if (normals) r.normals = cloud.normals;
    return r;
  }
  // Keep point i when a hash of i falls below max/n: about max points, spread over the whole
  // cloud whatever its order (a stride would alias with scan lines).
  const double keep = static_cast<double>(max_points) / static_cast<double>(n);
  const auto threshold = static_cast<std::uint64_t>(keep * 9007199254740992.0);  // 2^53
  r.points.reserve(max_points + max_points / 8);
  if (normals) r.normals.reserve(max_points + max_points / 8);
  for (std::size_t i = 0; i < n; ++i) {
    if ((mix(i) >> 11) >= threshold) continue;
    r.points.push_back(cloud.points[i]);
    if (normals) r.normals.push_back(cloud.normals[i]);
  }
  return r;
}

double raster_spacing(const std::vector<Vec3f>& points) {
  Box3d box;
  for (const Vec3f& p : points) {
    box.min = box.min.cwiseMin(p.cast<double>());
    box.max = box.max.cwiseMax(p.cast<double>());
  }
  const double diagonal = box.diagonal();
  const double fallback = diagonal > 0 ? diagonal / 100 : 1.0;
  if (points.size() < 2 || !(diagonal > 0)) return fallback;
  Cloud view;
  view.points = points;
  const KdTree tree(view);
  // The nearest *distinct* neighbour, over an evenly strided sample: duplicate points (merged
  // scans) would otherwise pull the spacing towards zero and the raster would be all pinholes.
  const std::size_t samples = std::min<std::size_t>(points.size(), 20000);
  constexpr std::size_t k = 8;
  std::uint32_t idx[k];
  float d2[k];
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t s = 0; s < samples; ++s) {
    const std::size_t i = s * points.size() / samples;
    const std::size_t found = tree.knn(points[i], k, idx, d2);
    for (std::size_t m = 0; m < found; ++m)
      if (d2[m] > 0) {
        sum += std::sqrt(static_cast<double>(d2[m]));
        ++count;
        break;
      }
  }
  return count > 0 ? sum / static_cast<double>(count) : fallback;
}

Frame principal_frame(const std::vector<Vec3f>& points, bool align) {
  Frame f;
  if (points.empty()) return f;
  Vec3d centre = Vec3d::Zero();
  for (const Vec3f& p : points) centre += p.cast<double>();
  centre /= static_cast<double>(points.size());
  f.centre = centre;
  if (!align || points.size() < 3) return f;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3f& p : points) {
    const Vec3d d = p.cast<double>() - centre;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(points.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.info() != Eigen::Success) return f;
  const Vec3d lambda = eig.eigenvalues();  // ascending
  if (!(lambda[2] > 0) || !(lambda[1] > 1e-12 * lambda[2])) return f;  // a line or a point
  f.up = orient(eig.eigenvectors().col(2).normalized(), points, centre, lambda[2]);
  f.toward = orient(eig.eigenvectors().col(0).normalized(), points, centre, lambda[0]);
  f.toward = (f.toward - f.toward.dot(f.up) * f.up).normalized();
  f.right = f.up.cross(f.toward);
  return f;
}

ViewAxes view_axes(const Frame& f, const std::string& name) {
  ViewAxes v;
  v.name = name;
  v.up = f.up;
  if (name == "front") {
    v.right = f.right;
    v.toward = f.toward;
  } else if (name == "back") {  // turned over about the vertical axis
    v.right = -f.right;
    v.toward = -f.toward;
  } else if (name == "left") {  // the front view's left edge faces the viewer, its face to the right
    v.right = f.toward;
    v.toward = -f.right;
  } else if (name == "right") {
    v.right = -f.toward;
    v.toward = f.right;
  } else {
    throw Error("draw_illustration: unknown view '" + name + "' (expected front, back, left or right)");
  }
  return v;
}

bool Grid::node(const Vec2d& p, int& i, int& j) const {
  if (!p.allFinite()) return false;
  const double fi = std::round((p.x() - x0) / cell), fj = std::round((p.y() - y0) / cell);
  if (!(fi >= 0 && fi < nx && fj >= 0 && fj < ny)) return false;
  i = static_cast<int>(fi);
  j = static_cast<int>(fj);
  return true;
}

ViewRaster rasterise(const RasterPoints& rp, const ViewAxes& axes, const RasterSettings& s) {
  if (rp.points.empty()) throw Error("draw_illustration: no points to rasterise");
  ViewRaster r;
  r.axes = axes;
  r.spacing = s.spacing;
  const std::size_t n = rp.points.size();
  std::vector<Vec2d> xy(n);
  std::vector<float> h(n);
  Vec2d lo = Vec2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3d p = rp.points[k].cast<double>();
    xy[k] = axes.project(p);
    h[k] = static_cast<float>(p.dot(axes.toward));
    lo = lo.cwiseMin(xy[k]);
    hi = hi.cwiseMax(xy[k]);
  }
  r.min = lo;
  r.max = hi;
  // The cell grows (and the lengths measured in cells with it) for a grid above max_cells.
  double cell = s.cell;
  const Vec2d extent = hi - lo;
  for (;;) {
    const double radius_cells = std::max(s.closing_radius / cell, 1.5);
    const int pad = static_cast<int>(std::ceil(radius_cells)) + 5;
    const double nx = std::floor(extent.x() / cell) + 1 + 2 * pad, ny = std::floor(extent.y() / cell) + 1 + 2 * pad;
    if (nx * ny <= static_cast<double>(s.max_cells)) {
      r.grid.nx = static_cast<int>(nx);
      r.grid.ny = static_cast<int>(ny);
      r.grid.cell = cell;
      r.grid.x0 = lo.x() - pad * cell;
      r.grid.y0 = lo.y() - pad * cell;
      r.closing_radius = radius_cells * cell;
      break;
    }
    cell *= std::max(1.01, std::sqrt(nx * ny / static_cast<double>(s.max_cells)));
  }
  const double coarsening = cell / s.cell;
  r.rim_band = 2 * cell;
  r.depth_tolerance = s.depth_tolerance * coarsening;
  const Grid& g = r.grid;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  r.height.assign(g.size(), nan);
  std::vector<std::uint8_t> occupied(g.size(), 0);
  std::vector<std::uint32_t> node_of(n);
  for (std::size_t k = 0; k < n; ++k) {
    int i = 0, j = 0;
    g.node(xy[k], i, j);  // always on the grid: it spans every point
    const std::size_t c = g.at(i, j);
    node_of[k] = static_cast<std::uint32_t>(c);
    occupied[c] = 1;
    if (!(r.height[c] >= h[k])) r.height[c] = h[k];
  }
  // The front layer: a node whose front-most point lies far behind the front-most point of a
  // node near it sees only the far side of the object (the near side's points happened to miss
  // it: with cells of 1.5 spacings about half the nodes of a face get none); its height is
  // dropped and filled below like a pinhole's, else the far face's lines would show through it.
  // "Far behind" allows for the slope of the near surface: more than layer_gap plus
  // (distance + one cell) x tan 60 degrees (the front-most points sit anywhere in their cells).
  const int window = static_cast<int>(std::ceil(s.layer_window * coarsening / cell));
  if (window >= 1) {
    struct Offset {
      int di, dj;
      float allowance;
    };
    const double tan_max = std::sqrt(3.0);
    std::vector<Offset> disc;
    for (int dj = -window; dj <= window; ++dj)
      for (int di = -window; di <= window; ++di) {
        const double d = std::sqrt(static_cast<double>(di * di + dj * dj));
        if (d <= window && d > 0)
          disc.push_back({di, dj, static_cast<float>(s.layer_gap * coarsening + (d + 1) * cell * tan_max)});
      }
    std::vector<std::uint8_t> far_side(g.size(), 0);
    for (int j = window; j + window < g.ny; ++j)
      for (int i = window; i + window < g.nx; ++i) {
        const std::size_t c = g.at(i, j);
        const float h0 = r.height[c];
        if (!(h0 == h0)) continue;
        for (const Offset& o : disc)
          if (r.height[g.at(i + o.di, j + o.dj)] > h0 + o.allowance) {
            far_side[c] = 1;
            break;
          }
      }
    for (std::size_t c = 0; c < g.size(); ++c)
      if (far_side[c]) r.height[c] = nan;
  }
  if (s.accumulate_normals && rp.normals.size() == n) {
    r.normal_sum.assign(3 * g.size(), 0.f);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t c = node_of[k];
      if (!(h[k] >= r.height[c] - r.depth_tolerance)) continue;  // also skips far-side nodes (NaN)
      const Vec3d nrm = rp.normals[k].cast<double>();
      if (!nrm.allFinite()) continue;
      const double sign = nrm.dot(axes.toward) < 0 ? -1.0 : 1.0;  // unoriented normals face the viewer
      r.normal_sum[3 * c] += static_cast<float>(sign * nrm.dot(axes.right));
      r.normal_sum[3 * c + 1] += static_cast<float>(sign * nrm.dot(axes.up));
      r.normal_sum[3 * c + 2] += static_cast<float>(sign * nrm.dot(axes.toward));
    }
  }
  r.mask = close_mask(occupied, g.nx, g.ny, r.closing_radius / cell);
  // Heights of the empty nodes inside the outline (pinholes closed by the mask): the mean of
  // their filled neighbours, growing inwards one ring per pass.
  const int passes = static_cast<int>(std::ceil(r.closing_radius / cell)) + 3;
  std::vector<float> next = r.height;
  for (int pass = 0; pass < passes; ++pass) {
    bool changed = false;
    for (int j = 1; j + 1 < g.ny; ++j)
      for (int i = 1; i + 1 < g.nx; ++i) {
        const std::size_t c = g.at(i, j);
        if (!r.mask[c] || r.height[c] == r.height[c]) continue;
        double sum = 0;
        int count = 0;
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const float v = r.height[g.at(i + di, j + dj)];
            if (v == v) {
              sum += v;
              ++count;
            }
          }
        if (count > 0) {
          next[c] = static_cast<float>(sum / count);
          changed = true;
        }
      }
    if (!changed) break;
    r.height = next;
  }
  // Slack of the depth test: the largest height step to a 4-neighbour. A node's front-most point
  // may sit anywhere in it, so on a surface steep in the view (a face seen at a grazing angle) a
  // line point on that surface can be that much below the node's height and still be in front.
  // Capped at 10 cells (about 84 degrees); the rim band covers the silhouette itself.
  r.slack.assign(g.size(), 0.f);
  for (int j = 1; j + 1 < g.ny; ++j)
    for (int i = 1; i + 1 < g.nx; ++i) {
      const std::size_t c = g.at(i, j);
      const float h0 = r.height[c];
      if (!r.mask[c] || !(h0 == h0)) continue;
      float step = 0;
      for (const std::size_t n : {c - 1, c + 1, c - g.nx, c + g.nx})
        if (r.mask[n] && r.height[n] == r.height[n]) step = std::max(step, std::abs(r.height[n] - h0));
      r.slack[c] = std::min(step, static_cast<float>(10 * cell));
    }
  // Distance from each inside node to the outline, which runs half a cell outside the mask's
  // last nodes.
  std::vector<std::uint8_t> outside(g.size());
  for (std::size_t c = 0; c < g.size(); ++c) outside[c] = r.mask[c] ? 0 : 1;
  const std::vector<float> d2 = squared_distance_transform(outside, g.nx, g.ny);
  r.rim_distance.assign(g.size(), 0.f);
  for (std::size_t c = 0; c < g.size(); ++c)
    if (r.mask[c]) r.rim_distance[c] = static_cast<float>(std::max(0.0, (std::sqrt(d2[c]) - 0.5) * cell));
  return r;
}

}  // namespace cloudcurves::illustration_detail
