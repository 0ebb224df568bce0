// The analysis style's light rendering of the points: Lambert shading of each raster node, lit
// from the upper left as illustrators light a tool, from the points' normals or the height raster.
#include "export/illustration_internal.h"

#include <algorithm>
#include <cmath>

namespace cloudcurves::illustration_detail {

std::vector<std::uint8_t> shade(const ViewRaster& r) {
  const Grid& g = r.grid;
  const Eigen::Vector3d light = Eigen::Vector3d(-1, 1, 1.4).normalized();  // view coordinates
  // Heights smoothed by a Gaussian (sigma 2 nodes) over the valid nodes only, for the gradient:
  // the front-most point of a node sits anywhere in it, which on a slope is noise.
  std::vector<float> smooth(g.size(), 0.f);
  const bool have_normals = !r.normal_sum.empty();
  if (!have_normals) {
    constexpr int half = 6;
    float w[2 * half + 1];
    for (int t = -half; t <= half; ++t) w[t + half] = std::exp(-0.5f * t * t / 4.f);
    std::vector<float> num(g.size(), 0.f), den(g.size(), 0.f);
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        float a = 0, b = 0;
        for (int t = -half; t <= half; ++t) {
          const int ii = i + t;
          if (ii < 0 || ii >= g.nx) continue;
          const std::size_t c = g.at(ii, j);
          const float v = r.height[c];
          if (!r.mask[c] || !(v == v)) continue;
          a += w[t + half] * v;
          b += w[t + half];
        }
        num[g.at(i, j)] = a;
        den[g.at(i, j)] = b;
      }
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        float a = 0, b = 0;
        for (int t = -half; t <= half; ++t) {
          const int jj = j + t;
          if (jj < 0 || jj >= g.ny) continue;
          a += w[t + half] * num[g.at(i, jj)];
          b += w[t + half] * den[g.at(i, jj)];
        }
        smooth[g.at(i, j)] = b > 0 ? a / b : 0.f;
      }
  }
  auto inside = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < g.nx && j < g.ny && r.mask[g.at(i, j)] && r.height[g.at(i, j)] == r.height[g.at(i, j)];
  };
  std::vector<std::uint8_t> pixels(g.size(), 255);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      if (!inside(i, j)) continue;
      const std::size_t c = g.at(i, j);
      Eigen::Vector3d n(0, 0, 1);
      if (have_normals) {
        n = Eigen::Vector3d(r.normal_sum[3 * c], r.normal_sum[3 * c + 1], r.normal_sum[3 * c + 2]);
        if (!(n.norm() > 0)) n = Eigen::Vector3d(0, 0, 1);  // a filled pinhole
      } else {
        // One-sided differences at the rim, where the neighbour is outside.
        const int il = inside(i - 1, j) ? i - 1 : i, ir = inside(i + 1, j) ? i + 1 : i;
        const int jd = inside(i, j - 1) ? j - 1 : j, ju = inside(i, j + 1) ? j + 1 : j;
        const double dx = ir > il ? (smooth[g.at(ir, j)] - smooth[g.at(il, j)]) / ((ir - il) * g.cell) : 0;
        const double dy = ju > jd ? (smooth[g.at(i, ju)] - smooth[g.at(i, jd)]) / ((ju - jd) * g.cell) : 0;
        n = Eigen::Vector3d(-dx, -dy, 1);
      }
      n.normalize();
      const double lambert = std::max(0.0, n.dot(light));
      const double grey = 165 + 85 * lambert;
      pixels[static_cast<std::size_t>(g.ny - 1 - j) * g.nx + i] = static_cast<std::uint8_t>(std::lround(grey));
    }
  return pixels;
}

}  // namespace cloudcurves::illustration_detail
