#pragma once
// One progress fraction over all the stages of a feature job. The library reports each stage's
// own fraction (neighbours 0..1, then normals 0..1, ...), so a bar fed with it jumps back at every
// stage. Here each expected stage gets a share of the whole by its measured cost (the table in
// feature_progress.cpp, docs/web.md), a stage's fraction moves within its share, and the result
// never decreases: a stage not in the table, or one met again, holds the bar where it is.
#include <string>
#include <string_view>
#include <vector>

namespace cloudcurves::server {

struct StageCost {
  std::string name;  // the library's stage name (ProgressFn's first argument)
  double cost;       // relative cost (seconds on the reference cloud)
};

class StageProgress {
 public:
  // `stages` in the order the library runs them; the whole maps onto [from, to].
  StageProgress(std::vector<StageCost> stages, double from, double to);
  // The overall fraction after the library reported (stage, fraction of that stage).
  double operator()(std::string_view stage, double fraction);
  double value() const { return value_; }

 private:
  std::vector<StageCost> stages_;
  std::vector<double> before_;  // cost of the stages before each
  double total_ = 0, from_, to_, value_;
  std::size_t at_ = 0;          // the stage reached
};

// A feature job's two parts, with the stages' costs measured on the 200k-point sample last
// (docs/web.md): the first job's preparation of the points (FeaturePipeline's cleaning, reported as
// "preparing"; later jobs skip it: with_preparation false) and the per-point estimates (FeaturePipeline::field) map onto [0, 0.65], the lines
// (FeaturePipeline::extract) onto [lines_from, 1]: 0.65 after estimates, 0 when they were reused.
StageProgress estimate_progress(bool with_preparation = true);
StageProgress lines_progress(double lines_from);
inline constexpr double kEstimatesShare = 0.65;

}  // namespace cloudcurves::server
