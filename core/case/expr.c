/* expr.c — the case's expressions of position (expr.h) on the symbolic
 * core (core/chem/sym.h): parsed into its expression graph with the
 * variables x, y, z, r, theta, phi, compiled to a one-output tape and
 * evaluated point by point. */
#include "expr.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../chem/sym.h"

#define MAX_OPS 2000 /* operations: an initial field needs far fewer */

static const char *const vars[6] = {"x", "y", "z", "r", "theta", "phi"};

struct rdsph_expr {
    rdsph_sym *s;
    rdsph_sym_tape *t;
    int var[6];
};

static int look(void *u, const char *name)
{
    const rdsph_expr *e = u;
    for (int k = 0; k < 6; k++)
        if (!strcmp(name, vars[k]))
            return e->var[k];
    return -1;
}

rdsph_expr *rdsph_expr_parse(const char *text, char *msg, size_t len)
{
    rdsph_expr *e = calloc(1, sizeof *e);
    if (!e || !(e->s = rdsph_sym_new())) {
        free(e);
        snprintf(msg, len, "column 1: out of memory");
        return NULL;
    }
    for (int k = 0; k < 6; k++)
        e->var[k] = rdsph_sym_var(e->s, 0);
    char m[200];
    int col = 1;
    const int node = rdsph_sym_parse_max(e->s, text, look, e, MAX_OPS, m, sizeof m, &col);
    if (node < 0) {
        snprintf(msg, len, "column %d: %s (variables: x y z r theta phi pi)", col, m);
        rdsph_expr_free(e);
        return NULL;
    }
    if (!(e->t = rdsph_sym_compile(e->s, &node, 1))) {
        snprintf(msg, len, "column 1: out of memory");
        rdsph_expr_free(e);
        return NULL;
    }
    return e;
}

double rdsph_expr_eval(const rdsph_expr *e, const double *x, int dim)
{
    double v[6];
    v[0] = x[0], v[1] = x[1], v[2] = dim == 3 ? x[2] : 0;
    v[3] = dim == 3 ? sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) : hypot(x[0], x[1]);
    v[4] = dim == 3 ? atan2(hypot(x[0], x[1]), x[2]) : atan2(x[1], x[0]);
    v[5] = atan2(x[1], x[0]);
    const double *vin[6] = {v, v + 1, v + 2, v + 3, v + 4, v + 5};
    static const size_t st[6] = {1, 1, 1, 1, 1, 1};
    double r = 0;
    double *out[1] = {&r};
    rdsph_sym_tape_eval(e->t, 1, NULL, vin, st, out);
    return r;
}

void rdsph_expr_free(rdsph_expr *e)
{
    if (!e)
        return;
    rdsph_sym_tape_free(e->t);
    rdsph_sym_free(e->s);
    free(e);
}
