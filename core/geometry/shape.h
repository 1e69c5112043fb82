/* shape.h — inside tests and signed distances of the case's shapes.
 * Lattice-dependent shapes (image, porous) are resolved by geometry.c. */
#ifndef RDSPH_GEOMETRY_SHAPE_H
#define RDSPH_GEOMETRY_SHAPE_H

#include "../case/case.h"

/* Point x inside the primitive s (images, porous: see geometry.c). */
int rdsph_shape_inside(const rdsph_shape *s, const double *x, int dim);
/* Signed distance to the shape's surface (> 0 inside), exact for the
 * primitives and bounded for unions and differences; NaN where unknown
 * (images, porous structures). */
double rdsph_shape_distance(const rdsph_shape *s, const double *x, int dim);
/* The same, and (g not NULL) its gradient g (analytic; that of the active
 * shape in unions and differences; 0 where undefined). */
double rdsph_shape_distance_grad(const rdsph_shape *s, const double *x, int dim, double *g);

#endif
