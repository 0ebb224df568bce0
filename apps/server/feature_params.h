#pragma once
// The feature panel's parameters (method.md B.1-B.6), as the front end sends them to /api/features:
// request_params.h reads and range-checks them, feature_backend.cpp hands them to the library.
// Defaults are the library's, except where the panel means something of its own (sigma_factor,
// min_length_spacings 0: the library's own minimum).
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/features/feature_lines.h>

namespace cloudcurves::server {

struct FeatureParams {
  double sigma = 0;                // B.5 curvature threshold (1/length, the cloud's unit); 0: automatic
  double sigma_factor = 1;         // with sigma 0: this times the automatic threshold (the panel's
                                   // slider, which so needs no units)
  int neighbours = CurvatureOptions{}.neighbours;  // M of B.1
  double slice_spacings = FeatureLineOptions{}.slice_spacings;  // B.6 slab thickness d, in point spacings
  bool local_axes = FeatureLineOptions{}.axes == "local";  // grow along each point's line direction
                                                          // (any pose); false: slabs
  bool axes[3] = {true, true, false};  // B.6 slicing axes X, Y, Z (when not local_axes)
  int smoothing_iterations = -1;   // B.3; -1: from the scan's noise (adaptive_smoothing)
  double angle_deg = CurvatureOptions{}.select_angle_deg;  // B.2 angle criterion
  double min_length_spacings = 0;  // B.6 lines shorter than this are removed (spacings); 0: the
                                   // library's FeatureLineOptions::min_line_spacings
};

}  // namespace cloudcurves::server
