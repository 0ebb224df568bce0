// PointProjection's fast path (method.md A.3 over the moment tree; docs/projection.md): the
// paper's iteration with the reference's answer, sub-linear per iteration.
// Iteration K sums over the sub-cloud S_K = { m : a_m(p_j) >= limit_j, j < K }, where
// p_j is the vertex iteration j weighted with. While S_K is large it is never listed: the tree is
// walked with the constraints (whole nodes surely in or surely out are decided from bounds, the
// rest point by point, exactly as the reference), and nodes surely inside and far from p (in the
// eq. 9 metric) are summed in bulk from their moments. Once the previous sub-cloud is small it is
// listed and the iterations proceed exactly as in the reference.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <vector>

#include "projection_detail.h"

namespace cloudcurves::project_detail {

namespace {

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

}  // namespace

PaperOutcome paper_fast(const MomentTree& tree, const Vec3d& p0, const Vec3d& n, double h, double opening, double eps,
                        int cap) {
  return FastPaper(tree, p0, n, h, opening).run(eps, cap);
}

namespace {

inline double box_dist2(const MomentNode& node, const Vec3d& x) {
  double d2 = 0;
  for (int d = 0; d < 3; ++d) {
    const double gap = std::max({node.box_min[d] - x[d], x[d] - node.box_max[d], 0.0});
    d2 += gap * gap;
  }
  return d2;
}

}  // namespace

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

}  // namespace cloudcurves::project_detail
