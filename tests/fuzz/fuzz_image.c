/* fuzz_image.c — libFuzzer target over the voxel-image reader: the first
 * bytes choose the image's declared dims, dtype, order and label rule, the
 * rest is the raw file's content (written to a temporary file).  A raw
 * image whose size disagrees with its dims, or whose dims are absurd, must
 * be refused with an error, never read out of bounds. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "case/case.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 6 || size > 1 << 16)
        return 0;
    static const char *const dtypes[] = {"uint8", "uint16", "int32", "float32", "float64"};
    static const char *const orders[] = {"zyx", "xyz"};
    char path[64];
    snprintf(path, sizeof path, "/tmp/rdsph-fuzz-%d.raw", (int)getpid());
    FILE *f = fopen(path, "wb");
    if (!f)
        return 0;
    fwrite(data + 6, 1, size - 6, f);
    fclose(f);
    const int dim = 2 + (data[0] & 1);
    char text[1024];
    snprintf(text, sizeof text,
             "dimension: %d\ndx: 0.25\ndomain: {min: [0, 0%s], max: [2, 2%s]}\n"
             "phases: [gas, solid]\n"
             "geometry: [{shape: image, file: %s, dims: [%d, %d%s%d], dtype: %s, order: %s, "
             "%s: %d, phase: solid}]\n"
             "species: [{name: A, diffusivity: {gas: 1}, initial: 1}]\ntime: {end: 0.01}\n",
             dim, dim == 3 ? ", 0" : "", dim == 3 ? ", 2" : "", path, (int)data[1] - 8,
             (int)data[2], dim == 3 ? ", " : "", dim == 3 ? (int)data[3] : 0, dtypes[data[4] % 5],
             orders[(data[4] >> 3) & 1], data[5] & 1 ? "threshold" : "value", data[5] >> 1);
    if (dim == 2) { /* drop the empty third entry */
        char *p = strstr(text, ", 0], dtype");
        if (p)
            memmove(p, p + 3, strlen(p + 3) + 1);
    }
    rdsph_case c;
    rdsph_err err;
    if (rdsph_case_load(&c, "/nonexistent/fuzz.yaml", text, NULL, 0, &err) == 0 &&
        c.geo[0].vox) { /* touch every voxel the reader claims to have */
        size_t n = (size_t)c.geo[0].vd[0] * (size_t)c.geo[0].vd[1] * (size_t)c.geo[0].vd[2];
        volatile unsigned sum = 0;
        for (size_t i = 0; i < n; i++)
            sum += c.geo[0].vox[i];
        (void)sum;
    }
    rdsph_case_fini(&c);
    unlink(path);
    return 0;
}
