#pragma once
// The border of an open scan. A scan of one side of an object, or a patch of a part, ends in a
// rim where the surface stops; the curvature fits there see a one-sided neighbourhood, and with
// noise they draw lines along it that no fold is under. Such a line has surface on one side only:
// the side window beyond it (side_plane.h) is empty and the one inside holds one face, on which
// the line's points lie. A thin sharp rim of a closed object (a blade's edge, a biface's outline)
// can look the same: where its faces meet at less than a right angle, the fitted normal there is
// square to the blade, and the windows lie in the blade's middle plane, one beyond the rim; the
// other then holds both faces, whose normals disagree. Internal to the features module.
#include <cloudcurves/features/crest_lines.h>
#include <cloudcurves/features/feature_input.h>
#include <cloudcurves/index/kdtree.h>

#include <cstdint>
#include <vector>

namespace cloudcurves::features_detail {

// For each point of `at`, 1 where the side window on one side of its line (the windows of
// place_on_crease, at the point itself, every normal admitted) holds fewer than 6 points and the
// window on the other side holds one face with the point on it: the mean of its points' normals
// at least cos 30 degrees long (both faces of a wedge sharper than a right angle give at most
// sin 45 degrees), and the point's own normal within 30 degrees of its plane (a crease point
// beside a border, whose neighbours reach the face beyond, leans towards it). 0 elsewhere, and
// where the point has no line direction. Deterministic and independent of the thread count.
std::vector<std::uint8_t> at_open_border(const FeatureInput& input, const KdTree& tree, double spacing,
                                         const std::vector<std::uint32_t>& at, const CrestOptions& options);

}  // namespace cloudcurves::features_detail
