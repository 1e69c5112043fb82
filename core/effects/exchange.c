/* exchange.c — interface exchange through the plugin source, eq. (5), with
 * the bulk and surface balances of eq. (3) and eq. (4):
 *   dm_Gamma,i/dt = S A_i,   dm_C,i/dt = -S A_i,
 * both updated from one increment delta (surface gain per area), so mass
 * moves exactly; with the wall reading the bulk's share is placed by the
 * band's sharp sink As instead of A (exchange_commit.c).
 *
 * Implicit (default): backward Euler on the local system of each interface
 * particle, solved by Newton's method with the plugin's analytic Jacobian:
 *   R(delta) = delta - dt S(C0 - delta Ah/V, Gamma0 + delta) = 0,
 *   dR/ddelta = I - dt (-(Ah/V) dS/dC + dS/dGamma),
 * Ah the bulk's sink area (A, or the sharp sink As).
 * Particles are processed in blocks; the plugin is called on whole blocks,
 * never per particle.  Explicit: delta = dt S(C0, Gamma0).
 *
 * Reservoir (held) particles keep C fixed inside the solve; what they give
 * is booked as inflow.  The increments of all blocks are solved first and
 * committed together, so a failure anywhere leaves the fields untouched. */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "effect.h"
#include "exchange.h"

/* Entry i's Newton matrix J = I - kappa (-a dS/dC + gmul dS/dGamma) of the
 * block's workspace (n entries, ns slots). */
static void newton_matrix(const block_ws *w, size_t n, int ns, size_t i, double kappa, double gmul,
                          double *J)
{
    for (int a = 0; a < ns; a++)
        for (int c = 0; c < ns; c++)
            J[a * ns + c] =
                (a == c) - kappa * (-w->a[c * n + i] * w->dSdC[((size_t)a * ns + c) * n + i] +
                                    gmul * w->dSdG[((size_t)a * ns + c) * n + i]);
}

/* nt workspaces for ns slots (exchange.h), with a version-2 model's part
 * where v2, or NULL */
block_ws *rdsph_exchange_ws_alloc(int nt, int ns, int v2)
{
    const size_t v = (size_t)ns * BLOCK, j = (size_t)ns * (size_t)ns * BLOCK;
    const size_t len = 14 * v + 2 * j + 3 * BLOCK; /* done: BLOCK ints in BLOCK doubles */
    block_ws *ws = calloc((size_t)nt, sizeof *ws);
    for (int t = 0; ws && t < nt; t++) {
        double *p = malloc(sizeof(double) * len);
        if (!p) {
            while (t-- > 0)
                free(ws[t].buf);
            free(ws);
            return NULL;
        }
        block_ws *w = &ws[t];
        w->buf = p;
        double **vs[] = {&w->C0, &w->G0, &w->C,  &w->G, &w->S,  &w->delta, &w->hr,
                         &w->r0, &w->d1, &w->wl, &w->a, &w->cw, &w->cb,    &w->hb};
        for (size_t q = 0; q < sizeof vs / sizeof vs[0]; q++)
            *vs[q] = p, p += v;
        w->dSdC = p, p += j;
        w->dSdG = p, p += j;
        w->ratio = p, p += BLOCK;
        w->iratio = p, p += BLOCK;
        w->done = (int *)p;
        if (v2 && rdsph_exchange_ws_v2(w, ns)) {
            rdsph_exchange_ws_free(ws, t + 1);
            return NULL;
        }
    }
    return ws;
}

void rdsph_exchange_ws_free(block_ws *ws, int nt)
{
    for (int t = 0; ws && t < nt; t++)
        free(ws[t].buf), free(ws[t].v2buf);
    free(ws);
}

/* Backward Euler for the block, from the start (a second-order stage that
 * failed); returns the particles left to solve. */
static int restart_euler(block_ws *w, size_t n, int ns)
{
    for (size_t i = 0; i < (size_t)ns * n; i++)
        w->r0[i] = 0, w->delta[i] = 0;
    for (size_t i = 0; i < n; i++)
        w->done[i] = 0;
    return (int)n;
}

/* Block [e0, e0 + n) into w: its C and Gamma at the start, A/V, and where
 * the wall is read the band's averages (the block's entries of the wall
 * list are [*wp0, *wp1)); 1 if any particle of it reads the wall. */
int rdsph_exchange_block_load(const exchange *x, block_ws *w, const rdsph_state *S, long e0,
                              size_t n, long *wp0p, long *wp1p)
{
    const rdsph_band *b = x->b;
    const int ns = x->ns, k = x->k, implicit = x->implicit;
    const double V = x->V;
    /* the first entry of the block that reads the wall */
    long wp = 0;
    if (x->wlist) {
        long hi = x->nwlist;
        while (wp < hi) {
            const long mid = wp + (hi - wp) / 2;
            if (x->wlist[mid] < e0)
                wp = mid + 1;
            else
                hi = mid;
        }
    }
    for (size_t i = 0; i < n; i++) {
        w->ratio[i] = b->A[e0 + (long)i] / V;
        w->iratio[i] = w->ratio[i] > 0 ? 1 / w->ratio[i] : 1;
        w->done[i] = 0;
    }
    for (int a = 0; a < ns; a++) {
        const double *restrict Ca = x->cband[a] + e0, *restrict ma = S->m[k][a] + e0;
        const double *restrict Ga = S->G[k][a] + e0, *restrict Ae = b->A + e0;
        double *restrict hr = w->hr + a * n, *restrict C0 = w->C0 + a * n;
        double *restrict G0 = w->G0 + a * n;
        memcpy(hr, x->hrs[a] + e0, sizeof(double) * n);
        for (size_t i = 0; i < n; i++) {
            C0[i] = Ca[i];
            /* implicit: the particle's own Gamma = m/A, so each
             * particle reaches its local equilibrium exactly (the
             * backward-Euler solve is stable however small A is);
             * explicit: the eq. (11) average, the paper's remedy
             * for fringe particles with tiny area.  Explicit
             * surface diffusion can leave a fringe particle's m
             * slightly negative; the model sees 0 there (a
             * negative Gamma would make Langmuir adsorb from an
             * empty bulk), and delta still moves mass exactly. */
            const double g = ma[i] / Ae[i];
            G0[i] = implicit ? (g > 0 ? g : 0.0) : Ga[i];
        }
    }
    for (size_t q = 0; q < (size_t)ns * n; q++) { /* each particle's own C ... */
        w->delta[q] = 0, w->wl[q] = 0;
        w->cb[q] = w->C0[q], w->hb[q] = w->hr[q];
    }
    /* ... but where the wall is read: the band's eq. (11) averages
     * <C> and <A/V> about the particle (the wall value is common to
     * a patch; each particle's own lead ell_i can be negative next
     * to the wall, its average is not) */
    int wall = 0;
    *wp0p = wp;
    for (; wp < x->nwlist && x->wlist[wp] < e0 + (long)n; wp++)
        for (int a = 0; a < ns; a++) {
            const size_t q = (size_t)a * n + (size_t)(x->wlist[wp] - e0);
            w->wl[q] = x->wl[(size_t)wp * (size_t)ns + (size_t)a];
            if (w->wl[q] > 0)
                w->cb[q] = x->cbar[a][wp], w->hb[q] = x->avr[wp], wall = 1;
        }
    *wp1p = wp;
    return wall;
}

void rdsph_exchange_block_failed(block_fail *bf, long e, const char *fmt, ...)
{
    bf->failed = 1, bf->e = e;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(bf->what, sizeof bf->what, fmt, ap);
    va_end(ap);
}

/* Newton on one stage of block [e0, e0 + n) (delta = kappa S(C_w, G0 +
 * gmul delta) + r0; newton 0: one forward-Euler evaluation); *left: the
 * particles not yet converged.  Returns the iterations taken. */
int rdsph_exchange_newton_stage(const exchange *x, block_ws *w, size_t n, long e0, double kappa,
                                double gmul, int newton, double dt, int *leftp, block_fail *bf)
{
    const rdsph_model *m = x->model;
    const int ns = x->ns;
    int it, left = *leftp;
    for (it = 0; it < x->newton_max && left > 0; it++) {
        for (size_t q = 0; q < (size_t)ns * n; q++) {
            w->C[q] = w->cw[q] - w->delta[q] * w->a[q];
            w->G[q] = w->G0[q] + gmul * w->delta[q];
        }
        rdsph_plugin_model = m->name, rdsph_plugin_fn = "source()";
        const int src_rc = rdsph_plugin_source(x->pl, x->params, n, w->C, w->G, w->S);
        rdsph_plugin_fn = NULL;
        if (src_rc) {
            rdsph_exchange_block_failed(bf, e0, "model '%s' source returned an error", m->name);
            break;
        }
        if (!newton) {
            for (size_t i = 0; i < n; i++)
                for (int a = 0; a < ns; a++)
                    w->delta[a * n + i] = dt * w->S[a * n + i];
            left = 0;
            it = 1;
            break;
        }
        memset(w->dSdC, 0, sizeof(double) * (size_t)(ns * ns) * n);
        memset(w->dSdG, 0, sizeof(double) * (size_t)(ns * ns) * n);
        rdsph_plugin_model = m->name, rdsph_plugin_fn = "jacobian()";
        const int jac_rc = rdsph_plugin_jacobian(x->pl, x->params, n, w->C, w->G, w->dSdC, w->dSdG);
        rdsph_plugin_fn = NULL;
        if (jac_rc) {
            rdsph_exchange_block_failed(bf, e0, "model '%s' jacobian returned an error", m->name);
            break;
        }
        if (ns <= 2) { /* one or two slots: vector loops (exchange_newton.c) */
            int sing = 0;
            const double tol = x->newton_tol;
            const int conv = ns == 1 ? rdsph_exchange_newton1(w, n, kappa, gmul, tol, &sing)
                                     : rdsph_exchange_newton2(w, n, kappa, gmul, tol, &sing);
            for (size_t i = 0; sing && i < n; i++) {
                double J[NS2], r[NS] = {0};
                if (!w->done[i] &&
                    (newton_matrix(w, n, ns, i, kappa, gmul, J), rdsph_exchange_solve(ns, J, r))) {
                    rdsph_exchange_block_failed(
                        bf, e0 + (long)i, "singular Newton matrix in the implicit exchange of '%s'",
                        m->name);
                    break;
                }
            }
            if (sing)
                break;
            left -= conv;
            continue;
        }
        for (size_t i = 0; i < n; i++) {
            if (w->done[i])
                continue;
            double J[NS2], r[NS];
            for (int a = 0; a < ns; a++)
                r[a] = -(w->delta[a * n + i] - kappa * w->S[a * n + i] - w->r0[a * n + i]);
            newton_matrix(w, n, ns, i, kappa, gmul, J);
            if (rdsph_exchange_solve(ns, J, r)) {
                rdsph_exchange_block_failed(
                    bf, e0 + (long)i, "singular Newton matrix in the implicit exchange of '%s'",
                    m->name);
                break;
            }
            int conv = 1;
            for (int a = 0; a < ns; a++) {
                double d = w->delta[a * n + i] + r[a];
                double scale = fabs(w->G0[a * n + i]) + fabs(d) +
                               (fabs(w->C0[a * n + i]) + fabs(w->cb[a * n + i])) /
                                   (w->ratio[i] > 0 ? w->ratio[i] : 1);
                conv &= fabs(r[a]) <= x->newton_tol * scale || fabs(r[a]) < RDSPH_NEWTON_TINY;
                w->delta[a * n + i] = d;
            }
            if (conv) {
                w->done[i] = 1;
                left--;
            }
        }
        if (bf->failed)
            break;
    }
    *leftp = left;
    return it;
}

/* The implicit (or wall-reading) exchange of block [e0, e0 + n): backward
 * Euler, or the SDIRK2 stages with backward Euler where they fail or go
 * negative; the iterations added to *iters, their most in a stage to
 * *itmax.  1 on failure (bf says where and why). */
static int block_solve(const exchange *x, block_ws *w, size_t n, long e0, double dt, int wall,
                       long *iters, int *itmax, block_fail *bf)
{
    const rdsph_model *m = x->model;
    const int ns = x->ns, implicit = x->implicit;
    /* the exchange reads the concentration at the wall, C_w = C -
     * (ell/D) S; with S = (delta - r0)/kappa at the solution of a
     * stage, C_w = C0 - delta (A/V + ell/(D kappa)) + ell r0/(D kappa),
     * linear in delta: the same local Newton with a larger
     * coefficient.  The forward-Euler exchange solves it too, with
     * Gamma held (gmul = 0), where any particle of the block has ell */
    const int newton = implicit || wall;
    const double gmul = implicit ? 1.0 : 0.0;
    /* each stage solves delta = kappa S(C0 - delta A/V, G0 + delta) + r0 by
     * Newton: backward Euler is one stage (kappa = dt, r0 = 0); the
     * two-stage L-stable SDIRK of order 2 (gamma = 1 - 1/sqrt 2) is a
     * backward-Euler stage to gamma dt, then
     *   delta2 = gamma dt S(y0 + delta2) + (1 - gamma)/gamma delta1,
     * stiffly accurate (y1 = y0 + delta2); where its result would leave
     * C or Gamma below zero, or a stage does not converge, the block
     * falls back to backward Euler */
    int stage = x->sdirk2 && implicit ? 1 : 0, it = 0, left = (int)n;
    for (size_t i = 0; i < (size_t)ns * n; i++)
        w->r0[i] = 0;
next_stage:;
    const double kappa = stage == 0 ? dt : SD2_G * dt;
    for (size_t q = 0; q < (size_t)ns * n; q++) { /* C_w = cw - a delta */
        w->a[q] = w->hb[q] + w->wl[q] / kappa;
        w->cw[q] = w->cb[q] + w->wl[q] * w->r0[q] / kappa;
    }
    it = rdsph_exchange_newton_stage(x, w, n, e0, kappa, gmul, newton, dt, &left, bf);
    *iters += it;
    if (it > *itmax)
        *itmax = it;
    if (!bf->failed && left > 0 && stage != 0) { /* a stage Newton cannot solve */
        left = restart_euler(w, n, ns), stage = 0;
        goto next_stage;
    }
    if (!bf->failed && left > 0) {
        long first = e0;
        for (size_t i = 0; i < n; i++)
            if (!w->done[i]) {
                first = e0 + (long)i;
                break;
            }
        rdsph_exchange_block_failed(
            bf, first,
            "Newton did not converge in %d iterations in the implicit exchange of "
            "'%s' (reduce dt or raise time.newton_max)",
            x->newton_max, m->name);
    }
    if (bf->failed)
        return 1;
    if (stage == 1) { /* on to the second stage */
        for (size_t i = 0; i < (size_t)ns * n; i++) {
            w->d1[i] = w->delta[i];
            w->r0[i] = (1 - SD2_G) / SD2_G * w->d1[i];
            /* the guess: delta1 as it stands (a stiff particle
             * is at its local equilibrium after the first stage) */
        }
        for (size_t i = 0; i < n; i++)
            w->done[i] = 0;
        left = (int)n, stage = 2;
        goto next_stage;
    }
    if (stage == 2) { /* positivity, or backward Euler for the block */
        /* C must stay >= 0 where it was; Gamma where the model
         * reads it (a capacity: Langmuir), not where it is only a
         * store (Robin, Neumann: Gamma may run negative) */
        int neg = 0;
        for (size_t i = 0; i < n; i++)
            for (int a = 0; a < ns; a++)
                neg |= w->C0[a * n + i] - w->delta[a * n + i] * w->hr[a * n + i] <
                           (w->C0[a * n + i] >= 0 ? 0 : w->C0[a * n + i]) ||
                       (x->reads_g[a] && w->G0[a * n + i] + w->delta[a * n + i] < 0);
        if (neg) {
            left = restart_euler(w, n, ns), stage = 0;
            goto next_stage;
        }
    }
    return 0;
}

/* Block [e0, e0 + n)'s delta into the exchange's, the wall limiter first
 * (its wall entries [wp0, wp1)); the entries it limited. */
static long block_store(exchange *x, block_ws *w, size_t n, long e0, int wall, long wp0, long wp1)
{
    const int ns = x->ns;
    long limited = 0;
    /* reading the wall through <C>, a particle ahead of a front
     * (its own C well below its neighbours') would be asked for
     * more than it holds: it gives what it has, down to zero (mass
     * still moves exactly; the limit binds only where the band is
     * not in step with the flux, which the reading assumes); so
     * does a particle whose sink is below 0 (bulk_curved.c: hr < 0)
     * where the wall gives */
    for (long p = wp0; wall && p < wp1; p++)
        for (int a = 0; a < ns; a++) {
            const size_t q = (size_t)a * n + (size_t)(x->wlist[p] - e0);
            const double c0 = w->C0[q], floor = c0 >= 0 ? 0 : c0;
            if (w->wl[q] > 0 && w->hr[q] != 0 && isfinite(x->cmin[a]) &&
                c0 - w->delta[q] * w->hr[q] < floor)
                w->delta[q] = (c0 - floor) / w->hr[q], limited++;
        }
    if (ns == 1)
        memcpy(x->delta + e0, w->delta, sizeof(double) * n);
    else
        for (size_t i = 0; i < n; i++)
            for (int a = 0; a < ns; a++)
                x->delta[(size_t)(e0 + (long)i) * (size_t)ns + (size_t)a] = w->delta[a * n + i];
    return limited;
}

int rdsph_exchange_ready(exchange *x, rdsph_ctx *ctx, long own0, long own1)
{
    const int nt = omp_get_max_threads();
    if (nt > x->nws) { /* more threads than at plan time */
        block_ws *ws = rdsph_exchange_ws_alloc(nt, x->ns, x->v2);
        if (!ws)
            return -1;
        rdsph_exchange_ws_free(x->ws, x->nws);
        x->ws = ws;
        x->nws = nt;
    }
    return rdsph_exchange_gather(x, ctx, own0, own1);
}

static int exchange_apply(void *state, rdsph_ctx *ctx, double dt, rdsph_err *err)
{
    exchange *x = state;
    if (x->coupled) /* bulk diffusion's stages take it (exchange_rate.c) */
        return 0;
    rdsph_state *S = ctx->state;
    const rdsph_band *b = x->b;
    const int k = x->k, implicit = x->implicit;
    const long nbi = (long)b->nbi;
    long own0, own1, kb0, kb1; /* this rank's entries and blocks (all in a serial run) */
    rdsph_par_span(&x->sc->L, b->idx, nbi, &own0, &own1);
    kb0 = rdsph_par_lower(x->bstart, x->nblocks, own0);
    kb1 = rdsph_par_lower(x->bstart, x->nblocks, own1);
    if (rdsph_exchange_ready(x, ctx, own0, own1))
        return rdsph_err_numeric(err, RDSPH_ENOMEM, x->sp[0], k, -1,
                                 "out of memory in the exchange", "%s", "");
    int fail = 0, itmax = 0;
    long fail_e = -1, iters = 0, limited = 0;
    char fail_what[160] = "";
#pragma omp parallel reduction(| : fail) reduction(max : itmax) reduction(+ : iters, limited) if (nbi >= RDSPH_OMP_GRAIN)
    {
        block_ws *w = x->ws + omp_get_thread_num();
        long s0, s1; /* this thread's blocks: shares that follow the blocks' cost */
        rdsph_balance_share(&x->newton_shares, kb1 - kb0, &s0, &s1);
        const double t0 = rdsph_wtime();
        for (long blk = kb0 + s0; blk < kb0 + s1; blk++) {
            if (fail)
                continue;
            const long e0 = x->bstart[blk];
            const size_t n = (size_t)(x->bstart[blk + 1] - e0);
            long wp0, wp1;
            const int wall = rdsph_exchange_block_load(x, w, S, e0, n, &wp0, &wp1);
            if (x->v2) { /* J and R apart (exchange_v2.c) */
                const rdsph_model_env env = {ctx->t0, x->pos ? x->pos + 3 * e0 : NULL};
                int its = 0;
                long bi = -1;
                char what[160];
                if (rdsph_exchange_block_v2(x, w, n, dt, implicit, wall, &env, &its, &bi, what,
                                            sizeof what)) {
                    SET_FAIL(e0 + (bi > 0 ? bi : 0), "%s", what);
                    continue;
                }
                iters += its;
                itmax = its > itmax ? its : itmax;
                limited += rdsph_exchange_keep_v2(x, w, n, e0, wall ? wp0 : wp1, wp1);
                continue;
            }
            block_fail bf = {0, -1, ""};
            if (block_solve(x, w, n, e0, dt, wall, &iters, &itmax, &bf)) {
                SET_FAIL(bf.e, "%s", bf.what);
                continue;
            }
            limited += block_store(x, w, n, e0, wall, wp0, wp1);
        }
        rdsph_balance_done(&x->newton_shares, t0);
    }
    ctx->wall_limited += limited;
    ctx->newton_iters_max = itmax > ctx->newton_iters_max ? itmax : ctx->newton_iters_max;
    ctx->newton_iters_total += iters;
    /* the commit is collective with the sharp sink: all ranks agree first */
    const int any = x->g2 ? rdsph_par_any(&x->sc->L, fail) : fail;
    if (fail)
        return rdsph_err_numeric(
            err, RDSPH_ENUMERIC, x->sp[0], k, fail_e >= 0 ? b->idx[fail_e] : -1,
            fail_what[0] ? fail_what : "exchange failed", "interface particle %ld", fail_e);
    if (any) /* another rank failed: its error stands */
        return 0;
    return rdsph_exchange_commit(x, ctx, err);
}

static void exchange_free(void *state)
{
    exchange *x = state;
    if (!x)
        return;
    if (x->deltaj != x->delta)
        free(x->deltaj);
    free(x->pos);
    free(x->delta), free(x->mold), free(x->bstart), free(x->wl), free(x->avr), free(x->wlist);
    free(x->books), free(x->cx_tmp);
    rdsph_exchange_ws_free(x->ws, x->nws);
    free(x->g1), free(x->g2);
    for (int a = 0; a < NS; a++)
        free(x->cband[a]), free(x->cbar[a]), free(x->own_ah[a]), free(x->dA[a]),
            free(x->own_ahm[a]), free(x->hrs[a]);
    free(x);
}

static void *exchange_alloc(const rdsph_scene *sc, int k, rdsph_err *err)
{
    const rdsph_case *c = sc->c;
    const rdsph_interface *f = &c->ifc[k];
    exchange *x = calloc(1, sizeof *x);
    if (!x)
        goto oom;
    x->sc = sc;
    x->b = sc->band[k];
    x->k = k;
    x->ns = rdsph_scene_slots(sc, k);
    x->implicit = sc->implicit;
    x->sdirk2 = sc->exchange_scheme == RDSPH_EXCHANGE_SDIRK2;
    x->newton_max = c->newton_max;
    x->newton_tol = c->newton_tol;
    x->V = sc->L.V;
    x->model = &f->plugin->model;
    x->pl = f->plugin;
    x->params = f->params;
    for (int a = 0; a < x->ns; a++) {
        x->sp[a] = f->slot_species[a];
        x->cmin[a] = sc->cmin[x->sp[a]];
        x->held[a] = sc->held[x->sp[a]];
        x->vol[a] = sc->vol[x->sp[a]];
        x->reads_g[a] = (rdsph_model_reads(f->plugin, a) & RDSPH_READS_G) != 0;
        x->role[a] = rdsph_model_role(x->model, a);
    }
    x->v2 = f->plugin->v2;
    if ((x->coupled = sc->exchange_scheme == RDSPH_EXCHANGE_COUPLED) &&
        rdsph_exchange_coupled_check(x, sc, err)) {
        exchange_free(x);
        return NULL;
    }
    const size_t n = (x->b->nbi + 1) * (size_t)x->ns;
    x->delta = malloc(sizeof(double) * n);
    if (x->v2) {
        if (!(x->deltaj = malloc(sizeof(double) * n)))
            goto oom;
        if (x->model->inputs & RDSPH_INPUT_POSITION) {
            if (!(x->pos = calloc(3 * (x->b->nbi + 1), sizeof(double))))
                goto oom;
            for (size_t e = 0; e < x->b->nbi; e++)
                rdsph_lat_pos(&sc->L, (size_t)x->b->idx[e], x->pos + 3 * e);
        }
    } else
        x->deltaj = x->delta;
    x->mold = malloc(sizeof(double) * n);
    for (int a = 0; a < x->ns; a++)
        if (!(x->cband[a] = malloc(sizeof(double) * (x->b->nbi + 1))))
            goto oom;
    x->bstart = malloc(sizeof(long) * (x->b->nbi + 2));
    if (!x->delta || !x->mold || !x->bstart)
        goto oom;
    x->nblocks = rdsph_par_blocks(&sc->L, x->b->idx, (long)x->b->nbi, BLOCK, x->bstart);
    if (rdsph_exchange_sink(x, sc))
        goto oom;
    if (x->b->ell && c->exchange_reads_wall && rdsph_exchange_wall(x, sc))
        goto oom;
    x->nws = omp_get_max_threads();
    x->ws = rdsph_exchange_ws_alloc(x->nws, x->ns, x->v2);
    if (!x->delta || !x->ws)
        goto oom;
    return x;
oom:
    exchange_free(x);
    rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the exchange on '%s'", f->name);
    return NULL;
}

static void exchange_describe(const void *state, const rdsph_scene *sc, char *buf, size_t len)
{
    const exchange *x = state;
    (void)sc;
    snprintf(buf, len, "%s %s, %s, %s", x->model->name, x->model->version ? x->model->version : "",
             !x->implicit ? "explicit"
             : x->coupled ? "coupled: a rate in bulk diffusion's RKL2 stages (order 2)"
             : x->sdirk2  ? "implicit (SDIRK2, L-stable, Newton; Strang splitting)"
                          : "implicit (backward Euler, Newton)",
             x->wl ? "reads C at the wall" : "reads the particles' C");
}

/* first in the step when Strang-split, else after surface transport (the
 * exchange's role) */
static int exchange_place(const rdsph_scene *sc, int k, rdsph_place *out)
{
    if (!rdsph_effect_every_interface(sc, k))
        return 0;
    return rdsph_scene_strang(sc) ? rdsph_place_at(out, RDSPH_STEP_SPLIT, 1, 0, 1)
                                  : rdsph_place_at(out, RDSPH_STEP_EXCHANGE, 1, 0, 0);
}

/* backward Euler, or SDIRK2 in the Strang splitting; the explicit
 * exchange forward Euler */
static int exchange_order(const void *state)
{
    const exchange *x = state;
    if (x->coupled) /* no integrator of its own: bulk diffusion's stages take it */
        return 0;
    return x->implicit && x->sdirk2 ? 2 : 1;
}

/* the implicit exchange reads each particle's own m/A, the explicit one
 * the eq. (11) average G */
static unsigned exchange_reads(const rdsph_scene *sc, int k)
{
    (void)k;
    if (sc->c->exchange_scheme == RDSPH_EXCHANGE_COUPLED) /* bulk diffusion's stages do */
        return 0;
    return RDSPH_F_C | RDSPH_F_M | RDSPH_F_A | (sc->implicit ? 0u : RDSPH_F_G);
}

static unsigned exchange_writes(const rdsph_scene *sc, int k)
{
    (void)k;
    return sc->c->exchange_scheme == RDSPH_EXCHANGE_COUPLED ? 0u : RDSPH_F_C | RDSPH_F_M;
}

/* the cost model's key beside the name: the model (a two-slot model's
 * Newton costs several times a one-slot one's per particle) */
static const char *exchange_variant(const void *state, const rdsph_scene *sc, int k)
{
    const exchange *x = state;
    if (x && x->coupled) /* its cost is bulk diffusion's stages' */
        return "coupled";
    return sc->c->ifc[k].plugin ? sc->c->ifc[k].plugin->model.name : NULL;
}

/* coupled: no sweep of its own (bulk diffusion's stages take it) */
static double exchange_work(const void *state, double dt)
{
    (void)dt;
    return ((const exchange *)state)->coupled ? 0.0 : 1.0;
}

const rdsph_effect_type rdsph_exchange_type = {
    .name = "interface-exchange",
    .target = RDSPH_TARGET_INTERFACE,
    .reads = RDSPH_F_C | RDSPH_F_M | RDSPH_F_G | RDSPH_F_A,
    .writes = RDSPH_F_C | RDSPH_F_M,
    .place = exchange_place,
    .alloc = exchange_alloc,
    .apply = exchange_apply,
    .dt_limit = rdsph_exchange_dt_limit,
    .describe = exchange_describe,
    .free = exchange_free,
    .dt_class = RDSPH_DT_CHEMISTRY,
    .bytes = rdsph_exchange_bytes,
    .doubling = 1,
    .order = exchange_order,
    .publish = rdsph_exchange_publish,
    .reads_at = exchange_reads,
    .writes_at = exchange_writes,
    .variant = exchange_variant,
    .work = exchange_work,
};
