/* bulk_walls.c — the pairs the geometry cuts: thin walls (the bulk's and
 * the band's).
 *
 * The stencil reaches 3 particles (r_c = 3h), so a solid wall one or two
 * particles thick leaves pairs of fluid particles on its two sides within
 * reach of each other: eq. (12) lets them exchange straight through the
 * solid, although both have D > 0 (the harmonic mean closes a pair only
 * where one end is insoluble).  A sealed pore then fills.
 *
 * A pair (i, j) interacts only if i and j are connected through
 * particles where the species diffuses (D > 0), by face-connected steps
 * within the 7 x 7 (x 7) window of the stencil around i, or around j (the
 * cut is symmetric, so the pair's two fluxes stay equal and opposite and
 * mass is conserved exactly).  A wall of any thickness, flat or at any
 * angle, that separates the two within that window cuts the pair; a convex
 * wall that a pair's segment merely clips, with fluid around it, does not,
 * so curved walls keep their stencil (the validated cases are bitwise as
 * before).  A corner contact of two solid voxels (a one-voxel wall at 45
 * degrees) seals, as it does for a face-connected finite-volume model.
 *
 * Only particles with an insoluble particle within reach are examined; the
 * cut ones go to the general path with a mask of their cut stencil entries
 * (bulk_diffusion.c). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bulk_diffusion.h"
#include "../lattice/window.h"

#define WIN 7 /* the window: the stencil's reach, 3, either side */

/* The straight face-connected step paths of each stencil entry, one per
 * order of the axes (6 in 3D, 2 in 2D), as offsets of the cells after i
 * (the last is the entry itself): if every cell of one of them has D > 0,
 * the entry is reachable and needs no search. */
#define NPERM 6
#define PLEN  8
typedef struct paths {
    int nperm;
    long off[RDSPH_MAXSTENCIL][NPERM][PLEN];
    int len[RDSPH_MAXSTENCIL];
} paths;

static void paths_build(const rdsph_lattice *L, paths *P)
{
    static const int perm[NPERM][3] = {{0, 1, 2}, {1, 0, 2}, {0, 2, 1},
                                       {2, 0, 1}, {1, 2, 0}, {2, 1, 0}};
    const rdsph_stencil *st = &L->st;
    const long stride[3] = {1, L->N[0], (long)L->N[0] * L->N[1]};
    P->nperm = L->dim == 3 ? 6 : 2;
    for (int q = 0; q < st->n; q++) {
        int e[3];
        for (int d = 0; d < 3; d++)
            e[d] = d < L->dim ? (int)lround(st->e[q][d] / L->dx) : 0;
        for (int p = 0; p < P->nperm; p++) {
            long at = 0;
            int k = 0;
            for (int a = 0; a < 3; a++) {
                const int d = perm[p][a], s = e[d] > 0 ? 1 : -1;
                for (int t = 0; t < abs(e[d]) && k < PLEN; t++)
                    at += s * stride[d], P->off[q][p][k++] = at;
            }
            P->len[q] = k;
        }
    }
}

/* whether one straight step path from i to its entry q has D > 0 throughout */
static int straight(const paths *P, const double *D, long i, int q)
{
    for (int p = 0; p < P->nperm; p++) {
        int ok = 1;
        for (int k = 0; k < P->len[q] && ok; k++)
            ok = D[i + P->off[q][p][k]] > 0;
        if (ok)
            return 1;
    }
    return 0;
}

/* The entries of i's stencil not reachable from i through D > 0 within
 * the window around i: bits of m (stencil order). */
static void unreachable(const rdsph_lattice *L, const double *D, long i, uint64_t *m)
{
    const int dim = L->dim, wz = dim == 3 ? WIN : 1, c = WIN / 2;
    const long sy = L->N[0], sz = (long)L->N[0] * L->N[1];
    const int cz = dim == 3 ? c : 0;
    rdsph_win pass, seen;
    rdsph_win_clear(&pass), rdsph_win_clear(&seen);
    for (int z = 0; z < wz; z++)
        for (int y = 0; y < WIN; y++) {
            const long j0 = i + (y - c) * sy + (z - cz) * sz - c;
            unsigned row = 0;
            for (int x = 0; x < WIN; x++)
                row |= (unsigned)(D[j0 + x] > 0) << x;
            rdsph_win_put_row(&pass, z * WIN + y, row);
        }
    rdsph_win_set(&pass, (cz * WIN + c) * WIN + c); /* (i itself, whatever its D) */
    rdsph_win_set(&seen, (cz * WIN + c) * WIN + c);
    rdsph_win_flood(&pass, &seen);
    m[0] = m[1] = 0;
    const rdsph_stencil *st = &L->st;
    for (int q = 0; q < st->n; q++) {
        const long j = i + st->off[q];
        if (!(D[j] > 0))
            continue; /* no flux anyway (the harmonic mean) */
        const int x = c + (int)lround(st->e[q][0] / L->dx),
                  y = c + (int)lround(st->e[q][1] / L->dx);
        const int z = cz + (dim == 3 ? (int)lround(st->e[q][2] / L->dx) : 0);
        if (!rdsph_win_has(&seen, (z * WIN + y) * WIN + x))
            m[q >> 6] |= (uint64_t)1 << (q & 63);
    }
}

/* the stencil entry of offset off, or -1 */
static long entry_of(const rdsph_stencil *st, long off)
{
    for (int k = 0; k < st->n; k++)
        if (st->off[k] == off)
            return k;
    return -1;
}

/* A ghost j of interior i: j's mirror source p and the image i* of i
 * across the same faces (*ij = i*, *pj = p); -1 if j is not a mirror */
static int mirror_pair(const rdsph_lattice *L, long i, long j, long *ij, long *pj)
{
    long ci[3], cj[3];
    size_t ri = (size_t)i, rj = (size_t)j;
    for (int d = 0; d < 3; d++) {
        ci[d] = (long)(ri % (size_t)L->N[d]), ri /= (size_t)L->N[d];
        cj[d] = (long)(rj % (size_t)L->N[d]), rj /= (size_t)L->N[d];
    }
    for (int d = 0; d < L->dim; d++) {
        const long lo = L->g[d], hi = L->g[d] + L->n[d];
        if (cj[d] < lo)
            cj[d] = 2 * lo - 1 - cj[d], ci[d] = 2 * lo - 1 - ci[d];
        else if (cj[d] >= hi)
            cj[d] = 2 * hi - 1 - cj[d], ci[d] = 2 * hi - 1 - ci[d];
    }
    for (int d = 0; d < L->dim; d++)
        if (cj[d] < L->g[d] || cj[d] >= L->g[d] + L->n[d] || ci[d] < 0 || ci[d] >= L->N[d])
            return -1;
    *pj = (cj[2] * L->N[1] + cj[1]) * L->N[0] + cj[0];
    *ij = (ci[2] * L->N[1] + ci[1]) * L->N[0] + ci[0];
    return 0;
}

/* the position of x in the ascending list v[0, n), or -1 */
static long find(const long *v, long n, long x)
{
    const long k = rdsph_par_lower(v, n, x);
    return k < n && v[k] == x ? k : -1;
}

long rdsph_pair_cuts(const rdsph_lattice *L, const double *D, long **idx_out, uint64_t **mask_out,
                     long *npairs)
{
    const rdsph_stencil *st = &L->st;
    *idx_out = NULL, *mask_out = NULL, *npairs = 0;
    /* the candidates: interior particles with D > 0 and an insoluble one in reach */
    unsigned char *near = malloc(L->np), *box = malloc(L->np);
    if (!near || !box) {
        free(near), free(box);
        return -1;
    }
    for (size_t i = 0; i < L->np; i++)
        near[i] = !(D[i] > 0);
    if (rdsph_lat_dilate(L, near, box)) {
        free(near), free(box);
        return -1;
    }
    /* marked in near: an insoluble particle in reach (not a no-flux face's
     * ghost), searched only where the box about i holds one at all */
    long n = 0;
#pragma omp parallel for schedule(dynamic, 4096) reduction(+ : n)
    for (size_t i = L->w0; i < L->w1; i++) {
        int hit = 0;
        if (box[i] && rdsph_lat_interior(L, i) && D[i] > 0)
            for (int q = 0; q < st->n && !hit; q++) {
                const long j = (long)i + st->off[q];
                hit = !(D[j] > 0) && rdsph_lat_interior(L, (size_t)j);
            }
        near[i] = (unsigned char)hit;
        n += hit;
    }
    free(box);
    long *cand = malloc(sizeof(long) * (size_t)(n + 1));
    if (!cand) {
        free(near);
        return -1;
    }
    n = 0;
    for (size_t i = L->w0; i < L->w1; i++)
        if (near[i])
            cand[n++] = (long)i;
    free(near);
    uint64_t *m = calloc(2 * (size_t)n + 2, sizeof(uint64_t));
    uint64_t *ms = calloc(2 * (size_t)n + 2, sizeof(uint64_t));
    int *mir = malloc(sizeof(int) * (size_t)(st->n + 1));
    if (!m || !ms || !mir) {
        free(cand), free(m), free(ms), free(mir);
        return -1;
    }
    for (int q = 0; q < st->n; q++)
        mir[q] = (int)entry_of(st, -st->off[q]);
    paths *P = malloc(sizeof *P);
    if (!P) {
        free(cand), free(m), free(ms), free(mir);
        return -1;
    }
    paths_build(L, P);
    /* the search only where a straight step path does not already reach
     * every entry (most particles beside a smooth wall) */
#pragma omp parallel for schedule(dynamic, 256)
    for (long k = 0; k < n; k++) {
        int all = 1;
        for (int q = 0; q < st->n && all; q++)
            all = !(D[cand[k] + st->off[q]] > 0) || straight(P, D, cand[k], q);
        if (all)
            m[2 * k] = m[2 * k + 1] = 0;
        else
            unreachable(L, D, cand[k], m + 2 * k);
    }
    free(P);
    /* the candidates whose own search cut something, as bits over the
     * particles: most of them cut nothing, and the symmetric pass below
     * looks a neighbour up only where its bit is set */
    uint64_t *bits = calloc(L->np / 64 + 2, sizeof(uint64_t));
    if (!bits) {
        free(cand), free(m), free(ms), free(mir);
        return -1;
    }
    for (long k = 0; k < n; k++)
        if (m[2 * k] | m[2 * k + 1])
            bits[cand[k] >> 6] |= (uint64_t)1 << (cand[k] & 63);
    /* symmetric: a pair is cut if either end cannot reach the other.  A
     * neighbour that is not a candidate has nothing insoluble in reach, so
     * the straight steps from it to i stay inside the stencil, and it sees
     * i.  A ghost mirrors its source p: the pair (i, ghost) is the mirror
     * of (p, i*), i* the image of i, and p's own cut of i* decides too (else
     * the two sides of a symmetry face would cut differently and lose mass) */
    long cut = 0, pairs = 0;
#pragma omp parallel for schedule(static) reduction(+ : pairs)
    for (long k = 0; k < n; k++) {
        uint64_t *o = ms + 2 * k;
        o[0] = m[2 * k], o[1] = m[2 * k + 1];
        for (int q = 0; q < st->n; q++) {
            const long j = cand[k] + st->off[q];
            if (!(D[j] > 0) || (o[q >> 6] >> (q & 63) & 1))
                continue;
            long p = j, qs = mir[q]; /* whose mask, and which entry of it */
            if (!rdsph_lat_interior(L, (size_t)j)) {
                long ij, pj;
                if (mirror_pair(L, cand[k], j, &ij, &pj))
                    continue;
                p = pj, qs = entry_of(st, ij - pj);
            }
            if (!(bits[p >> 6] >> (p & 63) & 1))
                continue;
            const long kj = qs >= 0 ? find(cand, n, p) : -1;
            if (kj >= 0 && (m[2 * kj + (qs >> 6)] >> (qs & 63) & 1))
                o[q >> 6] |= (uint64_t)1 << (q & 63);
        }
        pairs += __builtin_popcountll(o[0]) + __builtin_popcountll(o[1]);
    }
    free(m), free(mir), free(bits);
    for (long k = 0; k < n; k++) /* keep the cut ones, in order */
        if (ms[2 * k] | ms[2 * k + 1]) {
            cand[cut] = cand[k];
            ms[2 * cut] = ms[2 * k], ms[2 * cut + 1] = ms[2 * k + 1];
            cut++;
        }
    *idx_out = cand, *mask_out = ms, *npairs = pairs / 2;
    return cut;
}

const uint64_t *rdsph_bulk_cut_mask(const bulk *b, long i)
{
    const long k = b->cut_idx ? find(b->cut_idx, b->ncut, i) : -1;
    return k >= 0 ? b->cut_mask + 2 * k : NULL;
}

/* The band's pairs a thin wall cuts: two band particles interact (eq.
 * (9)-(11), the normals) only where they are connected through the
 * phase that carries the band (one-sided; both phases of a two-sided
 * interface) within the stencil's window, as the bulk's pairs are
 * (bulk_walls.c): the surfaces of the two faces of a wall one or two
 * particles thick do not exchange their surface mass or average their
 * concentrations across it. */
int rdsph_band_cuts(rdsph_band *b, const rdsph_scene *sc, int k)
{
    const rdsph_lattice *L = &sc->L;
    const rdsph_interface *f = &sc->c->ifc[k];
    const int carry = f->sides == 1 ? f->ph[0] : f->sides == 2 ? f->ph[1] : -1;
    double *pass = malloc(sizeof(double) * (L->np + 1));
    if (!pass)
        return -1;
    for (size_t i = 0; i < L->np; i++) {
        const int ph = L->phase[i];
        pass[i] = carry >= 0 ? ph == carry : ph == f->ph[0] || ph == f->ph[1];
    }
    long *idx = NULL, pairs = 0;
    uint64_t *mask = NULL;
    const long n = rdsph_pair_cuts(L, pass, &idx, &mask, &pairs);
    free(pass);
    if (n < 0)
        return -1;
    /* the cut entries among the band's, masks kept to band neighbours */
    long nc = 0, np = 0;
    for (long c = 0; c < n; c++) {
        const int e = b->map[idx[c]];
        if (e < 0 || (size_t)e >= b->nbi)
            continue;
        uint64_t m[2] = {0, 0};
        for (int q = 0; q < L->st.n; q++)
            if (rdsph_cut(mask + 2 * c, q) && b->map[idx[c] + L->st.off[q]] >= 0)
                m[q >> 6] |= (uint64_t)1 << (q & 63);
        if (!(m[0] | m[1]))
            continue;
        idx[nc] = e, mask[2 * nc] = m[0], mask[2 * nc + 1] = m[1];
        np += __builtin_popcountll(m[0]) + __builtin_popcountll(m[1]);
        nc++;
    }
    (void)pairs;
    b->ncut = nc, b->npaircut = np / 2;
    b->cut_e = idx, b->cut_m = mask;
    return 0;
}

const uint64_t *rdsph_band_cut_mask(const rdsph_band *b, long e)
{
    if (!b->ncut)
        return NULL;
    const long k = rdsph_par_lower(b->cut_e, b->ncut, e);
    return k < b->ncut && b->cut_e[k] == e ? b->cut_m + 2 * k : NULL;
}

int rdsph_band_pair_cut(const rdsph_lattice *L, const uint64_t *m, long i, long j)
{
    for (int q = 0; q < L->st.n; q++)
        if (L->st.off[q] == j - i)
            return rdsph_cut(m, q);
    return 0;
}
