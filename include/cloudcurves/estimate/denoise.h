#pragma once
// Scanner noise, measured and taken out before the estimates. The estimates fit their surfaces
// over about 30 neighbours, a disc of about 3 spacings: where the noise is as large as the
// spacing (a dense scan of a noisy scanner), that disc is a blob of noise and every curvature
// is noise. The noise is measured at a scale it cannot hide in (noise_sigma), and each point is
// moved onto the plane of its own face over a disc several noise widths wide (denoise_on_planes).
// Both are rotation-, scale- and order-free: lengths are the spacing's or the noise's own.
#include <cloudcurves/index/kdtree.h>

#include <cstdint>
#include <vector>

namespace cloudcurves {

struct NoiseSigma {
  double sigma = 0;   // the noise, cloud units: RMS distance of the points from a smooth surface
  double radius = 0;  // the neighbourhood it was measured over (cloud units)
  int rounds = 0;     // rounds of the search for that radius
};

// The noise of the points of `tree`'s cloud whose `skip` flag is 0 (skip may be empty: none
// skipped). Over an evenly strided sample of at most 4096 of them: the RMS residual of a quadric
// height field (6 degrees of freedom removed) fitted over the points within a radius R of each
// along its plane; the noise is their lower quartile, scaled to what the quartile of pure
// Gaussian noise would be (structure the quadric cannot follow only adds to a residual). R starts
// at 2.5 spacings and then follows 4 x the noise found, until it settles (at most 8 rounds, R at
// most 16 spacings): a small R under large noise sees a blob and reads too little noise.
// The points are sampled in `order` (stored indices; empty: the cloud's input order), so that
// the sample does not follow the tree's reordering. Deterministic. Throws Error for a spacing
// that is not positive and finite or an order of the wrong size.
NoiseSigma noise_sigma(const KdTree& tree, double spacing, const std::vector<std::uint8_t>& skip = {},
                       const std::vector<std::uint32_t>& order = {});

struct DenoiseOptions {
  double sigma = 0;            // the noise (noise_sigma), cloud units; > 0
  double radius_sigmas = 3.5;  // the disc each point's plane is fitted over: this x sigma,
  double min_radius = 0;       // but at least this (cloud units): enough points for a quadric
  int iterations = 4;          // reweighting rounds of that plane
  double residual_sigmas = 2;  // points farther than about this x sigma from the plane lose weight
};

// Each non-skipped point of `tree`'s cloud moved along its plane's normal onto its face: a plane
// fitted over its neighbours within the radius, weighted by distance from the point and, round
// after round, by distance from the plane, so that near a crease the plane settles on the
// point's own face instead of cutting the corner; then, with the same weights, a quadric height
// field over that plane, so that a curved face keeps its curvature. Skipped points are neither
// moved nor used.
// At most 1024 neighbours per point. Parallel; the result does not depend on the thread count.
// Throws Error for bad options.
std::vector<Vec3f> denoise_on_planes(const KdTree& tree, const DenoiseOptions& options,
                                     const std::vector<std::uint8_t>& skip = {});

}  // namespace cloudcurves
