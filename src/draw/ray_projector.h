#pragma once
// Internal to the library: draw_curve with its node projections made by a given function instead
// of project_points, so that incremental_draw.cpp can keep them between redraws.
#include <cloudcurves/draw/draw_curve.h>

#include <functional>
#include <vector>

namespace cloudcurves::draw_detail {

// Must return what project_points(context, rays, options) returns (the rays' directions are
// finite; it may throw as project_points does).
using RayProjector = std::function<std::vector<ProjectionResult>(const std::vector<Ray>&, const ProjectionOptions&)>;

// draw_curve(context, design, options) with every projection made by `projector`.
DrawnCurve draw_curve_with(const ProjectionContext& context, const DesignPolyline& design, const DrawOptions& options,
                           const RayProjector& projector);

}  // namespace cloudcurves::draw_detail
