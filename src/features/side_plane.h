#pragma once
// The plane of the cloud points on one side of a line point, leaving out the rounded band at the
// line itself: what the crease placement and the fold test (crest_lines.cpp), the facet-edge test
// (facet_stripes.cpp) and the open-border test (open_border.cpp) fit on either side. Internal to
// the features module.
#include <cloudcurves/estimate/normals.h>
#include <cloudcurves/features/crest_lines.h>
#include <cloudcurves/features/feature_input.h>
#include <cloudcurves/index/kdtree.h>

#include <cmath>
#include <vector>

namespace cloudcurves::features_detail {

struct SideWindow {
  Vec3d q = Vec3d::Zero();  // the line point
  Vec3d t = Vec3d::Zero();  // the line's direction there
  Vec3d u = Vec3d::Zero();  // across the line, in the surface
  double gap = 0;           // points at an offset across (along u) in (gap, width] ...
  double width = 0;
  double along = 0;         // ... and within this of q along t
  Vec3d n = Vec3d::Zero();  // optional: no higher above or below q along n than
  double max_rise = INFINITY, slack = 0;  // max_rise x offset + slack (the other face of a thin sheet)
  Vec3d sheet = Vec3d::Zero();  // optional: only points whose normal (d1 x d2) lies within 90 degrees of this
};

// The windows of place_on_crease at q: beyond 1.5 spacings across, up to 2 x suppress_radius,
// within 2 slices along; every normal admitted.
SideWindow crease_window(const Vec3d& q, const Vec3d& t, const Vec3d& u, double spacing, const CrestOptions& options);

// Throws Error naming `function` for a tree over another cloud, a spacing that is not positive
// and finite, or a point of `at` outside the input.
void validate_line_points(const FeatureInput& input, const KdTree& tree, double spacing,
                          const std::vector<std::uint32_t>& at, const char* function);

// The PCA plane of the points of `found` in the window on the side `side` (+1: along u, -1:
// against it). False when fewer than 6 points are there or they have no plane. `mean_normal`, if
// given, receives the mean of the members' oriented normals (d1 x d2; its length says how much
// they agree: 1 for one face, about 0 for both faces of a sheet).
bool side_plane(const FeatureInput& input, const std::vector<Neighbour>& found, const SideWindow& w, double side,
                LocalPlane& plane, Vec3d* mean_normal = nullptr);

}  // namespace cloudcurves::features_detail
