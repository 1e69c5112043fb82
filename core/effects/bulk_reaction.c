/* bulk_reaction.c — a homogeneous reaction inside a phase: a bulk model
 * (RDSPH_MODEL_BULK in rdsph/model.h) gives r_a = dC_a/dt at each particle
 * of the phase, with its analytic Jacobian.  It is integrated as the
 * interface exchange is, in the same splitting: where the exchange is
 * implicit, the two-stage L-stable SDIRK of order 2 (Strang splitting, the
 * plan's) or backward Euler, each stage solved by Newton's method per
 * particle; a block whose second-order result would leave a concentration
 * below zero (or whose stage Newton cannot solve) takes backward Euler;
 * forward Euler where the exchange is explicit.  Mass produced and
 * consumed is booked per reaction, slot and species (effect.h's ledger). */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "effect.h"

#define RX_BLOCK 256
#define RX_NS    RDSPH_MODEL_MAX_SLOTS

typedef struct reaction {
    const rdsph_scene *sc;
    int r, ns, implicit, sdirk2, newton_max, want_x;
    double newton_tol;
    const rdsph_model *m;
    const rdsph_plugin *pl;
    const double *params;
    int sp[RX_NS];
    long *list, n; /* the phase's particles (ascending), this process's window */
} reaction;

/* A thread's block workspace: C0, C, rates, Jacobian, increments. */
typedef struct rx_ws {
    double C0[RX_NS * RX_BLOCK], C[RX_NS * RX_BLOCK], R[RX_NS * RX_BLOCK];
    double d[RX_NS * RX_BLOCK], d1[RX_NS * RX_BLOCK], q0[RX_NS * RX_BLOCK];
    double x[3 * RX_BLOCK];
    int done[RX_BLOCK];
    double *jac; /* ns^2 RX_BLOCK */
} rx_ws;

static int rx_wants(const rdsph_scene *sc, int r)
{
    return r < sc->c->nrx && sc->nphase[sc->c->rx[r].ph] > 0;
}

static void *rx_alloc(const rdsph_scene *sc, int r, rdsph_err *err)
{
    const rdsph_case *c = sc->c;
    const rdsph_reaction *rx = &c->rx[r];
    const rdsph_lattice *L = &sc->L;
    if (c->exchange_scheme == RDSPH_EXCHANGE_COUPLED) {
        /* reactions would lose their Strang splitting (rdsph_scene_strang) */
        const rdsph_pos *at = c->exchange_at.file[0] ? &c->exchange_at : &c->time_at;
        rdsph_err_at(err, RDSPH_EINPUT, at->file, at->line, at->col,
                     "'exchange': coupled does not take bulk reactions yet (the case has %d); "
                     "use sdirk2, which splits them second order",
                     c->nrx);
        return NULL;
    }
    reaction *x = calloc(1, sizeof *x);
    if (!x)
        goto oom;
    x->sc = sc, x->r = r;
    x->pl = rx->plugin, x->m = &rx->plugin->model, x->params = rx->params;
    x->ns = x->m->nslots;
    x->implicit = sc->implicit;
    x->sdirk2 = sc->exchange_scheme == RDSPH_EXCHANGE_SDIRK2;
    x->newton_max = c->newton_max, x->newton_tol = c->newton_tol;
    x->want_x = (x->m->inputs & RDSPH_INPUT_POSITION) != 0;
    for (int a = 0; a < x->ns; a++)
        x->sp[a] = rx->slot_species[a];
    long n = 0;
    for (size_t i = L->w0; i < L->w1; i++)
        n += L->phase[i] == rx->ph && rdsph_lat_interior(L, i);
    x->list = malloc(sizeof(long) * (size_t)(n + 1));
    if (!x->list)
        goto oom;
    for (size_t i = L->w0; i < L->w1; i++)
        if (L->phase[i] == rx->ph && rdsph_lat_interior(L, i))
            x->list[x->n++] = (long)i;
    return x;
oom:
    free(x);
    rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for reaction '%s'", rx->name);
    return NULL;
}

static void rx_free(void *state)
{
    reaction *x = state;
    if (x)
        free(x->list);
    free(x);
}

/* Rates (and with jac the Jacobian) of the block at w->C. */
static int rx_eval(const reaction *x, rx_ws *w, size_t n, const rdsph_model_env *env, int jac)
{
    const int ns = x->ns;
    memset(w->R, 0, sizeof(double) * (size_t)ns * n);
    rdsph_plugin_model = x->m->name, rdsph_plugin_fn = "rates()";
    int rc = rdsph_plugin_rates(x->pl, x->params, env, n, w->C, NULL, NULL, w->R);
    if (!rc && jac) {
        memset(w->jac, 0, sizeof(double) * (size_t)(ns * ns) * n);
        rdsph_plugin_fn = "rates_jacobian()";
        rc = rdsph_plugin_rates_jacobian(x->pl, x->params, env, n, w->C, NULL, NULL, NULL, w->jac,
                                         NULL);
    }
    rdsph_plugin_fn = NULL;
    return rc;
}

/* One stage for the block: d = kappa r(C0 + d) + q0 by Newton; the entry
 * that failed, or -1. */
static long rx_stage(const reaction *x, rx_ws *w, size_t n, double kappa,
                     const rdsph_model_env *env, int *its, const char **why)
{
    /* env->t is the stage's time */
    const int ns = x->ns;
    int left = (int)n;
    for (size_t i = 0; i < n; i++)
        w->done[i] = 0;
    for (int it = 0; it < x->newton_max && left > 0; it++) {
        ++*its;
        for (size_t q = 0; q < (size_t)ns * n; q++)
            w->C[q] = w->C0[q] + w->d[q];
        if (rx_eval(x, w, n, env, 1)) {
            *why = "the model's rates() or rates_jacobian() returned an error";
            return 0;
        }
        for (size_t i = 0; i < n; i++) {
            if (w->done[i])
                continue;
            double M[RX_NS * RX_NS], r[RX_NS];
            for (int a = 0; a < ns; a++) {
                const size_t qa = (size_t)a * n + i;
                r[a] = -(w->d[qa] - kappa * w->R[qa] - w->q0[qa]);
                for (int b = 0; b < ns; b++)
                    M[a * ns + b] = (a == b) - kappa * w->jac[((size_t)a * ns + b) * n + i];
            }
            if (rdsph_exchange_solve(ns, M, r)) {
                *why = "singular Newton matrix";
                return (long)i;
            }
            int conv = 1;
            for (int a = 0; a < ns; a++) {
                const size_t qa = (size_t)a * n + i;
                const double dn = w->d[qa] + r[a];
                conv &= fabs(r[a]) <= x->newton_tol * (fabs(w->C0[qa]) + fabs(dn)) ||
                        fabs(r[a]) < 1e4 * 2.2250738585072014e-308;
                w->d[qa] = dn;
            }
            if (conv)
                w->done[i] = 1, left--;
        }
    }
    if (left > 0) {
        *why = "Newton did not converge (reduce dt or raise time.newton_max)";
        for (size_t i = 0; i < n; i++)
            if (!w->done[i])
                return (long)i;
    }
    return -1;
}

/* The block's increments w->d over dt: the entry that failed, or -1. */
static long rx_block(const reaction *x, rx_ws *w, size_t n, double dt, const rdsph_model_env *env,
                     int *its, const char **why)
{
    const size_t v = (size_t)x->ns * n;
    for (size_t q = 0; q < v; q++)
        w->d[q] = 0, w->q0[q] = 0;
    if (!x->implicit) {
        for (size_t q = 0; q < v; q++)
            w->C[q] = w->C0[q];
        ++*its;
        if (rx_eval(x, w, n, env, 0)) {
            *why = "the model's rates() returned an error";
            return 0;
        }
        for (size_t q = 0; q < v; q++)
            w->d[q] = dt * w->R[q];
        return -1;
    }
    rdsph_model_env at = *env; /* env->t: the interval's start; stages at c = gamma, 1 */
    at.t = env->t + dt;
    if (x->sdirk2) {
        rdsph_model_env a1 = *env;
        a1.t = env->t + RDSPH_SD2_G * dt;
        long bad = rx_stage(x, w, n, RDSPH_SD2_G * dt, &a1, its, why);
        if (bad < 0) {
            for (size_t q = 0; q < v; q++)
                w->d1[q] = w->d[q], w->q0[q] = (1 - RDSPH_SD2_G) / RDSPH_SD2_G * w->d1[q];
            bad = rx_stage(x, w, n, RDSPH_SD2_G * dt, &at, its, why);
        }
        int neg = bad >= 0;
        for (size_t q = 0; q < v && !neg; q++)
            neg = w->C0[q] + w->d[q] < (w->C0[q] >= 0 ? 0 : w->C0[q]);
        if (!neg)
            return -1;
        for (size_t q = 0; q < v; q++) /* backward Euler for the block */
            w->d[q] = 0, w->q0[q] = 0;
    }
    return rx_stage(x, w, n, dt, &at, its, why);
}

static int rx_apply(void *state, rdsph_ctx *ctx, double dt, rdsph_err *err)
{
    reaction *x = state;
    const int ns = x->ns;
    const rdsph_lattice *L = &x->sc->L;
    rdsph_state *S = ctx->state;
    long p0, p1; /* this rank's particles */
    rdsph_par_span(L, x->list, x->n, &p0, &p1);
    const long nblk = (p1 - p0 + RX_BLOCK - 1) / RX_BLOCK;
    int fail = 0;
    long fail_i = -1;
    const char *fail_why = "";
    int fail_oom = 0;
    double made[RX_NS] = {0};
    /* first every block's increments, into a copy; a failure leaves C as it was */
    double *dC = malloc(sizeof(double) * (size_t)ns * (size_t)(p1 - p0 + 1));
    if (!dC)
        return rdsph_err_numeric(err, RDSPH_ENOMEM, x->sp[0], -1, -1, "out of memory in a reaction",
                                 "%s", "");
#pragma omp parallel reduction(| : fail) if (p1 - p0 >= RDSPH_OMP_GRAIN)
    {
        rx_ws *w = malloc(sizeof *w);
        double *jac = w ? malloc(sizeof(double) * (size_t)(ns * ns) * RX_BLOCK) : NULL;
        if (!jac) {
            fail = 1;
#pragma omp critical(rdsph_reaction_fail)
            if (fail_i < 0)
                fail_i = x->n ? x->list[p0] : -1, fail_why = "out of memory in a reaction",
                fail_oom = 1;
        } else
            w->jac = jac;
#pragma omp for schedule(static)
        for (long blk = 0; blk < nblk; blk++) {
            if (fail)
                continue;
            const long b0 = p0 + blk * RX_BLOCK;
            const size_t n = (size_t)((p1 - b0) < RX_BLOCK ? p1 - b0 : RX_BLOCK);
            for (int a = 0; a < ns; a++)
                for (size_t i = 0; i < n; i++)
                    w->C0[(size_t)a * n + i] = S->C[x->sp[a]][x->list[b0 + (long)i]];
            if (x->want_x)
                for (size_t i = 0; i < n; i++)
                    rdsph_lat_pos(L, (size_t)x->list[b0 + (long)i], w->x + 3 * i);
            const rdsph_model_env env = {ctx->t0, x->want_x ? w->x : NULL};
            int its = 0;
            const char *why = "";
            const long bad = rx_block(x, w, n, dt, &env, &its, &why);
            int neg = 0;
            long negi = -1;
            for (size_t i = 0; i < n && bad < 0 && !neg; i++)
                for (int a = 0; a < ns; a++) {
                    const size_t q = (size_t)a * n + i;
                    const double c1 = w->C0[q] + w->d[q];
                    if (!isfinite(c1) || c1 < fmin(x->sc->cmin[x->sp[a]], w->C0[q]))
                        neg = 1, negi = (long)i;
                }
            if (bad >= 0 || neg) {
#pragma omp critical(rdsph_reaction_fail)
                if (fail_i < 0) {
                    fail_i = x->list[b0 + (bad >= 0 ? bad : negi)];
                    fail_why = bad >= 0 ? why : "negative or non-finite concentration";
                }
                fail = 1;
                continue;
            }
            for (size_t i = 0; i < n; i++)
                for (int a = 0; a < ns; a++)
                    dC[(size_t)(b0 - p0 + (long)i) * (size_t)ns + (size_t)a] =
                        w->d[(size_t)a * n + i];
        }
        free(jac), free(w);
    }
    if (fail) {
        free(dC);
        return rdsph_err_numeric(err, fail_oom ? RDSPH_ENOMEM : RDSPH_ENUMERIC, x->sp[0], -1,
                                 fail_i, fail_why, "reaction '%s' (model '%s')",
                                 x->sc->c->rx[x->r].name, x->m->name);
    }
    double clip[RDSPH_MODEL_MAX_SLOTS] = {0}, nclip[RDSPH_MODEL_MAX_SLOTS] = {0};
    for (int a = 0; a < ns; a++) { /* the commit, and the mass made (by particle order) */
        double *restrict C = S->C[x->sp[a]];
        const double *vol = x->sc->vol[x->sp[a]], cmin = x->sc->cmin[x->sp[a]];
        const double lo = isfinite(cmin) ? cmin : 0.0; /* round-off: [lo, 0) */
        double sum = 0;
        for (long e = p0; e < p1; e++) {
            const long i = x->list[e];
            const double d = dC[(size_t)(e - p0) * (size_t)ns + (size_t)a];
            const double cn = C[i] + d, vi = rdsph_vol(vol, i);
            sum += (cn - C[i]) * vi; /* the change as stored: the books */
            C[i] = cn;               /* then match the field to round-off */
            if (cn < 0 && cn >= lo)  /* round-off below zero: zero, and booked */
                C[i] = 0.0, clip[a] -= cn * vi, nclip[a]++;
        }
        made[a] = sum * L->V;
    }
    free(dC);
    for (int a = 0; a < ns; a++) {
        rdsph_book(ctx->ledger, RDSPH_LEDGER_N, RDSPH_LEDGER_RX(x->r, a), made[a]);
        rdsph_book(ctx->ledger, RDSPH_LEDGER_N, RDSPH_LEDGER_CONV(x->sp[a]), -made[a]);
        rdsph_clip_book(ctx, x->sp[a], clip[a] * L->V, nclip[a]);
    }
    return 0;
}

/* Explicit only: 2 over the largest Gershgorin row of dr/dC. */
static double rx_dt_limit(const void *state, const rdsph_ctx *ctx)
{
    const reaction *x = state;
    if (x->implicit)
        return HUGE_VAL;
    const int ns = x->ns;
    double rho = 0;
    long p0, p1;
    rdsph_par_span(&x->sc->L, x->list, x->n, &p0, &p1);
    for (long e = p0; e < p1; e++) {
        double C[RX_NS], jac[RX_NS * RX_NS] = {0}, pos[3] = {0};
        for (int a = 0; a < ns; a++)
            C[a] = ctx->state->C[x->sp[a]][x->list[e]];
        if (x->want_x)
            rdsph_lat_pos(&x->sc->L, (size_t)x->list[e], pos);
        if (rdsph_model_eval1(x->pl, x->params, ctx->state->t, x->want_x ? pos : NULL, C, NULL,
                              NULL, NULL, NULL, NULL, jac, NULL)) {
            rho = HUGE_VAL;
            break;
        }
        for (int a = 0; a < ns; a++) {
            double row = 0;
            for (int b = 0; b < ns; b++)
                row += fabs(jac[a * ns + b]);
            rho = fmax(rho, row);
        }
    }
    rho = rdsph_par_max(&x->sc->L, rho, NULL);
    return rho == HUGE_VAL ? 0 : rho > 0 ? 2.0 / rho : HUGE_VAL;
}

static void rx_describe(const void *state, const rdsph_scene *sc, char *buf, size_t len)
{
    const reaction *x = state;
    const rdsph_reaction *rx = &sc->c->rx[x->r];
    char slots[256] = "";
    size_t o = 0;
    for (int a = 0; a < x->ns && o < sizeof slots; a++)
        o += (size_t)snprintf(slots + o, sizeof slots - o, "%s%s", a ? "," : "",
                              sc->c->sp[x->sp[a]].name);
    snprintf(buf, len, "%s %s in phase %s, %ld particles, species %s, %s", x->m->name,
             x->m->version ? x->m->version : "", sc->c->phase[rx->ph], x->n, slots,
             !x->implicit ? "explicit"
             : x->sdirk2  ? "implicit (SDIRK2, L-stable, Newton; Strang splitting)"
                          : "implicit (backward Euler, Newton)");
}

/* in the exchange's splitting: first in the step when Strang-split, else
 * after the exchange (the chemistry role) */
static int rx_place(const rdsph_scene *sc, int r, rdsph_place *out)
{
    if (!rx_wants(sc, r))
        return 0;
    return rdsph_scene_strang(sc) ? rdsph_place_at(out, RDSPH_STEP_SPLIT, 1, 0, 1)
                                  : rdsph_place_at(out, RDSPH_STEP_CHEMISTRY, 1, 0, 0);
}

/* SDIRK2 in the Strang splitting, else backward (implicit) or forward Euler */
static int rx_order(const void *state)
{
    const reaction *x = state;
    return x->implicit && x->sdirk2 ? 2 : 1;
}

const rdsph_effect_type rdsph_bulk_reaction_type = {
    .name = "bulk-reaction",
    .target = RDSPH_TARGET_REACTION,
    .reads = RDSPH_F_C,
    .writes = RDSPH_F_C,
    .place = rx_place,
    .alloc = rx_alloc,
    .apply = rx_apply,
    .dt_limit = rx_dt_limit,
    .describe = rx_describe,
    .free = rx_free,
    .dt_class = RDSPH_DT_CHEMISTRY,
    .order = rx_order,
};
