/* accuracy.c — the time step the exchange's accuracy allows
 * (time.tolerance): step doubling of the implicit exchange at the initial
 * state.  One step of h and two of h/2 from the same data differ by
 * (2^p - 1)/2^p of the local error of the step h (order p: 1 for backward
 * Euler, 2 for SDIRK2), so the local error is K h^(p+1) with K from that
 * difference, and the error at time.end, T/h steps of it, is K T h^p; dt is
 * chosen to make that time.tolerance.  Measured at the start, where a
 * surface taking up from a fresh bulk changes fastest; estimated twice (at
 * the trial step and at the step it gives), since K changes with h for
 * nonlinear chemistry.  The local errors of a relaxing chemistry do not
 * add up over the whole run: each decays at the local rate lambda (the
 * Gershgorin row of the exchange Jacobian at the worst particle), so the
 * errors are summed over tau = min(T, 1/lambda) instead of T.  Nothing of
 * the run's state is touched. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"

/* max |Gamma_h - Gamma_{h/2,h/2}| over the exchange's band, or NaN; the
 * particle where it is largest in *worst. */
static double doubling(rdsph_sim *s, rdsph_effect *e, double h, size_t *worst)
{
    const rdsph_case *c = s->c;
    const int k = e->target;
    const rdsph_band *b = s->sc.band[k];
    const int ns = rdsph_scene_slots(&s->sc, k);
    const size_t np = s->sc.L.np, nb = b->nb + 1;
    long e0, e1; /* this rank's entries */
    rdsph_par_span(&s->sc.L, b->idx, (long)b->nbi, &e0, &e1);
    rdsph_state st[2];
    double inflow[2 * RDSPH_MAXSP] = {0}, ledger[2 * RDSPH_LEDGER_N] = {0};
    int bad = 0;
    memset(st, 0, sizeof st);
    for (int q = 0; q < 2; q++) {
        st[q] = s->st;
        for (int sp = 0; sp < c->nsp; sp++) {
            st[q].C[sp] = malloc(sizeof(double) * np);
            bad |= !st[q].C[sp];
            if (st[q].C[sp])
                memcpy(st[q].C[sp] + s->sc.L.w0, s->st.C[sp] + s->sc.L.w0,
                       sizeof(double) * (s->sc.L.w1 - s->sc.L.w0)); /* the particles held */
        }
        for (int a = 0; a < ns; a++) {
            st[q].m[k][a] = malloc(sizeof(double) * nb);
            bad |= !st[q].m[k][a];
            if (st[q].m[k][a])
                memcpy(st[q].m[k][a], s->st.m[k][a], sizeof(double) * b->nb);
        }
    }
    double err = NAN;
    if (!bad) {
        rdsph_err f;
        rdsph_ctx ctx = s->ctx;
        ctx.inflow = inflow;
        ctx.ledger = ledger; /* trial steps: their books are not the run's */
        ctx.t0 = s->st.t;
        ctx.lat = NULL, ctx.lat_band = NULL; /* a scratch lattice of its own, freed below */
        ctx.state = &st[0];
        int rc = e->type->apply(e->state, &ctx, h, &f);
        ctx.state = &st[1];
        rc |= e->type->apply(e->state, &ctx, 0.5 * h, &f);
        ctx.t0 = s->st.t + 0.5 * h;
        rc |= e->type->apply(e->state, &ctx, 0.5 * h, &f);
        if (!rc) {
            err = 0;
            for (int a = 0; a < ns; a++)
                for (size_t i = (size_t)e0; i < (size_t)e1; i++) {
                    const double d = fabs(st[0].m[k][a][i] - st[1].m[k][a][i]) / b->A[i];
                    if (d > err)
                        err = d, *worst = i;
                }
        }
        free(ctx.lat);
    }
    for (int q = 0; q < 2; q++) {
        for (int sp = 0; sp < c->nsp; sp++)
            free(st[q].C[sp]);
        for (int a = 0; a < ns; a++)
            free(st[q].m[k][a]);
    }
    return err;
}

/* The local relaxation rate of band particle i of interface k: the largest
 * Gershgorin row of d(dGamma/dt)/dGamma at the initial state. */
static double rate(const rdsph_sim *s, int k, size_t i)
{
    const rdsph_interface *f = &s->c->ifc[k];
    const rdsph_model *m = &f->plugin->model;
    const rdsph_band *b = s->sc.band[k];
    const int ns = m->nslots;
    double C[RDSPH_MODEL_MAX_SLOTS] = {0}, G[RDSPH_MODEL_MAX_SLOTS] = {0};
    double dC[RDSPH_MODEL_MAX_SLOTS * RDSPH_MODEL_MAX_SLOTS] = {0},
                                      dG[RDSPH_MODEL_MAX_SLOTS * RDSPH_MODEL_MAX_SLOTS] = {0};
    for (int a = 0; a < ns; a++) {
        const int sp = f->slot_species[a];
        C[a] = s->st.C[sp][b->idx[i]];
        G[a] = fmax(s->st.m[k][a][i] / b->A[i], 0);
    }
    double x[3];
    rdsph_lat_pos(&s->sc.L, (size_t)b->idx[i], x);
    rdsph_plugin_model = m->name, rdsph_plugin_fn = "jacobian()";
    const int rc =
        rdsph_model_eval1(f->plugin, f->params, s->st.t, x, C, G, NULL, NULL, NULL, NULL, dC, dG);
    rdsph_plugin_fn = NULL;
    if (rc)
        return 0;
    double lam = 0;
    for (int a = 0; a < ns; a++) {
        double row = 0;
        for (int q = 0; q < ns; q++) {
            const int held =
                s->sc.held[f->slot_species[q]] && s->sc.held[f->slot_species[q]][b->idx[i]];
            row += fabs(dG[a * ns + q] - (held ? 0 : b->A[i] / s->sc.L.V) * dC[a * ns + q]);
        }
        lam = fmax(lam, row);
    }
    return lam;
}

double rdsph_sim_dt_accuracy(rdsph_sim *s, double h0, double tol)
{
    const rdsph_case *c = s->c;
    const int p = s->sc.exchange_scheme == RDSPH_EXCHANGE_SDIRK2 ? 2 : 1;
    const double gain = pow(2.0, p) / (pow(2.0, p) - 1);
    double best = HUGE_VAL;
    for (int i = 0; i < s->plan.n; i++) {
        rdsph_effect *e = &s->plan.e[i];
        if (!e->type->doubling || !s->sc.implicit || !s->sc.band[e->target])
            continue;
        double h = h0;
        const double t0 = rdsph_wtime();
        for (int pass = 0; pass < 2; pass++) {
            size_t worst = 0;
            const double dl = doubling(s, e, h, &worst);
            double lam = dl > 0 ? rate(s, e->target, worst) : 0;
            /* over the ranks: the largest, and the rate where it is */
            const double d = rdsph_par_max(&s->sc.L, dl, &lam);
            if (!(d > 0)) /* no chemistry to resolve, or the trial failed */
                break;
            const double tau = lam > 0 ? fmin(c->t_end, 1 / lam) : c->t_end;
            const double K = gain * d / pow(h, p + 1);
            const double hn = pow(tol / (K * tau), 1.0 / p);
            if (!(hn < h)) {
                h = hn; /* the trial step is accurate enough */
                break;
            }
            h = hn;
        }
        e->setup_seconds += rdsph_wtime() - t0; /* the set-up's, as its dt limit */
        if (h < h0 && h < best)
            best = h;
    }
    return best;
}
