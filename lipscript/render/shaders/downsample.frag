#version 330

// Box filter of a frame drawn u_factor times larger in each direction: each output pixel
// is the mean of the u_factor x u_factor pixels it covers (what a multisample resolve
// does with its samples).

uniform sampler2D u_frame;
uniform int u_factor;

out vec4 f_color;

void main() {
    ivec2 origin = ivec2(gl_FragCoord.xy) * u_factor;
    vec3 sum = vec3(0.0);
    for (int y = 0; y < u_factor; ++y)
        for (int x = 0; x < u_factor; ++x)
            sum += texelFetch(u_frame, origin + ivec2(x, y), 0).rgb;
    f_color = vec4(sum / float(u_factor * u_factor), 1.0);
}
