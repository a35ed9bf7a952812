// cylinder_labels.frag.glsl — the renderer's label fragment stage.
//
// Reads the flat label (BodyPart + 1) from cylinder_labels.vert.glsl.
// Writes it to colour attachment 0, an unsigned-integer (GL_R8UI) layer;
// the depth test keeps the fragment nearest to the camera.
#version 330 core

flat in uint label;
layout(location = 0) out uint out_label;

void main() { out_label = label; }
