/* output.h — HDF5 output with an XDMF file beside it, and readers used by
 * `rdsph profile` and `rdsph series`. */
#ifndef RDSPH_OUTPUT_H
#define RDSPH_OUTPUT_H

#include "../integrate/sim.h"

typedef struct rdsph_refcache rdsph_refcache;
/* The time series of an output (series.c): rows of ncol scalars named in
 * name, recorded between steps, written to /series at each output. */
#define RDSPH_SERIES_MAX 2048 /* columns */
typedef struct rdsph_series {
    int ncol, nled;             /* columns; of them, the ledger's */
    char (*name)[160];          /* RDSPH_LEDGER_NAME each */
    double every, next;         /* time between rows; the next row's time */
    double *rows;               /* nrows x ncol */
    size_t nrows, cap, written; /* rows held; room; rows already in the file */
    int started;
    double last_t, last_inflow[RDSPH_MAXSP];
    double flux[6 + RDSPH_MAXRES][RDSPH_MAXSP];   /* each source's flux at the last row */
    double src_in[6 + RDSPH_MAXRES][RDSPH_MAXSP]; /* each source's inflow so far */
    /* per species, the pairs of a held particle and a free one (built at
     * the first row that needs them): i, j, coefficient, source */
    long *pi[RDSPH_MAXSP], *pj[RDSPH_MAXSP];
    double *pc[RDSPH_MAXSP];
    int *ps[RDSPH_MAXSP];
    size_t npairs[RDSPH_MAXSP];
    int built[RDSPH_MAXSP];
} rdsph_series;

typedef struct rdsph_output {
    long long fid; /* hid_t */
    char *path, *xmf;
    int nsteps;
    double times[RDSPH_MAX_OUTPUTS];
    size_t nint;
    long *lat; /* interior particle -> lattice index */
    double *buf;
    /* a distributed run (par.h): rank 0 writes the file; each rank fills
     * its particles [q0, q1) of the serial order in buf and sends them */
    int root;
    size_t q0, q1;
    long *qa;         /* every rank's range: [qa[r], qa[r + 1]) */
    long xmf_end;     /* offset of the XDMF trailer: the next step's grid goes there */
    int vertex;       /* the file has particles/vertex, the XDMF topology's cells */
    int lock;         /* the lock file's descriptor + 1 (lock.c); 0: none */
    rdsph_series ser; /* the time series (series.c) */
    char *lockname;   /* and its name */
    /* The raw state to store for a restart when it differs from the fields
     * written (an interrupt between multirate steps: the fields are
     * synchronised, the run's own state is not); NULL: the fields. */
    const struct rdsph_snapshot *raw;
    double wall0, opened; /* run seconds before this process; when it opened the file */
    rdsph_refcache *refc; /* output.reference's series, built at the first output */
    /* fields of its own a command adds to every output (rdsph upscale's
     * flux): /steps/NNNNNN/NAME from a lattice-indexed array, an XDMF
     * attribute of the same name; NULL names end the list */
    struct {
        const char *name, *units;
        const double *f;
    } extra[4];
} rdsph_output;

/* What a restart needs besides C: the surface masses of every band and the
 * multirate counters of every effect, as the run holds them. */
/* The series (series.c): set up for s (columns named, no rows); fini;
 * record a row when its time has come (force: now, unless this time is
 * recorded); write the rows not yet in fid's /series (collective in a
 * distributed file); on a restart at time t, read them back up to t. */
int rdsph_series_init(rdsph_series *q, const rdsph_sim *s);
void rdsph_series_fini(rdsph_series *q);
int rdsph_series_record(rdsph_series *q, rdsph_sim *s, int force);
int rdsph_series_write(rdsph_series *q, long long fid, const rdsph_sim *s);
int rdsph_series_resume(rdsph_series *q, long long fid, double t);

/* The images and plugins the case reads, one line each: KIND NAME BYTES
 * HASH PATH (inputs.c); malloc'd, NULL when out of memory. */
char *rdsph_inputs_manifest(const rdsph_case *c);
/* 0 when two manifests agree; else 1 and the first difference in msg. */
int rdsph_inputs_differ(const char *stored, const char *now, char *msg, size_t len);

/* One writer per output (lock.c): lock OUT.h5.lock, or refuse with exit 2
 * naming the process that holds it; unlock removes it (close does). */
int rdsph_output_lock(rdsph_output *o, const char *path, rdsph_err *err);
void rdsph_output_unlock(rdsph_output *o);

typedef struct rdsph_snapshot {
    double *m[RDSPH_MAXIF][RDSPH_MODEL_MAX_SLOTS], *G[RDSPH_MAXIF][RDSPH_MODEL_MAX_SLOTS];
    int due[RDSPH_PLAN_MAX];
    int win[RDSPH_PLAN_MAX]; /* multirate windows: 2 win + wsync */
    double pending[RDSPH_PLAN_MAX];
    /* the bulk fields, only while a Strang-split exchange has a closing
     * half pending (the synchronised C differs from the run's own) */
    double *C[RDSPH_MAXSP];
} rdsph_snapshot;

/* rdsph_output_resume on the ranks of a distributed run (collective):
 * rank 0 reads the file, each rank takes its particles and band entries;
 * in a serial run rdsph_output_resume. */
int rdsph_output_resume_par(rdsph_output *o, const char *path, rdsph_sim *s, rdsph_err *err);

/* The surface area per particle of species sp in o->buf (rank 0's
 * complete: collective); 0 if no interface carries sp. */
int rdsph_output_surface_area(rdsph_output *o, const rdsph_sim *s, int sp);

/* Copy the run's state into q (allocating); restore it; free it. */
int rdsph_snapshot_take(rdsph_snapshot *q, const rdsph_sim *s);
void rdsph_snapshot_restore(const rdsph_snapshot *q, rdsph_sim *s);
void rdsph_snapshot_free(rdsph_snapshot *q);

/* Continue in an existing output: keep its complete outputs (each holds
 * the whole state, written last is the attribute "complete"), drop any
 * cut one, load the last into s (C, surface masses, t, step, inflow,
 * multirate counters; Gamma recomputed) and rewrite the XDMF file.  The
 * case must be the one the file was written with (time.end and the output
 * times may differ).  Exit code 2 on a mismatch. */
int rdsph_output_resume(rdsph_output *o, const char *path, rdsph_sim *s, rdsph_err *err);

/* Refuse an output path (or its XDMF sibling) that is one of the case's
 * inputs: the case file, a plugin, a voxel image (exit 2). */
int rdsph_output_check_path(const rdsph_case *c, const char *path, rdsph_err *err);

/* Refuse an output.reference that does not apply to the case (exit 2,
 * at the key's line and column). */
int rdsph_output_reference_check(const rdsph_case *c, rdsph_err *err);

/* Create OUT.h5 (and OUT.xmf) and write particles and attributes. */
int rdsph_output_open(rdsph_output *o, const char *path, const rdsph_sim *s, rdsph_err *err);
/* Write the fields at the current time and flush the file. */
int rdsph_output_write(rdsph_output *o, const rdsph_sim *s, rdsph_err *err);
/* Close (flushing); -1 if HDF5 could not write what it held. */
int rdsph_output_close(rdsph_output *o);

/* The axis profiles of the case's geometry follow, one rule for the
 * output's natural_axis attribute (rdsph plot, rdsph profile), the run's
 * closing hint and rdsph compare's profiles: "r" (2D, the distance from the
 * common centre of its disks and annuli), "rs" (3D spheres and shells),
 * "rc" (3D cylinders along z), else the axis of a fixed-value face (z, y, x
 * preferred in that order), else z in 3D and x in 2D; centre for the radii
 * (the domain centre otherwise). */
const char *rdsph_output_natural_axis(const struct rdsph_case *c, double centre[3]);

#endif
