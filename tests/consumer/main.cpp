// Reads a cloud and projects one ray onto it, through the installed headers only:
// `consumer CLOUD X Y Z NX NY NZ` prints the projected point (world coordinates) and its status.
#include <cloudcurves/core/error.h>
#include <cloudcurves/io/cloud_io.h>
#include <cloudcurves/project/projection.h>

#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  if (argc != 8) {
    std::fprintf(stderr, "usage: consumer CLOUD X Y Z NX NY NZ\n");
    return 2;
  }
  try {
    const cloudcurves::Cloud cloud = cloudcurves::read_cloud(argv[1]).cloud;
    const cloudcurves::ProjectionContext context(cloud);
    const cloudcurves::Vec3d p(std::atof(argv[2]), std::atof(argv[3]), std::atof(argv[4]));
    const cloudcurves::Vec3d n(std::atof(argv[5]), std::atof(argv[6]), std::atof(argv[7]));
    const cloudcurves::ProjectionResult r = cloudcurves::project_point(context, {p - cloud.origin, n});
    const cloudcurves::Vec3d q = r.point + cloud.origin;
    std::printf("%.6f %.6f %.6f %s\n", q.x(), q.y(), q.z(), cloudcurves::to_string(r.status));
    return r.status == cloudcurves::ProjectionStatus::miss ? 1 : 0;
  } catch (const cloudcurves::Error& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 2;
  }
}
