// Reading speed: binary PLY at 1M and 10M points (MB/s from the page cache; the file is read once
// before timing), ascii XYZ at 1M points (points/s), and binary PLY writing.
#include <benchmark/benchmark.h>
#include <cloudcurves/io/cloud_io.h>

#include <filesystem>
#include <map>
#include <string>

#include "bench_clouds.h"

using namespace cloudcurves;

namespace {

std::string bench_file(std::size_t n, const std::string& ext, bool ascii) {
  static std::map<std::string, std::string> made;
  const std::string key = std::to_string(n) + ext + (ascii ? "a" : "b");
  auto it = made.find(key);
  if (it != made.end()) return it->second;
  const auto dir = std::filesystem::temp_directory_path() / "cloudcurves_bench";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / ("cloud_" + key + ext)).string();
  if (!std::filesystem::exists(path)) {
    WriteOptions w;
    w.ascii = ascii;
    w.precision = 8;
    write_cloud(path, bench::surface_cloud(n, true), w);
  }
  read_cloud(path);  // warm the page cache
  made[key] = path;
  return path;
}

void read_bench(benchmark::State& state, const std::string& ext, bool ascii) {
  const std::string path = bench_file(static_cast<std::size_t>(state.range(0)), ext, ascii);
  const auto bytes = static_cast<double>(std::filesystem::file_size(path));
  std::size_t points = 0;
  for (auto _ : state) {
    ReadResult r = read_cloud(path);
    points = r.cloud.size();
    benchmark::DoNotOptimize(r.cloud.points.data());
  }
  state.counters["MB/s"] = benchmark::Counter(bytes / 1e6 * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["points/s"] = benchmark::Counter(static_cast<double>(points) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["file_MB"] = bytes / 1e6;
}

void BM_ReadPlyBinary(benchmark::State& state) { read_bench(state, ".ply", false); }
void BM_ReadXyzAscii(benchmark::State& state) { read_bench(state, ".xyz", true); }
void BM_ReadPlyAscii(benchmark::State& state) { read_bench(state, ".ply", true); }

void BM_WritePlyBinary(benchmark::State& state) {
  const Cloud cloud = bench::surface_cloud(static_cast<std::size_t>(state.range(0)), true);
  const auto path = (std::filesystem::temp_directory_path() / "cloudcurves_bench_write.ply").string();
  for (auto _ : state) write_cloud(path, cloud);
  const auto bytes = static_cast<double>(std::filesystem::file_size(path));
  state.counters["MB/s"] = benchmark::Counter(bytes / 1e6 * state.iterations(), benchmark::Counter::kIsRate);
  std::filesystem::remove(path);
}

}  // namespace

BENCHMARK(BM_ReadPlyBinary)->Arg(1000000)->Arg(10000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadXyzAscii)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadPlyAscii)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_WritePlyBinary)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
