#include "feature_progress.h"

#include <algorithm>

namespace cloudcurves::server {

StageProgress::StageProgress(std::vector<StageCost> stages, double from, double to)
    : stages_(std::move(stages)), from_(from), to_(to), value_(from) {
  for (const StageCost& s : stages_) {
    before_.push_back(total_);
    total_ += s.cost;
  }
}

double StageProgress::operator()(std::string_view stage, double fraction) {
  for (std::size_t k = at_; k < stages_.size(); ++k) {
    if (stages_[k].name != stage) continue;
    at_ = k;
    const double done = (before_[k] + stages_[k].cost * std::clamp(fraction, 0.0, 1.0)) / total_;
    value_ = std::max(value_, from_ + (to_ - from_) * done);
    break;
  }
  return value_;
}

// Seconds per stage on the 200k-point sample last, 2 busy cores (docs/web.md); only the ratios
// matter. In the order the library runs them.
StageProgress estimate_progress(bool with_preparation) {
  std::vector<StageCost> stages = {{"neighbours", 2.3}, {"normals", 0.3},     {"sheets", 0.1},
                                   {"selection", 3.8},  {"renormals", 0.5},   {"orientation", 0.8},
                                   {"curvature", 0.4}};
  if (with_preparation) stages.insert(stages.begin(), {"preparing", 3.9});
  return StageProgress(std::move(stages), 0.0, kEstimatesShare);
}

StageProgress lines_progress(double lines_from) {
  return StageProgress({{"strength", 2.9}, {"growing", 0.3}, {"cleaning", 0.6}, {"closing", 0.15}, {"smoothing", 2.3}},
                       lines_from, 1.0);
}

}  // namespace cloudcurves::server
