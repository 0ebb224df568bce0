#pragma once
// Writing drawn curves and feature lines for other programs: OBJ (v/l records) and PLY
// (vertex + edge) through polyline_io.h, JSON with points and splines, an SVG preview and DXF
// (R12 3D polylines, which every CAD program reads). The format follows the extension.
// Coordinates are world coordinates. Written atomically; throws Error on bad input.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/spline/bspline.h>

#include <ostream>
#include <string>
#include <vector>

namespace cloudcurves {

struct ExportedCurve {
  std::string id;                 // kept in JSON; DXF layer name when set
  std::vector<Vec3d> points;      // world coordinates, at least 2
  BSplineCurve spline;            // world coordinates; empty for plain polylines
  std::string status;             // e.g. "complete", "partial"; JSON only
  bool closed = false;            // a loop whose points end with a copy of the first: OBJ's `l`
                                  // returns to the first index, PLY has the closing edge, DXF
                                  // sets the closed flag, SVG draws a polygon, JSON "closed": true
};

struct CurveExportOptions {
  // SVG: draw the silhouette of these points in the view, lightly filled, behind the curves (from
  // at most svg_max_points of them, evenly strided); nullptr draws the curves alone.
  const Cloud* background = nullptr;
  std::size_t svg_max_points = 400000;
  int svg_width = 1000;          // pixels; the height follows the view's aspect
  // JSON: extra members copied into the top-level object (e.g. the parameters used).
  std::string json_extra;        // a JSON object as text, or empty
};

// A drawn curve (cloud local frame) for the writers: its points and spline moved to world
// coordinates (+ origin, the cloud's), its status named, its id `id`. Points stay empty for a
// failed curve.
ExportedCurve exported_curve(const DrawnCurve& drawn, const Vec3d& origin, std::string id = {});

// Extensions: .obj .ply .json .svg .dxf. An empty list writes a valid empty file (except for
// OBJ/PLY, which need at least one curve: Error).
void write_curves(const std::string& path, const std::vector<ExportedCurve>& curves,
                  const CurveExportOptions& options = {});
// The same bytes into `out` (a server's answer, say); `name`'s extension picks the format and
// messages name it. Nothing is written when a check fails.
void write_curves(std::ostream& out, const std::string& name, const std::vector<ExportedCurve>& curves,
                  const CurveExportOptions& options = {});

}  // namespace cloudcurves
