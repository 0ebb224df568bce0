#include <cloudcurves/project/projection.h>

#include <cloudcurves/core/error.h>

#include <cmath>
#include <sstream>

#include "moment_tree.h"

namespace cloudcurves {

namespace {

double checked_spacing(const ProjectionContextOptions& options) {
  if (!(options.spacing >= 0) || !std::isfinite(options.spacing)) {
    std::ostringstream msg;
    msg << "ProjectionContext: spacing=" << options.spacing << " must be non-negative and finite";
    throw Error(msg.str());
  }
  return options.spacing;
}

const Cloud& checked_cloud(const Cloud& cloud) {
  if (cloud.empty()) throw Error("ProjectionContext: the cloud is empty");
  return cloud;
}

// Spacing from the tree unless given; a one-point cloud (and a cloud of one repeated point) has
// no spacing, and 0 there would make every ray a miss, so it stays 0 and miss_distance() falls
// back to h.
double resolve_spacing(const KdTree& tree, double given) {
  if (given > 0) return given;
  if (tree.size() < 2) return 0;
  return mean_spacing(tree);
}

}  // namespace

ProjectionContext::ProjectionContext(const Cloud& cloud, const ProjectionContextOptions& options)
    : cloud_(&checked_cloud(cloud)),
      own_tree_(std::make_unique<KdTree>(cloud)),
      tree_(own_tree_.get()),
      moments_(std::make_unique<const MomentTree>(cloud, options.tree)),
      spacing_(resolve_spacing(*tree_, checked_spacing(options))) {}

ProjectionContext::ProjectionContext(const Cloud& cloud, const KdTree& tree, const ProjectionContextOptions& options)
    : cloud_(&checked_cloud(cloud)), tree_(&tree), moments_(std::make_unique<const MomentTree>(cloud, options.tree)), spacing_(0) {
  if (&tree.cloud() != &cloud || tree.size() != cloud.size())
    throw Error("ProjectionContext: the k-d tree was built over another cloud");
  spacing_ = resolve_spacing(tree, checked_spacing(options));
}

ProjectionContext::~ProjectionContext() = default;
ProjectionContext::ProjectionContext(ProjectionContext&&) noexcept = default;
ProjectionContext& ProjectionContext::operator=(ProjectionContext&&) noexcept = default;

double ProjectionContext::miss_distance(const ProjectionOptions& options) const {
  if (options.miss_distance > 0) return options.miss_distance;
  if (spacing_ > 0) return options.miss_spacings * spacing_;
  return options.h;
}

std::size_t ProjectionContext::memory_bytes() const {
  return moments_->memory_bytes() + (own_tree_ ? own_tree_->memory_bytes() : 0);
}

}  // namespace cloudcurves
