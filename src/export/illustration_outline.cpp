// The outline of a view: the occupancy raster closed by a disc (distance transforms), blurred,
// contoured at one half by marching squares, the loops linked, filtered and simplified.
#include "export/illustration_internal.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace cloudcurves::illustration_detail {

namespace {

constexpr double kFar = 1e20;

// Felzenszwalb & Huttenlocher's 1-D squared distance transform of f (lower envelope of
// parabolas); v, z are scratch of n and n + 1 entries.
void transform_1d(const double* f, int n, double* d, int* v, double* z) {
  const double inf = std::numeric_limits<double>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -inf;
  z[1] = inf;
  for (int q = 1; q < n; ++q) {
    double s = 0;
    for (;;) {
      const int p = v[k];
      s = ((f[q] + static_cast<double>(q) * q) - (f[p] + static_cast<double>(p) * p)) / (2.0 * (q - p));
      if (s > z[k]) break;
      --k;  // z[0] = -inf ends this
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = inf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

std::vector<float> squared_distance_transform(const std::vector<std::uint8_t>& seed, int nx, int ny) {
  const std::size_t cells = static_cast<std::size_t>(nx) * ny;
  std::vector<double> g(cells);
  for (std::size_t c = 0; c < cells; ++c) g[c] = seed[c] ? 0.0 : kFar;
  const int longest = std::max(nx, ny);
  std::vector<double> f(longest), d(longest), z(longest + 1);
  std::vector<int> v(longest);
  for (int i = 0; i < nx; ++i) {  // columns
    for (int j = 0; j < ny; ++j) f[j] = g[static_cast<std::size_t>(j) * nx + i];
    transform_1d(f.data(), ny, d.data(), v.data(), z.data());
    for (int j = 0; j < ny; ++j) g[static_cast<std::size_t>(j) * nx + i] = d[j];
  }
  std::vector<float> out(cells);
  for (int j = 0; j < ny; ++j) {  // rows
    const std::size_t row = static_cast<std::size_t>(j) * nx;
    transform_1d(g.data() + row, nx, d.data(), v.data(), z.data());
    for (int i = 0; i < nx; ++i) out[row + i] = static_cast<float>(std::min(d[i], kFar));
  }
  return out;
}

std::vector<std::uint8_t> close_mask(const std::vector<std::uint8_t>& occupied, int nx, int ny, double radius) {
  const double r2 = radius * radius;
  const std::size_t cells = static_cast<std::size_t>(nx) * ny;
  const std::vector<float> to_occupied = squared_distance_transform(occupied, nx, ny);
  std::vector<std::uint8_t> outside(cells);
  for (std::size_t c = 0; c < cells; ++c) outside[c] = to_occupied[c] > r2 ? 1 : 0;  // not dilated
  const std::vector<float> to_outside = squared_distance_transform(outside, nx, ny);
  std::vector<std::uint8_t> closed(cells);
  for (std::size_t c = 0; c < cells; ++c) closed[c] = (to_outside[c] > r2 || occupied[c]) ? 1 : 0;
  return closed;
}

double signed_area(const std::vector<Vec2d>& loop) {
  double a = 0;
  for (std::size_t k = 0, n = loop.size(); k < n; ++k) {
    const Vec2d& p = loop[k];
    const Vec2d& q = loop[(k + 1) % n];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return a / 2;
}

namespace {

double segment_distance(const Vec2d& p, const Vec2d& a, const Vec2d& b) {
  const Vec2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Douglas-Peucker between first and last, marking kept points.
void dp_mark(const std::vector<Vec2d>& line, std::size_t first, std::size_t last, double tol,
             std::vector<char>& keep) {
  std::vector<std::pair<std::size_t, std::size_t>> stack{{first, last}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b <= a + 1) continue;
    double worst = -1;
    std::size_t at = a;
    for (std::size_t k = a + 1; k < b; ++k) {
      const double d = segment_distance(line[k], line[a], line[b]);
      if (d > worst) {
        worst = d;
        at = k;
      }
    }
    if (worst > tol) {
      keep[at] = 1;
      stack.push_back({a, at});
      stack.push_back({at, b});
    }
  }
}

}  // namespace

std::vector<Vec2d> simplify(const std::vector<Vec2d>& line, double tolerance, bool closed) {
  const std::size_t n = line.size();
  if (n < 3 || !(tolerance > 0)) return line;
  std::vector<char> keep(n, 0);
  keep[0] = 1;
  if (closed) {
    // Split the loop at the point farthest from the first; simplify both halves.
    std::size_t far = 0;
    double best = -1;
    for (std::size_t k = 1; k < n; ++k) {
      const double d = (line[k] - line[0]).squaredNorm();
      if (d > best) {
        best = d;
        far = k;
      }
    }
    keep[far] = 1;
    dp_mark(line, 0, far, tolerance, keep);
    std::vector<Vec2d> tail(line.begin() + far, line.end());
    tail.push_back(line[0]);
    std::vector<char> keep_tail(tail.size(), 0);
    dp_mark(tail, 0, tail.size() - 1, tolerance, keep_tail);
    for (std::size_t k = 1; k + 1 < tail.size(); ++k)
      if (keep_tail[k]) keep[far + k] = 1;
  } else {
    keep[n - 1] = 1;
    dp_mark(line, 0, n - 1, tolerance, keep);
  }
  std::vector<Vec2d> out;
  for (std::size_t k = 0; k < n; ++k)
    if (keep[k]) out.push_back(line[k]);
  return out;
}

std::vector<Vec2d> smooth_loop(const std::vector<Vec2d>& loop, double sigma, double step) {
  const std::size_t n = loop.size();
  if (n < 3 || !(sigma > 0) || !(step > 0)) return loop;
  // Resample at even arc length, then a circular Gaussian of the positions.
  double perimeter = 0;
  for (std::size_t k = 0; k < n; ++k) perimeter += (loop[(k + 1) % n] - loop[k]).norm();
  const std::size_t m = std::max<std::size_t>(8, static_cast<std::size_t>(std::ceil(perimeter / step)));
  const double ds = perimeter / static_cast<double>(m);
  std::vector<Vec2d> even;
  even.reserve(m);
  std::size_t seg = 0;
  double seg_start = 0, seg_len = (loop[1] - loop[0]).norm();
  for (std::size_t q = 0; q < m; ++q) {
    const double at = q * ds;
    while (seg_start + seg_len < at && seg + 1 < n) {
      seg_start += seg_len;
      ++seg;
      seg_len = (loop[(seg + 1) % n] - loop[seg]).norm();
    }
    const double t = seg_len > 0 ? std::clamp((at - seg_start) / seg_len, 0.0, 1.0) : 0.0;
    even.push_back(loop[seg] + t * (loop[(seg + 1) % n] - loop[seg]));
  }
  const double sigma_steps = sigma / ds;
  const int half = static_cast<int>(std::min<double>(std::ceil(3 * sigma_steps), (m - 1) / 2.0));
  std::vector<double> w(half + 1);
  double total = 0;
  for (int t = 0; t <= half; ++t) {
    w[t] = std::exp(-0.5 * t * t / (sigma_steps * sigma_steps));
    total += t == 0 ? w[t] : 2 * w[t];
  }
  std::vector<Vec2d> out(m);
  for (std::size_t q = 0; q < m; ++q) {
    Vec2d sum = w[0] * even[q];
    for (int t = 1; t <= half; ++t) sum += w[t] * (even[(q + t) % m] + even[(q + m - t) % m]);
    out[q] = sum / total;
  }
  return out;
}

std::vector<Loop> trace_outline(const std::vector<std::uint8_t>& mask, const Grid& grid, double min_fraction,
                                double smoothing, double tolerance) {
  const int nx = grid.nx, ny = grid.ny;
  if (nx < 2 || ny < 2) return {};
  // Gaussian blur, sigma one cell, separable; the grid's padding keeps the border at zero.
  static const float kernel[7] = {0.00443f, 0.05399f, 0.24197f, 0.39894f, 0.24197f, 0.05399f, 0.00443f};
  const std::size_t cells = grid.size();
  std::vector<float> a(cells), f(cells, 0.f);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      float s = 0;
      for (int t = -3; t <= 3; ++t) {
        const int ii = i + t;
        if (ii >= 0 && ii < nx && mask[grid.at(ii, j)]) s += kernel[t + 3];
      }
      a[grid.at(i, j)] = s;
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      float s = 0;
      for (int t = -3; t <= 3; ++t) {
        const int jj = j + t;
        if (jj >= 0 && jj < ny) s += kernel[t + 3] * a[grid.at(i, jj)];
      }
      f[grid.at(i, j)] = s;
    }
  // Marching squares with the inside on the left: walking a cell's edges counter-clockwise
  // (bottom, right, top, left), each crossing is an exit (inside to outside) or an entry; a
  // segment runs from an exit to the next entry when the cell's centre is inside (the inside
  // connects through the cell) and to the previous entry otherwise.
  // Edge ids: the horizontal edge from node (i, j) is 2 (j nx + i), the vertical one 2 (j nx + i) + 1.
  const float level = 0.5f;
  struct Crossing {
    Vec2d point;
    std::int64_t next = -1;
  };
  std::unordered_map<std::int64_t, Crossing> crossings;
  auto edge_id = [&](int i, int j, bool vertical) -> std::int64_t {
    return 2 * (static_cast<std::int64_t>(j) * nx + i) + (vertical ? 1 : 0);
  };
  auto crossing_point = [&](int ia, int ja, int ib, int jb) {
    const float fa = f[grid.at(ia, ja)], fb = f[grid.at(ib, jb)];
    const double t = (level - fa) / static_cast<double>(fb - fa);
    return grid.position(ia + t * (ib - ia), ja + t * (jb - ja));
  };
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int ci[4] = {i, i + 1, i + 1, i}, cj[4] = {j, j, j + 1, j + 1};
      bool in[4];
      int count = 0;
      double centre = 0;
      for (int k = 0; k < 4; ++k) {
        const float v = f[grid.at(ci[k], cj[k])];
        in[k] = v > level;
        count += in[k];
        centre += v;
      }
      if (count == 0 || count == 4) continue;
      const bool centre_in = centre / 4 > level;
      // Edge k joins corner k and corner k + 1.
      const std::int64_t ids[4] = {edge_id(i, j, false), edge_id(i + 1, j, true), edge_id(i, j + 1, false),
                                   edge_id(i, j, true)};
      int exits[2], entries[2], ne = 0, nn = 0;
      for (int k = 0; k < 4; ++k) {
        const int k1 = (k + 1) % 4;
        if (in[k] == in[k1]) continue;
        if (!crossings.count(ids[k])) crossings[ids[k]].point = crossing_point(ci[k], cj[k], ci[k1], cj[k1]);
        if (in[k]) exits[ne++] = k;
        else entries[nn++] = k;
      }
      for (int e = 0; e < ne; ++e) {
        const int x = exits[e];
        int best = -1, best_step = 0;
        for (int m = 0; m < nn; ++m) {
          const int step = centre_in ? (entries[m] - x + 4) % 4 : (x - entries[m] + 4) % 4;
          if (best < 0 || step < best_step) {
            best = entries[m];
            best_step = step;
          }
        }
        crossings[ids[x]].next = ids[best];
      }
    }
  // Link the crossings into loops.
  std::vector<Loop> loops;
  std::unordered_map<std::int64_t, char> done;
  std::vector<std::int64_t> starts;
  starts.reserve(crossings.size());
  for (const auto& kv : crossings) starts.push_back(kv.first);
  std::sort(starts.begin(), starts.end());  // a deterministic order whatever the hash map's
  for (const std::int64_t start : starts) {
    if (done.count(start)) continue;
    Loop loop;
    std::int64_t at = start;
    while (at >= 0 && !done.count(at)) {
      done[at] = 1;
      const Crossing& c = crossings[at];
      loop.points.push_back(c.point);
      at = c.next;
    }
    if (at != start || loop.points.size() < 3) continue;  // cannot happen on a padded grid
    loop.area = signed_area(loop.points);
    loops.push_back(std::move(loop));
  }
  double largest = 0;
  for (const Loop& l : loops) largest = std::max(largest, std::abs(l.area));
  std::vector<Loop> kept;
  for (Loop& l : loops)
    if (std::abs(l.area) >= min_fraction * largest && l.area != 0) {
      l.points = simplify(smooth_loop(l.points, smoothing, grid.cell / 2), tolerance, true);
      l.area = signed_area(l.points);
      if (l.points.size() >= 3 && l.area != 0) kept.push_back(std::move(l));
    }
  std::stable_sort(kept.begin(), kept.end(), [](const Loop& x, const Loop& y) {
    if ((x.area > 0) != (y.area > 0)) return x.area > 0;
    return std::abs(x.area) > std::abs(y.area);
  });
  return kept;
}

}  // namespace cloudcurves::illustration_detail
