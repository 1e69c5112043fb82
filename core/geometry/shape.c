/* shape.c — the maths of the case's shapes: inside tests and signed
 * distances (exact for the primitives, bounded for unions and
 * differences). */
#include "shape.h"

#include <math.h>
#include <string.h>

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
