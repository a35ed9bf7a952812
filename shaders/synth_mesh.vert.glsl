#version 330 core
// Synthetic person mesh (src/synth/mesh_renderer.cc), vertex stage.
// Reads:  per vertex  position (world mm), normal (world, unit), color (RGB in [0, 1]);
//         uniform clip_from_world (OpenCV pinhole camera as an OpenGL matrix,
//         image row 0 at the bottom of NDC, see GlClipFromWorld).
// Writes: gl_Position, the world normal and the colour for the fragment stage.
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 color;

uniform mat4 clip_from_world;

out vec3 world_normal;
out vec3 vertex_color;

void main() {
  gl_Position = clip_from_world * vec4(position, 1.0);
  world_normal = normal;
  vertex_color = color;
}
