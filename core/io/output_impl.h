/* output_impl.h — what output.c shares with restart.c (private to core/io). */
#ifndef RDSPH_OUTPUT_IMPL_H
#define RDSPH_OUTPUT_IMPL_H

#include <hdf5.h>

#include "output.h"

/* The file-access properties of every output (format, metadata cache). */
hid_t rdsph_output_fapl(void);
/* o->path and o->xmf (OUT.h5 -> OUT.xmf); o->lat and the field buffer. */
int rdsph_output_paths(rdsph_output *o, const char *path);
int rdsph_output_lattice(rdsph_output *o, const rdsph_sim *s);
/* share.c: this rank's share of band b's band-order datasets (its own
 * entries: n of them at *off), returning the band's total (collective). */
long rdsph_output_band_share(const rdsph_sim *s, const rdsph_band *b, long *off, long *n);
/* The file-access properties of a distributed run's file (MPI-IO on every
 * rank), else rdsph_output_fapl's; the datasets' shares of the particles
 * (rdsph_h5_share) for output o. */
hid_t rdsph_output_fapl_par(const rdsph_lattice *L);
void rdsph_output_shared(const rdsph_output *o, const rdsph_sim *s);
/* The XDMF file after output o->nsteps - 1 (the whole file when
 * o->xmf_end is 0). */
int rdsph_output_xmf(rdsph_output *o, const rdsph_sim *s, rdsph_err *err);
/* Read attribute array `name` of exactly n values, or -1. */
int rdsph_output_attr_read(hid_t obj, const char *name, hid_t type, hsize_t n, void *v);

/* A distributed run's file (par.h), written collectively: datasets of
 * `rows` rows (the particles) each rank's rows [r0, r1), any other one
 * rank 0's; raw and contiguous (HDF5's parallel writes of filtered data
 * are not used).  rows 0: a serial file, as written by one process. */
void rdsph_h5_share(long long rows, long long r0, long long r1, int rank);
/* A 1-D dataset of `total` doubles of which this rank writes [off, off + n)
 * (collective in a shared file). */
int rdsph_h5_write_part(hid_t loc, const char *name, hsize_t total, hsize_t off, hsize_t n,
                        const double *data);

/* HDF5 writing helpers (output.c, describe.c). */
int rdsph_h5_text_ds(hid_t loc, const char *name, const char *val);
void rdsph_h5_attr_str(hid_t obj, const char *name, const char *val);
void rdsph_h5_attr_num(hid_t obj, const char *name, double v);
void rdsph_h5_attr_int(hid_t obj, const char *name, long long v);
int rdsph_h5_attr_vec(hid_t obj, const char *name, hid_t type, hsize_t n, const void *v);
int rdsph_h5_attr_strs(hid_t obj, const char *name, const char *const *v, int n);
int rdsph_h5_write_ds(hid_t loc, const char *name, hid_t type, int rank, const hsize_t *dims,
                      const void *data);
int rdsph_h5_write_z(hid_t loc, const char *name, hid_t type, int rank, const hsize_t *dims,
                     const void *data, const char *units, int level);
int rdsph_h5_field(hid_t loc, const char *name, const double *v, size_t n, const char *units,
                   int level);
int rdsph_h5_write_rows(hid_t loc, const char *name, hsize_t rows, hsize_t cols,
                        void (*fill)(void *ctx, hsize_t r0, hsize_t nr, double *buf), void *ctx,
                        double *buf, size_t room, const char *units, int level);
/* The same for a dataset of type (an element the size of a double or
 * less: fill writes them into buf as that type). */
int rdsph_h5_write_rows_as(hid_t loc, const char *name, hid_t type, hsize_t rows, hsize_t cols,
                           void (*fill)(void *ctx, hsize_t r0, hsize_t nr, double *buf), void *ctx,
                           double *buf, size_t room, const char *units, int level);
/* Append v at index `at` of the extendible 1-D dataset name (created on
 * first use with its units). */
int rdsph_h5_append1(hid_t fid, const char *name, hid_t type, const void *v, hsize_t at,
                     const char *units);
int rdsph_output_index_rewrite(hid_t fid, const double *times, const long long *steps, hsize_t n);

/* describe.c: units of a dataset kind ('C', 'G', 'A' area, 'm' mass,
 * 'x' length, else "1"); the tables and the reference (output.reference)
 * of a new output; the reference at one output. */
const char *rdsph_output_units(char kind, int d);
int rdsph_output_describe(hid_t fid, const rdsph_sim *s);
int rdsph_output_reference_step(hid_t g, rdsph_output *o, const rdsph_sim *s);
void rdsph_output_reference_free(rdsph_output *o);

#endif
