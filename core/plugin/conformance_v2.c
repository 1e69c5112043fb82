/* conformance_v2.c — the battery's checks of a version-2 model's rates()
 * (rdsph/model.h): finite outputs, block-size and thread independence, the
 * Jacobians of J and of R each against central finite differences (the
 * worst entry named), the declared sparsity of J and of R both ways, each
 * declared conserved combination to round-off, positivity (a zero species
 * is never driven negative by its own rates), and that every slot's mass is
 * accounted for (its J equals its R, or it is in a conserved combination,
 * or it is a declared sink).  A bulk model gets the same checks on r. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "conformance.h"

#define CONS_TOL 1e-12

typedef struct v2ctx {
    battery *b;
    const rdsph_plugin *pl;
    int bulk;
} v2ctx;

/* Each state's own time and position (a model reading env->x at the wrong
 * index, or the time wrongly, shows as a Jacobian or block-size failure). */
static double state_time(size_t s)
{
    return 0.25 * (double)(s % 7);
}

static void state_pos(size_t s, double *x)
{
    x[0] = 0.1 + 0.37 * (double)(s % 13);
    x[1] = 0.2 + 0.23 * (double)(s % 7);
    x[2] = 0.3 + 0.11 * (double)(s % 5);
}

/* one state s: J, R and the four Jacobians (any may be NULL) */
static int ev(v2ctx *v, size_t s, const double *c, const double *g, double *J, double *R,
              double *jac)
{
    battery *b = v->b;
    const int ns = b->ns;
    const double *p = b->p + s * (size_t)b->np;
    const size_t q = (size_t)(ns * ns);
    double x[3];
    state_pos(s, x);
    rdsph_cf_calling(jac ? "rates_jacobian()" : "rates()");
    return rdsph_model_eval1(v->pl, p, state_time(s), x, c, g, J, R, jac ? jac : NULL,
                             jac ? jac + q : NULL, jac ? jac + 2 * q : NULL,
                             jac ? jac + 3 * q : NULL);
}

static void state(const battery *b, size_t s, double *c, double *g)
{
    for (int a = 0; a < b->ns; a++) {
        c[a] = b->C[rdsph_idx(a, NSTATES, s)];
        g[a] = b->G[rdsph_idx(a, NSTATES, s)];
    }
}

/* J's or R's name for output h (0: J, 1: R) of slot a */
static const char *fname(const v2ctx *v, int h)
{
    return v->bulk ? "r" : h ? "R" : "J";
}

static void check_finite(v2ctx *v)
{
    battery *b = v->b;
    const int ns = b->ns;
    double c[NS], g[NS], J[NS], R[NS], jac[4 * NS2];
    char msg[700], st[512];
    for (size_t s = 0; s < NSTATES; s++) {
        state(b, s, c, g);
        int bad = ev(v, s, c, g, J, R, NULL) || ev(v, s, c, g, NULL, NULL, jac);
        for (int a = 0; a < ns && !bad; a++)
            bad = !isfinite(J[a]) || !isfinite(R[a]);
        for (int e = 0; e < 4 * ns * ns && !bad; e++)
            bad = !isfinite(jac[e]);
        if (bad) {
            rdsph_cf_fmt_state(b, s, st, sizeof st);
            snprintf(msg, sizeof msg, "an error or a non-finite rate or Jacobian at state %zu: %s",
                     s, st);
            rdsph_cf_report(b, "finite", 0, msg);
            return;
        }
    }
    snprintf(msg, sizeof msg, "rates and Jacobians finite at %d states", NSTATES);
    rdsph_cf_report(b, "finite", 1, msg);
}

/* every state's rates by blocks of bs with the first state's parameters,
 * into out (J then R, slot-major by NSTATES) */
static int blocks(v2ctx *v, size_t bs, double *out)
{
    battery *b = v->b;
    const int ns = b->ns;
    const size_t nv = (size_t)ns * bs;
    double *c = malloc(sizeof(double) * nv), *g = malloc(sizeof(double) * nv);
    double *J = malloc(sizeof(double) * nv), *R = malloc(sizeof(double) * nv);
    double *x = calloc(3 * bs, sizeof(double));
    int rc = c && g && J && R && x ? 0 : -1;
    for (size_t s0 = 0; !rc && s0 < NSTATES; s0 += bs) {
        const size_t n = NSTATES - s0 < bs ? NSTATES - s0 : bs;
        for (int a = 0; a < ns; a++)
            for (size_t i = 0; i < n; i++) {
                c[rdsph_idx(a, n, i)] = b->C[rdsph_idx(a, NSTATES, s0 + i)];
                g[rdsph_idx(a, n, i)] = b->G[rdsph_idx(a, NSTATES, s0 + i)];
            }
        for (size_t i = 0; i < n; i++)
            state_pos(s0 + i, x + 3 * i);
        memset(J, 0, sizeof(double) * nv), memset(R, 0, sizeof(double) * nv);
        const rdsph_model_env env = {0.5, x};
        rdsph_cf_calling("rates()");
        rc = rdsph_plugin_rates(v->pl, b->p, &env, n, c, v->bulk ? NULL : g, v->bulk ? NULL : J, R);
        for (int a = 0; a < ns; a++)
            for (size_t i = 0; i < n; i++) {
                out[rdsph_idx(a, NSTATES, s0 + i)] = J[rdsph_idx(a, n, i)];
                out[(size_t)ns * NSTATES + rdsph_idx(a, NSTATES, s0 + i)] = R[rdsph_idx(a, n, i)];
            }
    }
    free(c), free(g), free(J), free(R), free(x);
    return rc;
}

static void check_blocks(v2ctx *v)
{
    battery *b = v->b;
    const size_t n = 2 * (size_t)b->ns * NSTATES;
    double *ref = calloc(n, sizeof(double)), *cur = calloc(n, sizeof(double));
    static const size_t sizes[] = {1, 7, 64};
    int ok = ref && cur && !blocks(v, NSTATES, ref);
    size_t bad = NSTATES;
    for (int k = 0; k < 3 && ok; k++)
        if (blocks(v, sizes[k], cur) || memcmp(ref, cur, sizeof(double) * n))
            ok = 0, bad = sizes[k];
    char msg[200];
    if (ok)
        snprintf(msg, sizeof msg, "n = 1, 7, 64, %d bitwise equal", NSTATES);
    else
        snprintf(msg, sizeof msg, "rates() over blocks of %zu differ from one block of %d", bad,
                 NSTATES);
    rdsph_cf_report(b, "block-size", ok, msg);
    free(ref), free(cur);
}

/* the Jacobian of output h (0: J, 1: R) against central differences: the
 * worst entry by name, relative to the row's scale */
static void check_jac(v2ctx *v, int h)
{
    battery *b = v->b;
    const int ns = b->ns, nin = v->bulk ? ns : 2 * ns;
    double c[NS], g[NS], J[NS], R[NS], Jp[NS], Rp[NS], Jm[NS], Rm[NS], jac[4 * NS2];
    double worst = 0, wan = 0, wfd = 0;
    size_t ws = 0;
    int wa = 0, wj = 0;
    for (size_t s = 0; s < NSTATES; s++) {
        state(b, s, c, g);
        if (ev(v, s, c, g, J, R, jac)) {
            rdsph_cf_report(b, h ? "jacobian-R" : "jacobian-J", 0,
                            "rates() or rates_jacobian() returned an error");
            return;
        }
        const double *dC = jac + (size_t)(2 * h) * ns * ns, *dG = dC + ns * ns;
        for (int j = 0; j < nin; j++) {
            double *x = j < ns ? &c[j] : &g[j - ns];
            const double x0 = *x, e = 1e-6 * fmax(fabs(x0), 1.0);
            *x = x0 + e;
            ev(v, s, c, g, Jp, Rp, NULL);
            *x = x0 - e;
            ev(v, s, c, g, Jm, Rm, NULL);
            *x = x0;
            for (int a = 0; a < ns; a++) {
                const double fd = h ? (Rp[a] - Rm[a]) / (2 * e) : (Jp[a] - Jm[a]) / (2 * e);
                const double an = j < ns ? dC[a * ns + j] : dG[a * ns + j - ns];
                double scale = 0; /* the row's size */
                for (int q = 0; q < ns; q++)
                    scale =
                        fmax(scale, fmax(fabs(dC[a * ns + q]), v->bulk ? 0 : fabs(dG[a * ns + q])));
                scale = fmax(scale, fabs(fd));
                const double rel = scale > 1e-300 ? fabs(an - fd) / scale : 0;
                if (!(rel <= worst))
                    worst = isnan(rel) ? INFINITY : rel, ws = s, wa = a, wj = j, wan = an, wfd = fd;
            }
        }
    }
    char msg[900], st[512];
    rdsph_cf_fmt_state(b, ws, st, sizeof st);
    const rdsph_model *m = b->m;
    snprintf(msg, sizeof msg,
             "%d states, worst entry d%s_%s/d%s_%s: analytic %.9g, finite difference %.9g "
             "(relative error %.3g, limit %g) at state %zu: %s",
             NSTATES, fname(v, h), m->slots[wa].name, wj < ns ? "C" : "Gamma",
             m->slots[wj < ns ? wj : wj - ns].name, wan, wfd, worst, JAC_TOL, ws, st);
    rdsph_cf_report(b, h ? "jacobian-R" : "jacobian-J", worst <= JAC_TOL, msg);
}

/* the declared sparsity of output h, both ways */
static void check_sparsity(v2ctx *v, int h)
{
    battery *b = v->b;
    const int ns = b->ns, nin = v->bulk ? ns : 2 * ns;
    const unsigned char *cp = h ? b->m->coupling_r : b->m->coupling_j;
    const char *name = h ? "coupling-R" : "coupling-J";
    if (v->bulk && !h)
        return;
    double c[NS], g[NS], J[NS], R[NS], Jq[NS], Rq[NS], jac[4 * NS2];
    unsigned char seen[2 * NS2] = {0};
    char msg[600];
    const rdsph_model *m = b->m;
    for (size_t s = 0; s < NSTATES; s++) {
        state(b, s, c, g);
        ev(v, s, c, g, J, R, jac);
        const double *dC = jac + (size_t)(2 * h) * ns * ns, *dG = dC + ns * ns;
        for (int j = 0; j < nin; j++) {
            double *x = j < ns ? &c[j] : &g[j - ns];
            const double x0 = *x;
            *x = x0 + 0.1 * fmax(fabs(x0), 0.1) + 0.01234;
            ev(v, s, c, g, Jq, Rq, NULL);
            *x = x0;
            for (int a = 0; a < ns; a++) {
                const double an = j < ns ? dC[a * ns + j] : dG[a * ns + j - ns];
                const int moved = (h ? Rq[a] != R[a] : Jq[a] != J[a]) || an != 0.0;
                if (moved && !cp[a * 2 * ns + j]) {
                    snprintf(msg, sizeof msg,
                             "%s_%s changes with %s_%s, but the coupling declares no "
                             "dependence: declare it",
                             fname(v, h), m->slots[a].name, j < ns ? "C" : "Gamma",
                             m->slots[j < ns ? j : j - ns].name);
                    rdsph_cf_report(b, name, 0, msg);
                    return;
                }
                seen[a * 2 * ns + j] |= moved;
            }
        }
    }
    for (int a = 0; a < ns; a++)
        for (int j = 0; j < 2 * ns; j++)
            if (cp[a * 2 * ns + j] && !seen[a * 2 * ns + j]) {
                snprintf(msg, sizeof msg,
                         "the coupling declares %s_%s depends on %s_%s, but it never changed "
                         "over %d states: remove the entry",
                         fname(v, h), m->slots[a].name, j < ns ? "C" : "Gamma",
                         m->slots[j < ns ? j : j - ns].name, NSTATES);
                rdsph_cf_report(b, name, 0, msg);
                return;
            }
    rdsph_cf_report(b, name, 1,
                    "undeclared inputs leave it exactly unchanged; every declared "
                    "entry is active somewhere");
}

/* each declared conserved combination at every state; each slot's mass
 * accounted for */
static void check_laws(v2ctx *v)
{
    battery *b = v->b;
    const rdsph_model *m = b->m;
    const int ns = b->ns;
    double c[NS], g[NS], J[NS], R[NS], worst = 0;
    size_t ws = 0;
    int wl = -1, covered[NS] = {0}, moves[NS] = {0};
    for (int l = 0; l < m->nlaws; l++)
        for (int a = 0; a < ns; a++)
            covered[a] |= (m->laws[l].wc && m->laws[l].wc[a] != 0) ||
                          (m->laws[l].wg && m->laws[l].wg[a] != 0);
    for (int a = 0; a < ns; a++)
        covered[a] |= m->sinks && m->sinks[a];
    for (size_t s = 0; s < NSTATES; s++) {
        state(b, s, c, g);
        ev(v, s, c, g, J, R, NULL);
        for (int a = 0; a < ns; a++) /* what the slot's own mass does */
            moves[a] |= v->bulk ? R[a] != 0 : J[a] != R[a];
        for (int l = 0; l < m->nlaws; l++) {
            const double *wc = m->laws[l].wc, *wg = m->laws[l].wg;
            double sum = 0, scale = 0;
            for (int a = 0; a < ns; a++) {
                const double tc = wc ? (v->bulk ? wc[a] * R[a] : -wc[a] * J[a]) : 0;
                const double tg = wg && !v->bulk ? wg[a] * R[a] : 0;
                sum += tc + tg, scale += fabs(tc) + fabs(tg);
            }
            const double rel = scale > 0 ? fabs(sum) / scale : 0;
            if (!(rel <= worst))
                worst = isnan(rel) ? INFINITY : rel, ws = s, wl = l;
        }
    }
    char msg[900], st[512];
    if (m->nlaws) {
        rdsph_cf_fmt_state(b, ws, st, sizeof st);
        snprintf(msg, sizeof msg,
                 "%d combination%s, worst relative imbalance %.3g (limit %g)%s%s%s at state %zu: "
                 "%s",
                 m->nlaws, m->nlaws == 1 ? "" : "s", worst, CONS_TOL, wl >= 0 ? " of '" : "",
                 wl >= 0 ? m->laws[wl].name : "", wl >= 0 ? "'" : "", ws, st);
        rdsph_cf_report(b, "conservation", worst <= CONS_TOL, msg);
    } else
        rdsph_cf_report(b, "conservation", 1, "no conserved combination declared (skipped)");
    for (int a = 0; a < ns; a++)
        if (moves[a] && !covered[a]) {
            snprintf(msg, sizeof msg,
                     "slot '%s': its %s, so its mass is not conserved, yet it is in no declared "
                     "conserved combination and is not a declared sink: declare the law (e.g. "
                     "the product that carries it) or the sink",
                     m->slots[a].name,
                     v->bulk ? "rate r is not zero"
                             : "flux from the bulk J differs from its "
                               "surface production R");
            rdsph_cf_report(b, "accounting", 0, msg);
            return;
        }
    rdsph_cf_report(b, "accounting", 1,
                    "every slot's mass is conserved, in a declared "
                    "combination, or a declared sink");
}

/* a species at zero is never driven negative by its own rates: at each
 * state with G_a = 0 (C_a = 0) R_a >= 0 (J_a <= 0: no flux out of an empty
 * bulk; a bulk model r_a >= 0) */
static void check_positivity(v2ctx *v)
{
    battery *b = v->b;
    const rdsph_model *m = b->m;
    const int ns = b->ns;
    double c[NS], g[NS], J[NS], R[NS];
    char msg[900], st[512];
    for (size_t s = 0; s < NSTATES; s++)
        for (int a = 0; a < ns; a++) {
            const int role = rdsph_model_role(m, a);
            for (int h = 0; h < 2; h++) {
                if ((h == 0 && role == RDSPH_ROLE_SURFACE) || (h == 1 && (role == RDSPH_ROLE_BULK)))
                    continue;
                state(b, s, c, g);
                (h ? g : c)[a] = 0;
                ev(v, s, c, g, J, R, NULL);
                const double out = v->bulk ? -R[a] : h ? -R[a] : J[a];
                if (out > 1e-300) {
                    for (int q = 0; q < ns; q++) {
                        b->C[rdsph_idx(q, NSTATES, s)] = c[q];
                        b->G[rdsph_idx(q, NSTATES, s)] = g[q];
                    }
                    rdsph_cf_fmt_state(b, s, st, sizeof st);
                    snprintf(msg, sizeof msg,
                             "%s_%s = 0 yet %s_%s = %.6g would drive it negative at state %zu: %s",
                             h ? "Gamma" : "C", m->slots[a].name, fname(v, v->bulk ? 1 : h),
                             m->slots[a].name, v->bulk || h ? R[a] : J[a], s, st);
                    rdsph_cf_report(b, "positivity", 0, msg);
                    return;
                }
                if (v->bulk)
                    break;
            }
        }
    rdsph_cf_report(b, "positivity", 1, "no species at zero is driven negative by its own rates");
}

/* a surface-only slot's J and a bulk-only slot's R are 0 at every state
 * (the core holds them so; a model that writes them means something else:
 * a product released is a negative J) */
static void check_roles(v2ctx *v)
{
    battery *b = v->b;
    const rdsph_model *m = b->m;
    double c[NS], g[NS], J[NS], R[NS];
    char msg[700], st[512];
    for (size_t s = 0; s < NSTATES; s++) {
        state(b, s, c, g);
        ev(v, s, c, g, J, R, NULL);
        for (int a = 0; a < b->ns; a++) {
            const int role = rdsph_model_role(m, a);
            const double bad = role == RDSPH_ROLE_SURFACE ? J[a]
                               : role == RDSPH_ROLE_BULK  ? R[a]
                                                          : 0;
            if (bad != 0) {
                rdsph_cf_fmt_state(b, s, st, sizeof st);
                snprintf(msg, sizeof msg,
                         "slot '%s' is %s, yet %s_%s = %.6g at state %zu: %s (a product released "
                         "into the bulk is a negative J)",
                         m->slots[a].name,
                         role == RDSPH_ROLE_SURFACE ? "surface-only" : "bulk-only",
                         role == RDSPH_ROLE_SURFACE ? "J" : "R", m->slots[a].name, bad, s, st);
                rdsph_cf_report(b, "roles", 0, msg);
                return;
            }
        }
    }
    rdsph_cf_report(b, "roles", 1, "no J for a surface-only slot, no R for a bulk-only one");
}

void rdsph_cf_check_v2(battery *b, const rdsph_plugin *pl)
{
    v2ctx v = {b, pl, pl->model.kind == RDSPH_MODEL_BULK};
    check_finite(&v);
    if (!v.bulk)
        check_roles(&v);
    check_blocks(&v);
    if (!v.bulk)
        check_jac(&v, 0);
    check_jac(&v, 1);
    check_sparsity(&v, 0);
    check_sparsity(&v, 1);
    check_laws(&v);
    check_positivity(&v);
}
