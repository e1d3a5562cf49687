#version 330

// The sharp lighting terms per fragment: a gentle normalised Blinn-Phong highlight from
// the key light and a rim light from behind; then linear light back to sRGB (gamma 2.2).
// Compiled with SKIN_MAP (for the skin's triangles over its colour map's detail) the albedo
// is the map's colour, sampled here per pixel so brow hairs and the lash line do not depend
// on the mesh's resolution, times the vertex tint (the material's exposure); without it,
// the interpolated vertex colour. Compiled with THIN (ribbons thinner than a pixel, drawn
// blended after the opaque meshes) the alpha is the share of the pixel the ribbon covers.

in vec3 v_position;
in vec3 v_normal;
in vec3 v_albedo;
in vec3 v_diffuse;
in vec4 v_material;
#ifdef SKIN_MAP
in vec2 v_uv;
in float v_tint;
uniform sampler2D u_skin;  // sRGB colour map
#endif

#ifdef THIN
noperspective in vec3 v_strand;  // pixels: offset across from the centre line, half true width,
                                 // half the pixel's extent across
#endif

out vec4 f_color;

const vec3 KEY_DIR = normalize(vec3(-0.55, 0.55, 0.65));
const vec3 KEY_RGB = vec3(1.00, 0.96, 0.90) * 0.95;
const vec3 RIM_DIR = normalize(vec3(0.30, 0.45, -0.85));
const vec3 RIM_RGB = vec3(1.00, 0.97, 0.94) * 0.55;

void main() {
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;
    vec3 v = normalize(-v_position);
    float specular = v_material.x;
    float shininess = v_material.y;
    float rim_strength = v_material.w;
    vec3 albedo = v_albedo;
#ifdef SKIN_MAP
    albedo = pow(texture(u_skin, v_uv).rgb, vec3(2.2)) * v_tint;
#endif

    float n_dot_v = max(dot(n, v), 0.0);
    float edge = 1.0 - n_dot_v;
    float rim = edge * edge * edge * max(dot(n, RIM_DIR) + 0.4, 0.0) * rim_strength;

    vec3 h = normalize(KEY_DIR + v);
    // (s + 8) / 8π keeps the highlight's energy constant as it sharpens.
    float highlight = pow(max(dot(n, h), 0.0), shininess) * (shininess + 8.0) * 0.0398
                      * max(dot(n, KEY_DIR), 0.0);

    vec3 color = albedo * v_diffuse + RIM_RGB * rim * mix(albedo, vec3(1.0), 0.5)
               + specular * highlight * KEY_RGB;
    float coverage = 1.0;
#ifdef THIN
    // The share of a one-pixel box across the strand that the true ribbon covers.
    float x = v_strand.x, half_width = v_strand.y, footprint = v_strand.z;
    coverage = clamp((min(x + half_width, footprint) - max(x - half_width, -footprint))
                     / (2.0 * footprint), 0.0, 1.0);
#endif
    f_color = vec4(pow(clamp(color, 0.0, 1.0), vec3(1.0 / 2.2)), coverage);
}
