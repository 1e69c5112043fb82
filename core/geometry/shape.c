/* shape.c — the maths of the case's shapes: inside tests and signed
 * distances (exact for the primitives, bounded for unions and
 * differences). */
#include "shape.h"

#include <stdlib.h>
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

/* The signed distance and (g not NULL) its gradient: analytic for the
 * primitives, the active one's for unions and differences (a max or a min
 * of the kids'). */
double rdsph_shape_distance_grad(const rdsph_shape *s, const double *x, int dim, double *g)
{
    double d = NAN, r2 = 0, gg[3] = {0, 0, 0};
    switch (s->kind) {
    case RDSPH_SHAPE_ALL:
        d = HUGE_VAL;
        break;
    case RDSPH_SHAPE_BOX: {
        double in = HUGE_VAL, out2 = 0, o[3] = {0, 0, 0};
        int face = 0;
        for (int k = 0; k < dim; k++) {
            double a = x[k] - s->lo[k], b = s->hi[k] - x[k];
            if (fmin(a, b) < in)
                face = a <= b ? -(k + 1) : k + 1;
            in = fmin(in, fmin(a, b));
            o[k] = fmax(fmax(-a, -b), 0);
            if (-a > -b && o[k] > 0)
                o[k] = -o[k]; /* below lo: the outward direction is -e_k */
            out2 += o[k] * o[k];
        }
        d = in >= 0 ? in : -sqrt(out2);
        if (in >= 0) /* inside: towards the nearest face's inside */
            gg[abs(face) - 1] = face < 0 ? 1.0 : -1.0;
        else
            for (int k = 0; k < dim; k++) /* outside: away from the box, negated */
                gg[k] = out2 > 0 ? -o[k] / sqrt(out2) : 0;
        break;
    }
    case RDSPH_SHAPE_SPHERE:
    case RDSPH_SHAPE_SHELL:
    case RDSPH_SHAPE_CYLINDER: {
        for (int k = 0; k < dim; k++)
            if (!(s->kind == RDSPH_SHAPE_CYLINDER && k == s->axis))
                r2 += (x[k] - s->c[k]) * (x[k] - s->c[k]);
        const double r = sqrt(r2);
        int sgn = -1; /* d = r0 - r: the gradient points inwards */
        if (s->kind == RDSPH_SHAPE_SHELL) {
            d = fmin(r - s->r0, s->r1 - r);
            sgn = r - s->r0 <= s->r1 - r ? 1 : -1;
        } else
            d = s->r0 - r;
        for (int k = 0; k < dim; k++)
            if (!(s->kind == RDSPH_SHAPE_CYLINDER && k == s->axis))
                gg[k] = r > 0 ? sgn * (x[k] - s->c[k]) / r : 0;
        break;
    }
    case RDSPH_SHAPE_HALFSPACE: {
        double nn = 0;
        for (int k = 0; k < dim; k++) {
            r2 += (x[k] - s->c[k]) * s->n[k];
            nn += s->n[k] * s->n[k];
        }
        d = -r2 / sqrt(nn);
        for (int k = 0; k < dim; k++)
            gg[k] = -s->n[k] / sqrt(nn);
        break;
    }
    case RDSPH_SHAPE_UNION:
        d = -HUGE_VAL;
        for (int i = 0; i < s->nkids; i++) {
            double kg[3];
            const double dk = rdsph_shape_distance_grad(&s->kids[i], x, dim, kg);
            if (dk > d)
                memcpy(gg, kg, sizeof gg);
            d = fmax(d, dk);
        }
        break;
    case RDSPH_SHAPE_DIFFERENCE: {
        d = rdsph_shape_distance_grad(&s->kids[0], x, dim, gg);
        for (int i = 1; i < s->nkids; i++) {
            double kg[3];
            const double dk = -rdsph_shape_distance_grad(&s->kids[i], x, dim, kg);
            if (dk < d)
                for (int k = 0; k < 3; k++)
                    gg[k] = -kg[k];
            d = fmin(d, dk);
        }
        break;
    }
    default:
        d = NAN;
        break;
    }
    if (g)
        for (int k = 0; k < 3; k++)
            g[k] = s->invert ? -gg[k] : gg[k];
    return s->invert ? -d : d;
}

double rdsph_shape_distance(const rdsph_shape *s, const double *x, int dim)
{
    return rdsph_shape_distance_grad(s, x, dim, NULL);
}
