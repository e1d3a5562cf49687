#version 330

// Posed position of one dynamic vertex: rest + Σ_k w_k D_k over the frame's non-zero
// weights, in column order (as the CPU's PoseBasis.positions sums them). The pass is drawn
// one texel row at a time (u_row), and each row's list holds only the active columns that
// move a vertex of that row: a column left out adds exactly zero there, so the sum is the
// same, for a fraction of the fetches (the tongue's columns move one row of thirteen).

uniform sampler2D u_rest;          // drawn rest positions, cm, one texel per vertex
uniform sampler2DArray u_columns;  // layer j: drawn displacement of pose column j, cm
uniform sampler2D u_active;        // (K, rows): per texel row, (column, weight) of the
                                   // non-zero weights that move a vertex of the row
uniform int u_row;                 // the texel row drawn
uniform int u_active_count;        // entries of that row

out vec4 f_position;

void main() {
    ivec2 texel = ivec2(gl_FragCoord.xy);
    vec3 displacement = vec3(0.0);
    for (int k = 0; k < u_active_count; ++k) {
        vec2 entry = texelFetch(u_active, ivec2(k, u_row), 0).xy;
        displacement += entry.y * texelFetch(u_columns, ivec3(texel, int(entry.x)), 0).xyz;
    }
    f_position = vec4(texelFetch(u_rest, texel, 0).xyz + displacement, 1.0);
}
