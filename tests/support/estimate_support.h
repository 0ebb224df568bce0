#pragma once
// Helpers for the estimate/ tests: sampled shapes indexed as the CLI indexes them, quantiles,
// error messages.
#include <cloudcurves/core/error.h>
#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/sample/options.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

namespace cloudcurves::test {

// A cloud in index_cloud's spatial order with its tree (input_order maps back to the sampler's).
struct Indexed {
  Cloud cloud;
  std::unique_ptr<KdTree> tree;
  explicit Indexed(Cloud c) : cloud(std::move(c)), tree(std::make_unique<KdTree>(index_cloud(cloud))) {}
  Indexed(Indexed&&) = default;
};

inline sample::SampleOptions sampled(std::size_t n, std::uint64_t seed, double noise = 0, bool normals = false) {
  sample::SampleOptions o;
  o.points = n;
  o.seed = seed;
  o.noise = noise;
  o.normals = normals;
  return o;
}

// The q-quantile (0..1) of the values, by sorting a copy; NaN for none.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace cloudcurves::test
