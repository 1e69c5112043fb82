/* unit_geometry.c — rasterised shapes against exact measures, the porous
 * generators' porosity and reproducibility, and voxel-image round trips
 * (raw in both axis orders, HDF5). */
#include <hdf5.h>

#include "geometry/geometry.h"
#include "runcase.h"
#include "tap.h"

static char text[4096];

/* measure of phase 1 for a 2D/3D scene with one shape */
static double measure(int dim, const char *dx, const char *shape, double lo, double hi)
{
    if (dim == 2)
        snprintf(text, sizeof text,
                 "dimension: 2\ndx: %s\ndomain: {min: [%g, %g], max: [%g, %g]}\nphases: [a, b]\n"
                 "geometry: [{%s, phase: b}]\nspecies: [{name: A, diffusivity: {a: 0}}]\n"
                 "time: {end: 1}\n",
                 dx, lo, lo, hi, hi, shape);
    else
        snprintf(text, sizeof text,
                 "dimension: 3\ndx: %s\ndomain: {min: [%g, %g, %g], max: [%g, %g, %g]}\n"
                 "phases: [a, b]\ngeometry: [{%s, phase: b}]\n"
                 "species: [{name: A, diffusivity: {a: 0}}]\ntime: {end: 1}\n",
                 dx, lo, lo, lo, hi, hi, hi, shape);
    rdsph_case c;
    rdsph_sim s;
    if (rc_load(&c, &s, "g.yaml", text, NULL, 0))
        return NAN;
    double m = (double)s.sc.nphase[1] * s.sc.L.V;
    rc_free(&c, &s);
    return m;
}

static void shapes(void)
{
    const char *dxs[3] = {"0.1", "0.05", "0.025"};
    double e[3];
    for (int k = 0; k < 3; k++) {
        e[k] = fabs(measure(2, dxs[k], "shape: disk, center: [0, 0], radius: 1", -1.5, 1.5) / M_PI -
                    1);
        printf("# disk dx = %s: relative area error %.2e\n", dxs[k], e[k]);
    }
    tap_ok(e[1] <= 0.01, "disk R = 1 area within 1%% of pi at dx = 0.05 (%.3f%%)", 100 * e[1]);
    tap_ok(e[2] < e[0], "disk area error decreases from dx = 0.1 to 0.025 (%.1e -> %.1e)", e[0],
           e[2]);
    double an = measure(2, "0.05", "shape: annulus, center: [0, 0], inner: 1, outer: 2", -2.5, 2.5);
    tap_ok(fabs(an / (3 * M_PI) - 1) <= 0.01, "annulus 1 < r < 2 area %.5f within 1%% of 3 pi", an);
    double v1 = measure(3, "0.2", "shape: sphere, center: [0, 0, 0], radius: 1", -1.4, 1.4);
    double v2 = measure(3, "0.1", "shape: sphere, center: [0, 0, 0], radius: 1", -1.5, 1.5);
    double ev1 = fabs(v1 / (4 * M_PI / 3) - 1), ev2 = fabs(v2 / (4 * M_PI / 3) - 1);
    tap_ok(ev2 <= 0.01, "sphere R = 1 volume within 1%% of 4/3 pi at dx = 0.1 (%.3f%%)", 100 * ev2);
    tap_ok(ev2 < ev1, "sphere volume error decreases from dx = 0.2 to 0.1 (%.1e -> %.1e)", ev1,
           ev2);
    double sh =
        measure(3, "0.1", "shape: shell, center: [0, 0, 0], inner: 0.5, outer: 1", -1.5, 1.5);
    tap_ok(fabs(sh / (4 * M_PI / 3 * (1 - 0.125)) - 1) <= 0.01,
           "spherical shell volume within 1%%");
    double un = measure(2, "0.05",
                        "shape: union, of: [{shape: disk, center: [-0.5, 0], radius: 0.5}, "
                        "{shape: box, min: [0, -0.5], max: [1, 0.5]}]",
                        -1.5, 1.5);
    tap_ok(fabs(un / (M_PI / 4 + 1) - 1) <= 0.01, "union of a disk and a box: %.4f vs %.4f", un,
           M_PI / 4 + 1);
    double df = measure(2, "0.05",
                        "shape: difference, of: [{shape: box, min: [-1, -1], max: [1, 1]}, "
                        "{shape: disk, center: [0, 0], radius: 0.5}]",
                        -1.5, 1.5);
    tap_ok(fabs(df / (4 - M_PI / 4) - 1) <= 0.01, "box minus disk: %.4f vs %.4f", df, 4 - M_PI / 4);
    double hs = measure(2, "0.05", "shape: half-space, point: [0, 0.3], normal: [0, 1]", -1.5, 1.5);
    tap_ok(fabs(hs - 3 * 1.8) <= 1e-9, "half-space y < 0.3 in a 3 x 3 box: %.4f (5.4)", hs);
}

static void porous(void)
{
    const int n[3] = {64, 64, 32};
    const size_t N = 64 * 64 * 32;
    unsigned char *a = malloc(N), *b = malloc(N);
    for (int gen = 0; gen < 2; gen++) {
        const char *name = gen ? "overlapping spheres" : "Gaussian blobs";
        for (int pi = 0; pi < 2; pi++) {
            double por = pi ? 0.62 : 0.45;
            rdsph_porous_generate(gen, por, 2.0, 2385, 3, n, 0.25, a);
            size_t pore = 0;
            for (size_t i = 0; i < N; i++)
                pore += a[i] == 0;
            double got = (double)pore / (double)N;
            tap_ok(fabs(got - por) <= 0.005, "%s: porosity %.5f for target %.2f (within 0.5%%)",
                   name, got, por);
        }
        rdsph_porous_generate(gen, 0.5, 2.0, 2385, 3, n, 0.25, a);
        rdsph_porous_generate(gen, 0.5, 2.0, 2385, 3, n, 0.25, b);
        tap_ok(memcmp(a, b, N) == 0, "%s: the same seed reproduces the structure bit for bit",
               name);
        rdsph_porous_generate(gen, 0.5, 2.0, 2386, 3, n, 0.25, b);
        tap_ok(memcmp(a, b, N) != 0, "%s: another seed gives another structure", name);
        /* connectivity sanity: both phases present in every z slab */
        int ok = 1;
        for (int z = 0; z < 32; z++) {
            size_t s1 = 0;
            for (int q = 0; q < 64 * 64; q++)
                s1 += a[(size_t)z * 4096 + (size_t)q];
            ok &= s1 > 0 && s1 < 4096;
        }
        tap_ok(ok, "%s: solid and pore in every z slab", name);
    }
    free(a);
    free(b);
}

static void voxels(void)
{
    /* a porous case, its phases written as a voxel image and read back */
    const char *base = "dimension: 3\ndx: 0.25\ndomain: {min: [0, 0, 0], max: [4, 4, 2]}\n"
                       "phases: [air, solid]\ngeometry: [{%s, phase: solid}]\n"
                       "species: [{name: A, diffusivity: {air: 1}}]\ntime: {end: 1}\n";
    snprintf(text, sizeof text, base,
             "shape: porous, generator: blobs, porosity: 0.5, feature_size: 1.0, seed: 7");
    rdsph_case c;
    rdsph_sim s;
    if (rc_load(&c, &s, "v.yaml", text, NULL, 0))
        return;
    const int nx = 16, ny = 16, nz = 8;
    unsigned char *ref = malloc((size_t)nx * ny * nz), *xyz = malloc((size_t)nx * ny * nz);
    for (int z = 0; z < nz; z++)
        for (int y = 0; y < ny; y++)
            for (int x = 0; x < nx; x++) {
                unsigned char p = s.sc.L.phase[rdsph_lat_index(&s.sc.L, x + 3, y + 3, z + 3)];
                ref[((size_t)z * ny + (size_t)y) * nx + (size_t)x] = p;
                xyz[((size_t)x * ny + (size_t)y) * nz + (size_t)z] = (unsigned char)(p * 3);
            }
    rc_free(&c, &s);
    char raw1[] = "/tmp/rdsph-vox-zyx.raw", raw2[] = "/tmp/rdsph-vox-xyz.raw",
         h5[] = "/tmp/rdsph-vox.h5";
    FILE *f = fopen(raw1, "wb");
    fwrite(ref, 1, (size_t)nx * ny * nz, f);
    fclose(f);
    f = fopen(raw2, "wb");
    fwrite(xyz, 1, (size_t)nx * ny * nz, f);
    fclose(f);
    hid_t fid = H5Fcreate(h5, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t dims[3] = {(hsize_t)nz, (hsize_t)ny, (hsize_t)nx};
    hid_t sp = H5Screate_simple(3, dims, NULL);
    hid_t ds =
        H5Dcreate2(fid, "/labels", H5T_NATIVE_UCHAR, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(ds, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, ref);
    H5Dclose(ds), H5Sclose(sp), H5Fclose(fid);
    const char *shapes[3] = {
        "shape: image, file: /tmp/rdsph-vox-zyx.raw, dims: [16, 16, 8], dtype: uint8, order: zyx, "
        "value: 1",
        "shape: image, file: /tmp/rdsph-vox-xyz.raw, dims: [16, 16, 8], dtype: uint8, order: xyz, "
        "value: 3",
        "shape: image, file: /tmp/rdsph-vox.h5, format: hdf5, dataset: /labels, threshold: 0.5"};
    const char *what[3] = {"raw, z slowest", "raw, x slowest, value 3", "HDF5 dataset, threshold"};
    for (int k = 0; k < 3; k++) {
        snprintf(text, sizeof text, base, shapes[k]);
        if (rc_load(&c, &s, "v.yaml", text, NULL, 0)) {
            tap_ok(0, "voxel image (%s) loads", what[k]);
            continue;
        }
        size_t diff = 0;
        for (int z = 0; z < nz; z++)
            for (int y = 0; y < ny; y++)
                for (int x = 0; x < nx; x++)
                    diff += s.sc.L.phase[rdsph_lat_index(&s.sc.L, x + 3, y + 3, z + 3)] !=
                            ref[((size_t)z * ny + (size_t)y) * nx + (size_t)x];
        tap_ok(diff == 0, "voxel image round trip (%s): %zu of %d labels differ", what[k], diff,
               nx * ny * nz);
        rc_free(&c, &s);
    }
    remove(raw1), remove(raw2), remove(h5);
    free(ref), free(xyz);
}

int main(void)
{
    tap_plan(22);
    shapes();
    porous();
    voxels();
    return tap_done();
}
