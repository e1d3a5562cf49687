#version 330

// One vertex of the face: posed position and smooth normal (uploaded per frame),
// colour and material parameters (static).

uniform mat4 u_view;
uniform mat4 u_projection;

in vec3 in_position;   // cm, world frame
in vec3 in_normal;     // unit, world frame
in vec3 in_color;      // sRGB
in vec4 in_material;   // specular strength, shininess, subsurface wrap, rim strength

out vec3 v_position;   // camera space
out vec3 v_normal;     // camera space
out vec3 v_color;
out vec4 v_material;

void main() {
    vec4 position = u_view * vec4(in_position, 1.0);
    v_position = position.xyz;
    v_normal = mat3(u_view) * in_normal;
    v_color = in_color;
    v_material = in_material;
    gl_Position = u_projection * position;
}
