#include <cloudcurves/estimate/selection.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/core/format.h>

#include <cmath>
#include <string>

#include "kernels.h"
#include "parallel_chunks.h"

namespace cloudcurves {

KeptNeighbours select_neighbours(const std::vector<Vec3f>& points, const std::vector<Vec3f>& normals,
                                 const NeighbourIndices& neighbours, double angle_deg, const ProgressFn& progress) {
  const std::size_t n = points.size();
  if (!(angle_deg >= 0 && angle_deg < 180))
    throw Error("select_neighbours: angle_deg=" + format_number(angle_deg) + " is outside [0, 180)");
  if (normals.size() != n || neighbours.size() != n)
    throw Error("select_neighbours: " + std::to_string(n) + " points, " + std::to_string(normals.size()) +
                " normals and " + std::to_string(neighbours.size()) + " neighbour rows");
  const std::size_t cap = estimate_detail::AngleSelector(neighbours.k, angle_deg).cap();
  estimate_detail::KeptBuilder builder(n, cap);
  estimate_detail::for_chunks(n, progress, "selection", [&](std::size_t, std::size_t begin, std::size_t end) {
    estimate_detail::AngleSelector selector(neighbours.k, angle_deg);
    for (std::size_t i = begin; i < end; ++i) {
      float far2 = 0;
      const std::size_t count =
          selector.select(points.data(), i, normals[i], neighbours.row(i), neighbours.count(i), far2);
      builder.add(i, selector.kept(), count, std::sqrt(far2));
    }
  });
  return builder.finish();
}

}  // namespace cloudcurves
