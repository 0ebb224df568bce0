#include <cloudcurves/sample/surface_sampler.h>

#include <cloudcurves/core/error.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <string>

namespace cloudcurves::sample {

void validate(const SampleOptions& options, const char* function) {
  if (options.points == 0) throw Error(std::string(function) + ": points=0, need at least one point");
  if (!(options.noise >= 0) || !std::isfinite(options.noise)) {
    std::ostringstream msg;
    msg << function << ": noise=" << options.noise << " must be finite and non-negative";
    throw Error(msg.str());
  }
}

void draw_samples(const SampleOptions& options, const char* function, const SampleDraw& draw,
                  const SampleSink& sink) {
  validate(options, function);
  const std::size_t n = options.points;
  const std::size_t blocks = (n + kSampleBlock - 1) / kSampleBlock;
  std::exception_ptr failure;
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t b = 0; b < static_cast<std::ptrdiff_t>(blocks); ++b) {
    try {
      Rng rng(options.seed, static_cast<std::uint64_t>(b));
      const std::size_t begin = static_cast<std::size_t>(b) * kSampleBlock;
      const std::size_t end = std::min(n, begin + kSampleBlock);
      for (std::size_t i = begin; i < end; ++i) {
        const SurfaceSample s = draw(rng);
        const double u = rng.uniform();  // one uniform for either model: the stream stays the same
        const double d = options.noise_model == NoiseModel::gaussian ? normal_quantile(u > 0 ? u : 0x1p-54)  // finite
                                                                     : 2.0 * u - 1.0;
        sink(i, s, options.noise * d);
      }
    } catch (...) {
#pragma omp critical(cloudcurves_sample_failure)
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
}

Cloud sample_surface(const SampleOptions& options, const char* function, const SampleDraw& draw,
                     const char* primitive_field, std::vector<Vec3d>* exact) {
  validate(options, function);
  Cloud cloud;
  const std::size_t n = options.points;
  cloud.points.resize(n);
  if (options.normals) cloud.normals.resize(n);
  std::vector<float> primitive(primitive_field ? n : 0);
  if (exact) exact->assign(n, Vec3d::Zero());
  draw_samples(options, function, draw, [&](std::size_t i, const SurfaceSample& s, double offset) {
    cloud.points[i] = (s.point + offset * s.normal).cast<float>();
    if (exact) (*exact)[i] = s.point;
    if (options.normals) cloud.normals[i] = s.normal.cast<float>();
    if (primitive_field) primitive[i] = static_cast<float>(s.primitive);
  });
  if (primitive_field) cloud.set_field(primitive_field, std::move(primitive));
  return cloud;
}

namespace {

Vec3d direction_zp(double z, double phi) {
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace

DirectionProposal::DirectionProposal(const AreaElement& area_element, int bands, int sectors, double margin,
                                     const Keep& keep)
    : bands_(bands), sectors_(sectors) {
  if (bands < 1 || sectors < 1 || !(margin >= 1))
    throw Error("DirectionProposal: bands=" + std::to_string(bands) + ", sectors=" + std::to_string(sectors) +
                ", margin=" + std::to_string(margin) + " (need >= 1 each)");
  index_.assign(static_cast<std::size_t>(bands) * sectors, -1);
  double total = 0;
  for (int i = 0; i < bands; ++i)
    for (int j = 0; j < sectors; ++j) {
      Cell c{-1 + 2.0 * i / bands, -1 + 2.0 * (i + 1) / bands, 2 * M_PI * j / sectors, 2 * M_PI * (j + 1) / sectors, 0};
      Vec3d samples[9];
      int k = 0;
      for (int a = 0; a <= 2; ++a)
        for (int b = 0; b <= 2; ++b)
          if (a != 1 || b != 1) samples[k++] = direction_zp(c.z0 + 0.5 * a * (c.z1 - c.z0), c.p0 + 0.5 * b * (c.p1 - c.p0));
      samples[8] = direction_zp(0.5 * (c.z0 + c.z1), 0.5 * (c.p0 + c.p1));
      if (keep && !keep(samples)) continue;
      double w = 0;
      for (const Vec3d& d : samples) w = std::max(w, area_element(d));
      c.bound = margin * w;
      total += c.bound * (c.z1 - c.z0) * (c.p1 - c.p0);
      index_[static_cast<std::size_t>(i) * sectors + j] = static_cast<int>(cells_.size());
      cells_.push_back(c);
      cumulative_.push_back(total);
    }
}

Vec3d DirectionProposal::propose(Rng& rng, double& bound) const {
  const double pick = rng.uniform() * total();
  const std::size_t k = std::min(cells_.size() - 1, static_cast<std::size_t>(std::upper_bound(cumulative_.begin(),
                                                                                                cumulative_.end(), pick) -
                                                                               cumulative_.begin()));
  const Cell& c = cells_[k];
  bound = c.bound;
  return direction_zp(rng.uniform(c.z0, c.z1), rng.uniform(c.p0, c.p1));
}

double DirectionProposal::bound_at(const Vec3d& d) const {
  const int i = std::clamp(static_cast<int>(std::floor((d.z() + 1) * 0.5 * bands_)), 0, bands_ - 1);
  double phi = std::atan2(d.y(), d.x());
  if (phi < 0) phi += 2 * M_PI;
  const int j = std::clamp(static_cast<int>(std::floor(phi / (2 * M_PI) * sectors_)), 0, sectors_ - 1);
  const int k = index_[static_cast<std::size_t>(i) * sectors_ + j];
  return k < 0 ? 0.0 : cells_[static_cast<std::size_t>(k)].bound;
}

}  // namespace cloudcurves::sample
