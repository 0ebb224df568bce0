// cc.features and cc.illustration: the library calls of `cloudcurves features`
// (apps/cli/features_command.cpp), with its flags as keywords and its defaults.
#include <cloudcurves/core/format.h>
#include <cloudcurves/export/feature_export.h>
#include <cloudcurves/export/illustration.h>
#include <cloudcurves/features/feature_pipeline.h>

#include <cmath>

#include "bindings.h"

namespace cloudcurves::python {

namespace {

// The limits features_command.cpp checks to name the flag.
constexpr double kMaxDrawingMm = 1e9;
constexpr double kMaxSliceSpacings = 100;
constexpr double kMaxRingSpacings = 50;

// --style, --views, --no-align, --unit, --scale: the drawing flags of `features`.
struct DrawingFlags {
  std::string style = to_string(IllustrationOptions{}.style), views = "front,back", unit = "mm";
  bool no_align = false;
  double scale = 0;  // 0: automatic_scale
  void take(Options& o) {
    o.take("style", style);
    o.take("views", views);
    o.take("no_align", no_align);
    o.take("unit", unit);
    o.take("scale", scale);
    parse_option<IllustrationStyle>(o.function(), "style", style);
    if (!(scale >= 0 && std::isfinite(scale))) throw Error(o.function() + ": scale must be a non-negative number");
  }
};

std::vector<std::string> split_views(const std::string& function, const std::string& text) {
  std::vector<std::string> views;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string v = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (v != "front" && v != "back" && v != "left" && v != "right")
      throw Error(function + ": views: '" + v + "' is not a view (front, back, left, right)");
    views.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return views;
}

// One run of the pipeline, kept for cc.illustration: the indexed copy the lines refer to.
struct FeatureRun {
  CloudHandle source;
  IndexedCloud indexed;
  FeatureLines result;
  FeatureParameters parameters;
  double spacing = 0;
  std::vector<Vec3f> normals;  // the pipeline's oriented normals per point (analysis shading)
  DrawingFlags drawing;
};

struct PyFeatureLine {
  std::string id, type;
  bool sharp = false, closed = false;
  double mean_curvature = 0;
  double turn_deg = NAN;
  int junction_ends = 0;
  py::array_t<double> points;
  py::array_t<std::int64_t> source_points;
  py::object spline = py::none();
};

struct PyFeatureLines {
  std::shared_ptr<FeatureRun> run;
  py::list lines;
  std::string json() const { return feature_lines_json(*run->indexed.cloud, run->result, &run->parameters); }
};

// One member of lines.json as Python objects (a new object: no accessor into a temporary).
py::object json_member(const PyFeatureLines& lines, const char* name) {
  const py::object document = py::module_::import("json").attr("loads")(lines.json());
  return document[name];
}

void non_negative(const Options& o, const char* name, double v) {
  if (!(v >= 0 && std::isfinite(v))) throw Error(o.function() + ": " + std::string(name) + " must be a non-negative number");
}

PyFeatureLines features(const CloudHandle& held, const py::kwargs& kwargs) {
  Options o(kwargs, "features");
  FeatureLineOptions lines;
  std::string strength = "prominence", junctions = to_string(FeatureLineOptions{}.junctions);
  std::vector<double> ring = {6, 12};
  bool no_close = false, keep_outliers = false, no_denoise = false;
  bool no_place = false, no_trim = false, no_split_lands = false, keep_copies = false, keep_flat = false;
  bool keep_borders = false;
  double noise = 0;
  o.take("sigma", lines.sigma);
  o.take("bend", lines.automatic.bend);
  o.take("strength", strength);
  o.take("ring", ring);
  o.take("axes", lines.axes);
  o.take("keep_outliers", keep_outliers);
  o.take("no_denoise", no_denoise);
  o.take("noise", noise);
  o.take("slice", lines.slice_spacings);
  o.take("min_line", lines.min_line_spacings);
  o.take("min_branch", lines.min_branch_spacings);
  o.take("sharp", lines.sharp);
  o.take("sharp_turn", lines.sharp_turn_deg);
  o.take("no_close", no_close);
  o.take("no_place", no_place);
  o.take("no_trim", no_trim);
  o.take("no_split_lands", no_split_lands);
  o.take("keep_copies", keep_copies);
  o.take("keep_flat", keep_flat);
  o.take("keep_borders", keep_borders);
  o.take("junctions", junctions);
  DrawingFlags drawing;
  drawing.take(o);
  const CurvatureOptions estimate = estimate_options(o, "smooth_sigma", held->cloud);
  py::object progress = py::none();
  o.take("progress", progress);
  o.finish();
  // The CLI11 checks of the flags, then run_features' own.
  non_negative(o, "sigma", lines.sigma);
  non_negative(o, "noise", noise);
  non_negative(o, "min_line", lines.min_line_spacings);
  non_negative(o, "min_branch", lines.min_branch_spacings);
  non_negative(o, "sharp", lines.sharp);
  if (!(lines.sharp_turn_deg >= 0 && lines.sharp_turn_deg <= 180)) throw Error("features: sharp_turn must be in [0, 180] degrees");
  if (!(lines.automatic.bend >= 0 && lines.automatic.bend <= 10)) throw Error("features: bend must be in [0, 10]");
  if (!(lines.slice_spacings > 0 && lines.slice_spacings <= kMaxSliceSpacings))
    throw Error("features: slice must be in (0, " + format_number(kMaxSliceSpacings) + "] spacings");
  if (strength != "prominence" && strength != "curvature")
    throw Error("features: strength='" + strength + "' is not one of prominence, curvature");
  if (ring.size() != 2) throw Error("features: ring must be (inner, outer)");
  non_negative(o, "ring", ring[0]);
  non_negative(o, "ring", ring[1]);
  if (!(ring[1] > ring[0]) || ring[1] > kMaxRingSpacings)
    throw Error("features: ring=(" + format_number(ring[0]) + ", " + format_number(ring[1]) +
                "): outer must exceed inner and be at most " + format_number(kMaxRingSpacings) +
                " spacings (the time grows with the ring's area)");
  lines.junctions = parse_option<JunctionRule>("features", "junctions", junctions);
  lines.close_open_ends = !no_close;
  lines.place_on_crease = !no_place;
  lines.trim_off_crease = !no_trim;
  lines.split_lands = !no_split_lands;
  if (keep_copies) lines.duplicate_spacings = 0;
  if (keep_flat) lines.face_turn_sigmas = 0;
  if (keep_borders) lines.drop_open_borders = false;
  lines.prominence = strength == "prominence";
  lines.ring.inner_spacings = ring[0];
  lines.ring.outer_spacings = ring[1];
  validate(lines, "features");
  split_views("features", drawing.views);
  FeatureCleaning cleaning;
  cleaning.remove_outliers = !keep_outliers;
  cleaning.denoise = !no_denoise;
  cleaning.noise_sigma = noise;

  auto run = std::make_shared<FeatureRun>();
  run->source = held;
  run->drawing = drawing;
  Released released(progress);
  const ProgressFn report = released.progress();
  released.run([&] {
    run->indexed = index_copy(held->cloud);
    FeaturePipeline pipeline(*run->indexed.cloud, *run->indexed.tree, cleaning, report);
    run->spacing = pipeline.spacing();
    pipeline.field(estimate, report);
    run->result = pipeline.extract(estimate, lines, report);
    run->parameters = pipeline.parameters(estimate, lines, run->result);
    run->parameters.cloud = held->source;
    run->normals = pipeline.normals_per_point();
  });

  PyFeatureLines out;
  out.run = run;
  const Cloud& cloud = *run->indexed.cloud;
  std::size_t ridge = 0, valley = 0;
  for (const FeatureLine& line : run->result.lines) {
    PyFeatureLine p;
    p.type = to_string(line.type);
    p.id = p.type + "-" + std::to_string(line.type == FeatureType::ridge ? ridge++ : valley++);  // as lines.json
    p.sharp = line.sharp;
    p.closed = line.closed;
    p.mean_curvature = line.mean_curvature;
    p.turn_deg = line.turn_deg;
    p.junction_ends = line.junction_ends;
    p.points = world_points(line.polyline, cloud.origin);
    p.source_points = py::array_t<std::int64_t>(static_cast<py::ssize_t>(line.points.size()));
    for (std::size_t i = 0; i < line.points.size(); ++i)
      p.source_points.mutable_data()[i] = cloud.input_order.empty() ? line.points[i] : cloud.input_order[line.points[i]];
    p.spline = spline_of(line.spline, cloud.origin);
    out.lines.append(py::cast(std::move(p)));
  }
  return out;
}

// Lines of any origin (FeatureLine objects of another cloud, (K, 3) arrays) in `cloud`'s frame.
std::vector<FeatureLine> lines_in_frame(const py::handle& lines, const Cloud& cloud) {
  std::vector<FeatureLine> out;
  std::size_t index = 0;
  for (const py::handle& item : lines) {
    FeatureLine line;
    const bool has_points = py::hasattr(item, "points");
    const Rows3 rows(has_points ? item.attr("points") : item, "illustration: lines[" + std::to_string(index) + "]", false);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      Vec3d p;
      rows.row(i, p.data());
      line.polyline.push_back(p - cloud.origin);
    }
    if (has_points && py::hasattr(item, "type")) {
      const std::string type = py::str(item.attr("type"));
      if (type != "ridge" && type != "valley")
        throw Error("illustration: lines[" + std::to_string(index) + "].type='" + type + "' is not ridge or valley");
      line.type = type == "valley" ? FeatureType::valley : FeatureType::ridge;
    }
    if (has_points && py::hasattr(item, "sharp")) line.sharp = item.attr("sharp").cast<bool>();
    out.push_back(std::move(line));
    ++index;
  }
  return out;
}

std::string illustration(const CloudHandle& held, const py::handle& lines, const py::kwargs& kwargs) {
  Options o(kwargs, "illustration");
  // The run's drawing flags are the defaults; keywords here override them.
  const PyFeatureLines* run_lines = py::isinstance<PyFeatureLines>(lines) ? &lines.cast<const PyFeatureLines&>() : nullptr;
  const bool same_cloud = run_lines != nullptr && run_lines->run->source == held;
  DrawingFlags flags = run_lines != nullptr ? run_lines->run->drawing : DrawingFlags{};
  flags.take(o);
  o.finish();
  IllustrationOptions drawing;
  drawing.style = parse_option<IllustrationStyle>("illustration", "style", flags.style);
  drawing.views = split_views("illustration", flags.views);
  drawing.align = !flags.no_align;
  drawing.unit = flags.unit;
  const double length = bounding_box(held->cloud).extent().maxCoeff();
  if (flags.scale > 0 && !(length * flags.scale <= kMaxDrawingMm))
    throw Error("illustration: scale " + format_number(flags.scale) + " draws the cloud (" + format_number(length) + " " +
                flags.unit + " long) " + format_number(length * flags.scale) + " mm long; a drawing is at most " +
                format_number(kMaxDrawingMm) + " mm");
  if (same_cloud) {
    // Exactly what `cloudcurves features` draws into illustration.svg.
    const FeatureRun& run = *run_lines->run;
    drawing.spacing = run.spacing;
    drawing.scale = flags.scale > 0 ? flags.scale : automatic_scale(length, drawing.unit);
    py::gil_scoped_release release;
    if (drawing.style == IllustrationStyle::analysis) {
      Cloud shaded = *run.indexed.cloud;
      shaded.normals = run.normals;
      return illustration_svg(shaded, run.result.lines, drawing);
    }
    return illustration_svg(*run.indexed.cloud, run.result.lines, drawing);
  }
  const std::vector<FeatureLine> converted = lines_in_frame(lines, held->cloud);
  drawing.scale = flags.scale > 0 ? flags.scale : automatic_scale(length, drawing.unit);
  py::gil_scoped_release release;
  return illustration_svg(held->cloud, converted, drawing);
}

}  // namespace

void bind_features(py::module_& m) {
  py::class_<PyFeatureLine>(m, "FeatureLine", "A ridge or valley line of cc.features, as lines.json holds it (world coordinates).")
      .def_readonly("id", &PyFeatureLine::id, "'ridge-0', 'valley-3', ... as in lines.json.")
      .def_readonly("type", &PyFeatureLine::type, "'ridge' or 'valley'.")
      .def_readonly("sharp", &PyFeatureLine::sharp,
                    "Drawn thick: the surface turns across it by at least sharp_turn degrees (or K(l) above sharp).")
      .def_readonly("turn_deg", &PyFeatureLine::turn_deg,
                    "How far the surface turns across the line, degrees (median over its points; NaN: not measured).")
      .def_readonly("closed", &PyFeatureLine::closed, "A loop.")
      .def_readonly("mean_curvature", &PyFeatureLine::mean_curvature, "K(l): mean |strength| over the line's points.")
      .def_readonly("junction_ends", &PyFeatureLine::junction_ends)
      .def_readonly("points", &PyFeatureLine::points, "(K, 3) float64: the smoothed line, world coordinates.")
      .def_readonly("source_points", &PyFeatureLine::source_points,
                    "(J,) int64: the cloud points the line was grown through, indices in the cloud's order.")
      .def_readonly("spline", &PyFeatureLine::spline, "The cubic least-squares B-spline (world coordinates), or None.")
      .def("__repr__", [](const PyFeatureLine& l) {
        return "<cloudcurves.FeatureLine " + l.id + (l.sharp ? " sharp" : "") + ", " + std::to_string(l.points.shape(0)) +
               " points>";
      });
  py::class_<PyFeatureLines>(m, "FeatureLines", "The lines of cc.features: a sequence of FeatureLine, ridges first.")
      .def("__len__", [](const PyFeatureLines& l) { return py::len(l.lines); })
      .def("__getitem__", [](const PyFeatureLines& l, const py::object& i) -> py::object { return l.lines[i]; })
      .def("__iter__", [](const PyFeatureLines& l) { return l.lines.attr("__iter__")(); })
      .def("to_json", &PyFeatureLines::json,
           "The text of `cloudcurves features`' lines.json for this run (the same bytes for the same cloud path).")
      .def_property_readonly(
          "report", [](const PyFeatureLines& l) { return json_member(l, "report"); },
          "lines.json's 'report': sigma, sharp threshold, spacing, slice, counts.")
      .def_property_readonly(
          "parameters",
          [](const PyFeatureLines& l) { return json_member(l, "parameters"); },
          "lines.json's 'parameters': what the run asked for and chose.")
      .def("__repr__", [](const PyFeatureLines& l) {
        return "<cloudcurves.FeatureLines " + std::to_string(py::len(l.lines)) + " lines>";
      });
  m.def("_features", &features, py::arg("cloud"));
  m.def("_illustration", &illustration, py::arg("cloud"), py::arg("lines"));
}

}  // namespace cloudcurves::python
