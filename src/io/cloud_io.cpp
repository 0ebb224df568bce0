#include <cloudcurves/io/cloud_io.h>

#include <cloudcurves/core/error.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>

#include "atomic_file.h"
#include "readers.h"
#include "world_coordinates.h"

namespace cloudcurves {

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool is_csv(const std::string& path) { return lower_extension(path) == ".csv"; }
bool is_pts(const std::string& path) { return lower_extension(path) == ".pts"; }

// The cloud with its points back in source order, or the cloud itself when already so.
const Cloud& in_source_order(const Cloud& cloud, Cloud& scratch) {
  if (cloud.input_order.empty()) return cloud;
  const std::size_t n = cloud.size();
  scratch.origin = cloud.origin;
  scratch.exact = cloud.exact;  // keyed by source position: the same in source order
  scratch.points.resize(n);
  if (cloud.has_normals()) scratch.normals.resize(n);
  if (cloud.has_colours()) scratch.colours.resize(n);
  scratch.fields.clear();
  for (const auto& f : cloud.fields) scratch.fields.push_back({f.name, std::vector<float>(n)});
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = cloud.input_order[i];
    scratch.points[j] = cloud.points[i];
    if (cloud.has_normals()) scratch.normals[j] = cloud.normals[i];
    if (cloud.has_colours()) scratch.colours[j] = cloud.colours[i];
    for (std::size_t f = 0; f < cloud.fields.size(); ++f) scratch.fields[f].values[j] = cloud.fields[f].values[i];
  }
  return scratch;
}

// How `format` will hold `cloud`: the encoding, the options adjusted, what is left out.
struct WritePlan {
  WriteOptions options;
  WriteReport report;
};

WritePlan plan_write(const std::string& name, CloudFormat format, bool pts, const Cloud& cloud,
                     const WriteOptions& options) {
  WritePlan plan{options, {}};
  auto& warnings = plan.report.warnings;
  std::vector<std::string> lost;
  const std::size_t fields = cloud.fields.size();
  if (format == CloudFormat::pcd && !options.ascii && io_detail::needs_double(cloud)) {
    plan.options.ascii = true;
    warnings.push_back(name + ": written as PCD DATA ascii: its coordinates need F 8 (a global shift or exact "
                              "points), which Open3D 0.16 reads as zeros from binary PCD");
  }
  if (format == CloudFormat::ply) plan.report.encoding = plan.options.ascii ? "ascii" : "binary_little_endian";
  else if (format == CloudFormat::pcd) plan.report.encoding = plan.options.ascii ? "ascii" : "binary";
  else plan.report.encoding = "ascii";
  if (format == CloudFormat::off || format == CloudFormat::obj || pts) {
    if (cloud.has_normals() && format != CloudFormat::obj) lost.push_back("normals");
    if (cloud.has_colours() && !pts) lost.push_back("colours");
    const std::size_t kept = pts && io_detail::pts_intensity(cloud) ? 1 : 0;
    if (fields > kept) lost.push_back(std::to_string(fields - kept) + " scalar field(s)");
  }
  if (!lost.empty()) {
    std::string list;
    for (std::size_t k = 0; k < lost.size(); ++k) list += (k ? ", " : "") + lost[k];
    warnings.push_back(name + ": " + (pts ? "PTS" : format_name(format)) + " cannot hold " + list + "; left out");
  }
  return plan;
}

void write_format(std::ostream& out, CloudFormat format, bool pts, const Cloud& cloud, const WriteOptions& options,
                  char separator) {
  if (pts) {
    io_detail::write_pts(out, cloud, options);
    return;
  }
  switch (format) {
    case CloudFormat::ply: io_detail::write_ply(out, cloud, options); break;
    case CloudFormat::xyz: io_detail::write_xyz(out, cloud, options, separator); break;
    case CloudFormat::off: io_detail::write_off(out, cloud, options); break;
    case CloudFormat::obj: io_detail::write_obj(out, cloud, options); break;
    case CloudFormat::pcd: io_detail::write_pcd(out, cloud, options); break;
  }
}

}  // namespace

CloudFormat format_for_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".ply") return CloudFormat::ply;
  if (ext == ".xyz" || ext == ".txt" || ext == ".pts" || ext == ".asc" || ext == ".csv") return CloudFormat::xyz;
  if (ext == ".off") return CloudFormat::off;
  if (ext == ".obj") return CloudFormat::obj;
  if (ext == ".pcd") return CloudFormat::pcd;
  throw Error(path + ": unknown point cloud extension '" + ext +
              "' (expected .ply .xyz .txt .pts .asc .csv .off .obj .pcd)");
}

const char* format_name(CloudFormat format) {
  switch (format) {
    case CloudFormat::ply: return "PLY";
    case CloudFormat::xyz: return "XYZ";
    case CloudFormat::off: return "OFF";
    case CloudFormat::obj: return "OBJ";
    case CloudFormat::pcd: return "PCD";
  }
  return "?";
}

ReadResult read_cloud(std::istream& in, CloudFormat format, const std::string& name, const ReadOptions& options) {
  ReadResult result;
  switch (format) {
    case CloudFormat::ply: result = io_detail::read_ply(in, name, options); break;
    case CloudFormat::xyz: result = io_detail::read_xyz(in, name, options); break;
    case CloudFormat::off: result = io_detail::read_off(in, name, options); break;
    case CloudFormat::obj: result = io_detail::read_obj(in, name, options); break;
    case CloudFormat::pcd: result = io_detail::read_pcd(in, name, options); break;
  }
  result.report.format = format;
  if (result.cloud.empty())
    throw Error(name + ": the file holds no points" +
                (result.report.dropped_nonfinite > 0
                     ? " (all " + std::to_string(result.report.dropped_nonfinite) + " had NaN or infinite coordinates)"
                     : std::string()));
  return result;
}

ReadResult read_cloud(const std::string& path, const ReadOptions& options) {
  const CloudFormat format = format_for_path(path);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path + ": no such file");
  if (std::filesystem::is_directory(path, ec)) throw Error(path + ": is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading");
  ReadResult result = read_cloud(in, format, path, options);
  result.report.bytes = static_cast<std::size_t>(std::filesystem::file_size(path, ec));
  return result;
}

WriteReport write_cloud(std::ostream& out, CloudFormat format, const Cloud& cloud, const WriteOptions& options) {
  cloud.validate();
  WritePlan plan = plan_write("write_cloud", format, false, cloud, options);
  Cloud scratch;
  write_format(out, format, false, in_source_order(cloud, scratch), plan.options, ' ');
  if (!out) throw Error("write_cloud: write failed");
  return std::move(plan.report);
}

WriteReport write_cloud(const std::string& path, const Cloud& cloud, const WriteOptions& options) {
  const CloudFormat format = format_for_path(path);
  cloud.validate();
  if (cloud.empty()) throw Error(path + ": refusing to write an empty cloud");
  if (options.precision < 1 || options.precision > 17)
    throw Error("write_cloud: precision=" + std::to_string(options.precision) + " is outside 1..17");
  WritePlan plan = plan_write(path, format, is_pts(path), cloud, options);
  Cloud scratch;
  const Cloud& ordered = in_source_order(cloud, scratch);
  io_detail::AtomicFile file(path);
  write_format(file.stream(), format, is_pts(path), ordered, plan.options, is_csv(path) ? ',' : ' ');
  file.commit();
  return std::move(plan.report);
}

}  // namespace cloudcurves
