#pragma once
// The orthonormal frame (u, v, w) around a unit vector w, right-handed, continuous except at
// w.z = -0 (Duff et al. 2017, "Building an orthonormal basis, revisited": branchless). The normal
// fits (estimate/normals.cpp), the cubic fit (estimate/cubic_fit.cpp) and the angle criterion
// (estimate/kernels.cpp) all write their neighbours in this frame; one definition keeps their
// tangent coordinates the same to the bit.
#include <Eigen/Core>

#include <cmath>

namespace cloudcurves::core_detail {

template <typename Scalar>
struct TangentFrame {
  Eigen::Matrix<Scalar, 3, 1> u, v;  // unit, orthogonal to each other and to w; u x v = w
};

template <typename Scalar>
TangentFrame<Scalar> tangent_frame(const Eigen::Matrix<Scalar, 3, 1>& w) {
  const Scalar sign = std::copysign(Scalar(1), w.z());
  const Scalar a = Scalar(-1) / (sign + w.z());
  const Scalar b = w.x() * w.y() * a;
  return {{Scalar(1) + sign * w.x() * w.x() * a, sign * b, -sign * w.x()},
          {b, sign + w.y() * w.y() * a, -w.y()}};
}

}  // namespace cloudcurves::core_detail
