#pragma once
// Analytic surfaces with exact answers (normals, curvatures, distances), sampled uniformly by area.
// All are centred at the origin in the given frame; transform the cloud for other placements.
// Every generator throws cloudcurves::Error for a non-positive or non-finite size and for bad
// SampleOptions (see options.h). Exact normals point out of the solid (plane, saddle: +z side).
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/sample/options.h>

namespace cloudcurves::sample {

// Plane patch z = 0, x in [-size_x/2, size_x/2], y in [-size_y/2, size_y/2]; normal +z;
// curvatures (0, 0).
Cloud sample_plane(double size_x, double size_y, const SampleOptions& options = {});

// Sphere |p| = radius; normal p / radius; curvatures (1/radius, 1/radius).
Cloud sample_sphere(double radius, const SampleOptions& options = {});

// Open cylinder x^2 + y^2 = radius^2, z in [-length/2, length/2] (side only, no caps);
// normal (x, y, 0) / radius; curvatures (1/radius, 0), k1 direction around the axis.
Cloud sample_cylinder(double radius, double length, const SampleOptions& options = {});

// Ring torus about the z axis: (sqrt(x^2 + y^2) - major)^2 + z^2 = minor^2, minor < major.
// With v the angle around the tube (v = 0 outermost), curvatures 1/minor (around the tube) and
// cos v / (major + minor cos v) (around the axis); the inner half is hyperbolic.
Cloud sample_torus(double major_radius, double minor_radius, const SampleOptions& options = {});

// Saddle z = (x^2 - y^2) / 2 over the square |x|, |y| <= half_size; normal (-x, y, 1)/|.|
// (upward). Principal curvatures at the origin are +1 and -1.
Cloud sample_saddle(double half_size, const SampleOptions& options = {});

// Surface of the axis-aligned box |x| <= size.x/2, |y| <= size.y/2, |z| <= size.z/2: six flat
// faces meeting at 12 sharp edges (dihedral 90 degrees). Field "face" holds 0..5 for the faces
// -x, +x, -y, +y, -z, +z; normals are the face normals.
Cloud sample_box(const Vec3d& size, const SampleOptions& options = {});
// Exact distance from p to the nearest of the 12 edges of the box |x| <= half.x, |y| <= half.y,
// |z| <= half.z (its creases), inside or outside it.
double box_edge_distance(const Vec3d& p, const Vec3d& half);

}  // namespace cloudcurves::sample
