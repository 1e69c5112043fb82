/* time.c — the case's 'time' section: the end, the step and how it is
 * chosen, the schemes of the exchange, bulk and surface diffusion, and the
 * run's knobs (docs/case-format.md). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../plugin/plugin.h"
#include "parse.h"

/* Whether species sp diffuses in the bulk: soluble with D > 0 somewhere,
 * and not held everywhere by a reservoir (as bulk_diffusion.c decides,
 * the phases' particles aside). */
static int diffuses(const rdsph_case *c, int sp)
{
    for (int r = 0; r < c->nres; r++)
        if (c->res[r].has[sp] && c->res[r].shape.kind == RDSPH_SHAPE_ALL && !c->res[r].shape.invert)
            return 0;
    for (int p = 0; p < c->nph; p++)
        if (c->sp[sp].soluble[p] && c->sp[sp].D[p] > 0)
            return 1;
    return 0;
}

/* Whether interface k's exchange can go inside RKL2's stages
 * (time.exchange: coupled, exchange_rate.c): a version-1 model whose slots
 * are all one species that diffuses in the bulk. */
static int can_couple(const rdsph_case *c, int k)
{
    const rdsph_interface *f = &c->ifc[k];
    if (!f->plugin || f->plugin->v2)
        return 0;
    const int sp = f->slot_species[0];
    int one = 1;
    for (int a = 1; a < f->plugin->model.nslots; a++)
        one &= f->slot_species[a] == sp;
    return one && diffuses(c, sp) && !c->sp[sp].surface_only;
}

/* The local rate of interface k's exchange in RKL2's stages, put a priori:
 * its model's Jacobian at the case's largest given concentration of each
 * slot's species (initial, held, on fixed faces; 1 where none is) and its
 * initial Gamma, |dS/dC| over dx (a band particle's area over its volume)
 * and |dS/dGamma|, the largest row sum; 0 if it cannot be evaluated. */
static double exchange_rate(const rdsph_case *c, int k)
{
    const rdsph_interface *f = &c->ifc[k];
    const int ns = f->plugin->model.nslots;
    double C[RDSPH_MODEL_MAX_SLOTS], G[RDSPH_MODEL_MAX_SLOTS];
    double dC[RDSPH_MODEL_MAX_SLOTS * RDSPH_MODEL_MAX_SLOTS] = {0};
    double dG[RDSPH_MODEL_MAX_SLOTS * RDSPH_MODEL_MAX_SLOTS] = {0};
    for (int a = 0; a < ns; a++) {
        const int sp = f->slot_species[a];
        double v = 0;
        for (int p = 0; p < c->nph; p++)
            v = fmax(v, c->sp[sp].C0[p]);
        for (int r = 0; r < c->nres; r++)
            v = c->res[r].has[sp] ? fmax(v, c->res[r].value[sp]) : v;
        for (int q = 0; q < 6; q++)
            v = c->face[q].has[sp] ? fmax(v, c->face[q].value[sp]) : v;
        C[a] = v > 0 ? v : 1, G[a] = c->sp[sp].G0[k];
    }
    rdsph_plugin_guard_install(); /* (a model that crashes is named, as in the step) */
    rdsph_plugin_model = f->plugin->model.name, rdsph_plugin_fn = "jacobian()";
    const int rc = rdsph_plugin_jacobian(f->plugin, f->params, 1, C, G, dC, dG);
    rdsph_plugin_fn = NULL;
    if (rc)
        return 0;
    double rho = 0;
    for (int a = 0; a < ns; a++) {
        double row = 0;
        for (int b = 0; b < ns; b++)
            row += fabs(dC[a * ns + b]) / c->dx + fabs(dG[a * ns + b]);
        rho = isfinite(row) && row > rho ? row : rho;
    }
    return rho;
}

/* time.bulk: auto.  Forward Euler unless the case asks for accuracy in
 * time (time.tolerance, dt: auto) and RKL2 by accuracy with the exchange
 * inside its stages can take it: the first reason against it goes into
 * bulk_why for the plan.  The step RKL2 would take, before its sub-steps,
 * is put a priori at end / 10 or at surface diffusion's limit over 2.05
 * (0.5 dx^2 / D_s, a bound below the computed one), forward Euler's at
 * 0.5 dx^2 / D_max; below 12 of forward Euler's steps to it, RKL2 saves
 * too little (at one sub-step a step RKL2 takes about 2.1 sqrt(n) + 2
 * sweeps for n of forward Euler's). */
static void bulk_auto(rdsph_case *c)
{
    double dmax = 0, dsmax = 0;
    for (int s = 0; s < c->nsp; s++) {
        for (int p = 0; p < c->nph && diffuses(c, s); p++)
            dmax = c->sp[s].soluble[p] && c->sp[s].D[p] > dmax ? c->sp[s].D[p] : dmax;
        for (int k = 0; k < c->nif; k++)
            dsmax = c->sp[s].Ds[k] > dsmax ? c->sp[s].Ds[k] : dsmax;
    }
    const double fe = 0.5 * c->dx * c->dx / dmax;
    const double base =
        fmin(c->t_end / 10, dsmax > 0 ? 0.5 * c->dx * c->dx / dsmax / 2.05 : HUGE_VAL);
    const char *no = NULL;
    int k = 0, named = -1; /* (the interface named where it is the reason) */
    while (k < c->nif && can_couple(c, k))
        k++;
    if (!c->tolerance_given || !(c->tolerance > 0))
        no = "no time.tolerance given";
    else if (!c->dt_auto)
        no = "time.dt given";
    else if (!(dmax > 0))
        no = "nothing diffuses in the bulk";
    else if (c->nrx > 0)
        no = "bulk reactions (their Strang splitting needs the exchange's SDIRK2)";
    else if (c->exchange_scheme != RDSPH_EXCHANGE_AUTO && c->nif > 0)
        no = "time.exchange given (RKL2 wants the exchange inside its stages: coupled)";
    else if (k < c->nif)
        no = "an interface whose exchange cannot go inside RKL2's stages", named = k;
    else if (base < 12 * fe)
        no = "forward Euler's step is within 12x of the step RKL2 would take";
    int stiff = -1; /* an exchange far faster than diffusion: RKL2's stages would be for it */
    double rate = 0;
    for (int q = 0; !no && q < c->nif && stiff < 0; q++)
        if ((rate = exchange_rate(c, q)) > 4 * (2 / fe))
            stiff = q;
    if (stiff >= 0) {
        c->bulk_implicit = RDSPH_BULK_EXPLICIT;
        snprintf(c->bulk_why, sizeof c->bulk_why,
                 "time.bulk: auto kept forward Euler: the exchange on '%s' is stiff (its local "
                 "rate about %.3g, over 4x diffusion's %.3g: RKL2's stages would be its; the "
                 "split exchange takes it implicitly)",
                 c->ifc[stiff].name, rate, 2 / fe);
        return;
    }
    if (no) {
        c->bulk_implicit = RDSPH_BULK_EXPLICIT;
        snprintf(c->bulk_why, sizeof c->bulk_why, "time.bulk: auto kept forward Euler: %s%s%s%s",
                 no, named >= 0 ? " ('" : "", named >= 0 ? c->ifc[named].name : "",
                 named >= 0 ? "': a version-2 model, or not one species that diffuses)" : "");
        return;
    }
    c->bulk_implicit = RDSPH_BULK_RKL2, c->bulk_auto = 1;
    if (c->nif > 0)
        c->exchange_scheme = RDSPH_EXCHANGE_COUPLED, c->implicit = 1;
    snprintf(c->bulk_why, sizeof c->bulk_why,
             "time.bulk: auto chose RKL2 by accuracy%s (time.tolerance %g given; forward Euler's "
             "step, about %.3g, would take %.0f to the %.3g RKL2 takes before its sub-steps)",
             c->nif > 0 ? " with the exchange inside its stages" : "", c->tolerance, fe,
             ceil(base / fe), base);
}

/* time.bulk (after the exchange's scheme): auto resolved, and coupled
 * refused without RKL2 */
static int parse_bulk(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    rdsph_node *v;
    if ((v = rdsph_node_get(n, "bulk"))) {
        /* explicit (the default): forward Euler at its stable step; auto:
         * bulk_auto; implicit: SDIRK2 on the same operator, solved by conjugate
         * gradients with a multigrid preconditioner; rkl2: RKL2 super
         * time stepping, as many stages as dt needs (bulk_implicit.c) */
        static const char *const bk[] = {"explicit", "implicit", "rkl2", "auto"};
        rdsph_case_pos_of(&c->bulk_at, v);
        TRY(rdsph_choice(e, v, "'bulk'", bk, 4, &c->bulk_implicit));
    }
    if (c->bulk_implicit == 3) /* auto: by time.tolerance */
        bulk_auto(c);
    if (c->exchange_scheme == RDSPH_EXCHANGE_COUPLED && c->bulk_implicit != RDSPH_BULK_RKL2)
        return rdsph_at(e, rdsph_node_get(n, "exchange"),
                        "'exchange': coupled takes the exchange as a rate inside bulk "
                        "diffusion's RKL2 stages: it needs time.bulk: rkl2 (here %s)",
                        (const char *const[]){"explicit", "implicit", "rkl2"}[c->bulk_implicit]);
    return 0;
}

int rdsph_case_parse_time(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    static const char *const keys[] = {"end",
                                       "dt",
                                       "safety",
                                       "exchange",
                                       "allow_switch",
                                       "newton_max",
                                       "newton_tol",
                                       "surface_diffusion",
                                       "surface_positivity",
                                       "threads",
                                       "multirate",
                                       "checkpoint_every",
                                       "tolerance",
                                       "exchange_reads",
                                       "multirate_window",
                                       "bulk"};
    TRY(rdsph_want(e, n, RDSPH_NODE_MAP, "'time'"));
    TRY(rdsph_keys_allowed(e, n, "'time'", keys, N_(keys)));
    rdsph_case_pos_of(&c->time_at, n);
    rdsph_case_pos_of(&c->end_at, rdsph_node_get(n, "end"));
    rdsph_case_pos_of(&c->dt_at, rdsph_node_get(n, "dt"));
    rdsph_case_pos_of(&c->safety_at, rdsph_node_get(n, "safety"));
    rdsph_case_pos_of(&c->exchange_at, rdsph_node_get(n, "exchange"));
    rdsph_node *v = rdsph_node_get(n, "end");
    if (!v)
        return rdsph_at(e, n, "'time' needs 'end' (end time)");
    TRY(rdsph_num(e, v, "'end'", 0, HUGE_VAL, 1, &c->t_end));
    c->dt_auto = 1;
    c->safety = 0.9;
    c->implicit = 1;
    c->exchange_scheme = RDSPH_EXCHANGE_AUTO;
    c->newton_max = 30;
    c->newton_tol = 1e-13;
    c->multirate = 1;
    c->mr_window = 16;
    c->exchange_reads_wall = 1;
    if ((v = rdsph_node_get(n, "dt"))) {
        if (v->kind == RDSPH_NODE_SCALAR && strcmp(v->value, "auto") == 0)
            c->dt_auto = 1;
        else {
            TRY(rdsph_num(e, v, "'dt' (a number > 0 or auto)", 0, HUGE_VAL, 1, &c->dt));
            c->dt_auto = 0;
        }
    }
    if ((v = rdsph_node_get(n, "safety")))
        TRY(rdsph_num(e, v, "'safety'", 0, 1, 1, &c->safety));
    c->tolerance = 1e-6;
    if ((v = rdsph_node_get(n, "tolerance"))) {
        TRY(rdsph_num(e, v, "'tolerance' (the exchange's error on Gamma at time.end; 0: off)", 0,
                      1e30, 0, &c->tolerance));
        c->tolerance_given = 1;
        rdsph_case_pos_of(&c->tol_at, v);
    }
    if ((v = rdsph_node_get(n, "exchange"))) {
        /* implicit: backward Euler, Lie splitting (first order in dt); sdirk2:
         * two-stage L-stable SDIRK, Strang splitting (2nd order; docs/method.md) */
        static const char *const ex[] = {"explicit", "implicit", "sdirk2", "auto", "coupled"};
        int x;
        TRY(rdsph_choice(e, v, "'exchange'", ex, 5, &x));
        c->implicit = x > 0;
        c->exchange_scheme = x == 4   ? RDSPH_EXCHANGE_COUPLED
                             : x == 3 ? RDSPH_EXCHANGE_AUTO
                             : x == 2 ? RDSPH_EXCHANGE_SDIRK2
                                      : RDSPH_EXCHANGE_EULER;
    }
    if ((v = rdsph_node_get(n, "exchange_reads"))) {
        /* wall: the concentration at the wall, reconstructed from the band
         * (one-sided bands; second order); particle: each band particle's
         * own (the paper's; first order) */
        static const char *const rd[] = {"particle", "wall"};
        TRY(rdsph_choice(e, v, "'exchange_reads'", rd, 2, &c->exchange_reads_wall));
    }
    if ((v = rdsph_node_get(n, "checkpoint_every")))
        TRY(rdsph_num(e, v, "'checkpoint_every' (wall-clock seconds)", 0, 1e9, 1,
                      &c->checkpoint_every));
    if ((v = rdsph_node_get(n, "multirate")))
        TRY(rdsph_bool(e, v, "'multirate'", &c->multirate));
    if ((v = rdsph_node_get(n, "multirate_window"))) {
        long w;
        TRY(rdsph_int(e, v, "'multirate_window' (base steps)", 1, 1000000, &w));
        c->mr_window = (int)w;
    }
    if ((v = rdsph_node_get(n, "allow_switch")))
        TRY(rdsph_bool(e, v, "'allow_switch'", &c->allow_switch));
    long k;
    if ((v = rdsph_node_get(n, "newton_max"))) {
        TRY(rdsph_int(e, v, "'newton_max'", 1, 1000, &k));
        c->newton_max = (int)k;
    }
    if ((v = rdsph_node_get(n, "newton_tol")))
        TRY(rdsph_num(e, v, "'newton_tol'", 0, 1e-3, 1, &c->newton_tol));
    static const char *const sd[] = {"diffuse", "tangential", "consistent", "report", "refill"};
    if ((v = rdsph_node_get(n, "surface_diffusion"))) /* where, too: consistent's refusals */
        TRY((rdsph_case_pos_of(&c->surfdiff_at, v),
             rdsph_choice(e, v, "'surface_diffusion'", sd, 3, &c->surfdiff_mode)));
    if ((v = rdsph_node_get(n, "surface_positivity"))) /* docs/method.md, Positivity */
        TRY(rdsph_choice(e, v, "'surface_positivity'", sd + 3, 2, &c->surf_refill));
    TRY(parse_bulk(c, e, n));
    if ((v = rdsph_node_get(n, "threads"))) {
        TRY(rdsph_int(e, v, "'threads'", 1, 1024, &k));
        c->threads = (int)k;
    }
    return 0;
}
