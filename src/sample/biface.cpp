#include <cloudcurves/sample/biface.h>

#include "knapping.h"

namespace cloudcurves::sample {

StoneTool make_biface(std::uint64_t seed, int scars_per_face) {
  detail::KnappingPlan plan;
  plan.function = "make_biface";
  // The edge lies about 4 mm inside the blank's outline and the face scars take about 0.3 mm off
  // each face, so the blank is a little larger than the biface.
  plan.length = 106;
  plan.width = 68;
  plan.thickness = 12.5;
  plan.taper = 0.3;  // ovate: a rounded point
  plan.max_scars_per_face = 80;
  plan.margin_share = 0.45;
  // Bevels of 25-35 degrees on each face: an edge of about 60 degrees between them.
  plan.margin_radius = {30, 50};
  plan.margin_depth = {1.5, 2.5};
  plan.margin_elevation_deg = {55, 65};
  plan.margin_tilt_deg = {-8, 8};
  // Wide shallow dishes a spacing apart: the angle between neighbours' normals is about
  // spacing / radius, 10-30 degrees, like thinning flakes.
  plan.face_reach = {0.0, 0.85};
  plan.face_radius = {30, 55};
  plan.face_depth = {0.8, 1.8};
  plan.face_spacing = 9;
  plan.min_visible_area = 15;
  plan.max_repairs = 12;
  plan.repair_radius = {35, 50};
  plan.repair_depth = {2, 2.5};
  plan.repair_each_face = true;  // a thin margin shows cortex where one face's bevel is missing
  return detail::knap(plan, seed, scars_per_face);
}

}  // namespace cloudcurves::sample
