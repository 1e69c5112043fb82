/* output.h — HDF5 output with an XDMF file beside it, and readers used by
 * `rdsph profile` and `rdsph series`. */
#ifndef RDSPH_OUTPUT_H
#define RDSPH_OUTPUT_H

#include "../integrate/sim.h"

typedef struct rdsph_output {
    long long fid; /* hid_t */
    char *path, *xmf;
    int nsteps;
    double times[RDSPH_MAX_OUTPUTS];
    size_t nint;
    long *lat; /* interior particle -> lattice index */
    double *buf;
    long xmf_end; /* offset of the XDMF trailer: the next step's grid goes there */
} rdsph_output;

/* Refuse an output path (or its XDMF sibling) that is one of the case's
 * inputs: the case file, a plugin, a voxel image (exit 2). */
int rdsph_output_check_path(const rdsph_case *c, const char *path, rdsph_err *err);

/* Create OUT.h5 (and OUT.xmf) and write particles and attributes. */
int rdsph_output_open(rdsph_output *o, const char *path, const rdsph_sim *s, rdsph_err *err);
/* Write the fields at the current time and flush the file. */
int rdsph_output_write(rdsph_output *o, const rdsph_sim *s, rdsph_err *err);
void rdsph_output_close(rdsph_output *o);

#endif
