/* band_split.c — the colour gradient where the geometry splits a stencil.
 *
 * Eq. (7) sums the colour's jumps over the stencil: c_j - c_i.  Beside a
 * solid wall one or two particles thick the sum sees the wall's far side,
 * and the jumps of the two faces cancel: a fluid particle next to a
 * one-particle plate sees the fluid beyond it as its own phase, the
 * plate's particles see fluid on both sides, and the band of a flat plate
 * one particle thick carried 46 % of its area (two particles 92 %, three
 * 96 %); a fluid channel one particle wide lost its area the same way.
 *
 * Here the stencil is split by the geometry, within the window of the
 * stencil's reach around particle i (face-connected steps, as the cut
 * pairs of bulk_walls.c):
 *  - a particle of i's colour class (in the colour's phase or not) that i
 *    does not reach through its class is behind a wall: it counts as the
 *    other class, as the wall would if it were thick;
 *  - the particles of the other class fall into face-connected pieces
 *    (the two faces' sides); each piece is a side with a gradient of its
 *    own, in which the other pieces count as i's class.
 * The area of i is the sum of its sides' |gradient| V: both faces of a
 * plate particle, both walls of a channel particle.  Where i reaches every
 * particle of its class and the other class is one piece (every particle
 * beside a wall thicker than the stencil's reach) nothing changes. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "effect.h"
#include "../lattice/window.h"

#define SW 7 /* the window: the stencil's reach, 3, either side */

/* spread the bits of r through the bits of pass, face-connected (rows of
 * 7 bits, row z * SW + y, bit x; window.h's flood) */
static void flood(const uint8_t *pass, uint8_t *r, int nz)
{
    rdsph_win p, q;
    rdsph_win_clear(&p), rdsph_win_clear(&q);
    for (int k = 0; k < SW * nz; k++)
        rdsph_win_put_row(&p, k, pass[k]), rdsph_win_put_row(&q, k, r[k]);
    rdsph_win_flood(&p, &q);
    for (int k = 0; k < SW * nz; k++)
        r[k] = (uint8_t)rdsph_win_row(&q, k);
}

void rdsph_band_split_cells(const rdsph_lattice *L, rdsph_band_cells *w)
{
    const int c = SW / 2;
    for (int q = 0; q < L->st.n; q++) {
        const int x = (int)lround(L->st.e[q][0] / L->dx), y = (int)lround(L->st.e[q][1] / L->dx);
        const int z = L->dim == 3 ? (int)lround(L->st.e[q][2] / L->dx) + c : 0;
        w->row[q] = (unsigned char)(z * SW + y + c), w->bit[q] = (unsigned char)(x + c);
    }
}

/* The side of an entry q of i's class behind a wall: that of the first
 * particle of the other class on the segment from i to it (the nearest
 * other-class entry's where the segment slips between cells), -1 when none */
static int behind_side(const rdsph_lattice *L, const rdsph_band_cells *w, const uint8_t *cls,
                       const uint8_t *oth, const uint8_t (*piece)[SW * SW], int n,
                       const rdsph_band_side *s, int q)
{
    const rdsph_stencil *st = &L->st;
    const int c = SW / 2;
    int k = -1;
    for (int t = 1; t < 16 && k < 0; t++) {
        const int x = (int)lround(t / 16.0 * st->e[q][0] / L->dx) + c,
                  y = (int)lround(t / 16.0 * st->e[q][1] / L->dx) + c;
        const int z = L->dim == 3 ? (int)lround(t / 16.0 * st->e[q][2] / L->dx) + c : 0;
        const int r = z * SW + y;
        if (oth[r] >> x & 1)
            for (int p = 0; p < n && k < 0; p++)
                if (piece[p][r] >> x & 1)
                    k = p;
    }
    if (k < 0) { /* (the segment slips between cells: the nearest entry's side) */
        double best = HUGE_VAL;
        for (int p = 0; p < st->n; p++) {
            if (s->side[p] < 0)
                continue;
            const int rp = w->row[p], bp = w->bit[p];
            if (cls[rp] >> bp & 1)
                continue;
            double d2 = 0;
            for (int d = 0; d < 3; d++)
                d2 += (st->e[p][d] - st->e[q][d]) * (st->e[p][d] - st->e[q][d]);
            if (d2 < best)
                best = d2, k = s->side[p];
        }
    }
    return k;
}

int rdsph_band_split(const rdsph_lattice *L, const rdsph_band_cells *w, const double *colour,
                     int p0, int p1, size_t i, rdsph_band_side *s)
{
    const rdsph_stencil *st = &L->st;
    const int nz = L->dim == 3 ? SW : 1, c = SW / 2, cz = L->dim == 3 ? c : 0;
    const long sy = L->N[0], sz = (long)L->N[0] * L->N[1];
    const int mine = L->phase[i] == p0, partner = mine ? p1 : p0;
    /* nothing to split without the other class in the stencil: every entry
     * is then reached along the stencil's ball */
    int any = 0;
    for (int q = 0; q < st->n && !any; q++)
        any = (L->phase[(long)i + st->off[q]] == p0) != mine;
    if (!any)
        return 0;
    /* the window's cells of i's class, and of the other, as rows of bits */
    uint8_t cls[SW * SW], oth[SW * SW], part[SW * SW]; /* part: the interface's other phase */
    for (int z = 0; z < nz; z++)
        for (int y = 0; y < SW; y++) {
            uint8_t m = 0, pm = 0;
            const long j0 = (long)i + (y - c) * sy + (z - cz) * sz - c;
            for (int x = 0; x < SW; x++) {
                const int ph = L->phase[j0 + x];
                m |= (uint8_t)(((ph == p0) == mine) << x);
                pm |= (uint8_t)((ph == partner) << x);
            }
            cls[z * SW + y] = m, oth[z * SW + y] = (uint8_t)(~m & 0x7f), part[z * SW + y] = pm;
        }
    /* i's class as i reaches it */
    uint8_t reach[SW * SW];
    memset(reach, 0, sizeof reach);
    reach[cz * SW + c] = (uint8_t)(1u << c);
    flood(cls, reach, nz);
    /* the other class's pieces that hold stencil entries */
    uint8_t piece[RDSPH_BAND_MAXSIDES][SW * SW];
    int n = 0, behind = 0;
    memset(s->side, -1, sizeof s->side);
    for (int q = 0; q < st->n; q++) {
        const int row = w->row[q], bit = w->bit[q];
        if (cls[row] >> bit & 1) {
            behind |= !(reach[row] >> bit & 1);
            continue;
        }
        int k = 0;
        while (k < n && !(piece[k][row] >> bit & 1))
            k++;
        if (k == n) {
            if (n == RDSPH_BAND_MAXSIDES) {
                k = n - 1; /* (more pieces than sides: the last takes them) */
            } else {
                memset(piece[n], 0, sizeof piece[n]);
                piece[n][row] = (uint8_t)(1u << bit);
                flood(oth, piece[n], nz);
                n++;
            }
        }
        s->side[q] = (signed char)k;
    }
    if (n == 0 || (n == 1 && !behind))
        return 0;
    /* the sides are the pieces that hold the interface's other phase; a
     * piece of a third phase only (a solid behind a film of gas on a
     * liquid) is no side of this interface: its entries count for none */
    int map[RDSPH_BAND_MAXSIDES], ns = 0;
    for (int k = 0; k < n; k++) {
        int has = 0;
        for (int r = 0; r < SW * nz && !has; r++)
            has = (piece[k][r] & part[r]) != 0;
        map[k] = has ? ns++ : -2;
    }
    if (ns == 0)
        return 0;
    /* an entry of i's class behind a wall: the side of the first particle of
     * the other class on the segment from i to it */
    for (int q = 0; q < st->n; q++) {
        const int row = w->row[q], bit = w->bit[q];
        if (!(cls[row] >> bit & 1) || (reach[row] >> bit & 1))
            continue;
        const int k = behind_side(L, w, cls, oth, (const uint8_t(*)[SW * SW]) piece, n, s, q);
        s->side[q] = (signed char)(k < 0 ? 0 : k);
    }
    for (int q = 0; q < st->n; q++) /* pieces to sides */
        if (s->side[q] >= 0)
            s->side[q] = (signed char)map[s->side[q]];
    /* each side's gradient */
    n = ns;
    s->i = (long)i, s->n = n;
    const double ci = colour[i], other = mine ? 0.0 : 1.0;
    memset(s->g, 0, sizeof s->g);
    memset(s->a, 0, sizeof s->a);
    for (int q = 0; q < st->n; q++) {
        const int row = w->row[q], bit = w->bit[q];
        const long j = (long)i + st->off[q];
        const int own = cls[row] >> bit & 1, reached = reach[row] >> bit & 1;
        const double cj = own && !reached ? other : colour[j];
        const double w = L->V * (cj - ci) * st->lap[q];
        for (int k = 0; k < n; k++)
            if (s->side[q] == k || (own && reached))
                for (int d = 0; d < 3; d++)
                    s->g[k][d] += w * st->e[q][d];
    }
    for (int q = 0; q < st->n; q++) { /* entries of i's class, or of no side: no receivers */
        const int row = w->row[q], bit = w->bit[q];
        if ((cls[row] >> bit & 1) || s->side[q] < 0)
            s->side[q] = -1;
    }
    return 1;
}

static int side_order(const void *a, const void *b)
{
    const long x = ((const rdsph_band_side *)a)->i, y = ((const rdsph_band_side *)b)->i;
    return (x > y) - (x < y);
}

void rdsph_band_split_sort(rdsph_band_side *s, long n)
{
    if (n > 1)
        qsort(s, (size_t)n, sizeof *s, side_order);
}

/* The hand-over of the split givers (band_split.c): each side's share of
 * the giver's area (in proportion to the side's gradient) to the
 * receivers on that side, in proportion to W_ij A_i; a share meant for a
 * mirror image goes to its source.  In the split list's order. */
/* particle i, or the source of the mirror image i; -1 for another ghost */
static long source(const rdsph_lattice *L, long i)
{
    if (rdsph_lat_interior(L, (size_t)i))
        return i;
    const long g = rdsph_par_lower(L->ghost, (long)L->nghost, i);
    return g < (long)L->nghost && L->ghost[g] == i ? L->gsrc[g] : -1;
}

void rdsph_band_split_over(const rdsph_lattice *L, const double *area, const unsigned char *to,
                           const rdsph_band_side *split, long nsplit, double *add)
{
    const rdsph_stencil *st = &L->st;
    for (long k = 0; k < nsplit; k++) {
        const rdsph_band_side *sd = split + k;
        const long j = sd->i;
        if (!(area[j] > 0) || to[j] || j < (long)L->w0 || j >= (long)L->w1)
            continue;
        double gs[RDSPH_BAND_MAXSIDES], wsum[RDSPH_BAND_MAXSIDES] = {0}, gt = 0;
        for (int q = 0; q < st->n; q++) {
            const long i = j + st->off[q];
            if (sd->side[q] >= 0 && to[i] && area[i] > 0)
                wsum[sd->side[q]] += st->W[q] * area[i];
        }
        for (int c = 0; c < sd->n; c++) { /* (a side with no receiver: the others take it) */
            gs[c] = sd->a[c];
            gt += wsum[c] > 0 ? gs[c] : 0;
        }
        /* no side has a receiver: every receiver, as eq. (7)'s hand-over */
        double ws = 0;
        if (!(gt > 0))
            for (int q = 0; q < st->n; q++)
                if (to[j + st->off[q]] && area[j + st->off[q]] > 0)
                    ws += st->W[q] * area[j + st->off[q]];
        for (int q = 0; q < st->n; q++) {
            const long i = j + st->off[q], t = source(L, i);
            const int c = sd->side[q];
            if (t < 0 || !to[i] || !(area[i] > 0))
                continue;
            if (!(gt > 0)) {
                if (ws > 0)
                    add[t] += area[j] * st->W[q] * area[i] / ws;
            } else if (c >= 0 && wsum[c] > 0) {
                add[t] += area[j] * gs[c] / gt * st->W[q] * area[i] / wsum[c];
            }
        }
    }
}

/* The areas of the split particles that touch the interface's other
 * phase (touch[i]): the sum of their sides' (each side's into a[]),
 * whatever the projection of the largest side's gradient gave. */
void rdsph_band_split_areas(const rdsph_scene *sc, int analytic, int p0, const unsigned char *touch,
                            rdsph_band_side *split, long nsplit, double *area)
{
    for (long q = 0; q < nsplit; q++) {
        rdsph_band_side *sd = split + q;
        if (!touch[sd->i])
            continue;
        /* along the geometry's normal where it has one and the side's
         * gradient roughly follows it (the faces of a thin plate are
         * parallel; beside a third phase the nearest boundary of the colour's
         * phase can be another interface's), else the side's |gradient| */
        double x[3], ng[3], a = 0;
        rdsph_lat_pos(&sc->L, (size_t)sd->i, x);
        const int nrm = analytic && !rdsph_geometry_normal(&sc->geo, p0, x, ng);
        for (int c = 0; c < sd->n; c++) {
            const double *g = sd->g[c];
            const double gl = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
            const double gn = nrm ? fabs(g[0] * ng[0] + g[1] * ng[1] + g[2] * ng[2]) : 0;
            sd->a[c] = gn >= 0.70710678118654752 * gl ? gn : gl;
            a += sd->a[c];
        }
        area[sd->i] = a * sc->L.V;
    }
}
