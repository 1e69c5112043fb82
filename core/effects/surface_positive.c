/* surface_positive.c — under time.surface_positivity: refill, surface
 * diffusion that keeps the surface mass of a capacity (a Gamma the wall
 * model reads: Langmuir and its kin) at or above zero.
 *
 * The explicit operator of eqs. (9)-(10) is not monotone: its pair fluxes
 * follow the gradients of two neighbourhoods, and ahead of a Gamma front a
 * fringe particle (small A, its m a carrier that eq. (11) averages) can be
 * asked for more than it holds.  After each step of surface diffusion
 * (forward Euler, Heun or RKL2 alike), a particle left with m_i < 0 is
 * refilled to zero from its band neighbours j (the pairs the operator
 * uses: within the stencil, not cut by a thin wall, mirror images as the
 * particles they stand for), each giving the same fraction of what it
 * holds:
 *
 *   d_i = -m_i,  S_i = sum_j max(m_j, 0),  m_j -= m_j sum_i d_i / S_i.
 *
 * Every d_i / S_i is computed from the state before the pass (a gather,
 * the same on any number of threads and ranks), so the pass moves
 * sum_i d_i from the neighbours to the particles that were short: mass is
 * conserved to round-off and the surface stays where the operator put it
 * to within the undershoot.  A neighbour asked for more than it holds
 * (sum_i d_i / S_i > 1, two short particles sharing it) is refilled in the
 * next pass; a particle whose neighbourhood holds less than its deficit
 * (S_i < d_i) is a genuine negative: the effect fails with the species,
 * particle and Gamma named.  Where nothing is below zero (the smooth
 * cases) the pass only looks, and the step is bitwise as under `report`.
 * docs/method.md (Positivity) says why this is not the default. */
#include <limits.h>
#include <math.h>
#include <stdlib.h>

#include "plugin/plugin.h"
#include "surface_diffusion.h"

enum { POSITIVE_PASSES = 8 };

int rdsph_surface_capacity(const rdsph_scene *sc, int k, int a)
{
    return isfinite(sc->gmin[k][a]) && (rdsph_model_reads(sc->c->ifc[k].plugin, a) & RDSPH_READS_G);
}

/* the current m on every entry: the neighbouring slabs' and the mirror images' */
static void refresh(const rdsph_band *b, const rdsph_lattice *L, double *f)
{
    rdsph_par_halo_list(L, b->idx, (long)b->nbi, f);
    rdsph_band_mirror(b, 1, &f);
}

/* the sum over e's band neighbours of f, a lattice field that is zero off
 * the band (the pairs a thin wall cuts left out) */
static double around(const rdsph_band *b, const rdsph_lattice *L, long e, const double *f)
{
    const rdsph_stencil *st = &L->st;
    const uint64_t *cut = rdsph_band_cut_mask(b, e);
    const double *p = f + b->idx[e];
    double s = 0;
    if (cut) {
        for (int q = 0; q < st->n; q++)
            if (!rdsph_cut(cut, q))
                s += p[st->off[q]];
        return s;
    }
    for (int q = 0; q < st->n; q++)
        s += p[st->off[q]];
    return s;
}

/* v on every band entry into the lattice field lat (zero off the band) */
static void spread(const rdsph_band *b, const double *v, int positive, double *lat)
{
    const long n = (long)b->nb;
#pragma omp parallel for schedule(static) if (n >= RDSPH_OMP_GRAIN)
    for (long e = 0; e < n; e++)
        lat[b->idx[e]] = positive ? fmax(v[e], 0) : v[e];
}

/* mark (or clear) the band neighbours of every interior entry that is
 * short (this rank's and the neighbouring slabs'), and of its mirror
 * images: where a neighbour f is an image, its source (the image of a
 * short entry is a neighbour of the source's) */
static void mark(const rdsph_band *b, const rdsph_lattice *L, const double *d, unsigned char v,
                 unsigned char *near)
{
    const rdsph_stencil *st = &L->st;
    const long n = (long)b->nbi;
#pragma omp parallel for schedule(static) if (n >= RDSPH_OMP_GRAIN)
    for (long e = 0; e < n; e++) {
        if (!(d[e] > 0))
            continue;
        const uint64_t *cut = rdsph_band_cut_mask(b, e);
        for (int q = 0; q < st->n; q++) {
            const int f = b->map[b->idx[e] + st->off[q]];
            if (f < 0 || rdsph_cut(cut, q))
                continue;
            __atomic_store_n(near + f, v, __ATOMIC_RELAXED); /* threads may mark alike */
            if ((size_t)f >= b->nbi)
                __atomic_store_n(near + b->src[f], v, __ATOMIC_RELAXED);
        }
    }
}

/* One pass over this rank's entries [e0, e1): 1 if some entry is still
 * below zero on some rank, 0 if none is, -1 (and *genuine, where it is on
 * this rank) if one is short of more than its neighbours hold.
 * Collective.  Each entry's new value reads the state before the pass
 * only: the same on any number of threads. */
static int pass(surfdiff *sd, double *m, double *lat, long e0, long e1, long *filled, double *moved,
                long *genuine)
{
    const rdsph_band *b = sd->b;
    const rdsph_lattice *L = &sd->sc->L;
    double *restrict d = sd->pos_d, *restrict S = sd->pos_s;
    const unsigned char *near = sd->pos_near;
    refresh(b, L, m);
    spread(b, m, 1, lat);
    long bad = LONG_MAX;
#pragma omp parallel for schedule(static) reduction(min : bad) if (e1 - e0 >= RDSPH_OMP_GRAIN)
    for (long e = e0; e < e1; e++) {
        d[e] = m[e] < 0 ? -m[e] : 0;
        S[e] = d[e] > 0 ? around(b, L, e, lat) : 0;
        if (d[e] > 0 && !(S[e] >= d[e]) && e < bad)
            bad = e;
    }
    if (rdsph_par_any(L, bad < LONG_MAX)) {
        *genuine = bad < LONG_MAX ? bad : -1;
        return -1;
    }
    refresh(b, L, d);
    refresh(b, L, S);
    const long nb = (long)b->nb; /* d / S where short, into the lattice */
#pragma omp parallel for schedule(static) if (nb >= RDSPH_OMP_GRAIN)
    for (long e = 0; e < nb; e++)
        lat[b->idx[e]] = d[e] > 0 ? d[e] / S[e] : 0;
    mark(b, L, d, 1, sd->pos_near);
    for (long e = e0; e < e1; e++) /* in order: the books' sum */
        if (d[e] > 0)
            ++*filled, *moved += d[e];
    int neg = 0;
#pragma omp parallel for schedule(static) reduction(| : neg) if (e1 - e0 >= RDSPH_OMP_GRAIN)
    for (long e = e0; e < e1; e++) {
        if (d[e] > 0)
            m[e] = 0;
        else if (near[e] && m[e] > 0)
            m[e] -= m[e] * around(b, L, e, lat);
        neg |= m[e] < 0;
    }
    mark(b, L, d, 0, sd->pos_near);
    return rdsph_par_any(L, neg);
}

int rdsph_surface_positive(surfdiff *sd, rdsph_ctx *ctx, int a, rdsph_err *err)
{
    if (!sd->sc->c->surf_refill || !rdsph_surface_capacity(sd->sc, sd->k, a))
        return 0;
    const rdsph_band *b = sd->b;
    const rdsph_lattice *L = &sd->sc->L;
    double *m = ctx->state->m[sd->k][a];
    long e0, e1; /* this rank's entries */
    rdsph_par_span(L, b->idx, (long)b->nbi, &e0, &e1);
    int neg = 0;
#pragma omp parallel for schedule(static) reduction(| : neg) if (e1 - e0 >= RDSPH_OMP_GRAIN)
    for (long e = e0; e < e1; e++)
        neg |= m[e] < 0;
    if (!rdsph_par_any(L, neg))
        return 0;
    if (!sd->pos_d) {
        sd->pos_d = calloc(b->nb + 1, sizeof(double));
        sd->pos_s = calloc(b->nb + 1, sizeof(double));
        sd->pos_near = calloc(b->nb + 1, 1);
        if (!sd->pos_d || !sd->pos_s || !sd->pos_near)
            return rdsph_err_numeric(err, RDSPH_ENOMEM, sd->sp[a], sd->k, -1,
                                     "out of memory in the surface diffusion", "%s", "");
    }
    double *lat = rdsph_ctx_lattice(ctx, b); /* a scratch field, zero off the band */
    if (!lat)
        return rdsph_err_numeric(err, RDSPH_ENOMEM, sd->sp[a], sd->k, -1,
                                 "out of memory in the surface diffusion", "%s", "");
    long genuine = -1, filled = 0;
    double moved = 0;
    int left = 1;
    for (int p = 0; p < POSITIVE_PASSES && left; p++) {
        left = pass(sd, m, lat, e0, e1, &filled, &moved, &genuine);
        if (left < 0)
            break;
    }
    ctx->g_filled += filled, ctx->g_moved += moved;
    if (left == 0) {
        refresh(b, L, m);
        return 0;
    }
    if (genuine < 0) /* still short after the passes: the most negative */
        for (long e = e0; e < e1; e++)
            if (m[e] < 0 && (genuine < 0 || m[e] < m[genuine]))
                genuine = e;
    const long i = genuine >= 0 ? b->idx[genuine] : -1;
    const double g = genuine >= 0 && b->A[genuine] > 0 ? m[genuine] / b->A[genuine] : NAN;
    return rdsph_err_numeric(err, RDSPH_ENUMERIC, sd->sp[a], sd->k, i,
                             "surface diffusion took more than the band holds",
                             "m = %.6g (Gamma = %.6g), more than its band neighbours hold: "
                             "reduce time.dt or the surface diffusivity",
                             genuine >= 0 ? m[genuine] : NAN, g);
}
