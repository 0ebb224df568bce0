#include <cloudcurves/core/cloud.h>

#include <cloudcurves/core/error.h>

#include <algorithm>
#include <cmath>

namespace cloudcurves {

const ScalarField* Cloud::field(std::string_view name) const {
  for (const auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

ScalarField* Cloud::field(std::string_view name) {
  for (auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

ScalarField& Cloud::set_field(std::string name, std::vector<float> values) {
  if (values.size() != size())
    throw Error("Cloud::set_field: field '" + name + "' has " + std::to_string(values.size()) +
                " values for " + std::to_string(size()) + " points");
  if (ScalarField* existing = field(name)) {
    existing->values = std::move(values);
    return *existing;
  }
  fields.push_back({std::move(name), std::move(values)});
  return fields.back();
}

const ExactPoint* Cloud::exact_point(std::size_t i) const {
  if (exact.empty()) return nullptr;
  const std::uint32_t source = input_order.empty() ? static_cast<std::uint32_t>(i) : input_order[i];
  const auto it = std::lower_bound(exact.begin(), exact.end(), source,
                                   [](const ExactPoint& e, std::uint32_t s) { return e.source < s; });
  return it != exact.end() && it->source == source ? &*it : nullptr;
}

Vec3d Cloud::exact_world(std::size_t i) const {
  const ExactPoint* e = exact_point(i);
  return e ? e->world : Vec3d(origin + points[i].cast<double>());
}

void Cloud::validate() const {
  const std::size_t n = size();
  auto check = [&](std::size_t got, const std::string& what) {
    if (got != 0 && got != n)
      throw Error("Cloud: " + what + " has " + std::to_string(got) + " entries for " + std::to_string(n) + " points");
  };
  check(normals.size(), "normals");
  check(colours.size(), "colours");
  check(input_order.size(), "input_order");
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (fields[i].name.empty()) throw Error("Cloud: field " + std::to_string(i) + " has no name");
    if (fields[i].values.size() != n)
      throw Error("Cloud: field '" + fields[i].name + "' has " + std::to_string(fields[i].values.size()) +
                  " values for " + std::to_string(n) + " points");
    for (std::size_t j = 0; j < i; ++j)
      if (fields[j].name == fields[i].name) throw Error("Cloud: field name '" + fields[i].name + "' is used twice");
  }
  if (!input_order.empty()) {
    std::vector<bool> seen(n, false);
    for (std::uint32_t k : input_order) {
      if (k >= n || seen[k]) throw Error("Cloud: input_order is not a permutation of 0.." + std::to_string(n - 1));
      seen[k] = true;
    }
  }
  if (!origin.allFinite()) throw Error("Cloud: origin is not finite");
  for (std::size_t k = 0; k < exact.size(); ++k) {
    if (exact[k].source >= n || (k > 0 && exact[k].source <= exact[k - 1].source))
      throw Error("Cloud: exact is not sorted by source, or names a point beyond " + std::to_string(n));
    if (!exact[k].world.allFinite()) throw Error("Cloud: exact point " + std::to_string(exact[k].source) + " is not finite");
  }
}

Box3d bounding_box(const Cloud& cloud) {
  Box3d box;
  if (cloud.empty()) return box;
  Eigen::Vector3f lo = cloud.points[0], hi = cloud.points[0];
  for (const auto& p : cloud.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  box.min = cloud.origin + lo.cast<double>();
  box.max = cloud.origin + hi.cast<double>();
  if (cloud.exact.empty()) return box;
  // Exact points replace their float positions, which may lie well off them.
  Box3d exact_box;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Vec3d w = cloud.world(i);
    exact_box.min = exact_box.min.cwiseMin(w);
    exact_box.max = exact_box.max.cwiseMax(w);
  }
  return exact_box;
}

std::size_t memory_bytes(const Cloud& cloud) {
  std::size_t bytes = cloud.points.capacity() * sizeof(Vec3f) + cloud.normals.capacity() * sizeof(Vec3f) +
                      cloud.colours.capacity() * sizeof(Rgb8) + cloud.input_order.capacity() * sizeof(std::uint32_t) +
                      cloud.exact.capacity() * sizeof(ExactPoint);
  for (const auto& f : cloud.fields) bytes += f.values.capacity() * sizeof(float) + f.name.capacity();
  return bytes;
}

}  // namespace cloudcurves
