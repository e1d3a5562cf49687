#version 330

// Post-process anti-aliasing after FXAA 3.11 (T. Lottes, NVIDIA 2011), quality variant,
// on whole pixels: find where the local luma contrast marks an edge, decide whether it
// runs horizontally or vertically, walk along it both ways to its ends, and re-sample the
// frame (bilinear) shifted across the edge by the share of the pixel the edge's far side
// would cover; plus a sub-pixel blend for features thinner than a pixel. Luma is taken
// from the gamma-encoded colour, as FXAA intends. The walk reads whole texels (a software
// rasteriser fetches them far faster than filtered samples).

uniform sampler2D u_frame;  // the aliased frame, linear filtering, clamped at the edges
uniform vec2 u_texel;       // 1 / frame size in pixels

out vec4 f_color;

const float EDGE_THRESHOLD_MIN = 0.0312;  // darkest contrast treated as an edge
const float EDGE_THRESHOLD_MAX = 0.125;   // contrast, relative to the local maximum
const float SUBPIXEL_QUALITY = 0.75;      // strength of the sub-pixel blend
// Pixels per step along the edge. Measured on llvmpipe against a 64-sample render: steps
// (1, 2, 4) give 45.4 dB at a third of the cost of FXAA's twelve filtered steps (45.5 dB).
const int SEARCH_STEPS = 3;
const int STEP[3] = int[](1, 2, 4);
const vec3 LUMA = vec3(0.299, 0.587, 0.114);

ivec2 g_limit;  // the last pixel of the frame

float luma(ivec2 pixel) {
    return dot(texelFetch(u_frame, clamp(pixel, ivec2(0), g_limit), 0).rgb, LUMA);
}

// The luma half a pixel from ``pixel`` toward ``across``: the mean of the two rows.
float luma_between(ivec2 pixel, ivec2 across) {
    return 0.5 * (luma(pixel) + luma(pixel + across));
}

void main() {
    g_limit = textureSize(u_frame, 0) - 1;
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec3 centre = texelFetch(u_frame, pixel, 0).rgb;
    float luma_c = dot(centre, LUMA);
    float luma_d = luma(pixel + ivec2(0, -1));
    float luma_u = luma(pixel + ivec2(0, 1));
    float luma_l = luma(pixel + ivec2(-1, 0));
    float luma_r = luma(pixel + ivec2(1, 0));
    float luma_min = min(luma_c, min(min(luma_d, luma_u), min(luma_l, luma_r)));
    float luma_max = max(luma_c, max(max(luma_d, luma_u), max(luma_l, luma_r)));
    float range = luma_max - luma_min;
    bool flat_pixel = range < max(EDGE_THRESHOLD_MIN, luma_max * EDGE_THRESHOLD_MAX);
#ifdef EDGE_MASK
    // The first of two passes: every pixel as drawn, and a depth of 1 where the contrast
    // marks an edge, 0 elsewhere; the filter's pass is then depth-tested against it, so a
    // software rasteriser skips the groups of pixels without an edge (it runs both sides
    // of a branch, so the filter's own test saved nothing).
    f_color = vec4(centre, 1.0);
    gl_FragDepth = flat_pixel ? 0.0 : 1.0;
#else
    if (flat_pixel) {
        f_color = vec4(centre, 1.0);
        return;
    }

    float luma_dl = luma(pixel + ivec2(-1, -1));
    float luma_ur = luma(pixel + ivec2(1, 1));
    float luma_ul = luma(pixel + ivec2(-1, 1));
    float luma_dr = luma(pixel + ivec2(1, -1));
    float luma_du = luma_d + luma_u;
    float luma_lr = luma_l + luma_r;
    float left_corners = luma_dl + luma_ul;
    float down_corners = luma_dl + luma_dr;
    float right_corners = luma_dr + luma_ur;
    float up_corners = luma_ur + luma_ul;

    // Which way the edge runs: the larger second difference across it.
    float horizontal = abs(-2.0 * luma_l + left_corners) + 2.0 * abs(-2.0 * luma_c + luma_du)
                     + abs(-2.0 * luma_r + right_corners);
    float vertical = abs(-2.0 * luma_u + up_corners) + 2.0 * abs(-2.0 * luma_c + luma_lr)
                   + abs(-2.0 * luma_d + down_corners);
    bool is_horizontal = horizontal >= vertical;

    // Which side of this pixel the edge lies on: the steeper neighbour.
    float luma_1 = is_horizontal ? luma_d : luma_l;
    float luma_2 = is_horizontal ? luma_u : luma_r;
    float gradient_1 = luma_1 - luma_c;
    float gradient_2 = luma_2 - luma_c;
    bool side_1 = abs(gradient_1) >= abs(gradient_2);
    float gradient_scaled = 0.25 * max(abs(gradient_1), abs(gradient_2));
    float luma_local = 0.5 * ((side_1 ? luma_1 : luma_2) + luma_c);
    ivec2 across = is_horizontal ? ivec2(0, 1) : ivec2(1, 0);
    if (side_1) across = -across;
    ivec2 along = is_horizontal ? ivec2(1, 0) : ivec2(0, 1);

    // Walk along the edge, half a pixel toward it, both ways until the luma leaves the
    // edge's.
    int distance_1 = STEP[0];
    int distance_2 = STEP[0];
    float end_1 = luma_between(pixel - along * distance_1, across) - luma_local;
    float end_2 = luma_between(pixel + along * distance_2, across) - luma_local;
    bool reached_1 = abs(end_1) >= gradient_scaled;
    bool reached_2 = abs(end_2) >= gradient_scaled;
    for (int i = 1; i < SEARCH_STEPS && !(reached_1 && reached_2); ++i) {
        if (!reached_1) {
            distance_1 += STEP[i];
            end_1 = luma_between(pixel - along * distance_1, across) - luma_local;
            reached_1 = abs(end_1) >= gradient_scaled;
        }
        if (!reached_2) {
            distance_2 += STEP[i];
            end_2 = luma_between(pixel + along * distance_2, across) - luma_local;
            reached_2 = abs(end_2) >= gradient_scaled;
        }
    }
    // An end not found lies beyond the last step.
    float d1 = float(distance_1) + (reached_1 ? 0.0 : float(STEP[SEARCH_STEPS - 1]));
    float d2 = float(distance_2) + (reached_2 ? 0.0 : float(STEP[SEARCH_STEPS - 1]));

    bool nearer_1 = d1 < d2;
    float pixel_offset = 0.5 - min(d1, d2) / (d1 + d2);
    // Only shift when the luma at the nearer end varies the way this pixel's does.
    bool centre_darker = luma_c < luma_local;
    bool coherent = ((nearer_1 ? end_1 : end_2) < 0.0) != centre_darker;
    float offset = coherent ? pixel_offset : 0.0;

    float luma_average = (2.0 * (luma_du + luma_lr) + left_corners + right_corners) / 12.0;
    float subpixel = clamp(abs(luma_average - luma_c) / range, 0.0, 1.0);
    subpixel = (-2.0 * subpixel + 3.0) * subpixel * subpixel;
    offset = max(offset, subpixel * subpixel * SUBPIXEL_QUALITY);

    vec2 uv = (vec2(pixel) + 0.5 + offset * vec2(across)) * u_texel;
    f_color = vec4(texture(u_frame, uv).rgb, 1.0);
#endif
}
