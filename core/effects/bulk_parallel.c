/* bulk_parallel.c — the flux parallel to a wall.
 *
 * Eq. (12) with the normalised lattice weights gives a full stencil the
 * right second moment; beside a wall (a phase where the species does not
 * dissolve, a no-flux face, a pair a thin wall cuts) the pairs that reach
 * into the wall are dropped, so that no flux crosses it, and with them goes
 * their share of the flux *along* the wall: the rows of particles within
 * the kernel's reach carry less than their share.  A layered medium's
 * effective diffusivity came out first order in dx (a fluid slab 12, 24,
 * 48 particles wide on a lattice-aligned wall: tortuosity factor 1.0195,
 * 1.0096, 1.0048 where it is exactly 1; layers 1, 2, 4, 8 particles thick
 * 1.75, 1.27, 1.11, 1.045).
 *
 * Each particle i with dropped pairs whose kept stencil's first moment
 * lies along a lattice axis a (the wall is along a lattice plane: voxel
 * walls, box faces, no-flux faces; where the moment cancels, in a channel
 * between two walls, the axis of its smallest second moment; along two
 * axes in 3D, an edge where two walls meet: the pairs along the third axis
 * are scaled, so that a square pore's tortuosity factor comes out 1.0043
 * at 8 particles across, not 1.055) gets
 *     sigma_i = (m - M_t) / T,
 * m the full stencil's second moment along an axis, M_t the kept one's
 * along the plane (per direction) and T the same-plane pairs' (e_a = 0)
 * share of it, capped at SIGMA_MAX.  A pair's weight is multiplied by
 *     f_ij = 1 + (sigma_i [e_a(i) = 0] + sigma_j [e_a(j) = 0]) / 2,
 * symmetric in i and j (the pair's fluxes stay equal and opposite: mass
 * is conserved exactly).  Only pairs within a particle's own plane are
 * scaled: they carry no flux across the plane, so the first moment, the
 * normal and the mixed second moments are as before (the flux into and
 * out of the wall's neighbourhood, a Robin plane's exact linear far
 * field), while each row along a flat wall carries exactly its share of
 * the flux along it: layers 1 to 8 particles thick give 1 + 1e-5 (2D),
 * 1 + 4e-5 (3D).  A wall of an analytic shape must have its true normal
 * along the axis too: a curved wall's staircase is straight over a
 * stencil near its axis points, and a correction there alone would make
 * the error anisotropic (curved walls keep their results bitwise).
 * Particles with a pair whose factor is not 1 take the general path with
 * a row of pair diffusivities (bulk_jumps.c); ghosts take their source's
 * factor; the stable step shrinks by the largest factor a row's sum grows
 * by over the larger of its old sum and a full stencil's. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bulk_diffusion.h"

/* the largest factor on a row's same-plane pairs, less 1: a pocket or a
 * corner (a stencil cut on most sides) would ask for more */
#define SIGMA_MAX 1.0

/* the kept entries of particle i: D > 0 at both ends, not cut */
static int kept(const bulk *b, long i, int k, const uint64_t *cut)
{
    const long j = i + b->sc->L.st.off[k];
    return b->D[j] > 0 && !(cut && (cut[k >> 6] >> (k & 63) & 1));
}

/* 1 if a dropped entry of i is an interior particle (a wall of the
 * geometry, not a no-flux face's ghost) */
static int wall_inside(const bulk *b, long i, const uint64_t *cut)
{
    const rdsph_lattice *L = &b->sc->L;
    for (int k = 0; k < L->st.n; k++)
        if (!kept(b, i, k, cut) && rdsph_lat_interior(L, (size_t)(i + L->st.off[k])))
            return 1;
    return 0;
}

/* the nonzero axes of a stencil entry's offset (bit a: e_a != 0) */
static int axes_of(const double *e)
{
    return (e[0] != 0) | (e[1] != 0) << 1 | (e[2] != 0) << 2;
}

/* Beside an edge of two lattice-plane walls in 3D (the kept first moment
 * along the two axes of mask): the pairs along the third axis, which carry
 * no flux into either wall, restore the second moment along it.  Where an
 * analytic wall is among the dropped its normal must be along one of the
 * two axes. */
static void edge_factor(const bulk *b, long i, double m, int mask, const uint64_t *cut,
                        const double *M, double *sigma, double *axis)
{
    const rdsph_lattice *L = &b->sc->L;
    const rdsph_stencil *st = &L->st;
    int t = 0;
    while (mask >> t & 1)
        t++;
    double x[3], gn[3];
    rdsph_lat_pos(L, (size_t)i, x);
    if (wall_inside(b, i, cut) && rdsph_geometry_normal(&b->sc->geo, L->phase[i], x, gn) == 0 &&
        !(fabs(gn[0]) > 1 - 1e-9 || fabs(gn[1]) > 1 - 1e-9 || fabs(gn[2]) > 1 - 1e-9))
        return;
    if (rdsph_bulk_curved_on(b) && wall_inside(b, i, cut))
        return;
    double T = 0;
    for (int k = 0; k < st->n; k++)
        if (!(axes_of(st->e[k]) & mask) && kept(b, i, k, cut))
            T += st->lap[k] * st->e[k][t] * st->e[k][t];
    if (T > 1e-12 * m && m > M[t])
        *sigma = fmin((m - M[t]) / T, SIGMA_MAX), *axis = mask;
}

/* sigma and the wall's axis of interior particle i (sigma = 0: nothing
 * dropped, or a wall not along a lattice plane); scale: sum lap |e| */
static void factor_of(const bulk *b, long i, double m, double scale, double *sigma, double *axis)
{
    const rdsph_lattice *L = &b->sc->L;
    const rdsph_stencil *st = &L->st;
    const int dim = L->dim;
    const uint64_t *cut = rdsph_bulk_cut_mask(b, i);
    double S[3] = {0, 0, 0}, M[3] = {0, 0, 0};
    int dropped = 0;
    for (int k = 0; k < st->n; k++) {
        const double *e = st->e[k];
        if (!kept(b, i, k, cut)) {
            dropped = 1;
            continue;
        }
        for (int a = 0; a < dim; a++)
            S[a] += st->lap[k] * e[a], M[a] += st->lap[k] * e[a] * e[a];
    }
    *sigma = 0.0, *axis = -1;
    if (!dropped)
        return;
    /* the wall's normal: the kept stencil's first moment, along an axis
     * (symmetric about it in the others); none at all: a channel, along
     * the axis it lost most along; along two axes in 3D: an edge of two
     * walls, whose pairs along the third axis carry the flux along it */
    int ax = -1, n = 0, mask = 0;
    for (int a = 0; a < dim; a++)
        if (fabs(S[a]) > 1e-9 * scale)
            ax = a, n++, mask |= 1 << a;
    if (n >= dim)
        return; /* a corner, or not along a lattice plane: no factor */
    if (n == 2) {
        edge_factor(b, i, m, mask, cut, M, sigma, axis);
        return;
    }
    /* an analytic wall (a phase where the species does not dissolve among
     * the dropped) must be along the plane too: a curved wall's staircase
     * is straight over a stencil near its axis points, and correcting
     * there alone would make the error anisotropic */
    double x[3], gn[3];
    rdsph_lat_pos(L, (size_t)i, x);
    if (n == 1 && wall_inside(b, i, cut) &&
        rdsph_geometry_normal(&b->sc->geo, L->phase[i], x, gn) == 0 && !(fabs(gn[ax]) > 1 - 1e-9))
        return; /* not along the plane: bulk_curved.c's */
    /* with bulk_curved.c on, an analytic wall must be flat over the stencil
     * (its normal along the axis at every dropped particle too): a curved
     * wall's axis points are bulk_curved.c's, or its weights would depend
     * on how the lattice meets the shape */
    if (n == 1 && rdsph_bulk_curved_on(b) && wall_inside(b, i, cut) &&
        rdsph_geometry_normal(&b->sc->geo, L->phase[i], x, gn) == 0)
        for (int k = 0; k < st->n; k++) {
            const long j = i + st->off[k];
            double xj[3], gj[3];
            if (kept(b, i, k, cut) || !rdsph_lat_interior(L, (size_t)j))
                continue;
            rdsph_lat_pos(L, (size_t)j, xj);
            if (rdsph_geometry_normal(&b->sc->geo, L->phase[i], xj, gj) ||
                !(fabs(gj[ax]) > 1 - 1e-9))
                return;
        }
    if (n == 0) {
        ax = 0;
        for (int a = 1; a < dim; a++)
            if (M[a] < M[ax])
                ax = a;
    }
    /* the tangential moment kept, and the same-plane pairs' share of it */
    double Mt = 0, T = 0;
    for (int a = 0; a < dim; a++)
        if (a != ax)
            Mt += M[a];
    for (int k = 0; k < st->n; k++) {
        const double *e = st->e[k];
        if (e[ax] == 0 && kept(b, i, k, cut))
            for (int a = 0; a < dim; a++)
                T += st->lap[k] * e[a] * e[a];
    }
    Mt /= dim - 1, T /= dim - 1;
    if (T > 1e-12 * m && m > Mt)
        *sigma = fmin((m - Mt) / T, SIGMA_MAX), *axis = 1 << ax;
}

double rdsph_bulk_parallel_pair(const bulk *b, long i, int k)
{
    if (b->cv_n) {
        const double f = rdsph_bulk_curved_pair(b, i, k);
        if (f != 0)
            return f;
    }
    return rdsph_bulk_parallel_base(b, i, k);
}

double rdsph_bulk_parallel_base(const bulk *b, long i, int k)
{
    if (!b->ws)
        return 1.0;
    const rdsph_lattice *L = &b->sc->L;
    const long j = i + L->st.off[k];
    const double *e = L->st.e[k];
    const int ai = (int)b->wn[i], aj = (int)b->wn[j], ak = axes_of(e);
    const double si = ai >= 0 && !(ak & ai) ? b->ws[i] : 0.0; /* in i's plane (edge: line) */
    const double sj = aj >= 0 && !(ak & aj) ? b->ws[j] : 0.0;
    return si == 0.0 && sj == 0.0 ? 1.0 : 1 + 0.5 * (si + sj);
}

int rdsph_bulk_parallel(bulk *b, unsigned char *mix)
{
    const rdsph_lattice *L = &b->sc->L;
    const rdsph_stencil *st = &L->st;
    const double *D = b->D;
    double m = 0, scale = 0; /* the full stencil's second moment along an axis, sum lap |e| */
    for (int k = 0; k < st->n; k++) {
        const double *e = st->e[k];
        m += st->lap[k] * e[0] * e[0];
        scale += st->lap[k] * sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    }
    b->ws = calloc(L->np, sizeof(double));
    b->wn = malloc(sizeof(double) * L->np);
    if (!b->ws || !b->wn)
        return -1;
    for (size_t i = 0; i < L->np; i++)
        b->wn[i] = -1;
    const unsigned char *held = b->sc->held[b->sp];
    /* a dropped pair has an end where D is 0 (a cut pair too: its ends
     * are in reach of an insoluble particle): only the particles with one
     * in the box about them are looked at */
    unsigned char *in = malloc(L->np), *box = malloc(L->np);
    if (!in || !box) {
        free(in), free(box);
        return -1;
    }
    for (size_t i = 0; i < L->np; i++)
        in[i] = !(D[i] > 0);
    if (rdsph_lat_dilate(L, in, box)) {
        free(in), free(box);
        return -1;
    }
    long any = 0;
#pragma omp parallel for schedule(dynamic, 4096) reduction(+ : any)
    for (size_t i = L->w0; i < L->w1; i++) {
        if (!box[i] || !rdsph_lat_interior(L, i) || !(D[i] > 0) || held[i])
            continue; /* a held particle's row is not stepped: it scales nothing */
        factor_of(b, (long)i, m, scale, &b->ws[i], &b->wn[i]);
        any += b->ws[i] != 0.0;
    }
    if (!any) {
        free(in), free(box);
        free(b->ws), free(b->wn);
        b->ws = b->wn = NULL;
        return 0;
    }
    for (size_t q = 0; q < L->nghost; q++) { /* a ghost: its source's (the axis is a mirror's) */
        const size_t g = L->ghost[q], src = L->gsrc[q];
        if (D[g] > 0 && src >= L->w0 && src < L->w1)
            b->ws[g] = b->ws[src], b->wn[g] = b->wn[src];
    }
    /* the particles with a factor in the box about them */
    for (size_t i = 0; i < L->np; i++)
        in[i] = b->ws[i] != 0.0;
    const int drc = rdsph_lat_dilate(L, in, box);
    free(in);
    if (drc) {
        free(box);
        return -1;
    }
    /* every particle with a pair whose factor is not 1: the general path;
     * the largest row sum of the weights over the full stencil's, for the
     * stable step */
    double rmax = 1.0, full = 0;
    for (int k = 0; k < st->n; k++)
        full += st->lap[k];
#pragma omp parallel for schedule(dynamic, 4096) reduction(max : rmax)
    for (size_t i = L->w0; i < L->w1; i++) {
        if ((!box[i] && !b->cv_n) || !rdsph_lat_interior(L, i) || !(D[i] > 0))
            continue;
        double row = 0, row1 = 0;
        int hit = b->ws[i] != 0.0;
        for (int k = 0; k < st->n && !hit; k++) /* no factor on either end: all pairs 1 */
            hit = b->ws[(long)i + st->off[k]] != 0.0;
        if (!hit && !b->cv_n)
            continue;
        hit = 0;
        const uint64_t *cut = rdsph_bulk_cut_mask(b, (long)i);
        for (int k = 0; k < st->n; k++) {
            if (!kept(b, (long)i, k, cut))
                continue;
            const double f = rdsph_bulk_parallel_pair(b, (long)i, k);
            hit |= f != 1.0;
            row += st->lap[k] * f, row1 += st->lap[k];
        }
        if (!hit)
            continue;
        mix[i] = 1; /* the caller's mark: a pair's factor is not 1 */
        /* the row's sum against the larger of its own before and a full
         * stencil's (the stable step is set by those) */
        const double v = rdsph_vol(b->vol, (long)i), was = fmax(row1 / v, full);
        if (row / v > rmax * was)
            rmax = row / v / was;
    }
    free(box);
    b->wrow = rmax;
    return 0;
}

/* The pairs of particle i whose factor is not 1 (its list entries), into
 * k and c when they are not NULL; their count. */
static long list_row(const bulk *b, long i, int *kk, double *cc)
{
    const rdsph_lattice *L = &b->sc->L;
    const rdsph_stencil *st = &L->st;
    /* the fast path's rate is 2 V (D / vol) sum lap (C_j - C_i) over the
     * neighbours with D > 0, all of D_i there: the pairs' excess */
    const double kv = 2 * L->V * b->Dv[i];
    long t = 0;
    for (int k = 0; k < st->n; k++) {
        if (!(b->D[i + st->off[k]] > 0))
            continue;
        const double f = rdsph_bulk_parallel_pair(b, i, k);
        if (f == 1.0)
            continue;
        if (kk)
            kk[t] = k, cc[t] = kv * st->lap[k] * (f - 1);
        t++;
    }
    return t;
}

int rdsph_bulk_parallel_list(bulk *b, const unsigned char *aff, const unsigned char *gen)
{
    const rdsph_lattice *L = &b->sc->L;
    if (!b->ws && !b->cv_n)
        return 0;
    /* in chunks of the held particles, counted, then filled on the
     * threads in lattice order (the lists are as one pass would make them) */
    enum { NCHUNK = 64 };
    long cn[NCHUNK + 1] = {0}, ce[NCHUNK + 1] = {0};
    const size_t w0 = L->w0, span = L->w1 - L->w0;
#pragma omp parallel for schedule(dynamic, 1) if ((double)span >= rdsph_omp_grain)
    for (int c = 0; c < NCHUNK; c++)
        for (size_t i = w0 + span * (size_t)c / NCHUNK; i < w0 + span * (size_t)(c + 1) / NCHUNK;
             i++)
            if (aff[i] && !gen[i])
                cn[c + 1]++, ce[c + 1] += list_row(b, (long)i, NULL, NULL);
    for (int c = 0; c < NCHUNK; c++)
        cn[c + 1] += cn[c], ce[c + 1] += ce[c];
    const long n = cn[NCHUNK], ne = ce[NCHUNK];
    b->par_i = malloc(sizeof(long) * (size_t)(n + 1));
    b->par_e = malloc(sizeof(long) * (size_t)(n + 1));
    b->par_k = malloc(sizeof(int) * (size_t)(ne + 1));
    b->par_c = malloc(sizeof(double) * (size_t)(ne + 1));
    if (!b->par_i || !b->par_e || !b->par_k || !b->par_c)
        return -1;
#pragma omp parallel for schedule(dynamic, 1) if ((double)span >= rdsph_omp_grain)
    for (int c = 0; c < NCHUNK; c++) {
        long q = cn[c], t = ce[c];
        for (size_t i = w0 + span * (size_t)c / NCHUNK; i < w0 + span * (size_t)(c + 1) / NCHUNK;
             i++)
            if (aff[i] && !gen[i]) {
                b->par_i[q] = (long)i, b->par_e[q++] = t;
                t += list_row(b, (long)i, b->par_k + t, b->par_c + t);
            }
    }
    b->par_e[n] = ne, b->npar = n;
    return 0;
}
