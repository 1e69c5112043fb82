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
/* The XDMF file after output o->nsteps - 1 (the whole file when
 * o->xmf_end is 0). */
int rdsph_output_xmf(rdsph_output *o, const rdsph_sim *s, rdsph_err *err);
/* Read attribute array `name` of exactly n values, or -1. */
int rdsph_output_attr_read(hid_t obj, const char *name, hid_t type, hsize_t n, void *v);

#endif
