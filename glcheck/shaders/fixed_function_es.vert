#version 100
// fixed_function.vert ported to GLSL ES 1.00, as a GLES 1 emulation layer writes it: the
// state in uniforms of its own naming (a struct array of lights, a material per face), the
// inputs in attributes and both faces' colors in varyings. fixed_function_es.json maps
// these names for `glcheck shader --mapping`. The equation and its comments on where GLSL
// needs care are those of fixed_function.vert; GLSL ES adds that the application clamps
// nothing (there is no GL_CLAMP_VERTEX_COLOR), so u_clamp is the only clamp.
precision highp float;

struct Light {
    bool enabled;
    vec4 ambient;
    vec4 diffuse;
    vec4 specular;
    vec4 position;
    vec3 spot_direction;
    float spot_exponent;
    float spot_cutoff;
    float constant_attenuation;
    float linear_attenuation;
    float quadratic_attenuation;
};

struct Material {
    vec4 emission;
    vec4 ambient;
    vec4 diffuse;
    vec4 specular;
    float shininess;
};

uniform Light u_light[8];
uniform Material u_front;
uniform Material u_back;
uniform vec4 u_scene_ambient;
uniform bool u_local_viewer;
uniform bool u_two_side;
uniform bool u_separate_specular;
uniform bool u_color_material;
uniform int u_color_material_face;
uniform int u_color_material_mode;
uniform bool u_normalize;
uniform bool u_clamp;
uniform mat4 u_modelview;
uniform mat3 u_normal_matrix;
uniform mat4 u_projection;

attribute vec4 a_position;
attribute vec3 a_normal;
attribute vec4 a_color;

varying vec4 v_front_primary;
varying vec4 v_front_secondary;
varying vec4 v_back_primary;
varying vec4 v_back_secondary;

const float FLT_MIN = 1.17549435e-38;
const float FLT_MAX = 3.40282347e38;
// Where the reference saturates its factors and color products (2^40), so that finite
// input always gives finite colors.
const float FACTOR_LIMIT = 1099511627776.0;


// v / |v|, or the zero vector where |v|^2 is not a normal, finite float.
vec3 unit(vec3 v) {
    float l2 = dot(v, v);
    return l2 >= FLT_MIN && l2 <= FLT_MAX ? v / sqrt(l2) : vec3(0.0);
}

// x^y for x >= 0, with 0^0 = 1 and 0^y = 0 decided here rather than left to pow.
float power(float x, float y) {
    if (y == 0.0) return 1.0;
    if (x <= 0.0) return 0.0;
    return pow(x, y);
}

// A color product, saturated as the reference saturates it.
vec3 product(vec3 a, vec3 b) {
    return clamp(a * b, -FACTOR_LIMIT, FACTOR_LIMIT);
}

// The face's material: glMaterial's, with the tracked property replaced by the vertex's
// color under GL_COLOR_MATERIAL.
Material material(bool front) {
    Material m;
    m = front ? u_front : u_back;
    int face = u_color_material_face;
    bool tracks = front ? (face != 0x0405) : (face != 0x0404);
    if (u_color_material && tracks) {
        int mode = u_color_material_mode;
        if (mode == 0x1600) m.emission = a_color;
        if (mode == 0x1200 || mode == 0x1602) m.ambient = a_color;
        if (mode == 0x1201 || mode == 0x1602) m.diffuse = a_color;
        if (mode == 0x1202) m.specular = a_color;
    }
    return m;
}

// One face: its primary and secondary colors, for eye-space vertex V and the face's
// normal n (-n for the back face).
void face(Material m, vec3 V, vec3 n, out vec4 primary, out vec4 secondary) {
    vec3 emission = m.emission.rgb;
    vec3 ambient_base = product(m.ambient.rgb, u_scene_ambient.rgb);
    vec3 pri = emission + ambient_base; vec3 sec = vec3(0.0);
    vec3 eye_dir = u_local_viewer ? unit(-V) : vec3(0.0, 0.0, 1.0);
    for (int i = 0; i < 8; ++i) {
        if (!u_light[i].enabled) continue;
        vec4 P = u_light[i].position;
        bool positional = P.w != 0.0;
        // Toward the light: from the vertex to P / w, or P's direction for w = 0.
        vec3 to_light = positional ? P.xyz / P.w - V : P.xyz;
        vec3 VP = unit(to_light);
        float d2 = dot(to_light, to_light);
        float d = sqrt(d2);
        float k0 = u_light[i].constant_attenuation;
        float k1 = u_light[i].linear_attenuation;
        float k2 = u_light[i].quadratic_attenuation;
        float denominator = k0 + k1 * min(d, FLT_MAX) + k2 * min(d2, FLT_MAX);
        float att = positional ? 1.0 / max(denominator, 1.0 / FACTOR_LIMIT) : 1.0;
        float spot = 1.0;
        float cutoff = u_light[i].spot_cutoff;
        // The cone applies to w = 0 lights too.
        if (cutoff != 180.0) {
            float t = dot(-VP, unit(u_light[i].spot_direction));
            float cos_cutoff = cutoff == 90.0 ? 0.0 : cos(radians(cutoff));
            float margin = t - cos_cutoff;
            spot = margin >= 0.0 ? power(max(t, 0.0), u_light[i].spot_exponent) : 0.0;
        }
        float n_dot_vp_signed = dot(n, VP);
        float n_dot_vp = clamp(n_dot_vp_signed, 0.0, FACTOR_LIMIT);
        float f = n_dot_vp_signed > 0.0 ? 1.0 : 0.0;
        vec3 h = VP + eye_dir;
        float n_dot_h = max(dot(n, unit(h)), 0.0);
        float coefficient = f > 0.0 ? min(power(n_dot_h, m.shininess), FACTOR_LIMIT) : 0.0;
        float scale = att * spot;
        vec3 amb = scale * product(m.ambient.rgb, u_light[i].ambient.rgb);
        vec3 diff = (scale * n_dot_vp) * product(m.diffuse.rgb, u_light[i].diffuse.rgb);
        vec3 spec = (scale * coefficient) * product(m.specular.rgb, u_light[i].specular.rgb);
        pri += amb + diff;
        if (u_separate_specular) sec += spec; else pri += spec;
    }
    primary = vec4(pri, m.diffuse.a);
    secondary = vec4(sec, 0.0);
    // Only the sums are clamped; unclamped sums saturate at the largest float.
    if (u_clamp) {
        primary = clamp(primary, 0.0, 1.0);
        secondary = clamp(secondary, 0.0, 1.0);
    } else {
        primary = clamp(primary, -FLT_MAX, FLT_MAX);
        secondary = clamp(secondary, -FLT_MAX, FLT_MAX);
    }
}

void main() {
    vec3 V = vec3(u_modelview * a_position);
    vec3 n = u_normal_matrix * a_normal;
    if (u_normalize) n = unit(n);
    vec4 primary;
    vec4 secondary;
    face(material(true), V, n, primary, secondary);
    v_front_primary = primary;
    v_front_secondary = secondary;
    // GLSL ES has no gl_BackColor: both faces go out, and the fragment shader picks one
    // with gl_FrontFacing.
    if (u_two_side) face(material(false), V, -n, primary, secondary);
    v_back_primary = primary;
    v_back_secondary = secondary;
    gl_Position = u_projection * (u_modelview * a_position);
}
