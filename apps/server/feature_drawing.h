#pragma once
// The latest feature job's lines as `cloudcurves features` draws and writes them: the lithic (or
// analysis) illustration of GET /api/features/illustration.svg, with its query read here, and the
// lines the job's JSON lists, in the same order, so that the SVG's "VIEW-lineK" paths are the
// job's lines[K].
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/export/illustration.h>
#include <cloudcurves/features/feature_lines.h>

#include <httplib.h>

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace cloudcurves::server {

// views=front,back (front, back, left, right, each at most once), style=lithic|analysis,
// unit=mm (the scale bar's), scale=0 (print mm per cloud unit; absent or 0: automatic_scale, as
// the CLI). Throws HttpError 400 naming the parameter and the value.
IllustrationOptions illustration_query(const httplib::Request& req);

// The lines with 2 or more points, in the library's order: those GET /api/features/jobs/N lists.
std::vector<FeatureLine> listed_lines(const FeatureLines& lines);

// draw_illustration of `lines` on `cloud` with `options` (scale 0: automatic; spacing: the
// cloud's, known to the server), the last answer kept for the same key (the page's preview and
// its download ask for the same drawing).
class IllustrationCache {
 public:
  std::string draw(const std::string& key, const Cloud& cloud, double spacing, const std::vector<FeatureLine>& lines,
                   IllustrationOptions options);

 private:
  std::mutex mutex_;
  std::string key_, svg_;
};

}  // namespace cloudcurves::server
