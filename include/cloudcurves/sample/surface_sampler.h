#pragma once
// The driver behind every generator: draws exact surface samples in fixed blocks of points, one
// random stream per block, in parallel, so the result depends on the seed only (not on the thread
// count), then applies the thick-cloud noise. Public so that tests and benchmarks can build
// samplers of their own shapes the same way.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/sample/options.h>
#include <cloudcurves/sample/random.h>

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <vector>

namespace cloudcurves::sample {

// One point on an exact surface.
struct SurfaceSample {
  Vec3d point = Vec3d::Zero();                    // on the surface (before noise)
  Vec3d normal = Vec3d::UnitZ();                  // exact outward unit normal there
  Eigen::Vector2d param = Eigen::Vector2d::Zero();  // surface parameters, where the shape has them
  int primitive = 0;                              // piece of a composite surface (box face, scar)
};

// Returns one sample, distributed uniformly by area over the surface (the function does its own
// rejection). Called concurrently from several threads: it must only read shared state.
using SampleDraw = std::function<SurfaceSample(Rng&)>;

// Receives sample `index` and `offset` = noise * d, the signed distance along sample.normal by
// which the cloud point is moved. Called concurrently, each index exactly once.
using SampleSink = std::function<void(std::size_t index, const SurfaceSample& sample, double offset)>;

// Points per random stream. Part of the output's definition: changing it changes every cloud.
inline constexpr std::size_t kSampleBlock = 4096;

// Validates `options` (errors name `function`) and calls sink for indices 0..points-1. Block b
// uses Rng(seed, b); after each draw one more uniform gives d (2u - 1, or the normal quantile of
// u for NoiseModel::gaussian), so clouds that differ only in noise or its model have the same
// underlying surface points.
void draw_samples(const SampleOptions& options, const char* function, const SampleDraw& draw,
                  const SampleSink& sink);

// draw_samples into a Cloud: points (float32, origin zero) moved by the noise, normals if asked,
// and, when `primitive_field` is not null, a field of that name holding each sample's primitive.
// When `exact` is not null it receives every sample's surface point in double, before noise and
// float rounding (ground truth for tests).
Cloud sample_surface(const SampleOptions& options, const char* function, const SampleDraw& draw,
                     const char* primitive_field = nullptr, std::vector<Vec3d>* exact = nullptr);

// A stratified proposal for surfaces parametrised by unit directions (star-shaped surfaces, the
// stone tool's blank): the sphere is cut into equal-area cells (bands in z times azimuth sectors),
// each holding `margin` x the largest area element at its 3 x 3 sample directions. propose()
// returns a direction uniform in a cell drawn in proportion to bound x solid angle; accepting it
// with probability area_element(d) / bound gives points uniform by area. The bound holds when the
// area element varies by less than the margin inside a cell (true for smooth surfaces and the
// default 64 x 128 cells; tests check it).
class DirectionProposal {
 public:
  using AreaElement = std::function<double(const Vec3d&)>;
  // keep(samples) may drop a cell given its 9 sample directions (corners, edge midpoints, centre
  // last); a dropped cell is never proposed.
  using Keep = std::function<bool(const Vec3d* samples)>;
  explicit DirectionProposal(const AreaElement& area_element, int bands = 64, int sectors = 128, double margin = 1.1,
                             const Keep& keep = nullptr);

  Vec3d propose(Rng& rng, double& bound) const;
  // Sum of bound x solid angle over the kept cells: the proposal's measure (>= the area).
  double total() const { return cumulative_.empty() ? 0.0 : cumulative_.back(); }
  std::size_t cells() const { return cells_.size(); }
  // The bound of the cell containing d (0 for a dropped cell).
  double bound_at(const Vec3d& unit_dir) const;

 private:
  struct Cell {
    double z0, z1, p0, p1, bound;
  };
  int bands_, sectors_;
  std::vector<Cell> cells_;
  std::vector<double> cumulative_;
  std::vector<int> index_;  // band * sectors + sector -> cell index or -1
};

}  // namespace cloudcurves::sample
