/* time.c — the case's 'time' section: the end, the step and how it is
 * chosen, the schemes of the exchange, bulk and surface diffusion, and the
 * run's knobs (docs/case-format.md). */
#include <math.h>
#include <string.h>

#include "parse.h"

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
    if ((v = rdsph_node_get(n, "bulk"))) {
        /* explicit: forward Euler at its stable step (the default);
         * implicit: SDIRK2 on the same operator, solved by conjugate
         * gradients with a multigrid preconditioner; rkl2: RKL2 super
         * time stepping, as many stages as dt needs (bulk_implicit.c) */
        static const char *const bk[] = {"explicit", "implicit", "rkl2"};
        rdsph_case_pos_of(&c->bulk_at, v);
        TRY(rdsph_choice(e, v, "'bulk'", bk, 3, &c->bulk_implicit));
    }
    if (c->exchange_scheme == RDSPH_EXCHANGE_COUPLED && c->bulk_implicit != RDSPH_BULK_RKL2)
        return rdsph_at(e, rdsph_node_get(n, "exchange"),
                        "'exchange': coupled takes the exchange as a rate inside bulk "
                        "diffusion's RKL2 stages: it needs time.bulk: rkl2 (here %s)",
                        (const char *const[]){"explicit", "implicit", "rkl2"}[c->bulk_implicit]);
    if ((v = rdsph_node_get(n, "threads"))) {
        TRY(rdsph_int(e, v, "'threads'", 1, 1024, &k));
        c->threads = (int)k;
    }
    return 0;
}
