#include <cloudcurves/sample/shoe_last.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/sample/surface_sampler.h>

#include <algorithm>
#include <cmath>

namespace cloudcurves::sample {
namespace {

// Forward-mode value and gradient with respect to the three direction components.
struct Jet {
  double v;
  Vec3d g;
};
Jet operator+(const Jet& a, const Jet& b) { return {a.v + b.v, a.g + b.g}; }
Jet operator-(const Jet& a, const Jet& b) { return {a.v - b.v, a.g - b.g}; }
Jet operator*(const Jet& a, const Jet& b) { return {a.v * b.v, a.v * b.g + b.v * a.g}; }
Jet operator/(const Jet& a, const Jet& b) { return {a.v / b.v, (a.g * b.v - a.v * b.g) / (b.v * b.v)}; }
Jet operator+(const Jet& a, double b) { return {a.v + b, a.g}; }
Jet operator*(double a, const Jet& b) { return {a * b.v, a * b.g}; }
Jet operator/(double a, const Jet& b) { return {a / b.v, (-a / (b.v * b.v)) * b.g}; }
Jet sqrt(const Jet& a) {
  const double s = std::sqrt(a.v);
  return {s, a.g / (2 * s)};
}
Jet tanh(const Jet& a) {
  const double t = std::tanh(a.v);
  return {t, (1 - t * t) * a.g};
}
double sqrt(double a) { return std::sqrt(a); }
double tanh(double a) { return std::tanh(a); }

template <class T>
T last_radius(const ShoeLast& s, const T& x, const T& y, const T& z) {
  const T A = 0.5 * (s.toe - s.heel) * x + 0.5 * (s.toe + s.heel);
  const T B = s.ball * x - s.narrow * (x * x) + s.width;
  const T h = 0.5 * tanh((1.0 / s.blend) * z) + 0.5;
  const T C = (s.top - s.bottom) * h - s.instep * (x * h) + s.bottom;
  const T a = (x * x) / (A * A) + (y * y) / (B * B) + (z * z) / (C * C);
  const T z2 = z * z;
  const T b = (1.0 / (s.flat * s.flat * s.flat * s.flat)) * ((z2 * z2) - (z2 * z2) * h);
  const T q = a + sqrt(a * a + 4.0 * b);  // r^2 = 2 / q: the stable form of the quadratic's root
  return sqrt(2.0 / q);
}

}  // namespace

double ShoeLast::radius(const Vec3d& d) const { return last_radius(*this, d.x(), d.y(), d.z()); }

Vec3d ShoeLast::radius_gradient(const Vec3d& d) const {
  const Jet x{d.x(), Vec3d::UnitX()}, y{d.y(), Vec3d::UnitY()}, z{d.z(), Vec3d::UnitZ()};
  return last_radius(*this, x, y, z).g;
}

Vec3d ShoeLast::direction(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

Vec3d ShoeLast::normal(const Vec3d& d) const {
  // grad f = d - (I - d d^T) grad r / |p - c|, with |p - c| = r on the surface.
  const double r = radius(d);
  const Vec3d g = radius_gradient(d);
  return (d - (g - d.dot(g) * d) / r).normalized();
}

Vec3d ShoeLast::normal_at(const Vec3d& p) const {
  const Vec3d w = p - centre;
  const double len = w.norm();
  const Vec3d d = w / len;
  const Vec3d g = radius_gradient(d);
  return (d - (g - d.dot(g) * d) / len).normalized();
}

double ShoeLast::implicit(const Vec3d& p) const {
  const Vec3d w = p - centre;
  const double len = w.norm();
  if (len == 0) return -radius(Vec3d::UnitZ());
  return len - radius(w / len);
}

double ShoeLast::area_element(const Vec3d& d) const {
  const double r = radius(d);
  const Vec3d g = radius_gradient(d);
  const Vec3d grad = d - (g - d.dot(g) * d) / r;  // d . grad = 1, so d . n = 1 / |grad|
  return r * r * grad.norm();
}

Box3d ShoeLast::bounding_box() const {
  Box3d box;
  const int nt = 180, np = 360;
  for (int axis = 0; axis < 3; ++axis)
    for (int sense = -1; sense <= 1; sense += 2) {
      double bt = 0, bp = 0, best = -1e300;
      for (int i = 0; i <= nt; ++i)
        for (int j = 0; j < np; ++j) {
          const double t = M_PI * i / nt, ph = 2 * M_PI * j / np;
          const double val = sense * point(t, ph)[axis];
          if (val > best) best = val, bt = t, bp = ph;
        }
      double h = M_PI / nt;
      for (int iter = 0; iter < 2000 && h > 1e-13; ++iter) {
        double nt2 = bt, np2 = bp, nb = best;
        for (int b = -2; b <= 2; ++b)
          for (int a = -2; a <= 2; ++a) {
            const double t = std::clamp(bt + 0.5 * h * a, 0.0, M_PI), ph = bp + 0.5 * h * b;
            const double val = sense * point(t, ph)[axis];
            if (val > nb) nb = val, nt2 = t, np2 = ph;
          }
        if (nt2 == bt && np2 == bp) h *= 0.5;
        bt = nt2, bp = np2, best = nb;
      }
      if (sense < 0) box.min[axis] = -best;
      else box.max[axis] = best;
    }
  return box;
}

double ShoeLast::area() const {
  // Midpoint rule in (theta, phi): the integrand r^2 |grad| sin(theta) is smooth and periodic.
  const int nt = 400, np = 800;
  double total = 0;
  for (int i = 0; i < nt; ++i) {
    const double t = M_PI * (i + 0.5) / nt;
    for (int j = 0; j < np; ++j) total += area_element(direction(t, 2 * M_PI * (j + 0.5) / np)) * std::sin(t);
  }
  return total * (M_PI / nt) * (2 * M_PI / np);
}

const ShoeLast& shoe_last() {
  static const ShoeLast last;
  return last;
}

Cloud sample_shoe_last(const ShoeLast& last, const SampleOptions& options) {
  const char* fn = "sample_shoe_last";
  validate(options, fn);
  const DirectionProposal proposal([&last](const Vec3d& d) { return last.area_element(d); });
  return sample_surface(options, fn, [&last, &proposal](Rng& rng) {
    for (;;) {
      double bound = 0;
      const Vec3d d = proposal.propose(rng, bound);
      const double r = last.radius(d);
      const Vec3d g = last.radius_gradient(d);
      const Vec3d grad = d - (g - d.dot(g) * d) / r;
      const double gn = grad.norm();
      if (rng.uniform() * bound >= r * r * gn) continue;
      SurfaceSample s;
      s.point = last.centre + r * d;
      s.normal = grad / gn;
      return s;
    }
  });
}

Cloud sample_shoe_last(const SampleOptions& options) { return sample_shoe_last(shoe_last(), options); }

}  // namespace cloudcurves::sample
