/* boundaries.c — box faces and reservoirs.
 *
 * The ghost frame mirrors the interior (symmetry planes): phases, C and
 * diffusivities are reflected, so the pair fluxes across the face cancel.
 * A no-flux face reflects C but gives the ghosts D = 0: the harmonic mean of
 * eq. (12) then carries nothing across.  A fixed face holds its ghosts at the
 * given concentration (Dirichlet through the frame).  Reservoirs are regions
 * of interior particles held at fixed concentration; what the reset adds is
 * booked as inflow so the mass balance stays checkable in open scenes.
 *
 * Dirichlet accuracy: a reservoir or fixed face is a staircase of lattice
 * particles, so holding them at C0 puts the boundary wherever the lattice
 * happens to fall (an O(dx) error whose sign flips with the lattice, see
 * DESIGN).  Each pair of a free particle i (distance d_i inside the
 * boundary) and a fixed one j (d_j beyond it) instead sees
 *   C_j* = C0 + beta (C0 - C_i),  beta = d_j / d_i,
 * the linear extrapolation that puts C0 on the true boundary (Morris et al.
 * 1997 use the same construction for no-slip walls, capping beta at 1.5 for
 * stability; taken implicitly it needs no cap, and capping it measurably
 * leaves the boundary short of C0: 1.2 % against 0.4 % RMS on the annulus).  Distances come from
 * the reservoir's shape (exact for primitives) or the box face.  The extra
 * term w (C0 - C_i) is a relaxation that raises the diagonal of the
 * operator, so it is taken implicitly (backward Euler, per particle) to keep
 * the explicit limit of eq. (12) unchanged. */
#include <math.h>
#include <stdlib.h>

#include "../sim.h"

int rdsph_dirichlet_build(rdsph_sim *s, int sp, const int *src, rdsph_err *err)
{
    const rdsph_lattice *L = &s->L;
    const rdsph_case *c = s->c;
    const rdsph_stencil *st = &L->st;
    const double *D = s->D[sp];
    const size_t n = s->nfix[sp];
    int *entry = malloc(sizeof(int) * L->np);
    size_t cap = 256, m = 0;
    long *li = malloc(sizeof(long) * cap);
    double *lw = malloc(sizeof(double) * cap), *lc = malloc(sizeof(double) * cap);
    if (!entry || !li || !lw || !lc)
        goto oom;
    for (size_t i = 0; i < L->np; i++)
        entry[i] = -1;
    for (size_t q = 0; q < n; q++)
        entry[s->fix[sp][q]] = (int)q;
    for (size_t i = 0; i < L->np; i++) {
        double xi[3];
        if (entry[i] >= 0 || D[i] <= 0 || rdsph_lat_pos(L, i, xi))
            continue;
        for (int q = 0; q < st->n; q++) {
            const long j = (long)i + st->off[q];
            const int e = entry[j];
            if (e < 0 || D[i] + D[j] <= 0)
                continue;
            double xj[3], dj, di;
            rdsph_lat_pos(L, (size_t)j, xj);
            if (src[e] >= 0) {
                const rdsph_shape *sh = &c->res[src[e]].shape;
                dj = rdsph_shape_distance(sh, xj, c->dim);
                di = -rdsph_shape_distance(sh, xi, c->dim);
            } else {
                const int f = -1 - src[e], ax = f / 2;
                const double b = f % 2 ? c->hi[ax] : c->lo[ax], sg = f % 2 ? 1 : -1;
                dj = sg * (xj[ax] - b);
                di = sg * (b - xi[ax]);
            }
            if (!isfinite(dj) || !isfinite(di) || di <= 1e-9 * L->dx || dj < 0)
                continue;
            if (m == cap) {
                cap *= 2;
                long *a = realloc(li, sizeof(long) * cap);
                double *b2 = realloc(lw, sizeof(double) * cap);
                double *c2 = realloc(lc, sizeof(double) * cap);
                if (a)
                    li = a;
                if (b2)
                    lw = b2;
                if (c2)
                    lc = c2;
                if (!a || !b2 || !c2)
                    goto oom;
            }
            const double dh = 2 * D[i] * D[j] / (D[i] + D[j]);
            const double w = 2 * L->V * dh * st->lap[q] * (dj / di);
            if (m == 0 || li[m - 1] != (long)i) { /* one entry per particle */
                li[m] = (long)i;
                lw[m] = lc[m] = 0;
                m++;
            }
            lw[m - 1] += w;
            lc[m - 1] += w * s->fixval[sp][e];
        }
    }
    free(entry);
    s->dir_i[sp] = li;
    s->dir_w[sp] = lw;
    s->dir_c0[sp] = lc;
    s->ndir[sp] = m;
    return 0;
oom:
    free(entry), free(li), free(lw), free(lc);
    return rdsph_err_set(err, RDSPH_EFAIL, "out of memory for the Dirichlet boundaries");
}

void rdsph_dirichlet_rates(rdsph_sim *s, int sp, double *out)
{
    for (size_t q = 0; q < s->nfix_interior[sp]; q++)
        out[s->fix[sp][q]] = 0.0; /* held: what flows out of them is inflow */
}

void rdsph_dirichlet_apply(rdsph_sim *s, int sp, double dt)
{
    double *C = s->C[sp], in = 0;
    for (size_t q = 0; q < s->ndir[sp]; q++) { /* sequential: order fixed */
        const long i = s->dir_i[sp][q];
        const double c = (C[i] + dt * s->dir_c0[sp][q]) / (1 + dt * s->dir_w[sp][q]);
        in += c - C[i];
        C[i] = c;
    }
    s->inflow[sp] += in * s->L.V;
}

void rdsph_boundaries_fill(rdsph_sim *s)
{
    const rdsph_lattice *L = &s->L;
    for (int sp = 0; sp < s->nsp; sp++) {
        double *C = s->C[sp];
        const double *D = s->D[sp];
        for (size_t q = 0; q < L->nghost; q++) /* D = 0 ghosts hold 0: see sim.c */
            C[L->ghost[q]] = D[L->ghost[q]] > 0 ? C[L->gsrc[q]] : 0.0;
        /* fixed-face ghosts come after the interior reservoir entries */
        for (size_t q = s->nfix_interior[sp]; q < s->nfix[sp]; q++)
            C[s->fix[sp][q]] = s->fixval[sp][q];
    }
    s->ops[RDSPH_OP_GHOSTS]++;
}

void rdsph_reservoirs_apply(rdsph_sim *s)
{
    int any = 0;
    for (int sp = 0; sp < s->nsp; sp++) {
        double *C = s->C[sp], in = 0;
        for (size_t q = 0; q < s->nfix_interior[sp]; q++) {
            long i = s->fix[sp][q];
            in += s->fixval[sp][q] - C[i];
            C[i] = s->fixval[sp][q];
        }
        s->inflow[sp] += in * s->L.V;
        any |= s->nfix_interior[sp] > 0;
    }
    if (any)
        s->ops[RDSPH_OP_RESERVOIR]++;
}
