/* sym.c — the expression DAG of sym.h: hash-consed nodes, constant folding
 * and exact simplifications as nodes are built, symbolic derivatives,
 * evaluation at a point.  The tape and the C writer are in sym_tape.c, the
 * parser in sym_parse.c. */
#include "sym_impl.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define MAX_NODES (1 << 20)

static uint64_t key_hash(int op, int a, int b, int k, double c)
{
    uint64_t bits;
    memcpy(&bits, &c, sizeof bits);
    uint64_t h = 1469598103934665603ull;
    const uint64_t w[5] = {(uint64_t)op, (uint64_t)(uint32_t)a, (uint64_t)(uint32_t)b,
                           (uint64_t)(uint32_t)k, bits};
    for (int i = 0; i < 5; i++)
        h = (h ^ w[i]) * 1099511628211ull, h ^= h >> 29;
    return h;
}

static int same(const sym_node *x, int op, int a, int b, int k, double c)
{
    return x->op == op && x->a == a && x->b == b && x->k == k && memcmp(&x->c, &c, sizeof c) == 0;
}

static int grow_hash(rdsph_sym *s)
{
    const size_t cap = s->hcap ? 2 * s->hcap : 1024;
    int *h = malloc(sizeof(int) * cap);
    if (!h)
        return -1;
    for (size_t i = 0; i < cap; i++)
        h[i] = -1;
    for (int i = 0; i < s->n; i++) {
        const sym_node *x = &s->v[i];
        if (x->op == SYM_VAR)
            continue; /* every variable is its own */
        size_t q = key_hash(x->op, x->a, x->b, x->k, x->c) & (cap - 1);
        while (h[q] >= 0)
            q = (q + 1) & (cap - 1);
        h[q] = i;
    }
    free(s->hash);
    s->hash = h, s->hcap = cap;
    return 0;
}

/* The node (op, a, b, k, c): found, or appended. */
static int intern(rdsph_sym *s, int op, int a, int b, int k, double c)
{
    if (s->err)
        return 0;
    if (2 * (size_t)(s->n + 1) > s->hcap && grow_hash(s))
        return s->err = 1, 0;
    size_t q = 0;
    if (op != SYM_VAR) {
        q = key_hash(op, a, b, k, c) & (s->hcap - 1);
        for (; s->hash[q] >= 0; q = (q + 1) & (s->hcap - 1))
            if (same(&s->v[s->hash[q]], op, a, b, k, c))
                return s->hash[q];
    }
    if (s->n >= MAX_NODES)
        return s->err = 1, 0;
    if (s->n == s->cap) {
        const int cap = s->cap ? 2 * s->cap : 256;
        sym_node *v = realloc(s->v, sizeof *v * (size_t)cap);
        if (!v)
            return s->err = 1, 0;
        s->v = v, s->cap = cap;
    }
    const int id = s->n++;
    s->v[id] = (sym_node){op, a, b, k, c, 0};
    s->v[id].uniform = op == SYM_CONST ? 1
                       : op == SYM_VAR ? 0
                                       : s->v[a].uniform && (!sym_binary(op) || s->v[b].uniform);
    if (op != SYM_VAR)
        s->hash[q] = id;
    return id;
}

rdsph_sym *rdsph_sym_new(void)
{
    rdsph_sym *s = calloc(1, sizeof *s);
    if (!s)
        return NULL;
    if (rdsph_sym_const(s, 0.0) != 0 || rdsph_sym_const(s, 1.0) != 1 || s->err) {
        rdsph_sym_free(s);
        return NULL;
    }
    return s;
}

void rdsph_sym_free(rdsph_sym *s)
{
    if (!s)
        return;
    free(s->v);
    free(s->hash);
    free(s);
}

int rdsph_sym_failed(const rdsph_sym *s)
{
    return s->err;
}

int rdsph_sym_var(rdsph_sym *s, int uniform)
{
    const int id = intern(s, SYM_VAR, 0, 0, s->nvars, 0.0);
    if (s->err)
        return 0;
    s->v[id].uniform = uniform != 0;
    s->nvars++;
    return id;
}

int rdsph_sym_const(rdsph_sym *s, double c)
{
    if (c == 0.0)
        c = 0.0; /* one zero: -0 folds into it */
    return intern(s, SYM_CONST, 0, 0, 0, c);
}

int rdsph_sym_is_const(const rdsph_sym *s, int node, double *c)
{
    if (s->v[node].op != SYM_CONST)
        return 0;
    if (c)
        *c = s->v[node].c;
    return 1;
}

#define ISC(x, val) (s->v[x].op == SYM_CONST && s->v[x].c == (val))

int rdsph_sym_op(rdsph_sym *s, int op, int a, int b, int k)
{
    if (s->err)
        return 0;
    if (!sym_binary(op))
        b = 0;
    if (op != SYM_POWI)
        k = 0;
    const int ca = s->v[a].op == SYM_CONST, cb = s->v[b].op == SYM_CONST;
    if (ca && (cb || !sym_binary(op)))
        return rdsph_sym_const(s, sym_apply(op, s->v[a].c, s->v[b].c, k));
    /* signs move out exactly: a + (-b) = a - b, (-a) b = -(a b), ... */
    const int na = s->v[a].op == SYM_NEG, nb = sym_binary(op) && s->v[b].op == SYM_NEG;
    switch (op) {
    case SYM_ADD:
        if (nb)
            return rdsph_sym_sub(s, a, s->v[b].a);
        if (na)
            return rdsph_sym_sub(s, b, s->v[a].a);
        break;
    case SYM_SUB:
        if (nb)
            return rdsph_sym_add(s, a, s->v[b].a);
        if (na)
            return rdsph_sym_neg(s, rdsph_sym_add(s, s->v[a].a, b));
        break;
    case SYM_MUL:
    case SYM_DIV:
        if (na && nb) /* (-a)(-b) = ab */
            return rdsph_sym_op(s, op, s->v[a].a, s->v[b].a, 0);
        if (na || nb)
            return rdsph_sym_neg(s, rdsph_sym_op(s, op, na ? s->v[a].a : a, nb ? s->v[b].a : b, 0));
        break;
    case SYM_NEG:
        if (s->v[a].op == SYM_SUB)
            return rdsph_sym_sub(s, s->v[a].b, s->v[a].a);
        break;
    default:
        break;
    }
    switch (op) {
    case SYM_ADD:
        if (ISC(a, 0))
            return b;
        if (ISC(b, 0))
            return a;
        if (a > b) /* x + y == y + x exactly: one node for both */
            return intern(s, op, b, a, 0, 0.0);
        break;
    case SYM_SUB:
        if (ISC(b, 0))
            return a;
        if (ISC(a, 0))
            return rdsph_sym_neg(s, b);
        if (a == b)
            return 0;
        break;
    case SYM_MUL:
        if (ISC(a, 0) || ISC(b, 0))
            return 0;
        if (ISC(a, 1))
            return b;
        if (ISC(b, 1))
            return a;
        if (ISC(a, -1))
            return rdsph_sym_neg(s, b);
        if (ISC(b, -1))
            return rdsph_sym_neg(s, a);
        if (a > b)
            return intern(s, op, b, a, 0, 0.0);
        break;
    case SYM_DIV:
        if (ISC(a, 0))
            return 0;
        if (ISC(b, 1))
            return a;
        if (ISC(b, -1))
            return rdsph_sym_neg(s, a);
        break;
    case SYM_NEG:
        if (s->v[a].op == SYM_NEG)
            return s->v[a].a;
        break;
    case SYM_POWI:
        if (k == 0)
            return 1;
        if (k == 1)
            return a;
        break;
    case SYM_POW: /* pow stays pow (libm's rounding), but for the exact x^0, x^1 */
        if (cb && s->v[b].c == 0)
            return 1;
        if (cb && s->v[b].c == 1)
            return a;
        break;
    case SYM_MIN:
    case SYM_MAX:
        if (a == b)
            return a;
        break;
    case SYM_LT:
        if (a == b)
            return 0;
        break;
    default:
        break;
    }
    return intern(s, op, a, b, k, 0.0);
}

/* ---- derivatives ---- */

static int cst(rdsph_sym *s, double c)
{
    return rdsph_sym_const(s, c);
}

static int diff(rdsph_sym *s, int x, int var, int *memo, int cap)
{
    if (s->err)
        return 0;
    if (x < cap && memo[x] >= 0)
        return memo[x];
    const sym_node nd = s->v[x]; /* copied: s->v may move */
    int r = 0;
    if (nd.op == SYM_CONST)
        r = 0;
    else if (nd.op == SYM_VAR)
        r = x == var ? 1 : 0;
    else {
        const int a = nd.a, b = nd.b;
        const int da = diff(s, a, var, memo, cap);
        const int db = sym_binary(nd.op) ? diff(s, b, var, memo, cap) : 0;
        if (da == 0 && db == 0)
            r = 0;
        else
            switch (nd.op) {
            case SYM_ADD:
                r = rdsph_sym_add(s, da, db);
                break;
            case SYM_SUB:
                r = rdsph_sym_sub(s, da, db);
                break;
            case SYM_MUL:
                r = rdsph_sym_add(s, rdsph_sym_mul(s, da, b), rdsph_sym_mul(s, a, db));
                break;
            case SYM_DIV: /* (da - (a/b) db) / b */
                r = rdsph_sym_div(s, rdsph_sym_sub(s, da, rdsph_sym_mul(s, x, db)), b);
                break;
            case SYM_NEG:
                r = rdsph_sym_neg(s, da);
                break;
            case SYM_POWI:
                r = rdsph_sym_mul(s, rdsph_sym_mul(s, cst(s, nd.k), rdsph_sym_powi(s, a, nd.k - 1)),
                                  da);
                break;
            case SYM_POW: {
                double e;
                if (rdsph_sym_is_const(s, b, &e))
                    r = rdsph_sym_mul(
                        s, rdsph_sym_mul(s, b, rdsph_sym_op(s, SYM_POW, a, cst(s, e - 1), 0)), da);
                else
                    r = rdsph_sym_mul(
                        s, x,
                        rdsph_sym_add(s, rdsph_sym_mul(s, db, rdsph_sym_op(s, SYM_LOG, a, 0, 0)),
                                      rdsph_sym_div(s, rdsph_sym_mul(s, b, da), a)));
                break;
            }
            case SYM_EXP:
                r = rdsph_sym_mul(s, x, da);
                break;
            case SYM_LOG:
                r = rdsph_sym_div(s, da, a);
                break;
            case SYM_SQRT:
                r = rdsph_sym_div(s, da, rdsph_sym_mul(s, cst(s, 2), x));
                break;
            case SYM_SIN:
                r = rdsph_sym_mul(s, rdsph_sym_op(s, SYM_COS, a, 0, 0), da);
                break;
            case SYM_COS:
                r = rdsph_sym_neg(s, rdsph_sym_mul(s, rdsph_sym_op(s, SYM_SIN, a, 0, 0), da));
                break;
            case SYM_TAN:
                r = rdsph_sym_mul(s, rdsph_sym_add(s, 1, rdsph_sym_mul(s, x, x)), da);
                break;
            case SYM_TANH:
                r = rdsph_sym_mul(s, rdsph_sym_sub(s, 1, rdsph_sym_mul(s, x, x)), da);
                break;
            case SYM_ERF:
            case SYM_ERFC: {
                const int g = rdsph_sym_mul(
                    s, cst(s, 2 / sqrt(M_PI)),
                    rdsph_sym_op(s, SYM_EXP, rdsph_sym_neg(s, rdsph_sym_mul(s, a, a)), 0, 0));
                r = rdsph_sym_mul(s, nd.op == SYM_ERF ? g : rdsph_sym_neg(s, g), da);
                break;
            }
            case SYM_ABS:
                r = rdsph_sym_mul(s, rdsph_sym_op(s, SYM_SIGN, a, 0, 0), da);
                break;
            case SYM_MIN:
            case SYM_MAX: {
                /* the derivative of the operand that is taken */
                const int pick = nd.op == SYM_MIN ? rdsph_sym_op(s, SYM_LT, a, b, 0)
                                                  : rdsph_sym_op(s, SYM_LT, b, a, 0);
                r = da == db ? da
                             : rdsph_sym_add(s, rdsph_sym_mul(s, pick, da),
                                             rdsph_sym_mul(s, rdsph_sym_sub(s, 1, pick), db));
                break;
            }
            default: /* SIGN, LT: piecewise constant */
                r = 0;
                break;
            }
    }
    if (x < cap)
        memo[x] = r;
    return r;
}

int rdsph_sym_diff(rdsph_sym *s, int node, int var)
{
    const int cap = s->n; /* nodes made while differentiating are not revisited */
    int *memo = malloc(sizeof(int) * (size_t)cap);
    if (!memo)
        return s->err = 1, 0;
    for (int i = 0; i < cap; i++)
        memo[i] = -1;
    const int r = diff(s, node, var, memo, cap);
    free(memo);
    return s->err ? 0 : r;
}

/* ---- queries ---- */

/* Mark the nodes under root in mark[] (1), iteratively. */
int rdsph_sym_reach(const rdsph_sym *s, const int *roots, int nroots, unsigned char *mark)
{
    int *stack = malloc(sizeof(int) * (size_t)(s->n + 1));
    if (!stack)
        return -1;
    memset(mark, 0, (size_t)s->n);
    int top = 0;
    for (int r = 0; r < nroots; r++)
        if (roots[r] >= 0 && !mark[roots[r]])
            mark[roots[r]] = 1, stack[top++] = roots[r];
    while (top) {
        const sym_node *x = &s->v[stack[--top]];
        if (x->op == SYM_CONST || x->op == SYM_VAR)
            continue;
        if (!mark[x->a])
            mark[x->a] = 1, stack[top++] = x->a;
        if (sym_binary(x->op) && !mark[x->b])
            mark[x->b] = 1, stack[top++] = x->b;
    }
    free(stack);
    return 0;
}

int rdsph_sym_depends(const rdsph_sym *s, int node, int var)
{
    unsigned char *mark = malloc((size_t)s->n);
    if (!mark || rdsph_sym_reach(s, &node, 1, mark)) {
        free(mark);
        return 1; /* out of memory: say yes, the safe answer for a sparsity */
    }
    const int r = mark[var];
    free(mark);
    return r;
}

int rdsph_sym_kinks(const rdsph_sym *s, const int *roots, int nroots, int *kinks, int max)
{
    unsigned char *mark = malloc((size_t)s->n);
    int k = 0;
    if (!mark || rdsph_sym_reach(s, roots, nroots, mark)) {
        free(mark);
        return -1;
    }
    for (int i = 0; i < s->n && k < max; i++) {
        const int op = s->v[i].op;
        if (mark[i] && !s->v[i].uniform &&
            (op == SYM_ABS || op == SYM_SIGN || op == SYM_MIN || op == SYM_MAX || op == SYM_LT))
            kinks[k++] = i;
    }
    free(mark);
    return k;
}

void rdsph_sym_operands(const rdsph_sym *s, int node, int *a, int *b)
{
    *a = s->v[node].a;
    *b = sym_binary(s->v[node].op) ? s->v[node].b : -1;
}

double rdsph_sym_eval1(const rdsph_sym *s, int node, const double *vars)
{
    unsigned char *mark = malloc((size_t)s->n);
    double *val = malloc(sizeof(double) * (size_t)(node + 1));
    double r = NAN;
    if (mark && val && !rdsph_sym_reach(s, &node, 1, mark)) {
        for (int i = 0; i <= node; i++) {
            if (!mark[i])
                continue;
            const sym_node *x = &s->v[i];
            val[i] = x->op == SYM_CONST ? x->c
                     : x->op == SYM_VAR
                         ? vars[x->k]
                         : sym_apply(x->op, val[x->a], sym_binary(x->op) ? val[x->b] : 0, x->k);
        }
        r = val[node];
    }
    free(mark);
    free(val);
    return r;
}
