#pragma once
// A profile across a line, fitted as a broken line by orthogonal distances: one corner (a crease)
// or two corners with a straight flat between them (a narrow land), and, for a pair, a round. The land split's height
// profile (land_split.cpp) measures heights along the line point's normal, which cannot follow a
// flank that falls steeply away (a wall's end face between two square edges: both flanks are
// vertical in the point's frame). Distances measured square to each piece have no such
// direction. Internal to the features module.
#include <Eigen/Core>

#include <vector>

namespace cloudcurves::features_detail {

// Points (a, h) in spacings: a across the line, h along the normal, turned so that the flanks of
// the line's own convexity fall (h < 0 away from the line, a valley's heights negated).
struct CornerFit {
  bool found = false;
  Eigen::Vector2d left = Eigen::Vector2d::Zero(), right = Eigen::Vector2d::Zero();  // the corners
  double left_turn_deg = 0, right_turn_deg = 0;  // each corner's turn, positive where convex
  double one_misfit = 0;     // sums of squared distances (clipped) of the best single corner ...
  double two_misfit = 0;     // ... and of the best pair
  Eigen::Vector2d left_flank = Eigen::Vector2d::Zero(), right_flank = Eigen::Vector2d::Zero();  // unit, away from the flat
};

// The best pair of corners (left.x() < right.x(), started either side of the line point or with
// one on it, at most half_width apart) and the best single corner, each from a few starts
// refined by alternating assignment (every point to its nearest piece) and straight-line fits;
// distances beyond `clip` count as `clip` and move nothing (another face in the window). `found`
// is false for fewer than 16 points, or when no start keeps points on every piece of both models
// (a clean single crease has no pair).
CornerFit fit_corners(const std::vector<Eigen::Vector2d>& points, double half_width, double clip);

// The misfit (clipped likewise) of a round instead of `pair`'s corners: the circular arc tangent
// to its two flanks, its centre on their bisector (the midline of parallel flanks) where it fits
// best, the flanks refitted to the points nearer to them than to the arc. A fillet fits it better
// than the pair; a land's corners do not. Infinite when `pair` was not found.
double round_misfit(const std::vector<Eigen::Vector2d>& points, const CornerFit& pair, double half_width, double clip);

}  // namespace cloudcurves::features_detail
