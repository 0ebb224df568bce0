// cc.project and cc.draw: the library calls of `cloudcurves project` and `cloudcurves draw`
// (apps/cli/project_command.cpp, draw_command.cpp), with the same defaults.
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/export/curves.h>
#include <cloudcurves/names.h>
#include <cloudcurves/project/projection.h>

#include <cmath>

#include "bindings.h"
#include "json_input.h"
#include "requests.h"

namespace cloudcurves::python {

namespace {

// --method, --eps, --h, --max-iterations (projection_flags.cpp), checked as the CLI checks them.
ProjectionOptions projection_options(Options& o) {
  ProjectionOptions p;
  std::string method = to_string(p.method);
  o.take("method", method);
  p.method = parse_option<ProjectionMethod>(o.function(), "method", method);
  o.take("eps", p.eps);
  o.take("h", p.h);
  o.take("max_iterations", p.max_iterations);
  if (!(p.eps > 0 && std::isfinite(p.eps))) throw Error(o.function() + ": eps must be a positive number");
  if (!(p.h > 0 && std::isfinite(p.h))) throw Error(o.function() + ": h must be a positive number");
  if (p.max_iterations < 1 || p.max_iterations > 100000)
    throw Error(o.function() + ": max_iterations=" + std::to_string(p.max_iterations) + " is outside 1..100000");
  return p;
}

py::object take_progress(Options& o) {
  py::object progress = py::none();
  o.take("progress", progress);
  if (!progress.is_none() && !PyCallable_Check(progress.ptr())) throw Error(o.function() + ": progress must be callable");
  return progress;
}

constexpr std::size_t kRayBatch = 8192;  // rays between two checks for Ctrl+C

py::tuple project(const PyCloud& held, const py::handle& origins, const py::handle& directions, const py::kwargs& kwargs) {
  Options o(kwargs, "project");
  const ProjectionOptions options = projection_options(o);
  py::object progress = take_progress(o);
  o.finish();
  const Rows3 p(origins, "project: origins", false), n(directions, "project: directions", false);
  if (p.size() != n.size())
    throw Error("project: " + std::to_string(p.size()) + " origins but " + std::to_string(n.size()) + " directions");
  const Cloud& cloud = held.cloud;
  // The CLI's rays are world coordinates: world_to_local as project_command.cpp does. Checked here
  // first, as project_points checks them, so that messages name the row of the whole array.
  std::vector<Ray> rays(p.size());
  for (std::size_t i = 0; i < rays.size(); ++i) {
    Vec3d origin, direction;
    p.row(i, origin.data());
    n.row(i, direction.data());
    if (!origin.allFinite()) throw Error("project: origins row " + std::to_string(i) + " is not finite");
    if (!direction.allFinite() || direction.norm() == 0)
      throw Error("project: directions row " + std::to_string(i) + " is zero or not finite");
    rays[i] = world_to_local(Ray{origin, direction}, cloud.origin);
  }
  Released released(progress);
  const ProgressFn report = released.progress();
  std::vector<ProjectionResult> results = released.run([&] {
    IndexedCloud indexed = index_copy(cloud);
    const ProjectionContext context(*indexed.cloud, *indexed.tree);
    std::vector<ProjectionResult> all;
    all.reserve(rays.size());
    report("projection", 0);
    for (std::size_t begin = 0; begin < rays.size(); begin += kRayBatch) {
      const std::vector<Ray> batch(rays.begin() + begin, rays.begin() + std::min(rays.size(), begin + kRayBatch));
      for (ProjectionResult& r : project_points(context, batch, options)) all.push_back(r);
      report("projection", static_cast<double>(all.size()) / static_cast<double>(rays.size()));
    }
    return all;
  });
  py::array_t<double> hits = new_rows(results.size());
  py::array_t<std::int64_t> iterations(static_cast<py::ssize_t>(results.size()));
  py::array_t<std::int64_t> subcloud(static_cast<py::ssize_t>(results.size()));
  py::list status;
  double* h = hits.mutable_data();
  for (std::size_t i = 0; i < results.size(); ++i) {
    const ProjectionResult& r = results[i];
    const bool miss = r.status == ProjectionStatus::miss || !r.point.allFinite();  // projection_json's null
    const Vec3d w = r.point + cloud.origin;
    for (int a = 0; a < 3; ++a) h[3 * i + a] = miss ? std::nan("") : w[a];
    iterations.mutable_data()[i] = r.iterations;
    subcloud.mutable_data()[i] = static_cast<std::int64_t>(r.subcloud_size);
    status.append(to_string(r.status));  // names.h: the JSON documents' names
  }
  return py::make_tuple(hits, status, iterations, subcloud, to_string(options.method));
}

struct PyCurve {
  std::string id, status, mode;
  py::array_t<double> points;
  py::object spline = py::none();
  std::size_t missed = 0;
  std::vector<std::size_t> gaps;
  bool capped = false;
};

py::list draw(const PyCloud& held, const std::string& design_text, const std::string& design_path, const py::kwargs& kwargs) {
  Options o(kwargs, "draw");
  DrawOptions options;
  std::string mode = to_string(DrawOptions{}.mode);
  double gamma = 0.5;
  int degree = 3;
  o.take("mode", mode);
  o.take("gamma", gamma);
  o.take("degree", degree);
  options.projection = projection_options(o);
  py::object progress = take_progress(o);
  o.finish();
  if (!(gamma >= 0 && gamma <= 1)) throw Error("draw: gamma=" + std::to_string(gamma) + " is outside [0, 1]");
  if (degree < 1 || degree > 15) throw Error("draw: degree=" + std::to_string(degree) + " is outside 1..15");
  options.mode = parse_option<DrawMode>("draw", "mode", mode);
  options.gamma = gamma;
  options.degree = degree;
  const std::string name = design_path.empty() ? "design" : design_path;
  const std::vector<app::DesignEntry> design =
      app::parse_design(design_path.empty() ? app::JsonInput::from_text(design_text, name) : app::JsonInput(design_path));

  const Cloud& cloud = held.cloud;
  Released released(progress);
  const ProgressFn report = released.progress();
  std::vector<std::pair<ExportedCurve, DrawnCurve>> drawn = released.run([&] {
    IndexedCloud indexed = index_copy(cloud);
    const ProjectionContext context(*indexed.cloud, *indexed.tree);
    std::vector<std::pair<ExportedCurve, DrawnCurve>> out;
    for (std::size_t c = 0; c < design.size(); ++c) {
      report("draw", static_cast<double>(c) / static_cast<double>(design.size()));
      DesignPolyline local = design[c].polyline;
      for (auto& v : local.vertices) v -= indexed.cloud->origin;
      DrawnCurve curve;
      try {
        curve = draw_curve(context, local, options);
      } catch (const Error& e) {
        throw Error(name + ": /polylines/" + std::to_string(c) + ": " + e.what());
      }
      if (curve.status == CurveStatus::failed)
        throw Error(name + ": /polylines/" + std::to_string(c) + ": the curve misses the cloud (fewer than 2 nodes hit it)");
      ExportedCurve exported = exported_curve(curve, indexed.cloud->origin, design[c].id);
      out.emplace_back(std::move(exported), std::move(curve));
    }
    report("draw", 1);
    return out;
  });
  py::list curves;
  for (auto& [exported, curve] : drawn) {
    PyCurve p;
    p.id = exported.id;
    p.status = to_string(curve.status);
    p.mode = to_string(curve.mode);
    p.points = world_points(exported.points, Vec3d::Zero());
    p.spline = spline_of(exported.spline, Vec3d::Zero());
    p.missed = curve.missed;
    p.gaps = curve.gaps;
    p.capped = curve.capped;
    curves.append(py::cast(std::move(p)));
  }
  return curves;
}

}  // namespace

void bind_projection(py::module_& m) {
  m.def("_project", &project, py::arg("cloud"), py::arg("origins"), py::arg("directions"));
  py::class_<PyCurve>(m, "Curve", "A curve drawn onto the cloud (world coordinates), as `cloudcurves draw` exports it.")
      .def_readonly("id", &PyCurve::id, "The design polyline's id ('' when it had none).")
      .def_readonly("status", &PyCurve::status, "'complete', or 'partial' when some nodes missed the cloud.")
      .def_readonly("mode", &PyCurve::mode)
      .def_readonly("points", &PyCurve::points, "(K, 3) float64: the polyline on the cloud.")
      .def_readonly("spline", &PyCurve::spline, "The interpolating B-spline (spline modes), else None.")
      .def_readonly("missed", &PyCurve::missed, "Nodes whose projection missed the cloud (dropped).")
      .def_readonly("gaps", &PyCurve::gaps, "Indices i where points[i-1]..points[i] bridges missed nodes.")
      .def_readonly("capped", &PyCurve::capped)
      .def("__repr__", [](const PyCurve& c) {
        return "<cloudcurves.Curve " + c.mode + " " + c.status + ", " + std::to_string(c.points.shape(0)) + " points>";
      });
  m.def("_draw", &draw, py::arg("cloud"), py::arg("design_text"), py::arg("design_path"));
}

}  // namespace cloudcurves::python
