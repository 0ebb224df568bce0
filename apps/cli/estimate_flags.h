#pragma once
// The per-point estimation flags (method.md B.1-B.4) shared by `curvature` and `features`.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/names.h>

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace cloudcurves::cli {

struct EstimateFlags {
  CurvatureOptions estimate;
  std::string smoothing = name_of(SmoothingOptions{}.method);  // names.h: the library's defaults
  CLI::Option* smooth_iterations_ = nullptr;  // given: smoothing as asked, else adaptive
  std::string orient = name_of(OrientationOptions{}.method);
  std::string fit_normals = name_of(CurvatureOptions{}.fit_normals);
  std::vector<double> viewpoint;
  bool all_sheets = false;  // --all-sheets: CurvatureOptions::own_sheet off
  bool timings = false;

  // `smooth_sigma_flag` names the Gaussian width option: "--sigma" for `curvature`, where the name
  // is free, "--smooth-sigma" for `features`, whose --sigma is the curvature threshold.
  void add_to(CLI::App& app, const std::string& smooth_sigma_flag);
  // The options the flags describe, validated; throws Error naming `command`.
  CurvatureOptions resolve(const char* command) const;
  // What needs the loaded cloud: the viewpoint in its local frame, input normals present.
  void apply_cloud(CurvatureOptions& options, const Cloud& cloud, const std::string& path) const;
};

}  // namespace cloudcurves::cli
