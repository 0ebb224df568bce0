// cc.curvature: what `cloudcurves curvature` computes (apps/cli/curvature_command.cpp), in the
// cloud's own order; and the estimation keywords shared with cc.features (estimate_flags.cpp).
#include <cloudcurves/estimate/curvature.h>

#include <algorithm>
#include <cmath>

#include "bindings.h"

namespace cloudcurves::python {

namespace {
// As estimate_flags.cpp: beyond this many neighbour entries a larger neighbours than the default
// is refused (about 4 bytes each).
constexpr double kMaxNeighbourEntries = 1 << 28;
const int kDefaultNeighbours = CurvatureOptions{}.neighbours;

}  // namespace

CurvatureOptions estimate_options(Options& o, const char* smooth_sigma, const Cloud& cloud) {
  const std::string& fn = o.function();
  CurvatureOptions options;
  std::string smoothing = name_of(options.smoothing.method), orient = name_of(options.orientation.method),
              fit_normals = name_of(options.fit_normals);
  std::vector<double> viewpoint;
  o.take("neighbours", options.neighbours);
  o.take("angle", options.select_angle_deg);
  const bool iterations = o.take("smooth_iterations", options.smoothing.iterations);
  o.take("smoothing", smoothing);
  if (!o.take("lambda_", options.smoothing.lambda)) o.take("lambda", options.smoothing.lambda);
  o.take("mu", options.smoothing.mu);
  o.take(smooth_sigma, options.smoothing.sigma_ratio);
  o.take("orient", orient);
  o.take("viewpoint", viewpoint);
  o.take("fit_normals", fit_normals);
  bool all_sheets = false;
  o.take("all_sheets", all_sheets);
  options.own_sheet = !all_sheets;
  // The CLI11 checks of the flags.
  if (options.neighbours < 3 || options.neighbours > 1000)
    throw Error(fn + ": neighbours=" + std::to_string(options.neighbours) + " is outside 3..1000");
  if (!(options.select_angle_deg >= 0 && options.select_angle_deg <= 179))
    throw Error(fn + ": angle must be in [0, 179] degrees");
  if (iterations && (options.smoothing.iterations < 0 || options.smoothing.iterations > 1000))
    throw Error(fn + ": smooth_iterations=" + std::to_string(options.smoothing.iterations) + " is outside 0..1000");
  // EstimateFlags::resolve.
  options.adaptive_smoothing = !iterations;
  options.smoothing.method = parse_option<SmoothingMethod>(fn, "smoothing", smoothing);
  options.fit_normals = parse_option<NormalMethod>(fn, "fit_normals", fit_normals);
  options.orientation.method = parse_option<OrientationMethod>(fn, "orient", orient);
  if (options.orientation.method == OrientationMethod::viewpoint) {
    if (viewpoint.size() != 3) throw Error(fn + ": orient='viewpoint' needs viewpoint=(x, y, z)");
  } else if (!viewpoint.empty()) {
    throw Error(fn + ": viewpoint is only used with orient='viewpoint'");
  }
  validate(options, fn.c_str());
  // EstimateFlags::apply_cloud.
  const double entries = static_cast<double>(options.neighbours) * static_cast<double>(cloud.size());
  if (options.neighbours > kDefaultNeighbours && entries > kMaxNeighbourEntries) {
    const int most = std::max(kDefaultNeighbours, static_cast<int>(kMaxNeighbourEntries / static_cast<double>(cloud.size())));
    throw Error(fn + ": neighbours=" + std::to_string(options.neighbours) + " for " + std::to_string(cloud.size()) +
                " points needs too much memory; at most " + std::to_string(most) + " for this cloud");
  }
  if (options.orientation.method == OrientationMethod::input_normals && !cloud.has_normals())
    throw Error(fn + ": orient='input' needs a cloud with normals");
  if (options.orientation.method == OrientationMethod::viewpoint) {
    if (!std::all_of(viewpoint.begin(), viewpoint.end(), [](double v) { return std::isfinite(v); }))
      throw Error(fn + ": viewpoint must be finite");
    options.orientation.viewpoint = Vec3d(viewpoint[0], viewpoint[1], viewpoint[2]) - cloud.origin;
  }
  return options;
}

namespace {

struct PyCurvature {
  py::array_t<double> normals, k1, k2, d1, d2, spacing;
  py::array_t<std::uint8_t> status;
  double noise_ratio = 0;
  int smoothing_iterations = 0;
  std::size_t components = 0;
};

PyCurvature curvature(const PyCloud& held, const py::kwargs& kwargs) {
  Options o(kwargs, "curvature");
  const CurvatureOptions options = estimate_options(o, "sigma", held.cloud);
  py::object progress = py::none();
  o.take("progress", progress);
  o.finish();
  Released released(progress);
  const ProgressFn report = released.progress();
  struct Result {
    IndexedCloud indexed;
    CurvatureField field;
  };
  Result r = released.run([&] {
    Result out;
    out.indexed = index_copy(held.cloud);
    out.field = estimate_curvature(*out.indexed.cloud, *out.indexed.tree, options, report);
    return out;
  });
  // Back to the cloud's order, as the writers restore it: field entry i belongs to point
  // input_order[i].
  const std::vector<std::uint32_t>& order = r.indexed.cloud->input_order;
  const std::size_t n = r.field.size();
  auto at = [&](std::size_t i) -> std::size_t { return order.empty() ? i : order[i]; };
  auto vectors = [&](const std::vector<Vec3f>& v) {
    py::array_t<double> out = new_rows(n);
    double* d = out.mutable_data();
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) d[3 * at(i) + a] = v[i][a];
    return out;
  };
  auto scalars = [&](const std::vector<float>& v) {
    py::array_t<double> out(static_cast<py::ssize_t>(n));
    double* d = out.mutable_data();
    for (std::size_t i = 0; i < n; ++i) d[at(i)] = v[i];
    return out;
  };
  PyCurvature out;
  out.normals = vectors(r.field.normals);
  out.d1 = vectors(r.field.d1);
  out.d2 = vectors(r.field.d2);
  out.k1 = scalars(r.field.k1);
  out.k2 = scalars(r.field.k2);
  out.spacing = scalars(r.field.kept.spacing);
  out.status = py::array_t<std::uint8_t>(static_cast<py::ssize_t>(n));
  for (std::size_t i = 0; i < n; ++i) out.status.mutable_data()[at(i)] = static_cast<std::uint8_t>(r.field.status[i]);
  out.noise_ratio = r.field.noise_ratio;
  out.smoothing_iterations = r.field.smoothing_iterations;
  out.components = r.field.components;
  return out;
}

}  // namespace

void bind_curvature(py::module_& m) {
  py::class_<PyCurvature>(m, "Curvature",
                          "Per-point estimates of cc.curvature, in the cloud's order (float32 values as float64).")
      .def_readonly("normals", &PyCurvature::normals, "(N, 3) unit normals, oriented outwards; NaN where no tangent plane.")
      .def_readonly("k1", &PyCurvature::k1, "(N,) larger principal curvature, 1/unit, convex positive; NaN where not ok.")
      .def_readonly("k2", &PyCurvature::k2, "(N,) smaller principal curvature (k1 >= k2); NaN where not ok.")
      .def_readonly("d1", &PyCurvature::d1, "(N, 3) unit direction of k1; NaN where not ok.")
      .def_readonly("d2", &PyCurvature::d2, "(N, 3) unit direction of k2 (d1 x d2 = normal); NaN where not ok.")
      .def_readonly("spacing", &PyCurvature::spacing, "(N,) s_p: distance to the farthest kept neighbour (the file's 'sp').")
      .def_readonly("status", &PyCurvature::status,
                    "(N,) uint8: 0 ok, 1 too few neighbours, 2 no tangent plane, 3 singular fit (the file's 'status').")
      .def_readonly("noise_ratio", &PyCurvature::noise_ratio)
      .def_readonly("smoothing_iterations", &PyCurvature::smoothing_iterations)
      .def_readonly("components", &PyCurvature::components)
      .def("__len__", [](const PyCurvature& c) { return c.status.shape(0); });
  m.def("_curvature", &curvature, py::arg("cloud"));
}

}  // namespace cloudcurves::python
