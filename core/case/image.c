/* image.c — voxel images as shapes: a raw file with explicit dims, dtype and
 * axis order, or an HDF5 dataset.  Voxels equal to `value` (default 1), or
 * above `threshold`, are inside.  The image spans the domain box. */
#include <errno.h>
#include <hdf5.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "image.h"
#include "schema.h"

static const char *const dtypes[] = {"uint8", "uint16", "int32", "float32", "float64"};
static const size_t dsize[] = {1, 2, 4, 4, 8};

static double get(const void *buf, int dt, size_t i)
{
    switch (dt) {
    case 0:
        return ((const uint8_t *)buf)[i];
    case 1:
        return ((const uint16_t *)buf)[i];
    case 2:
        return ((const int32_t *)buf)[i];
    case 3:
        return ((const float *)buf)[i];
    default:
        return ((const double *)buf)[i];
    }
}

/* A read in progress: the file's layout, the voxels it becomes, and the
 * progress shown on stderr once it takes longer than a second. */
typedef struct image_read {
    int dim, order, dt, thr_mode;
    double value, thr;
    int nd[3];    /* nx, ny, nz */
    size_t count; /* voxels */
    size_t per;   /* values in one row of the slowest file axis */
    unsigned char *vox;
    const char *file;
    double t0, shown;
} image_read;

/* values [src0, src0 + n) of the file (in its order) into the voxels */
static void convert(image_read *r, const void *buf, size_t src0, size_t n)
{
    const size_t nx = (size_t)r->nd[0], ny = (size_t)r->nd[1], nz = (size_t)r->nd[2];
    for (size_t i = 0; i < n; i++) {
        const size_t src = src0 + i;
        size_t dst = src;    /* zyx: x fastest, as the voxels */
        if (r->order == 1) { /* xyz: z (2D: y) fastest */
            size_t x, y, z = 0;
            if (r->dim == 3)
                z = src % nz, y = (src / nz) % ny, x = src / (nz * ny);
            else
                y = src % ny, x = src / ny;
            dst = (z * ny + y) * nx + x;
        }
        const double v = get(buf, r->dt, i);
        r->vox[dst] = (unsigned char)(r->thr_mode ? v > r->thr : v == r->value);
    }
}

static void progress(image_read *r, size_t done)
{
    const double t = rdsph_wtime() - r->t0;
    const char *env = getenv("RDSPH_PROGRESS_AFTER"); /* seconds before the first line */
    const double after = env && *env ? atof(env) : 1.0;
    if (t < after || (t - r->shown < 2 && done < r->count && r->shown > 0))
        return;
    r->shown = t;
    fprintf(stderr, "  reading image '%s': %.0f%% of %zu voxels, %.0f s\n", r->file,
            100.0 * (double)done / (double)r->count, r->count, t);
}

#define SLAB_BYTES ((size_t)32 << 20) /* what one read of an image holds */

/* the voxels, bounded by the memory this machine has free (with the
 * slab being read, slab bytes) */
static int alloc_voxels(image_read *r, rdsph_err *e, const rdsph_node *at, size_t slab)
{
    const double avail = rdsph_mem_available(), need = (double)r->count + (double)slab;
    if (need > 0.9 * avail)
        return rdsph_at(e, at,
                        "image '%s' has %zu voxels: they need %.3g GB while reading, and this "
                        "machine has %.3g GB available (RDSPH_MEMORY sets what a job may use)",
                        r->file, r->count, need / 1e9, avail / 1e9);
    r->vox = malloc(r->count);
    return r->vox ? 0
                  : rdsph_at(e, at, "image '%s': out of memory for %zu voxels", r->file, r->count);
}

static int read_raw(image_read *r, rdsph_err *e, const rdsph_node *v, const rdsph_node *k)
{
    double dv[3];
    if (rdsph_vec(e, k, "image 'dims'", r->dim, dv))
        return RDSPH_EINPUT;
    int fd[3] = {1, 1, 1}; /* the file's axes, slowest first */
    for (int d = 0; d < r->dim; d++) {
        if (dv[d] < 1 || dv[d] != floor(dv[d]) || dv[d] > 1e5)
            return rdsph_at(e, k, "image 'dims' must be whole numbers in [1, 100000]");
        r->nd[d] = (int)dv[d];
        r->count *= (size_t)r->nd[d];
    }
    for (int d = 0; d < r->dim; d++)
        fd[d] = r->nd[r->order == 0 ? r->dim - 1 - d : d];
    r->per = r->count / (size_t)fd[0];
    struct stat sb;
    if (stat(r->file, &sb) == 0 && !S_ISREG(sb.st_mode))
        return rdsph_at(e, v, "image file '%s' is not a regular file", r->file);
    FILE *f = fopen(r->file, "rb");
    if (!f)
        return rdsph_at(e, v, "cannot open image file '%s': %s", r->file, strerror(errno));
    const size_t es = dsize[r->dt];
    int rc = 0;
    if (fstat(fileno(f), &sb) != 0 || (size_t)sb.st_size != r->count * es)
        rc = rdsph_at(e, v, "image '%s' has %lld bytes; dims and dtype %s need %zu", r->file,
                      (long long)sb.st_size, dtypes[r->dt], r->count * es);
    /* the file is one run of values: read it in slabs of at most 32 MB */
    const size_t chunk = SLAB_BYTES / es < r->count ? SLAB_BYTES / es : r->count;
    void *buf = rc ? NULL : malloc(chunk * es);
    if (!rc && !(rc = buf ? alloc_voxels(r, e, v, chunk * es)
                          : rdsph_at(e, v, "image '%s': out of memory", r->file)))
        for (size_t done = 0; done < r->count && !rc; done += chunk) {
            const size_t n = r->count - done < chunk ? r->count - done : chunk;
            if (fread(buf, es, n, f) != n)
                rc = rdsph_at(e, v, "cannot read image '%s': %s", r->file,
                              ferror(f) ? strerror(errno) : "it is shorter than when opened");
            else
                convert(r, buf, done, n), progress(r, done + n);
        }
    free(buf);
    fclose(f);
    return rc;
}

/* the dataset's extent checked; then read slab by slab as doubles */
static int read_h5_ds(image_read *r, rdsph_err *e, const rdsph_node *v, const rdsph_node *k,
                      hid_t ds, hid_t sp)
{
    hsize_t hd[3] = {1, 1, 1};
    if (H5Sget_simple_extent_ndims(sp) != r->dim)
        return rdsph_at(e, k, "dataset '%s' has rank %d; the case is %dD", k->value,
                        H5Sget_simple_extent_ndims(sp), r->dim);
    H5Sget_simple_extent_dims(sp, hd, NULL);
    for (int d = 0; d < r->dim; d++) {
        if (hd[d] < 1 || hd[d] > 100000)
            return rdsph_at(e, k,
                            "dataset '%s' is %llu voxels along its axis %d: each axis must "
                            "have 1 to 100000",
                            k->value, (unsigned long long)hd[d], d);
        r->count *= (size_t)hd[d];
    }
    if (r->count > ((size_t)1 << 31))
        return rdsph_at(e, k, "dataset '%s' has %zu voxels; at most 2^31 are allowed", k->value,
                        r->count);
    /* HDF5 lists axes slowest first; with order zyx (default) the dataset
     * is [z][y][x] */
    for (int d = 0; d < r->dim; d++)
        r->nd[d] = (int)hd[r->order == 0 ? r->dim - 1 - d : d];
    r->dt = 4;
    r->per = r->count / (size_t)hd[0];
    /* slabs of at most 32 MB: whole rows of the slowest axis, or (a row
     * larger than that, in 3D) runs of rows of the middle axis */
    const size_t limit = SLAB_BYTES / sizeof(double), line = r->dim == 3 ? (size_t)hd[2] : 1;
    const hsize_t rows = r->per <= limit ? (hsize_t)(limit / r->per) : 1;
    const hsize_t mids = r->per <= limit ? hd[1] : (hsize_t)(limit / line ? limit / line : 1);
    const size_t cap = r->per <= limit ? (size_t)rows * r->per : (size_t)mids * line;
    double *buf = malloc(sizeof(double) * cap);
    int rc = buf ? alloc_voxels(r, e, v, sizeof(double) * cap)
                 : rdsph_at(e, v, "image '%s': out of memory", r->file);
    for (hsize_t r0 = 0; r0 < hd[0] && !rc; r0 += rows)
        for (hsize_t m0 = 0; m0 < hd[1] && !rc; m0 += mids) {
            hsize_t start[3] = {r0, m0, 0};
            hsize_t cnt[3] = {hd[0] - r0 < rows ? hd[0] - r0 : rows,
                              hd[1] - m0 < mids ? hd[1] - m0 : mids, hd[2]};
            if (r->dim == 2) /* rows of the slow axis, whole */
                start[1] = 0, cnt[1] = hd[1], m0 = hd[1];
            hid_t ms = H5Screate_simple(r->dim, cnt, NULL);
            const size_t n = (size_t)(cnt[0] * cnt[1] * (r->dim == 3 ? cnt[2] : 1));
            const size_t src0 = (size_t)r0 * r->per + (size_t)start[1] * line;
            if (ms < 0 || H5Sselect_hyperslab(sp, H5S_SELECT_SET, start, NULL, cnt, NULL) < 0 ||
                H5Dread(ds, H5T_NATIVE_DOUBLE, ms, sp, H5P_DEFAULT, buf) < 0)
                rc =
                    rdsph_at(e, k, "cannot read dataset '%s' of '%s' (rows %llu to %llu)", k->value,
                             r->file, (unsigned long long)r0, (unsigned long long)(r0 + cnt[0]));
            else
                convert(r, buf, src0, n), progress(r, src0 + n);
            if (ms >= 0)
                H5Sclose(ms);
        }
    free(buf);
    return rc;
}

static int read_h5(image_read *r, rdsph_err *e, const rdsph_node *v, const rdsph_node *k)
{
    if (rdsph_want(e, k, RDSPH_NODE_SCALAR, "image 'dataset' (a path inside the file)"))
        return RDSPH_EINPUT;
    struct stat sb;
    if (stat(r->file, &sb) == 0 && !S_ISREG(sb.st_mode))
        return rdsph_at(e, v, "image file '%s' is not a regular file", r->file);
    H5E_auto2_t fn;
    void *cd;
    H5Eget_auto2(H5E_DEFAULT, &fn, &cd);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t fid = H5Fopen(r->file, H5F_ACC_RDONLY, H5P_DEFAULT);
    hid_t ds = fid >= 0 ? H5Dopen2(fid, k->value, H5P_DEFAULT) : -1;
    hid_t sp = ds >= 0 ? H5Dget_space(ds) : -1;
    int rc = 0;
    if (fid < 0)
        rc = rdsph_at(e, v, "cannot open HDF5 image '%s'", r->file);
    else if (ds < 0 || sp < 0)
        rc = rdsph_at(e, k, "no dataset '%s' in '%s'", k->value, r->file);
    else
        rc = read_h5_ds(r, e, v, k, ds, sp);
    if (sp >= 0)
        H5Sclose(sp);
    if (ds >= 0)
        H5Dclose(ds);
    if (fid >= 0)
        H5Fclose(fid);
    H5Eset_auto2(H5E_DEFAULT, fn, cd);
    return rc;
}

/* format, order, dtype, value and threshold */
static int read_options(image_read *r, rdsph_err *e, rdsph_node *n, int *fmt)
{
    static const char *const formats[] = {"raw", "hdf5"};
    static const char *const orders[] = {"zyx", "xyz"};
    rdsph_node *k;
    if ((k = rdsph_node_get(n, "format")) && rdsph_choice(e, k, "image 'format'", formats, 2, fmt))
        return RDSPH_EINPUT;
    if ((k = rdsph_node_get(n, "order")) &&
        rdsph_choice(e, k, "image 'order' (slowest to fastest axis)", orders, 2, &r->order))
        return RDSPH_EINPUT;
    if ((k = rdsph_node_get(n, "dtype")) && rdsph_choice(e, k, "image 'dtype'", dtypes, 5, &r->dt))
        return RDSPH_EINPUT;
    if ((k = rdsph_node_get(n, "value")) &&
        rdsph_num(e, k, "image 'value'", -HUGE_VAL, HUGE_VAL, 0, &r->value))
        return RDSPH_EINPUT;
    if ((k = rdsph_node_get(n, "threshold"))) {
        if (rdsph_num(e, k, "image 'threshold'", -HUGE_VAL, HUGE_VAL, 0, &r->thr))
            return RDSPH_EINPUT;
        r->thr_mode = 1;
    }
    return 0;
}

int rdsph_image_load(rdsph_shape *s, rdsph_node *n, int dim, const char *case_file, rdsph_err *e)
{
    rdsph_node *v = rdsph_node_get(n, "file");
    if (!v)
        return rdsph_at(e, n, "an image needs 'file'");
    if (rdsph_want(e, v, RDSPH_NODE_SCALAR, "image 'file' (a path)"))
        return RDSPH_EINPUT;
    /* a relative path is relative to the case file, as for plugins */
    char path[1200];
    const char *file = v->value, *slash = case_file ? strrchr(case_file, '/') : NULL;
    if (file[0] != '/' && slash) {
        snprintf(path, sizeof path, "%.*s/%s", (int)(slash - case_file), case_file, file);
        file = path;
    }
    image_read r = {
        .dim = dim, .value = 1, .nd = {1, 1, 1}, .count = 1, .file = file, .t0 = rdsph_wtime()};
    int fmt = 0;
    if (read_options(&r, e, n, &fmt))
        return RDSPH_EINPUT;
    rdsph_node *k = rdsph_node_get(n, fmt == 0 ? "dims" : "dataset");
    int rc;
    if (!k)
        rc = fmt == 0 ? rdsph_at(e, n, "a raw image needs 'dims' ([nx, ny%s] voxels)",
                                 dim == 3 ? ", nz" : "")
                      : rdsph_at(e, n, "an hdf5 image needs 'dataset' (path inside the file)");
    else
        rc = fmt == 0 ? read_raw(&r, e, v, k) : read_h5(&r, e, v, k);
    if (rc) {
        free(r.vox);
        return rc;
    }
    s->file = rdsph_strdup(file);
    s->vd[0] = r.nd[0], s->vd[1] = r.nd[1], s->vd[2] = dim == 3 ? r.nd[2] : 1;
    s->vox = r.vox; /* x fastest */
    return 0;
}
