#pragma once
// The paper's test surface (method.md A.3): a bicubic B-spline patch with clamped uniform knots, with
// its exact geometry (point, derivatives, normal, curvature, ray intersection, closest point) as
// the ground truth for projection error R and curvature tests.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/sample/options.h>

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace cloudcurves::sample {

struct PatchDerivatives {
  Vec3d s, su, sv, suu, suv, svv;  // S and its partial derivatives (per unit of u and v)
};

// Principal curvatures (1/length), k1 >= k2, convex positive with respect to the patch normal
// (a sphere seen with outward normal has +1/R), and unit principal directions in 3D.
struct PatchCurvature {
  double k1 = 0, k2 = 0;
  Vec3d d1 = Vec3d::Zero(), d2 = Vec3d::Zero();
};

struct PatchHit {
  double t = 0;       // the hit is p + t n
  double u = 0, v = 0;
  Vec3d point = Vec3d::Zero();
};

struct PatchClosest {
  double u = 0, v = 0;
  Vec3d point = Vec3d::Zero();
  double distance = 0;
};

// Bicubic (degree 3 x 3) B-spline surface S(u, v), (u, v) in [0, 1]^2, clamped uniform knots.
// Outside [0, 1] the end polynomial pieces are continued (Newton steps may leave the domain);
// every query that reports a hit keeps only parameters inside [0, 1]^2.
class BSplinePatch {
 public:
  // control[i + nu * j] is the control point in row i along u, column j along v; nu, nv >= 4.
  // Throws Error for a size mismatch, too few points or non-finite coordinates.
  BSplinePatch(std::vector<Vec3d> control, int nu, int nv);

  int nu() const { return nu_; }
  int nv() const { return nv_; }
  const std::vector<Vec3d>& control() const { return control_; }

  Vec3d point(double u, double v) const;
  PatchDerivatives derivatives(double u, double v) const;
  // S, Su and Sv only (cheaper): the second-derivative fields of the result are zero.
  PatchDerivatives first_derivatives(double u, double v) const;
  // (Su x Sv) / |Su x Sv|. For paper_test_surface() this points to -y, out of the convex side.
  Vec3d normal(double u, double v) const;
  // |Su x Sv|, the area element: dA = area_element du dv.
  double area_element(double u, double v) const;
  PatchCurvature curvature(double u, double v) const;

  // Bounding box of the surface (not of the control net), found by a grid search refined around
  // each extreme: accurate to about 1e-9 of its size.
  const Box3d& bounding_box() const { return box_; }
  // Surface area by 8-point Gauss-Legendre quadrature on every knot span.
  double area() const;
  // An upper bound of area_element over [0, 1]^2 (used for rejection sampling).
  double max_area_element() const { return max_element_; }

  // Intersection of the line p + t n (|n| > 0, any t) with the patch, by Newton iteration on
  // S(u, v) = p + t n started from every coarse surface cell the line passes near. Returns the
  // intersection with the smallest |t|, or nullopt when the line misses the patch (or only grazes
  // an edge tangentially, where Newton cannot converge). Converged hits satisfy
  // |S(u, v) - p - t n| < 1e-10 (cloud units).
  std::optional<PatchHit> intersect_line(const Vec3d& p, const Vec3d& n) const;
  // As intersect_line, for the ray t >= 0 only: the hit with the smallest non-negative t.
  std::optional<PatchHit> intersect_ray(const Vec3d& p, const Vec3d& n) const;
  // Closest point of the patch to p (grid start, then projected Newton with the domain as bounds).
  PatchClosest closest_point(const Vec3d& p) const;

 private:
  std::vector<PatchHit> line_hits(const Vec3d& p, const Vec3d& n) const;

  int nu_, nv_;
  std::vector<Vec3d> control_;
  std::vector<double> knots_u_, knots_v_;
  Box3d box_;
  double max_element_ = 0;
  // Coarse cells for ray and closest-point starts.
  struct Cell {
    Vec3d centre;
    double radius;
    double u, v;
  };
  int grid_ = 0;
  std::vector<Cell> cells_;
  std::vector<Vec3d> grid_points_;  // (grid_ * 4 + 1)^2 points, row-major in v
};

// The method.md A.3 test surface: 7 x 5 control points, a doubly curved shoe-upper-like sheet whose
// surface bounding box is exactly [0, 246] x [0, 38] x [0, 102] mm (x along u, z along v).
const BSplinePatch& paper_test_surface();

// Area-uniform samples of the patch (rejection on the area element), with SampleOptions' noise
// and normals. Throws Error for bad options.
Cloud sample_bspline_patch(const BSplinePatch& patch, const SampleOptions& options = {});
// Samples of paper_test_surface().
Cloud sample_bspline_patch(const SampleOptions& options = {});

// The same cloud together with the exact (u, v) of every point and its exact (double) position
// before noise: ground truth for tests of projection and curvature.
struct PatchSamples {
  Cloud cloud;
  std::vector<Eigen::Vector2d> uv;
  std::vector<Vec3d> exact;  // S(u, v), before noise and float rounding
};
PatchSamples sample_bspline_patch_with_params(const BSplinePatch& patch, const SampleOptions& options = {});

}  // namespace cloudcurves::sample
