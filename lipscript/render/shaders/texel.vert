#version 330

// A rectangle over a block of vertex texels: the posing passes run one fragment per texel
// (vertex), which a software rasteriser spreads over all its threads.

in vec2 in_corner;  // clip space

void main() {
    gl_Position = vec4(in_corner, 0.0, 1.0);
}
