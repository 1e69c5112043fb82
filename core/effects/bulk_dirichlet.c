/* bulk_dirichlet.c — the Dirichlet corrections of bulk diffusion
 * (bulk_diffusion.c's header says why): each pair of a free particle i and
 * a held one j sees C_j* = C0 + beta (C0 - C_i), beta = d_j / d_i, taken
 * implicitly per particle after the explicit update. */
#include <math.h>
#include <stdlib.h>

#include "../geometry/shape.h"
#include "bulk_diffusion.h"

int rdsph_bulk_dirichlet_build(bulk *b, rdsph_err *err)
{
    const rdsph_scene *sc = b->sc;
    const rdsph_lattice *L = &sc->L;
    const rdsph_case *c = sc->c;
    const rdsph_stencil *st = &L->st;
    const int sp = b->sp;
    const double *D = b->D;
    const size_t n = sc->nfix[sp];
    int *entry = calloc(L->np, sizeof(int)); /* zero (not -1) beyond the particles held */
    size_t cap = 256, m = 0;
    long *li = malloc(sizeof(long) * cap);
    double *lw = malloc(sizeof(double) * cap), *lc = malloc(sizeof(double) * cap);
    int *ls = malloc(sizeof(int) * cap);
    if (!entry || !li || !lw || !lc || !ls)
        goto oom;
    size_t r0, r1; /* held, and the stencil's reach */
    rdsph_lat_reach(L, &r0, &r1);
    for (size_t i = r0; i < r1; i++)
        entry[i] = -1;
    for (size_t q = 0; q < n; q++)
        entry[sc->fix[sp][q]] = (int)q;
    /* mirror images of held particles beyond a symmetry face are held
     * too (the frame copies their C0): their pairs get the correction the
     * full domain's particles there would, with the distance at the
     * image's own position */
    for (size_t q = 0; q < L->nghost; q++) {
        const int e = entry[L->gsrc[q]];
        if (entry[L->ghost[q]] < 0 && e >= 0 && (size_t)e < sc->nfix_interior[sp])
            entry[L->ghost[q]] = e;
    }
    for (size_t i = L->w0; i < L->w1; i++) {
        double xi[3];
        if (entry[i] >= 0 || D[i] <= 0 || rdsph_lat_pos(L, i, xi))
            continue;
        const uint64_t *cut = rdsph_bulk_cut_mask(b, (long)i); /* pairs a thin wall cuts */
        for (int q = 0; q < st->n; q++) {
            const long j = (long)i + st->off[q];
            const int e = entry[j];
            if (e < 0 || D[i] + D[j] <= 0 || (cut && (cut[q >> 6] >> (q & 63) & 1)))
                continue;
            double xj[3], dj, di;
            rdsph_lat_pos(L, (size_t)j, xj);
            const int src = sc->fixsrc[sp][e];
            if (src >= 0) {
                const rdsph_shape *sh = &c->res[src].shape;
                dj = rdsph_shape_distance(sh, xj, c->dim);
                di = -rdsph_shape_distance(sh, xi, c->dim);
            } else {
                const int f = -1 - src, ax = f / 2;
                const double bd = f % 2 ? c->hi[ax] : c->lo[ax], sg = f % 2 ? 1 : -1;
                dj = sg * (xj[ax] - bd);
                di = sg * (bd - xi[ax]);
            }
            if (!isfinite(dj) || !isfinite(di) || di <= 1e-9 * L->dx || dj < 0)
                continue;
            if (m == cap) {
                cap *= 2;
                if (rdsph_grow(&li, cap, sizeof *li) || rdsph_grow(&lw, cap, sizeof *lw) ||
                    rdsph_grow(&lc, cap, sizeof *lc) || rdsph_grow(&ls, cap, sizeof *ls))
                    goto oom;
            }
            const double dh = 2 * D[i] * D[j] / (D[i] + D[j]);
            /* the pair's factor for the flux along a wall (bulk_parallel.c) */
            const double w =
                2 * L->V * dh * st->lap[q] * rdsph_bulk_parallel_pair(b, (long)i, q) * (dj / di);
            if (m == 0 || li[m - 1] != (long)i) { /* one entry per particle */
                li[m] = (long)i;
                lw[m] = lc[m] = 0;
                ls[m] = src;
                m++;
            }
            const double vi = rdsph_vol(b->vol, (long)i); /* the rate of i's own volume */
            lw[m - 1] += w / vi;
            lc[m - 1] += w / vi * sc->fixval[sp][e];
        }
    }
    free(entry);
    b->dir_i = li;
    b->dir_w = lw;
    b->dir_c0 = lc;
    b->dir_src = ls;
    b->ndir = m;
    return 0;
oom:
    free(entry), free(li), free(lw), free(lc), free(ls);
    return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the Dirichlet boundaries");
}

/* The implicit Dirichlet relaxation of the particles beside a held
 * boundary, after the explicit update. */
void rdsph_bulk_dirichlet_relax(const bulk *b, rdsph_ctx *ctx, double dt)
{
    const rdsph_lattice *L = &b->sc->L;
    double *C = ctx->state->C[b->sp];
    double in = 0;
    for (size_t q = 0; q < b->ndir; q++) { /* sequential: order fixed */
        const long i = b->dir_i[q];
        if (!rdsph_par_owns(L, i))
            continue;
        const double c = (C[i] + dt * b->dir_c0[q]) / (1 + dt * b->dir_w[q]);
        in += (c - C[i]) * rdsph_vol(b->vol, i);
        C[i] = c;
    }
    rdsph_book(ctx->inflow, RDSPH_MAXSP, b->sp, in * L->V);
}

void rdsph_bulk_dirichlet_flux(const void *state, const double *C, double *F)
{
    const bulk *b = state;
    const rdsph_lattice *L = &b->sc->L;
    for (size_t q = 0; b->dir_src && q < b->ndir; q++) {
        const long i = b->dir_i[q];
        if (!rdsph_par_owns(L, i))
            continue;
        /* each entry to the source of its first pair */
        const int src = b->dir_src[q] >= 0 ? 6 + b->dir_src[q] : -1 - b->dir_src[q];
        F[src] += L->V * rdsph_vol(b->vol, i) * (b->dir_c0[q] - b->dir_w[q] * C[i]);
    }
}

double rdsph_bulk_diffusion_bytes(const void *state, const rdsph_scene *sc, int target, double np)
{
    (void)target;
    const bulk *b = state;
    const rdsph_lattice *L = &sc->L;
    const double rows = (double)L->np / (L->n[0] + 2 * RDSPH_GHOST) + 1, n = (double)L->st.n;
    const double ne = b->par_e ? (double)b->par_e[b->npar] : 0, nh = sc->nfix_interior[b->sp];
    double sinks = 0; /* the weighted walls' sharp sinks (bulk_sharp.c) */
    for (int k = 0; k < sc->c->nif; k++)
        sinks += b->cv_sink[k] && sc->band[k] ? 8.0 * (double)(sc->band[k]->nbi + 1) : 0;
    /* W and the spare field (D / vol, the naive twin's rate); the general
     * path's particles, masks and pair rows; the Dirichlet corrections; the
     * wall-parallel lists; the curved walls' factors; the rows' CSR (3)
     * and books (3), the held particles */
    return np * (16 + (b->own_dv ? 8 : 0) + (b->rate ? 8 : 0)) +
           (double)b->ngen * (8 + 16 + (b->pdi ? 8 : 0)) + 8 * n * (double)b->njump +
           28.0 * (double)b->ndir + 16.0 * (double)b->npar + 12 * ne +
           (double)b->cv_n * (8 + 8 * n) + sinks + 8 * rows * 6 + 8 * nh +
           (b->implicit == RDSPH_BULK_SDIRK2 ? rdsph_bulk_implicit_bytes(sc)
            : b->implicit == RDSPH_BULK_RKL2 ? 32 * np + rdsph_bulk_rkl2_bytes(sc)
                                             : 0);
}
