/* lattice.h — particles on a Cartesian lattice (spacing dx, volume dx^n,
 * h = dx), stored as dense structure-of-arrays over the domain box plus a
 * ghost frame of RDSPH_GHOST particles, and the fixed neighbour stencil of
 * lattice offsets with precomputed kernel weights (r < r_c = 3h). */
#ifndef RDSPH_LATTICE_H
#define RDSPH_LATTICE_H

#include <stddef.h>

#define RDSPH_GHOST 3
/* Kernels (support 3h): the paper's quintic spline, Wendland C2 and C4,
 * the cubic spline. */
enum { RDSPH_KERNEL_QUINTIC, RDSPH_KERNEL_WENDLAND2, RDSPH_KERNEL_WENDLAND4, RDSPH_KERNEL_CUBIC };
#define RDSPH_MAXSTENCIL 128

typedef struct rdsph_stencil {
    int n;                         /* neighbours with 0 < r < 3h: 24 (2D), 92 (3D) */
    long off[RDSPH_MAXSTENCIL];    /* linear index offset j - i */
    double e[RDSPH_MAXSTENCIL][3]; /* x_j - x_i */
    double r[RDSPH_MAXSTENCIL];
    double W[RDSPH_MAXSTENCIL];   /* W(r_ij) */
    double W0;                    /* W(0) */
    double lap[RDSPH_MAXSTENCIL]; /* -W'(r)/r / mu > 0: Laplacian weights */
    double rdw[RDSPH_MAXSTENCIL]; /* r W'(r) (< 0), eq. (10) denominators */
    double mu;                    /* discrete second moment (V/n) sum -r W'; lap is divided by it */
    double lapsum;                /* sum of lap */
} rdsph_stencil;

typedef struct rdsph_lattice {
    int dim, kernel;
    int n[3];    /* interior particles per axis (n[2] = 1 in 2D) */
    int N[3];    /* with ghosts */
    int g[3];    /* ghost width per axis (0 for z in 2D) */
    size_t np;   /* N0*N1*N2 */
    size_t nint; /* interior count */
    double dx, h, V;
    double lo[3]; /* domain lower corner */
    rdsph_stencil st;
    unsigned char *phase; /* per particle (ghosts mirrored) */
    size_t nghost;
    long *ghost, *gsrc;   /* ghost particle and its mirror source */
    unsigned char *gface; /* bit f set: ghost lies beyond face f */
} rdsph_lattice;

int rdsph_lattice_init(rdsph_lattice *L, int dim, const int *n, double dx, const double *lo,
                       int kernel);
void rdsph_lattice_fini(rdsph_lattice *L);

/* Kernel value and derivative dW/dr for a kernel code (support 3h). */
void rdsph_kernel_eval(int kernel, int dim, double r, double h, double *W, double *dW);

static inline size_t rdsph_lat_index(const rdsph_lattice *L, int x, int y, int z)
{
    return ((size_t)z * (size_t)L->N[1] + (size_t)y) * (size_t)L->N[0] + (size_t)x;
}
/* Position of particle i; returns nonzero if it is a ghost. */
int rdsph_lat_pos(const rdsph_lattice *L, size_t i, double *x);
int rdsph_lat_interior(const rdsph_lattice *L, size_t i);

/* Iterate interior particles row by row: callers loop z, y and x ranges. */

#endif
