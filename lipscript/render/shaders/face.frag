#version 330

// The sharp lighting terms per fragment: a gentle normalised Blinn-Phong highlight from
// the key light and a rim light from behind; then linear light back to sRGB (gamma 2.2).
// Compiled with SKIN_MAP (for the skin's triangles over its colour map's detail) the albedo
// is the map's colour, sampled here per pixel so brow hairs and the lash line do not depend
// on the mesh's resolution, times the vertex tint (the material's exposure); without it,
// the interpolated vertex colour. Compiled with THIN (ribbons thinner than a pixel, drawn
// blended after the opaque meshes) the alpha is the share of the pixel the ribbon covers.
// Compiled with EYE (the eyeballs) the iris and pupil are drawn here, per fragment, where
// the gaze puts them on the ball fixed under the lids (docs/face.md "Gaze"), and the
// sclera and the cornea are lit with the normals of their spheres, not the facets'.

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

#ifdef EYE
in vec3 v_face;            // cm, the face's frame
uniform mat4 u_view;
uniform mat4 u_head;         // the head's rigid turn (face frame -> world), as face.vert's
uniform vec3 u_eye_pole[2];  // each eye's cornea apex looking ahead, face frame, cm
uniform vec3 u_gaze;         // unit direction both eyes look along, face frame
// cm: iris and pupil radii, the radius the iris turns about (the anatomical eye's), the
// radius of the drawn ball's sphere (its centre that far behind the ball's front point).
uniform vec4 u_eye_size;
uniform float u_cornea_radius;  // cm
uniform float u_ball_front;     // cm: the ball's front point behind the cornea's apex
uniform float u_iris_depth;     // cm: the limbus's plane behind the cornea's apex
uniform vec3 u_iris_colors[4];  // linear: pupil, iris near the pupil, iris, limbal ring
uniform float u_eye_specular;   // the eye material's specular strength (fully lit)

// The face frame to the camera's (directions), and the camera's place in the face frame:
// both go through the head's turn (u_view * u_head is rigid: its inverse is its transpose
// and the translation taken back), so a turned head's eyes trace the turned eye.
vec3 face_to_camera(vec3 d) {
    return mat3(u_view) * (mat3(u_head) * d);
}
vec3 camera_in_face() {
    mat4 face_view = u_view * u_head;
    return -transpose(mat3(face_view)) * face_view[3].xyz;
}

// The iris, pupil and cornea of the nearer eye where the gaze puts them, traced along the
// line of sight through this fragment of the fixed ball. The eye turns about a centre
// u_eye_size.z behind the cornea's apex; the line meets the turned cornea (a cap of a
// sphere of u_cornea_radius in front of the limbus's plane), bends into it (aqueous
// humour: n = 1.336) and meets the iris, a disc in the limbus's plane, u_iris_depth behind
// the apex and square to the gaze, or misses it. So the iris is a circle seen straight on,
// an ellipse looking aside, a narrow ellipse in profile; where the line misses the cornea
// the sclera keeps its vertex colour. Returns the cornea's share (1 on it: a sharp wet
// highlight; 0 on the sclera) and gives the albedo (linear) and the camera-space normal.
float eye_surface(inout vec3 albedo, out vec3 n) {
    int k = distance(v_face, u_eye_pole[0]) < distance(v_face, u_eye_pole[1]) ? 0 : 1;
    vec3 pole = u_eye_pole[k];
    float iris_r = u_eye_size.x, pupil_r = u_eye_size.y, turn_r = u_eye_size.z;
    vec3 apex = pole + turn_r * (u_gaze - vec3(0.0, 0.0, 1.0));
    vec3 limbus = apex - u_iris_depth * u_gaze;
    vec3 cornea = apex - u_cornea_radius * u_gaze;
    vec3 origin = camera_in_face();
    vec3 sight = normalize(v_face - origin);
    // The line's nearer crossing of the cornea's sphere, if it is on the cap.
    vec3 to = origin - cornea;
    float b = dot(sight, to);
    float crossing = b * b - dot(to, to) + u_cornea_radius * u_cornea_radius;
    vec3 enter = origin + (-b - sqrt(max(crossing, 0.0))) * sight;
    vec3 from_limbus = enter - limbus;
    float along = dot(from_limbus, u_gaze);
    float cap = crossing > 0.0 && along > 0.0 ? 1.0 : 0.0;
    vec3 normal = normalize(enter - cornea);
    vec3 bent = refract(sight, normal, 1.0 / 1.336);
    vec3 hit = from_limbus + (-along / min(dot(bent, u_gaze), -1e-4)) * bent;
    // Two directions in the plane: across the face and up, turned with the gaze.
    vec3 e1 = normalize(cross(vec3(0.0, 1.0, 0.0), u_gaze));
    vec2 disc = vec2(dot(hit, e1), dot(hit, cross(u_gaze, e1)));
    float rho = length(disc);
    float aa = fwidth(rho) + 1e-5;
    float t = rho / iris_r;
    float angle = atan(disc.y, disc.x);
    // Radial fibres, a lighter collarette near the pupil, a darker limbal ring.
    float fibres = 0.5 + 0.5 * sin(angle * 53.0 + 4.0 * sin(angle * 9.0) + 5.0 * t);
    vec3 iris = mix(u_iris_colors[1], u_iris_colors[2], smoothstep(0.35, 0.65, t));
    iris *= 0.82 + 0.36 * fibres * smoothstep(0.3, 0.5, t);
    iris = mix(iris, u_iris_colors[3], smoothstep(0.86, 1.0, t));
    float on_iris = cap * (1.0 - smoothstep(iris_r - aa, iris_r + aa, rho));
    float on_pupil = cap * (1.0 - smoothstep(pupil_r - aa, pupil_r + aa, rho));
    albedo = mix(albedo, iris, on_iris);
    albedo = mix(albedo, u_iris_colors[0], on_pupil);
    // Normals: the ball's sphere, and over the iris the cornea's, turned with the gaze.
    float axial = length(from_limbus - along * u_gaze);
    float on_cornea = cap * (1.0 - smoothstep(0.85 * iris_r, iris_r, axial));
    vec3 ball = pole - vec3(0.0, 0.0, u_ball_front + u_eye_size.w);
    n = normalize(face_to_camera(mix(normalize(v_face - ball), normal, on_cornea)));
    return on_cornea;
}

// Specular strength and shininess of the sclera (moist but matt: a broad soft sheen) and
// of the cornea (a small sharp reflection of the key light).
const vec2 SCLERA_GLOSS = vec2(0.10, 24.0);
const vec2 CORNEA_GLOSS = vec2(0.80, 500.0);
#endif

const vec3 KEY_DIR = normalize(vec3(-0.55, 0.55, 0.65));
const vec3 KEY_RGB = vec3(1.00, 0.96, 0.90) * 0.95;
const vec3 RIM_DIR = normalize(vec3(0.30, 0.45, -0.85));
const vec3 RIM_RGB = vec3(1.00, 0.97, 0.94) * 0.55;

// Linear light to the frame's gamma 2.2, x^(1/2.2) for x in [0, 1], as a sum of the powers
// x^(k/8) that three square roots give: within 0.005 of a level of 255 of pow's value (a
// quarter of a percent of the values round to the next level), for a fraction of the cost
// of three pow (exp2 and log2 each) on a software rasteriser, per fragment.
vec3 gamma_encoded(vec3 x) {
    vec3 s = sqrt(x);   // x^(1/2)
    vec3 q = sqrt(s);   // x^(1/4)
    vec3 e = sqrt(q);   // x^(1/8)
    return 0.00134782286 * e - 0.0302098796 * q + 0.319662239 * (q * e) + 0.778316099 * s
           - 0.0887773326 * (s * q) + 0.0196774581 * x;
}

void main() {
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;
    vec3 v = normalize(-v_position);
    float specular = v_material.x;
    float shininess = v_material.y;
    float rim_strength = v_material.w;
    vec3 albedo = v_albedo;
#ifdef SKIN_MAP
    // The map's level from the pixel's footprint in texels: its shorter axis, but at most
    // two levels finer than its longer one (the level a 4x anisotropic filter reads), one
    // bilinear fetch there. The driver's own anisotropic filter picked about the same
    // level and cost a third of the views' fragment time on a software rasteriser.
    vec2 texels = vec2(textureSize(u_skin, 0));
    vec2 across_x = dFdx(v_uv) * texels;
    vec2 across_y = dFdy(v_uv) * texels;
    float squared_x = dot(across_x, across_x), squared_y = dot(across_y, across_y);
    float lod = 0.5 * log2(max(min(squared_x, squared_y), 0.0625 * max(squared_x, squared_y)));
    albedo = pow(textureLod(u_skin, v_uv, lod).rgb, vec3(2.2)) * v_tint;
#endif
#ifdef EYE
    vec3 eye_n;
    float wet = eye_surface(albedo, eye_n);
    n = gl_FrontFacing ? eye_n : n;
    vec2 gloss = mix(SCLERA_GLOSS, CORNEA_GLOSS, wet);
    // The vertex's specular strength over the material's is the socket's shadow there.
    specular = gloss.x * specular / u_eye_specular;
    shininess = gloss.y;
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
    f_color = vec4(gamma_encoded(clamp(color, 0.0, 1.0)), coverage);
}
