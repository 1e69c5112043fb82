/* h5util.c — the HDF5 writing helpers of the output (output_impl.h):
 * attributes, text and field datasets (chunked, compressed, with units),
 * the extendible index of outputs. */
#include <hdf5.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "output_impl.h"

/* A distributed run's share (rdsph_h5_share): datasets of `rows` rows are
 * written collectively, each rank its rows [r0, r1); any other dataset is
 * rank 0's alone (the others select nothing).  rows 0: a serial file. */
static struct {
    hsize_t rows, r0, r1;
    int rank;
} share;

void rdsph_h5_share(long long rows, long long r0, long long r1, int rank)
{
    share.rows = (hsize_t)rows, share.r0 = (hsize_t)r0, share.r1 = (hsize_t)r1, share.rank = rank;
}

/* the transfer properties of a write: collective in a shared file */
static hid_t xfer(void)
{
    hid_t dx = H5Pcreate(H5P_DATASET_XFER);
#ifdef H5_HAVE_PARALLEL
    if (share.rows)
        H5Pset_dxpl_mpio(dx, H5FD_MPIO_COLLECTIVE);
#endif
    return dx;
}

/* H5Dwrite of a whole dataset from data: in a shared file, the rank's rows
 * of a particle dataset, or rank 0's all of any other (collective) */
static herr_t write_all(hid_t ds, hid_t type, const void *data)
{
    if (!share.rows)
        return H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    hid_t fs = H5Dget_space(ds);
    int rank = H5Sget_simple_extent_ndims(fs);
    hid_t dx = xfer();
    if (rank == 0) { /* a scalar (a text): rank 0's */
        hid_t ms = H5Screate(H5S_SCALAR);
        if (share.rank != 0)
            H5Sselect_none(fs), H5Sselect_none(ms);
        herr_t rc = H5Dwrite(ds, type, ms, fs, dx, data);
        H5Sclose(ms), H5Sclose(fs), H5Pclose(dx);
        return rc;
    }
    hsize_t dims[2] = {0, 1};
    H5Sget_simple_extent_dims(fs, dims, NULL);
    hsize_t start[2] = {0, 0}, count[2] = {dims[0], rank > 1 ? dims[1] : 1};
    const void *from = data;
    if (dims[0] == share.rows) { /* the particles: this rank's rows */
        start[0] = share.r0, count[0] = share.r1 - share.r0;
        from = (const char *)data + (size_t)(share.r0 * count[1]) * H5Tget_size(type);
    } else if (share.rank != 0)
        count[0] = 0;
    hid_t ms = H5Screate_simple(rank, count, NULL);
    if (count[0] > 0)
        H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL);
    else
        H5Sselect_none(fs), H5Sselect_none(ms);
    herr_t rc = H5Dwrite(ds, type, ms, fs, dx, from);
    H5Pclose(dx);
    H5Sclose(ms);
    H5Sclose(fs);
    return rc;
}

int rdsph_h5_write_part(hid_t loc, const char *name, hsize_t total, hsize_t off, hsize_t n,
                        const double *data)
{
    hid_t sp = H5Screate_simple(1, &total, NULL);
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t ds = H5Dcreate2(loc, name, H5T_NATIVE_DOUBLE, sp, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    herr_t rc = ds >= 0 ? 0 : -1;
    if (ds >= 0) {
        hid_t ms = H5Screate_simple(1, &n, NULL);
        if (n > 0)
            H5Sselect_hyperslab(sp, H5S_SELECT_SET, &off, NULL, &n, NULL);
        else
            H5Sselect_none(sp), H5Sselect_none(ms);
        hid_t dx = xfer();
        rc = H5Dwrite(ds, H5T_NATIVE_DOUBLE, ms, sp, dx, data);
        H5Pclose(dx);
        H5Sclose(ms);
        H5Dclose(ds);
    }
    H5Pclose(lcpl);
    H5Sclose(sp);
    return rc < 0 ? -1 : 0;
}

/* A text of any length as a scalar string dataset (attributes are
 * limited in size; provenance must not be). */
int rdsph_h5_text_ds(hid_t loc, const char *name, const char *val)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, strlen(val) + 1);
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t ds = H5Dcreate2(loc, name, t, sp, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    herr_t rc = ds >= 0 ? write_all(ds, t, val) : -1;
    if (ds >= 0)
        H5Dclose(ds);
    H5Pclose(lcpl);
    H5Sclose(sp);
    H5Tclose(t);
    return rc < 0 ? -1 : 0;
}

void rdsph_h5_attr_str(hid_t obj, const char *name, const char *val)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, strlen(val) + 1);
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, t, val);
    H5Aclose(a);
    H5Sclose(sp);
    H5Tclose(t);
}

void rdsph_h5_attr_num(hid_t obj, const char *name, double v)
{
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(obj, name, H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_DOUBLE, &v);
    H5Aclose(a);
    H5Sclose(sp);
}

/* A scalar 64-bit integer attribute. */
void rdsph_h5_attr_int(hid_t obj, const char *name, long long v)
{
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(obj, name, H5T_NATIVE_LLONG, sp, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_LLONG, &v);
    H5Aclose(a);
    H5Sclose(sp);
}

/* n values of an attribute array (type: native double or int) */
int rdsph_h5_attr_vec(hid_t obj, const char *name, hid_t type, hsize_t n, const void *v)
{
    static const int izero = 0;
    static const double dzero = 0;
    if (n == 0) /* an empty array as one zero */
        n = 1, v = type == H5T_NATIVE_INT ? (const void *)&izero : (const void *)&dzero;
    hid_t sp = H5Screate_simple(1, &n, NULL);
    hid_t a = H5Acreate2(obj, name, type, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t rc = a >= 0 ? H5Awrite(a, type, v) : -1;
    if (a >= 0)
        H5Aclose(a);
    H5Sclose(sp);
    return rc < 0 ? -1 : 0;
}

/* Read attribute array `name` of n values (exactly n), or -1. */
int rdsph_output_attr_read(hid_t obj, const char *name, hid_t type, hsize_t n, void *v)
{
    if (H5Aexists(obj, name) <= 0)
        return -1;
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    hid_t sp = a >= 0 ? H5Aget_space(a) : -1;
    hssize_t got = sp >= 0 ? H5Sget_simple_extent_npoints(sp) : -1;
    herr_t rc = got == (hssize_t)(n ? n : 1) ? H5Aread(a, type, v) : -1;
    if (sp >= 0)
        H5Sclose(sp);
    if (a >= 0)
        H5Aclose(a);
    return rc < 0 ? -1 : 0;
}

int rdsph_h5_write_ds(hid_t loc, const char *name, hid_t type, int rank, const hsize_t *dims,
                      const void *data)
{
    hid_t sp = H5Screate_simple(rank, dims, NULL);
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t ds = H5Dcreate2(loc, name, type, sp, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    herr_t rc = ds >= 0 ? write_all(ds, type, data) : -1;
    if (ds >= 0)
        H5Dclose(ds);
    H5Pclose(lcpl);
    H5Sclose(sp);
    return rc < 0 ? -1 : 0;
}

#define RDSPH_H5_CHUNK 65536 /* rows a chunk, at most */

/* A dataset chunked (at most 64 Ki rows a chunk) and compressed
 * (shuffle + deflate at level, output.compression, where HDF5 has deflate;
 * level 0: contiguous and raw), with its `units` attribute.  Fields are mostly runs of equal values
 * (zero in the solid, zero off the band), which deflate removes; level 1 costs about as much time
 * as writing the raw bytes (docs/output-format.md). */
static hid_t create_z(hid_t loc, const char *name, hid_t type, int rank, const hsize_t *dims,
                      int level)
{
    hid_t sp = H5Screate_simple(rank, dims, NULL);
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    hsize_t chunk[2] = {dims[0] < RDSPH_H5_CHUNK ? dims[0] : RDSPH_H5_CHUNK,
                        rank > 1 ? dims[1] : 1};
    if (dims[0] > 0 && level > 0 && !share.rows) { /* a shared file: contiguous, raw */
        H5Pset_chunk(dcpl, rank, chunk);
        if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
            H5Pset_shuffle(dcpl);
            H5Pset_deflate(dcpl, (unsigned)level);
        }
    }
    hid_t ds = H5Dcreate2(loc, name, type, sp, lcpl, dcpl, H5P_DEFAULT);
    H5Pclose(dcpl);
    H5Pclose(lcpl);
    H5Sclose(sp);
    return ds;
}

/* the units attribute, and the dataset closed; rc as written */
static int close_z(hid_t ds, const char *units, herr_t rc)
{
    if (ds >= 0) {
        if (units)
            rdsph_h5_attr_str(ds, "units", units);
        H5Dclose(ds);
    }
    return ds < 0 || rc < 0 ? -1 : 0;
}

/* Whether rdsph filters a compressed dataset of rows rows itself
 * (write_chunks): a file of one writer, with HDF5's deflate filter to read
 * it back. */
static int own_filters(hsize_t rows, int level)
{
    return rows > 0 && level > 0 && !share.rows && H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0;
}

/* zlib's stream of src (n bytes) into dst (room *len), deflate at level
 * with strategy: Z_RLE (run-length matches only) for the fields, whose
 * shuffled bytes are runs of equal bytes (the high bytes of the values,
 * the zeros off the band and in the solid): on porous Case 2's fields 2-3x
 * faster than the default matching and 5-10 % smaller; the default for
 * the positions, whose rows repeat (a third of the size).  Any inflate
 * reads either. */
static int deflate_chunk(unsigned char *dst, uLongf *len, const unsigned char *src, size_t n,
                         int level, int strategy)
{
    z_stream zs;
    memset(&zs, 0, sizeof zs);
    if (deflateInit2(&zs, level, Z_DEFLATED, 15, 8, strategy) != Z_OK)
        return -1;
    zs.next_in = (unsigned char *)src, zs.avail_in = (uInt)n;
    zs.next_out = dst, zs.avail_out = (uInt)*len;
    const int rc = deflate(&zs, Z_FINISH);
    *len = zs.total_out;
    deflateEnd(&zs);
    return rc == Z_STREAM_END ? 0 : -1;
}

/* The chunks of a dataset made by create_z (rows x cols elements of esize
 * bytes, RDSPH_H5_CHUNK rows a chunk), filtered by the threads and written
 * whole (H5Dwrite_chunk): what HDF5's shuffle and deflate filters store
 * (the bytes of the elements by significance, then a zlib stream), so
 * every reader decodes them as usual, in the wall time of a fraction of the
 * chunks (a 1M-particle field: 0.3 s by HDF5's filters on one core).  A
 * chunk's bytes depend only on its data: the file does not depend on the
 * thread count.  Chunks past the end are padded with HDF5's fill value, 0. */
static herr_t write_chunks(hid_t ds, const void *data, size_t esize, hsize_t rows, hsize_t cols,
                           int level, int strategy, hsize_t first, hsize_t all)
{
    const hsize_t crow = all < RDSPH_H5_CHUNK ? all : RDSPH_H5_CHUNK;
    const size_t cbytes = (size_t)(crow * cols) * esize, n = (size_t)(crow * cols);
    const long nch = (long)((rows + crow - 1) / crow);
    const long group = 8; /* chunks in memory at once */
    const uLong bound = compressBound((uLong)cbytes);
    unsigned char *raw = malloc((size_t)group * cbytes), *z = malloc((size_t)group * bound);
    uLongf *zlen = malloc(sizeof(uLongf) * (size_t)group);
    int fail = !raw || !z || !zlen;
    for (long c0 = 0; !fail && c0 < nch; c0 += group) {
        const long m = nch - c0 < group ? nch - c0 : group;
#pragma omp parallel for schedule(dynamic, 1) reduction(| : fail)
        for (long c = 0; c < m; c++) {
            const size_t r0 = (size_t)(c0 + c) * (size_t)crow;
            const size_t have =
                ((size_t)rows - r0 < (size_t)crow ? (size_t)rows - r0 : (size_t)crow) *
                (size_t)cols;
            const unsigned char *src = (const unsigned char *)data + r0 * (size_t)cols * esize;
            unsigned char *dst = raw + (size_t)c * cbytes;
            for (size_t j = 0; j < esize; j++) /* the shuffle */
                for (size_t i = 0; i < n; i++)
                    dst[j * n + i] = i < have ? src[i * esize + j] : 0;
            zlen[c] = bound;
            fail |=
                deflate_chunk(z + (size_t)c * bound, &zlen[c], dst, cbytes, level, strategy) != 0;
        }
        for (long c = 0; !fail && c < m; c++) {
            const hsize_t off[2] = {first + (hsize_t)(c0 + c) * crow, 0};
            fail =
                H5Dwrite_chunk(ds, H5P_DEFAULT, 0, off, (size_t)zlen[c], z + (size_t)c * bound) < 0;
        }
    }
    free(raw), free(z), free(zlen);
    return fail ? -1 : 0;
}

int rdsph_h5_write_z(hid_t loc, const char *name, hid_t type, int rank, const hsize_t *dims,
                     const void *data, const char *units, int level)
{
    hid_t ds = create_z(loc, name, type, rank, dims, level);
    const int filtered = own_filters(dims[0], level);
    herr_t rc = ds < 0     ? -1
                : filtered ? write_chunks(ds, data, H5Tget_size(type), dims[0],
                                          rank > 1 ? dims[1] : 1, level, Z_RLE, 0, dims[0])
                           : write_all(ds, type, data);
    return close_z(ds, units, rc);
}

/* A rows x cols dataset of doubles written in pieces: fill(ctx, r0, nr,
 * buf) puts rows r0 to r0 + nr - 1 into buf (room for `room` doubles), so
 * that a large array need not exist whole in memory (the positions of the
 * particles).  Pieces are whole chunks of the dataset. */
int rdsph_h5_write_rows(hid_t loc, const char *name, hsize_t rows, hsize_t cols,
                        void (*fill)(void *ctx, hsize_t r0, hsize_t nr, double *buf), void *ctx,
                        double *buf, size_t room, const char *units, int level)
{
    return rdsph_h5_write_rows_as(loc, name, H5T_NATIVE_DOUBLE, rows, cols, fill, ctx, buf, room,
                                  units, level);
}

int rdsph_h5_write_rows_as(hid_t loc, const char *name, hid_t type, hsize_t rows, hsize_t cols,
                           void (*fill)(void *ctx, hsize_t r0, hsize_t nr, double *buf), void *ctx,
                           double *buf, size_t room, const char *units, int level)
{
    const hsize_t dims[2] = {rows, cols}, crow = rows < 65536 ? rows : 65536;
    hid_t ds = create_z(loc, name, type, 2, dims, level);
    hsize_t piece = crow > 0 ? (hsize_t)room / cols / crow * crow : 0;
    if (piece == 0)
        piece = (hsize_t)room / cols;
    herr_t rc = ds >= 0 && (piece > 0 || rows == 0) ? 0 : -1;
    hid_t sp = ds >= 0 ? H5Dget_space(ds) : -1;
    /* a shared file: this rank's rows, in as many pieces as the largest
     * rank's (the writes are collective) */
    const hsize_t a = share.rows ? share.r0 : 0, b = share.rows ? share.r1 : rows;
    hsize_t pieces = piece > 0 ? (b - a + piece - 1) / piece : 0;
#ifdef H5_HAVE_PARALLEL
    if (share.rows) {
        unsigned long long mine = pieces, most = 0;
        MPI_Allreduce(&mine, &most, 1, MPI_UNSIGNED_LONG_LONG, MPI_MAX, MPI_COMM_WORLD);
        pieces = most;
    }
#endif
    /* the pieces' chunks filtered by the threads, where the pieces are
     * whole chunks */
    const int filtered = own_filters(rows, level) && piece % crow == 0;
    hid_t dx = xfer();
    for (hsize_t k = 0; rc >= 0 && k < pieces; k++) {
        const hsize_t r0 = a + k * piece;
        const hsize_t nr = r0 >= b ? 0 : b - r0 < piece ? b - r0 : piece;
        const hsize_t start[2] = {r0, 0}, count[2] = {nr, cols};
        if (nr)
            fill(ctx, r0, nr, buf);
        if (filtered) {
            rc = write_chunks(ds, buf, H5Tget_size(type), nr, cols, level, Z_DEFAULT_STRATEGY, r0,
                              rows);
            continue;
        }
        hid_t ms = H5Screate_simple(2, count, NULL);
        if (nr)
            rc = H5Sselect_hyperslab(sp, H5S_SELECT_SET, start, NULL, count, NULL);
        else
            H5Sselect_none(sp), H5Sselect_none(ms);
        if (rc >= 0)
            rc = H5Dwrite(ds, type, ms, sp, dx, buf);
        H5Sclose(ms);
    }
    H5Pclose(dx);
    if (sp >= 0)
        H5Sclose(sp);
    return close_z(ds, units, rc);
}

int rdsph_h5_field(hid_t loc, const char *name, const double *v, size_t n, const char *units,
                   int level)
{
    const hsize_t d[1] = {n};
    return rdsph_h5_write_z(loc, name, H5T_NATIVE_DOUBLE, 1, d, v, units, level);
}

/* Append v to the 1-D extendible dataset `name` (created on first use). */
int rdsph_h5_append1(hid_t fid, const char *name, hid_t type, const void *v, hsize_t at,
                     const char *units)
{
    hid_t ds;
    if (H5Lexists(fid, name, H5P_DEFAULT) > 0)
        ds = H5Dopen2(fid, name, H5P_DEFAULT);
    else {
        hsize_t d0 = 0, dmax = H5S_UNLIMITED, ch = 256;
        hid_t sp = H5Screate_simple(1, &d0, &dmax);
        hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
        H5Pset_chunk(dcpl, 1, &ch);
        ds = H5Dcreate2(fid, name, type, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
        H5Pclose(dcpl);
        H5Sclose(sp);
        if (ds >= 0 && units)
            rdsph_h5_attr_str(ds, "units", units);
    }
    if (ds < 0)
        return -1;
    hsize_t n = at + 1, one = 1;
    herr_t rc = H5Dset_extent(ds, &n);
    hid_t fs = H5Dget_space(ds);
    rc |= H5Sselect_hyperslab(fs, H5S_SELECT_SET, &at, NULL, &one, NULL);
    hid_t ms = H5Screate_simple(1, &one, NULL);
    if (share.rows && share.rank != 0) /* rank 0's element (collective) */
        H5Sselect_none(fs), H5Sselect_none(ms);
    hid_t dx = xfer();
    rc |= H5Dwrite(ds, type, ms, fs, dx, v);
    H5Pclose(dx);
    H5Sclose(ms);
    H5Sclose(fs);
    H5Dclose(ds);
    return rc < 0 ? -1 : 0;
}

/* The index datasets (output_times, output_steps) holding exactly the n
 * outputs given (a restart drops a cut one; files of rdsph 0.1 had none). */
int rdsph_output_index_rewrite(hid_t fid, const double *times, const long long *steps, hsize_t n)
{
    int rc = 0;
    for (hsize_t i = 0; i < n && !rc; i++) {
        rc |= rdsph_h5_append1(fid, "output_times", H5T_NATIVE_DOUBLE, &times[i], i, "time");
        rc |= rdsph_h5_append1(fid, "output_steps", H5T_NATIVE_LLONG, &steps[i], i, "1");
    }
    static const char *const names[] = {"output_times", "output_steps"};
    for (int i = 0; i < 2; i++)
        if (H5Lexists(fid, names[i], H5P_DEFAULT) > 0) {
            hid_t ds = H5Dopen2(fid, names[i], H5P_DEFAULT);
            rc |= ds < 0 || H5Dset_extent(ds, &n) < 0 ? -1 : 0;
            if (ds >= 0)
                H5Dclose(ds);
        }
    return rc;
}
