#pragma once
// Two creases closer together than the estimates' reach. The cubic fit of a point sees about 6
// spacings around it, so a narrow flat between two creases (a gear tooth's tip land, a chamfer
// between two faces) reads as one rounded crease, strongest in the middle of the flat: growing
// draws one line there, 3-5 spacings from both true creases. The profile across the line tells
// the two apart: a flat between two kinks of the line's own convexity fits it far better than
// one kink does. Such a line is replaced by the two kinks' lines. Where the flanks fall too
// steeply for heights over the point's plane (a wall's square-edged end), the profile is fitted
// again by orthogonal distances (src/features/corner_profile.h), over the points as scanned.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/features/feature_input.h>
#include <cloudcurves/index/kdtree.h>

#include <cstdint>
#include <vector>

namespace cloudcurves {

struct LandSplitOptions {
  double min_turn_deg = 20;          // each kink turns by at least this (the facet-edge limit:
                                     // less reads as a tessellated round)
  double min_offset_spacings = 1.5;  // both kinks at least this far across from the line
  double half_width_spacings = 12;   // the profile: this far across on either side ...
  double half_length_spacings = 4;   // ... and this far along the line
  double max_misfit_ratio = 0.25;    // the two kinks' squared misfit against one kink's at most
  double max_flat_turn = 0.25;       // the flat's own turn against the smaller kink's at most (an
                                     // arc, a fillet, turns evenly: its middle as much as its ends)
  double min_fraction = 0.5;         // a line splits when this fraction of its points do
  double max_corner_width_spacings = 8;  // the corner fit's pair at most this far apart: creases
                                     // farther apart are crests of their own (the crest test
                                     // suppresses within 6 spacings, the bands reach one slice more)
  double min_gain_noise2 = 13.8;     // or the pair's misfit below one corner's (and a round's) by at
                                     // least this x noise^2, the noise at least a quarter spacing
                                     // (chi-square, 2 more unknowns, p = 0.001)
  double noise = 0;                  // the scan's noise, cloud units (0: clean); set by the caller
};

// Throws Error naming `function` for options out of range.
void validate(const LandSplitOptions& o, const char* function);

// The profile across the line at one point, fitted with a flat between two kinks.
struct LandFit {
  bool land = false;        // both kinks found, with the tests of LandSplitOptions passed
  Vec3d left, right;        // the kinks, on the surface (cloud coordinates)
  double left_turn_deg = 0, right_turn_deg = 0;
};

// The fit at point `i` of `input` (its line direction, across direction and normal from the
// principal directions); `sign` +1 for a ridge (the kinks convex), -1 for a valley. The height
// profile first; where it finds no flat and the profile falls steeply, the corner fit, over
// `input.scanned` where given, with `o.noise`.
LandFit fit_land(const FeatureInput& input, const KdTree& tree, double spacing, std::uint32_t i, int sign,
                 const LandSplitOptions& o, std::vector<Neighbour>& scratch);

// For each of `lines` (point indices into input, in order along the line): empty when it
// stays, else the two lines that replace it, as points along each (one per line point; a point
// whose own fit failed takes the offsets of the nearest that did). Parallel; the result does
// not depend on the thread count.
struct LandLines {
  std::vector<Vec3d> left, right;
  float left_turn_deg = 0, right_turn_deg = 0;  // medians along the line
};
std::vector<LandLines> split_lands(const FeatureInput& input, const KdTree& tree, double spacing, int sign,
                                   const std::vector<std::vector<std::uint32_t>>& lines,
                                   const LandSplitOptions& o = {});

}  // namespace cloudcurves
