#version 330

// A box that holds one mesh in this frame, drawn for an occlusion test (no colour or
// depth is written): the unit cube scaled to the box's corners.

uniform mat4 u_view;
uniform mat4 u_projection;
uniform vec3 u_low;   // cm, world frame
uniform vec3 u_high;

in vec3 in_corner;  // 0 or 1 per axis

void main() {
    gl_Position = u_projection * u_view * vec4(mix(u_low, u_high, in_corner), 1.0);
}
