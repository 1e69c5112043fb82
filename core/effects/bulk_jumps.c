/* bulk_jumps.c — pairs across a jump of the diffusivity.
 *
 * Eq. (12) gives a pair the harmonic mean 2 D_i D_j / (D_i + D_j) of its
 * ends' diffusivities.  That is the conductance of the segment between
 * them only when the jump lies half way along it; a pair reaching across
 * the jump from 0.5 dx on one side to 2.5 dx on the other sees it a
 * sixth of the way along, and the operator's error at the jump is first
 * order (an aligned jump at D = 0.1 | 0.03: RMS orders 2.2, 1.9, 0.9 over
 * dx = 0.02 ... 0.0025; tilted by 30 degrees 1.4, 1.1, 1.0).
 *
 * Here a pair whose ends both dissolve the species with different
 * diffusivities takes the series conductance of its segment through the
 * phases it crosses, 1 / D_ij = integral over the segment of 1 / D (s) ds
 * / |x_j - x_i|, exact for a layered medium: the phase along the segment
 * is sampled on NSUB pieces and each change located by bisection.  A
 * segment that meets a phase where the species does not dissolve keeps the
 * harmonic mean (a curved wall that a pair merely clips: the thin-wall cut
 * of bulk_walls.c decides what a wall closes).  Each pair's segment runs
 * from its lower to its higher particle index, so both ends compute the
 * same bits and the pair's fluxes stay equal and opposite; a mirror image
 * samples the geometry at its source (the segment folded back into the
 * domain). */
#include <math.h>
#include <stdlib.h>

#include "bulk_diffusion.h"

#define NSUB   8  /* pieces of a segment sampled for a change of phase */
#define BISECT 40 /* halvings that locate one */

/* x folded back into the domain across its faces (mirror images) */
static void fold(const rdsph_lattice *L, double *x)
{
    for (int d = 0; d < L->dim; d++) {
        const double lo = L->lo[d], hi = L->lo[d] + L->n[d] * L->dx;
        if (x[d] < lo)
            x[d] = 2 * lo - x[d];
        else if (x[d] > hi)
            x[d] = 2 * hi - x[d];
    }
}

static int phase_on(const rdsph_scene *sc, const double *a, const double *b, double t)
{
    double x[3];
    for (int d = 0; d < 3; d++)
        x[d] = a[d] + t * (b[d] - a[d]);
    fold(&sc->L, x);
    return rdsph_geometry_phase_at(&sc->geo, x);
}

/* 1 / D of the segment a -> b for phase diffusivities Dp, or -1 where it
 * meets a phase of D <= 0 */
static double series_inverse(const rdsph_scene *sc, const double *Dp, const double *a,
                             const double *b)
{
    double inv = 0, t0 = 0;
    int p0 = phase_on(sc, a, b, 0);
    for (int k = 1; k <= NSUB; k++) {
        const double t1 = (double)k / NSUB;
        const int p1 = phase_on(sc, a, b, t1);
        double tc = t1; /* where p0 ends in (t0, t1] */
        if (p1 != p0) {
            double lo = t0, hi = t1;
            for (int it = 0; it < BISECT; it++) {
                const double mid = 0.5 * (lo + hi);
                if (phase_on(sc, a, b, mid) == p0)
                    lo = mid;
                else
                    hi = mid;
            }
            tc = 0.5 * (lo + hi);
        }
        if (!(Dp[p0] > 0) || !(Dp[p1] > 0))
            return -1;
        inv += (tc - t0) / Dp[p0] + (t1 - tc) / Dp[p1];
        t0 = t1, p0 = p1;
    }
    return inv;
}

int rdsph_bulk_jumps(bulk *b)
{
    const rdsph_scene *sc = b->sc;
    const rdsph_lattice *L = &sc->L;
    const rdsph_stencil *st = &L->st;
    const rdsph_species *S = &sc->c->sp[b->sp];
    const double *D = b->D;
    b->pdi = malloc(sizeof(long) * (b->ngen + 1));
    if (!b->pdi)
        return -1;
    long n = 0;
    for (size_t q = 0; q < b->ngen; q++) { /* which take a pair's own D */
        const long i = b->gen[q];
        int jump = 0;
        for (int k = 0; k < st->n && !jump; k++) {
            const long j = i + st->off[k];
            jump =
                D[i] > 0 && D[j] > 0 && (D[i] != D[j] || rdsph_bulk_parallel_pair(b, i, k) != 1.0);
        }
        b->pdi[q] = jump ? n++ : -1;
    }
    b->njump = n;
    if (!n) {
        free(b->pdi), b->pdi = NULL;
        return 0;
    }
    b->pd = malloc(sizeof(double) * (size_t)n * (size_t)st->n);
    if (!b->pd)
        return -1;
    const long ng = (long)b->ngen;
#pragma omp parallel for schedule(dynamic, 16)
    for (long q = 0; q < ng; q++) {
        if (b->pdi[q] < 0)
            continue;
        const long i = b->gen[q];
        double *pd = b->pd + (size_t)b->pdi[q] * (size_t)st->n;
        for (int k = 0; k < st->n; k++) {
            const long j = i + st->off[k];
            const double sum = D[i] + D[j];
            pd[k] = sum > 0 ? 2.0 * D[i] * D[j] / sum : 0.0;
            if (!(D[i] > 0 && D[j] > 0))
                continue;
            if (D[i] != D[j]) {
                double xa[3], xb[3];
                rdsph_lat_pos(L, (size_t)(i < j ? i : j), xa);
                rdsph_lat_pos(L, (size_t)(i < j ? j : i), xb);
                const double inv = series_inverse(sc, S->D, xa, xb);
                if (inv > 0)
                    pd[k] = 1.0 / inv;
            }
            pd[k] *=
                rdsph_bulk_parallel_pair(b, i, k); /* the flux along a wall (bulk_parallel.c) */
        }
    }
    return 0;
}
