#pragma once
// Shared pieces of the Python module (_core): numpy conversions, the GIL release with progress and
// Ctrl+C, and keyword options. The module only converts and calls the library, as the CLI does.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/error.h>
#include <cloudcurves/core/progress.h>
#include <cloudcurves/estimate/curvature.h>
#include <cloudcurves/index/kdtree.h>
#include <cloudcurves/names.h>
#include <cloudcurves/spline/bspline.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <exception>
#include <memory>
#include <optional>
#include <string_view>
#include <type_traits>
#include <string>
#include <vector>

namespace cloudcurves::python {

namespace py = pybind11;

// What Python holds as cc.Cloud: the cloud in the order it was read (never reordered: each call
// works on an indexed copy, as the CLI indexes the cloud it loaded), and the name it came from.
struct PyCloud {
  Cloud cloud;
  std::string source = "Cloud";  // the path given to read_cloud, else "Cloud"
};
using CloudHandle = std::shared_ptr<PyCloud>;

// A numpy array of shape (n, 3) of real numbers read as rows of doubles: float32 and float64 in
// place (any strides), integers converted. Throws Error naming `what` for another shape or dtype,
// and for a non-finite value when `finite` is set.
class Rows3 {
 public:
  Rows3(const py::handle& object, const std::string& what, bool finite);
  std::size_t size() const { return n_; }
  bool float32() const { return float32_; }
  // Row i into out[0..3).
  void row(std::size_t i, double* out) const;
  // The rows [begin, end) into `out`, `stride` doubles apart, starting at column `column`.
  void rows(std::size_t begin, std::size_t end, double* out, std::size_t stride, std::size_t column) const;
  // The rows as one C-contiguous float64 block, or nullptr when the array is not one.
  const double* contiguous_float64() const;

 private:
  py::array array_;
  std::size_t n_ = 0;
  const char* data_ = nullptr;
  py::ssize_t s0_ = 0, s1_ = 0;
  bool float32_ = false;
};

// New (n, 3) float64 arrays owning their data.
py::array_t<double> new_rows(std::size_t n);
py::array_t<double> world_points(const std::vector<Vec3d>& points, const Vec3d& origin);
py::array_t<double> float_rows(const std::vector<Vec3f>& rows);

// Runs library work with the GIL released. progress() is the library's ProgressFn: each call
// takes the GIL briefly, checks for Ctrl+C (PyErr_CheckSignals) and calls the user's
// progress(stage, fraction). A KeyboardInterrupt or an exception from the callback stops the work
// at the next report made outside a parallel loop (a report inside one only records it, since an
// exception may not leave an OpenMP region), then comes out of run() as the Python exception.
class Released {
 public:
  explicit Released(py::object progress) : progress_(std::move(progress)) {}
  ProgressFn progress();
  template <class F>
  auto run(F&& work) -> decltype(work()) {
    if constexpr (std::is_void_v<decltype(work())>) {
      run([&] {
        work();
        return 0;
      });
    } else {
      std::optional<decltype(work())> result;
      try {
        py::gil_scoped_release release;
        result.emplace(work());
      } catch (const Interrupted&) {
      }
      // Also an interrupt recorded in the last parallel stage, after which the work finished.
      if (pending_) std::rethrow_exception(pending_);
      return std::move(*result);
    }
  }

 private:
  struct Interrupted {};
  void report(std::string_view stage, double fraction);
  py::object progress_;
  std::exception_ptr pending_;
};

// Keyword options of a call: take() reads and removes one, finish() refuses what is left, naming
// `function` and the option.
class Options {
 public:
  Options(const py::kwargs& kwargs, std::string function);
  template <class T>
  bool take(const char* name, T& out) {
    if (!dict_.contains(name)) return false;
    py::object value = dict_[name];
    PyDict_DelItemString(dict_.ptr(), name);
    if (value.is_none()) return false;
    try {
      out = value.cast<T>();
    } catch (const py::cast_error&) {
      throw Error(function_ + ": " + name + "=" + std::string(py::str(py::repr(value))) + " has the wrong type");
    }
    return true;
  }
  void finish() const;
  const std::string& function() const { return function_; }

 private:
  py::dict dict_;
  std::string function_;
};

// The value of keyword `option` named `value` (names.h, the CLI's names); the Error names the
// function and the option.
template <class E>
E parse_option(const std::string& function, const char* option, const std::string& value) {
  try {
    return parse_name<E>(value);
  } catch (const Error& e) {
    throw Error(function + ": " + option + ": " + e.what());
  }
}

// A copy of `cloud` indexed as the CLI indexes the cloud it loaded (index_cloud: spatial order,
// input_order back to the source), so that results equal the CLI's. Call with the GIL released.
struct IndexedCloud {
  std::unique_ptr<Cloud> cloud;
  std::unique_ptr<KdTree> tree;
};
IndexedCloud index_copy(const Cloud& cloud);

// A B-spline in world coordinates, as lines.json and the curve exports write it.
struct PySpline {
  int degree = 0;
  py::array_t<double> knots, control_points;
};
py::object spline_of(const BSplineCurve& spline, const Vec3d& origin);

// The estimation options of `curvature` and `features` from the CLI's flags as keywords
// (estimate_flags.cpp); `smooth_sigma` names the Gaussian width option as the command does.
CurvatureOptions estimate_options(Options& options, const char* smooth_sigma, const Cloud& cloud);

void bind_cloud(py::module_& m);
void bind_projection(py::module_& m);
void bind_features(py::module_& m);
void bind_curvature(py::module_& m);

}  // namespace cloudcurves::python
