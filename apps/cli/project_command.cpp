// `cloudcurves project CLOUD --rays RAYS.json -o OUT.json`: directed projection of many rays
// (method.md A.1-A.3), results in the order of the rays.
#include <cloudcurves/core/error.h>
#include <cloudcurves/io/atomic_output.h>
#include <cloudcurves/io/polyline_io.h>
#include <cloudcurves/project/projection.h>

#include <cstdio>
#include <fstream>

#include "cli_common.h"
#include "overwrite_guard.h"
#include "requests.h"
#include "projection_flags.h"

namespace cloudcurves::cli {

namespace {

struct ProjectCommandOptions {
  std::string cloud, rays, out;
  ProjectionFlags projection;
  InputOptions input;
};

std::vector<Ray> read_rays(const std::string& path) {
  const app::JsonInput in(path);
  return app::parse_rays(in, in.member(in.root(), "", "rays"), "/rays");
}

int run_project(const ProjectCommandOptions& o, const GlobalOptions& global) {
  require_extension(o.out, ".json");
  refuse_overwriting_inputs("project", {o.cloud, o.rays}, {o.out});
  const std::vector<Ray> world_rays = read_rays(o.rays);  // refuse a bad request before loading
  ProgressBar bar(global.progress());
  LoadedCloud loaded = load(o.cloud, o.input, global, bar);
  Cloud& cloud = loaded.cloud;
  std::vector<ProjectionResult> results;
  std::vector<Ray> rays;
  rays.reserve(world_rays.size());
  for (const Ray& r : world_rays) rays.push_back(world_to_local(r, cloud.origin));
  naming_file(o.cloud, [&] {
    const KdTree tree = index_cloud(cloud);
    const ProjectionContext context(cloud, tree);
    results = project_points(context, rays, o.projection.options());
  });

  nlohmann::json points = nlohmann::json::array();
  for (const ProjectionResult& r : results) points.push_back(app::projection_json(r, cloud.origin));
  nlohmann::json root;
  root["points"] = std::move(points);
  root["method"] = to_string(o.projection.options().method);
  write_file_atomically(o.out, root.dump(1) + "\n");
  if (!global.quiet) std::fprintf(stderr, "projected %zu rays onto %zu points; wrote %s\n", rays.size(), cloud.size(), o.out.c_str());
  return 0;
}

}  // namespace

Command add_project_command(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<ProjectCommandOptions>();
  CLI::App* sub = app.add_subcommand("project", "Project rays {p, n} onto the cloud (method.md A.1-A.3)");
  sub->add_option("CLOUD", options->cloud, "Point cloud")->required();
  sub->add_option("--rays", options->rays, "RAYS.json: {\"rays\": [{\"p\": [x, y, z], \"n\": [x, y, z]}, ...]}")->required();
  sub->add_option("-o,--output", options->out, "OUT.json: {\"points\": [{\"p\", \"iterations\", \"subcloud\", \"status\"}]}")
      ->required();
  options->projection.add_to(*sub);
  options->input.add_to(*sub);
  return {sub, [options, &global] { return run_project(*options, global); }};
}

}  // namespace cloudcurves::cli
