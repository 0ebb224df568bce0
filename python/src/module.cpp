// The extension module cloudcurves._core: error translation and the shared helpers of bindings.h.
// python/cloudcurves/__init__.py is the public face; it re-exports what is bound here.
#include <cloudcurves/core/parallel.h>
#include <cloudcurves/core/version.h>

#include <cmath>
#include <cstring>
#include <new>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "bindings.h"

namespace cloudcurves::python {

Rows3::Rows3(const py::handle& object, const std::string& what, bool finite) {
  py::array a = py::array::ensure(object);
  if (!a) throw Error(what + ": expected an (N, 3) array of numbers, got " + std::string(py::str(py::type::of(object))));
  const char kind = a.dtype().kind();
  if (kind == 'i' || kind == 'u') {
    a = py::array_t<double, py::array::forcecast>::ensure(a);  // exact up to 2^53
  } else if (!(kind == 'f' && (a.itemsize() == 4 || a.itemsize() == 8))) {
    throw Error(what + ": dtype " + std::string(py::str(a.dtype())) +
                " is not supported; use float32 or float64 (e.g. .astype(numpy.float64))");
  }
  if (a.ndim() != 2 || a.shape(1) != 3) {
    std::string shape = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
    throw Error(what + ": expected shape (N, 3), got " + shape + (a.ndim() == 1 ? ",)" : ")"));
  }
  array_ = a;
  n_ = static_cast<std::size_t>(a.shape(0));
  data_ = static_cast<const char*>(a.data());
  s0_ = a.strides(0);
  s1_ = a.strides(1);
  float32_ = a.itemsize() == 4;
  if (finite) {
    double v[3];
    for (std::size_t i = 0; i < n_; ++i) {
      row(i, v);
      if (!(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2])))
        throw Error(what + ": row " + std::to_string(i) + " is not finite (NaN or Inf)");
    }
  }
}

void Rows3::row(std::size_t i, double* out) const {
  const char* r = data_ + static_cast<py::ssize_t>(i) * s0_;
  for (int a = 0; a < 3; ++a) {
    const char* p = r + a * s1_;
    if (float32_) {
      float f;
      std::memcpy(&f, p, sizeof f);
      out[a] = f;
    } else {
      std::memcpy(&out[a], p, sizeof(double));
    }
  }
}

void Rows3::rows(std::size_t begin, std::size_t end, double* out, std::size_t stride, std::size_t column) const {
  for (std::size_t i = begin; i < end; ++i) row(i, out + (i - begin) * stride + column);
}

const double* Rows3::contiguous_float64() const {
  if (float32_ || s1_ != static_cast<py::ssize_t>(sizeof(double)) || s0_ != static_cast<py::ssize_t>(3 * sizeof(double)))
    return nullptr;
  return reinterpret_cast<const double*>(data_);
}

py::array_t<double> new_rows(std::size_t n) {
  return py::array_t<double>({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(3)});
}

py::array_t<double> world_points(const std::vector<Vec3d>& points, const Vec3d& origin) {
  py::array_t<double> out = new_rows(points.size());
  double* d = out.mutable_data();
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int a = 0; a < 3; ++a) d[3 * i + a] = origin[a] + points[i][a];  // as the CLI's origin + p
  return out;
}

py::array_t<double> float_rows(const std::vector<Vec3f>& rows) {
  py::array_t<double> out = new_rows(rows.size());
  double* d = out.mutable_data();
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (int a = 0; a < 3; ++a) d[3 * i + a] = rows[i][a];
  return out;
}

IndexedCloud index_copy(const Cloud& cloud) {
  IndexedCloud out;
  out.cloud = std::make_unique<Cloud>(cloud);
  out.tree = std::make_unique<KdTree>(index_cloud(*out.cloud));
  return out;
}

py::object spline_of(const BSplineCurve& spline, const Vec3d& origin) {
  if (spline.empty()) return py::none();
  PySpline out;
  out.degree = spline.degree;
  out.knots = py::array_t<double>(static_cast<py::ssize_t>(spline.knots.size()));
  std::copy(spline.knots.begin(), spline.knots.end(), out.knots.mutable_data());
  out.control_points = world_points(spline.control, origin);
  return py::cast(std::move(out));
}

ProgressFn Released::progress() {
  return [this](std::string_view stage, double fraction) { report(stage, fraction); };
}

void Released::report(std::string_view stage, double fraction) {
#ifdef _OPENMP
  const bool may_throw = omp_get_level() == 0;  // never out of an OpenMP region
#else
  const bool may_throw = true;
#endif
  if (!pending_) {
    py::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!progress_.is_none()) progress_(py::str(stage.data(), stage.size()), fraction);
    } catch (...) {
      pending_ = std::current_exception();
    }
  }
  if (pending_ && may_throw) throw Interrupted{};
}

Options::Options(const py::kwargs& kwargs, std::string function) : dict_(py::dict(kwargs)), function_(std::move(function)) {}

void Options::finish() const {
  if (py::len(dict_) == 0) return;
  const std::string name = py::str(dict_.begin()->first);
  throw Error(function_ + ": unknown option '" + name + "'");
}

}  // namespace cloudcurves::python

namespace py = pybind11;
using namespace cloudcurves::python;

PYBIND11_MODULE(_core, m) {
  m.doc() = "cloudcurves: curves drawn onto point clouds and feature lines (the C++ library's bindings)";
  m.attr("__version__") = cloudcurves::kVersion;
  // cloudcurves::Error is a caller or input mistake: ValueError. Anything else the library throws
  // is internal: pybind11 turns std::bad_alloc into MemoryError, other std::exception into
  // RuntimeError.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const cloudcurves::Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  m.def("set_thread_count", &cloudcurves::set_thread_count, py::arg("threads"),
        "Threads of the parallel stages (0: one per core), as the CLI's --threads. Results do not depend on it.");
  m.def("thread_count", &cloudcurves::thread_count, "The thread count set by set_thread_count (0: one per core).");
  py::class_<PySpline>(m, "Spline", "A B-spline curve in world coordinates: degree, knots (K,), control_points (C, 3).")
      .def_readonly("degree", &PySpline::degree)
      .def_readonly("knots", &PySpline::knots)
      .def_readonly("control_points", &PySpline::control_points)
      .def("__repr__", [](const PySpline& s) {
        return "<cloudcurves.Spline degree " + std::to_string(s.degree) + ", " + std::to_string(s.control_points.shape(0)) +
               " control points>";
      });
  bind_cloud(m);
  bind_projection(m);
  bind_curvature(m);
  bind_features(m);
}
