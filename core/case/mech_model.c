/* mech_model.c — a parsed mechanism as a model: its rates of progress
 * (mass action over C, Gamma and the empty sites, or the user's
 * expressions), the fluxes J_a and productions R_a from the stoichiometry,
 * their exact derivatives, the two tapes, the descriptor (slots, roles,
 * sparsity, conservation laws from the elements), and a check at the
 * states the conformance battery draws that every rate and derivative is
 * finite and differentiable there. */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mech_impl.h"

static int new_var(rdsph_mech *m, int uniform, int kind, int idx)
{
    const int id = rdsph_sym_var(m->s, uniform);
    m->vkind[m->nvar] = kind, m->vidx[m->nvar] = idx;
    m->nvar++;
    return id;
}

typedef struct lookup_ctx {
    rdsph_mech *m;
} lookup_ctx;

static int lookup(void *u, const char *name)
{
    rdsph_mech *m = ((lookup_ctx *)u)->m;
    for (int k = 0; k < m->np; k++)
        if (!strcmp(m->pname[k], name))
            return m->var_p[k];
    if (!strcmp(name, "t"))
        return m->var_t;
    if (!strcmp(name, "x") || !strcmp(name, "y") || !strcmp(name, "z"))
        return m->var_x[name[0] - 'x'];
    if (!strcmp(name, "theta_s") && m->sites)
        return rdsph_sym_div(m->s, m->vac, m->var_p[m->p_site]);
    for (int a = 0; a < m->nsp; a++) {
        const char *sp = m->sp[a].name;
        char buf[RDSPH_NAMELEN + 8];
        snprintf(buf, sizeof buf, "C_%s", sp);
        if (!strcmp(buf, name) && m->var_C[a] >= 0)
            return m->var_C[a];
        snprintf(buf, sizeof buf, "G_%s", sp);
        if (!strcmp(buf, name) && m->var_G[a] >= 0)
            return m->var_G[a];
        snprintf(buf, sizeof buf, "theta_%s", sp);
        if (!strcmp(buf, name) && m->var_G[a] >= 0)
            return rdsph_sym_div(
                m->s, rdsph_sym_mul(m->s, rdsph_sym_const(m->s, m->sp[a].sigma), m->var_G[a]),
                m->var_p[m->p_site]);
    }
    return -1;
}

static void names_hint(const rdsph_mech *m, char *buf, size_t len)
{
    size_t o = 0;
    buf[0] = 0;
#define ADD(...) (o += (size_t)snprintf(buf + o, o < len ? len - o : 0, __VA_ARGS__))
    for (int a = 0; a < m->nsp; a++) {
        if (m->var_C[a] >= 0)
            ADD("C_%s ", m->sp[a].name);
        if (m->var_G[a] >= 0)
            ADD("G_%s theta_%s ", m->sp[a].name, m->sp[a].name);
    }
    if (m->sites)
        ADD("theta_s ");
    for (int k = 0; k < m->np; k++)
        ADD("%s ", m->pname[k]);
    ADD("t x y z pi");
#undef ADD
}

/* The rate of progress of one direction: mass action over terms, or the
 * expression. */
static int rate_node(rdsph_mech *m, rdsph_err *e, const mech_rx *rx, const mech_rate *r,
                     const mech_term *t, int nt, int *out)
{
    rdsph_sym *s = m->s;
    if (r->kind == RATE_EXPR) {
        char msg[256];
        int col = 1;
        lookup_ctx u = {m};
        const int id = rdsph_sym_parse_max(s, r->expr, lookup, &u, 20000, msg, sizeof msg, &col);
        if (id < 0) {
            char hint[1500];
            names_hint(m, hint, sizeof hint);
            return rdsph_mech_at(
                e, r->at, col - 1, "the %s rate expression '%s' of '%s': %s (names: %s)",
                r == &rx->b ? "reverse" : "forward", r->expr, rx->equation, msg, hint);
        }
        *out = id;
        return 0;
    }
    int q = m->var_p[r->param];
    for (int i = 0; i < nt; i++) {
        const int conc = t[i].form == F_SITE   ? m->vac
                         : t[i].form == F_SURF ? m->var_G[t[i].sp]
                                               : m->var_C[t[i].sp];
        const double o = t[i].order;
        const int f = o == floor(o) && o <= 64
                          ? rdsph_sym_powi(s, conc, (int)o)
                          : rdsph_sym_op(s, SYM_POW, conc, rdsph_sym_const(s, o), 0);
        q = rdsph_sym_mul(s, q, f);
    }
    *out = q;
    return 0;
}

/* Net coefficient of species a in form in reaction rx (products - reactants). */
static double net(const mech_rx *rx, int a, int form)
{
    double v = 0;
    for (int q = 0; q < rx->nr; q++)
        if (rx->r[q].sp == a && rx->r[q].form == form)
            v += rx->r[q].nu;
    for (int q = 0; q < rx->nl; q++)
        if (rx->l[q].sp == a && rx->l[q].form == form)
            v -= rx->l[q].nu;
    return v;
}

static void make_slots(rdsph_mech *m)
{
    for (int a = 0; a < m->nsp; a++) {
        char *nm = m->slotname[a];
        int k = 0;
        for (const char *p = m->sp[a].name; *p && k < RDSPH_NAMELEN - 5; p++)
            nm[k++] = *p == '-' ? '_' : (char)tolower((unsigned char)*p);
        nm[k] = 0;
        if (!isalpha((unsigned char)nm[0]))
            memmove(nm + 2, nm, (size_t)k + 1), nm[0] = 's', nm[1] = '_';
        for (int b = 0; b < a; b++)
            if (!strcmp(m->slotname[b], nm))
                snprintf(nm + strlen(nm), 6, "_%d", a);
        const int role = m->kind == RDSPH_MODEL_BULK     ? RDSPH_ROLE_BULK
                         : m->sp[a].gas && m->sp[a].surf ? RDSPH_ROLE_BULK_SURFACE
                         : m->sp[a].surf                 ? RDSPH_ROLE_SURFACE
                                                         : RDSPH_ROLE_BULK;
        m->roles[a] = (unsigned char)role;
        snprintf(m->slotdoc[a], sizeof m->slotdoc[a], "species %s: %s", m->sp[a].name,
                 role == RDSPH_ROLE_BULK_SURFACE ? "in the bulk and adsorbed"
                 : role == RDSPH_ROLE_SURFACE    ? "adsorbed only"
                                                 : "in the bulk only");
        m->slots[a] = (rdsph_model_slot){nm, 0, m->slotdoc[a]};
    }
    snprintf(m->name, sizeof m->name, "mechanism");
    size_t o = (size_t)snprintf(m->summary, sizeof m->summary, "%d reaction%s:", m->nrx,
                                m->nrx == 1 ? "" : "s");
    for (int j = 0; j < m->nrx && o < sizeof m->summary; j++)
        o += (size_t)snprintf(m->summary + o, sizeof m->summary - o, "%s %s", j ? ";" : "",
                              m->rx[j].equation);
    if (o >= sizeof m->summary)
        memcpy(m->summary + sizeof m->summary - 4, "...", 4);
}

/* The conservation laws: one per element (independent ones only). */
static int make_laws(rdsph_mech *m, rdsph_err *e)
{
    const int ns = m->nsp;
    double basis[RDSPH_MODEL_MAX_LAWS][MECH_NS]; /* reduced rows, to test independence */
    m->nlaws = 0;
    for (int a = 0; a < ns; a++)
        for (int j = 0; j < m->sp[a].nel; j++) {
            const char *el = m->sp[a].el[j];
            int seen = 0;
            for (int b = 0; b < a && !seen; b++)
                for (int q = 0; q < m->sp[b].nel; q++)
                    seen |= !strcmp(m->sp[b].el[q], el);
            if (seen)
                continue;
            double w[MECH_NS], r[MECH_NS];
            for (int b = 0; b < ns; b++) {
                w[b] = 0;
                for (int q = 0; q < m->sp[b].nel; q++)
                    if (!strcmp(m->sp[b].el[q], el))
                        w[b] = m->sp[b].cnt[q];
                r[b] = w[b];
            }
            /* independent of the laws so far? */
            for (int l = 0; l < m->nlaws; l++) {
                int piv = 0;
                while (piv < ns && basis[l][piv] == 0)
                    piv++;
                const double f = r[piv] / basis[l][piv];
                for (int b = 0; b < ns; b++)
                    r[b] -= f * basis[l][b];
            }
            double big = 0;
            for (int b = 0; b < ns; b++)
                big = fmax(big, fabs(r[b]));
            if (big < 1e-12)
                continue;
            if (m->nlaws == RDSPH_MODEL_MAX_LAWS)
                return rdsph_at(e, m->node,
                                "this mechanism has more than %d independent elements; give its "
                                "species compositions over fewer elements",
                                RDSPH_MODEL_MAX_LAWS);
            const int l = m->nlaws++;
            memcpy(basis[l], r, sizeof r);
            for (int b = 0; b < ns; b++) {
                const int role = m->roles[b];
                m->wc[l][b] = role != RDSPH_ROLE_SURFACE ? w[b] : 0;
                m->wg[l][b] = role != RDSPH_ROLE_BULK ? w[b] : 0;
            }
            char nm[RDSPH_NAMELEN];
            int k = 0;
            for (const char *p = el; *p && k < RDSPH_NAMELEN - 8; p++)
                nm[k++] = isalnum((unsigned char)*p) ? (char)tolower((unsigned char)*p) : '_';
            nm[k] = 0;
            snprintf(m->lawname[l], sizeof m->lawname[l], "%s%s",
                     isalpha((unsigned char)nm[0]) ? "" : "e_", nm);
            for (int q = 0; q < l; q++) /* 'Cr' and 'cr' are two elements */
                if (!strcmp(m->lawname[q], m->lawname[l]))
                    snprintf(m->lawname[l] + strlen(m->lawname[l]), 6, "_%d", l + 1);
            snprintf(m->lawdoc[l], sizeof m->lawdoc[l], "element %s", el);
            m->laws[l] =
                (rdsph_model_law){m->lawname[l], m->wc[l],
                                  m->kind == RDSPH_MODEL_BULK ? NULL : m->wg[l], m->lawdoc[l]};
        }
    return 0;
}

void rdsph_mech_ops_domain(const void *ctx, const double *p, int slot, double *cmax, double *gmax)
{
    const rdsph_mech *m = ctx;
    int nsurf = 0;
    for (int a = 0; a < m->nsp; a++)
        nsurf += m->sp[a].surf;
    *cmax = 2.0;
    *gmax = m->p_site >= 0 && nsurf ? p[m->p_site] / (m->sp[slot].sigma * nsurf) : 1.0;
}

/* The variables' values at state s of the check (params at defaults). */
static void check_state(const rdsph_mech *m, int s, double *v)
{
    unsigned long long z = 0x9e3779b97f4a7c15ull * (unsigned long long)(s + 1);
    double p[RDSPH_MODEL_MAX_PARAMS];
    for (int k = 0; k < m->np; k++)
        p[k] = m->par[k].def;
    for (int q = 0; q < m->nvar; q++) {
        z ^= z >> 31, z *= 0xbf58476d1ce4e5b9ull, z ^= z >> 27;
        /* zeros, just below the maxima (a full monolayer rounds to a
         * vacancy of -1e-16), and random states */
        const double u = s == 0 ? 0.0 : s == 1 ? 1.0 - 1e-9 : (double)(z >> 11) * 0x1p-53;
        double cmax, gmax;
        switch (m->vkind[q]) {
        case V_PARAM:
            v[q] = p[m->vidx[q]];
            break;
        case V_TIME:
            v[q] = 0.5;
            break;
        case V_X:
            v[q] = 0.1 * (m->vidx[q] + 1);
            break;
        default:
            rdsph_mech_ops_domain(m, p, m->vidx[q], &cmax, &gmax);
            v[q] = (m->vkind[q] == V_C ? cmax : gmax) * u;
        }
    }
}

static void state_text(const rdsph_mech *m, const double *v, char *buf, size_t len)
{
    size_t o = 0;
    buf[0] = 0;
    for (int q = 0; q < m->nvar && o < len; q++)
        if (m->vkind[q] == V_C || m->vkind[q] == V_G)
            o += (size_t)snprintf(buf + o, len - o, "%s%s_%s = %g", o ? ", " : "",
                                  m->vkind[q] == V_C ? "C" : "G", m->sp[m->vidx[q]].name, v[q]);
}

#define NCHECK 64

/* The reaction and direction whose rate reaches node, as the error's
 * subject: the first that does. */
static void culprit(const rdsph_mech *m, int node, int *rj, int *rd)
{
    *rj = 0, *rd = 0;
    for (int j = 0; j < m->nrx; j++)
        for (int d = 0; d < 1 + m->rx[j].rev; d++)
            if (rdsph_sym_depends(m->s, d ? m->rx[j].qb : m->rx[j].qf, node)) {
                *rj = j, *rd = d;
                return;
            }
}

/* The first non-finite rate or derivative of a reaction at state values v
 * (the slow search, once the block found one). */
static int nonfinite(rdsph_mech *m, rdsph_err *e, const double *v)
{
    char st[600];
    state_text(m, v, st, sizeof st);
    for (int j = 0; j < m->nrx; j++)
        for (int d = 0; d < 1 + m->rx[j].rev; d++) {
            const mech_rx *rx = &m->rx[j];
            const int q = d ? rx->qb : rx->qf;
            double val = rdsph_sym_eval1(m->s, q, v);
            int deriv = 0;
            for (int w = 0; w < m->nvar && isfinite(val); w++)
                if (m->vkind[w] == V_C || m->vkind[w] == V_G) {
                    const int var =
                        m->vkind[w] == V_C ? m->var_C[m->vidx[w]] : m->var_G[m->vidx[w]];
                    val = rdsph_sym_eval1(m->s, rdsph_sym_diff(m->s, q, var), v);
                    deriv = 1;
                }
            if (isfinite(val))
                continue;
            const mech_rate *r = d ? &rx->b : &rx->f;
            return rdsph_mech_at(e, r->kind == RATE_EXPR ? r->at : rx->at, 0,
                                 "the %s rate of '%s'%s is %g at %s, a state the conformance "
                                 "battery draws (C in [0, 2], Gamma up to a full monolayer): a "
                                 "division by zero, or a log, power or root of a value <= 0",
                                 d ? "reverse" : "forward", rx->equation,
                                 deriv ? " has a derivative that" : "", val,
                                 st[0] ? st : "every C and Gamma zero");
        }
    return rdsph_at(e, m->node, "the mechanism's rates are not finite at %s", st);
}

#define MAXKINK 256

/* Every rate and derivative finite, and no kink inside, at the states the
 * battery draws: the rates' and the Jacobian's tapes and one of the
 * kinks' operands over the NCHECK states as one block. */
static int check_states(rdsph_mech *m, rdsph_err *e)
{
    const int ns = m->nsp, nv = m->nvar;
    static const size_t one[MECH_MAXVAR] = {1};
    double *vals = malloc(sizeof(double) * (size_t)nv * NCHECK);
    double *res = malloc(sizeof(double) * (size_t)(2 * ns + 4 * ns * ns + 2 * MAXKINK) * NCHECK);
    int kinks[MAXKINK], kops[2 * MAXKINK];
    if (!vals || !res) {
        free(vals), free(res);
        return rdsph_at(e, m->node, "out of memory");
    }
    double uv[MECH_MAXVAR], v[MECH_MAXVAR];
    const double *vin[MECH_MAXVAR];
    size_t st[MECH_MAXVAR];
    for (int s = 0; s < NCHECK; s++) {
        check_state(m, s, v);
        for (int w = 0; w < nv; w++)
            vals[(size_t)w * NCHECK + s] = v[w];
    }
    for (int w = 0; w < nv; w++)
        uv[w] = vals[(size_t)w * NCHECK], vin[w] = vals + (size_t)w * NCHECK, st[w] = one[0];
    int rc = 0;
    /* the rates and the Jacobian */
    const rdsph_sym_tape *tapes[2] = {m->tr, m->tj};
    const int nouts[2] = {2 * ns, 4 * ns * ns};
    for (int h = 0; h < 2 && !rc; h++) {
        double *out[4 * MECH_NS * MECH_NS];
        for (int o = 0; o < nouts[h]; o++)
            out[o] = res + (size_t)o * NCHECK;
        for (size_t q = 0; q < (size_t)nouts[h] * NCHECK; q++)
            res[q] = 0;
        if (rdsph_sym_tape_eval(tapes[h], NCHECK, uv, vin, st, out))
            rc = rdsph_at(e, m->node, "out of memory");
        for (int s = 0; s < NCHECK && !rc; s++)
            for (int o = 0; o < nouts[h]; o++)
                if (!isfinite(res[(size_t)o * NCHECK + s])) {
                    for (int w = 0; w < nv; w++)
                        v[w] = vals[(size_t)w * NCHECK + s];
                    rc = nonfinite(m, e, v);
                    break;
                }
    }
    /* kinks whose two sides both occur */
    int roots[2 * MECH_MAXRX], nr = 0;
    for (int j = 0; j < m->nrx; j++)
        roots[nr++] = m->rx[j].qf, roots[nr++] = m->rx[j].qb;
    const int nk = rc ? 0 : rdsph_sym_kinks(m->s, roots, nr, kinks, MAXKINK);
    if (nk > 0) {
        for (int k = 0; k < nk; k++) {
            rdsph_sym_operands(m->s, kinks[k], &kops[2 * k], &kops[2 * k + 1]);
            if (kops[2 * k + 1] < 0)
                kops[2 * k + 1] = 0; /* abs, sign: against zero */
        }
        rdsph_sym_tape *tk = rdsph_sym_compile(m->s, kops, 2 * nk);
        double *out[2 * MAXKINK];
        for (int o = 0; o < 2 * nk; o++)
            out[o] = res + (size_t)o * NCHECK;
        for (size_t q = 0; q < (size_t)(2 * nk) * NCHECK; q++)
            res[q] = 0;
        if (!tk || rdsph_sym_tape_eval(tk, NCHECK, uv, vin, st, out))
            rc = rdsph_at(e, m->node, "out of memory");
        for (int k = 0; k < nk && !rc; k++) {
            int below = 0, above = 0;
            for (int s = 0; s < NCHECK && !(below && above); s++) {
                const double a = res[(size_t)(2 * k) * NCHECK + s];
                const double b = res[(size_t)(2 * k + 1) * NCHECK + s];
                below |= a <= b, above |= a >= b;
                if (below && above) {
                    int j, d;
                    culprit(m, kinks[k], &j, &d);
                    const mech_rx *rx = &m->rx[j];
                    const mech_rate *r = d ? &rx->b : &rx->f;
                    char txt[600];
                    for (int w = 0; w < nv; w++)
                        v[w] = vals[(size_t)w * NCHECK + s];
                    state_text(m, v, txt, sizeof txt);
                    rc = rdsph_mech_at(
                        e, r->kind == RATE_EXPR ? r->at : rx->at, 0,
                        "the %s rate of '%s' is not differentiable inside the states the "
                        "conformance battery draws: an abs, min or max switches there (at %s, "
                        "for one); the Newton solve needs a derivative everywhere a run can "
                        "go: smooth the law",
                        d ? "reverse" : "forward", rx->equation,
                        txt[0] ? txt : "every C and Gamma zero");
                }
            }
        }
        rdsph_sym_tape_free(tk);
    }
    free(vals), free(res);
    return rc;
}

int rdsph_mech_compile(rdsph_mech *m, rdsph_err *e)
{
    const int ns = m->nsp, bulk = m->kind == RDSPH_MODEL_BULK;
    if (!(m->s = rdsph_sym_new()))
        return rdsph_at(e, m->node, "out of memory");
    rdsph_sym *s = m->s;
    for (int k = 0; k < m->np; k++)
        m->var_p[k] = new_var(m, 1, V_PARAM, k);
    m->var_t = new_var(m, 1, V_TIME, 0);
    for (int a = 0; a < ns; a++)
        m->var_C[a] = m->sp[a].gas ? new_var(m, 0, V_C, a) : -1;
    for (int a = 0; a < ns; a++)
        m->var_G[a] = m->sp[a].surf ? new_var(m, 0, V_G, a) : -1;
    for (int d = 0; d < 3; d++)
        m->var_x[d] = new_var(m, 0, V_X, d);
    m->vac = 0;
    if (m->sites) {
        m->vac = m->var_p[m->p_site];
        for (int a = 0; a < ns; a++)
            if (m->sp[a].surf)
                m->vac = rdsph_sym_sub(
                    s, m->vac, rdsph_sym_mul(s, rdsph_sym_const(s, m->sp[a].sigma), m->var_G[a]));
    }
    int q[MECH_MAXRX];
    for (int j = 0; j < m->nrx; j++) {
        mech_rx *rx = &m->rx[j];
        TRY(rate_node(m, e, rx, &rx->f, rx->l, rx->nl, &rx->qf));
        rx->qb = 0;
        if (rx->rev)
            TRY(rate_node(m, e, rx, &rx->b, rx->r, rx->nr, &rx->qb));
        q[j] = rdsph_sym_sub(s, rx->qf, rx->qb);
    }
    make_slots(m);
    for (int a = 0; a < ns; a++) {
        int J = 0, R = 0;
        for (int j = 0; j < m->nrx; j++) {
            const double cj = -net(&m->rx[j], a, F_GAS);
            const double cr = bulk ? -cj : net(&m->rx[j], a, F_SURF);
            if (cj != 0 && !bulk)
                J = rdsph_sym_add(s, J, rdsph_sym_mul(s, rdsph_sym_const(s, cj), q[j]));
            if (cr != 0)
                R = rdsph_sym_add(s, R, rdsph_sym_mul(s, rdsph_sym_const(s, cr), q[j]));
        }
        m->outJ[a] = J, m->outR[a] = R;
    }
    /* derivatives and sparsity (columns C_b, then Gamma_b) */
    memset(m->cj, 0, sizeof m->cj), memset(m->cr, 0, sizeof m->cr);
    for (int a = 0; a < ns; a++)
        for (int b = 0; b < ns; b++) {
            const int ab = a * ns + b;
            m->jac[0][ab] = m->var_C[b] >= 0 ? rdsph_sym_diff(s, m->outJ[a], m->var_C[b]) : 0;
            m->jac[1][ab] = m->var_G[b] >= 0 ? rdsph_sym_diff(s, m->outJ[a], m->var_G[b]) : 0;
            m->jac[2][ab] = m->var_C[b] >= 0 ? rdsph_sym_diff(s, m->outR[a], m->var_C[b]) : 0;
            m->jac[3][ab] = m->var_G[b] >= 0 ? rdsph_sym_diff(s, m->outR[a], m->var_G[b]) : 0;
            m->cj[a * 2 * ns + b] = m->jac[0][ab] != 0;
            m->cj[a * 2 * ns + ns + b] = m->jac[1][ab] != 0;
            m->cr[a * 2 * ns + b] = m->jac[2][ab] != 0;
            m->cr[a * 2 * ns + ns + b] = m->jac[3][ab] != 0;
        }
    int outs[2 * MECH_NS], jouts[4 * MECH_NS * MECH_NS];
    for (int a = 0; a < ns; a++)
        outs[a] = bulk ? -1 : m->outJ[a], outs[ns + a] = m->outR[a];
    for (int h = 0; h < 4; h++)
        for (int ab = 0; ab < ns * ns; ab++)
            jouts[h * ns * ns + ab] = bulk && h != 2 ? -1 : m->jac[h][ab];
    if (rdsph_sym_failed(s))
        return rdsph_at(e, m->node, "the mechanism's expressions are too large (out of memory)");
    m->tr = rdsph_sym_compile(s, outs, 2 * ns);
    m->tj = rdsph_sym_compile(s, jouts, 4 * ns * ns);
    if (!m->tr || !m->tj)
        return rdsph_at(e, m->node, "out of memory");
    m->inputs = 0;
    for (int a = 0; a < 2 * ns; a++)
        if (outs[a] >= 0) {
            if (rdsph_sym_depends(s, outs[a], m->var_t))
                m->inputs |= RDSPH_INPUT_TIME;
            for (int d = 0; d < 3; d++)
                if (rdsph_sym_depends(s, outs[a], m->var_x[d]))
                    m->inputs |= RDSPH_INPUT_POSITION;
        }
    /* adsorption and desorption alone: the bulk loses what the wall gains,
     * J = R slot by slot, which the version-1 path solves in half the unknowns */
    m->v1 = !bulk && m->inputs == 0;
    for (int a = 0; a < ns; a++)
        m->v1 &= m->roles[a] == RDSPH_ROLE_BULK_SURFACE && m->outJ[a] == m->outR[a];
    /* a version-1 model conserves each species by construction and declares
     * no laws: its elements are only described */
    const int lrc = make_laws(m, e);
    if (lrc && !m->v1)
        return lrc;
    if (lrc)
        m->nlaws = 0;
    return check_states(m, e);
}

/* The variables' inputs for a block: uniform values and varying arrays. */
static void bind(const rdsph_mech *m, const double *p, const rdsph_model_env *env, size_t n,
                 const double *C, const double *G, double *uv, const double **vin, size_t *st)
{
    static const double zero3[3] = {0, 0, 0};
    for (int v = 0; v < m->nvar; v++) {
        const int i = m->vidx[v];
        vin[v] = NULL, st[v] = 1, uv[v] = 0;
        switch (m->vkind[v]) {
        case V_PARAM:
            uv[v] = p[i];
            break;
        case V_TIME:
            uv[v] = env ? env->t : 0.0;
            break;
        case V_C:
            vin[v] = C + (size_t)i * n;
            break;
        case V_G:
            vin[v] = G ? G + (size_t)i * n : NULL;
            break;
        default:
            if (env && env->x)
                vin[v] = env->x + i, st[v] = 3;
            else
                vin[v] = zero3, st[v] = 0;
        }
    }
}

int rdsph_mech_ops_rates(const void *ctx, const double *p, const rdsph_model_env *env, size_t n,
                         const double *C, const double *G, double *J, double *R)
{
    const rdsph_mech *m = ctx;
    const int ns = m->nsp;
    double uv[MECH_MAXVAR];
    const double *vin[MECH_MAXVAR];
    size_t st[MECH_MAXVAR];
    double *out[2 * MECH_NS];
    bind(m, p, env, n, C, G, uv, vin, st);
    for (int a = 0; a < ns; a++) {
        out[a] = J ? J + (size_t)a * n : NULL;
        out[ns + a] = R ? R + (size_t)a * n : NULL;
    }
    return rdsph_sym_tape_eval(m->tr, n, uv, vin, st, out);
}

int rdsph_mech_ops_jacobian(const void *ctx, const double *p, const rdsph_model_env *env, size_t n,
                            const double *C, const double *G, double *dJdC, double *dJdG,
                            double *dRdC, double *dRdG)
{
    const rdsph_mech *m = ctx;
    const int ns = m->nsp;
    double uv[MECH_MAXVAR];
    const double *vin[MECH_MAXVAR];
    size_t st[MECH_MAXVAR];
    double *out[4 * MECH_NS * MECH_NS];
    double *base[4] = {dJdC, dJdG, dRdC, dRdG};
    bind(m, p, env, n, C, G, uv, vin, st);
    for (int h = 0; h < 4; h++)
        for (int ab = 0; ab < ns * ns; ab++)
            out[h * ns * ns + ab] = base[h] ? base[h] + (size_t)ab * n : NULL;
    return rdsph_sym_tape_eval(m->tj, n, uv, vin, st, out);
}

int rdsph_mech_ops_source(const void *ctx, const double *p, size_t n, const double *C,
                          const double *G, double *S)
{
    return rdsph_mech_ops_rates(ctx, p, NULL, n, C, G, NULL, S);
}

int rdsph_mech_ops_jacobian1(const void *ctx, const double *p, size_t n, const double *C,
                             const double *G, double *dSdC, double *dSdG)
{
    return rdsph_mech_ops_jacobian(ctx, p, NULL, n, C, G, NULL, NULL, dSdC, dSdG);
}

void rdsph_mech_size(const rdsph_mech *m, int *rates_ops, int *jacobian_ops)
{
    int u;
    rdsph_sym_tape_size(m->tr, rates_ops, &u);
    rdsph_sym_tape_size(m->tj, jacobian_ops, &u);
}
