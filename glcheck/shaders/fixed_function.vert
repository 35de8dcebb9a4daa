#version 120
// OpenGL's fixed-function vertex lighting as a GLSL vertex shader (compatibility profile),
// the whole model of gl-lighting's reference: 8 lights of every kind (directional,
// positional with any w, spot on either), attenuation, local viewer, two-sided lighting,
// separate specular, color material (every face and mode), GL_NORMALIZE and the clamp.
// `glcheck shader glcheck/shaders/fixed_function.vert` checks it against the reference.
//
// It reads GL's built-in state (gl_LightSource[], gl_FrontMaterial, gl_BackMaterial,
// gl_LightModel, gl_NormalMatrix) and, for what GLSL has no built-in for, the glcheck_*
// uniforms below. An emulation layer keeps the equation and renames the inputs.
//
// Where GLSL itself needs care, and what this shader does (each follows the reference's
// decision, README "Decided edge cases"):
// - pow(x, y) is undefined for x = 0 and y <= 0, and for x < 0: Mesa's llvmpipe returns 0
//   for pow(0.0, 0.0), softpipe 1. The equation needs 0^0 = 1 (shininess 0 with n.h = 0,
//   spot exponent 0 with t = 0), so power() decides both cases before calling pow.
// - normalize(v) of a zero vector is 0 * inversesqrt(0) = NaN. A point exactly at a light
//   (VP = 0), at the eye with a local viewer (VP_e = 0), a zero normal with GL_NORMALIZE
//   and a zero halfway vector all reach it; unit() returns the zero vector instead.
// - cos(radians(90.0)) is -4.4e-8 in float, not 0: a 90-degree cone would leave out the
//   points on its plane. The cutoff 90 is decided exactly.
// - k2 * d*d with k2 = 0 and an overflowing d*d is 0 * inf = NaN: distances are bounded.
// - The specular gate f_i is n.VP > 0 (strict), not max(n.VP, 0) != 0 written another way:
//   a grazing light gives no specular.
// - GL clamps a vertex shader's colors only when GL_CLAMP_VERTEX_COLOR is TRUE, and GLSL ES
//   never does: the shader clamps itself (glcheck_clamp), after the sums, never per light.
// - The secondary color's alpha is 0 (the color sum takes only its RGB).
// - gl_FrontLightProduct[] is La * Ma of glMaterial's values: with color material the
//   products must be formed here, so this shader never uses the light products.
// - Back colors are picked by GL only with GL_VERTEX_PROGRAM_TWO_SIDE enabled.

uniform bool glcheck_light_enabled[8];
uniform bool glcheck_local_viewer;
uniform bool glcheck_two_side;
uniform bool glcheck_separate_specular;
uniform bool glcheck_color_material;
uniform int glcheck_color_material_face;
uniform int glcheck_color_material_mode;
uniform bool glcheck_normalize;
uniform bool glcheck_clamp;

const float FLT_MIN = 1.17549435e-38;
const float FLT_MAX = 3.40282347e38;
// Where the reference saturates its factors and color products (2^40), so that finite
// input always gives finite colors.
const float FACTOR_LIMIT = 1099511627776.0;

struct Mat {
    vec4 emission;
    vec4 ambient;
    vec4 diffuse;
    vec4 specular;
    float shininess;
};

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
Mat material(bool front) {
    Mat m;
    if (front) {
        m = Mat(gl_FrontMaterial.emission, gl_FrontMaterial.ambient, gl_FrontMaterial.diffuse,
                gl_FrontMaterial.specular, gl_FrontMaterial.shininess);
    } else {
        m = Mat(gl_BackMaterial.emission, gl_BackMaterial.ambient, gl_BackMaterial.diffuse,
                gl_BackMaterial.specular, gl_BackMaterial.shininess);
    }
    int face = glcheck_color_material_face;
    bool tracks = front ? (face != 0x0405) : (face != 0x0404);
    if (glcheck_color_material && tracks) {
        int mode = glcheck_color_material_mode;
        if (mode == 0x1600) m.emission = gl_Color;
        if (mode == 0x1200 || mode == 0x1602) m.ambient = gl_Color;
        if (mode == 0x1201 || mode == 0x1602) m.diffuse = gl_Color;
        if (mode == 0x1202) m.specular = gl_Color;
    }
    return m;
}

// One face: its primary and secondary colors, for eye-space vertex V and the face's
// normal n (-n for the back face).
void face(Mat m, vec3 V, vec3 n, out vec4 primary, out vec4 secondary) {
    vec3 emission = m.emission.rgb;
    vec3 ambient_base = product(m.ambient.rgb, gl_LightModel.ambient.rgb);
    vec3 pri = emission + ambient_base; vec3 sec = vec3(0.0);
    vec3 eye_dir = glcheck_local_viewer ? unit(-V) : vec3(0.0, 0.0, 1.0);
    for (int i = 0; i < 8; ++i) {
        if (!glcheck_light_enabled[i]) continue;
        vec4 P = gl_LightSource[i].position;
        bool positional = P.w != 0.0;
        // Toward the light: from the vertex to P / w, or P's direction for w = 0.
        vec3 to_light = positional ? P.xyz / P.w - V : P.xyz;
        vec3 VP = unit(to_light);
        float d2 = dot(to_light, to_light);
        float d = sqrt(d2);
        float k0 = gl_LightSource[i].constantAttenuation;
        float k1 = gl_LightSource[i].linearAttenuation;
        float k2 = gl_LightSource[i].quadraticAttenuation;
        float denominator = k0 + k1 * min(d, FLT_MAX) + k2 * min(d2, FLT_MAX);
        float att = positional ? 1.0 / max(denominator, 1.0 / FACTOR_LIMIT) : 1.0;
        float spot = 1.0;
        float cutoff = gl_LightSource[i].spotCutoff;
        // The cone applies to w = 0 lights too.
        if (cutoff != 180.0) {
            float t = dot(-VP, unit(gl_LightSource[i].spotDirection));
            float cos_cutoff = cutoff == 90.0 ? 0.0 : cos(radians(cutoff));
            float margin = t - cos_cutoff;
            spot = margin >= 0.0 ? power(max(t, 0.0), gl_LightSource[i].spotExponent) : 0.0;
        }
        float n_dot_vp_signed = dot(n, VP);
        float n_dot_vp = clamp(n_dot_vp_signed, 0.0, FACTOR_LIMIT);
        float f = n_dot_vp_signed > 0.0 ? 1.0 : 0.0;
        vec3 h = VP + eye_dir;
        float n_dot_h = max(dot(n, unit(h)), 0.0);
        float coefficient = f > 0.0 ? min(power(n_dot_h, m.shininess), FACTOR_LIMIT) : 0.0;
        float scale = att * spot;
        vec3 amb = scale * product(m.ambient.rgb, gl_LightSource[i].ambient.rgb);
        vec3 diff = (scale * n_dot_vp) * product(m.diffuse.rgb, gl_LightSource[i].diffuse.rgb);
        vec3 spec = (scale * coefficient) * product(m.specular.rgb, gl_LightSource[i].specular.rgb);
        pri += amb + diff;
        if (glcheck_separate_specular) sec += spec; else pri += spec;
    }
    primary = vec4(pri, m.diffuse.a);
    secondary = vec4(sec, 0.0);
    // Only the sums are clamped; unclamped sums saturate at the largest float.
    if (glcheck_clamp) {
        primary = clamp(primary, 0.0, 1.0);
        secondary = clamp(secondary, 0.0, 1.0);
    } else {
        primary = clamp(primary, -FLT_MAX, FLT_MAX);
        secondary = clamp(secondary, -FLT_MAX, FLT_MAX);
    }
}

void main() {
    vec3 V = vec3(gl_ModelViewMatrix * gl_Vertex);
    vec3 n = gl_NormalMatrix * gl_Normal;
    if (glcheck_normalize) n = unit(n);
    vec4 primary;
    vec4 secondary;
    face(material(true), V, n, primary, secondary);
    gl_FrontColor = primary;
    gl_FrontSecondaryColor = secondary;
    if (glcheck_two_side) face(material(false), V, -n, primary, secondary);
    gl_BackColor = primary;
    gl_BackSecondaryColor = secondary;
    gl_Position = ftransform();
}
