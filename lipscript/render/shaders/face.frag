#version 330

// Soft three-point lighting in camera space: a warm key from the upper left, a cool fill
// from the right, a rim light from behind, a sky/ground ambient, and a gentle normalised
// Blinn-Phong specular. Colours are sRGB; lighting is done in linear light.

in vec3 v_position;
in vec3 v_normal;
in vec3 v_color;
in vec4 v_material;

out vec4 f_color;

const vec3 KEY_DIR = normalize(vec3(-0.55, 0.55, 0.65));
const vec3 KEY_RGB = vec3(1.00, 0.96, 0.90) * 0.95;
const vec3 FILL_DIR = normalize(vec3(0.75, 0.05, 0.55));
const vec3 FILL_RGB = vec3(0.80, 0.88, 1.00) * 0.35;
const vec3 RIM_DIR = normalize(vec3(0.30, 0.45, -0.85));
const vec3 RIM_RGB = vec3(1.00, 0.97, 0.94) * 0.55;
const vec3 SKY_RGB = vec3(0.75, 0.80, 0.90) * 0.16;
const vec3 GROUND_RGB = vec3(0.45, 0.35, 0.30) * 0.10;
const vec3 SCATTER_RGB = vec3(1.00, 0.35, 0.25);

vec3 to_linear(vec3 c) { return pow(c, vec3(2.2)); }
vec3 to_srgb(vec3 c) { return pow(c, vec3(1.0 / 2.2)); }

// Wrapped diffuse: light bleeds past the terminator, as it does through skin.
float wrapped(vec3 n, vec3 l, float wrap) {
    return max((dot(n, l) + wrap) / (1.0 + wrap), 0.0);
}

void main() {
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;  // open shells (the skin mask) are lit from either side
    vec3 v = normalize(-v_position);

    float specular = v_material.x;
    float shininess = v_material.y;
    float wrap = v_material.z;
    float rim_strength = v_material.w;

    vec3 albedo = to_linear(v_color);
    float key_plain = max(dot(n, KEY_DIR), 0.0);
    float key_soft = wrapped(n, KEY_DIR, wrap);
    // The light that wraps past the terminator comes back reddened (subsurface look).
    vec3 key = KEY_RGB * (key_soft + (key_soft - key_plain) * (SCATTER_RGB - 1.0) * 0.6);
    vec3 fill = FILL_RGB * wrapped(n, FILL_DIR, wrap);
    vec3 ambient = mix(GROUND_RGB, SKY_RGB, 0.5 + 0.5 * n.y);
    vec3 diffuse = albedo * (key + fill + ambient);

    float facing = max(dot(n, v), 0.0);
    float rim = pow(1.0 - facing, 3.0) * max(dot(n, RIM_DIR) + 0.4, 0.0) * rim_strength;

    vec3 h = normalize(KEY_DIR + v);
    float normalisation = (shininess + 8.0) / 25.13;  // energy-conserving Blinn-Phong
    float highlight = pow(max(dot(n, h), 0.0), shininess) * normalisation * key_plain;
    vec3 h_fill = normalize(FILL_DIR + v);
    float highlight_fill = pow(max(dot(n, h_fill), 0.0), shininess) * normalisation
                           * max(dot(n, FILL_DIR), 0.0) * 0.3;

    vec3 color = diffuse + RIM_RGB * rim * mix(albedo, vec3(1.0), 0.5)
               + specular * (highlight * KEY_RGB + highlight_fill * FILL_RGB);
    f_color = vec4(to_srgb(clamp(color, 0.0, 1.0)), 1.0);
}
