#version 330

// One vertex of the face: posed position and smooth normal (read by texel from the
// textures the posing passes wrote), colour, material and colour-map coordinates (static). The soft, low-frequency part of the lighting (wrapped diffuse from
// the key and fill lights, sky/ground ambient) is evaluated here per vertex — the meshes
// are fine enough for it to interpolate smoothly — so the fragment shader, which dominates
// the cost on a software rasteriser, only adds the sharp terms (specular, rim).

uniform mat4 u_view;
uniform mat4 u_projection;
uniform mat4 u_head;            // the head's rigid turn about its pivot (head frame -> world)
uniform sampler2D u_positions;  // cm, the head's frame, one texel per vertex
uniform sampler2D u_normals;    // unit, the head's frame
in ivec2 in_texel;     // this vertex's texel (column, row)
in vec3 in_color;      // linear (converted from sRGB once, on the CPU)
in vec4 in_material;   // specular strength, shininess, diffuse wrap, rim strength
in vec3 in_map;        // the skin colour map's s, t; the linear tint of the exposure

out vec3 v_position;   // camera space
out vec3 v_normal;     // camera space
out vec3 v_albedo;     // linear
out vec3 v_diffuse;    // linear radiance from the soft lights
out vec4 v_material;
#ifdef SKIN_MAP
out vec2 v_uv;
out float v_tint;      // linear
#endif
#ifdef EYE
out vec3 v_face;       // cm, the face's own frame (the eye's iris is drawn per fragment)
// The ball's sphere (face.frag's uniforms of the same names): its soft light is the
// sphere's, smooth over the fixed cornea's bulge, which the iris leaves when it turns.
uniform vec3 u_eye_pole[2];
uniform vec4 u_eye_size;
uniform float u_ball_front;
#endif
#ifdef THIN
// A ribbon thinner than a pixel (docs/render.md "Thin strands"): each vertex is pushed half
// a pixel further from its partner (the vertex across the ribbon at the same point along
// the strand), so the drawn ribbon covers every pixel its box-filtered footprint touches,
// and the fragment shader weights it by the share of the pixel the true ribbon covers.
uniform vec2 u_viewport;          // pixels of the view being drawn (width, height)
in ivec2 in_partner;              // the partner's texel (column, row)
in float in_side;                 // -1 or +1 across the ribbon (0 at a tip)
noperspective out vec3 v_strand;  // pixels: offset across from the centre line, half true width,
                                  // half the pixel's extent across
#endif

// Camera-space lights: a warm key from the upper left, a cool fill from the right.
const vec3 KEY_DIR = normalize(vec3(-0.55, 0.55, 0.65));
const vec3 KEY_RGB = vec3(1.00, 0.96, 0.90) * 0.95;
const vec3 FILL_DIR = normalize(vec3(0.75, 0.05, 0.55));
const vec3 FILL_RGB = vec3(0.80, 0.88, 1.00) * 0.35;
const vec3 SKY_RGB = vec3(0.75, 0.80, 0.90) * 0.16;
const vec3 GROUND_RGB = vec3(0.45, 0.35, 0.30) * 0.10;
// Light that wraps past the terminator returns reddened, as it does through skin.
const vec3 SCATTER_TINT = vec3(0.0, -0.39, -0.45);

float wrapped(float n_dot_l, float wrap) {
    return max((n_dot_l + wrap) / (1.0 + wrap), 0.0);
}

vec3 soft_light(vec3 n, float wrap) {
    float key_plain = max(dot(n, KEY_DIR), 0.0);
    float key_soft = wrapped(dot(n, KEY_DIR), wrap);
    vec3 key = KEY_RGB * (key_soft + (key_soft - key_plain) * SCATTER_TINT);
    vec3 fill = FILL_RGB * wrapped(dot(n, FILL_DIR), wrap);
    vec3 ambient = mix(GROUND_RGB, SKY_RGB, 0.5 + 0.5 * n.y);
    return key + fill + ambient;
}

void main() {
    // The head turns as one rigid body: a rotation keeps the normals unit and normal.
    vec3 face_position = texelFetch(u_positions, in_texel, 0).xyz;
    vec3 world_position = (u_head * vec4(face_position, 1.0)).xyz;
    vec3 world_normal = mat3(u_head) * texelFetch(u_normals, in_texel, 0).xyz;
    vec4 position = u_view * vec4(world_position, 1.0);
    v_position = position.xyz;
    v_normal = mat3(u_view) * world_normal;
    v_albedo = in_color;
    // Open shells (the skin mask) can be seen from behind: light the side facing the camera.
    vec3 n = dot(v_normal, -v_position) < 0.0 ? -v_normal : v_normal;
#ifdef EYE
    // The poles are in the face's frame: the ball's normal is found there, then turned
    // with the head into the world and the camera.
    int k = distance(face_position, u_eye_pole[0]) < distance(face_position, u_eye_pole[1]) ? 0 : 1;
    vec3 ball = u_eye_pole[k] - vec3(0.0, 0.0, u_ball_front + u_eye_size.w);
    n = normalize(mat3(u_view) * (mat3(u_head) * normalize(face_position - ball)));
#endif
    v_diffuse = soft_light(n, in_material.z);
    v_material = in_material;
#ifdef EYE
    v_face = face_position;
#endif
#ifdef SKIN_MAP
    v_uv = in_map.xy;
    v_tint = in_map.z;
#endif
    vec4 clip = u_projection * position;
#ifdef THIN
    vec4 partner = u_projection * (u_view * (u_head * vec4(texelFetch(u_positions, in_partner, 0).xyz, 1.0)));
    vec2 to_pixels = 0.5 * u_viewport;
    vec2 across = (clip.xy / clip.w - partner.xy / partner.w) * to_pixels;  // from the partner
    float width = length(across);
    vec2 outward = width > 1e-6 ? across / width : vec2(0.0);
    // A square pixel spans 0.5 (|cos| + |sin|) either side across a strand at an angle.
    float footprint = width > 1e-6 ? 0.5 * (abs(outward.x) + abs(outward.y)) : 0.5;
    clip.xy += outward * footprint / to_pixels * clip.w;
    v_strand = vec3(in_side * (0.5 * width + footprint), 0.5 * width, footprint);
#endif
    gl_Position = clip;
}
