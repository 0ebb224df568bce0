// `cloudcurves info CLOUD [--json]`: what a cloud holds, its extent and point spacing.
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli_common.h"

namespace cloudcurves::cli {

namespace {

struct InfoOptions {
  std::string path;
  bool json = false;
  InputOptions input;
};

std::vector<std::string> field_names(const Cloud& cloud) {
  std::vector<std::string> names = {"x", "y", "z"};
  if (cloud.has_normals()) names.insert(names.end(), {"nx", "ny", "nz"});
  if (cloud.has_colours()) names.insert(names.end(), {"red", "green", "blue"});
  for (const auto& f : cloud.fields) names.push_back(f.name);
  return names;
}

int run_info(const InfoOptions& o, const GlobalOptions& global) {
  ProgressBar bar(global.progress());
  LoadedCloud loaded = load(o.path, o.input, global, bar);
  Cloud& cloud = loaded.cloud;
  const auto start = std::chrono::steady_clock::now();
  const KdTree tree = index_cloud(cloud);
  const double index_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double spacing = cloud.size() >= 2 ? mean_spacing(tree) : 0.0;
  const Box3d box = bounding_box(cloud);
  const double mb = loaded.report.bytes / 1e6;
  const std::size_t bytes = memory_bytes(cloud) + tree.memory_bytes();

  if (o.json) {
    nlohmann::json j;
    j["file"] = o.path;
    j["format"] = format_name(loaded.report.format);
    j["encoding"] = loaded.report.encoding;
    j["points"] = cloud.size();
    j["fields"] = field_names(cloud);
    j["normals"] = cloud.has_normals();
    j["colours"] = cloud.has_colours();
    j["bbox"] = {{"min", {box.min.x(), box.min.y(), box.min.z()}}, {"max", {box.max.x(), box.max.y(), box.max.z()}}};
    const Vec3d e = box.extent();
    j["extent"] = {e.x(), e.y(), e.z()};
    j["origin"] = {cloud.origin.x(), cloud.origin.y(), cloud.origin.z()};
    j["spacing"] = spacing;
    j["bytes"] = loaded.report.bytes;
    j["load_seconds"] = loaded.read_seconds;
    j["index_seconds"] = index_seconds;
    j["memory_bytes"] = bytes;
    j["dropped_nonfinite"] = loaded.report.dropped_nonfinite;
    j["faces"] = loaded.report.faces;
    j["warnings"] = loaded.report.warnings;
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("file: %s\n", o.path.c_str());
  std::printf("format: %s%s%s%s\n", format_name(loaded.report.format), loaded.report.encoding.empty() ? "" : " (",
              loaded.report.encoding.c_str(), loaded.report.encoding.empty() ? "" : ")");
  std::printf("points: %zu\n", cloud.size());
  std::string names;
  for (const auto& n : field_names(cloud)) names += (names.empty() ? "" : " ") + n;
  std::printf("fields: %s\n", names.c_str());
  if (loaded.report.faces > 0) std::printf("faces: %zu (ignored)\n", loaded.report.faces);
  if (loaded.report.dropped_nonfinite > 0) std::printf("dropped: %zu non-finite points\n", loaded.report.dropped_nonfinite);
  std::printf("bbox min: %.6g %.6g %.6g\n", box.min.x(), box.min.y(), box.min.z());
  std::printf("bbox max: %.6g %.6g %.6g\n", box.max.x(), box.max.y(), box.max.z());
  const Vec3d e = box.extent();
  std::printf("extent: %.6g %.6g %.6g\n", e.x(), e.y(), e.z());
  if (!cloud.origin.isZero())
    std::printf("origin: %.3f %.3f %.3f (global shift; stored relative to it)\n", cloud.origin.x(), cloud.origin.y(),
                cloud.origin.z());
  std::printf("spacing: %.6g (mean nearest-neighbour distance)\n", spacing);
  std::printf("load: %.3f s (%.1f MB, %.0f MB/s)\n", loaded.read_seconds, mb,
              loaded.read_seconds > 0 ? mb / loaded.read_seconds : 0.0);
  std::printf("index: %.3f s\n", index_seconds);
  std::printf("memory: %.1f MB (%.1f bytes per point with the index)\n", bytes / 1e6,
              static_cast<double>(bytes) / cloud.size());
  return 0;
}

}  // namespace

Command add_info_command(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* sub = app.add_subcommand("info", "Print what a cloud holds: points, fields, bounding box, spacing, load time");
  sub->add_option("CLOUD", options->path, "Point cloud (.ply .xyz .txt .pts .asc .csv .off .obj .pcd)")->required();
  sub->add_flag("--json", options->json, "Print JSON for scripts");
  options->input.add_to(*sub);
  return {sub, [options, &global] { return run_info(*options, global); }};
}

}  // namespace cloudcurves::cli
