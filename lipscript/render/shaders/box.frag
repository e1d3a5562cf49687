#version 330

// Occlusion test only: the fragment's colour is never written.

out vec4 f_color;

void main() {
    f_color = vec4(0.0);
}
