/* species.c — the species section of a case file: diffusivities per
 * phase, initial bulk and surface values (numbers or expressions of
 * position), regions, bounds and surface diffusivities per interface. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"

/* A number, or an expression of position such as "1 + 0.5*cos(theta)". */
int rdsph_case_num_or_expr(rdsph_err *e, const rdsph_node *n, const char *what, double lo,
                           double *val, rdsph_expr **ex)
{
    char *end;
    if (n->kind == RDSPH_NODE_SCALAR && !n->quoted) {
        strtod(n->value, &end);
        if (end != n->value && *end == 0)
            return rdsph_num(e, n, what, lo, HUGE_VAL, 0, val);
    }
    if (n->kind != RDSPH_NODE_SCALAR)
        return rdsph_num(e, n, what, lo, HUGE_VAL, 0, val);
    char msg[200];
    rdsph_expr *x = rdsph_expr_parse(n->value, msg, sizeof msg);
    if (!x) {
        const int l = (int)strlen(n->value);
        return rdsph_at(e, n,
                        "%s must be a number or an expression of x, y, z, r, theta, phi; "
                        "'%.60s%s': %s",
                        what, n->value, l > 60 ? "..." : "", msg);
    }
    rdsph_expr_free(*ex);
    *ex = x;
    return 0;
}

/* number, or {phase: number, ..., regions: [{region: SHAPE, value: number}]} */
static int parse_initial(rdsph_case *c, rdsph_err *e, rdsph_node *n, rdsph_species *s)
{
    if (n->kind == RDSPH_NODE_SCALAR) {
        double v = 0;
        TRY(rdsph_case_num_or_expr(e, n, "'initial'", -HUGE_VAL, &v, &s->C0expr));
        for (int p = 0; p < c->nph; p++)
            s->C0[p] = v;
        return 0;
    }
    TRY(rdsph_want(e, n, RDSPH_NODE_MAP, "'initial' (a number or {PHASE: C, regions: [...]})"));
    for (int i = 0; i < n->n; i++) {
        if (strcmp(n->keys[i], "regions") == 0) {
            rdsph_node *r = n->kids[i];
            TRY(rdsph_want(e, r, RDSPH_NODE_SEQ, "'regions'"));
            s->reg = calloc((size_t)r->n + 1, sizeof *s->reg);
            s->regval = calloc((size_t)r->n + 1, sizeof *s->regval);
            if (!s->reg || !s->regval)
                return rdsph_err_set(e, RDSPH_ENOMEM, "out of memory");
            for (int j = 0; j < r->n; j++) {
                static const char *const rk[] = {"region", "value"};
                TRY(rdsph_want(e, r->kids[j], RDSPH_NODE_MAP, "a region entry"));
                TRY(rdsph_keys_allowed(e, r->kids[j], "a region entry", rk, 2));
                rdsph_node *sh = rdsph_node_get(r->kids[j], "region");
                rdsph_node *val = rdsph_node_get(r->kids[j], "value");
                if (!sh || !val)
                    return rdsph_at(e, r->kids[j], "a region entry needs 'region' and 'value'");
                s->nreg = j + 1;
                TRY(rdsph_case_parse_shape(c, e, sh, &s->reg[j], NULL));
                TRY(rdsph_num(e, val, "region 'value'", -HUGE_VAL, HUGE_VAL, 0, &s->regval[j]));
            }
            continue;
        }
        int p = 0;
        TRY(rdsph_case_lookup(e, n, "phase", n->keys[i], c->phase, c->nph, &p)
                ? rdsph_at_key(e, n, i,
                               "'initial': unknown phase '%s'; use a phase name or 'regions'",
                               n->keys[i])
                : 0);
        TRY(rdsph_num(e, n->kids[i], "initial concentration", -HUGE_VAL, HUGE_VAL, 0, &s->C0[p]));
    }
    return 0;
}

/* number (every interface) or {INTERFACE: number}; interfaces parsed later,
 * so this resolves names against the interface nodes. */
static int per_interface(rdsph_case *c, rdsph_err *e, rdsph_node *n, const char *what, double lo,
                         double *out, rdsph_expr **ex)
{
    if (n->kind == RDSPH_NODE_SCALAR) {
        double v = 0;
        rdsph_expr *x = NULL;
        TRY(ex ? rdsph_case_num_or_expr(e, n, what, lo, &v, &x)
               : rdsph_num(e, n, what, lo, HUGE_VAL, 0, &v));
        for (int k = 0; k < RDSPH_MAXIF; k++) {
            out[k] = v;
            if (x) {
                char msg[8];
                rdsph_expr_free(ex[k]);
                ex[k] = rdsph_expr_parse(n->value, msg, sizeof msg);
            }
        }
        rdsph_expr_free(x);
        return 0;
    }
    TRY(rdsph_want(e, n, RDSPH_NODE_MAP, what));
    char names[RDSPH_MAXIF][RDSPH_NAMELEN];
    for (int k = 0; k < c->nif; k++)
        strcpy(names[k], c->ifc[k].name);
    for (int i = 0; i < n->n; i++) {
        int k = 0;
        rdsph_err tmp;
        if (rdsph_case_lookup(&tmp, n, "interface", n->keys[i], names, c->nif, &k)) {
            return rdsph_at_key(e, n, i, "%s: %s", what, tmp.message);
        }
        if (ex)
            TRY(rdsph_case_num_or_expr(e, n->kids[i], what, lo, &out[k], &ex[k]));
        else
            TRY(rdsph_num(e, n->kids[i], what, lo, HUGE_VAL, 0, &out[k]));
    }
    return 0;
}

int rdsph_case_parse_species(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    static const char *const keys[] = {"name",
                                       "diffusivity",
                                       "initial",
                                       "initial_surface",
                                       "surface_diffusivity",
                                       "allow_negative",
                                       "min_concentration",
                                       "surface_only"};
    TRY(rdsph_want(e, n, RDSPH_NODE_SEQ, "'species'"));
    if (n->n < 1 || n->n > RDSPH_MAXSP)
        return rdsph_at(e, n, "'species' must list 1 to %d species, got %d", RDSPH_MAXSP, n->n);
    for (int i = 0; i < n->n; i++) {
        rdsph_node *s = n->kids[i];
        rdsph_species *sp = &c->sp[i];
        TRY(rdsph_want(e, s, RDSPH_NODE_MAP, "a species entry"));
        TRY(rdsph_keys_allowed(e, s, "a species entry", keys, N_(keys)));
        rdsph_node *v = rdsph_node_get(s, "name");
        if (!v)
            return rdsph_at(e, s, "a species entry needs 'name'");
        TRY(rdsph_name(e, v, "species name", sp->name));
        for (int j = 0; j < i; j++)
            if (!strcmp(c->sp[j].name, sp->name))
                return rdsph_at(e, v, "species '%s' defined twice", sp->name);
        c->nsp = i + 1;
        sp->cmin = NAN; /* relative: -RDSPH_ROUNDOFF times the scale (sim.c) */
        v = rdsph_node_get(s, "surface_only");
        if (v) {
            TRY(rdsph_bool(e, v, "'surface_only'", &sp->surface_only));
            static const char *const bulk_keys[] = {"diffusivity", "initial", "allow_negative",
                                                    "min_concentration"};
            for (int k = 0; k < 4 && sp->surface_only; k++) {
                rdsph_node *d = rdsph_node_get(s, bulk_keys[k]);
                if (d)
                    return rdsph_at(e, d,
                                    "species '%s' is surface_only: it has no bulk, so no '%s' "
                                    "(its surface values are 'initial_surface' and "
                                    "'surface_diffusivity')",
                                    sp->name, bulk_keys[k]);
            }
        }
        v = rdsph_node_get(s, "diffusivity");
        if (sp->surface_only)
            continue;
        if (!v)
            return rdsph_at(e, s,
                            "species '%s' needs 'diffusivity' ({PHASE: D}; phases not listed "
                            "are insoluble), or 'surface_only: true' for a species that lives "
                            "on interfaces alone",
                            sp->name);
        if (v->kind == RDSPH_NODE_SCALAR) {
            double d;
            TRY(rdsph_num(e, v, "'diffusivity'", 0, HUGE_VAL, 0, &d));
            for (int p = 0; p < c->nph; p++)
                sp->D[p] = d, sp->soluble[p] = 1;
        } else {
            TRY(rdsph_want(e, v, RDSPH_NODE_MAP, "'diffusivity' ({PHASE: D})"));
            for (int j = 0; j < v->n; j++) {
                int p = 0;
                rdsph_err tmp;
                if (rdsph_case_lookup(&tmp, v, "phase", v->keys[j], c->phase, c->nph, &p)) {
                    return rdsph_at_key(e, v, j, "'diffusivity': %s", tmp.message);
                }
                if (v->kids[j]->kind == RDSPH_NODE_SCALAR && v->kids[j]->value[0] == '-')
                    return rdsph_at(e, v->kids[j],
                                    "negative diffusivity %s for species '%s' in phase '%s': a "
                                    "diffusivity must be >= 0 (leave the phase out to make the "
                                    "species insoluble there)",
                                    v->kids[j]->value, sp->name, v->keys[j]);
                TRY(rdsph_num(e, v->kids[j], "diffusivity", 0, HUGE_VAL, 0, &sp->D[p]));
                sp->soluble[p] = 1;
            }
        }
        if ((v = rdsph_node_get(s, "initial"))) {
            TRY(parse_initial(c, e, v, sp));
            free(sp->C0file);
            sp->C0file = rdsph_strdup(v->file);
            sp->C0line = v->line, sp->C0col = v->col;
        }
        for (int p = 0; p < c->nph; p++)
            if (!sp->soluble[p])
                sp->C0[p] = 0;
        int neg = 0;
        if ((v = rdsph_node_get(s, "allow_negative"))) {
            TRY(rdsph_bool(e, v, "'allow_negative'", &neg));
            if (neg)
                sp->cmin = -HUGE_VAL;
        }
        if ((v = rdsph_node_get(s, "min_concentration")))
            TRY(rdsph_num(e, v, "'min_concentration'", -HUGE_VAL, 0, 0, &sp->cmin));
    }
    return 0;
}

/* surface keys of species need the interfaces: a second pass */
int rdsph_case_parse_species_surface(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    for (int i = 0; i < n->n; i++) {
        rdsph_node *v;
        if ((v = rdsph_node_get(n->kids[i], "surface_diffusivity")))
            TRY(per_interface(c, e, v, "'surface_diffusivity'", 0, c->sp[i].Ds, NULL));
        if ((v = rdsph_node_get(n->kids[i], "initial_surface"))) {
            TRY(per_interface(c, e, v, "'initial_surface'", -HUGE_VAL, c->sp[i].G0,
                              c->sp[i].G0expr));
            free(c->sp[i].G0file);
            c->sp[i].G0file = rdsph_strdup(v->file);
            c->sp[i].G0line = v->line, c->sp[i].G0col = v->col;
        }
    }
    return 0;
}
