#version 330

// One plane of the frame as YUV 4:2:0 (BT.601, limited range: what ffmpeg's own conversion
// of RGB input gives), so that the encoder reads half the bytes and converts nothing. The
// target holds the Y plane (width x height) and below it, side by side, the U and V planes
// (each half the width and height); it is read back bottom row first, so each plane's row
// k is the target's row k above the plane's origin, and the frame's top row comes first.
// CHROMA: each value is the mean of the 2 x 2 pixels it covers.

uniform sampler2D u_frame;  // the output frame, RGBA8, GL's rows (bottom to top)
uniform ivec2 u_origin;     // the plane's first value in the target (window pixels)
uniform int u_top;          // the frame's top row: its height - 1
uniform vec4 u_row;         // the plane's (r, g, b) coefficients and offset, over 255

out vec4 f_value;

void main() {
    ivec2 at = ivec2(gl_FragCoord.xy) - u_origin;  // (column, row from the top) in the plane
#ifdef CHROMA
    ivec2 pixel = ivec2(2 * at.x, u_top - 2 * at.y);
    vec3 rgb = 0.25 * (texelFetch(u_frame, pixel, 0).rgb
                       + texelFetch(u_frame, pixel + ivec2(1, 0), 0).rgb
                       + texelFetch(u_frame, pixel - ivec2(0, 1), 0).rgb
                       + texelFetch(u_frame, pixel + ivec2(1, -1), 0).rgb);
#else
    vec3 rgb = texelFetch(u_frame, ivec2(at.x, u_top - at.y), 0).rgb;
#endif
    f_value = vec4(dot(u_row.rgb, rgb) + u_row.a, 0.0, 0.0, 1.0);
}
