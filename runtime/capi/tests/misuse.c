/* misuse.c: the C interface under every misuse C can express. Built and run by tests/c.rs,
 * under AddressSanitizer (and LeakSanitizer) where the compiler has it.
 *
 * Usage: misuse PROGRAM.gbc, where the program has a 2D field as output 0 and a mesh as
 * output 1. Every call must return the status it is expected to (most of them an error), fill
 * the error report consistently, and never crash; the process exits 0 only if all did.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grotto.h"

static unsigned long checks, failures;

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

static int known(grotto_status s) { return s >= GROTTO_OK && s <= GROTTO_ERR_RUN; }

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

/* Loads `bytes`; if the program validates, runs it, reads every output and frees it all. Any
 * status is fine as long as it is a known one with a consistent report. */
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
            if (i < n && info.kind != GROTTO_KIND_MESH) {
                EXPECT(GROTTO_OK, grotto_outputs_field(o, i, NULL, 0, &got, &e));
            } else if (i < n) {
                EXPECT(GROTTO_OK, grotto_outputs_indices(o, i, NULL, 0, &got, &e));
            }
        }
        EXPECT(GROTTO_OK, grotto_outputs_free(o, &e));
    }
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
    if (argc != 2) {
        fprintf(stderr, "usage: %s PROGRAM.gbc\n", argv[0]);
        return 2;
    }
    size_t len;
    uint8_t *bytes = read_file(argv[1], &len);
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
    printf("misuse: %lu calls checked, %lu failed\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
