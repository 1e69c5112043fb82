/* multigrid.h — a geometric multigrid V-cycle for a cell-centred
 * conductance Laplacian on the lattice (the steady solver's
 * preconditioner, steady.c): each cell couples to its face neighbours
 * with a conductance g >= 0 and to held values with dd >= 0,
 *   (A x)_c = sum_faces g (x_c - x_n) + dd_c x_c.
 * Cells are aggregated 2 x 2 x 2 (an axis of one cell is left alone), a
 * coarse face carrying the sum of the fine faces it covers over the axis'
 * coarsening ratio (the same conductance on the coarse grid's spacing);
 * red-black Gauss-Seidel smooths, symmetrically before and after, and the
 * coarsest grid (at most 512 cells) is solved by Cholesky, so one cycle is
 * a symmetric positive-definite preconditioner for conjugate gradients.
 * Results do not depend on the number of threads.  Private to the core. */
#ifndef RDSPH_MULTIGRID_H
#define RDSPH_MULTIGRID_H

#include <stddef.h>

typedef struct rdsph_mg rdsph_mg;

/* The hierarchy over an n[0] x n[1] x n[2] grid (x fastest): g[a][c] the
 * conductance between cell c and its +a neighbour (0 at the grid's end),
 * dd[a][c] to held values through c's faces normal to a.  The arrays are
 * copied.  NULL when out of memory. */
rdsph_mg *rdsph_mg_new(const int n[3], double *const g[3], double *const dd[3]);
/* z = one V-cycle applied to r (both over the fine grid's cells; z is 0
 * where a cell has no conductance). */
void rdsph_mg_apply(rdsph_mg *mg, const double *r, double *z);
int rdsph_mg_levels(const rdsph_mg *mg);
void rdsph_mg_free(rdsph_mg *mg);

#endif
