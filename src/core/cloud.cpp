#include <cloudcurves/core/cloud.h>

#include <cloudcurves/core/error.h>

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
  return box;
}

std::size_t memory_bytes(const Cloud& cloud) {
  std::size_t bytes = cloud.points.capacity() * sizeof(Vec3f) + cloud.normals.capacity() * sizeof(Vec3f) +
                      cloud.colours.capacity() * sizeof(Rgb8) + cloud.input_order.capacity() * sizeof(std::uint32_t);
  for (const auto& f : cloud.fields) bytes += f.values.capacity() * sizeof(float) + f.name.capacity();
  return bytes;
}

}  // namespace cloudcurves
