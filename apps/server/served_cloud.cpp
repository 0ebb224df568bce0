#include "served_cloud.h"

#include <cloudcurves/core/error.h>

#include <cmath>

namespace cloudcurves::server {

namespace {

// The points must be there and finite before the tree and the context see them.
Cloud&& checked(Cloud&& cloud, const std::string& name) {
  if (cloud.empty()) throw Error(name + ": the cloud has no points");
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (!cloud.points[i].allFinite())
      throw Error(name + ": point " + std::to_string(i) + " has a coordinate that is not a finite number");
  return std::move(cloud);
}

KdTree indexed(Cloud& cloud, const ProgressFn& progress) {
  report(progress, "indexing", 0);
  KdTree tree = index_cloud(cloud);
  report(progress, "indexing", 1);
  return tree;
}

}  // namespace

ServedCloud::ServedCloud(Cloud cloud, std::string name_, std::uint64_t id_, const CurveLimits& limits,
                         const FeatureBackendFactory& features, const ProgressFn& progress)
    : id(id_),
      name(std::move(name_)),
      cloud_(checked(std::move(cloud), name)),
      tree_(indexed(cloud_, progress)),
      context_((report(progress, "projection context", 0), ProjectionContext(cloud_, tree_))),
      curves_(context_, limits) {
  report(progress, "projection context", 1);
  if (features) {
    std::unique_ptr<FeatureBackend> backend = features(cloud_, tree_);
    if (backend) features_ = std::make_unique<FeatureJobs>(std::move(backend));
  }
}

}  // namespace cloudcurves::server
