// Per-point estimation (SPEC B.1-B.4, docs/curvature.md) stage by stage on the synthetic stone
// tool (sample::sample_stone_tool, noise-free, in index_cloud's spatial order) at 100k, 650k (the
// paper's largest cloud) and 1M points: wall seconds per stage and the peak resident memory of
// the pipeline. A plain program printing a table; each size runs in a child process so that its
// peak RSS is its own.
//
//   curvature_bench [--sizes 100000,650000,1000000] [--threads T] [--repeat R]
//
// Columns, all from estimate_curvature with default options except the first three: knn, pca,
// select = find_neighbours, estimate_normals (PCA) and select_neighbours called one by one;
// first = the pipeline's fused pass doing those three; smooth = 5 Gaussian iterations; renorm =
// refine_normals on the smoothed cloud; orient = propagation + flips (serial); fit = cubic fit;
// curv = first + renorm + fit (the curvature stage of issue 5); all = every stage. Best of R runs
// (default 3) per column. peakMiB is VmHWM of the child after the pipeline runs (sampling and
// indexing included), pipeMiB that minus the RSS of the indexed cloud before them (VmHWM is reset
// after indexing where the kernel allows).
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/sample/stone_tool.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

using namespace cloudcurves;

namespace {

// VmHWM and VmRSS of this process in MiB.
double status_mib(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t len = std::strlen(key);
  while (std::getline(in, line))
    if (line.compare(0, len, key) == 0) return std::atof(line.c_str() + len + 1) / 1024.0;
  return 0;
}

bool reset_peak() {
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

void run_size(std::size_t n, int repeat) {
  sample::SampleOptions so;
  so.points = n;
  so.seed = 1;
  Cloud cloud = sample::sample_stone_tool(sample::make_stone_tool(1), so);
  cloud.fields.clear();  // the "primitive" ground-truth field is not part of the pipeline
  cloud.fields.shrink_to_fit();
  const KdTree tree = index_cloud(cloud);
  const double base_rss = status_mib("VmRSS:");
  const bool reset = reset_peak();

  // The pipeline (fused first pass), best of `repeat`, then its peak memory.
  StageSeconds best;
  best.first_pass = best.smoothing = best.renormals = best.orientation = best.fit = 1e30;
  double best_curv = 1e30, best_all = 1e30;
  double kept = 0;
  for (int r = 0; r < repeat; ++r) {
    const CurvatureField field = estimate_curvature(cloud, tree);
    const StageSeconds& s = field.seconds;
    best.first_pass = std::min(best.first_pass, s.first_pass);
    best.smoothing = std::min(best.smoothing, s.smoothing);
    best.renormals = std::min(best.renormals, s.renormals);
    best.orientation = std::min(best.orientation, s.orientation);
    best.fit = std::min(best.fit, s.fit);
    best_curv = std::min(best_curv, s.curvature());
    best_all = std::min(best_all, s.total());
    kept = static_cast<double>(field.kept.indices.size()) / static_cast<double>(n);
  }
  const double peak = status_mib("VmHWM:");

  // The stages one by one (the first pass split into its three parts).
  double knn = 1e30, pca = 1e30, select = 1e30;
  for (int r = 0; r < repeat; ++r) {
    double t0 = now();
    const NeighbourIndices nb = find_neighbours(tree, 30);
    double t1 = now();
    const std::vector<Vec3f> normals = estimate_normals(cloud.points, nb);
    double t2 = now();
    const KeptNeighbours kn = select_neighbours(cloud.points, normals, nb, 35);
    double t3 = now();
    knn = std::min(knn, t1 - t0);
    pca = std::min(pca, t2 - t1);
    select = std::min(select, t3 - t2);
  }
  std::printf("%8zu | %6.3f %6.3f %6.3f | %6.3f %6.3f %6.3f %6.3f %6.3f | %6.3f %6.3f | %5.2f %7.0f %7.0f%s\n", n, knn, pca,
              select, best.first_pass, best.smoothing, best.renormals, best.orientation, best.fit, best_curv, best_all,
              kept, peak, peak - base_rss, reset ? "" : " (peak not reset)");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::size_t> sizes = {100000, 650000, 1000000};
  int threads = 0, repeat = 3;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--sizes" && a + 1 < argc) {
      sizes.clear();
      std::string list = argv[++a];
      for (std::size_t p = 0; p < list.size();) {
        const std::size_t q = std::min(list.find(',', p), list.size());
        sizes.push_back(std::stoull(list.substr(p, q - p)));
        p = q + 1;
      }
    } else if (arg == "--threads" && a + 1 < argc) {
      threads = std::atoi(argv[++a]);
    } else if (arg == "--repeat" && a + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++a]));
    } else {
      std::fprintf(stderr, "usage: curvature_bench [--sizes N,N,...] [--threads T] [--repeat R]\n");
      return 2;
    }
  }
  set_thread_count(threads);
  std::printf("threads %d, best of %d\n", thread_count(), repeat);
  std::printf("%8s | %6s %6s %6s | %6s %6s %6s %6s %6s | %6s %6s | %5s %7s %7s\n", "points", "knn", "pca", "select",
              "first", "smooth", "renorm", "orient", "fit", "curv", "all", "kept", "peakMiB", "pipeMiB");
  for (std::size_t n : sizes) {
    std::fflush(stdout);
    const pid_t child = fork();
    if (child == 0) {
      run_size(n, repeat);
      std::_Exit(0);
    }
    int status = 0;
    waitpid(child, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) std::printf("%8zu failed\n", n);
  }
  return 0;
}
