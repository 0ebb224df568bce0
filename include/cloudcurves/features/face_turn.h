#pragma once
// How far the surface turns across a line on the cloud's faces: the null against which a drawn
// line is a fold. Where noise is left after the denoising (about 0.4 of it, smooth over the
// denoising disc), it draws lines of crest points on smooth faces as strong as a stone tool's
// shallow aretes; across such a line the surface turns no more than across any other line on the
// face, where across a crease, however shallow, it folds.
#include <cloudcurves/features/crest_lines.h>
#include <cloudcurves/features/feature_input.h>
#include <cloudcurves/index/kdtree.h>

#include <cmath>
#include <cstddef>
#include <vector>

namespace cloudcurves {

struct FaceTurn {
  double threshold_deg = 0;  // median + sigmas x 1.4826 x MAD; 0 where too few face points
  double median_deg = NAN, mad_deg = NAN;
  std::size_t samples = 0;   // face points measured
};

// The turn_across of the cloud's face points: up to 4096 points, strided over the input's order
// (canonical in the pipeline, so the same points in any pose), kept where no point within the
// side windows' reach (2 x suppress_radius) has |strength| above sigma, so that both windows lie
// on faces. Fewer than 32 such points: no threshold (0). Throws Error for bad arguments.
FaceTurn face_turn(const FeatureInput& input, const KdTree& tree, double spacing, const std::vector<float>& strength,
                   double sigma, const CrestOptions& options, double sigmas);

}  // namespace cloudcurves
