// The whole `cloudcurves features` pipeline (method.md B.1-B.8) stage by stage on the synthetic stone
// tool at 100k, 650k (the paper's largest cloud) and 1M points, from a binary PLY on disk to the
// written outputs: wall seconds per stage and the peak resident memory of the process. Each size
// runs in a child process so that its peak is its own. A plain program printing a table.
//
//   features_bench [--sizes 100000,650000,1000000] [--threads T] [--cloud FILE]
//
// Columns: read (binary PLY), index (k-d tree + spatial reorder + stray points + median spacing;
// since the stray test and the estimates share one table of 30 neighbours, also that table's
// queries, and knn then reads 0 where no point is left out or moved), then
// estimate_curvature's stages (knn: M = 30 neighbours; pca: normals; select: angle criterion;
// smooth: 5 Gaussian
// iterations; renorm: normals of the smoothed cloud; orient; fit: the cubic fit), then
// extract_feature_lines' (grow: classification + Algorithm 1 along +-X and +-Y; clean: thinning,
// junctions, pruning; modify: closing open ends; spline: junction rule + B-spline fits), then
// write (OBJ, JSON, DXF) and svg (the lithic illustration); total; peak MiB (VmHWM).
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/export/feature_export.h>
#include <cloudcurves/export/illustration.h>
#include <cloudcurves/features/feature_pipeline.h>
#include <cloudcurves/io/cloud_io.h>
#include <cloudcurves/sample/stone_tool.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace cloudcurves;

namespace {

double peak_mib() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.compare(0, 6, "VmHWM:") == 0) return std::atof(line.c_str() + 6) / 1024.0;
  return 0;
}

double since(std::chrono::steady_clock::time_point& t0) {
  const auto now = std::chrono::steady_clock::now();
  const double s = std::chrono::duration<double>(now - t0).count();
  t0 = now;
  return s;
}

void run(const std::string& input, const std::string& out) {
  auto t0 = std::chrono::steady_clock::now();
  const auto start = t0;
  ReadResult r = read_cloud(input);
  Cloud& cloud = r.cloud;
  const double read = since(t0);
  const KdTree tree = index_cloud(cloud);
  FeaturePipeline pipeline(cloud, tree);
  const double spacing = pipeline.spacing();
  const double index = since(t0);
  const CurvatureOptions estimate;
  const CurvatureField& field = pipeline.field(estimate);
  since(t0);
  const FeatureLines lines = pipeline.extract(estimate, FeatureLineOptions{});
  since(t0);
  FeatureExportOptions eo;
  eo.dxf = true;
  write_feature_lines(out, cloud, lines, eo);
  const double write = since(t0);
  IllustrationOptions io;
  io.spacing = spacing;
  write_illustration(out + "/illustration.svg", cloud, lines.lines, io);
  const double svg = since(t0);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const StageSeconds& s = field.seconds;
  const FeatureLineReport& l = lines.report;
  std::printf("%8zu %5.2f %5.2f | %5.2f %5.2f %5.2f %5.2f %5.2f %5.2f %5.2f | %5.2f %5.2f %5.2f %5.2f | %5.2f %5.2f | %6.2f %7.0f | %4zu\n",
              cloud.size(), read, index, s.neighbours, s.normals, s.selection, s.smoothing, s.renormals, s.orientation, s.fit, l.seconds_growing,
              l.seconds_cleaning, l.seconds_modification, l.seconds_smoothing, write, svg, total, peak_mib(),
              lines.lines.size());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::size_t> sizes = {100000, 650000, 1000000};
  int threads = 0;
  std::string file;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--sizes" && a + 1 < argc) {
      sizes.clear();
      const std::string list = argv[++a];
      for (std::size_t p = 0; p < list.size();) {
        const std::size_t q = std::min(list.find(',', p), list.size());
        sizes.push_back(std::stoull(list.substr(p, q - p)));
        p = q + 1;
      }
    } else if (arg == "--threads" && a + 1 < argc) {
      threads = std::atoi(argv[++a]);
    } else if (arg == "--cloud" && a + 1 < argc) {
      file = argv[++a];
    } else {
      std::fprintf(stderr, "usage: features_bench [--sizes N,N,...] [--threads T] [--cloud FILE]\n");
      return 2;
    }
  }
  set_thread_count(threads);
  char pattern[] = "/tmp/features_bench_XXXXXX";
  const char* dir = mkdtemp(pattern);
  if (!dir) {
    std::perror("mkdtemp");
    return 1;
  }
  std::printf("%s, threads %d; seconds per stage, peak resident MiB\n", file.empty() ? "stone tool" : file.c_str(),
              thread_count());
  std::printf("%8s %5s %5s | %5s %5s %5s %5s %5s %5s %5s | %5s %5s %5s %5s | %5s %5s | %6s %7s | %4s\n", "points", "read",
              "index", "knn", "pca", "select", "smooth", "renorm", "orient", "fit", "grow", "clean", "modify", "spline", "write", "svg",
              "total", "peakMiB", "lines");
  if (!file.empty()) sizes = {0};
  for (std::size_t n : sizes) {
    const std::string input = file.empty() ? std::string(dir) + "/stone_" + std::to_string(n) + ".ply" : file;
    std::fflush(stdout);
    // Everything in a child: its peak memory is its own, and OpenMP's threads must not exist
    // before a fork (GCC's runtime hangs in a child forked after a parallel region).
    const pid_t child = fork();
    if (child == 0) {
      if (file.empty()) {
        sample::SampleOptions so;
        so.points = n;
        Cloud cloud = sample::sample_stone_tool(sample::make_stone_tool(1), so);
        cloud.fields.clear();
        write_cloud(input, cloud);
      }
      // The sampling above is not part of the pipeline: measure the peak from here on.
      std::ofstream("/proc/self/clear_refs") << "5";
      run(input, std::string(dir) + "/out_" + std::to_string(n));
      std::_Exit(0);
    }
    int status = 0;
    waitpid(child, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) std::printf("%8zu failed\n", n);
  }
  std::filesystem::remove_all(dir);
  return 0;
}
