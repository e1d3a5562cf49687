#version 330

// Post-process anti-aliasing after FXAA 3.11 (T. Lottes, NVIDIA 2011), quality variant:
// find where the local luma contrast marks an edge, decide whether it runs horizontally
// or vertically, walk along it both ways to its ends, and re-sample the frame (bilinear)
// shifted across the edge by the share of the pixel the edge's far side would cover;
// plus a sub-pixel blend for features thinner than a pixel. Luma is taken from the
// gamma-encoded colour, as FXAA intends.

uniform sampler2D u_frame;  // the aliased frame, linear filtering, clamped at the edges
uniform vec2 u_texel;       // 1 / frame size in pixels

out vec4 f_color;

const float EDGE_THRESHOLD_MIN = 0.0312;  // darkest contrast treated as an edge
const float EDGE_THRESHOLD_MAX = 0.063;   // contrast, relative to the local maximum
const float SUBPIXEL_QUALITY = 0.75;      // strength of the sub-pixel blend
const int SEARCH_STEPS = 12;
const float STEP[12] = float[](1.0, 1.0, 1.0, 1.0, 1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 4.0, 8.0);

float luma(vec2 uv) {
    return dot(texture(u_frame, uv).rgb, vec3(0.299, 0.587, 0.114));
}

float luma_at(vec2 uv, vec2 offset) {
    return luma(uv + offset * u_texel);  // a pixel centre: the texel's own value
}

void main() {
    vec2 uv = gl_FragCoord.xy * u_texel;  // this pixel's centre
    vec3 centre = texture(u_frame, uv).rgb;
    float luma_c = dot(centre, vec3(0.299, 0.587, 0.114));
    float luma_d = luma_at(uv, vec2(0.0, -1.0));
    float luma_u = luma_at(uv, vec2(0.0, 1.0));
    float luma_l = luma_at(uv, vec2(-1.0, 0.0));
    float luma_r = luma_at(uv, vec2(1.0, 0.0));
    float luma_min = min(luma_c, min(min(luma_d, luma_u), min(luma_l, luma_r)));
    float luma_max = max(luma_c, max(max(luma_d, luma_u), max(luma_l, luma_r)));
    float range = luma_max - luma_min;
    if (range < max(EDGE_THRESHOLD_MIN, luma_max * EDGE_THRESHOLD_MAX)) {
        f_color = vec4(centre, 1.0);
        return;
    }

    float luma_dl = luma_at(uv, vec2(-1.0, -1.0));
    float luma_ur = luma_at(uv, vec2(1.0, 1.0));
    float luma_ul = luma_at(uv, vec2(-1.0, 1.0));
    float luma_dr = luma_at(uv, vec2(1.0, -1.0));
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
    float step_length = is_horizontal ? u_texel.y : u_texel.x;
    float luma_local = 0.5 * ((side_1 ? luma_1 : luma_2) + luma_c);
    if (side_1) step_length = -step_length;

    // Walk along the edge, half a pixel toward it, until the luma leaves the edge's.
    vec2 on_edge = uv;
    if (is_horizontal) on_edge.y += 0.5 * step_length; else on_edge.x += 0.5 * step_length;
    vec2 along = is_horizontal ? vec2(u_texel.x, 0.0) : vec2(0.0, u_texel.y);
    vec2 uv_1 = on_edge - along;
    vec2 uv_2 = on_edge + along;
    float end_1 = luma(uv_1) - luma_local;
    float end_2 = luma(uv_2) - luma_local;
    bool reached_1 = abs(end_1) >= gradient_scaled;
    bool reached_2 = abs(end_2) >= gradient_scaled;
    if (!reached_1) uv_1 -= along;
    if (!reached_2) uv_2 += along;
    for (int i = 2; i < SEARCH_STEPS && !(reached_1 && reached_2); ++i) {
        if (!reached_1) end_1 = luma(uv_1) - luma_local;
        if (!reached_2) end_2 = luma(uv_2) - luma_local;
        reached_1 = abs(end_1) >= gradient_scaled;
        reached_2 = abs(end_2) >= gradient_scaled;
        if (!reached_1) uv_1 -= along * STEP[i];
        if (!reached_2) uv_2 += along * STEP[i];
    }

    float distance_1 = is_horizontal ? uv.x - uv_1.x : uv.y - uv_1.y;
    float distance_2 = is_horizontal ? uv_2.x - uv.x : uv_2.y - uv.y;
    bool nearer_1 = distance_1 < distance_2;
    float nearest = min(distance_1, distance_2);
    float pixel_offset = 0.5 - nearest / (distance_1 + distance_2);
    // Only shift when the luma at the nearer end varies the way this pixel's does.
    bool centre_darker = luma_c < luma_local;
    bool coherent = ((nearer_1 ? end_1 : end_2) < 0.0) != centre_darker;
    float offset = coherent ? pixel_offset : 0.0;

    float luma_average = (2.0 * (luma_du + luma_lr) + left_corners + right_corners) / 12.0;
    float subpixel = clamp(abs(luma_average - luma_c) / range, 0.0, 1.0);
    subpixel = (-2.0 * subpixel + 3.0) * subpixel * subpixel;
    offset = max(offset, subpixel * subpixel * SUBPIXEL_QUALITY);

    vec2 sample_uv = uv;
    if (is_horizontal) sample_uv.y += offset * step_length; else sample_uv.x += offset * step_length;
    f_color = vec4(texture(u_frame, sample_uv).rgb, 1.0);
}
