/* exchange_v2.c — the interface exchange of a version-2 wall model
 * (rdsph/model.h): per slot a flux out of the bulk J_a and a surface
 * production R_a, no longer equal, so a surface reaction converts adsorbed
 * species, a deposit grows, a product leaves as another species.
 *
 * Each band entry has two increments per slot over a stage: the bulk's loss
 * per area dj_a = int J_a dt and the surface's gain per area dg_a =
 * int R_a dt.  A stage of the implicit exchange solves
 *   dj = kappa J(C_w - a dj, G0 + dg) + r0_j,
 *   dg = kappa R(C_w - a dj, G0 + dg) + r0_g
 * by Newton's method with the model's analytic Jacobian (the same a, C_w,
 * stages, fallback to backward Euler and positivity test as the version-1
 * path of exchange.c, which is the special case J = R, dj = dg).  A
 * time-dependent rate is taken at each stage's time: the interval's start
 * (forward Euler), t0 + gamma dt and t0 + dt (SDIRK2), t0 + dt (backward
 * Euler).  The
 * bulk then loses dj Ah, the surface gains dg A (exchange_commit.c): what
 * the two differ by is what the chemistry converted, booked per species. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "exchange.h"

int rdsph_exchange_ws_v2(block_ws *w, int ns)
{
    const size_t v = (size_t)ns * BLOCK, j = (size_t)ns * (size_t)ns * BLOCK;
    const size_t len = 2 * v + 4 * j + 3 * 2 * v + 3 * BLOCK;
    double *p = malloc(sizeof(double) * len);
    if (!p)
        return -1;
    w->v2buf = p;
    w->J = p, p += v;
    w->R = p, p += v;
    w->dJdC = p, p += j;
    w->dJdG = p, p += j;
    w->dRdC = p, p += j;
    w->dRdG = p, p += j;
    w->u = p, p += 2 * v;
    w->u1 = p, p += 2 * v;
    w->q0 = p, p += 2 * v;
    w->pos = p;
    return 0;
}

/* Evaluate rates (and, with jac, the Jacobian) at the workspace's C, G. */
static int eval(const exchange *x, block_ws *w, size_t n, const rdsph_model_env *env, int jac)
{
    const rdsph_model *m = x->model;
    const int ns = x->ns;
    memset(w->J, 0, sizeof(double) * (size_t)ns * n);
    memset(w->R, 0, sizeof(double) * (size_t)ns * n);
    rdsph_plugin_model = m->name, rdsph_plugin_fn = "rates()";
    int rc = rdsph_plugin_rates(x->pl, x->params, env, n, w->C, w->G, w->J, w->R);
    if (!rc && jac) {
        const size_t q = sizeof(double) * (size_t)(ns * ns) * n;
        memset(w->dJdC, 0, q), memset(w->dJdG, 0, q), memset(w->dRdC, 0, q), memset(w->dRdG, 0, q);
        rdsph_plugin_fn = "rates_jacobian()";
        rc = rdsph_plugin_rates_jacobian(x->pl, x->params, env, n, w->C, w->G, w->dJdC, w->dJdG,
                                         w->dRdC, w->dRdG);
    }
    rdsph_plugin_fn = NULL;
    /* the roles hold whatever the model wrote: no J without a bulk, no R
     * without a surface */
    const size_t row = sizeof(double) * (size_t)ns * n; /* a slot's row of a Jacobian */
    for (int a = 0; a < ns; a++) {
        if (x->role[a] == RDSPH_ROLE_SURFACE) {
            memset(w->J + (size_t)a * n, 0, sizeof(double) * n);
            if (jac)
                memset(w->dJdC + (size_t)a * ns * n, 0, row),
                    memset(w->dJdG + (size_t)a * ns * n, 0, row);
        }
        if (x->role[a] == RDSPH_ROLE_BULK) {
            memset(w->R + (size_t)a * n, 0, sizeof(double) * n);
            if (jac)
                memset(w->dRdC + (size_t)a * ns * n, 0, row),
                    memset(w->dRdG + (size_t)a * ns * n, 0, row);
        }
    }
    return rc;
}

/* The trial state from the increments u (dj slot-major, then dg). */
static void trial(const exchange *x, block_ws *w, size_t n, double gmul)
{
    const size_t v = (size_t)x->ns * n;
    for (size_t q = 0; q < v; q++) {
        w->C[q] = w->cw[q] - w->u[q] * w->a[q];
        w->G[q] = w->G0[q] + gmul * w->u[v + q];
    }
}

/* One Newton update of entry i; 1 converged, 0 not, -1 singular. */
static int newton_entry(const exchange *x, block_ws *w, size_t n, size_t i, double kappa,
                        double gmul)
{
    const int ns = x->ns, N = 2 * ns;
    const size_t v = (size_t)ns * n;
    double M[4 * NS2], r[2 * NS];
    for (int a = 0; a < ns; a++) {
        const size_t qa = (size_t)a * n + i;
        r[a] = -(w->u[qa] - kappa * w->J[qa] - w->q0[qa]);
        r[ns + a] = -(w->u[v + qa] - kappa * w->R[qa] - w->q0[v + qa]);
        for (int c = 0; c < ns; c++) {
            const size_t jq = ((size_t)a * ns + c) * n + i, qc = (size_t)c * n + i;
            const double ac = w->a[qc];
            M[a * N + c] = (a == c) - kappa * (-ac * w->dJdC[jq]);
            M[a * N + ns + c] = -kappa * gmul * w->dJdG[jq];
            M[(ns + a) * N + c] = -kappa * (-ac * w->dRdC[jq]);
            M[(ns + a) * N + ns + c] = (a == c) - kappa * gmul * w->dRdG[jq];
        }
    }
    if (rdsph_exchange_solve(N, M, r))
        return -1;
    int conv = 1;
    for (int a = 0; a < ns; a++) {
        const size_t qa = (size_t)a * n + i;
        const double base = fabs(w->G0[qa]) + (fabs(w->C0[qa]) + fabs(w->cb[qa])) * w->iratio[i];
        for (int h = 0; h < 2; h++) {
            const size_t q = h * v + qa;
            const double d = w->u[q] + r[h * ns + a];
            conv &= fabs(r[h * ns + a]) <= x->newton_tol * (base + fabs(d)) ||
                    fabs(r[h * ns + a]) < RDSPH_NEWTON_TINY;
            w->u[q] = d;
        }
    }
    return conv;
}

/* Would the increments leave C below its start's floor or a surface
 * below zero anywhere in the block? */
static int negative(const exchange *x, const block_ws *w, size_t n)
{
    const size_t v = (size_t)x->ns * n;
    int neg = 0;
    for (int a = 0; a < x->ns; a++)
        for (size_t i = 0; i < n; i++) {
            const size_t q = (size_t)a * n + i;
            neg |= w->C0[q] - w->u[q] * w->hr[q] < (w->C0[q] >= 0 ? 0 : w->C0[q]);
            neg |= x->role[a] != RDSPH_ROLE_BULK && x->reads_g[a] && w->G0[q] + w->u[v + q] < 0;
        }
    return neg;
}

/* Every entry back to the start of a stage from zero increments. */
static void fresh(block_ws *w, size_t n, size_t v)
{
    for (size_t q = 0; q < 2 * v; q++)
        w->u[q] = 0, w->q0[q] = 0;
    for (size_t i = 0; i < n; i++)
        w->done[i] = 0;
}

int rdsph_exchange_block_v2(const exchange *x, block_ws *w, size_t n, double dt, int implicit,
                            int wall, const rdsph_model_env *env, int *iters, long *bad, char *what,
                            size_t len)
{
    const int ns = x->ns;
    const size_t v = (size_t)ns * n;
    const int newton = implicit || wall;
    const double gmul = implicit ? 1.0 : 0.0;
    int stage = x->sdirk2 && implicit ? 1 : 0, it = 0, left = (int)n;
    rdsph_model_env at = *env; /* env->t: the interval's start; each stage at its own time */
    *iters = 0;
    *bad = -1;
    fresh(w, n, v);
    for (;;) {
        const double kappa = stage == 0 ? dt : SD2_G * dt;
        at.t = env->t + (!implicit ? 0 : stage == 1 ? SD2_G * dt : dt); /* c = gamma, 1 */
        for (size_t q = 0; q < v; q++) {
            w->a[q] = w->hb[q] + w->wl[q] / kappa;
            w->cw[q] = w->cb[q] + w->wl[q] * w->q0[q] / kappa;
        }
        for (it = 0; it < x->newton_max && left > 0; it++) {
            trial(x, w, n, gmul);
            if (eval(x, w, n, &at, newton)) {
                snprintf(what, len, "model '%s' %s returned an error", x->model->name,
                         newton ? "rates() or rates_jacobian()" : "rates()");
                *bad = 0;
                return -1;
            }
            if (!newton) {
                for (size_t q = 0; q < v; q++)
                    w->u[q] = dt * w->J[q], w->u[v + q] = dt * w->R[q];
                left = 0, it = 1;
                break;
            }
            for (size_t i = 0; i < n; i++) {
                if (w->done[i])
                    continue;
                const int r = newton_entry(x, w, n, i, kappa, gmul);
                if (r < 0) {
                    snprintf(what, len, "singular Newton matrix in the implicit exchange of '%s'",
                             x->model->name);
                    *bad = (long)i;
                    return -1;
                }
                if (r)
                    w->done[i] = 1, left--;
            }
        }
        *iters += it;
        if (left > 0 && stage != 0) { /* a stage Newton cannot solve: backward Euler */
            fresh(w, n, v);
            left = (int)n, stage = 0;
            continue;
        }
        if (left > 0) {
            for (size_t i = 0; i < n && *bad < 0; i++)
                if (!w->done[i])
                    *bad = (long)i;
            snprintf(what, len,
                     "Newton did not converge in %d iterations in the implicit exchange of '%s' "
                     "(reduce dt or raise time.newton_max)",
                     x->newton_max, x->model->name);
            return -1;
        }
        if (stage == 1) { /* on to the second stage, from the first's increments */
            for (size_t q = 0; q < 2 * v; q++) {
                w->u1[q] = w->u[q];
                w->q0[q] = (1 - SD2_G) / SD2_G * w->u1[q];
            }
            for (size_t i = 0; i < n; i++)
                w->done[i] = 0;
            left = (int)n, stage = 2;
            continue;
        }
        if (stage == 2 && negative(x, w, n)) { /* backward Euler for the block */
            fresh(w, n, v);
            left = (int)n, stage = 0;
            continue;
        }
        return 0;
    }
}

long rdsph_exchange_keep_v2(exchange *x, block_ws *w, size_t n, long e0, long wp0, long wp1)
{
    const int ns = x->ns;
    long limited = 0;
    /* reading the wall, as the version-1 path: no more than a particle
     * holds; the entry's whole increment (every slot's dj and dg) shrinks
     * by one factor, the smallest its limited slots need, so that every
     * conserved combination the model keeps stays kept */
    for (long p = wp0; p < wp1; p++) {
        const size_t i = (size_t)(x->wlist[p] - e0);
        double f = 1;
        for (int a = 0; a < ns; a++) {
            const size_t q = (size_t)a * n + i;
            const double c0 = w->C0[q], floor = c0 >= 0 ? 0 : c0;
            /* (hr < 0: a weighted wall's sink below 0, bulk_curved.c, asked
             * for more than it holds where the wall gives) */
            if (w->wl[q] > 0 && w->hr[q] != 0 && isfinite(x->cmin[a]) &&
                c0 - w->u[q] * w->hr[q] < floor) {
                const double g = (c0 - floor) / (w->u[q] * w->hr[q]);
                f = g < f ? g : f;
                limited++;
            }
        }
        if (f < 1) {
            f = f > 0 ? f : 0;
            for (int a = 0; a < 2 * ns; a++)
                w->u[(size_t)a * n + i] *= f;
        }
    }
    for (size_t i = 0; i < n; i++)
        for (int a = 0; a < ns; a++) {
            const size_t o = (size_t)(e0 + (long)i) * (size_t)ns + (size_t)a;
            x->deltaj[o] = w->u[(size_t)a * n + i];
            x->delta[o] = w->u[(size_t)(ns + a) * n + i];
        }
    return limited;
}
