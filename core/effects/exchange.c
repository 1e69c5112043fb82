/* exchange.c — interface exchange through the plugin source, eq. (5), with
 * the bulk and surface balances of eqs. (3)-(4):
 *   dm_Gamma,i/dt = S A_i,   dm_C,i/dt = -S A_i,
 * so what the surface gains the bulk of the same particle loses, exactly:
 * both are updated from one increment delta (surface gain per area).
 *
 * Implicit (default): backward Euler on the local system of each interface
 * particle, solved by Newton's method with the plugin's analytic Jacobian:
 *   R(delta) = delta - dt S(C0 - delta A/V, Gamma0 + delta) = 0,
 *   dR/ddelta = I - dt (-(A/V) dS/dC + dS/dGamma).
 * Particles are processed in blocks; the plugin is called on whole blocks,
 * never per particle.  Explicit: delta = dt S(C0, Gamma0).
 *
 * Reservoir (held) particles keep C fixed inside the solve; what they give
 * is booked as inflow. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../sim.h"

#define BLOCK 256

/* Record the first failure (threads may fail at once). */
#define SET_FAIL(E, ...)                                                                           \
    do {                                                                                           \
        _Pragma("omp critical(rdsph_exchange_fail)") if (fail_e < 0)                               \
        {                                                                                          \
            fail_e = (E);                                                                          \
            snprintf(fail_what, sizeof fail_what, __VA_ARGS__);                                    \
        }                                                                                          \
        fail = 1;                                                                                  \
    } while (0)

/* Solve the ns x ns system J x = r in place (partial pivoting). */
static int solve_small(int n, double *J, double *r)
{
    for (int c = 0; c < n; c++) {
        int p = c;
        for (int i = c + 1; i < n; i++)
            if (fabs(J[i * n + c]) > fabs(J[p * n + c]))
                p = i;
        if (!(fabs(J[p * n + c]) > 0))
            return -1;
        if (p != c) {
            for (int j = 0; j < n; j++) {
                double t = J[c * n + j];
                J[c * n + j] = J[p * n + j];
                J[p * n + j] = t;
            }
            double t = r[c];
            r[c] = r[p];
            r[p] = t;
        }
        for (int i = c + 1; i < n; i++) {
            double f = J[i * n + c] / J[c * n + c];
            for (int j = c; j < n; j++)
                J[i * n + j] -= f * J[c * n + j];
            r[i] -= f * r[c];
        }
    }
    for (int c = n - 1; c >= 0; c--) {
        double v = r[c];
        for (int j = c + 1; j < n; j++)
            v -= J[c * n + j] * r[j];
        r[c] = v / J[c * n + c];
    }
    return 0;
}

typedef struct block_ws {
    double C0[16 * BLOCK], G0[16 * BLOCK], C[16 * BLOCK], G[16 * BLOCK], S[16 * BLOCK];
    double dSdC[256 * BLOCK], dSdG[256 * BLOCK], delta[16 * BLOCK], ratio[BLOCK];
    double hr[16 * BLOCK]; /* A/V, or 0 where the species is held */
    int done[BLOCK];
} block_ws;

int rdsph_exchange(rdsph_sim *s, int k, double dt, int implicit)
{
    rdsph_band *b = &s->band[k];
    const rdsph_interface *f = &s->c->ifc[k];
    const rdsph_model *m = &f->plugin->model;
    const int ns = b->ns;
    const double V = s->L.V;
    const long nbi = (long)b->nbi;
    const long nblocks = (nbi + BLOCK - 1) / BLOCK;
    int fail = 0, itmax = 0;
    long fail_e = -1, iters = 0;
    double held_in[16] = {0};
    char fail_what[160] = "";
#pragma omp parallel reduction(| : fail) reduction(max : itmax) reduction(+ : iters)                \
    reduction(+ : held_in[:16])
    {
        block_ws *w = malloc(sizeof *w);
        if (!w)
            SET_FAIL(0, "out of memory in the exchange");
#pragma omp for schedule(static)
        for (long blk = 0; blk < nblocks; blk++) {
            if (!w || fail)
                continue;
            const long e0 = blk * BLOCK;
            const size_t n = (size_t)(nbi - e0 < BLOCK ? nbi - e0 : BLOCK);
            for (size_t i = 0; i < n; i++) {
                const long e = e0 + (long)i;
                w->ratio[i] = b->A[e] / V;
                w->done[i] = 0;
                for (int a = 0; a < ns; a++) {
                    const int sp = f->slot_species[a];
                    w->hr[a * n + i] = s->held[sp][b->idx[e]] ? 0.0 : w->ratio[i];
                    w->C0[a * n + i] = s->C[sp][b->idx[e]];
                    /* implicit: the particle's own Gamma = m/A, so each
                     * particle reaches its local equilibrium exactly (the
                     * backward-Euler solve is stable however small A is);
                     * explicit: the eq. (11) average, the paper's remedy
                     * for fringe particles with tiny area.  Explicit
                     * surface diffusion can leave a fringe particle's m
                     * slightly negative; the model sees 0 there (a
                     * negative Gamma would make Langmuir adsorb from an
                     * empty bulk), and delta still moves mass exactly. */
                    w->G0[a * n + i] = implicit ? fmax(b->m[a][e] / b->A[e], 0.0) : b->G[a][e];
                    w->delta[a * n + i] = 0;
                }
            }
            int it, left = (int)n;
            for (it = 0; it < s->c->newton_max && left > 0; it++) {
                for (size_t i = 0; i < n; i++)
                    for (int a = 0; a < ns; a++) {
                        w->C[a * n + i] = w->C0[a * n + i] - w->delta[a * n + i] * w->hr[a * n + i];
                        w->G[a * n + i] = w->G0[a * n + i] + w->delta[a * n + i];
                    }
                if (m->source(f->params, n, w->C, w->G, w->S)) {
                    SET_FAIL(e0, "model '%s' source returned an error", m->name);
                    break;
                }
                if (!implicit) {
                    for (size_t i = 0; i < n; i++)
                        for (int a = 0; a < ns; a++)
                            w->delta[a * n + i] = dt * w->S[a * n + i];
                    left = 0;
                    it = 1;
                    break;
                }
                memset(w->dSdC, 0, sizeof(double) * (size_t)(ns * ns) * n);
                memset(w->dSdG, 0, sizeof(double) * (size_t)(ns * ns) * n);
                if (m->jacobian(f->params, n, w->C, w->G, w->dSdC, w->dSdG)) {
                    SET_FAIL(e0, "model '%s' jacobian returned an error", m->name);
                    break;
                }
                for (size_t i = 0; i < n; i++) {
                    if (w->done[i])
                        continue;
                    double J[256], r[16];
                    for (int a = 0; a < ns; a++) {
                        r[a] = -(w->delta[a * n + i] - dt * w->S[a * n + i]);
                        for (int c = 0; c < ns; c++)
                            J[a * ns + c] =
                                (a == c) -
                                dt * (-w->hr[c * n + i] * w->dSdC[((size_t)a * ns + c) * n + i] +
                                      w->dSdG[((size_t)a * ns + c) * n + i]);
                    }
                    if (solve_small(ns, J, r)) {
                        SET_FAIL(e0 + (long)i,
                                 "singular Newton matrix in the implicit exchange of '%s'",
                                 m->name);
                        break;
                    }
                    int conv = 1;
                    for (int a = 0; a < ns; a++) {
                        double d = w->delta[a * n + i] + r[a];
                        double scale = fabs(w->G0[a * n + i]) + fabs(d) +
                                       fabs(w->C0[a * n + i]) / (w->ratio[i] > 0 ? w->ratio[i] : 1);
                        conv &= fabs(r[a]) <= s->c->newton_tol * scale || r[a] == 0;
                        w->delta[a * n + i] = d;
                    }
                    if (conv) {
                        w->done[i] = 1;
                        left--;
                    }
                }
                if (fail)
                    break;
            }
            iters += it;
            if (it > itmax)
                itmax = it;
            if (!fail && left > 0) {
                long first = e0;
                for (size_t i = 0; i < n; i++)
                    if (!w->done[i]) {
                        first = e0 + (long)i;
                        break;
                    }
                SET_FAIL(first,
                         "Newton did not converge in %d iterations in the implicit exchange of "
                         "'%s' (reduce dt or raise time.newton_max)",
                         s->c->newton_max, m->name);
            }
            if (fail)
                continue;
            for (size_t i = 0; i < n; i++) {
                const long e = e0 + (long)i;
                for (int a = 0; a < ns; a++) {
                    const double d = w->delta[a * n + i];
                    b->m[a][e] += d * b->A[e];
                    if (w->hr[a * n + i] > 0)
                        s->C[f->slot_species[a]][b->idx[e]] -= d * w->ratio[i];
                    else
                        held_in[a] += d * b->A[e];
                }
            }
        }
        free(w);
    }
    for (int a = 0; a < ns; a++)
        s->inflow[f->slot_species[a]] += held_in[a];
    if (itmax > s->newton_iters_max)
        s->newton_iters_max = itmax;
    s->newton_iters_total += iters;
    s->ops[RDSPH_OP_EXCHANGE]++;
    if (fail) {
        double x[3] = {0, 0, 0};
        long pi = fail_e >= 0 ? b->idx[fail_e] : -1;
        if (pi >= 0)
            rdsph_lat_pos(&s->L, (size_t)pi, x);
        snprintf(s->fail, sizeof s->fail,
                 "%s at interface particle %ld (lattice index %ld, x = (%g, %g, %g)), species "
                 "'%s', t = %.9g, dt = %.6g, effect interface-exchange",
                 fail_what[0] ? fail_what : "exchange failed", fail_e, pi, x[0], x[1], x[2],
                 s->c->sp[f->slot_species[0]].name, s->t, dt);
        return RDSPH_ENUMERIC;
    }
    /* bounds: surface concentration must stay finite */
    return 0;
}

/* Gershgorin bound of the local exchange Jacobian at the current state:
 * forward Euler on the exchange is stable for dt < 2 / rho. */
double rdsph_exchange_dt_limit(rdsph_sim *s, int k)
{
    rdsph_band *b = &s->band[k];
    const rdsph_interface *f = &s->c->ifc[k];
    const rdsph_model *m = &f->plugin->model;
    const int ns = b->ns;
    double rho = 0;
    double C[16], G[16], dC[256], dG[256];
    for (size_t e = 0; e < b->nbi; e++) {
        for (int a = 0; a < ns; a++) {
            C[a] = s->C[f->slot_species[a]][b->idx[e]];
            G[a] = b->G[a][e];
        }
        memset(dC, 0, sizeof dC);
        memset(dG, 0, sizeof dG);
        if (m->jacobian(f->params, 1, C, G, dC, dG))
            return 0;
        const double ratio = b->A[e] / s->L.V;
        for (int a = 0; a < ns; a++) {
            double row = 0;
            for (int c = 0; c < ns; c++)
                row += fabs(-ratio * dC[a * ns + c] + dG[a * ns + c]);
            if (row > rho)
                rho = row;
        }
    }
    return rho > 0 ? 2.0 / rho : HUGE_VAL;
}
