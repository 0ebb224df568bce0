#pragma once
// Normals by principal component analysis (method.md B.1): at each point, the eigenvector of the
// smallest eigenvalue of the covariance of the point and its neighbours; optionally refined by a
// local quadric fit. The sign is whatever the solver gives (deterministic, not oriented): see
// orientation.h.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/progress.h>
#include <cloudcurves/estimate/neighbours.h>

#include <Eigen/Core>
#include <vector>

namespace cloudcurves {

// Eigen-decomposition of a symmetric 3x3 matrix: the closed form (Eigen's
// SelfAdjointEigenSolver::computeDirect, double precision), and Eigen's iterative QL solver where
// the two smallest eigenvalues are within 1e-3 of the largest of each other, where the closed
// form loses accuracy (see pca_normal).
struct PlaneFit {
  Vec3d normal = Vec3d::Zero();           // unit eigenvector of the smallest eigenvalue
  Vec3d eigenvalues = Vec3d::Zero();      // ascending
  bool degenerate = true;                 // no tangent plane: see pca_normal
};

// The smallest-eigenvalue eigenvector of `covariance` (symmetric, positive semi-definite; only
// its lower triangle is read). degenerate is true, and normal NaN, when the point set has no
// plane: all points coincide (largest eigenvalue 0 or not finite) or they lie on a line (middle
// eigenvalue at most 1e-10 of the largest, i.e. the set is less than 1e-5 as wide as it is long).
PlaneFit pca_normal(const Eigen::Matrix3d& covariance);

// The PCA plane of the `count` points points[indices[0..count)]: their centroid and pca_normal of
// their covariance about it (degenerate for fewer than 3 points).
struct LocalPlane {
  Vec3d centroid = Vec3d::Zero();
  PlaneFit fit;
};
LocalPlane fit_local_plane(const Vec3f* points, const std::uint32_t* indices, std::size_t count);

enum class NormalMethod {
  pca,      // method.md B.1 as written
  quadric,  // PCA, then the normal at p of the least-squares quadric
            //   w = c0 + a u + b v + A/2 u^2 + B u v + C/2 v^2
            // over the same points in the PCA frame (a degree-2 jet, Cazals & Pouget 2005):
            // (-a, -b, 1) normalised. PCA tilts by about curvature x the neighbourhood's
            // asymmetry (0.3 degrees on average for 30 neighbours on a sphere sampled at 20k
            // points); the quadric's normal is ~100x closer there, which the cubic fit of method.md B.4
            // needs (see docs/curvature.md). Falls back to PCA where the 6 x 6 system is singular.
};

// The normal of points[i] and its neighbours (row i of `neighbours`, all of them), for every
// point: unit vectors, NaN where pca_normal is degenerate. Moments are accumulated in double about
// points[i]. `points` may differ from the cloud the neighbours were found in (the pipeline
// re-estimates normals on the smoothed points over the same neighbours). Parallel; the result
// does not depend on the thread count. Throws Error if the table and the points differ in size.
std::vector<Vec3f> estimate_normals(const std::vector<Vec3f>& points, const NeighbourIndices& neighbours,
                                    NormalMethod method = NormalMethod::pca, const ProgressFn& progress = {});

// The quadric step of NormalMethod::quadric alone, in the frame of a given normal per point
// (`frames`, unit or NaN; e.g. PCA normals of the cloud before smoothing: the fit's linear terms
// absorb a small tilt of the frame, so it need not be recomputed). Returns unit normals, each on
// the side of its frame normal (so an oriented frame stays oriented); NaN where the frame is NaN;
// the frame itself where the system is singular. Parallel; thread-count invariant. Throws Error
// for arrays of different sizes.
std::vector<Vec3f> refine_normals(const std::vector<Vec3f>& points, const NeighbourIndices& neighbours,
                                  const std::vector<Vec3f>& frames, const ProgressFn& progress = {});

}  // namespace cloudcurves
