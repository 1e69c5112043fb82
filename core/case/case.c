/* case.c — the case-file schema (docs/case-format.md): validate a YAML
 * document into an rdsph_case, resolving reaction plugins and checking their
 * parameters against the bounds the models declare.  Every error leads with
 * FILE:LINE:COL of the offending node. */
#include "case.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "schema.h"

#define N_(a) ((int)(sizeof(a) / sizeof((a)[0])))
#define TRY(x)                                                                                     \
    do {                                                                                           \
        int rc_ = (x);                                                                             \
        if (rc_)                                                                                   \
            return rc_;                                                                            \
    } while (0)

static const char *const face_names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};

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
static int lookup(rdsph_err *e, const rdsph_node *n, const char *what, const char *name,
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
    const char *s = rdsph_suggest(name, ptr, count);
    if (s)
        return rdsph_at(e, n, "unknown %s '%s' (did you mean '%s'?); defined: %s", what, name, s,
                        list);
    return rdsph_at(e, n, "unknown %s '%s'; defined: %s", what, name, count ? list : "none");
}

static int phase_of(rdsph_case *c, rdsph_err *e, const rdsph_node *n, int *out)
    __attribute__((unused));
static int phase_of(rdsph_case *c, rdsph_err *e, const rdsph_node *n, int *out)
{
    TRY(rdsph_want(e, n, RDSPH_NODE_SCALAR, "a phase"));
    return lookup(e, n, "phase", n->value, c->phase, c->nph, out);
}

static int species_of(rdsph_case *c, rdsph_err *e, const rdsph_node *n, int *out)
{
    TRY(rdsph_want(e, n, RDSPH_NODE_SCALAR, "a species"));
    char names[RDSPH_MAXSP][RDSPH_NAMELEN];
    for (int s = 0; s < c->nsp; s++)
        strcpy(names[s], c->sp[s].name);
    return lookup(e, n, "species", n->value, names, c->nsp, out);
}

/* ---------------------------------------------------------------- shapes */

static const char *const shape_kinds[] = {"all",     "box",        "disk",     "sphere",
                                          "annulus", "shell",      "cylinder", "half-space",
                                          "union",   "difference", "image",    "porous"};
static const int shape_codes[] = {
    RDSPH_SHAPE_ALL,   RDSPH_SHAPE_BOX,        RDSPH_SHAPE_SPHERE,   RDSPH_SHAPE_SPHERE,
    RDSPH_SHAPE_SHELL, RDSPH_SHAPE_SHELL,      RDSPH_SHAPE_CYLINDER, RDSPH_SHAPE_HALFSPACE,
    RDSPH_SHAPE_UNION, RDSPH_SHAPE_DIFFERENCE, RDSPH_SHAPE_IMAGE,    RDSPH_SHAPE_POROUS};

int rdsph_image_load(rdsph_shape *s, rdsph_node *n, int dim, const char *case_file, rdsph_err *e);

static int parse_shape(rdsph_case *c, rdsph_err *e, rdsph_node *n, rdsph_shape *s,
                       const char *extra_key);

static int shape_list(rdsph_case *c, rdsph_err *e, rdsph_node *n, rdsph_shape *s)
{
    TRY(rdsph_want(e, n, RDSPH_NODE_SEQ, "'of'"));
    if (n->n < 1)
        return rdsph_at(e, n, "'of' must list at least one shape");
    s->kids = calloc((size_t)n->n, sizeof *s->kids);
    if (!s->kids)
        return RDSPH_EFAIL;
    s->nkids = n->n;
    for (int i = 0; i < n->n; i++)
        TRY(parse_shape(c, e, n->kids[i], &s->kids[i], NULL));
    return 0;
}

static int parse_shape(rdsph_case *c, rdsph_err *e, rdsph_node *n, rdsph_shape *s,
                       const char *extra_key)
{
    const int dim = c->dim;
    memset(s, 0, sizeof *s);
    TRY(rdsph_want(e, n, RDSPH_NODE_MAP, "a shape"));
    rdsph_node *k = rdsph_node_get(n, "shape");
    if (!k)
        return rdsph_at(e, n,
                        "a shape needs 'shape:' (one of all, box, disk, sphere, annulus, "
                        "shell, cylinder, half-space, union, difference, image, porous)");
    int idx;
    TRY(rdsph_choice(e, k, "shape", shape_kinds, N_(shape_kinds), &idx));
    s->kind = shape_codes[idx];
    const char *kind = shape_kinds[idx];
    if (dim == 2 && (strcmp(kind, "sphere") == 0 || strcmp(kind, "shell") == 0 ||
                     strcmp(kind, "cylinder") == 0))
        return rdsph_at(e, k, "shape '%s' is 3D only; in 2D use %s", kind,
                        strcmp(kind, "cylinder") == 0 ? "disk"
                        : strcmp(kind, "sphere") == 0 ? "disk"
                                                      : "annulus");
    if (dim == 3 && (strcmp(kind, "disk") == 0 || strcmp(kind, "annulus") == 0))
        return rdsph_at(e, k, "shape '%s' is 2D only; in 3D use %s (or cylinder)", kind,
                        strcmp(kind, "disk") == 0 ? "sphere" : "shell");
    const char *allowed[12] = {"shape", "invert"};
    int na = 2;
    if (extra_key)
        allowed[na++] = extra_key;
    rdsph_node *v;
    char what[96];
    switch (s->kind) {
    case RDSPH_SHAPE_ALL:
        break;
    case RDSPH_SHAPE_BOX:
        allowed[na++] = "min", allowed[na++] = "max";
        for (int d = 0; d < dim; d++)
            s->lo[d] = -HUGE_VAL, s->hi[d] = HUGE_VAL;
        if ((v = rdsph_node_get(n, "min")))
            TRY(rdsph_vec(e, v, "box 'min'", dim, s->lo));
        if ((v = rdsph_node_get(n, "max")))
            TRY(rdsph_vec(e, v, "box 'max'", dim, s->hi));
        for (int d = 0; d < dim; d++)
            if (!(s->lo[d] < s->hi[d]))
                return rdsph_at(e, n, "box: min[%d] = %g must be below max[%d] = %g", d, s->lo[d],
                                d, s->hi[d]);
        break;
    case RDSPH_SHAPE_SPHERE:
    case RDSPH_SHAPE_SHELL:
    case RDSPH_SHAPE_CYLINDER:
        allowed[na++] = "center";
        if ((v = rdsph_node_get(n, "center")))
            TRY(rdsph_vec(e, v, "'center'", dim, s->c));
        if (s->kind == RDSPH_SHAPE_SHELL) {
            allowed[na++] = "inner", allowed[na++] = "outer";
            v = rdsph_node_get(n, "inner");
            if (!v)
                return rdsph_at(e, n, "%s needs 'inner' (radius)", kind);
            TRY(rdsph_num(e, v, "'inner' radius", 0, HUGE_VAL, 0, &s->r0));
            v = rdsph_node_get(n, "outer");
            if (!v)
                return rdsph_at(e, n, "%s needs 'outer' (radius)", kind);
            TRY(rdsph_num(e, v, "'outer' radius", s->r0, HUGE_VAL, 1, &s->r1));
        } else {
            allowed[na++] = "radius";
            v = rdsph_node_get(n, "radius");
            if (!v)
                return rdsph_at(e, n, "%s needs 'radius'", kind);
            TRY(rdsph_num(e, v, "'radius'", 0, HUGE_VAL, 1, &s->r0));
        }
        if (s->kind == RDSPH_SHAPE_CYLINDER) {
            static const char *const axes[] = {"x", "y", "z"};
            allowed[na++] = "axis";
            s->axis = 2;
            if ((v = rdsph_node_get(n, "axis")))
                TRY(rdsph_choice(e, v, "cylinder 'axis'", axes, 3, &s->axis));
        }
        break;
    case RDSPH_SHAPE_HALFSPACE: {
        allowed[na++] = "point", allowed[na++] = "normal";
        v = rdsph_node_get(n, "normal");
        if (!v)
            return rdsph_at(e, n, "half-space needs 'normal' (outward, the inside is behind it)");
        TRY(rdsph_vec(e, v, "'normal'", dim, s->n));
        double l = 0;
        for (int d = 0; d < dim; d++)
            l += s->n[d] * s->n[d];
        if (!(l > 0))
            return rdsph_at(e, v, "'normal' must not be zero");
        if ((v = rdsph_node_get(n, "point")))
            TRY(rdsph_vec(e, v, "'point'", dim, s->c));
        break;
    }
    case RDSPH_SHAPE_UNION:
    case RDSPH_SHAPE_DIFFERENCE:
        allowed[na++] = "of";
        v = rdsph_node_get(n, "of");
        if (!v)
            return rdsph_at(e, n, "%s needs 'of: [shapes]'", kind);
        TRY(shape_list(c, e, v, s));
        break;
    case RDSPH_SHAPE_IMAGE:
        allowed[na++] = "file", allowed[na++] = "format", allowed[na++] = "dataset";
        allowed[na++] = "dims", allowed[na++] = "dtype", allowed[na++] = "order";
        allowed[na++] = "value", allowed[na++] = "threshold";
        TRY(rdsph_keys_allowed(e, n, "an image shape", allowed, na));
        TRY(rdsph_image_load(s, n, dim, c->file, e));
        break;
    case RDSPH_SHAPE_POROUS: {
        static const char *const gens[] = {"blobs", "spheres"};
        allowed[na++] = "generator", allowed[na++] = "porosity";
        allowed[na++] = "feature_size", allowed[na++] = "seed";
        v = rdsph_node_get(n, "generator");
        if (!v)
            return rdsph_at(e, n, "porous needs 'generator' (blobs or spheres)");
        TRY(rdsph_choice(e, v, "porous 'generator'", gens, 2, &s->gen));
        v = rdsph_node_get(n, "porosity");
        if (!v)
            return rdsph_at(e, n, "porous needs 'porosity' (pore volume fraction in (0, 1))");
        TRY(rdsph_num(e, v, "'porosity'", 0, 1, 1, &s->porosity));
        if (s->porosity >= 1)
            return rdsph_at(e, v, "'porosity' must be below 1, got %s", v->value);
        v = rdsph_node_get(n, "feature_size");
        if (!v)
            return rdsph_at(e, n, "porous needs 'feature_size' (length)");
        TRY(rdsph_num(e, v, "'feature_size'", 0, HUGE_VAL, 1, &s->feature));
        long seed = 1;
        if ((v = rdsph_node_get(n, "seed")))
            TRY(rdsph_int(e, v, "'seed'", 0, 2147483647L, &seed));
        s->seed = (unsigned long)seed;
        break;
    }
    }
    if ((v = rdsph_node_get(n, "invert")))
        TRY(rdsph_bool(e, v, "'invert'", &s->invert));
    snprintf(what, sizeof what, "a %s shape", kind);
    return rdsph_keys_allowed(e, n, what, allowed, na);
}

void rdsph_shape_fini(rdsph_shape *s)
{
    for (int i = 0; i < s->nkids; i++)
        rdsph_shape_fini(&s->kids[i]);
    free(s->kids);
    free(s->vox);
    memset(s, 0, sizeof *s);
}

int rdsph_shape_inside(const rdsph_shape *s, const double *x, int dim)
{
    int in = 0;
    double r2 = 0;
    switch (s->kind) {
    case RDSPH_SHAPE_ALL:
        in = 1;
        break;
    case RDSPH_SHAPE_BOX:
        in = 1;
        for (int d = 0; d < dim; d++)
            in &= x[d] >= s->lo[d] && x[d] <= s->hi[d];
        break;
    case RDSPH_SHAPE_SPHERE:
    case RDSPH_SHAPE_SHELL:
    case RDSPH_SHAPE_CYLINDER:
        for (int d = 0; d < dim; d++)
            if (!(s->kind == RDSPH_SHAPE_CYLINDER && d == s->axis))
                r2 += (x[d] - s->c[d]) * (x[d] - s->c[d]);
        in = s->kind == RDSPH_SHAPE_SHELL ? r2 >= s->r0 * s->r0 && r2 <= s->r1 * s->r1
                                          : r2 <= s->r0 * s->r0;
        break;
    case RDSPH_SHAPE_HALFSPACE:
        for (int d = 0; d < dim; d++)
            r2 += (x[d] - s->c[d]) * s->n[d];
        in = r2 <= 0;
        break;
    case RDSPH_SHAPE_UNION:
        for (int i = 0; i < s->nkids && !in; i++)
            in = rdsph_shape_inside(&s->kids[i], x, dim);
        break;
    case RDSPH_SHAPE_DIFFERENCE:
        in = rdsph_shape_inside(&s->kids[0], x, dim);
        for (int i = 1; i < s->nkids && in; i++)
            in = !rdsph_shape_inside(&s->kids[i], x, dim);
        break;
    default: /* image, porous: rasterised by the geometry module */
        in = 0;
        break;
    }
    return s->invert ? !in : in;
}

double rdsph_shape_distance(const rdsph_shape *s, const double *x, int dim)
{
    double d = NAN, r2 = 0;
    switch (s->kind) {
    case RDSPH_SHAPE_ALL:
        d = HUGE_VAL;
        break;
    case RDSPH_SHAPE_BOX: {
        double in = HUGE_VAL, out2 = 0;
        for (int k = 0; k < dim; k++) {
            double a = x[k] - s->lo[k], b = s->hi[k] - x[k];
            in = fmin(in, fmin(a, b));
            double o = fmax(fmax(-a, -b), 0);
            out2 += o * o;
        }
        d = in >= 0 ? in : -sqrt(out2);
        break;
    }
    case RDSPH_SHAPE_SPHERE:
    case RDSPH_SHAPE_SHELL:
    case RDSPH_SHAPE_CYLINDER:
        for (int k = 0; k < dim; k++)
            if (!(s->kind == RDSPH_SHAPE_CYLINDER && k == s->axis))
                r2 += (x[k] - s->c[k]) * (x[k] - s->c[k]);
        d = s->kind == RDSPH_SHAPE_SHELL ? fmin(sqrt(r2) - s->r0, s->r1 - sqrt(r2))
                                         : s->r0 - sqrt(r2);
        break;
    case RDSPH_SHAPE_HALFSPACE: {
        double nn = 0;
        for (int k = 0; k < dim; k++) {
            r2 += (x[k] - s->c[k]) * s->n[k];
            nn += s->n[k] * s->n[k];
        }
        d = -r2 / sqrt(nn);
        break;
    }
    case RDSPH_SHAPE_UNION:
        d = -HUGE_VAL;
        for (int i = 0; i < s->nkids; i++)
            d = fmax(d, rdsph_shape_distance(&s->kids[i], x, dim));
        break;
    case RDSPH_SHAPE_DIFFERENCE:
        d = rdsph_shape_distance(&s->kids[0], x, dim);
        for (int i = 1; i < s->nkids; i++)
            d = fmin(d, -rdsph_shape_distance(&s->kids[i], x, dim));
        break;
    default:
        return NAN;
    }
    return s->invert ? -d : d;
}

/* --------------------------------------------------------------- sections */

static int parse_domain(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    static const char *const keys[] = {"min", "max", "boundaries"};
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
    rdsph_node *b = rdsph_node_get(n, "boundaries");
    if (!b)
        return 0;
    TRY(rdsph_want(e, b, RDSPH_NODE_MAP, "'boundaries'"));
    TRY(rdsph_keys_allowed(e, b, "'boundaries'", face_names, 2 * c->dim));
    for (int i = 0; i < b->n; i++) {
        int f = 0;
        while (strcmp(face_names[f], b->keys[i]))
            f++;
        rdsph_node *s = b->kids[i];
        if (s->kind == RDSPH_NODE_SCALAR) {
            static const char *const kinds[] = {"symmetry", "no-flux"};
            TRY(rdsph_choice(e, s, "boundary", kinds, 2, &c->face[f].kind));
            continue;
        }
        static const char *const fk[] = {"fixed"};
        TRY(rdsph_want(e, s, RDSPH_NODE_MAP,
                       "a boundary (symmetry, no-flux or {fixed: {SPECIES: C}})"));
        TRY(rdsph_keys_allowed(e, s, "a boundary", fk, 1));
        rdsph_node *fx = rdsph_node_get(s, "fixed");
        TRY(rdsph_want(e, fx, RDSPH_NODE_MAP, "'fixed' (SPECIES: concentration)"));
        c->face[f].kind = RDSPH_FACE_FIXED;
        /* species are known only later: keep the node; resolved in parse_species_refs */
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
        for (int j = 0; j < i; j++)
            if (!strcmp(c->phase[i], c->phase[j]))
                return rdsph_at(e, n->kids[i], "phase '%s' listed twice", c->phase[i]);
    }
    return 0;
}

static int parse_geometry(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    TRY(rdsph_want(e, n, RDSPH_NODE_SEQ, "'geometry'"));
    c->geo = calloc((size_t)n->n + 1, sizeof *c->geo);
    c->geo_phase = calloc((size_t)n->n + 1, sizeof *c->geo_phase);
    if (!c->geo || !c->geo_phase)
        return RDSPH_EFAIL;
    for (int i = 0; i < n->n; i++) {
        rdsph_node *g = n->kids[i];
        TRY(rdsph_want(e, g, RDSPH_NODE_MAP, "a geometry entry"));
        c->ngeo = i + 1;
        TRY(parse_shape(c, e, g, &c->geo[i], "phase"));
        rdsph_node *p = rdsph_node_get(g, "phase");
        if (!p)
            return rdsph_at(e, g, "a geometry entry needs 'phase' (the phase inside the shape)");
        TRY(phase_of(c, e, p, &c->geo_phase[i]));
    }
    return 0;
}

/* A number, or an expression of position such as "1 + 0.5*cos(theta)". */
static int num_or_expr(rdsph_err *e, const rdsph_node *n, const char *what, double lo, double *val,
                       rdsph_expr **ex)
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
    if (!x)
        return rdsph_at(e, n,
                        "%s must be a number or an expression of x, y, z, r, theta, phi; "
                        "'%s': %s",
                        what, n->value, msg);
    rdsph_expr_free(*ex);
    *ex = x;
    return 0;
}

/* number, or {phase: number, ..., regions: [{region: SHAPE, value: number}]} */
static int parse_initial(rdsph_case *c, rdsph_err *e, rdsph_node *n, rdsph_species *s)
{
    if (n->kind == RDSPH_NODE_SCALAR) {
        double v = 0;
        TRY(num_or_expr(e, n, "'initial'", -HUGE_VAL, &v, &s->C0expr));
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
                return RDSPH_EFAIL;
            for (int j = 0; j < r->n; j++) {
                static const char *const rk[] = {"region", "value"};
                TRY(rdsph_want(e, r->kids[j], RDSPH_NODE_MAP, "a region entry"));
                TRY(rdsph_keys_allowed(e, r->kids[j], "a region entry", rk, 2));
                rdsph_node *sh = rdsph_node_get(r->kids[j], "region");
                rdsph_node *val = rdsph_node_get(r->kids[j], "value");
                if (!sh || !val)
                    return rdsph_at(e, r->kids[j], "a region entry needs 'region' and 'value'");
                s->nreg = j + 1;
                TRY(parse_shape(c, e, sh, &s->reg[j], NULL));
                TRY(rdsph_num(e, val, "region 'value'", -HUGE_VAL, HUGE_VAL, 0, &s->regval[j]));
            }
            continue;
        }
        int p = 0;
        TRY(lookup(e, n, "phase", n->keys[i], c->phase, c->nph, &p)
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
        TRY(ex ? num_or_expr(e, n, what, lo, &v, &x) : rdsph_num(e, n, what, lo, HUGE_VAL, 0, &v));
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
        if (lookup(&tmp, n, "interface", n->keys[i], names, c->nif, &k)) {
            const char *msg = strstr(tmp.msg, "error: ");
            return rdsph_at_key(e, n, i, "%s: %s", what, msg ? msg + 7 : tmp.msg);
        }
        if (ex)
            TRY(num_or_expr(e, n->kids[i], what, lo, &out[k], &ex[k]));
        else
            TRY(rdsph_num(e, n->kids[i], what, lo, HUGE_VAL, 0, &out[k]));
    }
    return 0;
}

static int parse_species(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    static const char *const keys[] = {
        "name",           "diffusivity",      "initial", "initial_surface", "surface_diffusivity",
        "allow_negative", "min_concentration"};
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
        sp->cmin = -1e-12;
        v = rdsph_node_get(s, "diffusivity");
        if (!v)
            return rdsph_at(e, s,
                            "species '%s' needs 'diffusivity' ({PHASE: D}; phases not listed "
                            "are insoluble)",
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
                if (lookup(&tmp, v, "phase", v->keys[j], c->phase, c->nph, &p)) {
                    const char *msg = strstr(tmp.msg, "error: ");
                    return rdsph_at_key(e, v, j, "'diffusivity': %s", msg ? msg + 7 : tmp.msg);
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
        if ((v = rdsph_node_get(s, "initial")))
            TRY(parse_initial(c, e, v, sp));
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
static int parse_species_surface(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    for (int i = 0; i < n->n; i++) {
        rdsph_node *v;
        if ((v = rdsph_node_get(n->kids[i], "surface_diffusivity")))
            TRY(per_interface(c, e, v, "'surface_diffusivity'", 0, c->sp[i].Ds, NULL));
        if ((v = rdsph_node_get(n->kids[i], "initial_surface")))
            TRY(per_interface(c, e, v, "'initial_surface'", -HUGE_VAL, c->sp[i].G0,
                              c->sp[i].G0expr));
    }
    return 0;
}

static int parse_interfaces(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    static const char *const keys[] = {"name", "phases", "model", "slots", "parameters"};
    TRY(rdsph_want(e, n, RDSPH_NODE_SEQ, "'interfaces'"));
    if (n->n > RDSPH_MAXIF)
        return rdsph_at(e, n, "at most %d interfaces are allowed, got %d", RDSPH_MAXIF, n->n);
    for (int i = 0; i < n->n; i++) {
        rdsph_node *f = n->kids[i];
        rdsph_interface *ifc = &c->ifc[i];
        TRY(rdsph_want(e, f, RDSPH_NODE_MAP, "an interface entry"));
        TRY(rdsph_keys_allowed(e, f, "an interface entry", keys, N_(keys)));
        c->nif = i + 1;
        rdsph_node *v = rdsph_node_get(f, "phases");
        if (!v || v->kind != RDSPH_NODE_SEQ || v->n != 2)
            return rdsph_at(e, v ? v : f, "an interface needs 'phases: [A, B]' (two phases)");
        TRY(phase_of(c, e, v->kids[0], &ifc->ph[0]));
        TRY(phase_of(c, e, v->kids[1], &ifc->ph[1]));
        if (ifc->ph[0] == ifc->ph[1])
            return rdsph_at(e, v, "an interface needs two different phases, got '%s' twice",
                            c->phase[ifc->ph[0]]);
        if ((v = rdsph_node_get(f, "name")))
            TRY(rdsph_name(e, v, "interface name", ifc->name));
        else
            snprintf(ifc->name, sizeof ifc->name, "%s/%s", c->phase[ifc->ph[0]],
                     c->phase[ifc->ph[1]]);
        for (int j = 0; j < i; j++)
            if (!strcmp(c->ifc[j].name, ifc->name))
                return rdsph_at(e, f, "interface '%s' defined twice", ifc->name);
        v = rdsph_node_get(f, "model");
        if (!v)
            return rdsph_at(e, f, "interface '%s' needs 'model' (a plugin name or a path to a .so)",
                            ifc->name);
        TRY(rdsph_want(e, v, RDSPH_NODE_SCALAR, "'model'"));
        char path[1200];
        const char *mname = v->value;
        if (strchr(mname, '/') && mname[0] != '/') {
            /* relative paths are relative to the case file */
            const char *slash = strrchr(c->file, '/');
            if (slash)
                snprintf(path, sizeof path, "%.*s/%s", (int)(slash - c->file), c->file, mname);
            else
                snprintf(path, sizeof path, "%s", mname);
            mname = path;
        }
        rdsph_err pe;
        if (rdsph_plugin_open(mname, &ifc->plugin, &pe))
            return rdsph_at(e, v, "interface '%s': %s", ifc->name, pe.msg);
        const rdsph_model *m = &ifc->plugin->model;
        /* slots */
        for (int a = 0; a < 16; a++)
            ifc->slot_species[a] = -1;
        rdsph_node *sl = rdsph_node_get(f, "slots");
        if (sl) {
            TRY(rdsph_want(e, sl, RDSPH_NODE_MAP, "'slots' ({SLOT: SPECIES})"));
            for (int j = 0; j < sl->n; j++) {
                int a = rdsph_plugin_slot_index(m, sl->keys[j]);
                if (a < 0) {
                    const char *names[16];
                    for (int b = 0; b < m->nslots; b++)
                        names[b] = m->slots[b].name;
                    char list[512];
                    rdsph_join(list, sizeof list, names, m->nslots);
                    const char *sg = rdsph_suggest(sl->keys[j], names, m->nslots);
                    char hint[128] = "";
                    if (sg)
                        snprintf(hint, sizeof hint, " (did you mean '%s'?)", sg);
                    return rdsph_at_key(e, sl, j, "model '%s' has no slot '%s'%s; its slots: %s",
                                        m->name, sl->keys[j], hint, list);
                }
                TRY(species_of(c, e, sl->kids[j], &ifc->slot_species[a]));
                for (int b = 0; b < m->nslots; b++)
                    if (b != a && ifc->slot_species[b] == ifc->slot_species[a])
                        return rdsph_at(e, sl->kids[j],
                                        "species '%s' is mapped to two slots of interface '%s'",
                                        sl->kids[j]->value, ifc->name);
            }
        }
        for (int a = 0; a < m->nslots; a++)
            if (ifc->slot_species[a] < 0)
                return rdsph_at(e, sl ? sl : f,
                                "slot '%s' of model '%s' is not mapped to a species: add "
                                "'slots: {%s: SPECIES}' to interface '%s'",
                                m->slots[a].name, m->name, m->slots[a].name, ifc->name);
        /* parameters */
        int given[64] = {0};
        rdsph_node *pr = rdsph_node_get(f, "parameters");
        if (pr) {
            TRY(rdsph_want(e, pr, RDSPH_NODE_MAP, "'parameters' ({NAME: value})"));
            for (int j = 0; j < pr->n; j++) {
                int k = rdsph_plugin_param_index(m, pr->keys[j]);
                if (k < 0) {
                    const char *names[64];
                    for (int q = 0; q < m->nparams; q++)
                        names[q] = m->params[q].name;
                    char list[1024];
                    rdsph_join(list, sizeof list, names, m->nparams);
                    const char *sg = rdsph_suggest(pr->keys[j], names, m->nparams);
                    char hint[128] = "";
                    if (sg)
                        snprintf(hint, sizeof hint, " (did you mean '%s'?)", sg);
                    return rdsph_at_key(e, pr, j,
                                        "model '%s' has no parameter '%s'%s; its "
                                        "parameters: %s",
                                        m->name, pr->keys[j], hint, m->nparams ? list : "none");
                }
                const rdsph_model_param *q = &m->params[k];
                double val;
                char what[160];
                snprintf(what, sizeof what, "parameter '%s' of model '%s'", q->name, m->name);
                TRY(rdsph_num(e, pr->kids[j], what, -HUGE_VAL, HUGE_VAL, 0, &val));
                if (val < q->min || val > q->max)
                    return rdsph_at(e, pr->kids[j],
                                    "parameter '%s' = %s is outside [%g, %g] declared by model "
                                    "'%s' (%s)",
                                    q->name, pr->kids[j]->value, q->min, q->max, m->name,
                                    q->doc ? q->doc : "");
                ifc->params[k] = val;
                given[k] = 1;
            }
        }
        for (int k = 0; k < m->nparams; k++)
            if (!given[k]) {
                if (m->params[k].required)
                    return rdsph_at(e, pr ? pr : f,
                                    "model '%s' requires parameter '%s' (%s, unit %s): add it "
                                    "under 'parameters' of interface '%s'",
                                    m->name, m->params[k].name,
                                    m->params[k].doc ? m->params[k].doc : "",
                                    m->params[k].unit ? m->params[k].unit : "-", ifc->name);
                ifc->params[k] = m->params[k].def;
            }
        if (m->validate) {
            char msg[256] = "";
            if (m->validate(ifc->params, msg, sizeof msg))
                return rdsph_at(e, pr ? pr : f, "model '%s' rejects its parameters: %s", m->name,
                                msg[0] ? msg : "(no reason given)");
        }
        /* sides: a side carries the band if every mapped species is soluble there */
        ifc->sides = 0;
        for (int side = 0; side < 2; side++) {
            int all = 1, any = 0;
            for (int a = 0; a < m->nslots; a++) {
                int sol = c->sp[ifc->slot_species[a]].soluble[ifc->ph[side]];
                all &= sol;
                any |= sol;
            }
            if (all)
                ifc->sides |= 1 << side;
            else if (any)
                return rdsph_at(e, f,
                                "interface '%s': the species mapped to model '%s' differ in "
                                "solubility in phase '%s'; rdsph needs them all soluble or all "
                                "insoluble on each side (split the interface)",
                                ifc->name, m->name, c->phase[ifc->ph[side]]);
        }
        if (!ifc->sides)
            return rdsph_at(e, f,
                            "interface '%s': species '%s' is insoluble in both phases '%s' and "
                            "'%s'; give it a diffusivity (0 is allowed) in at least one",
                            ifc->name, c->sp[ifc->slot_species[0]].name, c->phase[ifc->ph[0]],
                            c->phase[ifc->ph[1]]);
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
        TRY(species_of(c, e, &key, &s));
        TRY(rdsph_num(e, n->kids[j], "concentration", -HUGE_VAL, HUGE_VAL, 0, &val[s]));
        has[s] = 1;
    }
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
        TRY(parse_shape(c, e, v, &res->shape, NULL));
        v = rdsph_node_get(r, "values");
        if (!v)
            return rdsph_at(e, r, "a reservoir needs 'values' ({SPECIES: concentration})");
        TRY(parse_values(c, e, v, res->value, res->has, "'values'"));
    }
    return 0;
}

static int parse_time(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    static const char *const keys[] = {
        "end",          "dt",         "safety",     "exchange",
        "allow_switch", "newton_max", "newton_tol", "surface_diffusion",
        "threads"};
    TRY(rdsph_want(e, n, RDSPH_NODE_MAP, "'time'"));
    TRY(rdsph_keys_allowed(e, n, "'time'", keys, N_(keys)));
    rdsph_node *v = rdsph_node_get(n, "end");
    if (!v)
        return rdsph_at(e, n, "'time' needs 'end' (end time)");
    TRY(rdsph_num(e, v, "'end'", 0, HUGE_VAL, 1, &c->t_end));
    c->dt_auto = 1;
    c->safety = 0.9;
    c->implicit = 1;
    c->newton_max = 30;
    c->newton_tol = 1e-13;
    if ((v = rdsph_node_get(n, "dt"))) {
        if (v->kind == RDSPH_NODE_SCALAR && strcmp(v->value, "auto") == 0)
            c->dt_auto = 1;
        else {
            TRY(rdsph_num(e, v, "'dt' (a number > 0 or auto)", 0, HUGE_VAL, 1, &c->dt));
            c->dt_auto = 0;
        }
    }
    if ((v = rdsph_node_get(n, "safety")))
        TRY(rdsph_num(e, v, "'safety'", 0, 1, 1, &c->safety));
    if ((v = rdsph_node_get(n, "exchange"))) {
        static const char *const ex[] = {"explicit", "implicit"};
        TRY(rdsph_choice(e, v, "'exchange'", ex, 2, &c->implicit));
    }
    if ((v = rdsph_node_get(n, "allow_switch")))
        TRY(rdsph_bool(e, v, "'allow_switch'", &c->allow_switch));
    long k;
    if ((v = rdsph_node_get(n, "newton_max"))) {
        TRY(rdsph_int(e, v, "'newton_max'", 1, 1000, &k));
        c->newton_max = (int)k;
    }
    if ((v = rdsph_node_get(n, "newton_tol")))
        TRY(rdsph_num(e, v, "'newton_tol'", 0, 1e-3, 1, &c->newton_tol));
    if ((v = rdsph_node_get(n, "surface_diffusion"))) {
        static const char *const sd[] = {"diffuse", "tangential"};
        TRY(rdsph_choice(e, v, "'surface_diffusion'", sd, 2, &c->surfdiff_mode));
    }
    if ((v = rdsph_node_get(n, "threads"))) {
        TRY(rdsph_int(e, v, "'threads'", 0, 1024, &k));
        c->threads = (int)k;
    }
    return 0;
}

static int parse_output(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    static const char *const keys[] = {"file", "times", "every", "fields"};
    if (n) {
        TRY(rdsph_want(e, n, RDSPH_NODE_MAP, "'output'"));
        TRY(rdsph_keys_allowed(e, n, "'output'", keys, N_(keys)));
    }
    rdsph_node *v = n ? rdsph_node_get(n, "file") : NULL;
    if (v) {
        TRY(rdsph_want(e, v, RDSPH_NODE_SCALAR, "'file'"));
        c->outfile = rdsph_strdup(v->value);
    } else {
        /* default: the case file's name with .h5 */
        const char *base = strrchr(c->file, '/');
        base = base ? base + 1 : c->file;
        size_t l = strlen(base);
        c->outfile = malloc(l + 4);
        if (!c->outfile)
            return RDSPH_EFAIL;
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
        c->tout = calloc((size_t)t->n + 1, sizeof *c->tout);
        if (!c->tout)
            return RDSPH_EFAIL;
        for (int i = 0; i < t->n; i++) {
            double lo = i ? c->tout[i - 1] : 0;
            TRY(rdsph_num(e, t->kids[i], "an output time (increasing, within (0, end])", lo,
                          c->t_end, 1, &c->tout[i]));
            c->nout = i + 1;
        }
    } else {
        double every = c->t_end;
        if (ev)
            TRY(rdsph_num(e, ev, "'every'", c->t_end * 1e-6, c->t_end, 0, &every));
        int m = (int)floor(c->t_end / every * (1 + 1e-12));
        c->tout = calloc((size_t)m + 1, sizeof *c->tout);
        if (!c->tout)
            return RDSPH_EFAIL;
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
    return 0;
}

static int parse_faces_fixed(rdsph_case *c, rdsph_err *e, rdsph_node *root)
{
    rdsph_node *b = rdsph_node_get(rdsph_node_get(root, "domain"), "boundaries");
    for (int f = 0; f < 2 * c->dim && b; f++) {
        rdsph_node *s = rdsph_node_get(b, face_names[f]);
        if (s && s->kind == RDSPH_NODE_MAP)
            TRY(parse_values(c, e, rdsph_node_get(s, "fixed"), c->face[f].value, c->face[f].has,
                             "'fixed'"));
    }
    return 0;
}

static int validate(rdsph_case *c, rdsph_node *root, rdsph_err *e)
{
    static const char *const keys[] = {"description", "dimension",  "dx",       "kernel",
                                       "domain",      "phases",     "geometry", "species",
                                       "interfaces",  "reservoirs", "time",     "output"};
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
    TRY(parse_species(c, e, spn));
    if ((v = rdsph_node_get(root, "interfaces")))
        TRY(parse_interfaces(c, e, v));
    TRY(parse_species_surface(c, e, spn));
    TRY(parse_faces_fixed(c, e, root));
    if ((v = rdsph_node_get(root, "reservoirs")))
        TRY(parse_reservoirs(c, e, v));
    v = rdsph_node_get(root, "time");
    if (!v)
        return rdsph_at(e, root, "the case needs 'time' ({end, dt})");
    TRY(parse_time(c, e, v));
    TRY(parse_output(c, e, rdsph_node_get(root, "output")));
    return 0;
}

/* The effective values of a validated case, defaults included. */
static char *effective_yaml(const rdsph_case *c)
{
    static const char *const kern[] = {"quintic", "wendland2", "wendland4", "cubic"};
    static const char *const faces[] = {"symmetry", "no-flux", "fixed"};
    size_t cap = 8192 + 512 * (size_t)(c->nsp + c->nif + c->nout);
    char *b = malloc(cap);
    if (!b)
        return NULL;
    size_t u = 0;
#define P(...) u += (size_t)snprintf(b + u, u < cap ? cap - u : 0, __VA_ARGS__)
    P("dimension: %d\ndx: %.15g\nkernel: %s\nparticles: [%d, %d", c->dim, c->dx, kern[c->kernel],
      c->n[0], c->n[1]);
    if (c->dim == 3)
        P(", %d", c->n[2]);
    P("]\nboundaries: {");
    for (int f = 0; f < 2 * c->dim; f++) {
        P("%s%s: ", f ? ", " : "", face_names[f]);
        if (c->face[f].kind != RDSPH_FACE_FIXED) {
            P("%s", faces[c->face[f].kind]);
            continue;
        }
        P("{fixed: {");
        int first = 1;
        for (int s = 0; s < c->nsp; s++)
            if (c->face[f].has[s]) {
                P("%s%s: %.15g", first ? "" : ", ", c->sp[s].name, c->face[f].value[s]);
                first = 0;
            }
        P("}}");
    }
    P("}\nspecies:\n");
    for (int s = 0; s < c->nsp; s++) {
        P("  - {name: %s, diffusivity: {", c->sp[s].name);
        int first = 1;
        for (int p = 0; p < c->nph; p++)
            if (c->sp[s].soluble[p]) {
                P("%s%s: %.15g", first ? "" : ", ", c->phase[p], c->sp[s].D[p]);
                first = 0;
            }
        P("}, min_concentration: %.15g, surface_diffusivity: {", c->sp[s].cmin);
        for (int k = 0; k < c->nif; k++)
            P("%s%s: %.15g", k ? ", " : "", c->ifc[k].name, c->sp[s].Ds[k]);
        P("}}\n");
    }
    P("interfaces:%s\n", c->nif ? "" : " []");
    for (int k = 0; k < c->nif; k++) {
        const rdsph_model *m = &c->ifc[k].plugin->model;
        P("  - {name: %s, model: %s, version: \"%s\", file: \"%s\", band: %s, slots: {",
          c->ifc[k].name, m->name, m->version ? m->version : "", c->ifc[k].plugin->path,
          c->ifc[k].sides == 3 ? "two-sided" : "one-sided");
        for (int a = 0; a < m->nslots; a++)
            P("%s%s: %s", a ? ", " : "", m->slots[a].name, c->sp[c->ifc[k].slot_species[a]].name);
        P("}, parameters: {");
        for (int q = 0; q < m->nparams; q++)
            P("%s%s: %.15g", q ? ", " : "", m->params[q].name, c->ifc[k].params[q]);
        P("}}\n");
    }
    P("time: {end: %.15g, dt: ", c->t_end);
    if (c->dt_auto)
        P("auto");
    else
        P("%.15g", c->dt);
    P(", safety: %g, exchange: %s, allow_switch: %s, newton_max: %d, newton_tol: %g, "
      "surface_diffusion: %s}\n",
      c->safety, c->implicit ? "implicit" : "explicit", c->allow_switch ? "true" : "false",
      c->newton_max, c->newton_tol, c->surfdiff_mode ? "tangential" : "diffuse");
    P("output: {file: \"%s\", times: [", c->outfile);
    for (int i = 0; i < c->nout && u < cap; i++)
        P("%s%.15g", i ? ", " : "", c->tout[i]);
    P("]}\n");
#undef P
    if (u >= cap)
        b[cap - 1] = 0;
    return b;
}

int rdsph_case_load(rdsph_case *c, const char *file, const char *text, const char *const *overrides,
                    int noverrides, rdsph_err *err)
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
    if (!rc)
        rc = validate(c, doc.root, err);
    if (!rc) {
        c->resolved = rdsph_node_to_yaml(doc.root);
        c->effective = effective_yaml(c);
    }
    rdsph_doc_fini(&doc);
    return rc;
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
        rdsph_expr_free(c->sp[s].C0expr);
        for (int k = 0; k < RDSPH_MAXIF; k++)
            rdsph_expr_free(c->sp[s].G0expr[k]);
    }
    for (int k = 0; k < c->nif; k++)
        rdsph_plugin_close(c->ifc[k].plugin);
    for (int r = 0; r < c->nres; r++)
        rdsph_shape_fini(&c->res[r].shape);
    free(c->tout);
    free(c->outfile);
    free(c->resolved);
    free(c->effective);
    free(c->file);
    memset(c, 0, sizeof *c);
}
