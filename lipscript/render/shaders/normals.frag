#version 330

// Smooth normal of one dynamic vertex v: the sum over its triangles (v, a, b), in their
// winding order, of (a - v) x (b - v) (twice the area times the unit normal), normalised:
// the area-weighted normal Scene.vertex_normals computes on the CPU.

uniform sampler2D u_positions;  // posed positions, cm, one texel per vertex
uniform isampler2D u_fans;      // per dynamic vertex: its triangle count
uniform isampler2D u_pairs;     // triangle k of texel (x, y) at (x, y + k * u_rows): the
                                // texels (ax, ay, bx, by) of its other two corners
uniform int u_rows;             // rows of dynamic texels

out vec4 f_normal;

void main() {
    ivec2 texel = ivec2(gl_FragCoord.xy);
    int count = texelFetch(u_fans, texel, 0).x;
    vec3 v = texelFetch(u_positions, texel, 0).xyz;
    vec3 sum = vec3(0.0);
    for (int k = 0; k < count; ++k) {
        ivec4 pair = texelFetch(u_pairs, texel + ivec2(0, k * u_rows), 0);
        vec3 a = texelFetch(u_positions, pair.xy, 0).xyz;
        vec3 b = texelFetch(u_positions, pair.zw, 0).xyz;
        sum += cross(a - v, b - v);
    }
    float len = length(sum);
    // A vertex no triangle uses (or a collapsed fan) gets a harmless forward normal.
    f_normal = vec4(len > 0.0 ? sum / len : vec3(0.0, 0.0, 1.0), 0.0);
}
