// cylinder_labels.vert.glsl — the renderer's tapered-cylinder vertex stage.
//
// Reads, per vertex, the unit cylinder mesh (src/render/cylinder_mesh.cc) and,
// per instance (one instance = one cylinder of one view):
//   start_radius, end_radius: the axis endpoints in the view's camera frame
//     (OpenCV: x right, y down, z forward; mm) and the radius there (mm);
//   intrinsics: fx, fy, cx, cy of the view in tile window coordinates
//     (cx = K(0,2) - roi.x + 0.5, so pixel (u, v)'s centre is at u + 0.5);
//   layer_label: the view's framebuffer layer and the label to write.
// Uniforms: ndc_per_window_px = 2 / S for the fixed S x S viewport, and
// depth_from_z = (A, B) of the depth mapping z_ndc = A + B / z.
// Writes gl_Position (clip space with w = camera z, so near-plane clipping
// and the perspective divide are the GL's own), gl_Layer, and the flat label.
#version 330 core
#extension GL_ARB_shader_viewport_layer_array : require

layout(location = 0) in vec4 unit_vertex;  // cos(angle), sin(angle), axial s in [0,1], radial factor
layout(location = 1) in vec4 start_radius;
layout(location = 2) in vec4 end_radius;
layout(location = 3) in vec4 intrinsics;
layout(location = 4) in ivec2 layer_label;

uniform float ndc_per_window_px;
uniform vec2 depth_from_z;

flat out uint label;

void main() {
  vec3 axis = end_radius.xyz - start_radius.xyz;
  float axis_length = length(axis);
  vec3 direction = axis_length > 0.0 ? axis / axis_length : vec3(0.0, 0.0, 1.0);
  // Any frame around the axis will do (the mesh is rotationally symmetric);
  // the helper just must not be parallel to it.
  vec3 helper = abs(direction.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
  vec3 across_1 = normalize(cross(direction, helper));
  vec3 across_2 = cross(direction, across_1);

  float s = unit_vertex.z;
  float radius = mix(start_radius.w, end_radius.w, s) * unit_vertex.w;
  vec3 p = start_radius.xyz + s * axis +
           radius * (unit_vertex.x * across_1 + unit_vertex.y * across_2);

  // Window x = fx * x / z + cx in a viewport of S pixels: ndc = window * 2/S - 1.
  gl_Position = vec4((intrinsics.x * p.x + intrinsics.z * p.z) * ndc_per_window_px - p.z,
                     (intrinsics.y * p.y + intrinsics.w * p.z) * ndc_per_window_px - p.z,
                     depth_from_z.x * p.z + depth_from_z.y,
                     p.z);
  gl_Layer = layer_label.x;
  label = uint(layer_label.y);
}
