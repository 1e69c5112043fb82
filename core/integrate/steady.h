/* steady.h — the steady state of a species' bulk diffusion: the field C
 * with dC/dt = 0 under the step's own operator (eq. (12) with its wall,
 * jump and Dirichlet treatment, bulk_operator.c), found by conjugate
 * gradients on the symmetric mass-weighted system, preconditioned by one
 * multigrid V-cycle of the lattice's face-neighbour Laplacian
 * (multigrid.h).  A part of the domain that no held value reaches (a
 * closed pore) comes to its mean.  Serial or
 * threaded; not on MPI ranks.  Private to the core. */
#ifndef RDSPH_STEADY_H
#define RDSPH_STEADY_H

#include "sim.h"

typedef struct rdsph_steady_stats {
    long unknowns;   /* particles solved for */
    long parts;      /* connected parts of the soluble particles under the operator's pairs */
    long closed;     /* ... of them that no held value reaches */
    long closed_n;   /* their particles */
    int levels;      /* of the multigrid hierarchy */
    int iterations;  /* conjugate-gradient iterations */
    double residual; /* the final |b - A x| / |b| (recomputed, not the recurrence's) */
    double seconds, setup_seconds;
} rdsph_steady_stats;

/* Solve for species sp of s into s->st.C[sp] to |r| <= rtol |b| in at most
 * maxit iterations (a part no held value reaches takes its mean).  label (np longs, or NULL)
 * receives each soluble interior particle's part (0, 1, ... in lattice order; -1 elsewhere).
 * progress: print a line each second of a long solve to stderr.  Returns
 * 0; RDSPH_ENUMERIC when it did not converge (the residual reached in
 * err); RDSPH_EINPUT when the species does not diffuse or the run is on
 * MPI ranks; RDSPH_EFAIL out of memory. */
int rdsph_steady_solve(rdsph_sim *s, int sp, double rtol, int maxit, int progress, long *label,
                       rdsph_steady_stats *st, rdsph_err *err);

/* The steady flux of species sp (mass per time) across the lattice plane
 * between layers m - 1 and m along axis ax, in the + direction: the sum
 * of the operator's pair fluxes that cross it (exact for its pairs, any
 * length), from C = s->st.C[sp].  No pair with a held particle may cross
 * the plane: RDSPH_GHOST <= m <= n[ax] - RDSPH_GHOST with held faces at
 * both ends of the axis.  Two applications of the operator;
 * scratch: two fields of np.  NaN when out of memory. */
double rdsph_steady_plane_flux(rdsph_sim *s, int sp, int ax, int m);

/* The flux density -D grad C of species sp at every particle (the three
 * components into f[0..2], its magnitude into f[3], np each): half the sum
 * of the pairs' fluxes times their offsets, exact for a linear field over
 * a whole stencil (for maps; beside walls it sees the pairs kept). */
void rdsph_steady_flux_field(const rdsph_sim *s, int sp, double *const f[4]);

#endif
