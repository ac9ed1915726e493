/* grotto.h: the C interface to the Grotto runtime (crate grotto-capi).
 *
 * Load a program (bytecode, e.g. from a header written by `grotto export-c`), run it, read its
 * outputs. Link libgrotto_capi.a (with -lpthread -ldl -lm on Linux) or the shared library.
 *
 *     grotto_program p;
 *     grotto_outputs o;
 *     grotto_error e;
 *     if (grotto_program_load(bytes, size, NULL, &p, &e) != GROTTO_OK) { puts(e.message); ... }
 *     if (grotto_program_run(p, 4, &o, &e) != GROTTO_OK) { ... }
 *     size_t n;
 *     grotto_outputs_field(o, 0, NULL, 0, &n, NULL);   (size query)
 *     float *samples = malloc(n * sizeof *samples);
 *     grotto_outputs_field(o, 0, samples, n, &n, &e);
 *     grotto_outputs_free(o, NULL);
 *     grotto_program_free(p, NULL);
 *
 * Rules, for every function:
 * - It returns GROTTO_OK (0) or a GROTTO_ERR_ code, and when `error` is not NULL fills it: the
 *   code, the byte offset in the program the error concerns (GROTTO_NO_OFFSET if none) and a
 *   NUL-terminated one-line message ("grotto_program_load: byte 12: unknown opcode 0x7f").
 * - Pointers it must use may not be NULL (GROTTO_ERR_NULL); other pointers it writes through
 *   may be NULL. A non-NULL pointer must point at as much memory as the call says: that is
 *   the one thing the library cannot check.
 * - Handles are numbers, never pointers: 0, a freed handle, a copy of a freed handle or a
 *   handle of the other type is refused (GROTTO_ERR_HANDLE), so freeing twice is an error,
 *   not a crash. Out-pointers for handles are set to 0 on failure.
 * - Results are the same bits on any thread count and any machine.
 * - Functions may be called from several threads at once.
 * The header is checked against the library by the crate's tests (tests/header.rs).
 */
#ifndef GROTTO_H
#define GROTTO_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes. */
typedef int32_t grotto_status;
#define GROTTO_OK 0
#define GROTTO_ERR_NULL 1         /* a pointer that must not be NULL is NULL */
#define GROTTO_ERR_HANDLE 2       /* not a live handle (freed, never made, or the other type) */
#define GROTTO_ERR_INDEX 3        /* an output index past the last output */
#define GROTTO_ERR_KIND 4         /* the output is not of the kind asked for */
#define GROTTO_ERR_BUFFER 5       /* the buffer is too small: nothing copied, *len = size needed */
#define GROTTO_ERR_ARGUMENT 6     /* an argument out of range (threads 0 or > GROTTO_MAX_THREADS) */
#define GROTTO_ERR_DECODE 7       /* not valid bytecode; the offset names the first bad byte */
#define GROTTO_ERR_INVALID 8      /* decodes, but fails validation (types, stack, slots, limits) */
#define GROTTO_ERR_NOT_COMPILED 9 /* uses an operator this build of the runtime leaves out */
#define GROTTO_ERR_MEMORY 10      /* out of memory */
#define GROTTO_ERR_RUN 11         /* the run stopped: a mesh exceeded its triangle limit */

#define GROTTO_NO_OFFSET 0xFFFFFFFFu /* grotto_error.offset of an error about no program byte */
#define GROTTO_MAX_THREADS 256u
#define GROTTO_MESSAGE_BYTES 256

/* Output kinds (grotto_output_info.kind). */
#define GROTTO_KIND_FIELD 1u /* a 1D, 2D or 3D field of 1 to 4 float channels */
#define GROTTO_KIND_CUBE 2u  /* a cube map: six square faces +X -X +Y -Y +Z -Z, as face x face x 6 */
#define GROTTO_KIND_MESH 3u  /* an indexed triangle mesh */
#define GROTTO_KIND_SCENE 4u /* a scene part (material, objects, camera, captions, scenes, timeline) */

/* Handles. 0 is never a handle. */
typedef uint64_t grotto_program; /* a loaded, validated program */
typedef uint64_t grotto_outputs; /* the outputs of one run */

/* What went wrong. */
typedef struct grotto_error {
    grotto_status code;                 /* the status the function returned */
    uint32_t offset;                    /* byte offset in the program, or GROTTO_NO_OFFSET */
    char message[GROTTO_MESSAGE_BYTES]; /* UTF-8, NUL-terminated; empty on success */
} grotto_error;

/* Resource limits a program must fit before it runs (grotto_limits_default: generous ones). */
typedef struct grotto_limits {
    uint64_t max_bytes;         /* peak bytes of all live values plus an operator's scratch */
    uint64_t max_fuel;          /* total work: output samples x work per sample, summed */
    uint32_t max_width;
    uint32_t max_height;
    uint32_t max_depth;
    uint32_t max_stack;
    uint32_t max_slots;         /* at most 256 */
    uint32_t max_outputs;
    uint32_t max_triangles;     /* per mesh */
    uint32_t max_program_bytes;
} grotto_limits;

/* An output's kind and shape. */
typedef struct grotto_output_info {
    uint32_t kind;      /* GROTTO_KIND_FIELD, GROTTO_KIND_CUBE, GROTTO_KIND_MESH or GROTTO_KIND_SCENE */
    uint32_t dims;      /* fields: 1, 2 or 3; cube maps: 3; meshes: 0 */
    uint32_t size[3];   /* samples along x, y, z (1 past dims); cube maps: face, face, 6 */
    uint32_t channels;  /* fields and cube maps: 1 to 4, interleaved; meshes: 0 */
    uint64_t values;    /* floats of grotto_outputs_field: size[0]*size[1]*size[2]*channels */
    uint64_t vertices;  /* meshes: vertices (before running: the most there may be) */
    uint64_t triangles; /* meshes: triangles (before running: the most there may be) */
    uint64_t uvs;       /* meshes: vertices with a UV, 0 or all (before running: the most) */
} grotto_output_info;

/* Fills *limits with the default limits. */
grotto_status grotto_limits_default(grotto_limits *limits, grotto_error *error);

/* Decodes and validates `len` bytes against `limits` (NULL: the defaults); nothing is allocated
 * for the outputs yet. `bytes` may be NULL only if `len` is 0. */
grotto_status grotto_program_load(const uint8_t *bytes, size_t len, const grotto_limits *limits,
                                  grotto_program *program, grotto_error *error);

/* Frees a program; outputs of earlier runs stay valid. */
grotto_status grotto_program_free(grotto_program program, grotto_error *error);

/* The number of outputs the program makes. */
grotto_status grotto_program_output_count(grotto_program program, uint32_t *count,
                                          grotto_error *error);

/* The kind and shape output `index` will have (meshes: the most vertices and triangles). */
grotto_status grotto_program_output_info(grotto_program program, uint32_t index,
                                         grotto_output_info *info, grotto_error *error);

/* Runs the program on `threads` threads (1 to GROTTO_MAX_THREADS). */
grotto_status grotto_program_run(grotto_program program, uint32_t threads,
                                 grotto_outputs *outputs, grotto_error *error);

/* Frees the outputs of a run. */
grotto_status grotto_outputs_free(grotto_outputs outputs, grotto_error *error);

/* The number of outputs of a run. */
grotto_status grotto_outputs_count(grotto_outputs outputs, uint32_t *count, grotto_error *error);

/* The kind and shape of output `index` (meshes: their actual counts). */
grotto_status grotto_outputs_info(grotto_outputs outputs, uint32_t index, grotto_output_info *info,
                                  grotto_error *error);

/* The copy functions: copy one array of output `index` into `data`, which has room for
 * `capacity` elements (floats, or uint32_t for indices), and store its length in elements in
 * *len. With data NULL and capacity 0 they only store the length (len must not be NULL then).
 * A buffer too small: GROTTO_ERR_BUFFER, nothing copied. An output of the other kind:
 * GROTTO_ERR_KIND. */

/* A field's or cube map's samples: info.values floats, channels interleaved, x fastest, then y,
 * then z (a cube map's faces in the order +X -X +Y -Y +Z -Z). */
grotto_status grotto_outputs_field(grotto_outputs outputs, uint32_t index, float *data,
                                   size_t capacity, size_t *len, grotto_error *error);

/* A mesh's vertex positions: x, y, z per vertex. */
grotto_status grotto_outputs_positions(grotto_outputs outputs, uint32_t index, float *data,
                                       size_t capacity, size_t *len, grotto_error *error);

/* A mesh's unit normals: x, y, z per vertex. */
grotto_status grotto_outputs_normals(grotto_outputs outputs, uint32_t index, float *data,
                                     size_t capacity, size_t *len, grotto_error *error);

/* A mesh's texture coordinates: u, v per vertex (none if the mesh has no UVs). */
grotto_status grotto_outputs_uvs(grotto_outputs outputs, uint32_t index, float *data,
                                 size_t capacity, size_t *len, grotto_error *error);

/* A mesh's triangles: three vertex indices each, counter-clockwise seen from outside. */
grotto_status grotto_outputs_indices(grotto_outputs outputs, uint32_t index, uint32_t *data,
                                     size_t capacity, size_t *len, grotto_error *error);

#ifdef __cplusplus
}
#endif

#endif /* GROTTO_H */
