#pragma once
// Directed projection of a vertex <p, n> onto a cloud: the paper's PointProjection (method.md A.1-A.3)
// with a fast path that gives the paper's answer, and a robust method beyond the paper. All
// points and rays are in the cloud's local frame (world = cloud.origin + local; convert rays with
// world_to_local of ray.h). See docs/projection.md for the acceleration, its tolerance, the miss
// test and measured accuracy.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/project/ray.h>

#include <cstddef>
#include <limits>
#include <memory>
#include <vector>

namespace cloudcurves {

// The robust method's local surface fit (docs/projection.md).
struct LocalFitOptions {
  int neighbours = 32;        // k nearest points of the estimate fitted at first; >= 3 (6 for a
                              // quadric). Enough on thin clouds (the error there is ~1e-4 spacings)
  int max_neighbours = 1024;  // thick clouds: k doubles up to this (see noise_ratio)
  double noise_ratio = 16;    // k doubles while the neighbourhood radius is below noise_ratio x the
                              // fit's residual RMS: the error of the fitted surface falls as
                              // residual / sqrt(k), and a neighbourhood not much wider than the
                              // cloud is thick has no reliable tangent plane. 0: k stays fixed
  int max_iterations = 30;    // fit-intersect-move steps before giving up (status iteration_cap)
  double eps = 1e-6;          // stop when the estimate moves less than this along the ray (units)
};

// The moment hierarchy that speeds up the paper method (docs/projection.md).
struct MomentTreeOptions {
  int leaf_size = 16;  // points per leaf; 8-32 give about the same projection times
};

class MomentTree;  // internal to the library

enum class ProjectionMethod {
  paper,   // method.md A.3 exactly: eq. 9 weights with length scale h, shrinking sub-cloud
  robust,  // start where the line, nearest the vertex in either direction, comes within the miss
           // distance of a point; then intersect it with a local quadric fit of the points around
           // the estimate, to a fixed point (LocalFitOptions). Far more accurate on thin and thick
           // clouds, and reliable from a camera's distance
};

enum class ProjectionStatus {
  converged,      // |pp - p| < eps (robust: the local fit's fixed point, within eps)
  cloud_point,    // paper: a_max == 1, p sits on cloud point k and the result is p_k
  iteration_cap,  // max_iterations without stopping; point is the last estimate (still useful)
  miss,           // the result lies farther than the miss distance from every cloud point (the
                  // ray passes nowhere near the cloud), or (robust) the line never comes within the
                  // miss distance of a point or runs parallel to the local surface; point and t NaN
};

// "converged", "cloud-point", "iteration-cap", "miss"; "robust", "paper" (the table of names.h).
const char* to_string(ProjectionStatus status);
const char* to_string(ProjectionMethod method);

struct ProjectionOptions {
  ProjectionMethod method = ProjectionMethod::robust;  // robust: more accurate everywhere we measured
  double h = 1.0;             // paper: length scale of eq. 9 in cloud units, a_m = 1 / (1 +
                              // (|p_m - p|^2 + |(p_m - p) x n|^2) / h^2); 1 reproduces the paper (mm)
  double eps = 1e-6;          // stop when |pp - p| < eps (cloud units; the paper's 1e-6 mm)
  int max_iterations = 100;   // paper iterations before status iteration_cap (the paper needed 4-17,
                              // once 76)
  double miss_distance = 0;   // > 0: a result farther than this from its nearest cloud point is a
                              // miss; 0: miss_spacings * the context's spacing
  double miss_spacings = 5;   // a result on a sampled surface is almost never (odds ~1e-8 for
                              // uniform samples) farther than 5 mean spacings from every point
  double opening = 0.25;      // fast path only: a node of radius r whose centroid has eq. 9 distance
                              // q is summed in bulk (second-order moments) when sqrt(2) r <=
                              // opening * a_max^(1/8) * sqrt(h^2 + q); 0 sums every point exactly
  LocalFitOptions fit;        // robust method's fit; fit.eps is replaced by eps
};

struct ProjectionResult {
  Vec3d point = Vec3d::Constant(std::numeric_limits<double>::quiet_NaN());  // pp; NaN for a miss
  double t = std::numeric_limits<double>::quiet_NaN();  // pp = p + t * n / |n| (cloud_point: the
                                                        // cloud point's parameter along the ray)
  int iterations = 0;             // paper iterations (robust: fit steps)
  std::size_t subcloud_size = 0;  // points in the last sub-cloud (robust: in the last fit)
  double nearest_distance = std::numeric_limits<double>::quiet_NaN();  // from the result (before
                                  // a miss blanked it) to its nearest cloud point: the miss test;
                                  // NaN if there was none (robust: the line never came near)
  ProjectionStatus status = ProjectionStatus::miss;
};

// method.md A.2, eq. 9 with length scale h: the weight of cloud point `point` for the vertex
// <p, n>, 1 / (1 + (|point - p|^2 + |(point - p) x n|^2) / h^2), in (0, 1]. `unit_n` must be unit
// (not checked: this is the inner loop); h > 0 (not checked).
double projection_weight(const Vec3d& point, const Vec3d& p, const Vec3d& unit_n, double h);

struct DirectedProjection {
  Vec3d point = Vec3d::Zero();  // pp = p + t n / |n|
  double t = 0;
  double c0 = 0;                // sum of the weights (eq. 4)
};

// method.md A.1, eqs. 3-4: the point of the line <vertex.origin, vertex.direction> minimising
// sum_m w_m |pp - p_m|^2, i.e. the orthogonal projection of the weighted centroid onto the line.
// The direction need not be unit (it is normalised). Throws Error for a zero or non-finite
// direction or origin, a size mismatch, a negative or non-finite weight, or weights summing to 0.
DirectedProjection directed_projection(const std::vector<Vec3d>& points, const std::vector<double>& weights,
                                       const Ray& vertex);

struct ProjectionContextOptions {
  double spacing = 0;   // mean point spacing (cloud units) for the miss test; 0: mean_spacing()
                        // of the k-d tree (0 for one point: the miss distance is then h)
  MomentTreeOptions tree;
};

// Everything the projections need about one cloud, built once: a k-d tree (nearest points), the
// moment hierarchy (fast first iteration) and the spacing. Holds a view of the cloud, which must
// outlive the context and must not change while it exists. Const member functions and the
// projection functions below are thread-safe.
class ProjectionContext {
 public:
  // Builds its own k-d tree. Throws Error for an empty cloud, non-finite points or a negative or
  // non-finite spacing option. A one-point cloud is allowed (see docs/projection.md).
  explicit ProjectionContext(const Cloud& cloud, const ProjectionContextOptions& options = {});
  // Borrows `tree` (built over this same cloud), which must outlive the context.
  ProjectionContext(const Cloud& cloud, const KdTree& tree, const ProjectionContextOptions& options = {});
  ~ProjectionContext();
  ProjectionContext(ProjectionContext&&) noexcept;
  ProjectionContext& operator=(ProjectionContext&&) noexcept;

  const Cloud& cloud() const { return *cloud_; }
  const KdTree& tree() const { return *tree_; }
  const MomentTree& moments() const { return *moments_; }  // for the library's projections
  double spacing() const { return spacing_; }
  // Miss distance that `options` imply for this cloud (see ProjectionOptions::miss_distance).
  double miss_distance(const ProjectionOptions& options) const;
  // Bytes held by the context (moment tree, and the k-d tree when it owns one).
  std::size_t memory_bytes() const;

 private:
  const Cloud* cloud_;
  std::unique_ptr<KdTree> own_tree_;
  const KdTree* tree_;
  std::unique_ptr<const MomentTree> moments_;
  double spacing_ = 0;
};

// Projects the vertex <ray.origin, ray.direction> onto the cloud (method.md A.3 for method paper;
// see ProjectionMethod for robust). The direction need not be unit: it is normalised. Throws
// Error (naming the argument) for a zero or non-finite direction, a non-finite origin or bad
// options; numerical outcomes (miss, iteration cap) are reported in status.
ProjectionResult project_point(const ProjectionContext& context, const Ray& ray, const ProjectionOptions& options = {});

// Projects many rays in parallel; result i belongs to rays[i] and does not depend on the thread
// count. All rays are checked before any is projected (the Error names the first bad index).
std::vector<ProjectionResult> project_points(const ProjectionContext& context, const std::vector<Ray>& rays,
                                             const ProjectionOptions& options = {});

// The plain O(N)-per-iteration implementation of the same methods (straight loops over the
// cloud, double accumulation, brute-force nearest points): the ground truth the fast path is
// tested against. Uses only context.cloud(), its spacing and its box; options.opening is ignored.
ProjectionResult project_point_reference(const ProjectionContext& context, const Ray& ray,
                                         const ProjectionOptions& options = {});

}  // namespace cloudcurves
