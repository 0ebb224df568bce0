// cc.Cloud, cc.read_cloud, cc.write_cloud.
#include <cloudcurves/io/cloud_io.h>

#include <algorithm>

#include "bindings.h"
#include "io/cloud_builder.h"  // the readers' builder: origin, exact coordinates, normals as a file gets them

namespace cloudcurves::python {

namespace {

// The cloud of (N, 3) world coordinates and optional normals, built as the readers build one from
// a binary file: the same global shift (origin), float32 local points and exact coordinates.
CloudHandle cloud_from_arrays(const py::handle& points, const py::handle& normals) {
  const Rows3 xyz(points, "Cloud: points", /*finite=*/true);
  std::optional<Rows3> nxyz;
  if (!normals.is_none()) {
    nxyz.emplace(normals, "Cloud: normals", /*finite=*/false);
    if (nxyz->size() != xyz.size())
      throw Error("Cloud: normals has " + std::to_string(nxyz->size()) + " rows for " + std::to_string(xyz.size()) +
                  " points");
  }
  using io_detail::Column;
  using io_detail::Role;
  auto column = [](Role role) {
    Column c;
    c.role = role;
    return c;
  };
  std::vector<Column> columns = {column(Role::x), column(Role::y), column(Role::z)};
  if (nxyz) columns.insert(columns.end(), {column(Role::nx), column(Role::ny), column(Role::nz)});
  const bool float32 = xyz.float32();  // as a binary file of float32 coordinates
  auto held = std::make_shared<PyCloud>();
  ReadReport report;
  {
    py::gil_scoped_release release;
    io_detail::CloudBuilder builder(columns, "Cloud", ReadOptions{}, float32 ? io_detail::Written::float32
                                                                             : io_detail::Written::binary);
    builder.reserve(xyz.size());
    const double* in_place = nxyz ? nullptr : xyz.contiguous_float64();
    if (in_place != nullptr) {
      builder.add_many(in_place, xyz.size(), "row", 0, 1);
    } else {
      constexpr std::size_t kChunk = 65536;
      const std::size_t stride = columns.size();
      std::vector<double> chunk(kChunk * stride);
      for (std::size_t begin = 0; begin < xyz.size(); begin += kChunk) {
        const std::size_t end = std::min(xyz.size(), begin + kChunk);
        xyz.rows(begin, end, chunk.data(), stride, 0);
        if (nxyz) nxyz->rows(begin, end, chunk.data(), stride, 3);
        builder.add_many(chunk.data(), end - begin, "row", begin, 1);
      }
    }
    held->cloud = builder.finish(report);
  }
  for (const std::string& w : report.warnings)
    if (PyErr_WarnEx(PyExc_RuntimeWarning, w.c_str(), 1) != 0) throw py::error_already_set();
  return held;
}

py::object normals_of(const Cloud& c) {
  if (!c.has_normals()) return py::none();
  return float_rows(c.normals);
}

}  // namespace

void bind_cloud(py::module_& m) {
  py::class_<PyCloud, CloudHandle>(m, "Cloud", R"(A point cloud.

Cloud(points, normals=None): points is an (N, 3) array of world coordinates (float32 or float64 are
read in place whatever their strides; integer arrays are converted), normals an optional (N, 3)
array. The points are stored as the library stores a file's: float32 in a local frame whose world
position is `origin` (a global shift for georeferenced coordinates, chosen as the readers choose
it), with the exact coordinates kept for the few points float32 cannot hold. Raises ValueError for
a wrong shape or dtype and for NaN/Inf coordinates.)")
      .def(py::init(&cloud_from_arrays), py::arg("points"), py::arg("normals") = py::none())
      .def("__len__", [](const PyCloud& c) { return c.cloud.size(); })
      .def_property_readonly(
          "points",
          [](const PyCloud& c) {
            py::array_t<double> out = new_rows(c.cloud.size());
            double* d = out.mutable_data();
            for (std::size_t i = 0; i < c.cloud.size(); ++i) {
              const Vec3d w = c.cloud.world(i);
              d[3 * i] = w.x(), d[3 * i + 1] = w.y(), d[3 * i + 2] = w.z();
            }
            return out;
          },
          "(N, 3) float64 world coordinates in the file's (or array's) order; a new array on each access.")
      .def_property_readonly("normals", [](const PyCloud& c) { return normals_of(c.cloud); },
                             "(N, 3) float64 unit normals, or None when the cloud has none.")
      .def_property_readonly(
          "colours",
          [](const PyCloud& c) -> py::object {
            if (!c.cloud.has_colours()) return py::none();
            py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(c.cloud.size()), static_cast<py::ssize_t>(3)});
            std::uint8_t* d = out.mutable_data();
            for (std::size_t i = 0; i < c.cloud.size(); ++i) {
              d[3 * i] = c.cloud.colours[i].r, d[3 * i + 1] = c.cloud.colours[i].g, d[3 * i + 2] = c.cloud.colours[i].b;
            }
            return out;
          },
          "(N, 3) uint8 red, green, blue, or None.")
      .def_property_readonly(
          "fields",
          [](const PyCloud& c) {
            py::dict out;
            for (const ScalarField& f : c.cloud.fields) {
              py::array_t<float> values(static_cast<py::ssize_t>(f.values.size()));
              std::copy(f.values.begin(), f.values.end(), values.mutable_data());
              out[py::str(f.name)] = values;
            }
            return out;
          },
          "The named per-point scalar fields of the file (intensity, k1, ...), as float32 arrays.")
      .def_property_readonly(
          "origin", [](const PyCloud& c) { return py::make_tuple(c.cloud.origin.x(), c.cloud.origin.y(), c.cloud.origin.z()); },
          "World coordinates of the local frame's origin (the global shift; (0, 0, 0) for most clouds).")
      .def_property_readonly("source", [](const PyCloud& c) { return c.source; },
                             "The path read_cloud read, or 'Cloud' for a cloud made from arrays.")
      .def("__repr__", [](const PyCloud& c) {
        return "<cloudcurves.Cloud of " + std::to_string(c.cloud.size()) + " points" +
               (c.cloud.has_normals() ? " with normals" : "") + " from " + c.source + ">";
      });

  m.def(
      "_read_cloud",
      [](const std::string& path, bool strict, std::optional<bool> normals) {
        ReadOptions options;
        options.strict = strict;
        options.xyz_normals = normals;
        ReadResult result;
        {
          py::gil_scoped_release release;
          result = read_cloud(path, options);
        }
        auto held = std::make_shared<PyCloud>();
        held->cloud = std::move(result.cloud);
        held->source = path;
        return py::make_tuple(held, result.report.warnings);
      },
      py::arg("path"), py::arg("strict") = false, py::arg("normals") = py::none());

  m.def(
      "_write_cloud",
      [](const std::string& path, const PyCloud& c, bool ascii, int precision) {
        WriteOptions options;
        options.ascii = ascii;
        options.precision = precision;
        if (precision < 1 || precision > 17) throw Error("write_cloud: precision=" + std::to_string(precision) + " is outside 1..17");
        py::gil_scoped_release release;
        return write_cloud(path, c.cloud, options).warnings;
      },
      py::arg("path"), py::arg("cloud"), py::arg("ascii") = false, py::arg("precision") = 9);
}

}  // namespace cloudcurves::python
