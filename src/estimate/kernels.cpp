#include "kernels.h"

#include <cloudcurves/estimate/normals.h>

#include <algorithm>
#include <cmath>

#include "core/frame.h"
#include "core/huge_pages.h"
#include "parallel_chunks.h"

namespace cloudcurves::estimate_detail {

void KnnQuery::row(const KdTree& tree, const Vec3f* points, std::size_t i, std::uint32_t* out) {
  tree.knn(points[i], k_ + 1, idx_.data(), d2_.data());
  // Leave out the query point itself; with duplicates it need not come first, and with more
  // than k duplicates it may be missing (then the farthest of the k + 1 goes).
  std::size_t self = k_;
  for (std::size_t j = 0; j <= k_; ++j)
    if (idx_[j] == i) {
      self = j;
      break;
    }
  for (std::size_t j = 0, o = 0; j <= k_ && o < k_; ++j)
    if (j != self) out[o++] = idx_[j];
}

Vec3f pca_normal_at(const Vec3f* points, std::size_t i, const std::uint32_t* row, std::size_t k) {
  // Moments about p itself (float differences of nearby points, double sums), then the
  // covariance about the mean of p and its neighbours.
  const Vec3f p = points[i];
  double sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  for (std::size_t j = 0; j < k; ++j) {
    const Vec3f d = points[row[j]] - p;
    const double x = d.x(), y = d.y(), z = d.z();
    sx += x;
    sy += y;
    sz += z;
    xx += x * x;
    xy += x * y;
    xz += x * z;
    yy += y * y;
    yz += y * z;
    zz += z * z;
  }
  const double inv = 1.0 / static_cast<double>(k + 1);
  const double mx = sx * inv, my = sy * inv, mz = sz * inv;
  Eigen::Matrix3d c;
  c(0, 0) = xx * inv - mx * mx;
  c(1, 0) = xy * inv - mx * my;
  c(2, 0) = xz * inv - mx * mz;
  c(1, 1) = yy * inv - my * my;
  c(2, 1) = yz * inv - my * mz;
  c(2, 2) = zz * inv - mz * mz;
  c(0, 1) = c(1, 0);
  c(0, 2) = c(2, 0);
  c(1, 2) = c(2, 1);
  return pca_normal(c).normal.cast<float>();
}

AngleSelector::AngleSelector(std::size_t k, double angle_deg) : k_(k) {
  keep_all_ = angle_deg == 0;
  cos_alpha_ = static_cast<float>(std::cos(angle_deg * M_PI / 180.0));
  acute_ = angle_deg < 90;
  cos2_alpha_ = cos_alpha_ * cos_alpha_;
  // Kept directions pairwise at least alpha apart: at most floor(360 / alpha) of them.
  cap_ = keep_all_ ? k : std::min<std::size_t>(k, static_cast<std::size_t>(360.0 / angle_deg) + 1);
  // Early exit: once every angular gap between consecutive kept directions is below 2 alpha, any
  // further direction lies within alpha of a kept one and would be refused. With a margin of
  // 1e-3 rad the shortcut refuses nothing that the full walk would keep (float dot products are
  // good to ~1e-7). Only for alpha < 90 degrees (gaps below 180).
  can_saturate_ = !keep_all_ && acute_;
  cos_gap_ = static_cast<float>(std::cos(std::max(0.0, 2 * angle_deg * M_PI / 180.0 - 1e-3)));
  tu_.resize(k);
  tv_.resize(k);
  t2_.resize(k);
  d2_.resize(k);
  eu_.resize(cap_);
  ev_.resize(cap_);
  around_.resize(cap_);
  idx_.resize(cap_);
  order_.resize(cap_);
}

std::size_t AngleSelector::select(const Vec3f* P, std::size_t i, const Vec3f& w, const std::uint32_t* row,
                                  std::size_t row_count, float& far2) {
  far2 = 0;
  if (!w.allFinite()) return 0;
  const std::size_t m = std::min(row_count, k_);
  const core_detail::TangentFrame<float> frame = core_detail::tangent_frame(w);
  const float ux = frame.u.x(), uy = frame.u.y(), uz = frame.u.z();
  const float vx = frame.v.x(), vy = frame.v.y(), vz = frame.v.z();
  const float px = P[i].x(), py = P[i].y(), pz = P[i].z();
  float* tu = tu_.data();
  float* tv = tv_.data();
  float* t2 = t2_.data();
  float* d2 = d2_.data();
  float* eu = eu_.data();
  float* ev = ev_.data();
  float* around = around_.data();
  std::uint32_t* idx = idx_.data();
  std::uint32_t* order = order_.data();
  // Tangent-plane offsets (tu, tv), |t|^2 and |d|^2 of every neighbour first (independent work).
  for (std::size_t j = 0; j < m; ++j) {
    const Vec3f& q = P[row[j]];
    const float dx = q.x() - px, dy = q.y() - py, dz = q.z() - pz;
    d2[j] = dx * dx + dy * dy + dz * dz;
    tu[j] = dx * ux + dy * uy + dz * uz;
    tv[j] = dx * vx + dy * vy + dz * vz;
    t2[j] = tu[j] * tu[j] + tv[j] * tv[j];
  }
  std::size_t count = 0;
  for (std::size_t j = 0; j < m; ++j) {
    // No direction: a duplicate of p (d = 0) or a point within 1e-5 rad of the normal line.
    if (!(t2[j] > 1e-10f * d2[j])) continue;
    const float x = tu[j], y = tv[j];
    if (!keep_all_) {
      // Refused when e . e_m > cos alpha for a kept e_m, e = t / |t|; for alpha < 90 degrees
      // without the square root: t . e_m > 0 and (t . e_m)^2 > cos^2 alpha |t|^2. Branch-free over
      // the kept ones (a branch per kept direction waiting on a division cost 2x).
      bool refused = false;
      if (acute_) {
        const float limit = cos2_alpha_ * t2[j];
        for (std::size_t m = 0; m < count; ++m) {
          const float dot = x * eu[m] + y * ev[m];
          refused |= (dot > 0) & (dot * dot > limit);
        }
      } else {
        const float limit = cos_alpha_ * std::sqrt(t2[j]);
        for (std::size_t m = 0; m < count; ++m) refused |= x * eu[m] + y * ev[m] > limit;
      }
      if (refused) continue;
    }
    const float inv = 1.f / std::sqrt(t2[j]);
    const float ex = x * inv, ey = y * inv;
    eu[count] = ex;
    ev[count] = ey;
    idx[count] = row[j];
    far2 = std::max(far2, d2[j]);
    if (can_saturate_) {
      // Keep `order` sorted by a monotone pseudo-angle in [0, 4) (no trigonometry).
      const float ang = ey >= 0 ? (ex >= 0 ? ey / (ex + ey) : 1 - ex / (ey - ex))
                                : (ex < 0 ? 2 - ey / (-ex - ey) : 3 + ex / (ex - ey));
      around[count] = ang;
      std::size_t at = count;
      while (at > 0 && around[order[at - 1]] > ang) {
        order[at] = order[at - 1];
        --at;
      }
      order[at] = static_cast<std::uint32_t>(count);
    }
    ++count;
    if (count == cap_) break;
    if (can_saturate_ && count >= 3) {
      bool saturated = true;
      for (std::size_t m = 0; m < count && saturated; ++m) {
        const std::uint32_t e0 = order[m], e1 = order[m + 1 == count ? 0 : m + 1];
        const float cross = eu[e0] * ev[e1] - ev[e0] * eu[e1];
        const float dot = eu[e0] * eu[e1] + ev[e0] * ev[e1];
        saturated = cross > 0 && dot > cos_gap_;
      }
      if (saturated) break;
    }
  }
  return count;
}

KeptBuilder::KeptBuilder(std::size_t n, std::size_t cap) : n_(n), cap_(cap) {
  core_detail::assign_large(out_.offsets, n + 1, std::uint64_t{0});
  core_detail::assign_large(out_.spacing, n, 0.f);
  core_detail::assign_large(slab_, n * cap, 0u);
}

void KeptBuilder::add(std::size_t i, const std::uint32_t* kept, std::size_t count, float spacing) {
  std::copy(kept, kept + count, slab_.begin() + static_cast<std::ptrdiff_t>(i * cap_));
  out_.offsets[i + 1] = count;
  out_.spacing[i] = spacing;
}

KeptNeighbours KeptBuilder::finish() {
  for (std::size_t i = 0; i < n_; ++i) out_.offsets[i + 1] += out_.offsets[i];
  core_detail::assign_large(out_.indices, static_cast<std::size_t>(out_.offsets[n_]), 0u);
  const std::size_t n = n_;
#pragma omp parallel for schedule(static) if (n > kChunk)
  for (std::size_t i = 0; i < n; ++i) {
    const auto from = slab_.begin() + static_cast<std::ptrdiff_t>(i * cap_);
    std::copy(from, from + static_cast<std::ptrdiff_t>(out_.offsets[i + 1] - out_.offsets[i]),
              out_.indices.begin() + static_cast<std::ptrdiff_t>(out_.offsets[i]));
  }
  std::vector<std::uint32_t>().swap(slab_);
  return std::move(out_);
}

}  // namespace cloudcurves::estimate_detail
