/* intro.c: what an intro written in C does at start-up with a Grotto program.
 *
 * It embeds the program as a header from `grotto export-c PROGRAM.gbc -o program.h --name
 * program`, loads and runs it through the C interface (grotto.h), and writes its first output
 * as a 16-bit Netpbm image: PGM (P5) for grey, PPM (P6) for two or three channels (a missing
 * blue is 0), PAM (P7, RGB_ALPHA) for four. The samples are quantised exactly as `grotto run`
 * writes its 16-bit PNGs (clamped to [0, 1], `floor(v * 65535 + 0.5)`, NaN as 0), so the pixels
 * are equal bit for bit. 1D and 2D fields are written as they are; a 3D field or a cube map as
 * its slices (faces) stacked top to bottom, like `grotto run --volume stack`.
 *
 * Build (compile with -ffp-contract=off, so no compiler fuses the quantisation's multiply-add):
 *     cc -std=c99 -O2 -ffp-contract=off -I runtime/capi/include -I DIR_OF_PROGRAM_H \
 *        runtime/capi/examples/intro.c target/release/libgrotto_capi.a -lpthread -ldl -lm \
 *        -o intro
 * Run:  ./intro OUT.ppm [THREADS]
 * Exit status: 0 written; 1 bad arguments or the file could not be written; 2 the program was
 * refused (the message names the byte offset, and an operator this build left out); 3 the run
 * failed; 4 the first output is a mesh.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "grotto.h"
#include "program.h"

/* `grotto run`'s 16-bit quantisation. */
static unsigned quantise(float v) {
    if (v != v) {
        return 0;
    }
    v = v < 0.0f ? 0.0f : v > 1.0f ? 1.0f : v;
    return (unsigned)floorf(v * 65535.0f + 0.5f);
}

static int write_image(const char *path, const float *samples, uint32_t width, uint32_t height,
                       uint32_t channels) {
    /* The PNG's channels: grey, RGB (a two-channel field as red and green) or RGBA. */
    uint32_t out = channels == 1 ? 1 : channels == 4 ? 4 : 3;
    FILE *f = fopen(path, "wb");
    if (!f) {
        perror(path);
        return 1;
    }
    if (out == 4) {
        fprintf(f, "P7\nWIDTH %u\nHEIGHT %u\nDEPTH 4\nMAXVAL 65535\nTUPLTYPE RGB_ALPHA\nENDHDR\n",
                (unsigned)width, (unsigned)height);
    } else {
        fprintf(f, "%s\n%u %u\n65535\n", out == 1 ? "P5" : "P6", (unsigned)width,
                (unsigned)height);
    }
    for (size_t i = 0; i < (size_t)width * height; i++) {
        for (uint32_t c = 0; c < out; c++) {
            unsigned q = c < channels ? quantise(samples[i * channels + c]) : 0;
            /* Netpbm stores 16-bit samples big-endian. */
            fputc((int)(q >> 8), f);
            fputc((int)(q & 0xFF), f);
        }
    }
    if (fclose(f) != 0) {
        perror(path);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv) {
    if (argc < 2 || argc > 3) {
        fprintf(stderr, "usage: %s OUT.ppm [THREADS]\n", argv[0]);
        return 1;
    }
    uint32_t threads = argc == 3 ? (uint32_t)strtoul(argv[2], NULL, 10) : 1;
    grotto_error error;
    grotto_program program_handle;
    if (grotto_program_load(program, PROGRAM_SIZE, NULL, &program_handle, &error) != GROTTO_OK) {
        fprintf(stderr, "intro: %s (code %d, offset %u)\n", error.message, (int)error.code,
                (unsigned)error.offset);
        return 2;
    }
    grotto_outputs outputs;
    if (grotto_program_run(program_handle, threads, &outputs, &error) != GROTTO_OK) {
        fprintf(stderr, "intro: %s (code %d)\n", error.message, (int)error.code);
        grotto_program_free(program_handle, NULL);
        return 3;
    }
    int status = 0;
    grotto_output_info info;
    size_t len = 0;
    float *samples = NULL;
    if (grotto_outputs_info(outputs, 0, &info, &error) != GROTTO_OK) {
        fprintf(stderr, "intro: %s\n", error.message);
        status = 3;
    } else if (info.kind == GROTTO_KIND_MESH) {
        fprintf(stderr, "intro: the first output is a mesh (%llu vertices, %llu triangles)\n",
                (unsigned long long)info.vertices, (unsigned long long)info.triangles);
        status = 4;
    } else if (grotto_outputs_field(outputs, 0, NULL, 0, &len, &error) != GROTTO_OK) {
        fprintf(stderr, "intro: %s\n", error.message);
        status = 3;
    } else if ((samples = malloc(len * sizeof *samples + 1)) == NULL) {
        fprintf(stderr, "intro: out of memory\n");
        status = 3;
    } else if (grotto_outputs_field(outputs, 0, samples, len, &len, &error) != GROTTO_OK) {
        fprintf(stderr, "intro: %s\n", error.message);
        status = 3;
    } else {
        status = write_image(argv[1], samples, info.size[0], info.size[1] * info.size[2],
                             info.channels);
    }
    free(samples);
    grotto_outputs_free(outputs, NULL);
    grotto_program_free(program_handle, NULL);
    return status;
}
