#include "render/cylinder_mesh.h"

#include <cmath>

#include "llctrack/util/error.h"

namespace llctrack::internal {

CylinderMesh MakeCylinderMesh(int slices) {
  LLCTRACK_CHECK(slices >= 3 && slices <= 16383) << "slices = " << slices;
  constexpr double kPi = 3.14159265358979323846;
  CylinderMesh mesh;
  const auto n = static_cast<std::uint16_t>(slices);
  // Rims: vertex i at s = 0, vertex n + i at s = 1; then the two cap centres.
  for (int end = 0; end < 2; ++end) {
    for (int i = 0; i < slices; ++i) {
      const double angle = 2.0 * kPi * i / slices;
      mesh.vertices.push_back({static_cast<float>(std::cos(angle)),
                               static_cast<float>(std::sin(angle)), static_cast<float>(end), 1.0f});
    }
  }
  const std::uint16_t start_centre = 2 * n;
  const std::uint16_t end_centre = 2 * n + 1;
  mesh.vertices.push_back({0.0f, 0.0f, 0.0f, 0.0f});
  mesh.vertices.push_back({0.0f, 0.0f, 1.0f, 0.0f});
  for (std::uint16_t i = 0; i < n; ++i) {
    const std::uint16_t next = (i + 1) % n;
    const std::uint16_t a0 = i, a1 = next, b0 = n + i, b1 = n + next;
    mesh.indices.insert(mesh.indices.end(), {a0, a1, b1, a0, b1, b0});  // side quad
    mesh.indices.insert(mesh.indices.end(), {start_centre, a1, a0});    // start cap
    mesh.indices.insert(mesh.indices.end(), {end_centre, b0, b1});      // end cap
  }
  mesh.radius_scale = kPi / (slices * std::sin(kPi / slices));
  return mesh;
}

}  // namespace llctrack::internal
