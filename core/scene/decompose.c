/* decompose.c — the slabs of a distributed run (par/par.h), chosen before
 * the phase map exists: each plane of the decomposed axis weighs its
 * particles and six for each band particle it is estimated to hold (the
 * band operators cost about six bulk updates a particle), the band
 * estimated from the phase jumps on a sample of every other particle in
 * each direction of the plane.  Then the planes this rank holds (its
 * window) and the ghost frame within them. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene.h"

/* phases at every other particle of interior plane p, row by row */
static void sample_plane(const rdsph_geometry *geo, const rdsph_lattice *L, int axis, int p, int nu,
                         int nv, unsigned char *ph)
{
    const int u = 0, v = axis == 2 ? 1 : 2;
    for (int b = 0; b < nv; b++)
        for (int a = 0; a < nu; a++) {
            double x[3] = {0, 0, 0};
            x[u] = L->lo[u] + (2 * a + 0.5) * L->dx;
            if (L->dim == 3)
                x[v] = L->lo[v] + (2 * b + 0.5) * L->dx;
            x[axis] = L->lo[axis] + (p + 0.5) * L->dx;
            ph[(size_t)b * (size_t)nu + (size_t)a] = (unsigned char)rdsph_geometry_phase_at(geo, x);
        }
}

int rdsph_scene_decompose(rdsph_par *par, const rdsph_case *c, rdsph_lattice *L,
                          const rdsph_geometry *geo, rdsph_err *err)
{
    const int size = par->size, axis = L->dim == 3 ? 2 : 1, n = L->n[axis], g = L->g[axis];
    /* boundaries at planes g + 4k, 1 <= k <= kmax: every slab at least 4 interior planes */
    const int kmax = (n - RDSPH_PAR_PLANES) / RDSPH_PAR_PLANES;
    if (c->periodic >> axis & 1) /* its ghosts would be another rank's planes */
        return rdsph_err_at(err, RDSPH_EINPUT, c->periodic_at.file, c->periodic_at.line,
                            c->periodic_at.col,
                            "periodic faces along %c run on one process: the ranks split %c "
                            "(make another axis periodic, or run without mpirun)",
                            "xyz"[axis], "xyz"[axis]);
    if (size - 1 > kmax)
        return rdsph_err_at(err, RDSPH_EINPUT, c->file, 0, 0,
                            "%d ranks for a lattice of %d planes along %c: a rank needs at least "
                            "%d planes and slab boundaries fall on multiples of %d planes, so at "
                            "most %d ranks can share it (run with fewer ranks, or decrease dx)",
                            size, n, "xyz"[axis], RDSPH_PAR_PLANES, RDSPH_PAR_PLANES, kmax + 1);
    par->axis = axis;
    par->plane = axis == 2 ? (size_t)L->N[0] * (size_t)L->N[1] : (size_t)L->N[0];
    par->lo = malloc(sizeof(int) * (size_t)(size + 1));
    par->weight = calloc((size_t)size, sizeof(double));
    double *w = calloc((size_t)L->N[axis], sizeof(double));
    if (!par->lo || !par->weight || !w) {
        free(w);
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the decomposition");
    }
    const int nu = (L->n[0] + 1) / 2, nv = L->dim == 3 ? (L->n[1] + 1) / 2 : 1;
    const size_t ns = (size_t)nu * (size_t)nv;
    int oom = 0;
#pragma omp parallel
    {
        unsigned char *a = malloc(ns), *b = malloc(ns);
#pragma omp for schedule(dynamic, 1) reduction(| : oom)
        for (int p = 0; p < n; p++) {
            if (!a || !b) {
                oom = 1;
                continue;
            }
            sample_plane(geo, L, axis, p, nu, nv, a);
            if (p + 1 < n)
                sample_plane(geo, L, axis, p + 1, nu, nv, b);
            long jumps = 0;
            for (int y = 0; y < nv; y++)
                for (int x = 0; x < nu; x++) {
                    const size_t i = (size_t)y * (size_t)nu + (size_t)x;
                    jumps += (x + 1 < nu && a[i + 1] != a[i]) ||
                             (y + 1 < nv && a[i + nu] != a[i]) || (p + 1 < n && b[i] != a[i]);
                }
            /* a jump between samples two particles apart: some five band
             * particles across the interface, on two rows of samples */
            w[g + p] = (double)L->nint / n + 6.0 * 5.0 * 2.0 * (double)jumps;
        }
        free(a), free(b);
    }
    if (oom) {
        free(w);
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the decomposition");
    }
    double total = 0;
    for (int p = 0; p < L->N[axis]; p++)
        total += w[p];
    /* boundary r at the allowed plane whose cumulative load is nearest
     * r/size of the total, leaving room for the slabs above it */
    par->lo[0] = 0, par->lo[size] = L->N[axis];
    int kprev = 0;
    for (int r = 1; r < size; r++) {
        const double target = total * r / size;
        int best = kprev + 1;
        double cum = 0, bestd = HUGE_VAL;
        for (int p = 0; p < g + RDSPH_PAR_PLANES * (kprev + 1); p++)
            cum += w[p];
        for (int k = kprev + 1; k <= kmax - (size - 1 - r); k++) {
            if (fabs(cum - target) < bestd)
                bestd = fabs(cum - target), best = k;
            for (int p = g + RDSPH_PAR_PLANES * k; p < g + RDSPH_PAR_PLANES * (k + 1); p++)
                cum += w[p];
        }
        par->lo[r] = g + RDSPH_PAR_PLANES * best;
        kprev = best;
    }
    free(w);
    par->own_lo = par->lo[par->rank], par->own_hi = par->lo[par->rank + 1];
    par->i0 = (size_t)par->own_lo * par->plane, par->i1 = (size_t)par->own_hi * par->plane;
    /* the window: its own planes and RDSPH_PAR_WINDOW more each side */
    const int wlo = par->own_lo - RDSPH_PAR_WINDOW > 0 ? par->own_lo - RDSPH_PAR_WINDOW : 0;
    const int whi =
        par->own_hi + RDSPH_PAR_WINDOW < L->N[axis] ? par->own_hi + RDSPH_PAR_WINDOW : L->N[axis];
    L->w0 = (size_t)wlo * par->plane, L->w1 = (size_t)whi * par->plane;
    L->par = par;
    /* the ghost frame within the window */
    size_t m = 0;
    for (size_t q = 0; q < L->nghost; q++)
        if ((size_t)L->ghost[q] >= L->w0 && (size_t)L->ghost[q] < L->w1) {
            L->ghost[m] = L->ghost[q], L->gsrc[m] = L->gsrc[q], L->gface[m] = L->gface[q];
            m++;
        }
    L->nghost = m;
    return 0;
}
