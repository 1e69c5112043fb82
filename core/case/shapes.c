/* shapes.c — the shapes of a case file (docs/case-format.md, "Shapes"):
 * primitives, unions and differences, voxel images (image.c) and porous
 * generators, each checked for the keys its kind allows.  Their maths is
 * core/geometry/shape.c. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "image.h"

static const char *const shape_kinds[] = {"all",     "box",        "disk",     "sphere",
                                          "annulus", "shell",      "cylinder", "half-space",
                                          "union",   "difference", "image",    "porous"};
static const int shape_codes[] = {
    RDSPH_SHAPE_ALL,   RDSPH_SHAPE_BOX,        RDSPH_SHAPE_SPHERE,   RDSPH_SHAPE_SPHERE,
    RDSPH_SHAPE_SHELL, RDSPH_SHAPE_SHELL,      RDSPH_SHAPE_CYLINDER, RDSPH_SHAPE_HALFSPACE,
    RDSPH_SHAPE_UNION, RDSPH_SHAPE_DIFFERENCE, RDSPH_SHAPE_IMAGE,    RDSPH_SHAPE_POROUS};

int rdsph_case_shape_list(rdsph_case *c, rdsph_err *e, rdsph_node *n, rdsph_shape *s)
{
    TRY(rdsph_want(e, n, RDSPH_NODE_SEQ, "'of'"));
    if (n->n < 1)
        return rdsph_at(e, n, "'of' must list at least one shape");
    s->kids = calloc((size_t)n->n, sizeof *s->kids);
    if (!s->kids)
        return rdsph_err_set(e, RDSPH_ENOMEM, "out of memory");
    s->nkids = n->n;
    for (int i = 0; i < n->n; i++)
        TRY(rdsph_case_parse_shape(c, e, n->kids[i], &s->kids[i], NULL));
    return 0;
}

/* a sphere's, a shell's or a cylinder's keys (their names added to
 * allowed) */
static int parse_round(rdsph_case *c, rdsph_err *e, rdsph_node *n, rdsph_shape *s, const char *kind,
                       const char **allowed, int *na)
{
    const int dim = c->dim;
    rdsph_node *v;
    allowed[(*na)++] = "center";
    if ((v = rdsph_node_get(n, "center")))
        TRY(rdsph_vec(e, v, "'center'", dim, s->c));
    if (s->kind == RDSPH_SHAPE_SHELL) {
        allowed[(*na)++] = "inner", allowed[(*na)++] = "outer";
        v = rdsph_node_get(n, "inner");
        if (!v)
            return rdsph_at(e, n, "%s needs 'inner' (radius)", kind);
        TRY(rdsph_num(e, v, "'inner' radius", 0, HUGE_VAL, 0, &s->r0));
        v = rdsph_node_get(n, "outer");
        if (!v)
            return rdsph_at(e, n, "%s needs 'outer' (radius)", kind);
        TRY(rdsph_num(e, v, "'outer' radius", s->r0, HUGE_VAL, 1, &s->r1));
    } else {
        allowed[(*na)++] = "radius";
        v = rdsph_node_get(n, "radius");
        if (!v)
            return rdsph_at(e, n, "%s needs 'radius'", kind);
        TRY(rdsph_num(e, v, "'radius'", 0, HUGE_VAL, 1, &s->r0));
    }
    if (s->kind == RDSPH_SHAPE_CYLINDER) {
        static const char *const axes[] = {"x", "y", "z"};
        allowed[(*na)++] = "axis";
        s->axis = 2;
        if ((v = rdsph_node_get(n, "axis")))
            TRY(rdsph_choice(e, v, "cylinder 'axis'", axes, 3, &s->axis));
    }
    return 0;
}

/* a generated porous structure's keys (their names added to allowed) */
static int parse_porous(rdsph_case *c, rdsph_err *e, rdsph_node *n, rdsph_shape *s,
                        const char **allowed, int *na)
{
    rdsph_node *v;
    static const char *const gens[] = {"blobs", "spheres"};
    allowed[(*na)++] = "generator", allowed[(*na)++] = "porosity";
    allowed[(*na)++] = "feature_size", allowed[(*na)++] = "seed";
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
    /* resolvable on the lattice and no larger than a few domains */
    double ext = 0;
    for (int d = 0; d < c->dim; d++)
        ext = fmax(ext, c->hi[d] - c->lo[d]);
    if (s->feature < 0.5 * c->dx || s->feature > 4 * ext)
        return rdsph_at(e, v,
                        "'feature_size' = %s is outside [%g, %g]: from half the particle "
                        "spacing dx = %g to 4 times the domain's largest side %g",
                        v->value, 0.5 * c->dx, 4 * ext, c->dx, ext);
    long seed = 1;
    if ((v = rdsph_node_get(n, "seed")))
        TRY(rdsph_int(e, v, "'seed'", 0, 2147483647L, &seed));
    s->seed = (unsigned long)seed;
    return 0;
}

int rdsph_case_parse_shape(rdsph_case *c, rdsph_err *e, rdsph_node *n, rdsph_shape *s,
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
        TRY(parse_round(c, e, n, s, kind, allowed, &na));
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
        TRY(rdsph_case_shape_list(c, e, v, s));
        break;
    case RDSPH_SHAPE_IMAGE:
        allowed[na++] = "file", allowed[na++] = "format", allowed[na++] = "dataset";
        allowed[na++] = "dims", allowed[na++] = "dtype", allowed[na++] = "order";
        allowed[na++] = "value", allowed[na++] = "threshold";
        TRY(rdsph_keys_allowed(e, n, "an image shape", allowed, na));
        TRY(rdsph_image_load(s, n, dim, c->file, e));
        break;
    case RDSPH_SHAPE_POROUS:
        TRY(parse_porous(c, e, n, s, allowed, &na));
        break;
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
    free(s->file);
    memset(s, 0, sizeof *s);
}
