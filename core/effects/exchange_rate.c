/* exchange_rate.c — the interface exchange as a rate (time.exchange:
 * coupled): bulk diffusion's RKL2 stages (bulk_rkl2.c) take
 *   dC_i/dt = -(S Ah + fix |S| Ah+) / V_i,   dm/dt = S A
 * at each stage's C and m, so that no splitting separates the exchange
 * from the diffusion that feeds it: a Lie or Strang splitting above
 * forward Euler's step leaves an error beside the walls that grows as
 * dt/dx (docs/method.md).  Ah is the bulk's sink area (A, or the sharp
 * sink As), fix spreads what the two differ by over the band, as the
 * commit does (exchange_commit.c), so mass moves exactly; held particles
 * keep their C and what they give is inflow.  Also the explicit
 * exchange's stability limit (the local Jacobian's Gershgorin bound). */
#include <math.h>
#include <stdint.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "effect.h"
#include "exchange.h"

/* Gershgorin bound of the local exchange Jacobian at the current state:
 * forward Euler on the exchange is stable for dt < 2 / rho.  Explicit
 * exchange only (the implicit one has no limit). */
double rdsph_exchange_dt_limit(const void *state, const rdsph_ctx *ctx)
{
    const exchange *x = state;
    if (x->implicit)
        return HUGE_VAL;
    const rdsph_band *b = x->b;
    const rdsph_interface *f = &x->sc->c->ifc[x->k];
    const int ns = x->ns;
    double rho = 0;
    double C[NS], G[NS], dJC[NS2], dJG[NS2], dRC[NS2], dRG[NS2];
    long e0, e1; /* this rank's entries; the largest over the ranks below */
    rdsph_par_span(&x->sc->L, b->idx, (long)b->nbi, &e0, &e1);
    for (size_t e = (size_t)e0; e < (size_t)e1; e++) {
        for (int a = 0; a < ns; a++) {
            C[a] = ctx->state->C[x->sp[a]][b->idx[e]];
            G[a] = ctx->state->G[x->k][a][e];
        }
        rdsph_plugin_model = x->model->name, rdsph_plugin_fn = "jacobian()";
        const int jac_rc =
            rdsph_model_eval1(f->plugin, x->params, ctx->state->t, x->pos ? x->pos + 3 * e : NULL,
                              C, G, NULL, NULL, x->v2 ? dJC : NULL, x->v2 ? dJG : NULL, dRC, dRG);
        rdsph_plugin_fn = NULL;
        if (jac_rc) { /* no limit can be given: 0 */
            rho = HUGE_VAL;
            break;
        }
        /* rows of the local system in (dj, dg): a version-1 model's are
         * one (J = R, its bulk and surface move together) */
        for (int h = 0; h < (x->v2 ? 2 : 1); h++)
            for (int a = 0; a < ns; a++) {
                const double *dC = h ? dJC : dRC, *dG = h ? dJG : dRG;
                double row = 0;
                for (int c = 0; c < ns; c++) {
                    const double hc = x->ah[c][e] / (x->V * rdsph_vol(x->vol[c], b->idx[e]));
                    row += x->v2 ? fabs(hc * dC[a * ns + c]) + fabs(dG[a * ns + c])
                                 : fabs(-hc * dC[a * ns + c] + dG[a * ns + c]);
                }
                if (row > rho)
                    rho = row;
            }
    }
    rho = rdsph_par_max(&x->sc->L, rho, NULL);
    return rho == HUGE_VAL ? 0 : rho > 0 ? 2.0 / rho : HUGE_VAL;
}

/* time.exchange: coupled: the source S at the state ctx holds, into
 * x->delta (surface gain per area and time, slot-major per entry), for
 * bulk diffusion's RKL2 stages (exchange_rate.c).  Where the wall is read,
 * C_w = <C> - (ell/D) S is solved with Gamma held (the stage's Newton with
 * kappa = 1, the bulk's own response left to the stages); no limiter on
 * the rate: the stages' combination is checked as a whole.  With rho, the largest row
 * sum of the local Jacobian of (C, Gamma) over the band, the stages'
 * count needs it. */
int rdsph_exchange_rate_blocks(exchange *x, rdsph_ctx *ctx, double *rho, rdsph_err *err)
{
    const rdsph_band *b = x->b;
    const int ns = x->ns, k = x->k;
    const long nbi = (long)b->nbi;
    if (rdsph_exchange_ready(x, ctx, 0, nbi))
        return rdsph_err_numeric(err, RDSPH_ENOMEM, x->sp[0], k, -1,
                                 "out of memory in the exchange", "%s", "");
    int fail = 0;
    long fail_e = -1;
    char fail_what[160] = "";
    double rmax = 0;
#pragma omp parallel reduction(| : fail) reduction(max : rmax) if (nbi >= RDSPH_OMP_GRAIN)
    {
        block_ws *w = x->ws + omp_get_thread_num();
        long s0, s1;
        rdsph_balance_share(&x->newton_shares, x->nblocks, &s0, &s1);
        const double t0 = rdsph_wtime();
        for (long blk = s0; blk < s1 && !fail; blk++) {
            const long e0 = x->bstart[blk];
            const size_t n = (size_t)(x->bstart[blk + 1] - e0);
            long wp0, wp1;
            const int wall = rdsph_exchange_block_load(x, w, ctx->state, e0, n, &wp0, &wp1);
            for (size_t q = 0; q < (size_t)ns * n; q++)
                w->a[q] = w->wl[q], w->cw[q] = w->cb[q], w->r0[q] = 0;
            int left = (int)n;
            block_fail bf = {0, -1, ""};
            rdsph_exchange_newton_stage(x, w, n, e0, 1.0, 0.0, wall, 1.0, &left, &bf);
            if (!bf.failed && left > 0)
                rdsph_exchange_block_failed(
                    &bf, e0,
                    "Newton did not converge in %d iterations for the concentration at "
                    "the wall of '%s'",
                    x->newton_max, x->model->name);
            if (!bf.failed && rho) { /* the Jacobian at the stage's C_w and Gamma */
                memset(w->dSdC, 0, sizeof(double) * (size_t)(ns * ns) * n);
                memset(w->dSdG, 0, sizeof(double) * (size_t)(ns * ns) * n);
                for (size_t q = 0; q < (size_t)ns * n; q++)
                    w->C[q] = w->cw[q] - w->delta[q] * w->a[q];
                rdsph_plugin_model = x->model->name, rdsph_plugin_fn = "jacobian()";
                const int jrc =
                    rdsph_plugin_jacobian(x->pl, x->params, n, w->C, w->G0, w->dSdC, w->dSdG);
                rdsph_plugin_fn = NULL;
                if (jrc)
                    rdsph_exchange_block_failed(&bf, e0, "model '%s' jacobian returned an error",
                                                x->model->name);
                for (size_t i = 0; !bf.failed && i < n; i++)
                    for (int a = 0; a < ns; a++) {
                        double row = 0;
                        for (int c = 0; c < ns; c++)
                            row += fabs(-w->hr[c * n + i] * w->dSdC[((size_t)a * ns + c) * n + i] +
                                        w->dSdG[((size_t)a * ns + c) * n + i]);
                        rmax = row > rmax ? row : rmax;
                    }
            }
            if (bf.failed) {
                SET_FAIL(bf.e, "%s", bf.what);
                continue;
            }
            for (size_t i = 0; i < n; i++)
                for (int a = 0; a < ns; a++)
                    x->delta[(size_t)(e0 + (long)i) * (size_t)ns + (size_t)a] = w->delta[a * n + i];
        }
        rdsph_balance_done(&x->newton_shares, t0);
    }
    if (rho)
        *rho = rmax;
    if (fail)
        return rdsph_err_numeric(
            err, RDSPH_ENUMERIC, x->sp[0], k, fail_e >= 0 ? b->idx[fail_e] : -1,
            fail_what[0] ? fail_what : "exchange failed", "interface particle %ld", fail_e);
    return 0;
}

int rdsph_exchange_coupled_check(exchange *x, const rdsph_scene *sc, rdsph_err *err)
{
    const rdsph_case *c = sc->c;
    const rdsph_interface *f = &c->ifc[x->k];
    const rdsph_pos *at = c->bulk_auto             ? &c->bulk_at
                          : c->exchange_at.file[0] ? &c->exchange_at
                                                   : &c->time_at;
    if (c->bulk_auto && !x->v2) /* (a phase without particles: the case could not tell) */
        for (int a = 0; a < x->ns; a++)
            if (!rdsph_bulk_diffusion_wants(sc, x->sp[a]))
                return rdsph_err_at(err, RDSPH_EINPUT, at->file, at->line, at->col,
                                    "'bulk': auto chose RKL2 with the exchange coupled, but "
                                    "'%s' on interface '%s' does not diffuse on this lattice "
                                    "(its phases where it diffuses have no particles): give "
                                    "time.bulk: explicit",
                                    c->sp[x->sp[a]].name, f->name);
    if (x->v2)
        return rdsph_err_at(err, RDSPH_EINPUT, at->file, at->line, at->col,
                            "'exchange': coupled takes version-1 wall models; interface '%s' "
                            "has the version-2 model '%s' (use implicit or sdirk2)",
                            f->name, x->model->name);
    for (int a = 0; a < x->ns; a++) {
        const rdsph_species *S = &c->sp[x->sp[a]];
        if (S->surface_only || !rdsph_bulk_diffusion_wants(sc, x->sp[a]) || x->sp[a] != x->sp[0])
            return rdsph_err_at(err, RDSPH_EINPUT, at->file, at->line, at->col,
                                "'exchange': coupled moves one species that diffuses in the "
                                "bulk per interface; interface '%s' has '%s' in slot %d%s "
                                "(use implicit or sdirk2)",
                                f->name, S->name, a,
                                S->surface_only ? ", a surface-only species"
                                : !rdsph_bulk_diffusion_wants(sc, x->sp[a])
                                    ? ", which does not diffuse"
                                    : " beside another species");
    }
    if (!(x->cx_tmp = malloc(sizeof(double) * (x->b->nbi + 1))))
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the exchange on '%s'", f->name);
    return 0;
}

void rdsph_exchange_publish(const void *state, rdsph_scene *sc, int k)
{
    const exchange *x = state;
    sc->couple[k] = x->coupled ? (void *)(uintptr_t)state : NULL;
}

int rdsph_exchange_couples(const void *state, int sp)
{
    const exchange *x = state;
    return x && x->coupled && x->sp[0] == sp;
}

int rdsph_exchange_rate(void *state, rdsph_ctx *ctx, double *dC, double scale, double *const *dm,
                        double *rho, rdsph_err *err)
{
    exchange *x = state;
    const rdsph_band *b = x->b;
    const int ns = x->ns;
    const long nbi = (long)b->nbi;
    int rc = rdsph_exchange_rate_blocks(x, ctx, rho, err);
    if (rc)
        return rc;
    for (int a = 0; a < ns; a++) {
        const double *restrict d = x->delta + a, *restrict A = b->A, *restrict ah = x->ah[a];
        const long *restrict idx = b->idx;
        const unsigned char *restrict held = x->held[a];
        double *restrict g = dm[a];
#pragma omp parallel for schedule(static) if (nbi >= RDSPH_OMP_GRAIN)
        for (long e = 0; e < nbi; e++)
            g[e] = d[(size_t)e * (size_t)ns] * A[e];
        double fix = 0; /* the sharp sink's mismatch per unit weight (commit_fix) */
        const double *restrict ahm = x->ahm[a];
        double *restrict wt = x->g2 ? x->g2 + (size_t)a * (size_t)nbi : NULL;
        if (wt) {
            const double *restrict dl = x->delta; /* a slot's, contiguous */
            if (ns > 1) {
                for (long e = 0; e < nbi; e++)
                    x->g1[e] = d[(size_t)e * (size_t)ns];
                dl = x->g1;
            }
            double *restrict cut = x->cx_tmp; /* what a sink below 0 does not give (below) */
#pragma omp parallel for simd schedule(static) if (nbi >= RDSPH_OMP_GRAIN)
            for (long e = 0; e < nbi; e++) {
                wt[e] = fabs(dl[e]) * (ahm[e] > 0 ? ahm[e] : 0);
                cut[e] = ah[e] < 0 && dl[e] < 0 && !held[idx[e]] ? dl[e] * ah[e] : 0.0;
            }
            const double M = rdsph_par_psum(&x->sc->L, idx, nbi, dl, x->dA[a]) +
                             rdsph_par_psum(&x->sc->L, idx, nbi, cut, NULL);
            const double W = rdsph_par_psum(&x->sc->L, idx, nbi, wt, NULL);
            fix = W > 0 ? M / W : 0;
        }
#pragma omp parallel for schedule(static) if (nbi >= RDSPH_OMP_GRAIN)
        for (long e = 0; e < nbi; e++) {
            const long i = idx[e];
            if (held[i])
                continue;
            /* a weighted wall's sink below 0 (bulk_curved.c) gives nothing
             * where the wall gives: its share goes with the mismatch, as
             * the exchange's limiter and commit keep it (exchange.c) */
            const double de = d[(size_t)e * (size_t)ns];
            const double loss = (ah[e] < 0 && de < 0 ? 0.0 : de * ah[e]) + (wt ? fix * wt[e] : 0.0);
            dC[i] -= scale * loss / (x->V * rdsph_vol(x->vol[a], i));
        }
    }
    return 0;
}
