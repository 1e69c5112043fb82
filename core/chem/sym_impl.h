/* sym_impl.h — what sym.c, sym_parse.c and sym_tape.c share.  Private. */
#ifndef RDSPH_SYM_IMPL_H
#define RDSPH_SYM_IMPL_H

#include <math.h>
#include <rdsph/model.h>

#include "sym.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct sym_node {
    int op, a, b, k; /* k: POWI's exponent, a variable's index */
    double c;        /* a constant's value */
    int uniform;     /* the same over a block */
} sym_node;

struct rdsph_sym {
    sym_node *v;
    int n, cap;
    int *hash; /* open addressing over v, -1 empty */
    size_t hcap;
    int nvars;
    int err;
};

static inline int sym_binary(int op)
{
    return op == SYM_ADD || op == SYM_SUB || op == SYM_MUL || op == SYM_DIV || op == SYM_POW ||
           op == SYM_MIN || op == SYM_MAX || op == SYM_LT;
}

/* One operation on scalars: the tape and the folding both use it, and the
 * C writer writes the same expression (sym_tape.c). */
static inline double sym_apply(int op, double a, double b, int k)
{
    switch (op) {
    case SYM_ADD:
        return a + b;
    case SYM_SUB:
        return a - b;
    case SYM_MUL:
        return a * b;
    case SYM_DIV:
        return a / b;
    case SYM_NEG:
        return -a;
    case SYM_POWI:
        return k >= 0 ? rdsph_powi(a, k) : 1.0 / rdsph_powi(a, -k);
    case SYM_POW:
        return pow(a, b);
    case SYM_EXP:
        return exp(a);
    case SYM_LOG:
        return log(a);
    case SYM_SQRT:
        return sqrt(a);
    case SYM_SIN:
        return sin(a);
    case SYM_COS:
        return cos(a);
    case SYM_TAN:
        return tan(a);
    case SYM_TANH:
        return tanh(a);
    case SYM_ERF:
        return erf(a);
    case SYM_ERFC:
        return erfc(a);
    case SYM_ABS:
        return fabs(a);
    case SYM_SIGN:
        return (double)((a > 0) - (a < 0));
    case SYM_MIN:
        return a < b ? a : b;
    case SYM_MAX:
        return a > b ? a : b;
    case SYM_LT:
        return a < b ? 1.0 : 0.0;
    default:
        return NAN;
    }
}

/* Mark (1) the nodes under the roots (negative roots skipped); -1 when out
 * of memory. */
int rdsph_sym_reach(const rdsph_sym *s, const int *roots, int nroots, unsigned char *mark);

#endif
