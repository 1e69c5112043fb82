/* distribute.c — a simulation split over MPI ranks (par/par.h), once its
 * windows are built (scene/decompose.c chose the slabs): the ranks' loads
 * and the band's totals for the plan, each rank's book of the inflow, and
 * the inflow over the ranks. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"

void rdsph_sim_distribute(rdsph_sim *s, rdsph_par *par)
{
    rdsph_lattice *L = &s->sc.L;
    if (!rdsph_par_on(L))
        return;
    /* the loads as built: particles and six for each band particle */
    double *w = calloc((size_t)par->size, sizeof(double));
    if (!w)
        exit(rdsph_par_abort(RDSPH_EFAIL));
    const int ax = par->axis;
    int a, b;
    rdsph_par_rows(L, ax, &a, &b);
    w[par->rank] = (double)(b - a) * (double)L->nint / L->n[ax];
    for (int k = 0; k < s->c->nif; k++) {
        rdsph_band *bd = (rdsph_band *)s->sc.band[k];
        long e0 = 0, e1 = 0;
        if (bd)
            rdsph_par_span(L, bd->idx, (long)bd->nbi, &e0, &e1);
        w[par->rank] += 6.0 * (double)(e1 - e0);
        /* the band's totals for the plan: its entries, and those of them
         * that read their own C (ell = 0), on each rank's own planes */
        long un = 0;
        for (long e = e0; bd && bd->ell && e < e1; e++)
            un += bd->ell[e] == 0;
        const double v[2] = {(double)(e1 - e0), (double)un};
        double t[2];
        rdsph_par_sum(L, v, t, 2);
        if (bd)
            bd->nall = (size_t)t[0], bd->unresolved_all = (long)t[1];
    }
    rdsph_par_sum(L, w, par->weight, par->size);
    free(w);
    /* each rank books the inflow through its own particles from here on */
    for (int sp = 0; sp < s->c->nsp; sp++)
        s->inflow_part[sp] = par->rank == 0 ? s->inflow[sp] : 0.0,
        s->inflow_part[RDSPH_MAXSP + sp] = 0.0;
    s->ctx.inflow = s->inflow_part;
    for (int q = 0; q < RDSPH_LEDGER_N; q++)
        s->ledger_part[q] = par->rank == 0 ? s->ledger[q] : 0.0,
        s->ledger_part[RDSPH_LEDGER_N + q] = 0.0;
    s->ctx.ledger = s->ledger_part;
}

void rdsph_sim_collect(rdsph_sim *s)
{
    if (rdsph_par_on(&s->sc.L)) /* a serial run books into s->inflow itself */
    {
        rdsph_par_sum(&s->sc.L, s->inflow_part, s->inflow, s->c->nsp);
        rdsph_par_sum(&s->sc.L, s->inflow_part + RDSPH_MAXSP, s->inflow + RDSPH_MAXSP, s->c->nsp);
        rdsph_par_sum(&s->sc.L, s->ledger_part, s->ledger, 2 * RDSPH_LEDGER_N);
    }
}
