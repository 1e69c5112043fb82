/* case.c — the case-file schema (docs/case-format.md): validate a YAML
 * document into an rdsph_case.  This file holds the top level, the domain,
 * phases, geometry, reservoirs, time and output sections; shapes.c the
 * shapes, species.c the species, interfaces.c the interfaces and their
 * plugins, emit.c the effective case.  Every error leads with FILE:LINE:COL
 * of the offending node. */
#include "case.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../lattice/lattice.h"
#include "parse.h"

const char *const rdsph_case_face_names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};

int rdsph_case_species_index(const rdsph_case *c, const char *name)
{
    for (int s = 0; s < c->nsp; s++)
        if (strcmp(c->sp[s].name, name) == 0)
            return s;
    return -1;
}

int rdsph_case_phase_index(const rdsph_case *c, const char *name)
{
    for (int p = 0; p < c->nph; p++)
        if (strcmp(c->phase[p], name) == 0)
            return p;
    return -1;
}

/* A name that must be one of a list (phases, species...). */
int rdsph_case_lookup(rdsph_err *e, const rdsph_node *n, const char *what, const char *name,
                      char (*names)[RDSPH_NAMELEN], int count, int *out)
{
    *out = -1;
    for (int i = 0; i < count; i++)
        if (strcmp(names[i], name) == 0) {
            *out = i;
            return 0;
        }
    const char *ptr[RDSPH_MAXSP] = {0};
    for (int i = 0; i < count; i++)
        ptr[i] = names[i];
    char list[1024];
    rdsph_join(list, sizeof list, ptr, count);
    char hint[128];
    return rdsph_at(e, n, "unknown %s '%s'%s; defined: %s", what, name,
                    rdsph_did_you_mean(hint, sizeof hint, name, ptr, count), count ? list : "none");
}

int rdsph_case_phase_of(rdsph_case *c, rdsph_err *e, const rdsph_node *n, int *out)
{
    TRY(rdsph_want(e, n, RDSPH_NODE_SCALAR, "a phase"));
    return rdsph_case_lookup(e, n, "phase", n->value, c->phase, c->nph, out);
}

int rdsph_case_species_of(rdsph_case *c, rdsph_err *e, const rdsph_node *n, int *out)
{
    TRY(rdsph_want(e, n, RDSPH_NODE_SCALAR, "a species"));
    char names[RDSPH_MAXSP][RDSPH_NAMELEN];
    for (int s = 0; s < c->nsp; s++)
        strcpy(names[s], c->sp[s].name);
    return rdsph_case_lookup(e, n, "species", n->value, names, c->nsp, out);
}

/* --------------------------------------------------------------- sections */

static int parse_domain(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    static const char *const keys[] = {"min", "max", "boundaries", "walls"};
    TRY(rdsph_want(e, n, RDSPH_NODE_MAP, "'domain'"));
    TRY(rdsph_keys_allowed(e, n, "'domain'", keys, N_(keys)));
    rdsph_node *v = rdsph_node_get(n, "min");
    if (!v)
        return rdsph_at(e, n, "'domain' needs 'min' (lower corner, length)");
    TRY(rdsph_vec(e, v, "domain 'min'", c->dim, c->lo));
    v = rdsph_node_get(n, "max");
    if (!v)
        return rdsph_at(e, n, "'domain' needs 'max' (upper corner, length)");
    TRY(rdsph_vec(e, v, "domain 'max'", c->dim, c->hi));
    c->n[2] = 1;
    for (int d = 0; d < c->dim; d++) {
        double len = c->hi[d] - c->lo[d];
        if (!(len >= 3 * c->dx))
            return rdsph_at(e, v,
                            "the domain is %g long along axis %c, smaller than the kernel "
                            "support 3*dx = %g: enlarge the box or reduce dx",
                            len, "xyz"[d], 3 * c -> dx);
        double cells = len / c->dx;
        long nc = lround(cells);
        if (fabs(cells - (double)nc) > 1e-6 * cells)
            return rdsph_at(e, v,
                            "the domain length %g along axis %c is not a whole number of dx "
                            "= %g (%.6g particles): adjust min/max or dx",
                            len, "xyz"[d], c -> dx, cells);
        if (nc > 100000)
            return rdsph_at(e, v, "%ld particles along axis %c: at most 100000 are allowed", nc,
                            "xyz"[d]);
        c->n[d] = (int)nc;
    }
    c->walls_cut = 1;
    if ((v = rdsph_node_get(n, "walls"))) {
        static const char *const wk[] = {"staircase", "cut", "weighted"};
        TRY(rdsph_choice(e, v, "'walls'", wk, 3, &c->walls_cut));
    }
    rdsph_node *b = rdsph_node_get(n, "boundaries");
    if (!b)
        return 0;
    TRY(rdsph_want(e, b, RDSPH_NODE_MAP, "'boundaries'"));
    TRY(rdsph_keys_allowed(e, b, "'boundaries'", rdsph_case_face_names, 2 * c->dim));
    for (int i = 0; i < b->n; i++) {
        int f = 0;
        while (strcmp(rdsph_case_face_names[f], b->keys[i]))
            f++;
        rdsph_node *s = b->kids[i];
        if (s->kind == RDSPH_NODE_SCALAR) {
            static const char *const kinds[] = {"symmetry", "no-flux", "periodic"};
            TRY(rdsph_choice(e, s, "boundary", kinds, 3, &c->face[f].kind));
            if (c->face[f].kind == 2) {
                c->face[f].kind = RDSPH_FACE_PERIODIC;
                if (!c->periodic)
                    rdsph_case_pos_of(&c->periodic_at, s);
            }
            continue;
        }
        static const char *const fk[] = {"fixed", "flux"};
        TRY(rdsph_want(e, s, RDSPH_NODE_MAP,
                       "a boundary (symmetry, no-flux, {fixed: {SPECIES: C}} or {flux: "
                       "{SPECIES: q}})"));
        TRY(rdsph_keys_allowed(e, s, "a boundary", fk, 2));
        rdsph_node *fx = rdsph_node_get(s, "fixed"), *fl = rdsph_node_get(s, "flux");
        if (!fx && !fl)
            return rdsph_at(e, s,
                            "a boundary given as a mapping needs 'fixed: {SPECIES: C}' or 'flux: "
                            "{SPECIES: q}' (or write symmetry or no-flux)");
        if (fx && fl)
            return rdsph_at(e, fl,
                            "a boundary is either 'fixed' or 'flux', not both: a face holds "
                            "concentrations or lets a prescribed flux in");
        TRY(rdsph_want(e, fx ? fx : fl, RDSPH_NODE_MAP,
                       fx ? "'fixed' (SPECIES: concentration)"
                          : "'flux' (SPECIES: mass per area per time into the domain)"));
        c->face[f].kind = fx ? RDSPH_FACE_FIXED : RDSPH_FACE_FLUX;
        /* species are known only later: keep the node; resolved in parse_species_refs */
    }
    for (int a = 0; a < c->dim; a++) { /* periodic in pairs, each at least a frame wide */
        const int p0 = c->face[2 * a].kind == RDSPH_FACE_PERIODIC;
        if (p0 != (c->face[2 * a + 1].kind == RDSPH_FACE_PERIODIC) || (p0 && c->n[a] < RDSPH_GHOST))
            return rdsph_at(e, b,
                            p0 != (c->face[2 * a + 1].kind == RDSPH_FACE_PERIODIC)
                                ? "boundaries: %c- and %c+ must both be periodic or neither"
                                : "boundaries: periodic %c-/%c+ needs %d particles or more",
                            "xyz"[a], "xyz"[a], RDSPH_GHOST);
        c->periodic |= p0 << a;
    }
    return 0;
}

static int parse_phases(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    TRY(rdsph_want(e, n, RDSPH_NODE_SEQ, "'phases'"));
    if (n->n < 1 || n->n > RDSPH_MAXPH)
        return rdsph_at(e, n, "'phases' must list 1 to %d phase names, got %d", RDSPH_MAXPH, n->n);
    c->nph = n->n;
    for (int i = 0; i < n->n; i++) {
        TRY(rdsph_name(e, n->kids[i], "phase name", c->phase[i]));
        rdsph_case_pos_of(&c->phase_at[i], n->kids[i]);
        for (int j = 0; j < i; j++)
            if (!strcmp(c->phase[i], c->phase[j]))
                return rdsph_at(e, n->kids[i], "phase '%s' listed twice", c->phase[i]);
    }
    return 0;
}

void rdsph_case_pos_of(rdsph_pos *p, const rdsph_node *n)
{
    memset(p, 0, sizeof *p);
    if (n)
        snprintf(p->file, sizeof p->file, "%s", n->file ? n->file : ""), p->line = n->line,
                                                                         p->col = n->col;
}

/* The box a shape fits in; 0 when it has none to tell (a half-space, a
 * union, a difference, an image, a generator, an inverted shape). */
static int shape_box(const rdsph_shape *s, int dim, double lo[3], double hi[3])
{
    if (s->invert)
        return 0;
    for (int d = 0; d < dim; d++) {
        switch (s->kind) {
        case RDSPH_SHAPE_BOX:
            lo[d] = s->lo[d], hi[d] = s->hi[d];
            break;
        case RDSPH_SHAPE_SPHERE:
        case RDSPH_SHAPE_SHELL:
        case RDSPH_SHAPE_CYLINDER: {
            const double r = s->kind == RDSPH_SHAPE_SHELL ? s->r1 : s->r0;
            const int along = s->kind == RDSPH_SHAPE_CYLINDER && d == s->axis;
            lo[d] = along ? -HUGE_VAL : s->c[d] - r, hi[d] = along ? HUGE_VAL : s->c[d] + r;
            break;
        }
        default:
            return 0;
        }
    }
    return 1;
}

/* A shape that can give no particle its phase is an error; one the domain
 * clips is a note of the plan. */
static int shape_in_domain(rdsph_case *c, rdsph_err *e, const rdsph_node *g, int i)
{
    double lo[3], hi[3];
    if (!shape_box(&c->geo[i], c->dim, lo, hi))
        return 0;
    int outside = 0, clipped = 0;
    for (int d = 0; d < c->dim; d++) {
        /* the particles' centres span [lo + dx/2, hi - dx/2] */
        outside |= hi[d] < c->lo[d] + 0.5 * c->dx || lo[d] > c->hi[d] - 0.5 * c->dx;
        clipped |= lo[d] < c->lo[d] || hi[d] > c->hi[d];
    }
    if (outside)
        return rdsph_at(e, g,
                        "geometry entry %d lies wholly outside the domain's particles: it gives "
                        "no particle its phase; move it into the domain or remove it",
                        i + 1);
    if (clipped) {
        const size_t u = strlen(c->notes);
        snprintf(c->notes + u, sizeof c->notes - u,
                 "  note: geometry entry %d (%s:%d:%d) reaches beyond the domain: the domain "
                 "clips it\n",
                 i + 1, g->file ? g->file : c->file, g->line, g->col);
    }
    return 0;
}

static int parse_geometry(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    TRY(rdsph_want(e, n, RDSPH_NODE_SEQ, "'geometry'"));
    c->geo = calloc((size_t)n->n + 1, sizeof *c->geo);
    c->geo_phase = calloc((size_t)n->n + 1, sizeof *c->geo_phase);
    if (!c->geo || !c->geo_phase)
        return rdsph_err_set(e, RDSPH_ENOMEM, "out of memory");
    for (int i = 0; i < n->n; i++) {
        rdsph_node *g = n->kids[i];
        TRY(rdsph_want(e, g, RDSPH_NODE_MAP, "a geometry entry"));
        c->ngeo = i + 1;
        TRY(rdsph_case_parse_shape(c, e, g, &c->geo[i], "phase"));
        rdsph_node *p = rdsph_node_get(g, "phase");
        if (!p)
            return rdsph_at(e, g, "a geometry entry needs 'phase' (the phase inside the shape)");
        TRY(rdsph_case_phase_of(c, e, p, &c->geo_phase[i]));
        TRY(shape_in_domain(c, e, g, i));
    }
    return 0;
}
static int parse_values(rdsph_case *c, rdsph_err *e, rdsph_node *n, double *val, int *has,
                        const char *what)
{
    TRY(rdsph_want(e, n, RDSPH_NODE_MAP, what));
    for (int j = 0; j < n->n; j++) {
        int s;
        rdsph_node key = {.kind = RDSPH_NODE_SCALAR,
                          .file = n->file,
                          .line = n->kline[j],
                          .col = n->kcol[j],
                          .value = n->keys[j]};
        TRY(rdsph_case_species_of(c, e, &key, &s));
        const int flux = strcmp(what, "'flux'") == 0;
        TRY(rdsph_num(e, n->kids[j],
                      flux ? "a flux (mass per area per time into the domain)" : "concentration",
                      -HUGE_VAL, HUGE_VAL, 0, &val[s]));
        if (flux && c->sp[s].surface_only)
            return rdsph_at(e, &key,
                            "species '%s' is surface_only: it has no bulk for a face to let a "
                            "flux into",
                            c->sp[s].name);
        has[s] = 1;
    }
    if (n->n == 0 && strcmp(what, "'values'"))
        return rdsph_at(e, n, "%s lists no species: give {SPECIES: value, ...}", what);
    return 0;
}

static int parse_reservoirs(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    static const char *const keys[] = {"name", "region", "values"};
    TRY(rdsph_want(e, n, RDSPH_NODE_SEQ, "'reservoirs'"));
    if (n->n > RDSPH_MAXRES)
        return rdsph_at(e, n, "at most %d reservoirs are allowed", RDSPH_MAXRES);
    for (int i = 0; i < n->n; i++) {
        rdsph_node *r = n->kids[i];
        rdsph_reservoir *res = &c->res[i];
        TRY(rdsph_want(e, r, RDSPH_NODE_MAP, "a reservoir entry"));
        TRY(rdsph_keys_allowed(e, r, "a reservoir entry", keys, N_(keys)));
        c->nres = i + 1;
        rdsph_node *v = rdsph_node_get(r, "name");
        if (v)
            TRY(rdsph_name(e, v, "reservoir name", res->name));
        else
            snprintf(res->name, sizeof res->name, "reservoir%d", i);
        v = rdsph_node_get(r, "region");
        if (!v)
            return rdsph_at(e, r, "a reservoir needs 'region' (a shape)");
        TRY(rdsph_case_parse_shape(c, e, v, &res->shape, NULL));
        v = rdsph_node_get(r, "values");
        if (!v)
            return rdsph_at(e, r, "a reservoir needs 'values' ({SPECIES: concentration})");
        TRY(parse_values(c, e, v, res->value, res->has, "'values'"));
    }
    return 0;
}

static int parse_output(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    static const char *const keys[] = {"file",      "times",       "every",       "fields",
                                       "reference", "compression", "series_every"};
    if (n) {
        TRY(rdsph_want(e, n, RDSPH_NODE_MAP, "'output'"));
        TRY(rdsph_keys_allowed(e, n, "'output'", keys, N_(keys)));
    }
    rdsph_node *v = n ? rdsph_node_get(n, "file") : NULL;
    if (v) {
        TRY(rdsph_want(e, v, RDSPH_NODE_SCALAR, "'file'"));
        if (!v->value[0])
            return rdsph_at(e, v, "'file' is empty: give the output file's name (FILE.h5)");
        c->outfile = rdsph_strdup(v->value);
    } else {
        /* default: the case file's name with .h5 */
        const char *base = strrchr(c->file, '/');
        base = base ? base + 1 : c->file;
        size_t l = strlen(base);
        c->outfile = malloc(l + 4);
        if (!c->outfile)
            return rdsph_err_set(e, RDSPH_ENOMEM, "out of memory");
        strcpy(c->outfile, base);
        char *dot = strrchr(c->outfile, '.');
        if (dot)
            *dot = 0;
        strcat(c->outfile, ".h5");
    }
    rdsph_node *t = n ? rdsph_node_get(n, "times") : NULL;
    rdsph_node *ev = n ? rdsph_node_get(n, "every") : NULL;
    if (t && ev)
        return rdsph_at(e, ev, "give either 'times' or 'every', not both");
    if (t) {
        TRY(rdsph_want(e, t, RDSPH_NODE_SEQ, "'times'"));
        if (t->n > RDSPH_MAX_OUTPUTS - 2)
            return rdsph_at(e, t, "%d output times; at most %d are allowed", t->n,
                            RDSPH_MAX_OUTPUTS - 2);
        c->tout = calloc((size_t)t->n + 1, sizeof *c->tout);
        if (!c->tout)
            return rdsph_err_set(e, RDSPH_ENOMEM, "out of memory");
        for (int i = 0; i < t->n; i++) {
            double lo = i ? c->tout[i - 1] : 0;
            TRY(rdsph_num(e, t->kids[i], "an output time (increasing, within (0, end])", lo,
                          c->t_end, 1, &c->tout[i]));
            c->nout = i + 1;
        }
    } else {
        double every = c->t_end;
        if (ev) {
            TRY(rdsph_num(e, ev, "'every'", 0, c->t_end, 1, &every));
            if (c->t_end / every > RDSPH_MAX_OUTPUTS - 2)
                return rdsph_at(e, ev,
                                "'every' = %g gives %.3g outputs to t = %g; at most %d are "
                                "allowed: use every >= %.4g",
                                every, c->t_end / every, c->t_end, RDSPH_MAX_OUTPUTS - 2,
                                c->t_end / (RDSPH_MAX_OUTPUTS - 2));
        }
        int m = (int)floor(c->t_end / every * (1 + 1e-12));
        c->tout = calloc((size_t)m + 1, sizeof *c->tout);
        if (!c->tout)
            return rdsph_err_set(e, RDSPH_ENOMEM, "out of memory");
        for (int i = 0; i < m; i++)
            c->tout[i] = (i + 1) * every;
        c->nout = m;
    }
    if (c->nout == 0 || c->tout[c->nout - 1] < c->t_end * (1 - 1e-12))
        c->tout[c->nout++] = c->t_end; /* always write the end state */
    c->out_C = c->out_G = c->out_area = 1;
    if (n && (v = rdsph_node_get(n, "fields"))) {
        static const char *const fields[] = {"C", "G", "area"};
        TRY(rdsph_want(e, v, RDSPH_NODE_SEQ, "'fields'"));
        c->out_C = c->out_G = c->out_area = 0;
        for (int i = 0; i < v->n; i++) {
            int f;
            TRY(rdsph_choice(e, v->kids[i], "an output field", fields, 3, &f));
            if (f == 0)
                c->out_C = 1;
            else if (f == 1)
                c->out_G = 1;
            else
                c->out_area = 1;
        }
    }
    /* the time series (every step's scalars, independent of the fields):
     * 500 rows to the end by default, 0 every step */
    c->series_every = c->t_end / 500;
    if (n && (v = rdsph_node_get(n, "series_every")))
        TRY(rdsph_num(e, v, "'series_every' (time between rows of the series; 0: every step)", 0,
                      c->t_end, 0, &c->series_every));
    long z = 1;
    if (n && (v = rdsph_node_get(n, "compression")))
        TRY(rdsph_int(e, v, "'compression' (the deflate level; 0: none)", 0, 9, &z));
    c->zlevel = (int)z;
    if (n && (v = rdsph_node_get(n, "reference"))) {
        static const char *const refs[] = {"none", "hollow-cylinder", "langmuir-kinetics"};
        int r;
        TRY(rdsph_choice(e, v, "'reference'", refs, 3, &r));
        c->reference = r, c->ref_line = v->line, c->ref_col = v->col;
    }
    return 0;
}

static int parse_faces_fixed(rdsph_case *c, rdsph_err *e, rdsph_node *root)
{
    rdsph_node *b = rdsph_node_get(rdsph_node_get(root, "domain"), "boundaries");
    for (int f = 0; f < 2 * c->dim && b; f++) {
        rdsph_node *s = rdsph_node_get(b, rdsph_case_face_names[f]);
        if (s && s->kind == RDSPH_NODE_MAP && c->face[f].kind == RDSPH_FACE_FIXED)
            TRY(parse_values(c, e, rdsph_node_get(s, "fixed"), c->face[f].value, c->face[f].has,
                             "'fixed'"));
        if (s && s->kind == RDSPH_NODE_MAP && c->face[f].kind == RDSPH_FACE_FLUX)
            TRY(parse_values(c, e, rdsph_node_get(s, "flux"), c->face[f].value, c->face[f].has,
                             "'flux'"));
    }
    return 0;
}

static int validate(rdsph_case *c, rdsph_node *root, rdsph_err *e)
{
    static const char *const keys[] = {"description", "dimension",  "dx",         "kernel",
                                       "domain",      "phases",     "geometry",   "species",
                                       "interfaces",  "reservoirs", "time",       "output",
                                       "variants",    "reactions",  "temperature"};
    TRY(rdsph_want(e, root, RDSPH_NODE_MAP, "the case file"));
    TRY(rdsph_keys_allowed(e, root, "the case file", keys, N_(keys)));
    rdsph_node *v;
    if ((v = rdsph_node_get(root, "description"))) {
        TRY(rdsph_want(e, v, RDSPH_NODE_SCALAR, "'description'"));
        snprintf(c->description, sizeof c->description, "%s", v->value);
    }
    long dim;
    v = rdsph_node_get(root, "dimension");
    if (!v)
        return rdsph_at(e, root, "the case needs 'dimension' (2 or 3)");
    TRY(rdsph_int(e, v, "'dimension'", 2, 3, &dim));
    c->dim = (int)dim;
    v = rdsph_node_get(root, "dx");
    if (!v)
        return rdsph_at(e, root, "the case needs 'dx' (particle spacing, length)");
    TRY(rdsph_num(e, v, "'dx'", 0, HUGE_VAL, 1, &c->dx));
    if ((v = rdsph_node_get(root, "kernel"))) {
        static const char *const kern[] = {"quintic", "wendland2", "wendland4", "cubic"};
        TRY(rdsph_choice(e, v, "'kernel'", kern, 4, &c->kernel));
    }
    v = rdsph_node_get(root, "domain");
    if (!v)
        return rdsph_at(e, root, "the case needs 'domain' ({min, max, boundaries})");
    TRY(parse_domain(c, e, v));
    v = rdsph_node_get(root, "phases");
    if (!v)
        return rdsph_at(e, root,
                        "the case needs 'phases' (a list of names; the first fills "
                        "the domain)");
    TRY(parse_phases(c, e, v));
    if ((v = rdsph_node_get(root, "geometry")))
        TRY(parse_geometry(c, e, v));
    rdsph_node *spn = rdsph_node_get(root, "species");
    if (!spn)
        return rdsph_at(e, root, "the case needs 'species' (a list)");
    TRY(rdsph_case_parse_species(c, e, spn));
    c->temperature = NAN;
    if ((v = rdsph_node_get(root, "temperature")))
        TRY(rdsph_num(e, v, "'temperature' (kelvin, for Arrhenius rate constants)", 0, HUGE_VAL, 1,
                      &c->temperature));
    if ((v = rdsph_node_get(root, "interfaces")))
        TRY(rdsph_case_parse_interfaces(c, e, v));
    if ((v = rdsph_node_get(root, "reactions")))
        TRY(rdsph_case_parse_reactions(c, e, v));
    TRY(rdsph_case_parse_species_surface(c, e, spn));
    if (c->periodic && (c->nif > 0 || c->walls_cut == 2))
        return rdsph_err_at(e, RDSPH_EINPUT, c->periodic_at.file, c->periodic_at.line,
                            c->periodic_at.col,
                            "periodic faces are for cases without %s: the interface band and "
                            "the weighted walls take the ghost frame as mirror images (use "
                            "symmetry faces)",
                            c->nif > 0 ? "interfaces" : "'walls: weighted'");
    TRY(parse_faces_fixed(c, e, root));
    if ((v = rdsph_node_get(root, "reservoirs")))
        TRY(parse_reservoirs(c, e, v));
    v = rdsph_node_get(root, "time");
    if (!v)
        return rdsph_at(e, root, "the case needs 'time' ({end, dt})");
    TRY(rdsph_case_parse_time(c, e, v));
    TRY(parse_output(c, e, rdsph_node_get(root, "output")));
    return 0;
}

/* What the lattice, the phase map, the bands and the stencil weights
 * depend on, as text: two cases with the same key share them. */
static char *geometry_key(rdsph_node *root)
{
    static const char *const keys[] = {"dimension", "dx", "kernel", "domain", "phases", "geometry"};
    size_t cap = 1, len = 0;
    char *out = calloc(1, 1);
    for (int k = 0; k < N_(keys) && out; k++) {
        rdsph_node *v = rdsph_node_get(root, keys[k]);
        char *y = v ? rdsph_node_to_yaml(v) : NULL;
        size_t add = strlen(keys[k]) + 3 + (y ? strlen(y) : 0);
        if (rdsph_grow(&out, cap + add, 1)) {
            free(y);
            free(out);
            return NULL;
        }
        cap += add;
        len += (size_t)snprintf(out + len, cap - len, "%s: %s\n", keys[k], y ? y : "");
        free(y);
    }
    return out;
}

int rdsph_case_load_variant(rdsph_case *c, const char *file, const char *text,
                            const char *const *overrides, int noverrides, const char *variant,
                            const char *const *vsets, int nvsets, rdsph_err *err)
{
    memset(c, 0, sizeof *c);
    c->file = rdsph_strdup(file);
    rdsph_doc doc;
    int rc = rdsph_doc_load(&doc, file, text, err);
    if (rc) {
        rdsph_doc_fini(&doc);
        return rc;
    }
    for (int i = 0; i < noverrides && !rc; i++)
        rc = rdsph_doc_override(&doc, overrides[i], err);
    if (!rc && variant)
        rc = rdsph_case_apply_variant(&doc, variant, err);
    for (int i = 0; i < nvsets && !rc; i++)
        rc = rdsph_doc_override(&doc, vsets[i], err);
    if (!rc)
        rc = validate(c, doc.root, err);
    if (!rc) {
        c->resolved = rdsph_node_to_yaml(doc.root);
        c->effective = rdsph_case_effective_yaml(c);
        c->geometry_key = geometry_key(doc.root);
        if (!c->resolved || !c->effective || !c->geometry_key)
            rc = rdsph_err_set(err, RDSPH_ENOMEM, "out of memory");
    }
    rdsph_doc_fini(&doc);
    return rc;
}

int rdsph_case_load(rdsph_case *c, const char *file, const char *text, const char *const *overrides,
                    int noverrides, rdsph_err *err)
{
    return rdsph_case_load_variant(c, file, text, overrides, noverrides, NULL, NULL, 0, err);
}

void rdsph_case_fini(rdsph_case *c)
{
    for (int i = 0; i < c->ngeo; i++)
        rdsph_shape_fini(&c->geo[i]);
    free(c->geo);
    free(c->geo_phase);
    for (int s = 0; s < c->nsp; s++) {
        for (int r = 0; r < c->sp[s].nreg; r++)
            rdsph_shape_fini(&c->sp[s].reg[r]);
        free(c->sp[s].reg);
        free(c->sp[s].regval);
        free(c->sp[s].C0file);
        free(c->sp[s].G0file);
        rdsph_expr_free(c->sp[s].C0expr);
        for (int k = 0; k < RDSPH_MAXIF; k++)
            rdsph_expr_free(c->sp[s].G0expr[k]);
    }
    for (int k = 0; k < c->nif; k++)
        rdsph_plugin_close(c->ifc[k].plugin);
    for (int r = 0; r < c->nrx; r++)
        rdsph_plugin_close(c->rx[r].plugin);
    for (int r = 0; r < c->nres; r++)
        rdsph_shape_fini(&c->res[r].shape);
    free(c->tout);
    free(c->outfile);
    free(c->resolved);
    free(c->effective);
    free(c->geometry_key);
    free(c->file);
    memset(c, 0, sizeof *c);
}
