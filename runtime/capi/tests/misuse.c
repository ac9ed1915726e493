/* misuse.c: the C interface under every misuse C can express. Built and run by tests/c.rs,
 * under AddressSanitizer (and LeakSanitizer) where the compiler has it.
 *
 * Usage: misuse PROGRAM.gbc SCENE.gbc, where the first program has a 2D field as output 0 and
 * a mesh as output 1, and the second a timeline of two scenes with objects and a caption (the
 * example's scene project). Every call must return the status it is expected to (most of them
 * an error), fill the error report consistently, and never crash; the process exits 0 only if
 * all did.
 */
#define _POSIX_C_SOURCE 200809L /* pthreads under -std=c99 */

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grotto.h"

static unsigned long checks, failures, played, threaded;

static void fail(const char *what, int line, grotto_status got, const grotto_error *e) {
    failures++;
    fprintf(stderr, "misuse.c:%d: %s: status %d, message \"%s\"\n", line, what, (int)got,
            e ? e->message : "");
}

/* The report must agree with the status: the same code, a NUL-terminated message that is
 * empty exactly on success and names the function otherwise. */
static int report_ok(grotto_status got, const grotto_error *e) {
    if (e->code != got) {
        return 0;
    }
    if (memchr(e->message, 0, sizeof e->message) == NULL) {
        return 0;
    }
    if (got == GROTTO_OK) {
        return e->message[0] == 0 && e->offset == GROTTO_NO_OFFSET;
    }
    return strncmp(e->message, "grotto_", 7) == 0;
}

/* Checks that `call` (which writes through &e) returns `want`. */
#define EXPECT(want, call)                                                                      \
    do {                                                                                        \
        grotto_error e;                                                                         \
        memset(&e, 0x55, sizeof e);                                                             \
        grotto_status got_ = (call);                                                            \
        checks++;                                                                               \
        if (got_ != (want) || !report_ok(got_, &e)) {                                          \
            fail(#call, __LINE__, got_, &e);                                                    \
        }                                                                                       \
    } while (0)

/* The same call must also be safe with no error report. */
#define EXPECT_NO_REPORT(want, call)                                                            \
    do {                                                                                        \
        grotto_status got_ = (call);                                                            \
        checks++;                                                                               \
        if (got_ != (want)) {                                                                   \
            fail(#call, __LINE__, got_, NULL);                                                  \
        }                                                                                       \
    } while (0)

static int known(grotto_status s) { return s >= GROTTO_OK && s <= GROTTO_ERR_MISMATCH; }

/* A deterministic generator (xorshift64*), so a failure can be reproduced. */
static uint64_t rng_state = 0x9E3779B97F4A7C15u;
static uint64_t next(void) {
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 2685821657736338717u;
}

/* Small limits, so a random program that happens to validate runs in a moment. */
static grotto_limits small_limits(void) {
    grotto_limits l;
    grotto_error e;
    if (grotto_limits_default(&l, &e) != GROTTO_OK) {
        fail("grotto_limits_default", __LINE__, e.code, &e);
    }
    l.max_width = l.max_height = 64;
    l.max_depth = 16;
    l.max_bytes = 1 << 22;
    l.max_fuel = 1 << 20;
    l.max_triangles = 1 << 14;
    return l;
}

/* Reads a list (`function` with the leading arguments `...`): a size query that gives `want`,
 * an exact copy, and one element too few refused. */
#define READ_LIST(function, type, want, ...)                                                    \
    do {                                                                                        \
        size_t n_ = 0;                                                                          \
        EXPECT(GROTTO_OK, function(__VA_ARGS__, NULL, 0, &n_, &e));                             \
        if (n_ != (size_t)(want)) {                                                             \
            fail(#function " counts what the description says", __LINE__, (grotto_status)n_,    \
                 NULL);                                                                         \
        }                                                                                       \
        type *buf_ = malloc((n_ + 1) * sizeof *buf_);                                           \
        EXPECT(GROTTO_OK, function(__VA_ARGS__, buf_, n_, &n_, &e));                            \
        if (n_ > 0) {                                                                           \
            EXPECT(GROTTO_ERR_BUFFER, function(__VA_ARGS__, buf_, n_ - 1, &n_, &e));            \
        }                                                                                       \
        free(buf_);                                                                             \
    } while (0)

static void read_frame(grotto_frame frame, grotto_frame_desc *d) {
    EXPECT(GROTTO_OK, grotto_frame_describe(frame, d, &e));
    READ_LIST(grotto_frame_objects, grotto_object, d->objects, frame);
    READ_LIST(grotto_frame_moving_meshes, grotto_moving_mesh, d->moving_meshes, frame);
    READ_LIST(grotto_frame_vertices, grotto_vertex, d->vertices, frame);
    READ_LIST(grotto_frame_particle_batches, grotto_particle_batch, d->particle_batches, frame);
    READ_LIST(grotto_frame_particles, grotto_particle, d->particles, frame);
    READ_LIST(grotto_frame_texture_updates, grotto_texture_update, d->texture_updates, frame);
    READ_LIST(grotto_frame_glyphs, grotto_glyph, d->glyphs, frame);
    float m[16];
    EXPECT(GROTTO_OK, grotto_frame_projection(frame, 1.5f, m, &e));
}

/* Reads every array of every resource of an intro, and one past the last. */
static void read_resources(grotto_intro intro, uint32_t count) {
    for (uint32_t id = 0; id <= count; id++) {
        grotto_output_info info;
        if (id == count) {
            EXPECT(GROTTO_ERR_INDEX, grotto_intro_resource_info(intro, id, &info, &e));
            EXPECT(GROTTO_ERR_INDEX, grotto_intro_resource_field(intro, id, NULL, 0, &info.values,
                                                                 &e));
            break;
        }
        EXPECT(GROTTO_OK, grotto_intro_resource_info(intro, id, &info, &e));
        if (info.kind == GROTTO_KIND_MESH) {
            READ_LIST(grotto_intro_resource_positions, float, 3 * info.vertices, intro, id);
            READ_LIST(grotto_intro_resource_normals, float, 3 * info.vertices, intro, id);
            READ_LIST(grotto_intro_resource_uvs, float, 2 * info.uvs, intro, id);
            READ_LIST(grotto_intro_resource_indices, uint32_t, 3 * info.triangles, intro, id);
            EXPECT(GROTTO_ERR_KIND, grotto_intro_resource_field(intro, id, NULL, 0, &info.values,
                                                                &e));
        } else {
            READ_LIST(grotto_intro_resource_field, float, info.values, intro, id);
            EXPECT(GROTTO_ERR_KIND, grotto_intro_resource_indices(intro, id, NULL, 0,
                                                                  &info.values, &e));
        }
    }
}

/* If the outputs make an intro, plays it: every resource, material and list, at times through
 * the timeline and past it, at NaN and the infinities. Any status is fine as long as it is a
 * known one with a consistent report. */
static void play_anything(grotto_outputs outputs) {
    grotto_error e;
    grotto_intro intro = 12345;
    grotto_status s = grotto_intro_new(outputs, &intro, &e);
    checks++;
    if (!known(s) || !report_ok(s, &e) || (s != GROTTO_OK && intro != 0)) {
        fail("grotto_intro_new(random)", __LINE__, s, &e);
        return;
    }
    if (s != GROTTO_OK) {
        return;
    }
    played++;
    grotto_intro_desc d;
    EXPECT(GROTTO_OK, grotto_intro_describe(intro, &d, &e));
    READ_LIST(grotto_intro_scenes, grotto_scene_span, d.scenes, intro);
    for (uint32_t id = 0; id <= d.materials; id++) {
        grotto_material m;
        EXPECT(id < d.materials ? GROTTO_OK : GROTTO_ERR_INDEX,
               grotto_intro_material(intro, id, &m, &e));
    }
    read_resources(intro, d.resources);
    grotto_frame frame;
    EXPECT(GROTTO_OK, grotto_frame_new(intro, &frame, &e));
    const float times[] = {0.0f, 0.3f * d.duration, d.duration, -1.0f, NAN, INFINITY, -INFINITY};
    for (size_t i = 0; i < sizeof times / sizeof *times; i++) {
        grotto_frame_desc f;
        EXPECT(isnan(times[i]) ? GROTTO_ERR_ARGUMENT : GROTTO_OK,
               grotto_intro_frame(intro, times[i], frame, &e));
        read_frame(frame, &f);
    }
    EXPECT(GROTTO_OK, grotto_frame_free(frame, &e));
    EXPECT(GROTTO_OK, grotto_intro_free(intro, &e));
}

/* Loads `bytes`; if the program validates, runs it, reads every output, plays it if it is a
 * scene program and frees it all. Any status is fine as long as it is a known one with a
 * consistent report. */
static void load_anything(const uint8_t *bytes, size_t len, const grotto_limits *limits) {
    grotto_error e;
    grotto_program p = 12345;
    grotto_status s = grotto_program_load(bytes, len, limits, &p, &e);
    checks++;
    if (!known(s) || !report_ok(s, &e) || (s != GROTTO_OK && p != 0) ||
        (s != GROTTO_OK && e.offset != GROTTO_NO_OFFSET && e.offset > len)) {
        fail("grotto_program_load(random)", __LINE__, s, &e);
        return;
    }
    if (s != GROTTO_OK) {
        return;
    }
    grotto_outputs o;
    s = grotto_program_run(p, 2, &o, &e);
    if (!known(s) || !report_ok(s, &e)) {
        fail("grotto_program_run(random)", __LINE__, s, &e);
    }
    if (s == GROTTO_OK) {
        uint32_t n = 0;
        EXPECT(GROTTO_OK, grotto_outputs_count(o, &n, &e));
        for (uint32_t i = 0; i <= n; i++) {
            grotto_output_info info;
            size_t got;
            grotto_status want = i < n ? GROTTO_OK : GROTTO_ERR_INDEX;
            EXPECT(want, grotto_outputs_info(o, i, &info, &e));
            if (i < n && info.kind == GROTTO_KIND_SCENE) {
                /* Played (below), not read as data. */
                EXPECT(GROTTO_ERR_KIND, grotto_outputs_field(o, i, NULL, 0, &got, &e));
            } else if (i < n && info.kind != GROTTO_KIND_MESH) {
                EXPECT(GROTTO_OK, grotto_outputs_field(o, i, NULL, 0, &got, &e));
            } else if (i < n) {
                EXPECT(GROTTO_OK, grotto_outputs_indices(o, i, NULL, 0, &got, &e));
            }
        }
        play_anything(o);
        EXPECT(GROTTO_OK, grotto_outputs_free(o, &e));
    }
    EXPECT(GROTTO_OK, grotto_program_free(p, &e));
}

/* Bit-level equality of two frame descriptions (the same bytes: the struct has no padding). */
static int same_desc(const grotto_frame_desc *a, const grotto_frame_desc *b) {
    return memcmp(a, b, sizeof *a) == 0;
}

/* The frame API under misuse: `scene` is the scene program, `content` the field-and-mesh one. */
static void scene_misuse(const uint8_t *scene, size_t scene_len, const uint8_t *content,
                         size_t content_len) {
    grotto_program p = 0, q = 0;
    grotto_outputs o = 0, plain = 0;
    grotto_intro intro = 0, other = 0;
    grotto_frame frame = 0, frame2 = 0;
    grotto_intro_desc d;
    grotto_frame_desc f, g;
    size_t got = 0;
    EXPECT(GROTTO_OK, grotto_program_load(scene, scene_len, NULL, &p, &e));
    EXPECT(GROTTO_OK, grotto_program_run(p, 2, &o, &e));
    EXPECT(GROTTO_OK, grotto_program_load(content, content_len, NULL, &q, &e));
    EXPECT(GROTTO_OK, grotto_program_run(q, 1, &plain, &e));

    /* Making an intro: NULL, handles of every other kind, outputs with no timeline. */
    EXPECT(GROTTO_ERR_NULL, grotto_intro_new(o, NULL, &e));
    EXPECT_NO_REPORT(GROTTO_ERR_NULL, grotto_intro_new(o, NULL, NULL));
    intro = 99;
    EXPECT(GROTTO_ERR_HANDLE, grotto_intro_new(0, &intro, &e));
    if (intro != 0) {
        fail("a failed grotto_intro_new sets its handle to 0", __LINE__, 0, NULL);
    }
    EXPECT(GROTTO_ERR_HANDLE, grotto_intro_new((grotto_outputs)p, &intro, &e));
    EXPECT(GROTTO_ERR_NO_SCENE, grotto_intro_new(plain, &intro, &e));
    EXPECT(GROTTO_OK, grotto_intro_new(o, &intro, &e));
    EXPECT(GROTTO_OK, grotto_intro_new(o, &other, &e));
    /* The intro keeps what it needs: the outputs can go. */
    EXPECT(GROTTO_OK, grotto_outputs_free(o, &e));
    grotto_intro dead = 99;
    EXPECT(GROTTO_ERR_HANDLE, grotto_intro_new(o, &dead, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_intro_new((grotto_outputs)other, &dead, &e));
    if (dead != 0) {
        fail("a failed grotto_intro_new sets its handle to 0", __LINE__, 0, NULL);
    }

    /* The intro as a whole. */
    EXPECT(GROTTO_ERR_NULL, grotto_intro_describe(intro, NULL, &e));
    EXPECT(GROTTO_OK, grotto_intro_describe(intro, &d, &e));
    if (d.scenes != 2 || d.materials != 3 || d.resources < 4 || d.font >= d.resources ||
        !(d.duration > 0.0f) || !(d.bpm > 0.0f)) {
        fail("the scene program's intro: 2 scenes, 3 materials, a font, a tempo", __LINE__,
             (grotto_status)d.scenes, NULL);
    }
    grotto_scene_span spans[3];
    memset(spans, 0x7f, sizeof spans);
    EXPECT(GROTTO_ERR_NULL, grotto_intro_scenes(intro, NULL, 0, NULL, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_intro_scenes(intro, NULL, 2, &got, &e));
    EXPECT(GROTTO_ERR_BUFFER, grotto_intro_scenes(intro, spans, 1, &got, &e));
    if (got != 2 || spans[0].start == 0.0f) {
        fail("a buffer too small: the size stored, nothing copied", __LINE__, (grotto_status)got,
             NULL);
    }
    EXPECT(GROTTO_OK, grotto_intro_scenes(intro, spans, 3, &got, &e));
    if (got != 2 || spans[0].start != 0.0f || spans[1].start != spans[0].duration ||
        spans[1].start + spans[1].duration != d.duration) {
        fail("the scenes follow one another", __LINE__, (grotto_status)got, NULL);
    }
    EXPECT(GROTTO_ERR_HANDLE, grotto_intro_scenes((grotto_intro)p, spans, 3, &got, &e));

    /* Resources and materials. */
    grotto_output_info info;
    grotto_material m;
    EXPECT(GROTTO_ERR_NULL, grotto_intro_resource_info(intro, 0, NULL, &e));
    EXPECT(GROTTO_ERR_INDEX, grotto_intro_resource_info(intro, d.resources, &info, &e));
    EXPECT(GROTTO_ERR_INDEX, grotto_intro_resource_info(intro, GROTTO_NONE, &info, &e));
    EXPECT(GROTTO_ERR_INDEX, grotto_intro_resource_positions(intro, GROTTO_NONE, NULL, 0, &got,
                                                             &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_intro_resource_info(0, 0, &info, &e));
    EXPECT(GROTTO_OK, grotto_intro_resource_info(intro, d.font, &info, &e));
    if (info.kind != GROTTO_KIND_FIELD || info.dims != 2 || info.channels != 1) {
        fail("the font is a grey 2D field", __LINE__, (grotto_status)info.kind, NULL);
    }
    EXPECT(GROTTO_ERR_KIND, grotto_intro_resource_uvs(intro, d.font, NULL, 0, &got, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_intro_resource_field(intro, d.font, NULL, 5, &got, &e));
    read_resources(intro, d.resources);
    EXPECT(GROTTO_ERR_NULL, grotto_intro_material(intro, 0, NULL, &e));
    EXPECT(GROTTO_ERR_INDEX, grotto_intro_material(intro, d.materials, &m, &e));
    EXPECT(GROTTO_ERR_INDEX, grotto_intro_material(intro, UINT32_MAX, &m, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_intro_material((grotto_intro)plain, 0, &m, &e));
    unsigned kinds = 0;
    for (uint32_t id = 0; id < d.materials; id++) {
        EXPECT(GROTTO_OK, grotto_intro_material(intro, id, &m, &e));
        kinds |= 1u << m.kind;
        if (m.kind == GROTTO_MATERIAL_TERRAIN &&
            (m.terrain.altitude >= d.resources || m.terrain.steep >= d.resources ||
             m.cave.layers != GROTTO_NONE || m.water.ripples != GROTTO_NONE)) {
            fail("a terrain names its gradients; the other members are empty", __LINE__, 0,
                 NULL);
        }
        if (m.kind == GROTTO_MATERIAL_WATER && m.water.reflection != GROTTO_REFLECTION_CAPTURE) {
            fail("the pond reflects the captured scene", __LINE__, 0, NULL);
        }
    }
    if (kinds != (1u << GROTTO_MATERIAL_TRIPLANAR | 1u << GROTTO_MATERIAL_TERRAIN |
                  1u << GROTTO_MATERIAL_WATER)) {
        fail("the scene has a surface, a terrain and water", __LINE__, (grotto_status)kinds,
             NULL);
    }

    /* Frames: made for an intro, filled only by it. */
    frame = 99;
    EXPECT(GROTTO_ERR_NULL, grotto_frame_new(intro, NULL, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_frame_new(0, &frame, &e));
    if (frame != 0) {
        fail("a failed grotto_frame_new sets its handle to 0", __LINE__, 0, NULL);
    }
    EXPECT(GROTTO_ERR_HANDLE, grotto_frame_new((grotto_intro)q, &frame, &e));
    EXPECT(GROTTO_OK, grotto_frame_new(intro, &frame, &e));
    EXPECT(GROTTO_OK, grotto_frame_new(other, &frame2, &e));
    EXPECT(GROTTO_OK, grotto_frame_describe(frame, &f, &e));
    if (f.time != 0.0f || f.scene != 0 || f.objects != 3) {
        fail("a new frame holds t = 0", __LINE__, (grotto_status)f.scene, NULL);
    }
    EXPECT(GROTTO_ERR_MISMATCH, grotto_intro_frame(other, 1.0f, frame, &e));
    EXPECT(GROTTO_ERR_MISMATCH, grotto_intro_frame(intro, 1.0f, frame2, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_intro_frame((grotto_intro)frame, 1.0f, frame, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_intro_frame(intro, 1.0f, (grotto_frame)intro, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_frame_describe((grotto_frame)intro, &f, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_outputs_free((grotto_outputs)frame, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_program_free((grotto_program)intro, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_intro_free((grotto_intro)frame, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_frame_free((grotto_frame)intro, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_frame_describe(frame, NULL, &e));

    /* Times: NaN is refused and changes nothing; the infinities clamp; -0 is the start. */
    EXPECT(GROTTO_OK, grotto_intro_frame(intro, 1.5f, frame, &e));
    EXPECT(GROTTO_OK, grotto_frame_describe(frame, &f, &e));
    EXPECT(GROTTO_ERR_ARGUMENT, grotto_intro_frame(intro, NAN, frame, &e));
    EXPECT(GROTTO_ERR_ARGUMENT, grotto_intro_frame(intro, -NAN, frame, &e));
    EXPECT(GROTTO_OK, grotto_frame_describe(frame, &g, &e));
    if (!same_desc(&f, &g) || f.glyphs == 0) {
        fail("a NaN time leaves the frame as it was", __LINE__, 0, NULL);
    }
    EXPECT(GROTTO_OK, grotto_intro_frame(intro, INFINITY, frame, &e));
    EXPECT(GROTTO_OK, grotto_frame_describe(frame, &f, &e));
    if (f.time != d.duration || !f.ended || f.scene != 1) {
        fail("+inf is the held end", __LINE__, (grotto_status)f.ended, NULL);
    }
    EXPECT(GROTTO_OK, grotto_intro_frame(intro, 1e30f, frame, &e));
    EXPECT(GROTTO_OK, grotto_frame_describe(frame, &g, &e));
    if (!same_desc(&f, &g)) {
        fail("any time past the end is the end", __LINE__, 0, NULL);
    }
    EXPECT(GROTTO_OK, grotto_intro_frame(intro, -INFINITY, frame, &e));
    EXPECT(GROTTO_OK, grotto_frame_describe(frame, &f, &e));
    EXPECT(GROTTO_OK, grotto_intro_frame(intro, -0.0f, frame, &e));
    EXPECT(GROTTO_OK, grotto_frame_describe(frame, &g, &e));
    if (f.time != 0.0f || signbit(f.time) || f.ended || !same_desc(&f, &g)) {
        fail("-inf and -0 are the start", __LINE__, 0, NULL);
    }
    /* Any other bits: a NaN refused, anything else played. */
    for (int i = 0; i < 2000; i++) {
        uint32_t b = (uint32_t)next();
        float t;
        memcpy(&t, &b, sizeof t);
        EXPECT(isnan(t) ? GROTTO_ERR_ARGUMENT : GROTTO_OK, grotto_intro_frame(intro, t, frame,
                                                                              &e));
    }
    /* The answer depends on the time alone: the same bits after other times. */
    EXPECT(GROTTO_OK, grotto_intro_frame(intro, 1.5f, frame, &e));
    EXPECT(GROTTO_OK, grotto_frame_describe(frame, &f, &e));
    EXPECT(GROTTO_OK, grotto_intro_frame(intro, 5.0f, frame, &e));
    EXPECT(GROTTO_OK, grotto_intro_frame(other, 1.5f, frame2, &e));
    EXPECT(GROTTO_OK, grotto_frame_describe(frame2, &g, &e));
    EXPECT(GROTTO_OK, grotto_intro_frame(intro, 1.5f, frame, &e));
    if (!same_desc(&f, &g) || f.glyphs == 0) {
        fail("two intros of the same outputs agree at the same time", __LINE__, 0, NULL);
    }

    /* Lists: size queries, small buffers left alone, misaligned buffers, NULLs. */
    EXPECT(GROTTO_OK, grotto_frame_describe(frame, &f, &e));
    read_frame(frame, &g);
    grotto_glyph glyphs[8];
    memset(glyphs, 0x5a, sizeof glyphs);
    if (f.glyphs == 0 || f.glyphs > 8) {
        fail("the caption shows 1 to 8 glyphs at 1.5 s", __LINE__, (grotto_status)f.glyphs, NULL);
    } else {
        EXPECT(GROTTO_ERR_BUFFER, grotto_frame_glyphs(frame, glyphs, f.glyphs - 1, &got, &e));
        for (size_t i = 0; i < sizeof glyphs; i++) {
            if (((const unsigned char *)glyphs)[i] != 0x5a) {
                fail("a buffer too small is left alone", __LINE__, (grotto_status)i, NULL);
                break;
            }
        }
        if (got != f.glyphs) {
            fail("the size needed is stored", __LINE__, (grotto_status)got, NULL);
        }
    }
    EXPECT(GROTTO_ERR_NULL, grotto_frame_glyphs(frame, NULL, 0, NULL, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_frame_glyphs(frame, NULL, 8, &got, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_frame_objects(frame, NULL, 1, NULL, &e));
    EXPECT_NO_REPORT(GROTTO_OK, grotto_frame_glyphs(frame, glyphs, 8, NULL, NULL));
    EXPECT(GROTTO_ERR_HANDLE, grotto_frame_objects(0, NULL, 0, &got, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_frame_particles((grotto_frame)intro, NULL, 0, &got, &e));
    /* An object list written one byte off its alignment. */
    unsigned char raw[3 * sizeof(grotto_object) + 1];
    EXPECT(GROTTO_OK, grotto_frame_objects(frame, (grotto_object *)(void *)(raw + 1), 3, &got,
                                           &e));
    grotto_object first;
    memcpy(&first, raw + 1, sizeof first);
    if (got != 3 || first.model[15] != 1.0f || first.material >= d.materials) {
        fail("a misaligned buffer gets the same objects", __LINE__, (grotto_status)got, NULL);
    }

    /* The projection helper. */
    float proj[16];
    EXPECT(GROTTO_ERR_NULL, grotto_frame_projection(frame, 1.0f, NULL, &e));
    EXPECT(GROTTO_ERR_ARGUMENT, grotto_frame_projection(frame, 0.0f, proj, &e));
    EXPECT(GROTTO_ERR_ARGUMENT, grotto_frame_projection(frame, -1.0f, proj, &e));
    EXPECT(GROTTO_ERR_ARGUMENT, grotto_frame_projection(frame, NAN, proj, &e));
    EXPECT(GROTTO_ERR_ARGUMENT, grotto_frame_projection(frame, INFINITY, proj, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_frame_projection(0, 1.0f, proj, &e));
    EXPECT(GROTTO_OK, grotto_frame_projection(frame, 2.0f, proj, &e));
    if (proj[11] != -1.0f || !(proj[5] > 0.0f) || proj[0] * 2.0f != proj[5]) {
        fail("the projection: -z forward, x scaled by the aspect", __LINE__, 0, NULL);
    }

    /* Random handles: never live. */
    for (int i = 0; i < 1000; i++) {
        uint64_t h = next();
        if (h != intro && h != other && h != frame && h != frame2) {
            EXPECT(GROTTO_ERR_HANDLE, grotto_intro_describe(h, &d, &e));
            EXPECT(GROTTO_ERR_HANDLE, grotto_intro_frame(h, 0.0f, frame, &e));
            EXPECT(GROTTO_ERR_HANDLE, grotto_frame_glyphs(h, NULL, 0, &got, &e));
        }
    }

    /* Freed: twice, and used after. A frame outlives its intro, readable but not fillable. */
    EXPECT(GROTTO_OK, grotto_intro_free(intro, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_intro_free(intro, &e));
    EXPECT_NO_REPORT(GROTTO_ERR_HANDLE, grotto_intro_free(intro, NULL));
    EXPECT(GROTTO_ERR_HANDLE, grotto_intro_describe(intro, &d, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_intro_resource_field(intro, 0, NULL, 0, &got, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_intro_frame(intro, 1.0f, frame, &e));
    grotto_frame dead_frame;
    EXPECT(GROTTO_ERR_HANDLE, grotto_frame_new(intro, &dead_frame, &e));
    EXPECT(GROTTO_OK, grotto_frame_describe(frame, &g, &e));
    if (!same_desc(&f, &g)) {
        fail("a frame stays readable after its intro is freed", __LINE__, 0, NULL);
    }
    EXPECT(GROTTO_ERR_MISMATCH, grotto_intro_frame(other, 1.0f, frame, &e));
    EXPECT(GROTTO_OK, grotto_frame_free(frame, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_frame_free(frame, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_frame_describe(frame, &f, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_frame_objects(frame, NULL, 0, &got, &e));
    EXPECT(GROTTO_OK, grotto_frame_free(frame2, &e));
    EXPECT(GROTTO_OK, grotto_intro_free(other, &e));
    EXPECT(GROTTO_OK, grotto_outputs_free(plain, &e));
    EXPECT(GROTTO_OK, grotto_program_free(p, &e));
    EXPECT(GROTTO_OK, grotto_program_free(q, &e));
}

/* --- Several C threads at once. ------------------------------------------------------------ */

#define THREAD_TIMES 24
#define THREAD_ROUNDS 6
#define MAX_OBJECTS 8
#define MAX_GLYPHS 64

/* What a frame shows: its description and the lists a renderer reads every frame. */
typedef struct snapshot {
    grotto_frame_desc desc;
    grotto_object objects[MAX_OBJECTS];
    grotto_glyph glyphs[MAX_GLYPHS];
} snapshot;

/* Fills `frame` from `intro` at `t` and takes its snapshot (zeroed first, so two snapshots of
 * the same frame have the same bytes). Returns the fill's status, or -1 if a read failed. */
static grotto_status take(grotto_intro intro, grotto_frame frame, float t, snapshot *s) {
    grotto_error e;
    size_t n;
    memset(s, 0, sizeof *s);
    grotto_status status = grotto_intro_frame(intro, t, frame, &e);
    if (status != GROTTO_OK) {
        return report_ok(status, &e) ? status : -1;
    }
    if (grotto_frame_describe(frame, &s->desc, &e) != GROTTO_OK ||
        grotto_frame_objects(frame, s->objects, MAX_OBJECTS, &n, &e) != GROTTO_OK ||
        grotto_frame_glyphs(frame, s->glyphs, MAX_GLYPHS, &n, &e) != GROTTO_OK) {
        return -1;
    }
    return GROTTO_OK;
}

/* One C thread playing an intro with its own frame, at the times of `want` in a scrambled
 * order, round after round; every frame must be the one played alone beforehand. */
typedef struct player {
    grotto_intro intro;
    const snapshot *want; /* THREAD_TIMES of them */
    const float *times;
    int vanishes; /* the intro is freed while it plays: GROTTO_ERR_HANDLE from then on */
    pthread_mutex_t *lock;
    pthread_cond_t *played; /* signalled once a vanishing player's first round is done */
    int *first_round_done;
    unsigned long calls, wrong, refused;
} player;

/* Tells the main thread a vanishing player has played a round (or given up). */
static void first_round_done(player *p) {
    if (p->vanishes) {
        pthread_mutex_lock(p->lock);
        *p->first_round_done = 1;
        pthread_cond_signal(p->played);
        pthread_mutex_unlock(p->lock);
    }
}

static void *play_thread(void *arg) {
    player *p = arg;
    grotto_error e;
    grotto_frame frame = 0;
    if (grotto_frame_new(p->intro, &frame, &e) != GROTTO_OK) {
        p->wrong++;
        first_round_done(p);
        return NULL;
    }
    snapshot got;
    int gone = 0;
    /* A vanishing intro is played until the free is seen (bounded, in case it never is). */
    for (unsigned round = 0; !gone && (round < THREAD_ROUNDS || (p->vanishes && round < 100000));
         round++) {
        for (unsigned i = 0; i < THREAD_TIMES && !gone; i++) {
            unsigned k = (i * 7 + round * 5) % THREAD_TIMES;
            grotto_status s = take(p->intro, frame, p->times[k], &got);
            p->calls++;
            if (s == GROTTO_ERR_HANDLE && p->vanishes) {
                gone = 1;
                p->refused++;
            } else if (s != GROTTO_OK || memcmp(&got, &p->want[k], sizeof got) != 0) {
                p->wrong++;
            }
        }
        if (round == 0) {
            first_round_done(p);
        }
    }
    if (p->vanishes && !gone) {
        p->wrong++;
    }
    /* The frame outlives its intro: still readable, freed once. */
    grotto_frame_desc d;
    if (grotto_frame_describe(frame, &d, &e) != GROTTO_OK ||
        grotto_frame_free(frame, &e) != GROTTO_OK) {
        p->wrong++;
    }
    return NULL;
}

/* Makes and frees frames of an intro and reads its tables, over and over, beside the players. */
typedef struct churner {
    grotto_intro intro;
    unsigned long calls, wrong;
} churner;

static void *churn_thread(void *arg) {
    churner *c = arg;
    for (int i = 0; i < 300; i++) {
        grotto_error e;
        grotto_frame frame;
        grotto_intro_desc d;
        grotto_output_info info;
        grotto_material m;
        c->calls += 4;
        if (grotto_frame_new(c->intro, &frame, &e) != GROTTO_OK ||
            grotto_intro_describe(c->intro, &d, &e) != GROTTO_OK ||
            grotto_intro_resource_info(c->intro, (uint32_t)i % d.resources, &info, &e) !=
                GROTTO_OK ||
            grotto_intro_material(c->intro, (uint32_t)i % d.materials, &m, &e) != GROTTO_OK) {
            c->wrong++;
            continue;
        }
        c->calls += 2;
        if (grotto_frame_free(frame, &e) != GROTTO_OK ||
            grotto_frame_free(frame, &e) != GROTTO_ERR_HANDLE) {
            c->wrong++;
        }
    }
    return NULL;
}

/* Several C threads at once: two players sharing an intro, one on a second intro of the same
 * outputs, one whose intro is freed under it, and one making and freeing frames; every frame
 * must have the bits it has when played alone, and every call a status it may have. */
static void threads(const uint8_t *scene, size_t scene_len) {
    grotto_program p = 0;
    grotto_outputs o = 0;
    grotto_intro shared = 0, second = 0, doomed = 0;
    EXPECT(GROTTO_OK, grotto_program_load(scene, scene_len, NULL, &p, &e));
    EXPECT(GROTTO_OK, grotto_program_run(p, 2, &o, &e));
    EXPECT(GROTTO_OK, grotto_intro_new(o, &shared, &e));
    EXPECT(GROTTO_OK, grotto_intro_new(o, &second, &e));
    EXPECT(GROTTO_OK, grotto_intro_new(o, &doomed, &e));
    grotto_intro_desc d;
    EXPECT(GROTTO_OK, grotto_intro_describe(shared, &d, &e));

    /* The frames played alone, one thread, in order. */
    static float times[THREAD_TIMES];
    static snapshot want[THREAD_TIMES];
    grotto_frame alone;
    EXPECT(GROTTO_OK, grotto_frame_new(shared, &alone, &e));
    unsigned glyphs = 0;
    for (unsigned k = 0; k < THREAD_TIMES; k++) {
        times[k] = d.duration * (float)k / (float)(THREAD_TIMES - 2); /* the last is past the end */
        checks++;
        if (take(shared, alone, times[k], &want[k]) != GROTTO_OK ||
            want[k].desc.objects > MAX_OBJECTS || want[k].desc.glyphs > MAX_GLYPHS) {
            fail("a frame played alone", __LINE__, 0, NULL);
        }
        glyphs += want[k].desc.glyphs;
    }
    EXPECT(GROTTO_OK, grotto_frame_free(alone, &e));
    if (glyphs == 0 || !want[THREAD_TIMES - 1].desc.ended) {
        fail("the times cross the caption and the end", __LINE__, (grotto_status)glyphs, NULL);
    }

    pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
    pthread_cond_t played = PTHREAD_COND_INITIALIZER;
    int first_round_done = 0;
    player players[4];
    const grotto_intro intros[4] = {shared, shared, second, doomed};
    for (int i = 0; i < 4; i++) {
        memset(&players[i], 0, sizeof players[i]);
        players[i].intro = intros[i];
        players[i].want = want;
        players[i].times = times;
        players[i].vanishes = intros[i] == doomed;
        players[i].lock = &lock;
        players[i].played = &played;
        players[i].first_round_done = &first_round_done;
    }
    churner churn = {shared, 0, 0};
    pthread_t ids[5];
    int started = 0;
    for (int i = 0; i < 4; i++) {
        started += pthread_create(&ids[i], NULL, play_thread, &players[i]) == 0;
    }
    started += pthread_create(&ids[4], NULL, churn_thread, &churn) == 0;
    if (started != 5) {
        /* Nothing to join safely: report and give up on the process. */
        fprintf(stderr, "misuse.c: could not start the threads\n");
        exit(1);
    }
    /* Free the doomed intro while its player plays it. */
    pthread_mutex_lock(&lock);
    while (!first_round_done) {
        pthread_cond_wait(&played, &lock);
    }
    pthread_mutex_unlock(&lock);
    EXPECT(GROTTO_OK, grotto_intro_free(doomed, &e));
    for (int i = 0; i < 5; i++) {
        pthread_join(ids[i], NULL);
    }
    unsigned long wrong = churn.wrong;
    checks += churn.calls;
    for (int i = 0; i < 4; i++) {
        checks += players[i].calls;
        wrong += players[i].wrong;
    }
    if (wrong != 0) {
        fail("frames and calls from several threads", __LINE__, (grotto_status)wrong, NULL);
    }
    if (players[3].refused != 1 || players[3].calls < THREAD_TIMES) {
        fail("the freed intro is refused to its player", __LINE__,
             (grotto_status)players[3].refused, NULL);
    }
    threaded = players[0].calls + players[1].calls + players[2].calls + players[3].calls;
    EXPECT(GROTTO_OK, grotto_intro_free(shared, &e));
    EXPECT(GROTTO_OK, grotto_intro_free(second, &e));
    EXPECT(GROTTO_OK, grotto_outputs_free(o, &e));
    EXPECT(GROTTO_OK, grotto_program_free(p, &e));
}

static uint8_t *read_file(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    if (!f) {
        perror(path);
        exit(2);
    }
    uint8_t *bytes = malloc(1 << 16);
    *len = fread(bytes, 1, 1 << 16, f);
    fclose(f);
    return bytes;
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s PROGRAM.gbc SCENE.gbc\n", argv[0]);
        return 2;
    }
    size_t len, scene_len;
    uint8_t *bytes = read_file(argv[1], &len);
    uint8_t *scene = read_file(argv[2], &scene_len);
    scene_misuse(scene, scene_len, bytes, len);
    threads(scene, scene_len);
    grotto_limits limits = small_limits();
    grotto_program p = 0, q = 0;
    grotto_outputs o = 0;
    uint32_t count = 0;
    grotto_output_info info;
    size_t got = 0;
    float buffer[64];

    /* NULL where a pointer is needed: every function. */
    EXPECT(GROTTO_ERR_NULL, grotto_limits_default(NULL, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_program_load(NULL, len, NULL, &p, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_program_load(bytes, len, NULL, NULL, &e));
    EXPECT_NO_REPORT(GROTTO_ERR_NULL, grotto_program_load(bytes, len, NULL, NULL, NULL));
    EXPECT(GROTTO_ERR_DECODE, grotto_program_load(NULL, 0, NULL, &p, &e));
    EXPECT(GROTTO_OK, grotto_program_load(bytes, len, NULL, &p, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_program_output_count(p, NULL, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_program_output_info(p, 0, NULL, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_program_run(p, 1, NULL, &e));
    EXPECT_NO_REPORT(GROTTO_ERR_NULL, grotto_program_run(p, 1, NULL, NULL));
    EXPECT(GROTTO_OK, grotto_program_run(p, 2, &o, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_outputs_count(o, NULL, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_outputs_info(o, 0, NULL, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_outputs_field(o, 0, NULL, 0, NULL, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_outputs_field(o, 0, NULL, 16, &got, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_outputs_positions(o, 1, NULL, 16, &got, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_outputs_normals(o, 1, NULL, 16, NULL, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_outputs_uvs(o, 1, NULL, 16, &got, &e));
    EXPECT(GROTTO_ERR_NULL, grotto_outputs_indices(o, 1, NULL, 16, &got, &e));

    /* Counts, kinds and indices. */
    EXPECT(GROTTO_OK, grotto_program_output_count(p, &count, &e));
    if (count != 2) {
        fail("the program has 2 outputs", __LINE__, (grotto_status)count, NULL);
    }
    EXPECT(GROTTO_OK, grotto_program_output_info(p, 1, &info, &e));
    if (info.kind != GROTTO_KIND_MESH || info.triangles == 0) {
        fail("output 1 is a mesh with a triangle bound", __LINE__, (grotto_status)info.kind, NULL);
    }
    EXPECT(GROTTO_ERR_INDEX, grotto_program_output_info(p, 2, &info, &e));
    EXPECT(GROTTO_ERR_INDEX, grotto_program_output_info(p, UINT32_MAX, &info, &e));
    EXPECT(GROTTO_OK, grotto_outputs_count(o, &count, &e));
    EXPECT(GROTTO_OK, grotto_outputs_info(o, 0, &info, &e));
    if (info.kind != GROTTO_KIND_FIELD || info.values == 0) {
        fail("output 0 is a field", __LINE__, (grotto_status)info.kind, NULL);
    }
    EXPECT(GROTTO_ERR_INDEX, grotto_outputs_info(o, 2, &info, &e));
    EXPECT(GROTTO_ERR_INDEX, grotto_outputs_field(o, 7, buffer, 64, &got, &e));
    EXPECT(GROTTO_ERR_INDEX, grotto_outputs_indices(o, UINT32_MAX, NULL, 0, &got, &e));
    EXPECT(GROTTO_ERR_KIND, grotto_outputs_field(o, 1, NULL, 0, &got, &e));
    EXPECT(GROTTO_ERR_KIND, grotto_outputs_positions(o, 0, NULL, 0, &got, &e));
    EXPECT(GROTTO_ERR_KIND, grotto_outputs_indices(o, 0, NULL, 0, &got, &e));

    /* Buffers: a size query, one too small (nothing written), one exact. */
    EXPECT(GROTTO_OK, grotto_outputs_field(o, 0, NULL, 0, &got, &e));
    if (got != info.values) {
        fail("the size query gives info.values", __LINE__, (grotto_status)got, NULL);
    }
    for (int i = 0; i < 64; i++) {
        buffer[i] = -7.0f;
    }
    EXPECT(GROTTO_ERR_BUFFER, grotto_outputs_field(o, 0, buffer, 63, &got, &e));
    for (int i = 0; i < 64; i++) {
        if (buffer[i] != -7.0f) {
            fail("a buffer too small is left alone", __LINE__, i, NULL);
            break;
        }
    }
    float *field = malloc(info.values * sizeof *field);
    EXPECT(GROTTO_OK, grotto_outputs_field(o, 0, field, info.values, &got, &e));
    EXPECT_NO_REPORT(GROTTO_OK, grotto_outputs_field(o, 0, field, info.values, NULL, NULL));
    free(field);
    EXPECT(GROTTO_OK, grotto_outputs_info(o, 1, &info, &e));
    size_t floats = 3 * info.vertices, indices = 3 * info.triangles;
    float *xyz = malloc((floats + 1) * sizeof *xyz);
    uint32_t *tris = malloc((indices + 1) * sizeof *tris);
    EXPECT(GROTTO_OK, grotto_outputs_positions(o, 1, xyz, floats, &got, &e));
    EXPECT(GROTTO_OK, grotto_outputs_normals(o, 1, xyz, floats, &got, &e));
    EXPECT(GROTTO_OK, grotto_outputs_uvs(o, 1, xyz, floats, &got, &e));
    EXPECT(GROTTO_OK, grotto_outputs_indices(o, 1, tris, indices, &got, &e));
    EXPECT(GROTTO_ERR_BUFFER, grotto_outputs_indices(o, 1, tris, indices - 1, &got, &e));
    for (size_t i = 0; i < indices; i++) {
        if (tris[i] >= info.vertices) {
            fail("indices name vertices", __LINE__, (grotto_status)tris[i], NULL);
            break;
        }
    }
    free(xyz);
    free(tris);

    /* Arguments out of range. */
    grotto_outputs o2 = 99;
    EXPECT(GROTTO_ERR_ARGUMENT, grotto_program_run(p, 0, &o2, &e));
    if (o2 != 0) {
        fail("a failed run sets its handle to 0", __LINE__, 0, NULL);
    }
    EXPECT(GROTTO_ERR_ARGUMENT, grotto_program_run(p, GROTTO_MAX_THREADS + 1, &o2, &e));
    EXPECT(GROTTO_ERR_ARGUMENT, grotto_program_run(p, UINT32_MAX, &o2, &e));

    /* Handles: of the other type, made up, freed twice, used after free. */
    EXPECT(GROTTO_ERR_HANDLE, grotto_outputs_count((grotto_outputs)p, &count, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_outputs_free((grotto_outputs)p, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_program_run((grotto_program)o, 1, &o2, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_program_free((grotto_program)o, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_program_free(0, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_outputs_free(0, &e));
    for (int i = 0; i < 1000; i++) {
        uint64_t h = next();
        if (h != p && h != o) {
            EXPECT(GROTTO_ERR_HANDLE, grotto_program_output_count(h, &count, &e));
            EXPECT(GROTTO_ERR_HANDLE, grotto_outputs_field(h, 0, NULL, 0, &got, &e));
        }
    }
    EXPECT(GROTTO_OK, grotto_program_load(bytes, len, &limits, &q, &e));
    EXPECT(GROTTO_OK, grotto_outputs_free(o, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_outputs_free(o, &e));
    EXPECT_NO_REPORT(GROTTO_ERR_HANDLE, grotto_outputs_free(o, NULL));
    EXPECT(GROTTO_ERR_HANDLE, grotto_outputs_info(o, 0, &info, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_outputs_field(o, 0, NULL, 0, &got, &e));
    EXPECT(GROTTO_OK, grotto_program_free(p, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_program_free(p, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_program_run(p, 1, &o, &e));
    /* A new program reuses the slot under a new generation: the old handle stays dead. */
    EXPECT(GROTTO_OK, grotto_program_load(bytes, len, NULL, &p, &e));
    EXPECT(GROTTO_OK, grotto_program_output_count(q, &count, &e));
    EXPECT(GROTTO_OK, grotto_program_free(q, &e));
    EXPECT(GROTTO_ERR_HANDLE, grotto_program_output_count(q, &count, &e));
    EXPECT(GROTTO_OK, grotto_program_free(p, &e));

    /* Limits the program does not fit. */
    grotto_limits tight = limits;
    tight.max_width = 1;
    EXPECT(GROTTO_ERR_INVALID, grotto_program_load(bytes, len, &tight, &p, &e));
    tight = limits;
    tight.max_program_bytes = 3;
    EXPECT(GROTTO_ERR_INVALID, grotto_program_load(bytes, len, &tight, &p, &e));
    memset(&tight, 0, sizeof tight);
    EXPECT(GROTTO_ERR_INVALID, grotto_program_load(bytes, len, &tight, &p, &e));
    memset(&tight, 0xFF, sizeof tight);
    load_anything(bytes, len, &tight);

    /* Every strict prefix of the program is refused, with an offset inside the prefix. */
    for (size_t n = 0; n < len; n++) {
        grotto_error e;
        grotto_status s = grotto_program_load(bytes, n, &limits, &p, &e);
        checks++;
        if ((s != GROTTO_ERR_DECODE && s != GROTTO_ERR_INVALID) || !report_ok(s, &e) ||
            e.offset > n || p != 0) {
            fail("a truncated program is refused", __LINE__, s, &e);
        }
    }

    /* Every byte changed to several values: whatever loads also runs. */
    uint8_t *mutated = malloc(len);
    for (size_t i = 0; i < len; i++) {
        for (int k = 0; k < 6; k++) {
            memcpy(mutated, bytes, len);
            mutated[i] = k < 4 ? (uint8_t)(bytes[i] ^ (1u << (next() % 8))) : (uint8_t)next();
            load_anything(mutated, len, &limits);
        }
    }
    free(mutated);

    /* The same for the scene program: whatever loads also runs, and whatever runs plays. */
    mutated = malloc(scene_len);
    for (size_t i = 0; i < scene_len; i++) {
        for (int k = 0; k < 3; k++) {
            memcpy(mutated, scene, scene_len);
            mutated[i] = k < 2 ? (uint8_t)(scene[i] ^ (1u << (next() % 8))) : (uint8_t)next();
            load_anything(mutated, scene_len, &limits);
        }
    }
    free(mutated);
    for (size_t n = 0; n < scene_len; n++) {
        grotto_error e;
        grotto_status s = grotto_program_load(scene, n, &limits, &p, &e);
        checks++;
        if ((s != GROTTO_ERR_DECODE && s != GROTTO_ERR_INVALID) || !report_ok(s, &e) ||
            e.offset > n || p != 0) {
            fail("a truncated scene program is refused", __LINE__, s, &e);
        }
    }

    /* Random bytes, with and without a valid header. */
    uint8_t random[80];
    for (int i = 0; i < 20000; i++) {
        size_t n = next() % sizeof random;
        for (size_t j = 0; j < n; j++) {
            random[j] = (uint8_t)next();
        }
        if (i % 2 && n >= 5) {
            memcpy(random, "GRT\x01", 4);
            random[4] = (uint8_t)(next() % 3);
        }
        load_anything(random, n, &limits);
    }

    free(bytes);
    free(scene);
    printf("misuse: %lu calls checked, %lu failed, %lu frames played on threads, %lu random "
           "intros played\n",
           checks, failures, threaded, played);
    return failures == 0 ? 0 : 1;
}
