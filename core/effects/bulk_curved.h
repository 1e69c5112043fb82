/* bulk_curved.h — the weighted pairs beside curved walls (bulk_curved.c)
 * and the sharp sinks of those walls that carry an interface
 * (bulk_sharp.c): what the two files share. */
#ifndef RDSPH_BULK_CURVED_H
#define RDSPH_BULK_CURVED_H

#include "bulk_diffusion.h"

typedef struct {
    long n;               /* particles */
    long *idx;            /* their lattice indices, ascending */
    double (*nrm)[3], *s; /* normal into the wall, s_i = -d_i / dx */
    double ih;            /* 1 / dx */
    int nc;               /* conditions per particle */
    int nbase;            /* of them the bare wall's (3 in 2D, 6 in 3D); the rest a sharp wall's */
    unsigned char *sharp; /* per particle: a wall whose band takes its flux as the sharp sink */
    double *kap;          /* there, the wall's curvature (band_wall.c's) */
    long np;              /* pairs */
    long *pa, *pb;        /* their ends (positions in idx) */
    int *pk, *pkb;        /* stencil entry of pa's and of pb's (pb -1: a pair with its own
                             mirror image, one end) */
    double *iw;           /* per pair: 1 / its weight in the norm of x */
    double *G;            /* per pair and end: the conditions' coefficients (coefficients()) */
    double mu;
} curved;

/* psi(x_a + e) - psi(x_a), in units of dx: the wall's own field
 * (band_wall.c: unit gradient into the fluid, curvature kap) */
double rdsph_bulk_sharp_psi(const curved *w, int dim, long a, const double *e);
/* 1 if particle i's wall carries a band that takes species sp's flux as
 * the sharp sink, -1 if it carries one that does not, 0 if none */
int rdsph_bulk_sharp_wall(const rdsph_scene *sc, int sp, long i);
/* the sharp sinks with the factors into b->cv_sink, the plan's counts;
 * a0, a1: this rank's particles of w; -1 if out of memory (collective) */
int rdsph_bulk_sharp_sinks(bulk *b, const curved *w, long a0, long a1);

#endif
