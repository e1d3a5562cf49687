#version 330

// Smooth normal of one dynamic vertex v: the sum over its triangles (v, a, b), in their
// winding order, of (a - v) x (b - v) (twice the area times the unit normal), normalised:
// the area-weighted normal Scene.vertex_normals computes on the CPU.

uniform sampler2D u_positions;  // posed positions, cm, one texel per vertex
uniform isampler2D u_fans;      // per dynamic vertex: (first pair, pair count)
uniform isampler2D u_pairs;     // texel indices (a, b) of each triangle's other corners
uniform int u_width;            // texels per row

out vec4 f_normal;

ivec2 texel_at(int index) {
    return ivec2(index % u_width, index / u_width);
}

void main() {
    ivec2 texel = ivec2(gl_FragCoord.xy);
    ivec2 fan = texelFetch(u_fans, texel, 0).xy;
    vec3 v = texelFetch(u_positions, texel, 0).xyz;
    vec3 sum = vec3(0.0);
    for (int k = 0; k < fan.y; ++k) {
        ivec2 pair = texelFetch(u_pairs, texel_at(fan.x + k), 0).xy;
        vec3 a = texelFetch(u_positions, texel_at(pair.x), 0).xyz;
        vec3 b = texelFetch(u_positions, texel_at(pair.y), 0).xyz;
        sum += cross(a - v, b - v);
    }
    float len = length(sum);
    // A vertex no triangle uses (or a collapsed fan) gets a harmless forward normal.
    f_normal = vec4(len > 0.0 ? sum / len : vec3(0.0, 0.0, 1.0), 0.0);
}
