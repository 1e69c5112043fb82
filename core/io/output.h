/* output.h — HDF5 output with an XDMF file beside it, and readers used by
 * `rdsph profile` and `rdsph series`. */
#ifndef RDSPH_OUTPUT_H
#define RDSPH_OUTPUT_H

#include "../integrate/sim.h"

typedef struct rdsph_output {
    long long fid; /* hid_t */
    char *path, *xmf;
    int nsteps;
    double times[4096];
    size_t nint;
    long *lat; /* interior particle -> lattice index */
    double *buf;
} rdsph_output;

/* Create OUT.h5 (and OUT.xmf) and write particles and attributes. */
int rdsph_output_open(rdsph_output *o, const char *path, const rdsph_sim *s, rdsph_err *err);
/* Write the fields at the current time and flush the file. */
int rdsph_output_write(rdsph_output *o, const rdsph_sim *s, rdsph_err *err);
void rdsph_output_close(rdsph_output *o);

#endif
