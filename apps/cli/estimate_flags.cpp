#include "estimate_flags.h"

#include <cloudcurves/core/error.h>
#include <cloudcurves/names.h>

#include <algorithm>

#include "number_checks.h"

namespace cloudcurves::cli {

void EstimateFlags::add_to(CLI::App& sub, const std::string& smooth_sigma_flag) {
  sub.add_option("--neighbours", estimate.neighbours, "M nearest neighbours (method.md B.1)")
      ->check(CLI::Range(3, 1000))
      ->capture_default_str();
  sub.add_option("--angle", estimate.select_angle_deg, "Angle criterion in degrees, 0 keeps all M (method.md B.2)")
      ->check(number_in(0, 179))
      ->capture_default_str();
  sub.add_flag("--all-sheets", all_sheets,
               "Fit every point to all M neighbours, as the paper, even those on another sheet (the far face of a "
               "wall thinner than the neighbourhood; by default they are left out)");
  smooth_iterations_ = sub.add_option("--smooth-iterations", estimate.smoothing.iterations,
                                      "Smoothing iterations, 0: none (method.md B.3); absent: from the scan's noise (0 on "
                                      "a clean scan, 5 on a noisy one)")
                           ->check(CLI::Range(0, 1000));
  sub.add_option("--smoothing", smoothing, "gaussian, or taubin (lambda then mu per iteration: no shrinking)")
      ->check(CLI::IsMember(all_names<SmoothingMethod>()))
      ->capture_default_str();
  sub.add_option("--lambda", estimate.smoothing.lambda, "Smoothing step, 0 < lambda < 1")
      ->check(finite_number())
      ->capture_default_str();
  sub.add_option("--mu", estimate.smoothing.mu, "Taubin's inflating step, mu < -lambda")
      ->check(finite_number())
      ->capture_default_str();
  sub.add_option(smooth_sigma_flag, estimate.smoothing.sigma_ratio,
                 "Gaussian weight width as a fraction of s_p (each point's farthest kept neighbour)")
      ->check(finite_number())
      ->capture_default_str();
  sub.add_option("--orient", orient,
                 "visibility: propagate within regions, vote each in or out by rays; outward: propagate, then out of "
                 "each component (the paper); viewpoint: propagate, then towards --viewpoint; "
                 "input: the sign of the input normals")
      ->check(CLI::IsMember(all_names<OrientationMethod>()))
      ->capture_default_str();
  sub.add_option("--viewpoint", viewpoint, "X Y Z of the scanner (cloud coordinates) for --orient viewpoint")
      ->expected(3)
      ->check(finite_number());
  sub.add_option("--fit-normals", fit_normals,
                 "Normals for the fit: quadric (PCA refined by a local quadric) or pca (method.md B.1 as written)")
      ->check(CLI::IsMember(all_names<NormalMethod>()))
      ->capture_default_str();
  sub.add_flag("--timings", timings, "Print the seconds of each stage on stderr");
}

CurvatureOptions EstimateFlags::resolve(const char* command) const {
  CurvatureOptions options = estimate;
  options.adaptive_smoothing = smooth_iterations_ == nullptr || smooth_iterations_->count() == 0;
  options.smoothing.method = parse_name<SmoothingMethod>(smoothing);
  options.fit_normals = parse_name<NormalMethod>(fit_normals);
  options.own_sheet = !all_sheets;
  options.orientation.method = parse_name<OrientationMethod>(orient);
  if (options.orientation.method == OrientationMethod::viewpoint) {
    if (viewpoint.size() != 3) throw Error(std::string(command) + ": --orient viewpoint needs --viewpoint X Y Z");
  } else if (!viewpoint.empty()) {
    throw Error(std::string(command) + ": --viewpoint is only used with --orient viewpoint");
  }
  validate(options, command);  // refuse bad parameters before loading
  return options;
}

namespace {
// The neighbour lists take about 4 bytes per neighbour per point, and the fits' time grows the
// same way (200k points: 30 neighbours 3 s and 64 MB, 1000 neighbours 300 s and 820 MB). Beyond
// this many entries a larger --neighbours than the default is refused; the default never is.
constexpr double kMaxNeighbourEntries = 1 << 28;
const int kDefaultNeighbours = CurvatureOptions{}.neighbours;
}  // namespace

void EstimateFlags::apply_cloud(CurvatureOptions& options, const Cloud& cloud, const std::string& path) const {
  const double entries = static_cast<double>(options.neighbours) * static_cast<double>(cloud.size());
  if (options.neighbours > kDefaultNeighbours && entries > kMaxNeighbourEntries) {
    const int most = std::max(kDefaultNeighbours, static_cast<int>(kMaxNeighbourEntries / static_cast<double>(cloud.size())));
    throw Error(path + ": --neighbours " + std::to_string(options.neighbours) + " for " + std::to_string(cloud.size()) +
                " points needs about " + std::to_string(static_cast<long long>(entries * 4 / 1e9 + 0.5)) +
                " GB of neighbour lists; at most " + std::to_string(most) + " for this cloud");
  }
  if (options.orientation.method == OrientationMethod::input_normals && !cloud.has_normals())
    throw Error(path + ": --orient input needs normals in the input (PLY nx ny nz; XYZ family: --normals)");
  if (options.orientation.method == OrientationMethod::viewpoint)
    options.orientation.viewpoint = Vec3d(viewpoint[0], viewpoint[1], viewpoint[2]) - cloud.origin;
}

}  // namespace cloudcurves::cli
