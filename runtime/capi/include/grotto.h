/* grotto.h: the C interface to the Grotto runtime (crate grotto-capi).
 *
 * Load a program (bytecode, e.g. from a header written by `grotto export-c`), run it, read its
 * outputs; play a scene program: ask what is on screen at any time (the frame API, below the
 * content API). Link libgrotto_capi.a (with -lpthread -ldl -lm on Linux) or the shared library.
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
 *   handle of another type is refused (GROTTO_ERR_HANDLE), so freeing twice is an error,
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
#define GROTTO_ERR_INDEX 3        /* an index past the last output (resource, material) */
#define GROTTO_ERR_KIND 4         /* the output is not of the kind asked for */
#define GROTTO_ERR_BUFFER 5       /* the buffer is too small: nothing copied, *len = size needed */
#define GROTTO_ERR_ARGUMENT 6     /* an argument out of range (threads, a NaN time, an aspect) */
#define GROTTO_ERR_DECODE 7       /* not valid bytecode; the offset names the first bad byte */
#define GROTTO_ERR_INVALID 8      /* decodes, but fails validation (types, stack, slots, limits) */
#define GROTTO_ERR_NOT_COMPILED 9 /* uses an operator this build of the runtime leaves out */
#define GROTTO_ERR_MEMORY 10      /* out of memory */
#define GROTTO_ERR_RUN 11         /* the run stopped: a mesh exceeded its triangle limit */
#define GROTTO_ERR_NO_SCENE 12    /* the outputs have no timeline or scene to play */
#define GROTTO_ERR_MISMATCH 13    /* a frame filled by an intro it was not made for */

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

/* ---------------------------------------------------------------------------------------------
 * The frame API: play a scene program.
 *
 *     grotto_intro intro;
 *     grotto_frame frame;
 *     grotto_intro_new(outputs, &intro, &e);   (the outputs' timeline; they may be freed now)
 *     grotto_frame_new(intro, &frame, &e);
 *     for (each video frame) {
 *         grotto_intro_frame(intro, seconds, frame, &e);   (a pure function of the time)
 *         grotto_frame_desc d;
 *         grotto_frame_describe(frame, &d, &e);           (camera, fog, fade, list lengths)
 *         grotto_frame_objects(frame, objects, capacity, &n, &e);
 *         ... draw, then stop once d.ended ...
 *     }
 *     grotto_frame_free(frame, NULL);
 *     grotto_intro_free(intro, NULL);
 *
 * A frame names the intro's resources (meshes, textures, cube maps) and materials by id: read
 * each once at start-up (grotto_intro_resource_..., grotto_intro_material) and upload it. Ids run
 * from 0 to the counts of grotto_intro_describe; GROTTO_NONE names nothing. Lists are copied out
 * by the same buffer rules as the copy functions above. Matrices are 16 floats, column-major,
 * right-handed (view space looks down -z).
 * ------------------------------------------------------------------------------------------- */

typedef uint64_t grotto_intro; /* a scene program's outputs, ready to play */
typedef uint64_t grotto_frame; /* what is on screen at one moment, reused from call to call */

#define GROTTO_NONE 0xFFFFFFFFu /* an id that names nothing: no resource, scene or capture */

/* grotto_material.kind */
#define GROTTO_MATERIAL_TRIPLANAR 1u
#define GROTTO_MATERIAL_CAVE 2u
#define GROTTO_MATERIAL_TERRAIN 3u
#define GROTTO_MATERIAL_WATER 4u

/* grotto_water.reflection */
#define GROTTO_REFLECTION_SKY 1u     /* the scene's sky (its fog colour without one) */
#define GROTTO_REFLECTION_CUBE 2u    /* the cube map resource reflection_cube */
#define GROTTO_REFLECTION_CAPTURE 3u /* the scene captured around the frame's capture_centre */

/* grotto_particle_batch.facing and .blend */
#define GROTTO_FACING_CAMERA 1u   /* quads face the camera */
#define GROTTO_FACING_FIXED 2u    /* quads face along each particle's normal */
#define GROTTO_BLEND_ALPHA 1u     /* over the scene by alpha, far to near */
#define GROTTO_BLEND_ADDITIVE 2u  /* added to the scene */

/* An intro as a whole. */
typedef struct grotto_intro_desc {
    float duration;    /* seconds, the first scene's start to the last one's end */
    float bpm;         /* beats per minute, 0 for no tempo */
    float music_start; /* seconds into the timeline where music would start */
    uint32_t scenes;
    uint32_t resources; /* resource ids are 0 .. resources - 1 */
    uint32_t materials; /* material ids are 0 .. materials - 1 */
    uint32_t font;      /* the font atlas (a grey 2D field resource), or GROTTO_NONE */
} grotto_intro_desc;

/* Where one scene plays. */
typedef struct grotto_scene_span {
    float start; /* seconds from the timeline's start */
    float duration;
} grotto_scene_span;

/* One textured surface, applied triplanar. */
typedef struct grotto_surface {
    uint32_t albedo;  /* a 2D field resource, or GROTTO_NONE for the plain colour */
    uint32_t normal;  /* a 2D normal map resource (n/2 + 1/2), or GROTTO_NONE */
    float colour[4];  /* multiplies the albedo: linear RGB, opacity */
    float scale;      /* texture repeats per world unit */
    float bump;
    float specular;
    float sharpness;  /* the triplanar blend exponent */
} grotto_surface;

/* The cave material. */
typedef struct grotto_cave {
    grotto_surface ceiling; /* faces whose normal points down */
    grotto_surface floor;   /* faces whose normal points up */
    grotto_surface wall;
    uint32_t layers;        /* a 1D field read along world y, or GROTTO_NONE */
    float layers_strength;
    float layers_scale;
    uint32_t caustics;      /* a 3D field, third axis time (grotto_object.phase[0]), or NONE */
    float caustics_strength;
    float caustics_scale;
    uint32_t moisture;      /* a 3D field over the cave's volume, or GROTTO_NONE */
    float moisture_strength;
    float flat;             /* normal y beyond which a face counts as floor or ceiling */
} grotto_cave;

/* Terrain colouring: two 1D RGBA gradient resources read by altitude, blended by steepness. */
typedef struct grotto_terrain {
    uint32_t altitude;
    uint32_t steep;
    float low;             /* object-space heights where the gradients start and end */
    float high;
    float steep_from;      /* steepness 1 - |n.y| where the steep colour starts, and is full */
    float steep_to;
    uint32_t has_detail;   /* 1 if detail is a rock detail surface, else 0 */
    grotto_surface detail;
} grotto_terrain;

/* Water. */
typedef struct grotto_water {
    uint32_t ripples;         /* a 3D field, third axis time (grotto_object.phase[1]), or NONE */
    uint32_t reflection;      /* GROTTO_REFLECTION_SKY, _CUBE or _CAPTURE */
    uint32_t reflection_cube; /* the cube map resource for GROTTO_REFLECTION_CUBE, else NONE */
    float colour[4];
    float reflectivity;       /* share reflected looking straight down (more at grazing angles) */
    float ripple_scale;
    float ripple_strength;
} grotto_water;

/* A material: its kind, and the member of that kind (the others are empty: ids GROTTO_NONE,
 * numbers 0). No union, so every byte is defined. */
typedef struct grotto_material {
    uint32_t kind; /* GROTTO_MATERIAL_TRIPLANAR, _CAVE, _TERRAIN or _WATER */
    grotto_surface triplanar;
    grotto_cave cave;
    grotto_terrain terrain;
    grotto_water water;
} grotto_material;

/* The scalar part of a frame. */
typedef struct grotto_frame_desc {
    float time;               /* seconds, clamped to [0, duration] */
    float beat;               /* beats since the music's start, 0 without a tempo */
    uint32_t scene;           /* the scene on screen, or GROTTO_NONE */
    float scene_time;         /* seconds from that scene's start */
    float fade;               /* opacity of a black quad over the picture: 0 none, 1 black */
    uint32_t ended;           /* 1 once the timeline has ended (its last moment is held) */
    float camera_position[3];
    float camera_forward[3];  /* unit vector the camera looks along */
    float camera_up[3];       /* roughly up */
    float fov_y;              /* vertical field of view, radians */
    float z_near;             /* clipping distances (near and far are macros on Windows) */
    float z_far;
    float view_matrix[16];    /* world to view */
    uint32_t sky;             /* a cube map resource behind everything, or GROTTO_NONE */
    float background[3];      /* linear RGB behind everything without a sky */
    float light_direction[3]; /* unit vector toward the sun */
    float light_colour[3];
    float ambient_colour[3];
    float fog_colour[3];
    float fog_density;        /* at height y: fog_density * exp(-fog_falloff * (y - fog_base)) */
    float fog_falloff;
    float fog_base;
    uint32_t capture;         /* key of the scene capture water reflects, or GROTTO_NONE */
    float capture_centre[3];  /* where to capture it (a cube map of 90-degree faces) */
    uint32_t objects;         /* the lengths of the frame's lists */
    uint32_t moving_meshes;
    uint32_t vertices;
    uint32_t particle_batches;
    uint32_t particles;
    uint32_t texture_updates;
    uint32_t glyphs;
} grotto_frame_desc;

/* One mesh to draw. */
typedef struct grotto_object {
    uint32_t mesh;     /* a mesh resource */
    uint32_t material;
    float model[16];   /* object to world */
    float phase[2];    /* [0, 1) through the material's animated 3D textures (caustics, ripples) */
} grotto_object;

/* A mesh whose vertices move: the triangles of mesh resource `topology`, with the frame's
 * vertices first .. first + count - 1 (world space, in the order of that mesh's positions). */
typedef struct grotto_moving_mesh {
    uint32_t topology;
    uint32_t material;
    uint32_t first;
    uint32_t count;
} grotto_moving_mesh;

/* One vertex of a moving mesh. */
typedef struct grotto_vertex {
    float position[3];
    float normal[3];
    float uv[2];
} grotto_vertex;

/* Particles drawn alike: the frame's particles first .. first + count - 1. */
typedef struct grotto_particle_batch {
    uint32_t texture; /* a 2D field resource, or GROTTO_NONE for a soft round dot */
    uint32_t facing;  /* GROTTO_FACING_CAMERA or GROTTO_FACING_FIXED */
    uint32_t blend;   /* GROTTO_BLEND_ALPHA or GROTTO_BLEND_ADDITIVE */
    uint32_t first;
    uint32_t count;
} grotto_particle_batch;

/* One particle's quad. */
typedef struct grotto_particle {
    float position[3]; /* centre, world space */
    float size;        /* edge length, world units */
    float colour[4];   /* linear RGB and opacity, multiplying the texture */
    float normal[3];   /* the quad's normal, for GROTTO_FACING_FIXED */
    float angle;       /* rotation about the normal (or the view direction), radians */
} grotto_particle;

/* A texture whose data changed: re-read resource `resource` when `version` changes. */
typedef struct grotto_texture_update {
    uint32_t resource;
    uint32_t reserved; /* 0 */
    uint64_t version;
} grotto_texture_update;

/* One caption glyph: a quad at anchor * (width, height) + corner * height pixels, textured with
 * the font atlas (grotto_intro_desc.font) between uv_min and uv_max (v down). */
typedef struct grotto_glyph {
    float anchor[2]; /* normalised screen position, x right, y down */
    float min[2];    /* top-left corner, in screen heights from the anchor */
    float max[2];    /* bottom-right corner */
    float uv_min[2];
    float uv_max[2];
    float colour[4]; /* linear RGB and opacity */
} grotto_glyph;

/* Makes an intro of a run's outputs: the first timeline, or else the first scene list played on
 * its own (GROTTO_ERR_NO_SCENE if there is neither). It keeps what it needs: the outputs may be
 * freed afterwards. */
grotto_status grotto_intro_new(grotto_outputs outputs, grotto_intro *intro, grotto_error *error);

/* Frees an intro. Its frames stay readable, but can no longer be filled. */
grotto_status grotto_intro_free(grotto_intro intro, grotto_error *error);

/* The intro's duration, tempo, numbers of scenes, resources and materials, and its font. */
grotto_status grotto_intro_describe(grotto_intro intro, grotto_intro_desc *desc,
                                    grotto_error *error);

/* Copies where each scene plays; capacity and *len count spans. */
grotto_status grotto_intro_scenes(grotto_intro intro, grotto_scene_span *data, size_t capacity,
                                  size_t *len, grotto_error *error);

/* The kind and shape of resource `id`, as grotto_outputs_info gives an output's. */
grotto_status grotto_intro_resource_info(grotto_intro intro, uint32_t id, grotto_output_info *info,
                                         grotto_error *error);

/* A resource's data, as the copy functions above copy an output's. */
grotto_status grotto_intro_resource_field(grotto_intro intro, uint32_t id, float *data,
                                          size_t capacity, size_t *len, grotto_error *error);
grotto_status grotto_intro_resource_positions(grotto_intro intro, uint32_t id, float *data,
                                              size_t capacity, size_t *len, grotto_error *error);
grotto_status grotto_intro_resource_normals(grotto_intro intro, uint32_t id, float *data,
                                            size_t capacity, size_t *len, grotto_error *error);
grotto_status grotto_intro_resource_uvs(grotto_intro intro, uint32_t id, float *data,
                                        size_t capacity, size_t *len, grotto_error *error);
grotto_status grotto_intro_resource_indices(grotto_intro intro, uint32_t id, uint32_t *data,
                                            size_t capacity, size_t *len, grotto_error *error);

/* Material `id`. */
grotto_status grotto_intro_material(grotto_intro intro, uint32_t id, grotto_material *material,
                                    grotto_error *error);

/* Makes a frame for the intro, holding its frame at t = 0. */
grotto_status grotto_frame_new(grotto_intro intro, grotto_frame *frame, grotto_error *error);

/* Frees a frame. */
grotto_status grotto_frame_free(grotto_frame frame, grotto_error *error);

/* Fills `frame` (made for this intro, else GROTTO_ERR_MISMATCH) with what is on screen `t`
 * seconds from the start, reusing its memory. The answer depends on t alone. t is clamped to
 * [0, duration]: -INFINITY is the start, INFINITY the held end; NaN is refused
 * (GROTTO_ERR_ARGUMENT) and leaves the frame as it was. */
grotto_status grotto_intro_frame(grotto_intro intro, float t, grotto_frame frame,
                                 grotto_error *error);

/* The scalar part of the frame. */
grotto_status grotto_frame_describe(grotto_frame frame, grotto_frame_desc *desc,
                                    grotto_error *error);

/* The camera's projection for a target of `aspect` = width / height (finite and positive):
 * 16 floats into `matrix`, depth 0 at the near plane to 1 at the far one (wgpu, Vulkan, D3D). */
grotto_status grotto_frame_projection(grotto_frame frame, float aspect, float *matrix,
                                      grotto_error *error);

/* The frame's lists; capacity and *len count elements of each list's type. */
grotto_status grotto_frame_objects(grotto_frame frame, grotto_object *data, size_t capacity,
                                   size_t *len, grotto_error *error);
grotto_status grotto_frame_moving_meshes(grotto_frame frame, grotto_moving_mesh *data,
                                         size_t capacity, size_t *len, grotto_error *error);
grotto_status grotto_frame_vertices(grotto_frame frame, grotto_vertex *data, size_t capacity,
                                    size_t *len, grotto_error *error);
grotto_status grotto_frame_particle_batches(grotto_frame frame, grotto_particle_batch *data,
                                            size_t capacity, size_t *len, grotto_error *error);
grotto_status grotto_frame_particles(grotto_frame frame, grotto_particle *data, size_t capacity,
                                     size_t *len, grotto_error *error);
grotto_status grotto_frame_texture_updates(grotto_frame frame, grotto_texture_update *data,
                                           size_t capacity, size_t *len, grotto_error *error);
grotto_status grotto_frame_glyphs(grotto_frame frame, grotto_glyph *data, size_t capacity,
                                  size_t *len, grotto_error *error);

#ifdef __cplusplus
}
#endif

#endif /* GROTTO_H */
