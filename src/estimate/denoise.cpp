#include <cloudcurves/estimate/denoise.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/median.h>
#include <cloudcurves/core/input_order.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "format.h"

namespace cloudcurves {

namespace {

constexpr std::size_t kMaxNeighbours = 1024;

bool skipped(const std::vector<std::uint8_t>& skip, std::uint32_t i) { return !skip.empty() && skip[i]; }

// The neighbours of `query` within `radius`, nearest first, skipped points left out, at most
// kMaxNeighbours.
void gather(const KdTree& tree, const Vec3f& query, double radius, const std::vector<std::uint8_t>& skip,
            std::vector<Neighbour>& found, std::vector<Vec3d>& out) {
  tree.radius(query, static_cast<float>(radius), found);
  out.clear();
  const auto& points = tree.cloud().points;
  for (const Neighbour& nb : found) {
    if (skipped(skip, nb.index)) continue;
    out.push_back(points[nb.index].cast<double>());
    if (out.size() == kMaxNeighbours) break;
  }
}

// The residuals `r` of the fit `coef` (rows `a`, heights `b`) as two equal-width Gaussians (EM,
// from the quartiles); when they stand more than 2.5 widths apart, the RMS residual of a quadric
// refitted to the group of the centre (at `centre_offset` from the frame's origin), with its
// degrees of freedom. False when the residuals are one group or the centre's group is too small.
// The caller takes it only when it explains the residual at least twice as well: a crease or a
// misfit also splits, but fitting one side of it removes far less.
bool one_face_residual(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& r,
                       const Vec3d& centre_offset, const Vec3d& u, const Vec3d& v, const Vec3d& w,
                       const Eigen::VectorXd& coef, double& rms, double& dof) {
  const Eigen::Index n = r.size();
  std::vector<double> sorted(r.data(), r.data() + n);
  std::sort(sorted.begin(), sorted.end());
  double m1 = sorted[static_cast<std::size_t>(n / 4)], m2 = sorted[static_cast<std::size_t>(3 * n / 4)];
  double var = r.squaredNorm() / static_cast<double>(n), w1 = 0.5;
  std::vector<double> first(static_cast<std::size_t>(n));  // responsibility of the first group
  for (int round = 0; round < 20; ++round) {
    double s1 = 0, s2 = 0, n1 = 0, n2 = 0;
    for (Eigen::Index m = 0; m < n; ++m) {
      const double x = r(m);
      const double p1 = w1 * std::exp(-0.5 * (x - m1) * (x - m1) / var);
      const double p2 = (1 - w1) * std::exp(-0.5 * (x - m2) * (x - m2) / var);
      const double q = p1 + p2 > 0 ? p1 / (p1 + p2) : 0.5;
      first[static_cast<std::size_t>(m)] = q;
      s1 += q * x;
      n1 += q;
      s2 += (1 - q) * x;
      n2 += 1 - q;
    }
    if (n1 < 1 || n2 < 1) return false;
    m1 = s1 / n1;
    m2 = s2 / n2;
    w1 = n1 / static_cast<double>(n);
    double spread = 0;
    for (Eigen::Index m = 0; m < n; ++m) {
      const double q = first[static_cast<std::size_t>(m)], x = r(m);
      spread += q * (x - m1) * (x - m1) + (1 - q) * (x - m2) * (x - m2);
    }
    var = std::max(spread / static_cast<double>(n), 1e-300);
  }
  if (!(std::abs(m1 - m2) > 2.5 * std::sqrt(var)) || w1 < 0.2 || w1 > 0.8) return false;
  // The centre's own residual decides its face.
  const double x = centre_offset.dot(u), y = centre_offset.dot(v);
  const double height = coef(0) + coef(1) * x + coef(2) * y + coef(3) * x * x + coef(4) * x * y + coef(5) * y * y;
  const double rc = height - centre_offset.dot(w);
  const bool in_first = std::abs(rc - m1) < std::abs(rc - m2);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index m = 0; m < n; ++m)
    if ((first[static_cast<std::size_t>(m)] > 0.5) == in_first) keep.push_back(m);
  const auto k = static_cast<Eigen::Index>(keep.size());
  if (k < 12) return false;
  Eigen::MatrixXd a1(k, 6);
  Eigen::VectorXd b1(k);
  for (Eigen::Index j = 0; j < k; ++j) {
    a1.row(j) = a.row(keep[static_cast<std::size_t>(j)]);
    b1(j) = b(keep[static_cast<std::size_t>(j)]);
  }
  const Eigen::VectorXd c1 = a1.colPivHouseholderQr().solve(b1);
  dof = static_cast<double>(k - 6);
  rms = std::sqrt((a1 * c1 - b1).squaredNorm() / dof);
  return std::isfinite(rms);
}

// RMS residual (6 degrees of freedom removed) of a quadric height field over the PCA plane of
// the points within `radius` of `centre`, fitted over the points whose distance from centre
// *along* that plane is within radius (a cylinder, not the ball: a ball centred on a noisy point
// cuts the far side of the noise and reads too little of it). `pts` holds the neighbours within
// 1.5 x radius. Negative when there are too few points to tell; `dof` gets the points less 6.
double quadric_residual(const std::vector<Vec3d>& pts, const Vec3d& centre, double radius, double& dof) {
  Vec3d mean = Vec3d::Zero();
  std::size_t inside = 0;
  for (const Vec3d& p : pts)
    if ((p - centre).squaredNorm() <= radius * radius) {
      mean += p;
      ++inside;
    }
  if (inside < 12) return -1;
  mean /= static_cast<double>(inside);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3d& p : pts)
    if ((p - centre).squaredNorm() <= radius * radius) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Vec3d w = eig.eigenvectors().col(0), u = eig.eigenvectors().col(2), v = eig.eigenvectors().col(1);
  std::vector<Eigen::Matrix<double, 1, 6>> rows;
  std::vector<double> heights;
  for (const Vec3d& p : pts) {
    const Vec3d d = p - mean, c = p - centre;
    const double along = c.squaredNorm() - c.dot(w) * c.dot(w);
    if (along > radius * radius) continue;
    const double x = d.dot(u), y = d.dot(v);
    rows.push_back((Eigen::Matrix<double, 1, 6>() << 1, x, y, x * x, x * y, y * y).finished());
    heights.push_back(d.dot(w));
  }
  const auto n = static_cast<Eigen::Index>(rows.size());
  if (n < 12) return -1;
  Eigen::MatrixXd a(n, 6);
  Eigen::VectorXd b(n);
  for (Eigen::Index m = 0; m < n; ++m) {
    a.row(m) = rows[static_cast<std::size_t>(m)];
    b(m) = heights[static_cast<std::size_t>(m)];
  }
  const Eigen::VectorXd coef = a.colPivHouseholderQr().solve(b);
  dof = static_cast<double>(n - 6);
  const Eigen::VectorXd r = a * coef - b;
  const double both = std::sqrt(r.squaredNorm() / dof);
  // Both faces of a thin shell (a blade, a wall a few noise widths thick) in the cylinder: the
  // fit runs between them and reads half the thickness as noise (the turbine's shell at 0.5%
  // noise: 2.7 times the noise). The residuals then fall in two groups, one per face.
  double one = 0, one_dof = 0;
  if (one_face_residual(a, b, r, centre - mean, u, v, w, coef, one, one_dof) && one < 0.5 * both) {
    dof = one_dof;
    return one;
  }
  return both;
}

// The noise from the residuals of the sample: their lower quartile, over the lower quartile of an
// RMS of pure Gaussian noise with the median degrees of freedom (Wilson-Hilferty's cube root of
// chi-square). A quartile, not the median: structure the quadric cannot follow (gear teeth, small
// fillets, a crease) only adds to a residual, so the quieter quarter of the surface tells the
// noise, and on a part made mostly of small faces the median reads their shape as noise.
double noise_from_residuals(const KdTree& tree, const std::vector<std::uint32_t>& sample, double radius,
                            const std::vector<std::uint8_t>& skip) {
  std::vector<double> rms(sample.size(), -1), dofs(sample.size(), 0);
  const auto& points = tree.cloud().points;
#pragma omp parallel
  {
    std::vector<Neighbour> found;
    std::vector<Vec3d> pts;
#pragma omp for schedule(static)
    for (std::int64_t s = 0; s < static_cast<std::int64_t>(sample.size()); ++s) {
      const Vec3f& centre = points[sample[static_cast<std::size_t>(s)]];
      gather(tree, centre, 1.5 * radius, skip, found, pts);
      const auto k = static_cast<std::size_t>(s);
      rms[k] = quadric_residual(pts, centre.cast<double>(), radius, dofs[k]);
    }
  }
  std::vector<double> told, dof;
  for (std::size_t k = 0; k < rms.size(); ++k)
    if (rms[k] >= 0) {
      told.push_back(rms[k]);
      dof.push_back(dofs[k]);
    }
  if (told.empty()) return 0;
  const auto quartile = told.begin() + static_cast<std::ptrdiff_t>(told.size() / 4);
  std::nth_element(told.begin(), quartile, told.end());
  const double v = 2 / (9 * upper_median(dof)), z = -0.6745;  // z: the standard normal's lower quartile
  const double cube = 1 - v + z * std::sqrt(v);
  return *quartile / std::sqrt(cube * cube * cube);
}

// p moved along `normal` onto the weighted least-squares quadric height field over the plane
// (centre, normal); onto the plane itself where the weights are too few for a quadric. A plane
// alone would pull a curved face in by its sagitta over the disc.
Vec3d on_weighted_quadric(const std::vector<Vec3d>& pts, const std::vector<double>& weight, const Vec3d& centre,
                          const Vec3d& normal, const Vec3d& p) {
  const Vec3d helper = std::abs(normal.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
  const Vec3d u = normal.cross(helper).normalized(), v = normal.cross(u);
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
  double total = 0, total2 = 0;
  for (std::size_t m = 0; m < pts.size(); ++m) {
    const Vec3d d = pts[m] - centre;
    const double x = d.dot(u), y = d.dot(v);
    Eigen::Matrix<double, 6, 1> row;
    row << 1, x, y, x * x, x * y, y * y;
    ata += weight[m] * row * row.transpose();
    atb += weight[m] * d.dot(normal) * row;
    total += weight[m];
    total2 += weight[m] * weight[m];
  }
  const double on_plane = (p - centre).dot(normal);
  // Kish's effective count: a quadric needs well over its 6 unknowns.
  if (!(total2 > 0) || total * total / total2 < 15) return p - on_plane * normal;
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> solve(ata);
  if (solve.info() != Eigen::Success) return p - on_plane * normal;
  const Eigen::Matrix<double, 6, 1> c = solve.solve(atb);
  const Vec3d d = p - centre;
  const double x = d.dot(u), y = d.dot(v);
  const double height = c(0) + c(1) * x + c(2) * y + c(3) * x * x + c(4) * x * y + c(5) * y * y;
  if (!std::isfinite(height)) return p - on_plane * normal;
  return p + (height - on_plane) * normal;
}

}  // namespace

NoiseSigma noise_sigma(const KdTree& tree, double spacing, const std::vector<std::uint8_t>& skip,
                       const std::vector<std::uint32_t>& order) {
  if (!(spacing > 0) || !std::isfinite(spacing))
    throw Error("noise_sigma: spacing=" + estimate_detail::num(spacing) + " must be positive and finite");
  const std::size_t n = tree.size();
  if (!skip.empty() && skip.size() != n)
    throw Error("noise_sigma: " + std::to_string(skip.size()) + " skip flags for " + std::to_string(n) + " points");
  // Strided in input order, not in the tree's (axis-bound) order: the same sample in any pose.
  std::vector<std::uint32_t> kept;
  for (std::uint32_t i : order.empty() ? in_input_order(tree.cloud()) : order) {
    if (i >= n) throw Error("noise_sigma: point " + std::to_string(i) + " of the order is outside the cloud");
    if (!skipped(skip, i)) kept.push_back(i);
  }
  std::vector<std::uint32_t> sample;
  const std::size_t stride = std::max<std::size_t>(1, kept.size() / 4096);
  for (std::size_t s = 0; s < kept.size(); s += stride) sample.push_back(kept[s]);

  NoiseSigma out;
  const double min_radius = 2.5 * spacing, max_radius = 16 * spacing;
  double radius = min_radius;
  for (int round = 1; round <= 8; ++round) {
    out.sigma = noise_from_residuals(tree, sample, radius, skip);
    out.radius = radius;
    out.rounds = round;
    const double next = std::clamp(4 * out.sigma, min_radius, max_radius);
    if (std::abs(next - radius) <= 0.02 * radius) break;
    radius = next;
  }
  return out;
}

std::vector<Vec3f> denoise_on_planes(const KdTree& tree, const DenoiseOptions& o, const std::vector<std::uint8_t>& skip) {
  if (!(o.sigma > 0) || !std::isfinite(o.sigma))
    throw Error("denoise_on_planes: sigma=" + estimate_detail::num(o.sigma) + " must be positive and finite");
  if (!(o.radius_sigmas >= 1 && o.radius_sigmas <= 10))
    throw Error("denoise_on_planes: radius_sigmas=" + estimate_detail::num(o.radius_sigmas) + " is outside [1, 10]");
  if (!(o.min_radius >= 0) || !std::isfinite(o.min_radius) || o.min_radius > 20 * o.radius_sigmas * o.sigma)
    throw Error("denoise_on_planes: min_radius=" + estimate_detail::num(o.min_radius) +
                " must be >= 0 and at most 20 x radius_sigmas x sigma");
  if (o.iterations < 1 || o.iterations > 20)
    throw Error("denoise_on_planes: iterations=" + std::to_string(o.iterations) + " is outside [1, 20]");
  if (!(o.residual_sigmas >= 0.5 && o.residual_sigmas <= 10))
    throw Error("denoise_on_planes: residual_sigmas=" + estimate_detail::num(o.residual_sigmas) + " is outside [0.5, 10]");
  const auto& points = tree.cloud().points;
  const std::size_t n = points.size();
  if (!skip.empty() && skip.size() != n)
    throw Error("denoise_on_planes: " + std::to_string(skip.size()) + " skip flags for " + std::to_string(n) + " points");
  std::vector<Vec3f> out(points);
  const double radius = std::max(o.radius_sigmas * o.sigma, o.min_radius);
  const double spatial = 1 / (0.5 * radius * radius);
  const double residual = 1 / (o.residual_sigmas * o.sigma * o.residual_sigmas * o.sigma);
#pragma omp parallel
  {
    std::vector<Neighbour> found;
    std::vector<Vec3d> pts;
    std::vector<double> near, weight;
#pragma omp for schedule(dynamic, 256)
    for (std::int64_t s = 0; s < static_cast<std::int64_t>(n); ++s) {
      const auto i = static_cast<std::uint32_t>(s);
      if (skipped(skip, i)) continue;
      const Vec3d p = points[i].cast<double>();
      gather(tree, points[i], radius, skip, found, pts);
      if (pts.size() < 6) continue;
      near.resize(pts.size());
      for (std::size_t m = 0; m < pts.size(); ++m) near[m] = std::exp(-(pts[m] - p).squaredNorm() * spatial);
      weight = near;
      Vec3d centre = p, normal = Vec3d::Zero();
      for (int round = 0; round < o.iterations; ++round) {
        double total = 0;
        Vec3d mean = Vec3d::Zero();
        for (std::size_t m = 0; m < pts.size(); ++m) {
          mean += weight[m] * pts[m];
          total += weight[m];
        }
        if (!(total > 0)) break;
        mean /= total;
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (std::size_t m = 0; m < pts.size(); ++m) cov += weight[m] * (pts[m] - mean) * (pts[m] - mean).transpose();
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
        centre = mean;
        normal = eig.eigenvectors().col(0);
        // The first plane through the point's own height: where the disc holds both faces of a
        // sheet thinner than itself, the mean lies between them and would flatten the sheet
        // into its middle; started at the point, the weights settle on the point's own face.
        if (round == 0) centre += (p - mean).dot(normal) * normal;
        for (std::size_t m = 0; m < pts.size(); ++m) {
          const double r = (pts[m] - centre).dot(normal);
          weight[m] = near[m] * std::exp(-r * r * residual);
        }
      }
      if (!(normal.squaredNorm() > 0.5)) continue;
      out[i] = on_weighted_quadric(pts, weight, centre, normal, p).cast<float>();
    }
  }
  return out;
}

}  // namespace cloudcurves
