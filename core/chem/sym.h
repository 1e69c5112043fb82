/* sym.h — symbolic expressions for reaction mechanisms: a DAG of
 * operations over variables and constants in which every node is built
 * once (common subexpressions are shared by construction), constants are
 * folded as they are built, and derivatives are taken symbolically.  A set
 * of outputs compiles to a tape that is evaluated over blocks of particles
 * (one loop per operation), or written out as C source that computes
 * bitwise the same values (the same operations in the same order).
 *
 * Variables are uniform (the same over a block: parameters, time) or vary
 * per particle (C, Gamma, position).  Uniform subexpressions are computed
 * once per call.  Simplifications are exact in IEEE arithmetic for finite
 * values, except for the sign of a zero result: 0*x, 0/x and x - x are
 * taken as 0 for every x (also an infinite or NaN x), and -(a - b) as b - a.
 * pow stays libm's pow; mass action's integer orders are repeated products
 * (SYM_POWI). */
#ifndef RDSPH_SYM_H
#define RDSPH_SYM_H

#include <stddef.h>
#include <stdio.h>

enum {
    SYM_CONST,
    SYM_VAR,
    SYM_ADD,
    SYM_SUB,
    SYM_MUL,
    SYM_DIV,
    SYM_NEG,
    SYM_POWI, /* integer power k by repeated multiplication (rdsph_powi) */
    SYM_POW,
    SYM_EXP,
    SYM_LOG,
    SYM_SQRT,
    SYM_SIN,
    SYM_COS,
    SYM_TAN,
    SYM_TANH,
    SYM_ERF,
    SYM_ERFC,
    SYM_ABS,
    SYM_SIGN, /* -1, 0, 1 */
    SYM_MIN,  /* a < b ? a : b */
    SYM_MAX,  /* a > b ? a : b */
    SYM_LT,   /* a < b ? 1 : 0 */
    SYM_NOPS
};

typedef struct rdsph_sym rdsph_sym;
typedef struct rdsph_sym_tape rdsph_sym_tape;

rdsph_sym *rdsph_sym_new(void);
void rdsph_sym_free(rdsph_sym *s);
/* Nonzero once a construction ran out of memory or over the node cap;
 * every constructor then returns node 0 (the constant 0). */
int rdsph_sym_failed(const rdsph_sym *s);

/* A new variable (uniform: the same over a block); its node. */
int rdsph_sym_var(rdsph_sym *s, int uniform);
int rdsph_sym_const(rdsph_sym *s, double c);
/* op applied to a (and b for binary ops); k is POWI's exponent. */
int rdsph_sym_op(rdsph_sym *s, int op, int a, int b, int k);
#define rdsph_sym_add(s, a, b)  rdsph_sym_op(s, SYM_ADD, a, b, 0)
#define rdsph_sym_sub(s, a, b)  rdsph_sym_op(s, SYM_SUB, a, b, 0)
#define rdsph_sym_mul(s, a, b)  rdsph_sym_op(s, SYM_MUL, a, b, 0)
#define rdsph_sym_div(s, a, b)  rdsph_sym_op(s, SYM_DIV, a, b, 0)
#define rdsph_sym_neg(s, a)     rdsph_sym_op(s, SYM_NEG, a, 0, 0)
#define rdsph_sym_powi(s, a, k) rdsph_sym_op(s, SYM_POWI, a, 0, k)

/* d node / d var (var: a node made by rdsph_sym_var). */
int rdsph_sym_diff(rdsph_sym *s, int node, int var);
/* The node is the constant c (returns 1 and sets *c), else 0. */
int rdsph_sym_is_const(const rdsph_sym *s, int node, double *c);
/* Whether node depends on variable var. */
int rdsph_sym_depends(const rdsph_sym *s, int node, int var);

/* Every operation with a kink (abs, sign, min, max, a comparison) under
 * the roots that varies over a block, up to max, into kinks; their count
 * (-1 when out of memory).  A kink's operands: b is -1 for abs and sign. */
int rdsph_sym_kinks(const rdsph_sym *s, const int *roots, int nroots, int *kinks, int max);
void rdsph_sym_operands(const rdsph_sym *s, int node, int *a, int *b);

/* Evaluate node at one point: vars[v] is variable v's value (variables in
 * order of creation). */
double rdsph_sym_eval1(const rdsph_sym *s, int node, const double *vars);

/* Parse text into a node.  lookup(u, name) gives the node of a name or -1
 * (unknown).  Functions: exp log sqrt sin cos tan tanh erf erfc abs min max
 * pow; '^' is a power (an integer constant exponent multiplies).  On error
 * returns -1 with a message and the 1-based column in *col. */
int rdsph_sym_parse(rdsph_sym *s, const char *text, int (*lookup)(void *u, const char *name),
                    void *u, char *msg, size_t len, int *col);
/* The same with at most max_ops operations in the text (0: no cap). */
int rdsph_sym_parse_max(rdsph_sym *s, const char *text, int (*lookup)(void *u, const char *name),
                        void *u, int max_ops, char *msg, size_t len, int *col);

/* A tape computing nout outputs (a negative entry: no output).  Variables
 * are read as the tape was told (rdsph_sym_tape_eval). */
rdsph_sym_tape *rdsph_sym_compile(const rdsph_sym *s, const int *outs, int nout);
void rdsph_sym_tape_free(rdsph_sym_tape *t);
/* The number of operations per particle (varying ones) and per call. */
void rdsph_sym_tape_size(const rdsph_sym_tape *t, int *varying, int *uniform);

/* Evaluate over n particles.  uvals[v]: variable v's value if uniform;
 * vin[v], vstride[v]: its values (vin[v][i*vstride[v]]) if varying.
 * out[o] receives output o's n values (NULL: skipped), outputs of a
 * constant 0 are not written.  Returns -1 when out of memory (a tape too
 * large for the stack), else 0. */
int rdsph_sym_tape_eval(const rdsph_sym_tape *t, size_t n, const double *uvals,
                        const double *const *vin, const size_t *vstride, double *const *out);

/* Write C statements computing the tape: uniform values first (ind1
 * indentation), then the varying ones per particle (ind2).  vname(u, v)
 * gives the C expression of variable v (at particle i if varying);
 * oname(u, o) the lvalue of output o at particle i (NULL: not written).  The uniform part is
 * written with pass 0 and the varying part with pass 1. */
void rdsph_sym_tape_emit(const rdsph_sym_tape *t, FILE *f, int pass, const char *ind,
                         const char *(*vname)(void *u, int v), const char *(*oname)(void *u, int o),
                         void *u);

#endif
