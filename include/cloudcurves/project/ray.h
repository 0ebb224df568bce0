#pragma once
// A ray: the vertex <p, n> of method.md A.1 (a point and a projection direction), also what a camera
// click unprojects to (method.md A.4).
#include <cloudcurves/core/cloud.h>

namespace cloudcurves {

struct Ray {
  Vec3d origin = Vec3d::Zero();       // p
  Vec3d direction = Vec3d::UnitZ();   // n; need not be unit where a function says so
};

// The same ray in a cloud's local frame (world = origin + local): subtracts `frame_origin` from
// the ray's origin, keeps the direction.
inline Ray world_to_local(const Ray& ray, const Vec3d& frame_origin) {
  return {ray.origin - frame_origin, ray.direction};
}

// The same ray in world coordinates: adds `frame_origin` to the ray's origin.
inline Ray local_to_world(const Ray& ray, const Vec3d& frame_origin) {
  return {ray.origin + frame_origin, ray.direction};
}

}  // namespace cloudcurves
