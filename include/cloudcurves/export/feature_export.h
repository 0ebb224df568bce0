#pragma once
// The files of `cloudcurves features` (a contract: scripts read them): ridges.obj and valleys.obj (the smoothed
// lines as OBJ polylines, one `l` record each), lines.json (every line with its type, sharp flag,
// mean curvature, points, B-spline, and the parameters used) and, on request, lines.dxf (R12 3D
// polylines on the layers RIDGES_SHARP, RIDGES, VALLEYS_SHARP and VALLEYS). World coordinates.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/features/feature_lines.h>
#include <cloudcurves/features/feature_pipeline.h>

#include <ostream>

#include <string>

namespace cloudcurves {

struct FeatureExportOptions {
  bool dxf = false;             // also write lines.dxf
  const FeatureParameters* parameters = nullptr;  // stored as "parameters" in lines.json; null: none
};

// Writes into `folder` (created if missing). Each file is written atomically; an empty result
// gives empty but valid files. `cloud` is the one the lines were extracted from (its origin turns
// local coordinates into world ones, its input_order maps point indices back to the source
// file's order). Throws Error naming the file for I/O failures.
void write_feature_lines(const std::string& folder, const Cloud& cloud, const FeatureLines& lines,
                         const FeatureExportOptions& options = {});

// The JSON document of lines.json, as text (2-space indent); `parameters` null: no "parameters".
std::string feature_lines_json(const Cloud& cloud, const FeatureLines& lines, const FeatureParameters* parameters = nullptr);

// The text of lines.dxf (the same bytes write_feature_lines writes with options.dxf). Throws Error
// when there is no line of 2 or more points (a DXF with nothing in it).
std::string feature_lines_dxf(const Cloud& cloud, const FeatureLines& lines);

}  // namespace cloudcurves
