/* converge.h — what converge.c (the ladder, the estimates, the report)
 * and converge_interp.c (the finest level interpolated onto a coarser
 * one's particles) share.  Private to core/cli. */
#ifndef RDSPH_CONVERGE_H
#define RDSPH_CONVERGE_H

#include <stddef.h>

#include "../case/case.h"

#define MAXLEV  8
#define MAXF    16
#define MAXT    64
#define MAXSETS 64

typedef struct field {
    char kind; /* 'C' or 'G' */
    int sp;
    char name[RDSPH_NAMELEN + 4];
} field;

typedef struct level {
    double dx, wall;
    long steps;
    size_t nint;
    int n[3], dim;
    double cost_pow; /* the cost's power of 1/dx the scheme predicts (converge_predict) */
    double lo[3];
    int nt;
    double t[MAXT];
    double *F[MAXT][MAXF];   /* field values over interior particles, lattice order */
    double *ref[MAXT];       /* the hollow-cylinder reference of species 0, or NULL */
    unsigned char *ok[MAXF]; /* the particle evolves and carries the field */
    double *A[MAXF];         /* G: interface area per particle */
    const field *fl;
    int nf;
    double d[MAXT][MAXF], e[MAXT][MAXF], p[MAXT][MAXF], pu[MAXT][MAXF], truth[MAXT][MAXF];
} level;

/* The interpolation of the finest level onto a coarser one's particles,
 * per field: for each coarse particle that evolves, fine particle indices
 * and weights (rows of a sparse matrix). */
typedef struct interp {
    size_t n;    /* coarse particles compared */
    size_t *pt;  /* their indices */
    size_t *row; /* n + 1 offsets */
    size_t *col;
    double *w;
} interp;

int rdsph_converge_interp_build(interp *I, const level *v, const level *F, int f);
void rdsph_converge_interp_free(interp *I);

/* time.bulk: auto's choice at the finest spacing dx, added to the
 * overrides (sets, *nsets of MAXSETS) so that every level takes it
 * (converge_interp.c); 0, or the case's error code (printed). */
int rdsph_converge_pin_scheme(const char *file, const char **sets, int *nsets, double dx);

#endif
