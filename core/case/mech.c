/* mech.c — a mechanism's text: its species (the case's, with compositions
 * and site sizes), its reactions' equations and rates, checked for balance
 * (elements, sites, charge) with errors at the line and column of the
 * offending term; then the model (mech_model.c) as a plugin. */
#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mech_impl.h"

#define GAS_R 8.314462618 /* J/(mol K) */

int rdsph_mech_at(rdsph_err *e, const rdsph_node *n, int off, const char *fmt, ...)
{
    char msg[RDSPH_ERRLEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    /* a quoted scalar's text starts one column after its quote */
    const int col = n->col + (n->quoted ? 1 : 0) + off;
    return rdsph_err_at(e, RDSPH_EINPUT, n->file, n->line, col, "%s", msg);
}

/* The mechanism's species of case species name, added if new; -1 when
 * the case has no such species (or the mechanism has too many). */
static int species_of(rdsph_mech *m, const rdsph_case *c, const char *name)
{
    for (int a = 0; a < m->nsp; a++)
        if (!strcmp(m->sp[a].name, name))
            return a;
    int k = -1;
    for (int i = 0; i < c->nsp; i++)
        if (!strcmp(c->sp[i].name, name))
            k = i;
    if (k < 0 || m->nsp >= MECH_NS)
        return -1;
    mech_sp *s = &m->sp[m->nsp];
    memset(s, 0, sizeof *s);
    snprintf(s->name, sizeof s->name, "%s", name);
    s->species = k;
    s->sigma = 1.0;
    s->nel = 1; /* its own element unless a composition is given */
    snprintf(s->el[0], sizeof s->el[0], "%s", name);
    s->cnt[0] = 1.0;
    return m->nsp++;
}

static int unknown_species(rdsph_err *e, const rdsph_case *c, const rdsph_node *n, int off,
                           const char *name, int full)
{
    if (full)
        return rdsph_mech_at(e, n, off, "a mechanism takes at most %d species", MECH_NS);
    char list[1024] = "";
    for (int i = 0; i < c->nsp; i++)
        snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", i ? ", " : "",
                 c->sp[i].name);
    return rdsph_mech_at(e, n, off,
                         "unknown species '%s': a mechanism's species are the case's (%s); "
                         "write 'X' for X in the bulk, 'X(s)' for X adsorbed, '(s)' for an "
                         "empty site",
                         name, list);
}

/* One side of an equation, text[lo, hi). */
static int parse_side(rdsph_mech *m, const rdsph_case *c, rdsph_err *e, const rdsph_node *n, int lo,
                      int hi, mech_term *t, int *nt)
{
    const char *s = n->value;
    int p = lo;
    *nt = 0;
    for (;;) {
        while (p < hi && isspace((unsigned char)s[p]))
            p++;
        const int start = p;
        double nu = 1.0;
        if (p < hi && (isdigit((unsigned char)s[p]) || s[p] == '.')) {
            char *end;
            nu = strtod(s + p, &end);
            p = (int)(end - s);
            if (!(nu > 0) || !isfinite(nu))
                return rdsph_mech_at(e, n, start, "a stoichiometric coefficient must be > 0");
            while (p < hi && isspace((unsigned char)s[p]))
                p++;
        }
        const int at = p;
        int form = F_GAS, sp = -1;
        if (p + 3 <= hi && !strncmp(s + p, "(s)", 3))
            form = F_SITE, p += 3;
        else {
            char name[RDSPH_NAMELEN];
            int k = 0;
            while (p < hi && (isalnum((unsigned char)s[p]) || s[p] == '_' || s[p] == '-') &&
                   k < RDSPH_NAMELEN - 1)
                name[k++] = s[p++];
            name[k] = 0;
            if (!k && p < hi)
                return rdsph_mech_at(e, n, at,
                                     "expected a species ('X', 'X(s)' or '(s)'), got '%c'", s[p]);
            if (!k)
                return rdsph_mech_at(e, n, at, "expected a species ('X', 'X(s)' or '(s)')");
            if (p + 3 <= hi && !strncmp(s + p, "(s)", 3))
                form = F_SURF, p += 3;
            sp = species_of(m, c, name);
            if (sp < 0)
                return unknown_species(e, c, n, at, name, m->nsp >= MECH_NS);
            if (form == F_SURF)
                m->sp[sp].surf = 1;
            else
                m->sp[sp].gas = 1;
        }
        if (form != F_GAS)
            m->sites = 1;
        /* the same species twice on a side adds up */
        int q = 0;
        while (q < *nt && !(t[q].sp == sp && t[q].form == form))
            q++;
        if (q == *nt) {
            if (*nt >= MECH_MAXTERM)
                return rdsph_mech_at(e, n, start, "at most %d species on a side", MECH_MAXTERM);
            t[q] = (mech_term){sp, form, 0.0, 0.0, at};
            (*nt)++;
        }
        t[q].nu += nu;
        t[q].order = t[q].nu;
        if (!isfinite(t[q].nu))
            return rdsph_mech_at(e, n, start, "a stoichiometric coefficient out of range");
        while (p < hi && isspace((unsigned char)s[p]))
            p++;
        if (p >= hi)
            return 0;
        if (s[p] != '+')
            return rdsph_mech_at(e, n, p, "expected '+' or the end of the side, got '%c'", s[p]);
        p++;
    }
}

static int parse_equation(rdsph_mech *m, const rdsph_case *c, rdsph_err *e, const rdsph_node *n,
                          mech_rx *rx)
{
    if (n->kind != RDSPH_NODE_SCALAR)
        return rdsph_at(e, n, "'equation' must be text such as \"A + (s) <=> A(s)\"");
    const char *s = n->value, *arrow = strstr(s, "<=>");
    int alen = 3;
    rx->rev = 1;
    if (!arrow && (arrow = strstr(s, "=>")))
        alen = 2, rx->rev = 0;
    if (!arrow && (arrow = strchr(s, '=')))
        alen = 1;
    if (!arrow)
        return rdsph_mech_at(e, n, 0,
                             "equation '%s' has no arrow: write '=>' (irreversible) or '<=>' "
                             "(reversible)",
                             s);
    const int a = (int)(arrow - s), len = (int)strlen(s);
    if (strstr(arrow + alen, "=>") || strchr(arrow + alen, '='))
        return rdsph_mech_at(e, n, a, "equation '%s' has more than one arrow", s);
    TRY(parse_side(m, c, e, n, 0, a, rx->l, &rx->nl));
    TRY(parse_side(m, c, e, n, a + alen, len, rx->r, &rx->nr));
    rx->equation = strdup(s);
    return rx->equation ? 0 : rdsph_at(e, n, "out of memory");
}

/* Activation energy in J/mol from a number (in unit) or "VALUE UNIT". */
static int parse_ea(rdsph_err *e, const rdsph_node *n, const char *unit, double *out)
{
    static const char *const names[] = {"J/mol", "kJ/mol", "cal/mol", "kcal/mol", "eV", "K"};
    static const double scale[] = {1.0, 1e3, 4.184, 4184.0, 96485.33212, GAS_R};
    if (n->kind != RDSPH_NODE_SCALAR)
        return rdsph_at(e, n, "'Ea' must be a number or \"VALUE UNIT\"");
    char *end;
    const double v = strtod(n->value, &end);
    if (end == n->value || !isfinite(v))
        return rdsph_at(e, n, "'Ea' = '%s' is not a number", n->value);
    while (isspace((unsigned char)*end))
        end++;
    const char *u = *end ? end : unit;
    for (int i = 0; i < 6; i++)
        if (!strcmp(u, names[i])) {
            *out = v * scale[i];
            return 0;
        }
    return rdsph_at(e, n,
                    "activation energy unit '%s' is not one of J/mol, kJ/mol, cal/mol, "
                    "kcal/mol, eV, K",
                    u);
}

static int parse_rate(rdsph_mech *m, const rdsph_case *c, rdsph_err *e, const rdsph_node *n,
                      const char *eaunit, mech_rate *r)
{
    static const char *const keys[] = {"k", "A", "b", "Ea", "expression"};
    TRY(rdsph_want(e, n, RDSPH_NODE_MAP, "a rate ({k: VALUE}, {A, b, Ea} or {expression: TEXT})"));
    TRY(rdsph_keys_allowed(e, n, "a rate", keys, N_(keys)));
    r->at = n;
    r->param = -1;
    const rdsph_node *k = rdsph_node_get((rdsph_node *)n, "k");
    const rdsph_node *A = rdsph_node_get((rdsph_node *)n, "A");
    const rdsph_node *x = rdsph_node_get((rdsph_node *)n, "expression");
    if (!!k + !!A + !!x != 1)
        return rdsph_at(e, n,
                        "a rate needs exactly one of 'k' (a constant), 'A' (with 'b', 'Ea': "
                        "Arrhenius) or 'expression'");
    if ((rdsph_node_get((rdsph_node *)n, "b") || rdsph_node_get((rdsph_node *)n, "Ea")) && !A)
        return rdsph_at(e, n, "'b' and 'Ea' belong to an Arrhenius rate: give 'A' too");
    if (k) {
        r->kind = RATE_K;
        if (k->kind == RDSPH_NODE_SCALAR && rdsph_mech_has_unit(k->value)) {
            r->unit = k; /* converted once the orders are known */
            return 0;
        }
        return rdsph_num(e, k, "rate constant 'k'", 0, HUGE_VAL, 0, &r->k);
    }
    if (x) {
        r->kind = RATE_EXPR;
        TRY(rdsph_want(e, x, RDSPH_NODE_SCALAR, "'expression'"));
        r->expr = strdup(x->value);
        r->at = x;
        return r->expr ? 0 : rdsph_at(e, x, "out of memory");
    }
    r->kind = RATE_ARRHENIUS;
    if (A->kind == RDSPH_NODE_SCALAR && rdsph_mech_has_unit(A->value))
        r->unit = A, r->A = 1; /* scaled once the orders are known */
    else
        TRY(rdsph_num(e, A, "pre-exponential factor 'A'", 0, HUGE_VAL, 0, &r->A));
    const rdsph_node *b = rdsph_node_get((rdsph_node *)n, "b");
    const rdsph_node *Ea = rdsph_node_get((rdsph_node *)n, "Ea");
    r->b = r->Ea = 0;
    if (b)
        TRY(rdsph_num(e, b, "temperature exponent 'b'", -20, 20, 0, &r->b));
    if (Ea)
        TRY(parse_ea(e, Ea, eaunit, &r->Ea));
    if ((r->b != 0 || r->Ea != 0) && !isfinite(c->temperature))
        return rdsph_at(e, n,
                        "this Arrhenius rate depends on temperature: give the case's "
                        "'temperature: T' (kelvin) at the top level");
    const double T = isfinite(c->temperature) ? c->temperature : 1.0;
    r->k = r->A * (r->b != 0 ? pow(T, r->b) : 1.0) * exp(-r->Ea / (GAS_R * T));
    if (!isfinite(r->k))
        return rdsph_at(e, n, "this Arrhenius rate is %g at T = %g K: not a finite number", r->k,
                        T);
    (void)m;
    return 0;
}

/* The species list: names, or {name, composition, sites, charge}. */
static int parse_species(rdsph_mech *m, const rdsph_case *c, rdsph_err *e, const rdsph_node *n)
{
    static const char *const keys[] = {"name", "composition", "sites", "charge"};
    TRY(rdsph_want(e, n, RDSPH_NODE_SEQ, "the mechanism's 'species' (a list)"));
    for (int i = 0; i < n->n; i++) {
        const rdsph_node *it = n->kids[i], *nm = it;
        if (it->kind == RDSPH_NODE_MAP) {
            TRY(rdsph_keys_allowed(e, it, "a mechanism species", keys, N_(keys)));
            nm = rdsph_node_get((rdsph_node *)it, "name");
            if (!nm)
                return rdsph_at(e, it, "a mechanism species needs 'name' (a species of the case)");
        }
        TRY(rdsph_want(e, nm, RDSPH_NODE_SCALAR, "a species name"));
        const int a = species_of(m, c, nm->value);
        if (a < 0)
            return unknown_species(e, c, nm, 0, nm->value, m->nsp >= MECH_NS);
        mech_sp *s = &m->sp[a];
        if (s->declared)
            return rdsph_at(e, nm, "species '%s' is listed twice", s->name);
        s->declared = 1;
        if (it->kind != RDSPH_NODE_MAP)
            continue;
        const rdsph_node *v;
        if ((v = rdsph_node_get((rdsph_node *)it, "sites")))
            TRY(rdsph_num(e, v, "'sites' (sites an adsorbed molecule takes)", 0, 64, 1, &s->sigma));
        if ((v = rdsph_node_get((rdsph_node *)it, "charge")))
            TRY(rdsph_num(e, v, "'charge'", -64, 64, 0, &s->charge));
        if ((v = rdsph_node_get((rdsph_node *)it, "composition"))) {
            TRY(rdsph_want(e, v, RDSPH_NODE_MAP, "'composition' ({ELEMENT: COUNT})"));
            if (v->n > MECH_MAXEL || v->n == 0)
                return rdsph_at(e, v, "a composition has 1 to %d elements", MECH_MAXEL);
            s->nel = v->n;
            for (int j = 0; j < v->n; j++) {
                snprintf(s->el[j], sizeof s->el[j], "%s", v->keys[j]);
                TRY(rdsph_num(e, v->kids[j], "an element count", 0, 1e6, 0, &s->cnt[j]));
            }
        }
    }
    return 0;
}

static double count_of(const mech_sp *s, const char *el)
{
    for (int j = 0; j < s->nel; j++)
        if (!strcmp(s->el[j], el))
            return s->cnt[j];
    return 0;
}

/* Elements, sites and charge balance in reaction rx. */
static int check_balance(const rdsph_mech *m, rdsph_err *e, const mech_rx *rx)
{
    const rdsph_node *n = rx->at;
    double sl = 0, sr = 0, ql = 0, qr = 0;
    for (int q = 0; q < rx->nl; q++) {
        const mech_term *t = &rx->l[q];
        sl += t->nu * (t->form == F_SITE ? 1.0 : t->form == F_SURF ? m->sp[t->sp].sigma : 0.0);
        ql += t->sp >= 0 ? t->nu * m->sp[t->sp].charge : 0.0;
    }
    for (int q = 0; q < rx->nr; q++) {
        const mech_term *t = &rx->r[q];
        sr += t->nu * (t->form == F_SITE ? 1.0 : t->form == F_SURF ? m->sp[t->sp].sigma : 0.0);
        qr += t->sp >= 0 ? t->nu * m->sp[t->sp].charge : 0.0;
    }
    if (fabs(sl - sr) > 1e-12 * (1 + sl + sr))
        return rdsph_mech_at(e, n, 0,
                             "reaction '%s' does not balance sites: %g on the left, %g on the "
                             "right (an adsorbed species takes its 'sites', 1 by default; "
                             "'(s)' is one empty site)",
                             rx->equation, sl, sr);
    if (fabs(ql - qr) > 1e-12 * (1 + fabs(ql) + fabs(qr)))
        return rdsph_mech_at(e, n, 0,
                             "reaction '%s' does not balance charge: %g on the left, %g on the "
                             "right",
                             rx->equation, ql, qr);
    for (int a = 0; a < m->nsp; a++)
        for (int j = 0; j < m->sp[a].nel; j++) {
            const char *el = m->sp[a].el[j];
            double l = 0, r = 0;
            for (int q = 0; q < rx->nl; q++)
                l += rx->l[q].sp >= 0 ? rx->l[q].nu * count_of(&m->sp[rx->l[q].sp], el) : 0;
            for (int q = 0; q < rx->nr; q++)
                r += rx->r[q].sp >= 0 ? rx->r[q].nu * count_of(&m->sp[rx->r[q].sp], el) : 0;
            if (fabs(l - r) > 1e-12 * (1 + l + r))
                return rdsph_mech_at(
                    e, n, 0,
                    "reaction '%s' does not balance element '%s': %g on the left, %g on the "
                    "right; every species is its own element unless the mechanism's species "
                    "list gives its composition, e.g. species: [{name: P, composition: {A: 1, "
                    "B: 1}}]",
                    rx->equation, el, l, r);
        }
    return 0;
}

/* orders: {TERM: ORDER} for the forward rate's reactants. */
static int parse_orders(rdsph_mech *m, rdsph_err *e, const rdsph_node *n, mech_rx *rx)
{
    TRY(rdsph_want(e, n, RDSPH_NODE_MAP, "'orders' ({SPECIES: ORDER})"));
    for (int j = 0; j < n->n; j++) {
        int hit = -1;
        for (int q = 0; q < rx->nl; q++) {
            char buf[RDSPH_NAMELEN + 8];
            const mech_term *t = &rx->l[q];
            snprintf(buf, sizeof buf, "%s%s", t->sp >= 0 ? m->sp[t->sp].name : "",
                     t->form == F_GAS ? "" : "(s)");
            if (!strcmp(buf, n->keys[j]))
                hit = q;
        }
        if (hit < 0)
            return rdsph_at_key(e, n, j,
                                "'%s' is not a reactant of '%s': orders apply to the forward "
                                "rate's reactants, written as in the equation ('A', 'A(s)', '(s)')",
                                n->keys[j], rx->equation);
        TRY(rdsph_num(e, n->kids[j], "a reaction order", 0, 64, 0, &rx->l[hit].order));
    }
    return 0;
}

static int add_param(rdsph_mech *m, rdsph_err *e, const rdsph_node *at, const char *name,
                     double def, double lo, const char *unit, const char *doc)
{
    if (m->np >= RDSPH_MODEL_MAX_PARAMS)
        return rdsph_at(e, at, "a mechanism has at most %d parameters (rate constants included)",
                        RDSPH_MODEL_MAX_PARAMS);
    for (int k = 0; k < m->np; k++)
        if (!strcmp(m->pname[k], name))
            return rdsph_at(e, at, "parameter '%s' is defined twice in the mechanism", name);
    static const char *const reserved[] = {"t", "x", "y", "z", "pi", "theta_s"};
    for (int k = 0; k < 6; k++)
        if (!strcmp(name, reserved[k]))
            return rdsph_at(e, at,
                            "'%s' names a variable of rate expressions (t, x, y, z, pi, "
                            "theta_s): give the parameter or reaction another name",
                            name);
    if (!strncmp(name, "C_", 2) || !strncmp(name, "G_", 2) || !strncmp(name, "theta_", 6))
        return rdsph_at(e, at,
                        "'%s' looks like a species variable (C_X, G_X, theta_X): give the "
                        "parameter or reaction another name",
                        name);
    if (strlen(name) >= RDSPH_NAMELEN - 4)
        return rdsph_at(e, at, "name '%s' is longer than %d characters", name, RDSPH_NAMELEN - 5);
    const int k = m->np++;
    snprintf(m->pname[k], sizeof m->pname[k], "%s", name);
    snprintf(m->punit[k], sizeof m->punit[k], "%s", unit);
    snprintf(m->pdoc[k], sizeof m->pdoc[k], "%s", doc);
    m->par[k] = (rdsph_model_param){m->pname[k], m->punit[k], def, 0, lo, HUGE_VAL, m->pdoc[k]};
    return 0;
}

/* The model's parameters: site_density, the user's, each rate constant. */
static int make_params(rdsph_mech *m, rdsph_err *e, const rdsph_node *mn, double site)
{
    if (m->sites) {
        m->p_site = m->np;
        TRY(add_param(m, e, mn, "site_density", site, 0, "mass/area",
                      "the sites' surface concentration (Gamma of a full monolayer)"));
    }
    const rdsph_node *pr = rdsph_node_get((rdsph_node *)mn, "parameters");
    if (pr) {
        TRY(rdsph_want(e, pr, RDSPH_NODE_MAP, "the mechanism's 'parameters' ({NAME: VALUE})"));
        for (int j = 0; j < pr->n; j++) {
            double v;
            char nm[RDSPH_NAMELEN];
            if (!rdsph_name_valid(pr->keys[j], 0))
                return rdsph_at_key(e, pr, j,
                                    "parameter name '%s' is not a name (letters, digits, '_')",
                                    pr->keys[j]);
            snprintf(nm, sizeof nm, "%s", pr->keys[j]);
            TRY(rdsph_num(e, pr->kids[j], "a mechanism parameter", -HUGE_VAL, HUGE_VAL, 0, &v));
            TRY(add_param(m, e, pr->kids[j], nm, v, -HUGE_VAL, "-",
                          "a parameter of the mechanism's expressions"));
            m->nuser++;
        }
    }
    for (int j = 0; j < m->nrx; j++) {
        mech_rx *rx = &m->rx[j];
        for (int d = 0; d < 1 + rx->rev; d++) {
            mech_rate *r = d ? &rx->b : &rx->f;
            if (r->kind == RATE_EXPR)
                continue;
            char nm[RDSPH_NAMELEN + 8], doc[320];
            if (rx->id[0])
                snprintf(nm, sizeof nm, "%s%s", rx->id, d ? "_rev" : "");
            else
                snprintf(nm, sizeof nm, "k%d%s", j + 1, d ? "_rev" : "");
            if (r->kind == RATE_ARRHENIUS)
                snprintf(doc, sizeof doc,
                         "%s rate constant of %s (A = %g, b = %g, Ea = %g J/mol "
                         "at T = %g K)",
                         d ? "reverse" : "forward", rx->equation, r->A, r->b, r->Ea, m->T);
            else
                snprintf(doc, sizeof doc, "%s rate constant of %s", d ? "reverse" : "forward",
                         rx->equation);
            r->param = m->np;
            TRY(add_param(m, e, rx->idat ? rx->idat : r->at, nm, r->k, 0,
                          "rate/concentrations^order", doc));
        }
    }
    return 0;
}

static int parse_reaction(rdsph_mech *m, const rdsph_case *c, rdsph_err *e, const rdsph_node *it,
                          const char *eaunit, mech_rx *rx)
{
    static const char *const keys[] = {"equation", "rate",   "rate-constant",
                                       "reverse",  "orders", "id"};
    TRY(rdsph_want(e, it, RDSPH_NODE_MAP, "a reaction ({equation, rate, ...})"));
    TRY(rdsph_keys_allowed(e, it, "a reaction", keys, N_(keys)));
    const rdsph_node *eq = rdsph_node_get((rdsph_node *)it, "equation");
    if (!eq)
        return rdsph_at(e, it, "a reaction needs 'equation', e.g. \"A + (s) <=> A(s)\"");
    rx->at = eq;
    rx->line = eq->line;
    TRY(parse_equation(m, c, e, eq, rx));
    const rdsph_node *id = rdsph_node_get((rdsph_node *)it, "id");
    if (id) {
        TRY(rdsph_want(e, id, RDSPH_NODE_SCALAR, "'id'"));
        if (!rdsph_name_valid(id->value, 0))
            return rdsph_at(e, id, "reaction id '%s' is not a name (letters, digits, '_')",
                            id->value);
        snprintf(rx->id, sizeof rx->id, "%s", id->value);
        rx->idat = id;
    }
    const rdsph_node *rate = rdsph_node_get((rdsph_node *)it, "rate");
    const rdsph_node *rc = rdsph_node_get((rdsph_node *)it, "rate-constant");
    if (rate && rc)
        return rdsph_at(e, rc, "give 'rate' or 'rate-constant', not both");
    if (!rate && !(rate = rc))
        return rdsph_at(e, it,
                        "reaction '%s' needs 'rate' ({k: VALUE}, {A, b, Ea} or "
                        "{expression: TEXT})",
                        rx->equation);
    TRY(parse_rate(m, c, e, rate, eaunit, &rx->f));
    const rdsph_node *rev = rdsph_node_get((rdsph_node *)it, "reverse");
    if (rx->rev && !rev)
        return rdsph_at(e, it,
                        "reaction '%s' is reversible: give its 'reverse' rate ({k: VALUE}, {A, "
                        "b, Ea} or {expression}); rdsph takes no thermodynamic data to derive it "
                        "(or write '=>')",
                        rx->equation);
    if (!rx->rev && rev)
        return rdsph_at(e, rev,
                        "reaction '%s' is irreversible ('=>'): a 'reverse' rate needs "
                        "'<=>'",
                        rx->equation);
    if (rev)
        TRY(parse_rate(m, c, e, rev, eaunit, &rx->b));
    const rdsph_node *ord = rdsph_node_get((rdsph_node *)it, "orders");
    if (ord)
        TRY(parse_orders(m, e, ord, rx));
    TRY(rdsph_mech_rate_units(m, e, &rx->f, rx->l, rx->nl));
    if (rx->rev)
        TRY(rdsph_mech_rate_units(m, e, &rx->b, rx->r, rx->nr));
    return 0;
}

static void mech_free_parse(rdsph_mech *m)
{
    for (int j = 0; j < m->nrx; j++) {
        free(m->rx[j].equation);
        free(m->rx[j].f.expr);
        free(m->rx[j].b.expr);
    }
}

void rdsph_mech_free_ctx(void *ctx)
{
    rdsph_mech *m = ctx;
    if (!m)
        return;
    mech_free_parse(m);
    rdsph_sym_tape_free(m->tr);
    rdsph_sym_tape_free(m->tj);
    rdsph_sym_free(m->s);
    free(m);
}

static int parse_all(rdsph_mech *m, const rdsph_case *c, rdsph_err *e, const rdsph_node *mn,
                     const char *kind)
{
    static const char *const keys[] = {"species", "site_density", "parameters", "reactions",
                                       "units"};
    TRY(rdsph_want(e, mn, RDSPH_NODE_MAP, "'mechanism' ({species, site_density, reactions})"));
    TRY(rdsph_keys_allowed(e, mn, "a mechanism", keys, N_(keys)));
    const rdsph_node *v;
    char eaunit[32] = "J/mol";
    for (int i = 0; i < MD_N_DIMS; i++)
        m->cu[i] = 1;
    if ((v = rdsph_node_get((rdsph_node *)mn, "units"))) {
        TRY(rdsph_mech_units(m, e, v, eaunit, sizeof eaunit));
        const rdsph_node *u = rdsph_node_get((rdsph_node *)v, "activation-energy");
        if (u) { /* a unit parse_ea knows */
            double probe;
            char one[64];
            snprintf(one, sizeof one, "1 %s", u->value);
            rdsph_node tmp = *u;
            tmp.value = one;
            TRY(parse_ea(e, &tmp, "", &probe));
        }
    }
    if ((v = rdsph_node_get((rdsph_node *)mn, "species")))
        TRY(parse_species(m, c, e, v));
    const rdsph_node *rn = rdsph_node_get((rdsph_node *)mn, "reactions");
    if (!rn)
        return rdsph_at(e, mn, "a mechanism needs 'reactions' (a list of {equation, rate})");
    TRY(rdsph_want(e, rn, RDSPH_NODE_SEQ, "'reactions' (a list of {equation, rate})"));
    if (rn->n == 0 || rn->n > MECH_MAXRX)
        return rdsph_at(e, rn, "a mechanism has 1 to %d reactions, got %d", MECH_MAXRX, rn->n);
    for (int j = 0; j < rn->n; j++) {
        m->nrx = j + 1;
        TRY(parse_reaction(m, c, e, rn->kids[j], eaunit, &m->rx[j]));
        for (int q = 0; q < j; q++)
            if (m->rx[j].id[0] && !strcmp(m->rx[q].id, m->rx[j].id))
                return rdsph_at(e, rdsph_node_get(rn->kids[j], "id"),
                                "reaction id '%s' is used twice", m->rx[j].id);
    }
    for (int a = 0; a < m->nsp; a++)
        if (!m->sp[a].gas && !m->sp[a].surf)
            return rdsph_at(e, mn, "species '%s' is listed but appears in no equation",
                            m->sp[a].name);
    if (m->kind == RDSPH_MODEL_BULK && m->sites)
        return rdsph_at(e, rn,
                        "a %s's mechanism runs inside a phase: its equations take no "
                        "adsorbed species 'X(s)' and no sites '(s)'",
                        kind);
    double site = NAN;
    if ((v = rdsph_node_get((rdsph_node *)mn, "site_density"))) {
        if (!m->sites)
            return rdsph_at(e, v,
                            "'site_density' is given but no equation has adsorbed species "
                            "or sites");
        const mech_dim area = {{-2, 1, 0, 0}, 1};
        TRY(rdsph_mech_value(m, e, v, "'site_density' (quantity/area of a full monolayer)", &area,
                             &site));
        if (!(site > 0))
            return rdsph_at(e, v, "'site_density' must be > 0, got %g", site);
    } else if (m->sites)
        return rdsph_at(e, mn,
                        "this mechanism has adsorbed species or sites: give "
                        "'site_density' (Gamma of a full monolayer, mass/area)");
    for (int j = 0; j < m->nrx; j++)
        TRY(check_balance(m, e, &m->rx[j]));
    return make_params(m, e, mn, site);
}

int rdsph_mech_build(const rdsph_case *c, rdsph_err *e, const rdsph_node *mn, const char *kind,
                     const char *name, rdsph_plugin **out, int *slot_species, double *params)
{
    rdsph_mech *m = calloc(1, sizeof *m);
    rdsph_plugin *pl = calloc(1, sizeof *pl);
    if (!m || !pl) {
        free(m), free(pl);
        return rdsph_at(e, mn, "out of memory");
    }
    m->kind = strcmp(kind, "reaction") == 0 ? RDSPH_MODEL_BULK : RDSPH_MODEL_WALL;
    m->p_site = -1;
    m->T = c->temperature;
    m->node = mn;
    snprintf(m->where, sizeof m->where, "%s:%s", c->file ? c->file : "case", name);
    int rc = parse_all(m, c, e, mn, kind);
    if (!rc)
        rc = rdsph_mech_compile(m, e);
    if (rc) {
        rdsph_mech_free_ctx(m);
        free(pl);
        return rc;
    }
    pl->path = strdup(m->where);
    pl->v2 = 1;
    pl->ops = (rdsph_model_ops){m,
                                rdsph_mech_ops_rates,
                                rdsph_mech_ops_jacobian,
                                rdsph_mech_ops_domain,
                                rdsph_mech_free_ctx,
                                rdsph_mech_ops_source,
                                rdsph_mech_ops_jacobian1};
    rdsph_model *d = &pl->model;
    d->abi = RDSPH_MODEL_ABI;
    d->struct_size = sizeof *d;
    d->name = m->name;
    d->version = "(case file)";
    d->summary = m->summary;
    d->nslots = m->nsp;
    d->slots = m->slots;
    d->nparams = m->np;
    d->params = m->par;
    d->kind = m->kind;
    d->roles = m->roles;
    d->coupling_j = m->kind == RDSPH_MODEL_BULK ? NULL : m->cj;
    d->coupling_r = m->cr;
    d->nlaws = m->nlaws;
    d->laws = m->laws;
    d->inputs = m->inputs;
    if (m->v1) { /* S = J = R: the coupling is R's, each slot reads what a row uses */
        pl->v2 = 0;
        d->roles = NULL, d->coupling_j = d->coupling_r = NULL, d->nlaws = 0, d->laws = NULL;
        d->coupling = m->cr;
        const int ns = m->nsp;
        for (int b = 0; b < ns; b++)
            for (int a = 0; a < ns; a++)
                m->slots[b].reads |= (m->cr[a * 2 * ns + b] ? RDSPH_READS_C : 0u) |
                                     (m->cr[a * 2 * ns + ns + b] ? RDSPH_READS_G : 0u);
    }
    for (int a = 0; a < RDSPH_MODEL_MAX_SLOTS; a++)
        slot_species[a] = a < m->nsp ? m->sp[a].species : -1;
    for (int k = 0; k < m->np; k++)
        params[k] = m->par[k].def;
    *out = pl;
    return 0;
}

const rdsph_mech *rdsph_mech_of(const rdsph_plugin *pl)
{
    return pl && pl->ops.free == rdsph_mech_free_ctx ? pl->ops.ctx : NULL;
}

void rdsph_mech_term_text(const rdsph_mech *m, const mech_term *t, char *buf, size_t len)
{
    char coef[32] = "";
    if (t->nu != 1.0)
        snprintf(coef, sizeof coef, "%g ", t->nu);
    snprintf(buf, len, "%s%s%s", coef, t->sp >= 0 ? m->sp[t->sp].name : "",
             t->form == F_GAS ? "" : "(s)");
}

int rdsph_mech_slot_species(const rdsph_mech *m, int a)
{
    return m->sp[a].species;
}
