/* surface_diffusion.h — the state shared by surface_diffusion.c and its
 * naive twin (private to those two files). */
#ifndef RDSPH_SURFACE_DIFFUSION_H
#define RDSPH_SURFACE_DIFFUSION_H

#include "effect.h"
#include "par/balance.h"

typedef struct surfdiff {
    const rdsph_scene *sc;
    const rdsph_band *b;
    int k, ns;
    int diffuse[RDSPH_MODEL_MAX_SLOTS]; /* slot has surface diffusion */
    double Ds[RDSPH_MODEL_MAX_SLOTS];
    int sp[RDSPH_MODEL_MAX_SLOTS]; /* species of each slot */
    int tangential;                /* project on the tangent plane (band normals exist) */
    double *lam;                   /* 3 nb: lambda_i of eq. (9) (the naive twin's) */
    /* the fast sweeps (surface_diffusion.c), over the band's blocks */
    int npad;                       /* rows in pad: 9, or 12 (tangential) */
    int trow;                       /* the first of the 6 rows of T (surface_norm.c) */
    double *pad;                    /* rows of nbi + 1: S_x, S_y, S_z, (n_x, n_y, n_z,) T of
                                     * each interior band entry */
    int npair;                      /* the stencil's symmetric pairs (q, -q) */
    long poff[RDSPH_MAXSTENCIL];    /* offset of the pair's entry q (> 0) */
    double w[3][RDSPH_MAXSTENCIL];  /* lap_q e_q of it, each component */
    int cn[3];                      /* the pairs whose component d is not zero: */
    long coff[3][RDSPH_MAXSTENCIL]; /* their offsets */
    double cw[3][RDSPH_MAXSTENCIL]; /* and lap_q e_q,d */
    double *lc;                     /* lambda on the band's entries, a component a row of
                                     * nb + 1 (each spread into the lattice for its sweep) */
    double *cutacc;                 /* the cut entries' divergences, over the components */
    double *glat;                   /* a lattice field for G: the context's scratch */
    double *dm;                     /* nb: rate of one slot */
    double *old;                    /* nb per diffused slot: m before the step (restore) */
    int stages;                     /* 1 forward Euler; 2 Heun; >= 3 RKL2 (multirate steps) */
    rdsph_balance *shares;          /* 3: the threads' shares of the gradient's blocks, the
                                     * divergence's and the stages' averages' */
    double *mstar, *gstar, *dm2;    /* a stage's masses, G and rate (nb each) */
    double *mprev, *l0;             /* RKL2: the stage before, and the first rate */
    double *cutst;                  /* per band entry with cut pairs: S (3) and T (3 x 3) */
    /* `consistent` (surface_pairs.c): each interior entry's neighbours
     * (row of nbi + 1 starts, their band entries, weights) and the set-up's counts */
    long *prow;
    int *pcol;
    double *pw;
    long p_pairs, p_ent, p_lone, p_iters, p_damped, p_unmet;
    double p_resid;
    double *pos_d, *pos_s;   /* positivity (surface_positive.c): deficits, what is held */
    unsigned char *pos_near; /* and the entries within reach of a short one */
} surfdiff;

/* Eq. (10)'s normalisation at a band particle (surface_norm.c): T (A / V)
 * M^-1 / tau for its moment matrix M = sum lap e e^T over its band
 * neighbours and av = A / V; lambda = D_s T sum lap e (Gamma_j - Gamma_i). */
void rdsph_surface_norm(const rdsph_lattice *L, double M[3][3], double av, const double *n,
                        double T[3][3]);
/* The normal of band entry e for it: the geometry's, the band's, or NULL. */
const double *rdsph_surface_normal(const surfdiff *sd, long e, double *buf);

/* dm = L(G) for one slot's diffusivity: the fast sweep or the naive twin's. */
typedef void (*rdsph_surface_rate)(const surfdiff *sd, double Ds, const double *G, double *dm);

/* One step of slot a with the rate L: forward Euler; Heun's method
 * (stages 2), m* = m + dt L(G), G* = eq. (11) of m*, m += dt (L(G) +
 * L(G*)) / 2; or RKL2 (stages >= 3, docs/method.md), each stage's G the
 * eq. (11) average of its masses.  The old values are kept for
 * rdsph_surface_diffusion_check. */
int rdsph_surface_diffusion_slot(surfdiff *sd, rdsph_ctx *ctx, int a, double dt,
                                 rdsph_surface_rate L);

/* m += dt dm for slot a, keeping the old values; then (after all slots)
 * rdsph_surface_diffusion_check restores every slot if any m is not finite. */
void rdsph_surface_diffusion_update(surfdiff *sd, double *m, int a, double dt);
int rdsph_surface_diffusion_check(surfdiff *sd, rdsph_ctx *ctx, rdsph_err *err);

/* surface_cuts.c: the moments of band entry e's stencil over its band
 * neighbours that no thin wall cuts (cut its mask, or NULL), S = sum lap e
 * and M = sum lap e e^T; the cut particles' corrections built at set-up
 * (-1 if out of memory); lambda at them, and their divergence into dm. */
void rdsph_sd_moments(const surfdiff *sd, long e, const uint64_t *cut, double S[3], double M[3][3]);
int rdsph_sd_cut_build(surfdiff *sd);
void rdsph_sd_cut_lambda(const surfdiff *sd, double Ds);
void rdsph_sd_cut_divergence(const surfdiff *sd, int d, const double *f, double *dm);

/* surface_pairs.c: the consistent operator's weights (an input error on
 * MPI ranks or where a band particle has no normal; out of memory), and
 * its rate dm = D_s sum_j w_ij (G_j - G_i). */
int rdsph_sd_pairs_build(surfdiff *sd, rdsph_err *err);
void rdsph_sd_pairs_rate(const surfdiff *sd, double Ds, const double *G, double *dm);

/* surface_positive.c: after a step of slot a, every entry left below
 * zero refilled from its band neighbours (conservative; the count and the
 * mass moved into ctx), or a numerical failure where the neighbours hold
 * less than the deficit. */
int rdsph_surface_positive(surfdiff *sd, rdsph_ctx *ctx, int a, rdsph_err *err);

#endif
