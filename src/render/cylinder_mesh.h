// The unit tapered-cylinder mesh the renderer instances (internal).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace llctrack::internal {

// Vertex (cos a, sin a, s, radial): the point at angle a around the axis and
// fraction s in [0, 1] along it, at radial * radius(s) from the axis (radial
// is 0 for the two cap centres, 1 on the rims). Triangles cover the side and
// both caps, closed, with no shared-edge gaps.
struct CylinderMesh {
  std::vector<std::array<float, 4>> vertices;
  std::vector<std::uint16_t> indices;  // triangles
  // Circumradius / true radius: the polygon's perimeter equals the circle's,
  // so the mean projected width over orientations is the true one.
  double radius_scale = 1.0;
};

// slices >= 3 facets around the axis; slices <= 16383 (16-bit indices).
CylinderMesh MakeCylinderMesh(int slices);

}  // namespace llctrack::internal
