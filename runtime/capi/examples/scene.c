/* scene.c: what an intro written in C does with a scene program — runs it once at start-up,
 * reads the resources and materials a renderer would upload, then asks what is on screen at
 * each moment through the frame API (grotto.h).
 *
 * It embeds the program as a header from `grotto export-c PROGRAM.gbc -o program.h --name
 * program` (examples/scene.json is a tiny scene project to make one from) and prints, as
 * `key=value` lines, the intro, its scenes, resources and materials, then one `frame` line per
 * time given (and an `object` line per object). Floats are printed as the 8 hex digits of their
 * bits, so a test can compare them with `grotto frame --json` exactly; `checksum` is the frame's
 * FNV-1a digest computed here from the copied-out data, in the order `grotto frame --json`'s
 * `checksum` hashes the frame, and `positions` its `positions_checksum`.
 *
 * Build:
 *     grotto compile runtime/capi/examples/scene.json -o scene.gbc
 *     grotto export-c scene.gbc -o program.h --name program
 *     cc -std=c99 -O2 -I runtime/capi/include -I . runtime/capi/examples/scene.c \
 *        target/release/libgrotto_capi.a -lpthread -ldl -lm -o scene
 * Run:  ./scene THREADS T1 [T2 ...]      (times in seconds, e.g. ./scene 4 0 1.5 6)
 * Exit status: 0 printed; 1 bad arguments or out of memory; 2 the program was refused; 3 the
 * run failed; 4 the program has no timeline or scene; 5 a frame API call failed.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grotto.h"
#include "program.h"

/* --- FNV-1a, as the runtime's digests: words little-endian, floats by their bits. ---------- */

typedef struct fnv {
    uint64_t h;
} fnv;

static fnv fnv_new(void) {
    fnv f = {0xcbf29ce484222325u};
    return f;
}

static void fnv_byte(fnv *f, uint8_t b) {
    f->h ^= b;
    f->h *= 0x00000100000001b3u;
}

static void fnv_u32(fnv *f, uint32_t v) {
    for (int i = 0; i < 4; i++) {
        fnv_byte(f, (uint8_t)(v >> (8 * i)));
    }
}

static void fnv_u64(fnv *f, uint64_t v) {
    for (int i = 0; i < 8; i++) {
        fnv_byte(f, (uint8_t)(v >> (8 * i)));
    }
}

static uint32_t bits(float v) {
    uint32_t b;
    memcpy(&b, &v, sizeof b);
    return b;
}

static void fnv_f32(fnv *f, float v) { fnv_u32(f, bits(v)); }

/* A list of floats: its length, then each one. */
static void fnv_floats(fnv *f, const float *v, size_t n) {
    fnv_u64(f, n);
    for (size_t i = 0; i < n; i++) {
        fnv_f32(f, v[i]);
    }
}

/* --- Errors. --------------------------------------------------------------------------------- */

static int failed(const grotto_error *e) {
    fprintf(stderr, "scene: %s (code %d)\n", e->message, (int)e->code);
    return 5;
}

/* Allocates room for n elements of `size` bytes (at least one, so malloc never sees 0). */
static void *room(size_t n, size_t size) { return malloc((n ? n : 1) * size); }

/* --- What a renderer uploads once. ------------------------------------------------------------ */

/* Prints resource `id`'s kind, shape and a digest of its data (the words of its arrays). */
static int print_resource(grotto_intro intro, uint32_t id) {
    grotto_error e;
    grotto_output_info info;
    if (grotto_intro_resource_info(intro, id, &info, &e) != GROTTO_OK) {
        return failed(&e);
    }
    fnv sum = fnv_new();
    size_t len = 0;
    if (info.kind == GROTTO_KIND_MESH) {
        grotto_status (*const arrays[3])(grotto_intro, uint32_t, float *, size_t, size_t *,
                                         grotto_error *) = {
            grotto_intro_resource_positions, grotto_intro_resource_normals,
            grotto_intro_resource_uvs};
        for (int a = 0; a < 3; a++) {
            if (arrays[a](intro, id, NULL, 0, &len, &e) != GROTTO_OK) {
                return failed(&e);
            }
            float *v = room(len, sizeof *v);
            if (!v) {
                return 1;
            }
            if (arrays[a](intro, id, v, len, &len, &e) != GROTTO_OK) {
                free(v);
                return failed(&e);
            }
            for (size_t i = 0; i < len; i++) {
                fnv_f32(&sum, v[i]);
            }
            free(v);
        }
        if (grotto_intro_resource_indices(intro, id, NULL, 0, &len, &e) != GROTTO_OK) {
            return failed(&e);
        }
        uint32_t *ix = room(len, sizeof *ix);
        if (!ix) {
            return 1;
        }
        if (grotto_intro_resource_indices(intro, id, ix, len, &len, &e) != GROTTO_OK) {
            free(ix);
            return failed(&e);
        }
        for (size_t i = 0; i < len; i++) {
            fnv_u32(&sum, ix[i]);
        }
        free(ix);
    } else {
        if (grotto_intro_resource_field(intro, id, NULL, 0, &len, &e) != GROTTO_OK) {
            return failed(&e);
        }
        float *v = room(len, sizeof *v);
        if (!v) {
            return 1;
        }
        if (grotto_intro_resource_field(intro, id, v, len, &len, &e) != GROTTO_OK) {
            free(v);
            return failed(&e);
        }
        for (size_t i = 0; i < len; i++) {
            fnv_f32(&sum, v[i]);
        }
        free(v);
    }
    printf("resource id=%u kind=%u dims=%u size=%u,%u,%u channels=%u vertices=%llu "
           "triangles=%llu sum=%016llx\n",
           (unsigned)id, (unsigned)info.kind, (unsigned)info.dims, (unsigned)info.size[0],
           (unsigned)info.size[1], (unsigned)info.size[2], (unsigned)info.channels,
           (unsigned long long)info.vertices, (unsigned long long)info.triangles,
           (unsigned long long)sum.h);
    return 0;
}

static void print_surface(const char *name, const grotto_surface *s) {
    printf(" %s=%u,%u,%08x", name, (unsigned)s->albedo, (unsigned)s->normal,
           (unsigned)bits(s->scale));
}

/* Prints material `id`: its kind, and for each kind the resources it names and a scale. */
static int print_material(grotto_intro intro, uint32_t id) {
    grotto_error e;
    grotto_material m;
    if (grotto_intro_material(intro, id, &m, &e) != GROTTO_OK) {
        return failed(&e);
    }
    printf("material id=%u kind=%u", (unsigned)id, (unsigned)m.kind);
    switch (m.kind) {
    case GROTTO_MATERIAL_TRIPLANAR:
        print_surface("surface", &m.triplanar);
        break;
    case GROTTO_MATERIAL_CAVE:
        print_surface("ceiling", &m.cave.ceiling);
        print_surface("floor", &m.cave.floor);
        print_surface("wall", &m.cave.wall);
        printf(" volumes=%u,%u,%u", (unsigned)m.cave.layers, (unsigned)m.cave.caustics,
               (unsigned)m.cave.moisture);
        break;
    case GROTTO_MATERIAL_TERRAIN:
        printf(" gradients=%u,%u heights=%08x,%08x", (unsigned)m.terrain.altitude,
               (unsigned)m.terrain.steep, (unsigned)bits(m.terrain.low),
               (unsigned)bits(m.terrain.high));
        if (m.terrain.has_detail) {
            print_surface("detail", &m.terrain.detail);
        }
        break;
    case GROTTO_MATERIAL_WATER:
        printf(" ripples=%u reflection=%u cube=%u reflectivity=%08x", (unsigned)m.water.ripples,
               (unsigned)m.water.reflection, (unsigned)m.water.reflection_cube,
               (unsigned)bits(m.water.reflectivity));
        break;
    default:
        break;
    }
    printf("\n");
    return 0;
}

/* --- One frame. -------------------------------------------------------------------------------- */

/* The frame's lists, grown as needed and reused from frame to frame (as the frame is). */
typedef struct lists {
    grotto_object *objects;
    grotto_moving_mesh *moving;
    grotto_vertex *vertices;
    grotto_particle_batch *batches;
    grotto_particle *particles;
    grotto_texture_update *updates;
    grotto_glyph *glyphs;
    size_t capacity[7];
} lists;

/* Copies list `field` (list number k, `count` long) with `function`, growing it first. */
#define COPY_LIST(function, field, k, count)                                                    \
    do {                                                                                        \
        size_t got_;                                                                            \
        if ((count) > l->capacity[k] || !l->field) {                                            \
            void *bigger_ = realloc(l->field, ((count) ? (count) : 1) * sizeof *l->field);      \
            if (!bigger_) {                                                                     \
                return 1;                                                                       \
            }                                                                                   \
            l->field = bigger_;                                                                 \
            l->capacity[k] = (count);                                                           \
        }                                                                                       \
        if (function(frame, l->field, l->capacity[k], &got_, &e) != GROTTO_OK) {               \
            return failed(&e);                                                                  \
        }                                                                                       \
        if (got_ != (count)) {                                                                  \
            fprintf(stderr, "scene: %s gave %zu, the description says %zu\n", #function, got_, \
                    (size_t)(count));                                                           \
            return 5;                                                                           \
        }                                                                                       \
    } while (0)

/* Prints the frame `frame` holds: a `frame` line and an `object` line per object. */
static int print_frame(grotto_intro intro, grotto_frame frame, lists *l) {
    grotto_error e;
    grotto_frame_desc d;
    if (grotto_frame_describe(frame, &d, &e) != GROTTO_OK) {
        return failed(&e);
    }
    COPY_LIST(grotto_frame_objects, objects, 0, d.objects);
    COPY_LIST(grotto_frame_moving_meshes, moving, 1, d.moving_meshes);
    COPY_LIST(grotto_frame_vertices, vertices, 2, d.vertices);
    COPY_LIST(grotto_frame_particle_batches, batches, 3, d.particle_batches);
    COPY_LIST(grotto_frame_particles, particles, 4, d.particles);
    COPY_LIST(grotto_frame_texture_updates, updates, 5, d.texture_updates);
    COPY_LIST(grotto_frame_glyphs, glyphs, 6, d.glyphs);
    float projection[16];
    if (grotto_frame_projection(frame, 16.0f / 9.0f, projection, &e) != GROTTO_OK) {
        return failed(&e);
    }

    /* The frame's digest: every field, every list, in the runtime's order. */
    fnv h = fnv_new();
    const float times[4] = {d.time, d.beat, d.scene_time, d.fade};
    fnv_floats(&h, times, 4);
    fnv_u32(&h, d.scene);
    fnv_byte(&h, (uint8_t)d.ended);
    fnv_floats(&h, d.camera_position, 3);
    fnv_floats(&h, d.camera_forward, 3);
    fnv_floats(&h, d.camera_up, 3);
    const float lens[3] = {d.fov_y, d.z_near, d.z_far};
    fnv_floats(&h, lens, 3);
    fnv_floats(&h, d.view_matrix, 16);
    fnv_u32(&h, d.sky);
    fnv_floats(&h, d.background, 3);
    fnv_floats(&h, d.light_direction, 3);
    fnv_floats(&h, d.light_colour, 3);
    fnv_floats(&h, d.ambient_colour, 3);
    fnv_floats(&h, d.fog_colour, 3);
    const float fog[3] = {d.fog_density, d.fog_falloff, d.fog_base};
    fnv_floats(&h, fog, 3);
    fnv_u32(&h, d.capture);
    if (d.capture != GROTTO_NONE) {
        fnv_floats(&h, d.capture_centre, 3);
    }
    fnv_u64(&h, d.objects);
    for (uint32_t i = 0; i < d.objects; i++) {
        fnv_u32(&h, l->objects[i].mesh);
        fnv_u32(&h, l->objects[i].material);
        fnv_floats(&h, l->objects[i].model, 16);
        fnv_floats(&h, l->objects[i].phase, 2);
    }
    fnv_u64(&h, d.moving_meshes);
    for (uint32_t i = 0; i < d.moving_meshes; i++) {
        fnv_u32(&h, l->moving[i].topology);
        fnv_u32(&h, l->moving[i].material);
        fnv_u32(&h, l->moving[i].first);
        fnv_u32(&h, l->moving[i].count);
    }
    fnv_u64(&h, d.vertices);
    for (uint32_t i = 0; i < d.vertices; i++) {
        fnv_floats(&h, l->vertices[i].position, 3);
        fnv_floats(&h, l->vertices[i].normal, 3);
        fnv_floats(&h, l->vertices[i].uv, 2);
    }
    fnv_u64(&h, d.particle_batches);
    for (uint32_t i = 0; i < d.particle_batches; i++) {
        fnv_u32(&h, l->batches[i].texture);
        /* The runtime hashes the two choices as bytes counted from 0. */
        fnv_byte(&h, (uint8_t)(l->batches[i].facing - GROTTO_FACING_CAMERA));
        fnv_byte(&h, (uint8_t)(l->batches[i].blend - GROTTO_BLEND_ALPHA));
        fnv_u32(&h, l->batches[i].first);
        fnv_u32(&h, l->batches[i].count);
    }
    fnv_u64(&h, d.particles);
    for (uint32_t i = 0; i < d.particles; i++) {
        const grotto_particle *p = &l->particles[i];
        fnv_floats(&h, p->position, 3);
        const float size_angle[2] = {p->size, p->angle};
        fnv_floats(&h, size_angle, 2);
        fnv_floats(&h, p->colour, 4);
        fnv_floats(&h, p->normal, 3);
    }
    fnv_u64(&h, d.texture_updates);
    for (uint32_t i = 0; i < d.texture_updates; i++) {
        fnv_u32(&h, l->updates[i].resource);
        fnv_u64(&h, l->updates[i].version);
    }
    fnv_u64(&h, d.glyphs);
    for (uint32_t i = 0; i < d.glyphs; i++) {
        const grotto_glyph *g = &l->glyphs[i];
        fnv_floats(&h, g->anchor, 2);
        fnv_floats(&h, g->min, 2);
        fnv_floats(&h, g->max, 2);
        fnv_floats(&h, g->uv_min, 2);
        fnv_floats(&h, g->uv_max, 2);
        fnv_floats(&h, g->colour, 4);
    }
    /* Where everything that moves is: particles, then moving vertices. */
    fnv positions = fnv_new();
    for (uint32_t i = 0; i < d.particles; i++) {
        fnv_floats(&positions, l->particles[i].position, 3);
    }
    for (uint32_t i = 0; i < d.vertices; i++) {
        fnv_floats(&positions, l->vertices[i].position, 3);
    }

    printf("frame time=%08x beat=%08x scene=%u scene_time=%08x fade=%08x ended=%u",
           (unsigned)bits(d.time), (unsigned)bits(d.beat), (unsigned)d.scene,
           (unsigned)bits(d.scene_time), (unsigned)bits(d.fade), (unsigned)d.ended);
    printf(" position=%08x,%08x,%08x forward=%08x,%08x,%08x up=%08x,%08x,%08x",
           (unsigned)bits(d.camera_position[0]), (unsigned)bits(d.camera_position[1]),
           (unsigned)bits(d.camera_position[2]), (unsigned)bits(d.camera_forward[0]),
           (unsigned)bits(d.camera_forward[1]), (unsigned)bits(d.camera_forward[2]),
           (unsigned)bits(d.camera_up[0]), (unsigned)bits(d.camera_up[1]),
           (unsigned)bits(d.camera_up[2]));
    printf(" fov_y=%08x near=%08x far=%08x sky=%u capture=%u", (unsigned)bits(d.fov_y),
           (unsigned)bits(d.z_near), (unsigned)bits(d.z_far), (unsigned)d.sky,
           (unsigned)d.capture);
    printf(" objects=%u moving=%u vertices=%u batches=%u particles=%u updates=%u glyphs=%u",
           (unsigned)d.objects, (unsigned)d.moving_meshes, (unsigned)d.vertices,
           (unsigned)d.particle_batches, (unsigned)d.particles, (unsigned)d.texture_updates,
           (unsigned)d.glyphs);
    printf(" projection=");
    for (int i = 0; i < 16; i++) {
        printf("%s%08x", i ? "," : "", (unsigned)bits(projection[i]));
    }
    printf(" checksum=%016llx positions=%016llx\n", (unsigned long long)h.h,
           (unsigned long long)positions.h);
    for (uint32_t i = 0; i < d.objects; i++) {
        grotto_output_info mesh;
        if (grotto_intro_resource_info(intro, l->objects[i].mesh, &mesh, &e) != GROTTO_OK) {
            return failed(&e);
        }
        printf("object mesh=%u material=%u triangles=%llu\n", (unsigned)l->objects[i].mesh,
               (unsigned)l->objects[i].material, (unsigned long long)mesh.triangles);
    }
    return 0;
}

/* --- Start-up and play. ------------------------------------------------------------------------ */

static int play(grotto_intro intro, int count, char **times) {
    grotto_error e;
    grotto_intro_desc desc;
    if (grotto_intro_describe(intro, &desc, &e) != GROTTO_OK) {
        return failed(&e);
    }
    printf("intro duration=%08x bpm=%08x music_start=%08x scenes=%u resources=%u materials=%u "
           "font=%u\n",
           (unsigned)bits(desc.duration), (unsigned)bits(desc.bpm),
           (unsigned)bits(desc.music_start), (unsigned)desc.scenes, (unsigned)desc.resources,
           (unsigned)desc.materials, (unsigned)desc.font);
    grotto_scene_span *spans = room(desc.scenes, sizeof *spans);
    size_t n = 0;
    if (!spans) {
        return 1;
    }
    if (grotto_intro_scenes(intro, spans, desc.scenes, &n, &e) != GROTTO_OK) {
        free(spans);
        return failed(&e);
    }
    for (size_t i = 0; i < n; i++) {
        printf("scene start=%08x duration=%08x\n", (unsigned)bits(spans[i].start),
               (unsigned)bits(spans[i].duration));
    }
    free(spans);
    int status = 0;
    for (uint32_t id = 0; id < desc.resources && status == 0; id++) {
        status = print_resource(intro, id);
    }
    for (uint32_t id = 0; id < desc.materials && status == 0; id++) {
        status = print_material(intro, id);
    }
    if (status != 0) {
        return status;
    }

    grotto_frame frame;
    if (grotto_frame_new(intro, &frame, &e) != GROTTO_OK) {
        return failed(&e);
    }
    lists l;
    memset(&l, 0, sizeof l);
    for (int i = 0; i < count && status == 0; i++) {
        char *end;
        float t = strtof(times[i], &end);
        if (end == times[i] || *end != 0) {
            fprintf(stderr, "scene: %s is not a time in seconds\n", times[i]);
            status = 1;
        } else if (grotto_intro_frame(intro, t, frame, &e) != GROTTO_OK) {
            status = failed(&e);
        } else {
            status = print_frame(intro, frame, &l);
        }
    }
    free(l.objects);
    free(l.moving);
    free(l.vertices);
    free(l.batches);
    free(l.particles);
    free(l.updates);
    free(l.glyphs);
    grotto_frame_free(frame, NULL);
    return status;
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s THREADS T1 [T2 ...]\n", argv[0]);
        return 1;
    }
    uint32_t threads = (uint32_t)strtoul(argv[1], NULL, 10);
    grotto_error error;
    grotto_program program_handle;
    if (grotto_program_load(program, PROGRAM_SIZE, NULL, &program_handle, &error) != GROTTO_OK) {
        fprintf(stderr, "scene: %s (code %d, offset %u)\n", error.message, (int)error.code,
                (unsigned)error.offset);
        return 2;
    }
    grotto_outputs outputs;
    grotto_status s = grotto_program_run(program_handle, threads, &outputs, &error);
    grotto_program_free(program_handle, NULL);
    if (s != GROTTO_OK) {
        fprintf(stderr, "scene: %s (code %d)\n", error.message, (int)error.code);
        return 3;
    }
    grotto_intro intro;
    s = grotto_intro_new(outputs, &intro, &error);
    /* The intro keeps what it needs: the run's outputs can go. */
    grotto_outputs_free(outputs, NULL);
    if (s != GROTTO_OK) {
        fprintf(stderr, "scene: %s (code %d)\n", error.message, (int)error.code);
        return 4;
    }
    int status = play(intro, argc - 2, argv + 2);
    grotto_intro_free(intro, NULL);
    return status;
}
