/*
 * Feeds every kind of misuse the C API can detect and checks that each returns the
 * expected non-zero status with a message, writes nothing, and crashes nothing (CI runs it
 * under AddressSanitizer as well). Exit status 0 when every case behaves.
 */
#include "gl_lighting.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

struct vertex {
    float position[3];
    float normal[3];
    float color[4];
};

enum { N = 16 };

static int failures = 0;
static int cases = 0;

static void expect(GlLightingStatus got, GlLightingStatus want, const char *what) {
    const char *message = gl_lighting_last_error();
    cases++;
    if (got != want) {
        fprintf(stderr, "FAIL %s: status %d, expected %d (%s)\n", what, (int)got, (int)want,
                message);
        failures++;
    } else if (message == NULL || message[0] == '\0') {
        fprintf(stderr, "FAIL %s: no message\n", what);
        failures++;
    } else {
        printf("ok   %-44s %d: %s\n", what, (int)got, message);
    }
}

static struct vertex v[N];
static float sentinel_colors[N][4];

/* Points and one output over the static arrays, valid; each case breaks one thing. */
static void valid(GlLightingPoints *p, GlLightingOutput *o) {
    memset(p, 0, sizeof *p);
    p->count = N;
    p->position = v[0].position;
    p->position_stride = sizeof v[0];
    p->normal = v[0].normal;
    p->normal_stride = sizeof v[0];
    memset(o, 0, sizeof *o);
    o->data = sentinel_colors;
    o->stride = 16;
    o->count = N;
}

int main(void) {
    GlLightingState state;
    GlLightingLight lights[3];
    GlLightingShader *shader = NULL;
    GlLightingShader *bad = (GlLightingShader *)&state; /* must be reset to NULL */
    GlLightingPoints p;
    GlLightingOutput o, two[2];
    GlLightingTransform t;
    int i, c;

    for (i = 0; i < N; i++) {
        v[i].position[2] = -5.0f;
        v[i].normal[2] = 1.0f;
        for (c = 0; c < 4; c++) {
            sentinel_colors[i][c] = -7.0f;
        }
    }
    gl_lighting_state_defaults(&state);
    gl_lighting_transform_defaults(&t);
    for (i = 0; i < 3; i++) {
        gl_lighting_light_defaults((uint32_t)i, &lights[i]);
    }
    state.lights = lights;
    state.light_count = 3;

    /* NULL arguments. */
    expect(gl_lighting_state_defaults(NULL), GL_LIGHTING_STATUS_NULL_POINTER,
           "state_defaults(NULL)");
    expect(gl_lighting_light_defaults(0, NULL), GL_LIGHTING_STATUS_NULL_POINTER,
           "light_defaults(0, NULL)");
    expect(gl_lighting_material_defaults(NULL), GL_LIGHTING_STATUS_NULL_POINTER,
           "material_defaults(NULL)");
    expect(gl_lighting_light_model_defaults(NULL), GL_LIGHTING_STATUS_NULL_POINTER,
           "light_model_defaults(NULL)");
    expect(gl_lighting_color_material_defaults(NULL), GL_LIGHTING_STATUS_NULL_POINTER,
           "color_material_defaults(NULL)");
    expect(gl_lighting_transform_defaults(NULL), GL_LIGHTING_STATUS_NULL_POINTER,
           "transform_defaults(NULL)");
    expect(gl_lighting_light_place(NULL, t.modelview), GL_LIGHTING_STATUS_NULL_POINTER,
           "light_place(NULL, m)");
    expect(gl_lighting_light_place(&lights[0], NULL), GL_LIGHTING_STATUS_NULL_POINTER,
           "light_place(l, NULL)");
    expect(gl_lighting_shader_new(NULL, &bad), GL_LIGHTING_STATUS_NULL_POINTER,
           "shader_new(NULL, &s)");
    if (bad != NULL) {
        fprintf(stderr, "FAIL shader_new(NULL, &s) left *out set\n");
        failures++;
    }
    expect(gl_lighting_shader_new(&state, NULL), GL_LIGHTING_STATUS_NULL_POINTER,
           "shader_new(&state, NULL)");
    expect(gl_lighting_shader_new_with_backend(&state, NULL, &shader),
           GL_LIGHTING_STATUS_NULL_POINTER, "shader_new_with_backend(NULL name)");
    state.lights = NULL;
    expect(gl_lighting_shader_new(&state, &shader), GL_LIGHTING_STATUS_NULL_POINTER,
           "state.lights NULL, light_count 3");
    state.lights = lights;

    /* Invalid GL values: the message names the field and the value. */
    lights[2].spot_cutoff = 95.0f;
    expect(gl_lighting_shader_new(&state, &shader), GL_LIGHTING_STATUS_INVALID_STATE,
           "lights[2].spot_cutoff = 95");
    lights[2].spot_cutoff = 180.0f;
    state.material.shininess = 129.0f;
    expect(gl_lighting_shader_new(&state, &shader), GL_LIGHTING_STATUS_INVALID_STATE,
           "material.shininess = 129");
    state.material.shininess = 0.0f;
    state.light_model.color_control = 7;
    expect(gl_lighting_shader_new(&state, &shader), GL_LIGHTING_STATUS_INVALID_ENUM,
           "light_model.color_control = 7");
    state.light_model.color_control = GL_LIGHTING_SINGLE_COLOR;
    state.color_material.enabled = 1;
    state.color_material.face = 0x1234;
    expect(gl_lighting_shader_new(&state, &shader), GL_LIGHTING_STATUS_INVALID_ENUM,
           "color_material.face = 0x1234");
    state.color_material.face = GL_LIGHTING_FRONT;
    state.color_material.mode = 0;
    expect(gl_lighting_shader_new(&state, &shader), GL_LIGHTING_STATUS_INVALID_ENUM,
           "color_material.mode = 0");
    state.color_material.enabled = 0;
    expect(gl_lighting_shader_new_with_backend(&state, "sse9", &shader),
           GL_LIGHTING_STATUS_INVALID_BACKEND, "backend \"sse9\"");
    state.light_count = SIZE_MAX / 8;
    expect(gl_lighting_shader_new(&state, &shader), GL_LIGHTING_STATUS_SIZE_OVERFLOW,
           "light_count = SIZE_MAX / 8");
    state.light_count = 3;

    if (gl_lighting_shader_new(&state, &shader) != GL_LIGHTING_STATUS_OK) {
        fprintf(stderr, "FAIL the valid state: %s\n", gl_lighting_last_error());
        return 1;
    }

    /* Shading: NULL pointers. */
    valid(&p, &o);
    expect(gl_lighting_shade(NULL, &p, &o, 1), GL_LIGHTING_STATUS_NULL_POINTER,
           "shade(NULL shader)");
    expect(gl_lighting_shade(shader, NULL, &o, 1), GL_LIGHTING_STATUS_NULL_POINTER,
           "shade(NULL points)");
    expect(gl_lighting_shade(shader, &p, NULL, 1), GL_LIGHTING_STATUS_NULL_POINTER,
           "shade(NULL outputs)");
    p.position = NULL;
    expect(gl_lighting_shade(shader, &p, &o, 1), GL_LIGHTING_STATUS_NULL_POINTER,
           "points.position NULL");
    valid(&p, &o);
    p.normal = NULL;
    expect(gl_lighting_shade(shader, &p, &o, 1), GL_LIGHTING_STATUS_NULL_POINTER,
           "points.normal NULL");
    valid(&p, &o);
    o.data = NULL;
    expect(gl_lighting_shade(shader, &p, &o, 1), GL_LIGHTING_STATUS_NULL_POINTER,
           "outputs[0].data NULL");

    /* Zero and overlapping strides. */
    valid(&p, &o);
    p.position_stride = 0;
    expect(gl_lighting_shade(shader, &p, &o, 1), GL_LIGHTING_STATUS_INVALID_STRIDE,
           "points.position_stride = 0");
    valid(&p, &o);
    p.normal_stride = 8;
    expect(gl_lighting_shade(shader, &p, &o, 1), GL_LIGHTING_STATUS_INVALID_STRIDE,
           "points.normal_stride = 8 (< 12)");
    valid(&p, &o);
    o.stride = 12;
    expect(gl_lighting_shade(shader, &p, &o, 1), GL_LIGHTING_STATUS_INVALID_STRIDE,
           "outputs[0].stride = 12 (< 16)");
    valid(&p, &o);
    o.stride = 0;
    expect(gl_lighting_shade(shader, &p, &o, 1), GL_LIGHTING_STATUS_INVALID_STRIDE,
           "outputs[0].stride = 0");
    valid(&p, &o);
    o.format = GL_LIGHTING_FORMAT_RGBA8;
    o.stride = 3;
    expect(gl_lighting_shade(shader, &p, &o, 1), GL_LIGHTING_STATUS_INVALID_STRIDE,
           "rgba8 outputs[0].stride = 3 (< 4)");
    /* A non-NULL color stream is checked even with color material off (it is not read). */
    valid(&p, &o);
    p.color = v[0].color;
    p.color_stride = 8;
    expect(gl_lighting_shade(shader, &p, &o, 1), GL_LIGHTING_STATUS_INVALID_STRIDE,
           "points.color_stride = 8 (< 16), unread");

    /* Counts whose byte size overflows. */
    valid(&p, &o);
    p.count = SIZE_MAX / 16;
    o.count = p.count;
    expect(gl_lighting_shade(shader, &p, &o, 1), GL_LIGHTING_STATUS_SIZE_OVERFLOW,
           "points.count = SIZE_MAX / 16");
    valid(&p, &o);
    p.count = (size_t)PTRDIFF_MAX / 40 + 2;
    o.count = p.count;
    expect(gl_lighting_shade(shader, &p, &o, 1), GL_LIGHTING_STATUS_SIZE_OVERFLOW,
           "points.count past PTRDIFF_MAX bytes");
    valid(&p, &o);
    expect(gl_lighting_shade(shader, &p, &o, SIZE_MAX / 4), GL_LIGHTING_STATUS_SIZE_OVERFLOW,
           "output_count = SIZE_MAX / 4");

    /* Mismatched lengths. */
    valid(&p, &o);
    o.count = N - 1;
    expect(gl_lighting_shade(shader, &p, &o, 1), GL_LIGHTING_STATUS_LENGTH_MISMATCH,
           "outputs[0].count = N - 1");
    valid(&p, &o);
    two[0] = o;
    two[1] = o;
    two[1].count = N + 1;
    expect(gl_lighting_shade(shader, &p, two, 2), GL_LIGHTING_STATUS_LENGTH_MISMATCH,
           "outputs[1].count = N + 1");
    expect(gl_lighting_shade(shader, &p, &o, 0), GL_LIGHTING_STATUS_LENGTH_MISMATCH,
           "output_count = 0");
    {
        GlLightingOutput many[GL_LIGHTING_MAX_OUTPUTS + 1];
        for (i = 0; i < GL_LIGHTING_MAX_OUTPUTS + 1; i++) {
            many[i] = o;
        }
        expect(gl_lighting_shade(shader, &p, many, GL_LIGHTING_MAX_OUTPUTS + 1),
               GL_LIGHTING_STATUS_LENGTH_MISMATCH, "output_count = MAX_OUTPUTS + 1");
    }

    /* Unknown enumerants. */
    valid(&p, &o);
    o.stream = 6;
    expect(gl_lighting_shade(shader, &p, &o, 1), GL_LIGHTING_STATUS_INVALID_ENUM,
           "outputs[0].stream = 6");
    valid(&p, &o);
    o.format = 2;
    expect(gl_lighting_shade(shader, &p, &o, 1), GL_LIGHTING_STATUS_INVALID_ENUM,
           "outputs[0].format = 2");

    /* The object-space entry point: NULL and rejected transforms. */
    valid(&p, &o);
    expect(gl_lighting_shade_object(shader, NULL, &p, &o, 1), GL_LIGHTING_STATUS_NULL_POINTER,
           "shade_object(NULL transform)");
    gl_lighting_transform_defaults(&t);
    t.modelview[10] = 0.0f; /* z axis gone: singular */
    expect(gl_lighting_shade_object(shader, &t, &p, &o, 1),
           GL_LIGHTING_STATUS_INVALID_TRANSFORM, "modelview singular");
    gl_lighting_transform_defaults(&t);
    t.modelview[13] = INFINITY;
    expect(gl_lighting_shade_object(shader, &t, &p, &o, 1),
           GL_LIGHTING_STATUS_INVALID_TRANSFORM, "modelview[13] = inf");

    /* Nothing above wrote a color. */
    for (i = 0; i < N; i++) {
        for (c = 0; c < 4; c++) {
            if (sentinel_colors[i][c] != -7.0f) {
                fprintf(stderr, "FAIL a rejected call wrote color %d[%d]\n", i, c);
                failures++;
                i = N;
                break;
            }
        }
    }
    /* And the valid call still works after all that. */
    valid(&p, &o);
    if (gl_lighting_shade(shader, &p, &o, 1) != GL_LIGHTING_STATUS_OK ||
        sentinel_colors[0][0] == -7.0f) {
        fprintf(stderr, "FAIL the valid call: %s\n", gl_lighting_last_error());
        failures++;
    }
    gl_lighting_shader_free(shader);
    gl_lighting_shader_free(NULL);

    printf("%d misuse cases, %d failures\n", cases, failures);
    return failures == 0 ? 0 : 1;
}
