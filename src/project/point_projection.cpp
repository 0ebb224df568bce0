// PointProjection (method.md A.1-A.3): the plain reference, the fast path over the moment tree, the
// robust method's driver, and the batch.
#include <cloudcurves/project/projection.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>
#include <cloudcurves/estimate/normals.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <optional>
#include <queue>
#include <sstream>
#include <string>
#include <vector>

namespace cloudcurves {

const char* to_string(ProjectionStatus status) {
  switch (status) {
    case ProjectionStatus::converged: return "converged";
    case ProjectionStatus::cloud_point: return "cloud_point";
    case ProjectionStatus::iteration_cap: return "iteration_cap";
    case ProjectionStatus::miss: return "miss";
  }
  return "unknown";
}

const char* to_string(ProjectionMethod method) {
  switch (method) {
    case ProjectionMethod::paper: return "paper";
    case ProjectionMethod::robust: return "robust";
  }
  return "unknown";
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
// Shared pieces. Both implementations compute every per-point weight with these two functions, so
// a point's membership test gives the same bits in both.

// The eq. 9 distance |v|^2 + |v x n|^2, squared distance to p plus to the axis, written as
// 2 |v|^2 - (v . n)^2 (the same for unit n; cheaper, and never below |v|^2, so no cancellation).
inline double eq9_q(const Vec3d& v, const Vec3d& n) {
  const double vn = v.dot(n);
  return 2.0 * v.squaredNorm() - vn * vn;
}
inline double eq9_weight(double q, double inv_h2) { return 1.0 / (1.0 + q * inv_h2); }

// eq. 11, clamped to a_max: rounding in a_mean = c0 / count can lift the limit above a_max when
// all weights are equal, which would empty the sub-cloud.
inline double next_limit(double a_mean, double a_max, int iteration) {
  const double limit = iteration < 9 ? a_mean + (a_max - a_mean) / (10 - iteration) : a_mean + (a_max - a_mean) / 2;
  return std::min(limit, a_max);
}

Vec3d unit_direction(const Ray& ray, const char* function, const std::string& which = "ray") {
  if (!ray.origin.allFinite())
    throw Error(std::string(function) + ": " + which + ".origin=" + format_point(ray.origin) + " is not finite");
  const double norm = ray.direction.norm();
  if (!ray.direction.allFinite() || !(norm > 0) || !std::isfinite(norm))
    throw Error(std::string(function) + ": " + which + ".direction=" + format_point(ray.direction) +
                " is zero or not finite");
  return ray.direction / norm;
}

void require(bool ok, const char* function, const char* name, double value, const char* what) {
  if (ok) return;
  std::ostringstream msg;
  msg << function << ": options." << name << "=" << value << " " << what;
  throw Error(msg.str());
}

void validate(const ProjectionOptions& o, const char* fn) {
  require(o.h > 0 && std::isfinite(o.h), fn, "h", o.h, "must be positive and finite");
  require(o.eps > 0 && std::isfinite(o.eps), fn, "eps", o.eps, "must be positive and finite");
  require(o.max_iterations >= 1, fn, "max_iterations", o.max_iterations, "must be at least 1");
  require(o.miss_distance >= 0 && std::isfinite(o.miss_distance), fn, "miss_distance", o.miss_distance,
          "must be non-negative and finite");
  require(o.miss_spacings > 0 && std::isfinite(o.miss_spacings), fn, "miss_spacings", o.miss_spacings,
          "must be positive and finite");
  require(o.opening >= 0 && o.opening <= 1, fn, "opening", o.opening, "must be in [0, 1]");
  require(o.fit.neighbours >= 3, fn, "fit.neighbours", o.fit.neighbours, "must be at least 3");
  require(o.fit.max_neighbours >= o.fit.neighbours, fn, "fit.max_neighbours", o.fit.max_neighbours,
          "must be at least fit.neighbours");
  require(o.fit.noise_ratio >= 0 && std::isfinite(o.fit.noise_ratio), fn, "fit.noise_ratio", o.fit.noise_ratio,
          "must be non-negative and finite");
  require(o.fit.max_iterations >= 1, fn, "fit.max_iterations", o.fit.max_iterations, "must be at least 1");
  require(o.method == ProjectionMethod::paper || o.method == ProjectionMethod::robust, fn, "method",
          static_cast<int>(o.method), "is not a ProjectionMethod");
}

}  // namespace

double projection_weight(const Vec3d& point, const Vec3d& p, const Vec3d& unit_n, double h) {
  return eq9_weight(eq9_q(point - p, unit_n), 1.0 / (h * h));
}

DirectedProjection directed_projection(const std::vector<Vec3d>& points, const std::vector<double>& weights,
                                       const Ray& vertex) {
  const char* fn = "directed_projection";
  const Vec3d n = unit_direction(vertex, fn, "vertex");
  if (points.size() != weights.size())
    throw Error(std::string(fn) + ": " + std::to_string(points.size()) + " points but " + std::to_string(weights.size()) +
                " weights");
  DirectedProjection out;
  Vec3d c = Vec3d::Zero();
  for (std::size_t m = 0; m < points.size(); ++m) {
    if (!(weights[m] >= 0) || !std::isfinite(weights[m])) {
      std::ostringstream msg;
      msg << fn << ": weights[" << m << "]=" << weights[m] << " is negative or not finite";
      throw Error(msg.str());
    }
    if (!points[m].allFinite()) throw Error(std::string(fn) + ": points[" + std::to_string(m) + "] is not finite");
    out.c0 += weights[m];
    c += weights[m] * points[m];
  }
  if (!(out.c0 > 0)) throw Error(std::string(fn) + ": the weights sum to 0 (no points, or all weights 0)");
  out.t = (c.dot(n) - out.c0 * vertex.origin.dot(n)) / out.c0;  // eq. 3 with |n| = 1
  out.point = vertex.origin + out.t * n;
  return out;
}

namespace {

// What the paper's iteration returns before the miss test.
struct PaperOutcome {
  Vec3d point = Vec3d::Constant(kNaN);
  double t = kNaN;
  int iterations = 0;
  std::size_t subcloud = 0;
  ProjectionStatus status = ProjectionStatus::iteration_cap;
};

// ---------------------------------------------------------------------------------------------
// Reference: method.md A.3 as written, O(N) per iteration.

PaperOutcome paper_reference(const Cloud& cloud, const Vec3d& p0, const Vec3d& n, double h, double eps, int cap) {
  const double inv_h2 = 1.0 / (h * h);
  std::vector<std::uint32_t> sub(cloud.size());
  std::iota(sub.begin(), sub.end(), 0u);
  std::vector<double> a(cloud.size());
  PaperOutcome out;
  Vec3d p = p0;
  double t_total = 0;
  for (int K = 1; K <= cap; ++K) {
    double c0 = 0;
    Vec3d c = Vec3d::Zero();
    double a_max = -1;
    std::uint32_t k_max = 0;
    for (std::size_t i = 0; i < sub.size(); ++i) {
      const Vec3d pm = cloud.points[sub[i]].cast<double>();
      a[i] = eq9_weight(eq9_q(pm - p, n), inv_h2);
      c0 += a[i];
      c += a[i] * pm;
      if (a[i] > a_max) {  // strict: the first (smallest index) of equal weights wins
        a_max = a[i];
        k_max = sub[i];
      }
    }
    const double t = (c.dot(n) - c0 * p.dot(n)) / c0;  // eq. 3 with |n| = 1
    const Vec3d pp = p + t * n;
    out.iterations = K;
    out.subcloud = sub.size();
    t_total += t;
    if ((pp - p).norm() < eps) {
      out.point = pp;
      out.t = t_total;
      out.status = ProjectionStatus::converged;
      return out;
    }
    if (a_max == 1) {
      out.point = cloud.points[k_max].cast<double>();
      out.t = (out.point - p0).dot(n);
      out.status = ProjectionStatus::cloud_point;
      return out;
    }
    const double limit = next_limit(c0 / static_cast<double>(sub.size()), a_max, K);
    std::size_t kept = 0;
    for (std::size_t i = 0; i < sub.size(); ++i)
      if (a[i] >= limit) sub[kept++] = sub[i];
    sub.resize(kept);
    p = pp;
  }
  out.point = p;
  out.t = t_total;
  out.status = ProjectionStatus::iteration_cap;
  return out;
}

// Brute-force nearest cloud point distance (double).
double nearest_distance_reference(const Cloud& cloud, const Vec3d& x) {
  double best = kInf;
  for (const Vec3f& q : cloud.points) best = std::min(best, (q.cast<double>() - x).squaredNorm());
  return std::sqrt(best);
}

// ---------------------------------------------------------------------------------------------
// Fast path. Iteration K sums over the sub-cloud S_K = { m : a_m(p_j) >= limit_j, j < K }, where
// p_j is the vertex iteration j weighted with. While S_K is large it is never listed: the tree is
// walked with the constraints (whole nodes surely in or surely out are decided from bounds, the
// rest point by point, exactly as the reference), and nodes surely inside and far from p (in the
// eq. 9 metric) are summed in bulk from their moments. Once the previous sub-cloud is small it is
// listed and the iterations proceed exactly as in the reference.

constexpr std::size_t kListLimit = 2048;  // list the sub-cloud once the previous one is this small
constexpr int kMaxConstraints = 32;       // beyond this many tree-walk iterations, list anyway

struct Constraint {
  Vec3d p;        // vertex of that iteration
  double limit;   // a_m(p) >= limit keeps point m
  double q_in;    // points with q below this are surely in
  double q_out;   // points with q above this are surely out
  double root_in, root_out;  // their square roots, for the node tests
};

Constraint make_constraint(const Vec3d& p, double limit, double h2) {
  // a >= limit <=> q <= h2 (1/limit - 1) in exact arithmetic; the margins cover rounding of the
  // per-point weight (relative 1e-16, absolute near q = 0) and of the bounds.
  const double q = h2 * (1.0 / limit - 1.0);
  const double q_in = q * (1 - 1e-9) - 1e-12 * h2, q_out = q * (1 + 1e-9) + 1e-12 * h2;
  return {p, limit, q_in, q_out, std::sqrt(std::max(0.0, q_in)), std::sqrt(q_out)};
}

// Bounds of the eq. 9 distance q(x) = (x - c)^T M (x - c), M = 2I - n n^T, over a node's ball
// (centroid, radius r), given q at the centroid: in the metric of M the ball lies within distance
// sqrt(2) r of the centroid (M's largest eigenvalue is 2), so sqrt(q) varies by at most sqrt(2) r.
struct NodeBounds {
  double q_lo, q_hi;
};

inline NodeBounds node_q_bounds(double q_centroid, double radius) {
  const double root = std::sqrt(q_centroid), spread = 1.4142135623730951 * radius * (1 + 1e-12);
  const double lo = std::max(0.0, root - spread), hi = root + spread;
  return {lo * lo, hi * hi};
}

struct Sums {
  double c0 = 0;
  Vec3d s = Vec3d::Zero();  // sum a_m (p_m - p)
  std::size_t count = 0;
  double a_max = -1;
  std::uint32_t max_cloud_index = std::numeric_limits<std::uint32_t>::max();
  std::uint32_t max_pos = 0;    // tree position of the maximum
};

inline void take_max(Sums& sums, double a, std::uint32_t cloud_index, std::uint32_t pos) {
  if (a > sums.a_max || (a == sums.a_max && cloud_index < sums.max_cloud_index)) {
    sums.a_max = a;
    sums.max_cloud_index = cloud_index;
    sums.max_pos = pos;
  }
}

class FastPaper {
 public:
  FastPaper(const MomentTree& tree, const Vec3d& p0, const Vec3d& n, double h, double opening)
      : tree_(tree), nodes_(tree.nodes()), pts_(tree.points()), idx_(tree.cloud_index()), p0_(p0), n_(n),
        h2_(h * h), inv_h2_(1.0 / (h * h)), opening2_(opening * opening) {}

  PaperOutcome run(double eps, int cap) {
    PaperOutcome out;
    Vec3d p = p0_;
    double t_total = 0;
    std::size_t previous = tree_.size();
    bool listed = false;
    for (int K = 1; K <= cap; ++K) {
      if (!listed && (previous <= kListLimit || constraints_.size() >= static_cast<std::size_t>(kMaxConstraints))) {
        enumerate();
        listed = true;
      }
      Sums sums = listed ? list_sums(p) : walk_sums(p);
      const double t = sums.s.dot(n_) / sums.c0;  // eq. 3: (c . n - c0 p . n) / c0 with c - c0 p = s
      const Vec3d pp = p + t * n_;
      out.iterations = K;
      out.subcloud = sums.count;
      t_total += t;
      if ((pp - p).norm() < eps) {
        out.point = pp;
        out.t = t_total;
        out.status = ProjectionStatus::converged;
        return out;
      }
      if (sums.a_max == 1) {
        out.point = pts_[sums.max_pos].cast<double>();
        out.t = (out.point - p0_).dot(n_);
        out.status = ProjectionStatus::cloud_point;
        return out;
      }
      const double limit = next_limit(sums.c0 / static_cast<double>(sums.count), sums.a_max, K);
      if (listed) {
        std::size_t kept = 0;
        for (std::size_t i = 0; i < list_.size(); ++i)
          if (weights_[i] >= limit) list_[kept++] = list_[i];
        list_.resize(kept);
      } else {
        constraints_.push_back(make_constraint(p, limit, h2_));
      }
      previous = sums.count;
      p = pp;
    }
    out.point = p;
    out.t = t_total;
    out.status = ProjectionStatus::iteration_cap;
    return out;
  }

 private:
  using Mask = std::uint32_t;  // bit j set: constraint j still to be checked below this node

  // Classifies `node` against the constraints in `mask`: returns false if surely out; clears the
  // bits of the constraints it surely satisfies.
  bool classify(const MomentNode& node, Mask& mask) const {
    // sqrt(q) varies by at most sqrt(2) r over the node (see node_q_bounds); compared squared.
    const double spread = 1.4142135623730951 * node.radius * (1 + 1e-12);
    for (Mask m = mask; m != 0; m &= m - 1) {
      const int j = __builtin_ctz(m);
      const Constraint& c = constraints_[j];
      const double q = eq9_q(node.centroid - c.p, n_);
      const double out = c.root_out + spread;
      if (q > out * out) return false;
      const double in = c.root_in - spread;
      if (in > 0 && q < in * in) mask &= ~(Mask(1) << j);
    }
    return true;
  }

  bool passes(const Vec3d& pm, Mask mask) const {
    for (Mask m = mask; m != 0; m &= m - 1) {
      const Constraint& c = constraints_[__builtin_ctz(m)];
      // The weight decreases monotonically with q (also in floating point), so only q near the
      // limit needs the exact weight test the reference makes.
      const double q = eq9_q(pm - c.p, n_);
      if (q < c.q_in) continue;
      if (q > c.q_out || !(eq9_weight(q, inv_h2_) >= c.limit)) return false;
    }
    return true;
  }

  Mask all_constraints() const {
    return constraints_.empty() ? 0 : static_cast<Mask>((std::uint64_t(1) << constraints_.size()) - 1);
  }

  // Lists S_K (tree positions) from the constraints.
  void enumerate() {
    list_.clear();
    struct Item {
      std::uint32_t node;
      Mask mask;
    };
    std::vector<Item> stack{{0, all_constraints()}};
    while (!stack.empty()) {
      Item item = stack.back();
      stack.pop_back();
      const MomentNode& node = nodes_[item.node];
      if (!classify(node, item.mask)) continue;
      if (item.mask == 0) {
        for (std::uint32_t i = node.begin; i < node.end; ++i) list_.push_back(i);
      } else if (node.leaf()) {
        for (std::uint32_t i = node.begin; i < node.end; ++i)
          if (passes(pts_[i].cast<double>(), item.mask)) list_.push_back(i);
      } else {
        stack.push_back({node.right, item.mask});
        stack.push_back({item.node + 1, item.mask});
      }
    }
    std::sort(list_.begin(), list_.end());
  }

  Sums list_sums(const Vec3d& p) {
    Sums sums;
    weights_.resize(list_.size());
    for (std::size_t i = 0; i < list_.size(); ++i) {
      const Vec3d v = pts_[list_[i]].cast<double>() - p;
      const double a = eq9_weight(eq9_q(v, n_), inv_h2_);
      weights_[i] = a;
      sums.c0 += a;
      sums.s += a * v;
      take_max(sums, a, idx_[list_[i]], list_[i]);
    }
    sums.count = list_.size();
    return sums;
  }

  // Second-order far-field sum of a node (see docs/projection.md): with v the centroid offset,
  // b = M v (M = 2I - n n^T, so q(v) = v^T M v), g = h^2 + q(v) and C the central second moments,
  //   sum a   ~ (h^2/g) (N - tr(M C)/g + 4 b^T C b / g^2)
  //   sum a d ~ (h^2/g) (-2 C b / g)       (d = p_m - centroid)
  void bulk(const MomentNode& node, const Vec3d& v, double q, Sums& sums) const {
    const float* m = node.second;
    const double vn = v.dot(n_);
    const Vec3d b = 2.0 * v - vn * n_;
    const Vec3d cb(m[0] * b.x() + m[1] * b.y() + m[2] * b.z(), m[1] * b.x() + m[3] * b.y() + m[4] * b.z(),
                   m[2] * b.x() + m[4] * b.y() + m[5] * b.z());
    const Vec3d cn(m[0] * n_.x() + m[1] * n_.y() + m[2] * n_.z(), m[1] * n_.x() + m[3] * n_.y() + m[4] * n_.z(),
                   m[2] * n_.x() + m[4] * n_.y() + m[5] * n_.z());
    const double tr_mc = 2.0 * (m[0] + m[3] + m[5]) - n_.dot(cn);
    const double inv_g = 1.0 / (h2_ + q);
    const double a0 = h2_ * inv_g;
    const double c0 = a0 * (static_cast<double>(node.count()) - tr_mc * inv_g + 4.0 * b.dot(cb) * inv_g * inv_g);
    sums.c0 += c0;
    sums.s += c0 * v - (2.0 * a0 * inv_g) * cb;
    sums.count += node.count();
  }

  Sums walk_sums(const Vec3d& p) {
    Sums sums;
    // The exact a_max first (a best-first search over O(log N) nodes): it sets this iteration's
    // opening. A small a_max means the vertex is far from every point, the weights are nearly
    // uniform and the limit of eq. 11 falls in the thick of them, where a tiny error in c0 moves
    // many points across it; the opening shrinks there as a_max^(1/8), which costs little because
    // then every node is far.
    exact_max(p, sums);
    const double open2 = opening2_ * std::pow(sums.a_max, 0.25);
    struct Item {
      std::uint32_t node;
      Mask mask;
    };
    Item stack[128];
    int top = 0;
    stack[top++] = {0, all_constraints()};
    while (top > 0) {
      Item item = stack[--top];
      const MomentNode& node = nodes_[item.node];
      if (!classify(node, item.mask)) continue;
      if (item.mask == 0 && open2 > 0) {
        const Vec3d v = node.centroid - p;
        const double q = eq9_q(v, n_);
        if (2.0 * node.radius * node.radius <= open2 * (h2_ + q)) {
          bulk(node, v, q, sums);
          continue;
        }
      }
      if (node.leaf()) {
        for (std::uint32_t i = node.begin; i < node.end; ++i) {
          const Vec3d pm = pts_[i].cast<double>();
          if (item.mask != 0 && !passes(pm, item.mask)) continue;
          const Vec3d v = pm - p;
          const double a = eq9_weight(eq9_q(v, n_), inv_h2_);
          sums.c0 += a;
          sums.s += a * v;
          ++sums.count;
        }
      } else {
        stack[top++] = {node.right, item.mask};
        stack[top++] = {item.node + 1, item.mask};
      }
    }
    return sums;
  }

  // Best-first search of the exact maximum weight over S_K (ties: smallest cloud index).
  void exact_max(const Vec3d& p, Sums& sums) const {
    struct Item {
      double a_hi;
      std::uint32_t node;
      Mask mask;
      bool operator<(const Item& o) const { return a_hi < o.a_hi; }
    };
    std::priority_queue<Item> queue;
    auto push = [&](std::uint32_t id, Mask mask) {
      const MomentNode& node = nodes_[id];
      if (!classify(node, mask)) return;
      const double a_hi = eq9_weight(node_q_bounds(eq9_q(node.centroid - p, n_), node.radius).q_lo * (1 - 1e-12), inv_h2_);
      if (a_hi >= sums.a_max) queue.push({a_hi, id, mask});
    };
    push(0, all_constraints());
    while (!queue.empty()) {
      const Item item = queue.top();
      queue.pop();
      if (item.a_hi < sums.a_max) break;
      const MomentNode& node = nodes_[item.node];
      if (node.leaf()) {
        for (std::uint32_t i = node.begin; i < node.end; ++i) {
          const Vec3d pm = pts_[i].cast<double>();
          if (item.mask != 0 && !passes(pm, item.mask)) continue;
          take_max(sums, eq9_weight(eq9_q(pm - p, n_), inv_h2_), idx_[i], i);
        }
      } else {
        push(item.node + 1, item.mask);
        push(node.right, item.mask);
      }
    }
  }

  const MomentTree& tree_;
  const std::vector<MomentNode>& nodes_;
  const std::vector<Vec3f>& pts_;
  const std::vector<std::uint32_t>& idx_;
  Vec3d p0_, n_;
  double h2_, inv_h2_, opening2_;
  std::vector<Constraint> constraints_;
  std::vector<std::uint32_t> list_;
  std::vector<double> weights_;
};

inline double box_dist2(const MomentNode& node, const Vec3d& x) {
  double d2 = 0;
  for (int d = 0; d < 3; ++d) {
    const double gap = std::max({node.box_min[d] - x[d], x[d] - node.box_max[d], 0.0});
    d2 += gap * gap;
  }
  return d2;
}

// Distance from x to its nearest cloud point, depth first with the nearer child first and exact
// box distances for pruning (nanoflann's incremental bounds make queries from far away, such as
// a camera's near plane, several times slower).
double nearest_distance_fast(const MomentTree& tree, const Vec3d& x) {
  const auto& nodes = tree.nodes();
  const auto& pts = tree.points();
  double best = kInf;
  struct Item {
    std::uint32_t node;
    double d2;
  };
  Item stack[128];
  int top = 0;
  stack[top++] = {0, box_dist2(nodes[0], x)};
  while (top > 0) {
    const Item item = stack[--top];
    if (item.d2 >= best) continue;
    const MomentNode& node = nodes[item.node];
    if (node.leaf()) {
      for (std::uint32_t i = node.begin; i < node.end; ++i) best = std::min(best, (pts[i].cast<double>() - x).squaredNorm());
      continue;
    }
    const std::uint32_t left = item.node + 1, right = node.right;
    const double dl = box_dist2(nodes[left], x), dr = box_dist2(nodes[right], x);
    if (dl <= dr) {
      if (dr < best) stack[top++] = {right, dr};
      stack[top++] = {left, dl};
    } else {
      if (dl < best) stack[top++] = {left, dl};
      stack[top++] = {right, dr};
    }
  }
  return std::sqrt(best);
}

// ---------------------------------------------------------------------------------------------
// Both methods over either implementation.

ProjectionResult finish(PaperOutcome o, double nearest, double miss_distance) {
  ProjectionResult r;
  r.iterations = o.iterations;
  r.subcloud_size = o.subcloud;
  r.nearest_distance = nearest;
  if (!(nearest <= miss_distance)) {
    r.status = ProjectionStatus::miss;
    return r;
  }
  r.point = o.point;
  r.t = o.t;
  r.status = o.status;
  return r;
}

// Where the line first meets the cloud, each way from the vertex, by sphere tracing on the
// distance to the nearest point (1-Lipschitz, so a step of dist - target never passes within
// target of a point). Entering the `band` (the miss distance) only says a point is near; the
// trace goes on inside it to the line's closest approach to the cloud. An approach within `tight`
// (a crossing: the line pierces the sampled surface) ends the search that way; a wider one (the
// line grazes an edge or passes a sheet nearby) is kept as a fallback and the trace goes on, so a
// surface behind an edge is still found. The band is wide because random samples have holes a
// few spacings across; `tight` is small enough that a nearby sheet the line does not cross loses
// to the one it does.
struct CloudApproach {
  double t = 0;           // signed parameter along the line
  double distance = 0;    // from the line's point there to the nearest cloud point
  bool crossing = false;  // the line pierces the sampled surface there
};

template <class Nearest, class Pierces>
std::optional<CloudApproach> trace_one_way(const Vec3d& p, const Vec3d& d, double t_end, double band, double tight,
                                           Nearest nearest, Pierces pierces) {
  std::optional<CloudApproach> graze;
  double t = 0;
  int steps = 0;
  while (t <= t_end && steps++ < 2000) {
    double dist = nearest(p + t * d);
    if (dist > band) {
      t += std::max(dist - band, 0.25 * band);
      continue;
    }
    // Inside the band: follow the distance down to its minimum along the line.
    CloudApproach best{t, dist};
    while (steps++ < 2000 && dist <= band && t <= t_end + band) {
      if (dist <= tight) {
        // A crossing: on to the closest approach, where the fit starts.
        for (int k = 0; k < 64 && steps++ < 2000; ++k) {
          const double next_t = t + std::max(0.5 * dist, 0.05 * tight);
          const double next = nearest(p + next_t * d);
          if (next >= dist) break;
          t = next_t;
          dist = next;
        }
        return CloudApproach{t, dist, true};
      }
      t += std::max(dist - tight, 0.25 * tight);
      dist = nearest(p + t * d);
      if (dist < best.distance) best = {t, dist};
      if (dist > best.distance + tight) break;  // moving away: that was the closest approach
    }
    // A wide approach is still a crossing when the line passes through the local tangent plane
    // there: a hole in the sample, not a sheet beside the line.
    if (pierces(p + best.t * d, d)) return CloudApproach{best.t, best.distance, true};
    if (!graze || best.distance < graze->distance) graze = best;
  }
  return graze;
}

// The approach nearest the vertex, either way along the line: a crossing beats a graze; among
// equals the smaller |t| wins (the sheet the paper's weights favour). nullopt if the line never
// comes within the band inside the cloud's box.
template <class Nearest>
std::optional<double> march_to_cloud(const Vec3d& p, const Vec3d& n, const ProjectionContext& context, double band,
                                     Nearest nearest) {
  const MomentNode& root = context.moments().nodes()[0];  // the cloud's box, local frame
  const Vec3d lo(root.box_min[0], root.box_min[1], root.box_min[2]), hi(root.box_max[0], root.box_max[1], root.box_max[2]);
  const double spacing = context.spacing();
  const double tight = spacing > 0 ? std::min(band, 2.0 * spacing) : band;
  // The PCA plane of the 16 points nearest x: does the line cross it within their radius?
  const auto pierces = [&](const Vec3d& x, const Vec3d& d) {
    std::uint32_t index[16];
    float dist2[16];
    const std::size_t k = context.tree().knn(x.cast<float>(), 16, index, dist2);
    const LocalPlane plane = fit_local_plane(context.cloud().points.data(), index, k);
    if (plane.fit.degenerate) return false;
    const Vec3d& normal = plane.fit.normal;
    const Vec3d& mean = plane.centroid;
    const double along = d.dot(normal);
    if (std::abs(along) < 0.1) return false;  // nearly parallel: a graze
    const Vec3d hit = x + ((mean - x).dot(normal) / along) * d;
    return (hit - mean).norm() <= std::sqrt(static_cast<double>(dist2[k - 1]));
  };
  std::optional<CloudApproach> chosen;
  for (double sign : {1.0, -1.0}) {
    const Vec3d d = sign * n;
    double t_end = -kInf;  // beyond this the whole box lies behind
    for (int c = 0; c < 8; ++c) {
      const Vec3d corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
      t_end = std::max(t_end, (corner - p).dot(d) + band);
    }
    if (chosen && chosen->crossing) t_end = std::min(t_end, std::abs(chosen->t));  // only nearer matters
    auto found = trace_one_way(p, d, t_end, band, tight, nearest, pierces);
    if (!found) continue;
    found->t *= sign;
    if (!chosen || (found->crossing && !chosen->crossing) ||
        (found->crossing == chosen->crossing && std::abs(found->t) < std::abs(chosen->t)))
      chosen = found;
    if (chosen->t == 0 && chosen->crossing) break;
  }
  if (!chosen) return std::nullopt;
  return chosen->t;
}

template <class Paper, class Fit, class Nearest>
ProjectionResult project_with(const ProjectionContext& context, const ProjectionOptions& options, const Vec3d& ray_origin,
                              const Vec3d& ray_direction, Paper paper, Fit fit, Nearest nearest) {
  const double miss = context.miss_distance(options);
  if (options.method == ProjectionMethod::paper) {
    const PaperOutcome o = paper(options.h, options.eps);
    return finish(o, nearest(o.point), miss);
  }
  // Robust: start where the line comes nearest the vertex within the miss distance of the cloud
  // (the crossing nearest the vertex, either way along the line: the sheet the paper's weights
  // favour, found without its failures from far vertices), then intersect the line with the local
  // quadric fit, which averages a few spacings on thin clouds and the thickness on thick ones.
  const auto t_start = march_to_cloud(ray_origin, ray_direction, context, miss, nearest);
  if (!t_start) {
    ProjectionResult r;  // no estimate at all: nearest_distance stays NaN
    r.status = ProjectionStatus::miss;
    return r;
  }
  LocalFitOptions fo = options.fit;
  fo.eps = options.eps;
  LocalFitResult f = fit(*t_start, fo);
  // On coarse or strongly curved scans a quadric over k points can lead the iteration away from
  // the crossing the march found (to another sheet, or around in circles until the cap). A result
  // far from the crossing, beyond what the cloud's thickness explains, is refitted with a smaller
  // neighbourhood; the better-behaved of the two is kept.
  const auto strays = [&](const LocalFitResult& g) {
    const double reach = std::max(4 * context.spacing(), 6 * g.residual_rms);
    return g.status == LocalFitStatus::iteration_cap ||
           (g.status == LocalFitStatus::converged && !(std::abs(g.t - *t_start) <= reach));
  };
  if (strays(f) && fo.neighbours > 8) {
    LocalFitOptions small = fo;
    small.neighbours = std::max(8, fo.neighbours / 3);
    const LocalFitResult g = fit(*t_start, small);
    if (!strays(g) && g.status == LocalFitStatus::converged) f = g;
  }
  if (f.status == LocalFitStatus::degenerate) {
    // Nothing to fit (one point, or all on a line): the paper's answer.
    const PaperOutcome o = paper(options.h, options.eps);
    return finish(o, nearest(o.point), miss);
  }
  PaperOutcome o;
  o.iterations = f.iterations;
  o.subcloud = f.neighbours;
  o.point = f.point;
  o.t = f.t;
  o.status = f.status == LocalFitStatus::converged ? ProjectionStatus::converged : ProjectionStatus::iteration_cap;
  if (f.status == LocalFitStatus::no_intersection) {
    ProjectionResult r = finish(o, kNaN, miss);
    r.status = ProjectionStatus::miss;
    return r;
  }
  return finish(o, nearest(o.point), miss);
}

}  // namespace

ProjectionResult project_point(const ProjectionContext& context, const Ray& ray, const ProjectionOptions& options) {
  validate(options, "project_point");
  const Vec3d n = unit_direction(ray, "project_point");
  const Ray unit_ray{ray.origin, n};
  return project_with(
      context, options, ray.origin, n,
      [&](double h, double eps) { return FastPaper(context.moments(), ray.origin, n, h, options.opening).run(eps, options.max_iterations); },
      [&](double t, const LocalFitOptions& fo) { return intersect_local_fit(context.tree(), unit_ray, t, fo); },
      [&](const Vec3d& x) { return nearest_distance_fast(context.moments(), x); });
}

ProjectionResult project_point_reference(const ProjectionContext& context, const Ray& ray, const ProjectionOptions& options) {
  validate(options, "project_point_reference");
  const Vec3d n = unit_direction(ray, "project_point_reference");
  const Ray unit_ray{ray.origin, n};
  const Cloud& cloud = context.cloud();
  return project_with(
      context, options, ray.origin, n,
      [&](double h, double eps) { return paper_reference(cloud, ray.origin, n, h, eps, options.max_iterations); },
      [&](double t, const LocalFitOptions& fo) { return intersect_local_fit_reference(cloud, unit_ray, t, fo); },
      [&](const Vec3d& x) { return nearest_distance_reference(cloud, x); });
}

std::vector<ProjectionResult> project_points(const ProjectionContext& context, const std::vector<Ray>& rays,
                                             const ProjectionOptions& options) {
  validate(options, "project_points");
  for (std::size_t i = 0; i < rays.size(); ++i) unit_direction(rays[i], "project_points", "rays[" + std::to_string(i) + "]");
  std::vector<ProjectionResult> results(rays.size());
  const auto count = static_cast<std::int64_t>(rays.size());
  // Each projection is sequential and deterministic, written to its own slot. A projection costs
  // about 20 microseconds, so small batches (Definition 3 projects a few midpoints per level) run
  // on the calling thread: a parallel region's start and barrier cost more than that as soon as
  // the cores are shared with other work.
#pragma omp parallel for schedule(dynamic, 8) if (count >= 64)
  for (std::int64_t i = 0; i < count; ++i) results[i] = project_point(context, rays[i], options);
  return results;
}

}  // namespace cloudcurves
