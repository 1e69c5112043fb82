/* mech_emit.c — a mechanism for people and for a compiler: the description
 * `rdsph plugins CASE.yaml:ENTRY` prints (species, roles, reactions, rate
 * laws, conservation laws), and the equivalent C plugin `rdsph new-plugin
 * --from` writes: the tapes' operations as C statements in their order, so
 * that it computes bitwise what the mechanism computes. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mech_impl.h"

static void side_text(const rdsph_mech *m, const mech_term *t, int nt, char *buf, size_t len)
{
    size_t o = 0;
    buf[0] = 0;
    for (int q = 0; q < nt && o < len; q++) {
        char term[RDSPH_NAMELEN + 40];
        rdsph_mech_term_text(m, &t[q], term, sizeof term);
        o += (size_t)snprintf(buf + o, len - o, "%s%s", q ? " + " : "", term);
    }
}

/* "k1 [A] [(s)]^2" or the expression */
static void law_text(const rdsph_mech *m, const mech_rate *r, const mech_term *t, int nt, char *buf,
                     size_t len)
{
    if (r->kind == RATE_EXPR) {
        snprintf(buf, len, "%s", r->expr);
        return;
    }
    size_t o = (size_t)snprintf(buf, len, "%s", m->pname[r->param]);
    for (int q = 0; q < nt && o < len; q++) {
        char ord[32] = "";
        if (t[q].order != 1)
            snprintf(ord, sizeof ord, "^%g", t[q].order);
        if (t[q].form == F_SITE)
            o += (size_t)snprintf(buf + o, len - o, " [(s)]%s", ord);
        else
            o += (size_t)snprintf(buf + o, len - o, " [%s%s]%s", m->sp[t[q].sp].name,
                                  t[q].form == F_SURF ? "(s)" : "", ord);
    }
}

void rdsph_mech_describe(const rdsph_mech *m, const double *params, FILE *f)
{
    fprintf(f, "  mechanism (%s): %d reaction%s, %s\n", m->where, m->nrx, m->nrx == 1 ? "" : "s",
            m->kind == RDSPH_MODEL_BULK ? "inside a phase (r = dC/dt)"
            : m->v1 ? "adsorption and desorption only: J = R = S per slot (contract 1)"
                    : "J from the bulk and R on the surface apart (contract 2)");
    fprintf(f, "  species:\n");
    for (int a = 0; a < m->nsp; a++) {
        const mech_sp *s = &m->sp[a];
        char comp[400] = "";
        size_t o = 0;
        for (int j = 0; j < s->nel && o < sizeof comp; j++)
            o += (size_t)snprintf(comp + o, sizeof comp - o, "%s%s: %g", j ? ", " : "", s->el[j],
                                  s->cnt[j]);
        fprintf(f, "    %-12s %-26s composition {%s}", s->name,
                m->slotdoc[a] + strlen(s->name) + 10, comp);
        if (s->surf)
            fprintf(f, ", sites %g", s->sigma);
        if (s->charge != 0)
            fprintf(f, ", charge %g", s->charge);
        fprintf(f, "\n");
    }
    if (m->sites)
        fprintf(f,
                "  sites: site_density = %g; [(s)] = site_density - sum of sites x Gamma over "
                "the adsorbed species\n",
                params[m->p_site]);
    fprintf(f, "  reactions (rate of progress per %s and time; [X] is C, [X(s)] is Gamma):\n",
            m->kind == RDSPH_MODEL_BULK ? "volume" : "area");
    for (int j = 0; j < m->nrx; j++) {
        const mech_rx *rx = &m->rx[j];
        char l[400], r[400], law[600];
        side_text(m, rx->l, rx->nl, l, sizeof l);
        side_text(m, rx->r, rx->nr, r, sizeof r);
        fprintf(f, "    %2d. %s %s %s  (line %d)\n", j + 1, l, rx->rev ? "<=>" : "=>", r, rx->line);
        law_text(m, &rx->f, rx->l, rx->nl, law, sizeof law);
        fprintf(f, "        forward: %s", law);
        if (rx->f.param >= 0)
            fprintf(f, ",  %s = %g", m->pname[rx->f.param], params[rx->f.param]);
        fprintf(f, "\n");
        if (rx->rev) {
            law_text(m, &rx->b, rx->r, rx->nr, law, sizeof law);
            fprintf(f, "        reverse: %s", law);
            if (rx->b.param >= 0)
                fprintf(f, ",  %s = %g", m->pname[rx->b.param], params[rx->b.param]);
            fprintf(f, "\n");
        }
    }
    fprintf(f,
            "  conservation laws (from the compositions; sites are conserved by "
            "construction):%s\n",
            m->nlaws ? "" : " none");
    for (int l = 0; l < m->nlaws; l++) {
        fprintf(f, "    %-12s", m->lawname[l]);
        for (int a = 0; a < m->nsp; a++) {
            if (m->wc[l][a] != 0)
                fprintf(f, " %+g C_%s", m->wc[l][a], m->sp[a].name);
            if (m->wg[l][a] != 0 && m->kind != RDSPH_MODEL_BULK)
                fprintf(f, " %+g Gamma_%s", m->wg[l][a], m->sp[a].name);
        }
        fprintf(f, "  (%s)\n", m->lawdoc[l]);
    }
    int nr, nj;
    rdsph_mech_size(m, &nr, &nj);
    fprintf(f,
            "  evaluation: %d operations per particle for the rates, %d for the exact "
            "Jacobian (symbolic, shared subexpressions)\n",
            nr, nj);
}

/* ---- the C plugin ---- */

typedef struct emit_ctx {
    const rdsph_mech *m;
    char buf[8][96];
    int next;
    int v1, jac; /* the function being written */
} emit_ctx;

static const char *vname(void *u, int v)
{
    emit_ctx *x = u;
    char *b = x->buf[x->next++ & 7];
    const int i = x->m->vidx[v];
    switch (x->m->vkind[v]) {
    case V_PARAM:
        snprintf(b, 96, "p[%d]", i);
        break;
    case V_TIME:
        snprintf(b, 96, "env->t");
        break;
    case V_C:
        snprintf(b, 96, "C[rdsph_idx(%d, n, i)]", i);
        break;
    case V_G:
        snprintf(b, 96, "G[rdsph_idx(%d, n, i)]", i);
        break;
    default:
        snprintf(b, 96, "env->x[3 * i + %d]", i);
    }
    return b;
}

static const char *oname(void *u, int o)
{
    emit_ctx *x = u;
    const int ns = x->m->nsp;
    char *b = x->buf[x->next++ & 7];
    if (!x->jac) { /* J_0.. then R_0.. */
        if (o < ns)
            return x->v1 ? NULL : (snprintf(b, 96, "J[rdsph_idx(%d, n, i)]", o), b);
        snprintf(b, 96, "%s[rdsph_idx(%d, n, i)]", x->v1 ? "S" : "R", o - ns);
        return b;
    }
    static const char *const v2n[4] = {"dJdC", "dJdG", "dRdC", "dRdG"};
    static const char *const v1n[4] = {NULL, NULL, "dSdC", "dSdG"};
    const int h = o / (ns * ns), ab = o % (ns * ns);
    const char *arr = x->v1 ? v1n[h] : v2n[h];
    if (!arr)
        return NULL;
    snprintf(b, 96, "%s[rdsph_jidx(%d, %d, %d, n, i)]", arr, ab / ns, ab % ns, ns);
    return b;
}

static void emit_table(FILE *f, const char *name, const unsigned char *v, int rows, int cols)
{
    fprintf(f, "static const unsigned char %s[] = {", name);
    for (int i = 0; i < rows * cols; i++)
        fprintf(f, "%s%d%s", i % cols ? "" : "\n    ", v[i], i + 1 < rows * cols ? ", " : "");
    fprintf(f, "};\n");
}

static void emit_c_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++)
        if (*s == '"' || *s == '\\')
            fprintf(f, "\\%c", *s);
        else if ((unsigned char)*s < 32)
            fputc(' ', f);
        else
            fputc(*s, f);
    fputc('"', f);
}

static void emit_double(FILE *f, double v)
{
    if (v == HUGE_VAL)
        fprintf(f, "HUGE_VAL");
    else if (v == -HUGE_VAL)
        fprintf(f, "-HUGE_VAL");
    else
        fprintf(f, "%.17g", v);
}

static void emit_body(const rdsph_mech *m, FILE *f, const rdsph_sym_tape *t, int jac)
{
    emit_ctx x = {m, {{0}}, 0, m->v1, jac};
    fprintf(f, "    (void)p;\n");
    rdsph_sym_tape_emit(t, f, 0, "    ", vname, oname, &x);
    fprintf(f, "    for (size_t i = 0; i < n; i++) {\n");
    rdsph_sym_tape_emit(t, f, 1, "        ", vname, oname, &x);
    fprintf(f, "    }\n    return 0;\n}\n\n");
}

/* the slots', parameters', coupling and conservation laws' tables */
static void emit_tables(const rdsph_mech *m, FILE *f)
{
    const int ns = m->nsp, bulk = m->kind == RDSPH_MODEL_BULK;
    fprintf(f, "static const rdsph_model_slot slots[] = {\n");
    for (int a = 0; a < ns; a++) {
        fprintf(f, "    {");
        emit_c_string(f, m->slotname[a]);
        fprintf(f, ", %uu, ", m->v1 ? m->slots[a].reads : 0u);
        emit_c_string(f, m->slotdoc[a]);
        fprintf(f, "},\n");
    }
    fprintf(f, "};\nstatic const rdsph_model_param params[] = {\n");
    for (int k = 0; k < m->np; k++) {
        const rdsph_model_param *q = &m->par[k];
        fprintf(f, "    {");
        emit_c_string(f, q->name);
        fprintf(f, ", ");
        emit_c_string(f, q->unit);
        fprintf(f, ", ");
        emit_double(f, q->def);
        fprintf(f, ", 0, ");
        emit_double(f, q->min);
        fprintf(f, ", ");
        emit_double(f, q->max);
        fprintf(f, ", ");
        emit_c_string(f, q->doc);
        fprintf(f, "},\n");
    }
    if (!m->np)
        fprintf(f, "    {\"unused\", \"-\", 0, 0, 0, 0, \"no parameters\"},\n");
    fprintf(f, "};\n");
    if (m->v1)
        emit_table(f, "coupling", m->cr, ns, 2 * ns);
    else {
        fprintf(f, "static const unsigned char roles[] = {");
        for (int a = 0; a < ns; a++)
            fprintf(f, "%d%s", m->roles[a], a + 1 < ns ? ", " : "");
        fprintf(f, "};\n");
        if (!bulk)
            emit_table(f, "coupling_j", m->cj, ns, 2 * ns);
        emit_table(f, "coupling_r", m->cr, ns, 2 * ns);
        for (int l = 0; l < m->nlaws; l++) {
            fprintf(f, "static const double wc%d[] = {", l);
            for (int a = 0; a < ns; a++)
                fprintf(f, "%.17g%s", m->wc[l][a], a + 1 < ns ? ", " : "");
            if (!bulk) { /* a bulk model's laws weigh C alone */
                fprintf(f, "}, wg%d[] = {", l);
                for (int a = 0; a < ns; a++)
                    fprintf(f, "%.17g%s", m->wg[l][a], a + 1 < ns ? ", " : "");
            }
            fprintf(f, "};\n");
        }
        if (m->nlaws) {
            fprintf(f, "static const rdsph_model_law laws[] = {\n");
            for (int l = 0; l < m->nlaws; l++) {
                fprintf(f, "    {\"%s\", wc%d, ", m->lawname[l], l);
                if (bulk)
                    fprintf(f, "NULL, ");
                else
                    fprintf(f, "wg%d, ", l);
                emit_c_string(f, m->lawdoc[l]);
                fprintf(f, "},\n");
            }
            fprintf(f, "};\n");
        }
    }
}

/* the state domain the battery draws from and the model's descriptor */
static void emit_descriptor(const rdsph_mech *m, const char *name, FILE *f)
{
    const int ns = m->nsp, bulk = m->kind == RDSPH_MODEL_BULK;
    /* full coverage at most */
    int nsurf = 0;
    for (int a = 0; a < ns; a++)
        nsurf += m->sp[a].surf;
    fprintf(f, "static void domain(const double *p, int slot, double *cmax, double *gmax)\n{\n");
    if (m->p_site >= 0 && nsurf) {
        fprintf(f, "    static const double sites[] = {");
        for (int a = 0; a < ns; a++)
            fprintf(f, "%.17g%s", m->sp[a].sigma, a + 1 < ns ? ", " : "");
        fprintf(f, "};\n    *cmax = 2.0;\n    *gmax = p[%d] / (sites[slot] * %d);\n}\n\n",
                m->p_site, nsurf);
    } else
        fprintf(f, "    (void)p, (void)slot;\n    *cmax = 2.0;\n    *gmax = 1.0;\n}\n\n");
    fprintf(f,
            "static const rdsph_model model = {\n    .abi = RDSPH_MODEL_ABI,\n"
            "    .struct_size = sizeof(rdsph_model),\n    .name = \"%s\",\n"
            "    .version = \"1.0\",\n    .summary = ",
            name);
    emit_c_string(f, m->summary);
    fprintf(f,
            ",\n    .nslots = %d,\n    .slots = slots,\n    .nparams = %d,\n"
            "    .params = params,\n    .domain = domain,\n",
            ns, m->np);
    if (m->v1)
        fprintf(f, "    .coupling = coupling,\n    .source = source,\n    .jacobian = jacobian,\n");
    else {
        fprintf(f, "    .kind = %s,\n    .roles = roles,\n",
                bulk ? "RDSPH_MODEL_BULK" : "RDSPH_MODEL_WALL");
        if (!bulk)
            fprintf(f, "    .coupling_j = coupling_j,\n");
        fprintf(f, "    .coupling_r = coupling_r,\n    .rates = rates,\n"
                   "    .rates_jacobian = rates_jacobian,\n");
        if (m->nlaws)
            fprintf(f, "    .nlaws = %d,\n    .laws = laws,\n", m->nlaws);
        if (m->inputs)
            fprintf(f, "    .inputs = %s%s%s,\n",
                    m->inputs & RDSPH_INPUT_TIME ? "RDSPH_INPUT_TIME" : "",
                    m->inputs == (RDSPH_INPUT_TIME | RDSPH_INPUT_POSITION) ? " | " : "",
                    m->inputs & RDSPH_INPUT_POSITION ? "RDSPH_INPUT_POSITION" : "");
    }
}

int rdsph_mech_emit_c(const rdsph_mech *m, const char *name, FILE *f)
{
    fprintf(f, "/* %s.c — written by `rdsph new-plugin --from %s` from its mechanism:\n", name,
            m->where);
    for (int j = 0; j < m->nrx; j++)
        fprintf(f, " *   %s\n", m->rx[j].equation);
    fprintf(f, " * The rates and the exact Jacobian are the mechanism's operations in the "
               "mechanism's\n"
               " * order (rdsph's symbolic differentiation), so this plugin computes bitwise what "
               "the\n"
               " * mechanism computes; contraction into fused multiply-adds is off for that. */\n"
               "#if defined(__clang__)\n#pragma STDC FP_CONTRACT OFF\n"
               "#elif defined(__GNUC__)\n#pragma GCC optimize(\"fp-contract=off\")\n#endif\n"
               "#include <math.h>\n#include <stddef.h>\n#include <rdsph/model.h>\n\n");
    emit_tables(m, f);
    fprintf(f, "\n");
    if (m->v1) {
        fprintf(f, "static int source(const double *p, size_t n, const double *C, const double "
                   "*G, double *S)\n{\n    (void)C, (void)G;\n");
        emit_body(m, f, m->tr, 0);
        fprintf(f, "static int jacobian(const double *p, size_t n, const double *C, const "
                   "double *G, double *dSdC,\n                    double *dSdG)\n{\n"
                   "    (void)C, (void)G, (void)dSdC, (void)dSdG;\n");
        emit_body(m, f, m->tj, 1);
    } else {
        fprintf(f, "static int rates(const double *p, const rdsph_model_env *env, size_t n, "
                   "const double *C,\n                 const double *G, double *J, double *R)\n"
                   "{\n    (void)env, (void)C, (void)G, (void)J, (void)R;\n");
        emit_body(m, f, m->tr, 0);
        fprintf(f, "static int rates_jacobian(const double *p, const rdsph_model_env *env, "
                   "size_t n, const double *C,\n                          const double *G, double "
                   "*dJdC, double *dJdG, double *dRdC,\n                          double *dRdG)\n"
                   "{\n    (void)env, (void)C, (void)G, (void)dJdC, (void)dJdG, (void)dRdC, "
                   "(void)dRdG;\n");
        emit_body(m, f, m->tj, 1);
    }
    emit_descriptor(m, name, f);
    fprintf(f, "};\n\nRDSPH_MODEL_EXPORT(model)\n");
    return ferror(f) ? -1 : 0;
}
