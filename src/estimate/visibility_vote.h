#pragma once
// The inside/outside vote behind OrientationMethod::visibility: rays cast from a few points of a
// region along +n and -n count how often they cross the cloud before leaving it. On a closed
// surface a ray along the outward normal crosses an even number of times (often none), a ray
// along the inward normal an odd number, whatever the shape's pose, scale or convexity.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/index/kdtree.h>

#include <cstdint>
#include <vector>

namespace cloudcurves::estimate_detail {

struct RayField {
  const KdTree* tree = nullptr;  // the obstacles: every point of the cloud
  double band = 0;               // a ray within this distance of a point is on the surface
  Vec3d centre = Vec3d::Zero();  // a ray farther than `radius` from here has left the cloud
  double radius = 0;
};

// Surface crossings of the ray from `origin` along unit `direction`, not counting the surface it
// starts on; -1 when the march gives up (too many steps).
int crossings(const RayField& field, const Vec3d& origin, const Vec3d& direction);

// One sampled point's own verdict: +1 its normal points out, -1 in (at least 3 more of its 5 ray
// pairs said so than the other way), 0 unclear.
struct Voter {
  std::uint32_t point = 0;
  int sign = 0;
};

// Votes on the sign of a region's normals (`members`, oriented consistently among themselves):
// > 0 they point out, < 0 in, 0 undecided (an open sheet, a sheet thinner than the band, or a
// region the rays cannot tell: fewer than 4 pairs of rays more for one side than the other, or
// the margin below half the pairs that told in from out). Deterministic: up to `samples` members,
// evenly spread over the list; `voters`, when given, receives each sampled point's own verdict.
int visibility_vote(const RayField& field, const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                    const std::vector<std::uint32_t>& members, int samples, std::vector<Voter>* voters = nullptr);

}  // namespace cloudcurves::estimate_detail
