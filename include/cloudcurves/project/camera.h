#pragma once
// Projection directions from the screen (method.md A.4, the paper's eq. 10): a clicked pixel is
// unprojected through the inverse of (projection x view) onto the near and far clipping planes.
//
// Conventions:
// - Matrices are OpenGL / three.js style: 4x4, column-major arrays of 16 (element (row, col) at
//   [col * 4 + row]), as camera.matrixWorldInverse.elements and camera.projectionMatrix.elements
//   give them; clip space has the near plane at NDC z = -1 and the far plane at z = +1; works for
//   perspective and orthographic projections.
// - Pixels have their origin at the top-left corner with y growing downwards, as browsers give
//   mouse positions (offsetX / offsetY on the canvas). Coordinates are continuous: the centre of
//   pixel column i is x = i + 0.5. The viewport is given in the same top-left convention: its
//   top-left corner (x, y) and its size; a full canvas is {0, 0, canvas width, canvas height}.
//   (OpenGL's glViewport counts y from the bottom: there pass y = canvas height - gl_y - height.)
// - The ray is in the frame the view matrix maps from (world coordinates); convert it to a cloud's
//   local frame with world_to_local(ray, cloud.origin).
#include <cloudcurves/project/ray.h>

#include <array>

namespace cloudcurves {

struct Viewport {
  double x = 0, y = 0;           // top-left corner, pixels (y down)
  double width = 0, height = 0;  // pixels, > 0
};

struct CameraRay {
  Ray ray;              // origin p_n on the near plane, unit direction (p_f - p_n) / |p_f - p_n|
  Vec3d near_point = Vec3d::Zero();  // p_n
  Vec3d far_point = Vec3d::Zero();   // p_f
};

// Unprojects pixel (pixel_x, pixel_y) (top-left origin, y down; may lie outside the viewport).
// Throws Error for a non-finite matrix entry or pixel, a viewport without positive finite size, a
// singular projection x view, or a pixel that unprojects to infinity (w = 0, e.g. an infinite far
// plane).
CameraRay camera_ray(const std::array<double, 16>& view, const std::array<double, 16>& projection,
                     const Viewport& viewport, double pixel_x, double pixel_y);

// Where the world point x appears: pixel coordinates (top-left origin) and NDC depth in [-1, 1]
// between the planes; the inverse of camera_ray, for tests and for drawing projected curves.
// Throws Error as camera_ray, and for a point with clip w <= 0 (behind a perspective camera).
Vec3d world_to_pixel(const std::array<double, 16>& view, const std::array<double, 16>& projection,
                     const Viewport& viewport, const Vec3d& x);

}  // namespace cloudcurves
