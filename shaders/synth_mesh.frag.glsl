#version 330 core
// Synthetic person mesh (src/synth/mesh_renderer.cc), fragment stage.
// Reads:  the interpolated world normal and colour; uniforms light_direction
//         (unit world vector towards a directional light) and ambient (in [0, 1]).
// Writes: fragment = (B, G, R, 1): Lambert + ambient shading,
//         colour * (ambient + (1 - ambient) * max(0, n . l)), in OpenCV's
//         channel order so the read-back image needs no swizzle; alpha 1 marks
//         covered pixels (the framebuffer is cleared to 0).
in vec3 world_normal;
in vec3 vertex_color;

uniform vec3 light_direction;
uniform float ambient;

out vec4 fragment;

void main() {
  float lambert = max(dot(normalize(world_normal), light_direction), 0.0);
  vec3 shaded = vertex_color * (ambient + (1.0 - ambient) * lambert);
  fragment = vec4(shaded.b, shaded.g, shaded.r, 1.0);
}
