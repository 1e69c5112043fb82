/* distribute.c — a simulation split over MPI ranks (par/par.h): the
 * slabs chosen to balance the load, the ranks' fields gathered on rank 0
 * for outputs, and a restart's state sent from rank 0 to the others. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"

int rdsph_sim_distribute(rdsph_sim *s, rdsph_par *par, char *msg, size_t len)
{
    const int size = rdsph_par_open(par);
    if (size < 0) {
        snprintf(msg, len, "out of memory for the decomposition");
        return -1;
    }
    if (size == 1)
        return 0;
    rdsph_lattice *L = &s->sc.L;
    const int axis = L->dim == 3 ? 2 : 1, n = L->n[axis], g = L->g[axis];
    /* boundaries at planes g + 4k, 1 <= k <= kmax: every slab at least 4 interior planes */
    const int kmax = (n - RDSPH_PAR_PLANES) / RDSPH_PAR_PLANES;
    if (size - 1 > kmax) {
        snprintf(msg, len,
                 "%d ranks for a lattice of %d planes along %c: a rank needs at least %d planes "
                 "and slab boundaries fall on multiples of %d planes, so at most %d ranks can "
                 "share it (run with fewer ranks, or decrease dx)",
                 size, n, "xyz"[axis], RDSPH_PAR_PLANES, RDSPH_PAR_PLANES, kmax + 1);
        return -1;
    }
    par->axis = axis;
    par->plane = axis == 2 ? (size_t)L->N[0] * (size_t)L->N[1] : (size_t)L->N[0];
    par->lo = malloc(sizeof(int) * (size_t)(size + 1));
    par->weight = calloc((size_t)size, sizeof(double));
    double *w = calloc((size_t)L->N[axis], sizeof(double));
    if (!par->lo || !par->weight || !w) {
        free(w);
        snprintf(msg, len, "out of memory for the decomposition");
        return -1;
    }
    /* the load of each plane: its particles, and six for each band particle
     * (the band operators cost about six bulk updates a particle) */
    for (int p = g; p < g + n; p++)
        w[p] = (double)L->nint / n;
    for (int k = 0; k < s->c->nif; k++) {
        const rdsph_band *b = s->sc.band[k];
        for (size_t e = 0; b && e < b->nbi; e++)
            w[(size_t)b->idx[e] / par->plane] += 6;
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
    for (int r = 0; r < size; r++)
        for (int p = par->lo[r]; p < par->lo[r + 1]; p++)
            par->weight[r] += w[p];
    free(w);
    par->own_lo = par->lo[par->rank], par->own_hi = par->lo[par->rank + 1];
    par->i0 = (size_t)par->own_lo * par->plane, par->i1 = (size_t)par->own_hi * par->plane;
    L->par = par;
    /* each rank books the inflow through its own particles from here on */
    for (int sp = 0; sp < s->c->nsp; sp++)
        s->inflow_part[sp] = par->rank == 0 ? s->inflow[sp] : 0.0;
    s->ctx.inflow = s->inflow_part;
    return 0;
}

void rdsph_sim_gather(rdsph_sim *s)
{
    const rdsph_lattice *L = &s->sc.L;
    if (!rdsph_par_on(L))
        return;
    const rdsph_par *p = L->par;
    long a[1025];
    long *r = p->size < 1024 ? a : malloc(sizeof(long) * (size_t)(p->size + 1));
    if (!r)
        exit(rdsph_par_abort(RDSPH_EFAIL));
    for (int q = 0; q <= p->size; q++)
        r[q] = p->lo[q];
    for (int sp = 0; sp < s->c->nsp; sp++)
        rdsph_par_gatherv(L, s->st.C[sp], r, p->plane);
    for (int k = 0; k < s->c->nif; k++) {
        const rdsph_band *b = s->sc.band[k];
        if (!b)
            continue;
        for (int q = 0; q <= p->size; q++)
            r[q] = q == p->size ? (long)b->nbi
                                : rdsph_par_lower(b->idx, (long)b->nbi, p->lo[q] * (long)p->plane);
        const int ns = rdsph_scene_slots(&s->sc, k);
        for (int q = 0; q < ns; q++) {
            rdsph_par_gatherv(L, s->st.m[k][q], r, 1);
            rdsph_par_gatherv(L, s->st.G[k][q], r, 1);
        }
        if (p->rank == 0) { /* mirror images of sources on other ranks */
            rdsph_band_mirror(b, ns, s->st.m[k]);
            rdsph_band_mirror(b, ns, s->st.G[k]);
        }
    }
    if (r != a)
        free(r);
    rdsph_par_sum(L, s->inflow_part, s->inflow, s->c->nsp);
}

void rdsph_sim_bcast(rdsph_sim *s)
{
    const rdsph_lattice *L = &s->sc.L;
    if (!rdsph_par_on(L))
        return;
    rdsph_par_bcast(L, &s->st.t, sizeof s->st.t);
    rdsph_par_bcast(L, &s->st.step, sizeof s->st.step);
    rdsph_par_bcast(L, s->mass0, sizeof(double) * (size_t)s->c->nsp);
    rdsph_par_bcast(L, s->inflow, sizeof(double) * (size_t)s->c->nsp);
    for (int sp = 0; sp < s->c->nsp; sp++)
        rdsph_par_bcast(L, s->st.C[sp], sizeof(double) * L->np);
    for (int k = 0; k < s->c->nif; k++) {
        const rdsph_band *b = s->sc.band[k];
        for (int q = 0; b && q < rdsph_scene_slots(&s->sc, k); q++) {
            rdsph_par_bcast(L, s->st.m[k][q], sizeof(double) * b->nb);
            rdsph_par_bcast(L, s->st.G[k][q], sizeof(double) * b->nb);
        }
    }
    for (int i = 0; i < s->plan.n; i++) {
        rdsph_par_bcast(L, &s->plan.e[i].due, sizeof s->plan.e[i].due);
        rdsph_par_bcast(L, &s->plan.e[i].pending, sizeof s->plan.e[i].pending);
    }
    /* the inflow so far is rank 0's share */
    for (int sp = 0; sp < s->c->nsp; sp++)
        s->inflow_part[sp] = L->par->rank == 0 ? s->inflow[sp] : 0.0;
}
