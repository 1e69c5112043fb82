/* bulk_solve.h — the symmetric systems of bulk diffusion's operator,
 *   (sigma M + A) x = b,   A = -M R0,  M = diag(vol),
 * R0 the step's rates dC/dt with the held values and the Dirichlet
 * corrections' boundary values taken as zero (bulk_operator.c), over the
 * compact interior cells a mask marks: sigma = 0 is the steady state
 * (integrate/steady.c), sigma = 1 / (gamma h) a stage of the implicit step
 * (bulk_implicit.c).  The pair weights are symmetric, so A is symmetric,
 * and positive definite where a held value or sigma > 0 anchors it: solved
 * by conjugate gradients, preconditioned by one V-cycle of the
 * face-neighbour Laplacian of the same cells (integrate/multigrid.h):
 * conductance 2 D_i D_j / (D_i + D_j) / dx^2 between face neighbours both
 * solved for, 2 D_i / dx^2 to a held face neighbour, sigma vol_i on the
 * diagonal.  It is spectrally equivalent to eq. (12)'s operator on the
 * same geometry, so the iterations stay nearly flat as dx shrinks.  Dot
 * products are summed by lattice row, the rows' sums in order: the result
 * does not depend on the number of threads.  One process (the lattice's
 * compact cells are the whole domain's).  Private to the core. */
#ifndef RDSPH_BULK_SOLVE_H
#define RDSPH_BULK_SOLVE_H

#include "effect.h"

struct rdsph_mg;

typedef struct rdsph_bulk_solver {
    const rdsph_lattice *L;
    const void *bulk; /* the bulk-diffusion state whose rates are the operator */
    const double *vol;
    double sigma;          /* the shift of the operator applied (the preconditioner's may differ) */
    size_t nc;             /* interior cells (the compact vectors' length) */
    long *cell;            /* lattice index of each compact cell */
    unsigned char *u;      /* solved for, per compact cell (set by the caller) */
    double *field, *out;   /* np scratch for the operator */
    double *part;          /* partial sums, per lattice row */
    double *r, *z, *p, *q; /* conjugate gradients' vectors (nc) */
    struct rdsph_mg *mg;
} rdsph_bulk_solver;

/* The cells, scratch and vectors of a solver of species sp's operator
 * (bulk: its bulk-diffusion state); u all 0.  -1 out of memory. */
int rdsph_bulk_solver_init(rdsph_bulk_solver *S, const rdsph_scene *sc, const void *bulk);
/* The preconditioner for shift sigma (held: np flags of the particles
 * held, ghosts included): replaces the last.  -1 out of memory. */
int rdsph_bulk_solver_precond(rdsph_bulk_solver *S, const rdsph_scene *sc, int sp,
                              const unsigned char *held, double sigma);
/* y = (sigma M + A) x over the solved cells (0 elsewhere), with S->sigma */
void rdsph_bulk_solver_apply(rdsph_bulk_solver *S, const double *x, double *y);
double rdsph_bulk_solver_dot(rdsph_bulk_solver *S, const double *a, const double *b);
/* Conjugate gradients from x (guess: use x as it is; else from 0) to
 * |b - (sigma M + A) x| <= rtol |b| in at most maxit iterations; the
 * iterations into *iters and the true residual over |b| into *resid.
 * progress: a line each second on a terminal's stderr. */
void rdsph_bulk_solver_cg(rdsph_bulk_solver *S, double *x, const double *b, int guess, double rtol,
                          int maxit, int progress, int *iters, double *resid);
/* The bytes a solver holds, for the plan's memory figure, over np
 * lattice particles and nc interior cells (the hierarchy included). */
double rdsph_bulk_solver_bytes(double np, double nc);
void rdsph_bulk_solver_free(rdsph_bulk_solver *S);

#endif
