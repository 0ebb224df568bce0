// The analysis style's light rendering of the points: Lambert shading of each raster node, lit
// from the upper left as illustrators light a tool, from the points' normals or the height raster.
#include "export/illustration_internal.h"

#include <algorithm>
#include <cmath>

namespace cloudcurves::illustration_detail {

namespace {

// Separable Gaussian of `values` over the nodes where `weight` > 0 (weights multiply), returning
// the blurred values and, in `total`, the blurred weights (the caller divides where it needs a mean).
std::vector<float> blur(const Grid& g, const std::vector<float>& values, const std::vector<float>& weight,
                        double sigma, std::vector<float>* total) {
  const int half = static_cast<int>(std::ceil(3 * sigma));
  std::vector<float> w(2 * half + 1);
  for (int t = -half; t <= half; ++t) w[t + half] = static_cast<float>(std::exp(-0.5 * t * t / (sigma * sigma)));
  std::vector<float> num(g.size(), 0.f), den(g.size(), 0.f), out(g.size(), 0.f), out_den(g.size(), 0.f);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      float a = 0, b = 0;
      for (int t = std::max(-half, -i); t <= half && i + t < g.nx; ++t) {
        const std::size_t c = g.at(i + t, j);
        if (!(weight[c] > 0)) continue;
        a += w[t + half] * weight[c] * values[c];
        b += w[t + half] * weight[c];
      }
      num[g.at(i, j)] = a;
      den[g.at(i, j)] = b;
    }
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      float a = 0, b = 0;
      for (int t = std::max(-half, -j); t <= half && j + t < g.ny; ++t) {
        a += w[t + half] * num[g.at(i, j + t)];
        b += w[t + half] * den[g.at(i, j + t)];
      }
      out[g.at(i, j)] = a;
      out_den[g.at(i, j)] = b;
    }
  if (total) *total = std::move(out_den);
  return out;
}

}  // namespace

std::vector<std::uint8_t> shade(const ViewRaster& r) {
  const Grid& g = r.grid;
  const Eigen::Vector3d light = Eigen::Vector3d(-1, 1, 1.4).normalized();  // view coordinates
  const bool have_normals = !r.normal_sum.empty();
  std::vector<float> valid(g.size(), 0.f);
  for (std::size_t c = 0; c < g.size(); ++c) valid[c] = (r.mask[c] && r.height[c] == r.height[c]) ? 1.f : 0.f;
  // Without normals, the gradient of the heights smoothed by a Gaussian (sigma 2 nodes): the
  // front-most point of a node sits anywhere in it, which on a slope is noise. With normals,
  // their sums smoothed a little (sigma 1 node), which also shades the pinholes, which have none.
  std::vector<float> smooth;
  std::vector<float> normal[3];
  if (have_normals) {
    std::vector<float> component(g.size());
    for (int k = 0; k < 3; ++k) {
      for (std::size_t c = 0; c < g.size(); ++c) component[c] = r.normal_sum[3 * c + k];
      normal[k] = blur(g, component, valid, 1.0, nullptr);
    }
  } else {
    std::vector<float> heights(g.size(), 0.f), total;
    for (std::size_t c = 0; c < g.size(); ++c)
      if (valid[c] > 0) heights[c] = r.height[c];
    smooth = blur(g, heights, valid, 2.0, &total);
    for (std::size_t c = 0; c < g.size(); ++c) smooth[c] = total[c] > 0 ? smooth[c] / total[c] : 0.f;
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
        n = Eigen::Vector3d(normal[0][c], normal[1][c], normal[2][c]);
        if (!(n.norm() > 0)) n = Eigen::Vector3d(0, 0, 1);  // a hole wider than the blur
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
