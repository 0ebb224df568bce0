// k-d tree build and all-points k = 30 queries at 100k, 1M and 5M points, in file (shuffled)
// order and in the tree's spatial order (index_cloud). Points/s are in the "items_per_second"
// column. The cloud is a sampled closed surface (points on a 2-manifold, like a scan).
#include <benchmark/benchmark.h>
#include <cloudcurves/index/kdtree.h>

#include <cmath>
#include <map>
#include <memory>

#include "bench_clouds.h"

using namespace cloudcurves;

namespace {

const Cloud& shuffled_cloud(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<Cloud>> cache;
  auto& slot = cache[n];
  if (!slot) slot = std::make_unique<Cloud>(bench::surface_cloud(n, /*shuffled=*/true));
  return *slot;
}

void BM_Build(benchmark::State& state) {
  const Cloud& cloud = shuffled_cloud(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    KdTree tree(cloud);
    benchmark::DoNotOptimize(tree.size());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(cloud.size()));
}

void BM_IndexCloud(benchmark::State& state) {
  const Cloud& source = shuffled_cloud(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    state.PauseTiming();
    Cloud cloud = source;
    state.ResumeTiming();
    KdTree tree = index_cloud(cloud);
    benchmark::DoNotOptimize(tree.size());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(source.size()));
}

void knn_all_bench(benchmark::State& state, bool spatial) {
  Cloud cloud = shuffled_cloud(static_cast<std::size_t>(state.range(0)));
  std::unique_ptr<KdTree> tree = spatial ? std::make_unique<KdTree>(index_cloud(cloud)) : std::make_unique<KdTree>(cloud);
  for (auto _ : state) {
    NeighbourTable table = knn_all(*tree, {30, false});
    benchmark::DoNotOptimize(table.indices.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(cloud.size()));
  state.counters["tree_bytes_per_point"] = static_cast<double>(tree->memory_bytes()) / cloud.size();
}

void BM_KnnAll30_FileOrder(benchmark::State& state) { knn_all_bench(state, false); }
void BM_KnnAll30_SpatialOrder(benchmark::State& state) { knn_all_bench(state, true); }

}  // namespace

BENCHMARK(BM_Build)->Arg(100000)->Arg(1000000)->Arg(5000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_IndexCloud)->Arg(100000)->Arg(1000000)->Arg(5000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_KnnAll30_FileOrder)->Arg(100000)->Arg(1000000)->Arg(5000000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_KnnAll30_SpatialOrder)->Arg(100000)->Arg(1000000)->Arg(5000000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK_MAIN();
