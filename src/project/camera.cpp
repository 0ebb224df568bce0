#include <cloudcurves/project/camera.h>

#include <cloudcurves/core/error.h>

#include <Eigen/Dense>
#include <cmath>
#include <sstream>
#include <string>

namespace cloudcurves {

namespace {

using Mat4 = Eigen::Matrix4d;

Mat4 load(const std::array<double, 16>& m, const char* function, const char* name) {
  for (std::size_t i = 0; i < 16; ++i)
    if (!std::isfinite(m[i])) {
      std::ostringstream msg;
      msg << function << ": " << name << "[" << i << "]=" << m[i] << " is not finite";
      throw Error(msg.str());
    }
  return Eigen::Map<const Mat4>(m.data());  // Eigen's default storage is column-major, as OpenGL's
}

void check_viewport(const Viewport& vp, const char* function) {
  if (!(vp.width > 0) || !(vp.height > 0) || !std::isfinite(vp.width) || !std::isfinite(vp.height) ||
      !std::isfinite(vp.x) || !std::isfinite(vp.y)) {
    std::ostringstream msg;
    msg << function << ": viewport=[" << vp.x << ", " << vp.y << ", " << vp.width << ", " << vp.height
        << "] needs a finite corner and a positive finite size";
    throw Error(msg.str());
  }
}

Vec3d dehomogenise(const Eigen::Vector4d& h, const char* function, const char* which) {
  // Relative test: w is tiny against the coordinates only for a point at (or near) infinity.
  if (!(std::abs(h.w()) > 1e-12 * h.head<3>().cwiseAbs().maxCoeff())) {
    std::ostringstream msg;
    msg << function << ": the " << which << " plane point unprojects to infinity (w=" << h.w() << ")";
    throw Error(msg.str());
  }
  return h.head<3>() / h.w();
}

}  // namespace

CameraRay camera_ray(const std::array<double, 16>& view, const std::array<double, 16>& projection,
                     const Viewport& viewport, double pixel_x, double pixel_y) {
  const char* fn = "camera_ray";
  const Mat4 pv = load(projection, fn, "projection") * load(view, fn, "view");
  check_viewport(viewport, fn);
  if (!std::isfinite(pixel_x) || !std::isfinite(pixel_y)) {
    std::ostringstream msg;
    msg << fn << ": pixel=(" << pixel_x << ", " << pixel_y << ") is not finite";
    throw Error(msg.str());
  }
  Eigen::FullPivLU<Mat4> lu(pv);
  // Relative threshold: entries of real matrices span many magnitudes (near = 0.1, far = 1e4).
  lu.setThreshold(1e-12);
  if (!lu.isInvertible()) throw Error(std::string(fn) + ": projection x view is singular");
  const Mat4 inv = lu.inverse();
  // Browser pixels: y down from the top-left; NDC: y up.
  const double ndc_x = 2.0 * (pixel_x - viewport.x) / viewport.width - 1.0;
  const double ndc_y = 1.0 - 2.0 * (pixel_y - viewport.y) / viewport.height;
  CameraRay out;
  out.near_point = dehomogenise(inv * Eigen::Vector4d(ndc_x, ndc_y, -1.0, 1.0), fn, "near");
  out.far_point = dehomogenise(inv * Eigen::Vector4d(ndc_x, ndc_y, 1.0, 1.0), fn, "far");
  const Vec3d d = out.far_point - out.near_point;
  const double len = d.norm();
  if (!(len > 0) || !std::isfinite(len)) throw Error(std::string(fn) + ": the near and far planes coincide");
  out.ray = {out.near_point, d / len};
  return out;
}

Vec3d world_to_pixel(const std::array<double, 16>& view, const std::array<double, 16>& projection,
                     const Viewport& viewport, const Vec3d& x) {
  const char* fn = "world_to_pixel";
  const Mat4 pv = load(projection, fn, "projection") * load(view, fn, "view");
  check_viewport(viewport, fn);
  if (!x.allFinite()) throw Error(std::string(fn) + ": the point is not finite");
  const Eigen::Vector4d clip = pv * Eigen::Vector4d(x.x(), x.y(), x.z(), 1.0);
  if (!(clip.w() > 0)) {
    std::ostringstream msg;
    msg << fn << ": the point has clip w=" << clip.w() << " (behind the camera)";
    throw Error(msg.str());
  }
  const Vec3d ndc = clip.head<3>() / clip.w();
  return {viewport.x + (ndc.x() + 1.0) * 0.5 * viewport.width, viewport.y + (1.0 - ndc.y()) * 0.5 * viewport.height,
          ndc.z()};
}

}  // namespace cloudcurves
