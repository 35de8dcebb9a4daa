/*
 * Lights 4096 points kept in an interleaved vertex array, writing the lit color back
 * into each vertex, and checks one point against the lighting equation computed by hand.
 *
 *   interleaved           prints a summary; exit status 0 when the check passes
 *   interleaved --dump    also prints every vertex as "px py pz nx ny nz r g b a"
 *                         (%.9g, exact floats), for a comparison with the Rust reference
 *
 * Compiles as C99 and as C++.
 */
#include "gl_lighting.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A renderer's vertex: the inputs and the lit color in one struct. */
struct vertex {
    float position[3];
    float normal[3];
    float color[4];
};

enum { N = 4096 };

static int ok(GlLightingStatus status, const char *what) {
    if (status != GL_LIGHTING_STATUS_OK) {
        fprintf(stderr, "%s failed (status %d): %s\n", what, (int)status,
                gl_lighting_last_error());
        return 0;
    }
    return 1;
}

static void set4(float *v, float r, float g, float b, float a) {
    v[0] = r;
    v[1] = g;
    v[2] = b;
    v[3] = a;
}

int main(int argc, char **argv) {
    int dump = argc > 1 && strcmp(argv[1], "--dump") == 0;
    struct vertex *v = (struct vertex *)calloc(N, sizeof *v);
    unsigned char(*rgba8)[4] = (unsigned char(*)[4])calloc(N, 4);
    GlLightingState state;
    GlLightingLight light;
    GlLightingShader *shader = NULL;
    GlLightingPoints points;
    GlLightingOutput out[2];
    int i, failures = 0;
    if (v == NULL || rgba8 == NULL) {
        return 1;
    }

    /* glLightfv(GL_LIGHT0, ...) at its defaults: white, directional from +z. */
    ok(gl_lighting_state_defaults(&state), "gl_lighting_state_defaults");
    ok(gl_lighting_light_defaults(0, &light), "gl_lighting_light_defaults");
    /* glMaterialfv(GL_FRONT, ...): an orange diffuse, a dim specular, shininess 2. */
    set4(state.material.diffuse, 0.8f, 0.6f, 0.4f, 1.0f);
    set4(state.material.specular, 0.25f, 0.25f, 0.25f, 1.0f);
    state.material.shininess = 2.0f;
    state.lights = &light;
    state.light_count = 1;
    if (!ok(gl_lighting_shader_new(&state, &shader), "gl_lighting_shader_new")) {
        return 1;
    }

    /* Points on a plane 5 units in front of the eye, normals sweeping the hemisphere and
     * beyond (some face away from the light). Vertex 0 is the hand-checked one. */
    for (i = 0; i < N; i++) {
        float a = 3.3f * (float)(i % 64) / 64.0f;
        float b = 6.2831853f * (float)(i / 64) / 64.0f;
        v[i].position[0] = -4.0f + 8.0f * (float)(i % 64) / 63.0f;
        v[i].position[1] = -4.0f + 8.0f * (float)(i / 64) / 63.0f;
        v[i].position[2] = -5.0f;
        v[i].normal[0] = sinf(a) * cosf(b);
        v[i].normal[1] = sinf(a) * sinf(b);
        v[i].normal[2] = cosf(a);
    }
    v[0].normal[0] = 0.0f;
    v[0].normal[1] = 0.6f;
    v[0].normal[2] = 0.8f;

    memset(&points, 0, sizeof points);
    points.count = N;
    points.position = v[0].position;
    points.position_stride = sizeof v[0];
    points.normal = v[0].normal;
    points.normal_stride = sizeof v[0];
    memset(out, 0, sizeof out);
    out[0].stream = GL_LIGHTING_STREAM_COLOR;
    out[0].format = GL_LIGHTING_FORMAT_RGBA32F;
    out[0].data = v[0].color; /* written back into the vertices */
    out[0].stride = sizeof v[0];
    out[0].count = N;
    out[1].stream = GL_LIGHTING_STREAM_COLOR;
    out[1].format = GL_LIGHTING_FORMAT_RGBA8;
    out[1].data = rgba8;
    out[1].stride = 4;
    out[1].count = N;
    if (!ok(gl_lighting_shade(shader, &points, out, 2), "gl_lighting_shade")) {
        return 1;
    }

    /* By hand, for n = (0, 0.6, 0.8), light direction VP = (0, 0, 1), infinite viewer so
     * h = VP + (0, 0, 1) normalized = (0, 0, 1):
     *   c = a_cm * a_cs + n.VP * d_cm * d_cl + (n.h)^2 * s_cm * s_cl
     *     = 0.2 * 0.2   + 0.8 * d_cm         + 0.64 * 0.25
     * = (0.84, 0.68, 0.52), alpha = d_cm's alpha = 1; as RGBA8 floor(c * 255 + 0.5)
     * = (214, 173, 133, 255). */
    {
        const float expected[4] = {0.84f, 0.68f, 0.52f, 1.0f};
        const unsigned char expected8[4] = {214, 173, 133, 255};
        int c;
        for (c = 0; c < 4; c++) {
            if (fabsf(v[0].color[c] - expected[c]) > 1e-5f * expected[c]) {
                fprintf(stderr, "channel %d: %.9g, expected %.9g\n", c, v[0].color[c],
                        expected[c]);
                failures++;
            }
            if (rgba8[0][c] != expected8[c]) {
                fprintf(stderr, "rgba8 channel %d: %d, expected %d\n", c, rgba8[0][c],
                        expected8[c]);
                failures++;
            }
        }
    }
    /* The interleaved inputs are untouched by the in-place output. */
    if (v[0].normal[1] != 0.6f || v[N - 1].position[2] != -5.0f) {
        fprintf(stderr, "an input field was overwritten\n");
        failures++;
    }

    printf("backend %s: vertex 0 lit (%.6f, %.6f, %.6f, %.6f), rgba8 (%d, %d, %d, %d): %s\n",
           gl_lighting_shader_backend(shader), v[0].color[0], v[0].color[1], v[0].color[2],
           v[0].color[3], rgba8[0][0], rgba8[0][1], rgba8[0][2], rgba8[0][3],
           failures == 0 ? "as computed by hand" : "WRONG");
    if (dump) {
        for (i = 0; i < N; i++) {
            printf("%.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", v[i].position[0],
                   v[i].position[1], v[i].position[2], v[i].normal[0], v[i].normal[1],
                   v[i].normal[2], v[i].color[0], v[i].color[1], v[i].color[2], v[i].color[3]);
        }
    }
    gl_lighting_shader_free(shader);
    free(rgba8);
    free(v);
    return failures == 0 ? 0 : 1;
}
