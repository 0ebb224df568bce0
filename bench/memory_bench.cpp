// Memory per point of a loaded, indexed cloud: measured as the growth of the heap (mallinfo2)
// while the cloud is read from a binary PLY and indexed, next to the arrays' own sizes.
#include <malloc.h>

#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/io/cloud_io.h>

#include <cstdio>
#include <filesystem>

#include "bench_clouds.h"

using namespace cloudcurves;

namespace {
std::size_t heap_in_use() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}
}  // namespace

int main() {
  const auto path = (std::filesystem::temp_directory_path() / "cloudcurves_memory_bench.ply").string();
  std::printf("%10s %14s %14s %14s %16s\n", "points", "cloud B/pt", "order B/pt", "tree B/pt", "measured B/pt");
  for (std::size_t n : {100000u, 1000000u, 5000000u}) {
    write_cloud(path, bench::surface_cloud(n, true));
    const std::size_t before = heap_in_use();
    {
      ReadResult r = read_cloud(path);
      r.cloud.points.shrink_to_fit();
      const KdTree tree = index_cloud(r.cloud);
      const std::size_t after = heap_in_use();
      const double pts = static_cast<double>(r.cloud.size());
      const double order = r.cloud.input_order.capacity() * sizeof(std::uint32_t) / pts;
      std::printf("%10zu %14.2f %14.2f %14.2f %16.2f\n", r.cloud.size(), memory_bytes(r.cloud) / pts - order, order,
                  tree.memory_bytes() / pts, (after - before) / pts);
    }
  }
  std::filesystem::remove(path);
  return 0;
}
