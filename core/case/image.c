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

int rdsph_image_load(rdsph_shape *s, rdsph_node *n, int dim, const char *case_file, rdsph_err *e)
{
    static const char *const formats[] = {"raw", "hdf5"};
    static const char *const orders[] = {"zyx", "xyz"};
    rdsph_node *v = rdsph_node_get(n, "file");
    if (!v)
        return rdsph_at(e, n, "an image needs 'file'");
    if (rdsph_want(e, v, RDSPH_NODE_SCALAR, "image 'file' (a path)"))
        return RDSPH_EINPUT;
    int fmt = 0, order = 0, dt = 0, thr_mode = 0;
    double value = 1, thr = 0;
    /* a relative path is relative to the case file, as for plugins */
    char path[1200];
    const char *file = v->value, *slash = case_file ? strrchr(case_file, '/') : NULL;
    if (file[0] != '/' && slash) {
        snprintf(path, sizeof path, "%.*s/%s", (int)(slash - case_file), case_file, file);
        file = path;
    }
    rdsph_node *k;
    if ((k = rdsph_node_get(n, "format")) && rdsph_choice(e, k, "image 'format'", formats, 2, &fmt))
        return RDSPH_EINPUT;
    if ((k = rdsph_node_get(n, "order")) &&
        rdsph_choice(e, k, "image 'order' (slowest to fastest axis)", orders, 2, &order))
        return RDSPH_EINPUT;
    if ((k = rdsph_node_get(n, "dtype")) && rdsph_choice(e, k, "image 'dtype'", dtypes, 5, &dt))
        return RDSPH_EINPUT;
    if ((k = rdsph_node_get(n, "value")) &&
        rdsph_num(e, k, "image 'value'", -HUGE_VAL, HUGE_VAL, 0, &value))
        return RDSPH_EINPUT;
    if ((k = rdsph_node_get(n, "threshold"))) {
        if (rdsph_num(e, k, "image 'threshold'", -HUGE_VAL, HUGE_VAL, 0, &thr))
            return RDSPH_EINPUT;
        thr_mode = 1;
    }
    int dims[3] = {1, 1, 1}; /* file's axes, slowest first */
    void *buf = NULL;
    size_t count = 1;
    if (fmt == 0) {
        k = rdsph_node_get(n, "dims");
        if (!k)
            return rdsph_at(e, n, "a raw image needs 'dims' ([nx, ny%s] voxels)",
                            dim == 3 ? ", nz" : "");
        double dv[3];
        if (rdsph_vec(e, k, "image 'dims'", dim, dv))
            return RDSPH_EINPUT;
        for (int d = 0; d < dim; d++) {
            if (dv[d] < 1 || dv[d] != floor(dv[d]) || dv[d] > 1e5)
                return rdsph_at(e, k, "image 'dims' must be whole numbers in [1, 100000]");
            dims[d] = (int)dv[d];
            count *= (size_t)dims[d];
        }
        struct stat sb;
        if (stat(file, &sb) == 0 && !S_ISREG(sb.st_mode))
            return rdsph_at(e, v, "image file '%s' is not a regular file", file);
        FILE *f = fopen(file, "rb");
        if (!f)
            return rdsph_at(e, v, "cannot open image file '%s': %s", file, strerror(errno));
        fseek(f, 0, SEEK_END);
        long len = ftell(f);
        fseek(f, 0, SEEK_SET);
        if (len != (long)(count * dsize[dt])) {
            fclose(f);
            return rdsph_at(e, v, "image '%s' has %ld bytes; dims and dtype %s need %zu", file, len,
                            dtypes[dt], count * dsize[dt]);
        }
        buf = malloc(count * dsize[dt]);
        if (!buf || fread(buf, dsize[dt], count, f) != count) {
            fclose(f);
            free(buf);
            return rdsph_at(e, v, "cannot read image '%s'", file);
        }
        fclose(f);
        /* dims were given as nx, ny, nz; the file order decides the layout */
    } else {
        k = rdsph_node_get(n, "dataset");
        if (!k)
            return rdsph_at(e, n, "an hdf5 image needs 'dataset' (path inside the file)");
        if (rdsph_want(e, k, RDSPH_NODE_SCALAR, "image 'dataset' (a path inside the file)"))
            return RDSPH_EINPUT;
        struct stat sb;
        if (stat(file, &sb) == 0 && !S_ISREG(sb.st_mode))
            return rdsph_at(e, v, "image file '%s' is not a regular file", file);
        H5E_auto2_t fn;
        void *cd;
        H5Eget_auto2(H5E_DEFAULT, &fn, &cd);
        H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
        hid_t fid = H5Fopen(file, H5F_ACC_RDONLY, H5P_DEFAULT);
        hid_t ds = fid >= 0 ? H5Dopen2(fid, k->value, H5P_DEFAULT) : -1;
        hid_t sp = ds >= 0 ? H5Dget_space(ds) : -1;
        int rank = sp >= 0 ? H5Sget_simple_extent_ndims(sp) : -1;
        hsize_t hd[3] = {1, 1, 1};
        int rc = 0;
        if (fid < 0)
            rc = rdsph_at(e, v, "cannot open HDF5 image '%s'", file);
        else if (ds < 0)
            rc = rdsph_at(e, k, "no dataset '%s' in '%s'", k->value, file);
        else if (rank != dim)
            rc = rdsph_at(e, k, "dataset '%s' has rank %d; the case is %dD", k->value, rank, dim);
        else {
            H5Sget_simple_extent_dims(sp, hd, NULL);
            for (int d = 0; d < dim && !rc; d++) {
                if (hd[d] < 1 || hd[d] > 100000)
                    rc = rdsph_at(e, k,
                                  "dataset '%s' is %llu voxels along its axis %d: each axis "
                                  "must have 1 to 100000",
                                  k->value, (unsigned long long)hd[d], d);
                count *= (size_t)hd[d];
            }
            /* at most 2^31 voxels (8 bytes each while reading) */
            if (!rc && count > ((size_t)1 << 31))
                rc = rdsph_at(e, k, "dataset '%s' has %zu voxels; at most 2^31 are allowed",
                              k->value, count);
            if (!rc) {
                buf = malloc(count * sizeof(double));
                if (!buf)
                    rc = rdsph_at(e, k, "dataset '%s': not enough memory for %zu voxels", k->value,
                                  count);
                else if (H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0)
                    rc = rdsph_at(e, k, "cannot read dataset '%s'", k->value);
            }
            dt = 4;
            /* HDF5 lists axes slowest first; with order zyx (default) the
             * dataset is [z][y][x] */
            for (int d = 0; d < dim; d++)
                dims[d] = (int)hd[order == 0 ? dim - 1 - d : d];
        }
        if (sp >= 0)
            H5Sclose(sp);
        if (ds >= 0)
            H5Dclose(ds);
        if (fid >= 0)
            H5Fclose(fid);
        H5Eset_auto2(H5E_DEFAULT, fn, cd);
        if (rc) {
            free(buf);
            return rc;
        }
    }
    s->file = rdsph_strdup(file);
    /* dims[] now holds nx, ny, nz; build vox with x fastest */
    s->vd[0] = dims[0], s->vd[1] = dims[1], s->vd[2] = dim == 3 ? dims[2] : 1;
    s->vox = malloc(count);
    if (!s->vox) {
        free(buf);
        return RDSPH_EFAIL;
    }
    for (int z = 0; z < s->vd[2]; z++)
        for (int y = 0; y < s->vd[1]; y++)
            for (int x = 0; x < s->vd[0]; x++) {
                size_t src;
                if (order == 0) /* zyx: x fastest */
                    src = ((size_t)z * (size_t)s->vd[1] + (size_t)y) * (size_t)s->vd[0] + (size_t)x;
                else /* xyz: z (2D: y) fastest */
                    src = dim == 3 ? ((size_t)x * (size_t)s->vd[1] + (size_t)y) * (size_t)s->vd[2] +
                                         (size_t)z
                                   : (size_t)x * (size_t)s->vd[1] + (size_t)y;
                double val = get(buf, dt, src);
                size_t dst =
                    ((size_t)z * (size_t)s->vd[1] + (size_t)y) * (size_t)s->vd[0] + (size_t)x;
                s->vox[dst] = (unsigned char)(thr_mode ? val > thr : val == value);
            }
    free(buf);
    return 0;
}
