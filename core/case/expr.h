/* expr.h — small arithmetic expressions for initial fields in case files,
 * e.g. initial_surface: "1 + 0.5*cos(theta)".  Variables: x, y, z (position),
 * r (distance from the origin, in the x-y plane in 2D), theta (polar angle
 * in 2D: atan2(y, x); in 3D: angle from +z), phi (3D azimuth), pi.
 * Functions: sin cos tan exp log sqrt abs tanh erf erfc min max pow; '^' is
 * a power.  Built on the symbolic core of mechanisms (core/chem/sym.h). */
#ifndef RDSPH_EXPR_H
#define RDSPH_EXPR_H

#include "node.h"

typedef struct rdsph_expr rdsph_expr;

/* Parse text; on error returns NULL and writes "column N: message". */
rdsph_expr *rdsph_expr_parse(const char *text, char *msg, size_t len);
double rdsph_expr_eval(const rdsph_expr *e, const double *x, int dim);
void rdsph_expr_free(rdsph_expr *e);

#endif
