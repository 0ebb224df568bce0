#pragma once
// One cloud as the server holds it: the points, their k-d tree and projection context, the curves
// drawn on it and its feature jobs. Requests take a shared_ptr to the cloud that is current when
// they start (Server::Impl::current()), so a request begun before another cloud was opened
// finishes on the old one, which goes away with its last request. Everything but the curve store
// and the feature jobs (thread-safe themselves) is immutable once built.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/progress.h>
#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/project/projection.h>

#include <cstdint>
#include <memory>
#include <string>

#include "curve_store.h"
#include "feature_jobs.h"

namespace cloudcurves::server {

class ServedCloud {
 public:
  // Indexes `cloud` (index_cloud: spatial order) and builds the projection context; `progress`
  // reports the stages "indexing" and "projection context". `id` is GET /api/info's cloud_id.
  // Throws Error for an empty cloud or non-finite points (the message names `name`).
  ServedCloud(Cloud cloud, std::string name, std::uint64_t id, const CurveLimits& limits,
              const FeatureBackendFactory& features, const ProgressFn& progress = {});
  ServedCloud(const ServedCloud&) = delete;
  ServedCloud& operator=(const ServedCloud&) = delete;

  const std::uint64_t id;
  const std::string name;  // shown by the page (the file name)
  const Cloud& cloud() const { return cloud_; }
  const KdTree& tree() const { return tree_; }
  const ProjectionContext& context() const { return context_; }
  CurveStore& curves() { return curves_; }
  const CurveStore& curves() const { return curves_; }
  FeatureJobs* features() const { return features_.get(); }  // null: no feature backend

 private:
  Cloud cloud_;
  KdTree tree_;
  ProjectionContext context_;
  CurveStore curves_;
  std::unique_ptr<FeatureJobs> features_;
};

}  // namespace cloudcurves::server
