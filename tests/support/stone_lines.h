#pragma once
// The synthetic stone tool's ground-truth ridges as stand-in FeatureLines, to draw and test
// illustrations without extraction: every ridge a ridge line (polyline only, no cloud indices),
// sharp when it is the cutting edge (outline) or its mean dihedral angle exceeds sharp_deg.
#include <cloudcurves/features/feature_lines.h>
#include <cloudcurves/sample/stone_tool.h>

#include <vector>

namespace cloudcurves::test {

inline std::vector<FeatureLine> stone_feature_lines(const sample::StoneTool& tool, double step = 0.5,
                                                    double sharp_deg = 30) {
  std::vector<FeatureLine> lines;
  for (const sample::StoneRidge& ridge : sample::stone_ridges(tool, step)) {
    FeatureLine line;
    line.type = FeatureType::ridge;
    line.closed = ridge.closed;
    line.polyline = ridge.points;
    double mean = 0;
    for (double d : ridge.dihedral_deg) mean += d;
    if (!ridge.dihedral_deg.empty()) mean /= static_cast<double>(ridge.dihedral_deg.size());
    line.sharp = ridge.outline || mean > sharp_deg;
    lines.push_back(std::move(line));
  }
  return lines;
}

}  // namespace cloudcurves::test
