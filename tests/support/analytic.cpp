#include "support/analytic.h"

#include <cloudcurves/core/error.h>
#include <cloudcurves/sample/surface_sampler.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace cloudcurves::sample {
namespace {

void require_positive(const char* function, const char* name, double value) {
  if (!(value > 0) || !std::isfinite(value)) {
    std::ostringstream msg;
    msg << function << ": " << name << "=" << value << " must be positive and finite";
    throw Error(msg.str());
  }
}

}  // namespace

Cloud sample_plane(double size_x, double size_y, const SampleOptions& options) {
  const char* fn = "sample_plane";
  require_positive(fn, "size_x", size_x);
  require_positive(fn, "size_y", size_y);
  return sample_surface(options, fn, [=](Rng& rng) {
    SurfaceSample s;
    s.param = {rng.uniform(), rng.uniform()};
    s.point = {(s.param.x() - 0.5) * size_x, (s.param.y() - 0.5) * size_y, 0.0};
    s.normal = Vec3d::UnitZ();
    return s;
  });
}

Cloud sample_sphere(double radius, const SampleOptions& options) {
  const char* fn = "sample_sphere";
  require_positive(fn, "radius", radius);
  return sample_surface(options, fn, [=](Rng& rng) {
    SurfaceSample s;
    s.normal = uniform_unit_vector(rng);
    s.point = radius * s.normal;
    return s;
  });
}

Cloud sample_cylinder(double radius, double length, const SampleOptions& options) {
  const char* fn = "sample_cylinder";
  require_positive(fn, "radius", radius);
  require_positive(fn, "length", length);
  return sample_surface(options, fn, [=](Rng& rng) {
    SurfaceSample s;
    const double phi = 2 * M_PI * rng.uniform();
    const double z = (rng.uniform() - 0.5) * length;
    s.param = {phi, z};
    s.normal = {std::cos(phi), std::sin(phi), 0.0};
    s.point = {radius * s.normal.x(), radius * s.normal.y(), z};
    return s;
  });
}

Cloud sample_torus(double major_radius, double minor_radius, const SampleOptions& options) {
  const char* fn = "sample_torus";
  require_positive(fn, "major_radius", major_radius);
  require_positive(fn, "minor_radius", minor_radius);
  if (!(minor_radius < major_radius)) {
    std::ostringstream msg;
    msg << fn << ": minor_radius=" << minor_radius << " must be below major_radius=" << major_radius
        << " (ring torus)";
    throw Error(msg.str());
  }
  const double bound = major_radius + minor_radius;
  return sample_surface(options, fn, [=](Rng& rng) {
    for (;;) {
      const double u = 2 * M_PI * rng.uniform();  // around the axis
      const double v = 2 * M_PI * rng.uniform();  // around the tube
      const double ring = major_radius + minor_radius * std::cos(v);
      if (rng.uniform() * bound >= ring) continue;  // area element ring * minor du dv
      SurfaceSample s;
      s.param = {u, v};
      s.normal = {std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v)};
      s.point = {ring * std::cos(u), ring * std::sin(u), minor_radius * std::sin(v)};
      return s;
    }
  });
}

Cloud sample_saddle(double half_size, const SampleOptions& options) {
  const char* fn = "sample_saddle";
  require_positive(fn, "half_size", half_size);
  const double bound = std::sqrt(1 + 2 * half_size * half_size);
  return sample_surface(options, fn, [=](Rng& rng) {
    for (;;) {
      const double x = rng.symmetric() * half_size, y = rng.symmetric() * half_size;
      const double element = std::sqrt(1 + x * x + y * y);  // |(1,0,x) x (0,1,-y)|
      if (rng.uniform() * bound >= element) continue;
      SurfaceSample s;
      s.param = {x, y};
      s.point = {x, y, 0.5 * (x * x - y * y)};
      s.normal = Vec3d(-x, y, 1) / element;
      return s;
    }
  });
}

Cloud sample_box(const Vec3d& size, const SampleOptions& options) {
  const char* fn = "sample_box";
  require_positive(fn, "size.x", size.x());
  require_positive(fn, "size.y", size.y());
  require_positive(fn, "size.z", size.z());
  const double face_area[3] = {size.y() * size.z(), size.x() * size.z(), size.x() * size.y()};
  const double total = 2 * (face_area[0] + face_area[1] + face_area[2]);
  return sample_surface(
      options, fn,
      [=](Rng& rng) {
        double pick = rng.uniform() * total;
        int face = 0;
        while (face < 5 && pick >= face_area[face / 2]) pick -= face_area[face / 2], ++face;
        const int axis = face / 2;
        const double side = (face % 2) ? 1.0 : -1.0;
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        SurfaceSample s;
        s.param = {rng.uniform(), rng.uniform()};
        s.point[axis] = side * 0.5 * size[axis];
        s.point[a1] = (s.param.x() - 0.5) * size[a1];
        s.point[a2] = (s.param.y() - 0.5) * size[a2];
        s.normal = Vec3d::Zero();
        s.normal[axis] = side;
        s.primitive = face;
        return s;
      },
      "face");
}

double box_edge_distance(const Vec3d& p, const Vec3d& half) {
  const Vec3d q = p.cwiseAbs() - half;
  double best = INFINITY;
  for (int axis = 0; axis < 3; ++axis) {  // the four edges along `axis`: the nearest is on p's side
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    best = std::min(best, Vec3d(q[a], q[b], std::max(0.0, q[axis])).norm());
  }
  return best;
}

}  // namespace cloudcurves::sample
