#pragma once
// The files of `cloudcurves features` (a contract: scripts read them): ridges.obj and valleys.obj (the smoothed
// lines as OBJ polylines, one `l` record each), lines.json (every line with its type, sharp flag,
// mean curvature, points, B-spline, and the parameters used) and, on request, lines.dxf (R12 3D
// polylines on the layers RIDGES_SHARP, RIDGES, VALLEYS_SHARP and VALLEYS). World coordinates.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/features/feature_lines.h>

#include <string>

namespace cloudcurves {

struct FeatureExportOptions {
  bool dxf = false;             // also write lines.dxf
  std::string parameters_json;  // a JSON object (text) stored as "parameters" in lines.json
};

// Writes into `folder` (created if missing). Each file is written atomically; an empty result
// gives empty but valid files. `cloud` is the one the lines were extracted from (its origin turns
// local coordinates into world ones, its input_order maps point indices back to the source
// file's order). Throws Error naming the file for I/O failures and bad parameters_json.
void write_feature_lines(const std::string& folder, const Cloud& cloud, const FeatureLines& lines,
                         const FeatureExportOptions& options = {});

// The JSON document of lines.json, as text (2-space indent).
std::string feature_lines_json(const Cloud& cloud, const FeatureLines& lines, const std::string& parameters_json = "");

}  // namespace cloudcurves
