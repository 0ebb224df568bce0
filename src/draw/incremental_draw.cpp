// Redrawing with the previous draw's projections kept (draw/incremental_draw.h).
#include <cloudcurves/draw/incremental_draw.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>
#include <utility>

#include "ray_projector.h"

namespace cloudcurves {

namespace {

// Every field of ProjectionOptions, which with the ray and the cloud decide a projection. The size
// check makes a field added there a compile error here until it is compared too.
bool same_options(const ProjectionOptions& a, const ProjectionOptions& b) {
  const LocalFitOptions &f = a.fit, &g = b.fit;
  return a.method == b.method && a.h == b.h && a.eps == b.eps && a.max_iterations == b.max_iterations &&
         a.miss_distance == b.miss_distance && a.miss_spacings == b.miss_spacings && a.opening == b.opening &&
         f.neighbours == g.neighbours && f.max_neighbours == g.max_neighbours && f.noise_ratio == g.noise_ratio &&
         f.max_iterations == g.max_iterations && f.eps == g.eps;
}
static_assert(sizeof(void*) != 8 || (sizeof(ProjectionOptions) == 88 && sizeof(LocalFitOptions) == 32),
              "ProjectionOptions has changed: compare the new field in same_options (incremental_draw.cpp)");

// A ray's exact bits: origin, then direction. -0.0 and 0.0 differ, which only costs a projection.
struct RayKey {
  std::uint64_t bits[6];
  bool operator==(const RayKey& o) const { return std::memcmp(bits, o.bits, sizeof bits) == 0; }
};

RayKey key_of(const Ray& ray) {
  RayKey k;
  std::memcpy(&k.bits[0], ray.origin.data(), 3 * sizeof(double));
  std::memcpy(&k.bits[3], ray.direction.data(), 3 * sizeof(double));
  return k;
}

struct RayKeyHash {
  std::size_t operator()(const RayKey& k) const {
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (const std::uint64_t b : k.bits) {
      h ^= b + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
      h *= 0xbf58476d1ce4e5b9ull;
    }
    return static_cast<std::size_t>(h ^ (h >> 31));
  }
};

using ResultMap = std::unordered_map<RayKey, ProjectionResult, RayKeyHash>;

}  // namespace

// The projections one redraw used, per projection options (normally one set).
struct ProjectionCache {
  struct Bucket {
    ProjectionOptions options;
    ResultMap results;
  };
  std::vector<Bucket> buckets;

  const Bucket* find(const ProjectionOptions& options) const {
    for (const Bucket& b : buckets)
      if (same_options(b.options, options)) return &b;
    return nullptr;
  }
  Bucket& at(const ProjectionOptions& options) {
    for (Bucket& b : buckets)
      if (same_options(b.options, options)) return b;
    buckets.push_back({options, {}});
    return buckets.back();
  }
};

struct IncrementalDrawer::Redraw::State {
  const ProjectionContext* context;
  std::shared_ptr<const ProjectionCache> previous;  // as kept when the redraw began; may be null
  std::unique_ptr<ProjectionCache> used = std::make_unique<ProjectionCache>();
  std::uint64_t sequence = 0;
};

IncrementalDrawer::Redraw::Redraw(std::unique_ptr<State> state) : state_(std::move(state)) {}
IncrementalDrawer::Redraw::Redraw(Redraw&&) noexcept = default;
IncrementalDrawer::Redraw& IncrementalDrawer::Redraw::operator=(Redraw&&) noexcept = default;
IncrementalDrawer::Redraw::~Redraw() = default;

namespace {

// A ray project_points refuses (it names the first by its index in the whole batch).
bool bad_ray(const Ray& ray) {
  const double norm = ray.direction.norm();
  return !ray.origin.allFinite() || !ray.direction.allFinite() || !(norm > 0) || !std::isfinite(norm);
}

// Below this many rays a redraw projects on the calling thread: a drag step projects a few dozen,
// about 1 ms of work, and on shared cores a parallel region's barrier can cost ten times that.
constexpr std::size_t kSerialBatch = 128;

}  // namespace

std::vector<ProjectionResult> IncrementalDrawer::Redraw::project(const std::vector<Ray>& rays,
                                                                 const ProjectionOptions& options) {
  // Nothing to look up, or a ray to refuse: project_points checks and words the error.
  if (rays.empty() || std::any_of(rays.begin(), rays.end(), bad_ray))
    return project_points(*state_->context, rays, options);
  const ProjectionCache::Bucket* previous = state_->previous ? state_->previous->find(options) : nullptr;
  ResultMap& now = state_->used->at(options).results;
  std::vector<ProjectionResult> results(rays.size());
  std::vector<Ray> missing;
  std::vector<std::size_t> where;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const RayKey key = key_of(rays[i]);
    if (const auto it = now.find(key); it != now.end()) {
      results[i] = it->second;
    } else if (const auto old = previous ? previous->results.find(key) : ResultMap::const_iterator{};
               previous && old != previous->results.end()) {
      results[i] = old->second;
      now.emplace(key, old->second);
    } else {
      missing.push_back(rays[i]);
      where.push_back(i);
      continue;
    }
    ++stats_.reused;
  }
  if (missing.empty()) return results;
  std::vector<ProjectionResult> got;
  if (missing.size() < kSerialBatch) {
    project_points(*state_->context, {}, options);  // throws for bad options, as below
    got.reserve(missing.size());
    for (const Ray& ray : missing) got.push_back(project_point(*state_->context, ray, options));  // as project_points
  } else {
    got = project_points(*state_->context, missing, options);
  }
  for (std::size_t j = 0; j < got.size(); ++j) {
    results[where[j]] = got[j];
    now.emplace(key_of(missing[j]), got[j]);
  }
  stats_.projected += got.size();
  return results;
}

DrawnCurve IncrementalDrawer::Redraw::draw(const DesignPolyline& design, const DrawOptions& options) {
  const draw_detail::RayProjector projector = [this](const std::vector<Ray>& rays, const ProjectionOptions& o) {
    return project(rays, o);
  };
  return draw_detail::draw_curve_with(*state_->context, design, options, projector);
}

IncrementalDrawer::IncrementalDrawer(const ProjectionContext& context) : context_(&context) {}
IncrementalDrawer::~IncrementalDrawer() = default;

IncrementalDrawer::Redraw IncrementalDrawer::begin() const {
  auto state = std::make_unique<Redraw::State>();
  state->context = context_;
  std::lock_guard<std::mutex> lock(mutex_);
  state->previous = kept_;
  state->sequence = ++began_;
  return Redraw(std::move(state));
}

void IncrementalDrawer::keep(Redraw&& redraw) {
  if (!redraw.state_) return;
  std::shared_ptr<const ProjectionCache> dropped;  // freed outside the lock
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (redraw.state_->sequence <= kept_sequence_) return;
    dropped = std::move(kept_);
    kept_ = std::shared_ptr<const ProjectionCache>(std::move(redraw.state_->used));
    kept_sequence_ = redraw.state_->sequence;
  }
  redraw.state_.reset();
}

DrawnCurve IncrementalDrawer::draw(const DesignPolyline& design, const DrawOptions& options, RedrawStats* stats) {
  Redraw redraw = begin();
  DrawnCurve curve = redraw.draw(design, options);
  if (stats) *stats = redraw.stats();
  keep(std::move(redraw));
  return curve;
}

void IncrementalDrawer::clear() {
  std::shared_ptr<const ProjectionCache> dropped;
  std::lock_guard<std::mutex> lock(mutex_);
  dropped = std::move(kept_);
}

}  // namespace cloudcurves
