/* surface_diffusion.h — the state shared by surface_diffusion.c and its
 * naive twin (private to those two files). */
#ifndef RDSPH_SURFACE_DIFFUSION_H
#define RDSPH_SURFACE_DIFFUSION_H

#include "effect.h"

/* Four doubles in one register (GCC and clang vector extension): a
 * vector (x, y, z, 0) of eq. (9) and eq. (10) is one load and one FMA. */
typedef double rdsph_v4 __attribute__((vector_size(32)));

typedef struct surfdiff {
    const rdsph_scene *sc;
    const rdsph_band *b;
    int k, ns;
    int diffuse[RDSPH_MODEL_MAX_SLOTS]; /* slot has surface diffusion */
    double Ds[RDSPH_MODEL_MAX_SLOTS];
    int sp[RDSPH_MODEL_MAX_SLOTS]; /* species of each slot */
    int tangential;                /* project on the tangent plane (band normals exist) */
    double *lam;                   /* 3 nb: lambda_i of eq. (9) */
    rdsph_v4 *lam4;                /* nb: lambda_i of the fast path, padded to 4 lanes */
    rdsph_v4 *wq;                  /* lap_q e_q per stencil entry (eq. (9) and eq. (10)) */
    double *ginv;                  /* nbi: dim / sum_j r_ij^2 lap_j, eq. (10) (0: no neighbour) */
    double *dm;                    /* nb: rate of one slot */
    double *old;                   /* nb per diffused slot: m before the step (restore) */
    int heun;                      /* second order in time (multirate steps): Heun's method */
    double *mstar, *gstar, *dm2;   /* its predictor stage (nb each) */
} surfdiff;

/* dm = L(G) for one slot's diffusivity: the fast sweep or the naive twin's. */
typedef void (*rdsph_surface_rate)(const surfdiff *sd, double Ds, const double *G, double *dm);

/* One step of slot a with the rate L: forward Euler, or (sd->heun) Heun's
 * method, m* = m + dt L(G), G* = eq. (11) of m*, m += dt (L(G) + L(G*)) / 2;
 * the old values are kept for rdsph_surface_diffusion_check. */
int rdsph_surface_diffusion_slot(surfdiff *sd, rdsph_ctx *ctx, int a, double dt,
                                 rdsph_surface_rate L);

/* m += dt dm for slot a, keeping the old values; then (after all slots)
 * rdsph_surface_diffusion_check restores every slot if any m is not finite. */
void rdsph_surface_diffusion_update(surfdiff *sd, double *m, int a, double dt);
int rdsph_surface_diffusion_check(surfdiff *sd, rdsph_ctx *ctx, rdsph_fail *err);

#endif
