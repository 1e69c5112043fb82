/* expr.c — recursive-descent parser and evaluator for initial-field
 * expressions (see expr.h).  Grammar:
 *   expr := term (('+'|'-') term)*     term := unary (('*'|'/') unary)*
 *   unary := '-' unary | power          power := atom ('^' unary)?
 *   atom := number | name | name '(' expr (',' expr)* ')' | '(' expr ')' */
#include "expr.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { E_NUM, E_VAR, E_NEG, E_ADD, E_SUB, E_MUL, E_DIV, E_POW, E_FN };
enum { V_X, V_Y, V_Z, V_R, V_THETA, V_PHI };

struct rdsph_expr {
    int op, var, fn;
    double num;
    struct rdsph_expr *a, *b;
};

typedef struct parser {
    const char *s, *p;
    char *msg;
    size_t len;
    int err;
    int depth, nodes; /* nesting now, operations so far: both capped */
} parser;

/* Caps that keep parsing and evaluation (both recursive) far from the
 * stack's end, whatever the input: an initial field needs neither. */
#define MAX_DEPTH 64
#define MAX_NODES 2000

static const char *const fnames[] = {"sin", "cos",  "tan", "exp",  "log", "sqrt",
                                     "abs", "tanh", "erf", "erfc", "min", "max"};
#define NFN ((int)(sizeof fnames / sizeof fnames[0]))

static void fail(parser *ps, const char *what)
{
    if (!ps->err)
        snprintf(ps->msg, ps->len, "column %d: %s", (int)(ps->p - ps->s) + 1, what);
    ps->err = 1;
}

static rdsph_expr *node_in(parser *ps, int op, rdsph_expr *a, rdsph_expr *b)
{
    if (++ps->nodes > MAX_NODES) {
        char m[96];
        snprintf(m, sizeof m, "the expression has more than %d operations", MAX_NODES);
        fail(ps, m);
    }
    rdsph_expr *e = ps->err ? NULL : calloc(1, sizeof *e);
    if (!e) {
        rdsph_expr_free(a);
        rdsph_expr_free(b);
        if (!ps->err)
            fail(ps, "out of memory");
        return NULL;
    }
    e->op = op, e->a = a, e->b = b;
    return e;
}
#define node(op, a, b) node_in(ps, op, a, b)

/* Enter one level of nesting; 0 when too deep (the error is set). */
static int enter(parser *ps)
{
    if (++ps->depth <= MAX_DEPTH)
        return 1;
    char m[96];
    snprintf(m, sizeof m, "the expression nests deeper than %d levels", MAX_DEPTH);
    fail(ps, m);
    return 0;
}

static void skip(parser *ps)
{
    while (isspace((unsigned char)*ps->p))
        ps->p++;
}

static rdsph_expr *parse_expr(parser *ps);

static rdsph_expr *parse_atom(parser *ps)
{
    skip(ps);
    if (*ps->p == '(') {
        ps->p++;
        rdsph_expr *e = parse_expr(ps);
        skip(ps);
        if (*ps->p != ')')
            fail(ps, "expected ')'");
        else
            ps->p++;
        return e;
    }
    if (isdigit((unsigned char)*ps->p) || *ps->p == '.') {
        char *end;
        double v = strtod(ps->p, &end);
        ps->p = end;
        rdsph_expr *e = node(E_NUM, NULL, NULL);
        if (e)
            e->num = v;
        return e;
    }
    if (isalpha((unsigned char)*ps->p)) {
        char name[32];
        int n = 0;
        while ((isalnum((unsigned char)*ps->p) || *ps->p == '_') && n < 31)
            name[n++] = *ps->p++;
        name[n] = 0;
        skip(ps);
        if (*ps->p == '(') {
            int f = -1;
            for (int i = 0; i < NFN; i++)
                if (!strcmp(name, fnames[i]))
                    f = i;
            if (f < 0) {
                fail(ps, "unknown function (allowed: sin cos tan exp log sqrt abs tanh erf erfc "
                         "min max)");
                return NULL;
            }
            ps->p++;
            rdsph_expr *a = parse_expr(ps), *b = NULL;
            skip(ps);
            if (f >= 10) {
                if (*ps->p != ',')
                    fail(ps, "min and max take two arguments");
                else {
                    ps->p++;
                    b = parse_expr(ps);
                    skip(ps);
                }
            }
            if (*ps->p != ')')
                fail(ps, "expected ')'");
            else
                ps->p++;
            rdsph_expr *e = node(E_FN, a, b);
            if (e)
                e->fn = f;
            return e;
        }
        static const char *const vars[] = {"x", "y", "z", "r", "theta", "phi"};
        for (int i = 0; i < 6; i++)
            if (!strcmp(name, vars[i])) {
                rdsph_expr *e = node(E_VAR, NULL, NULL);
                if (e)
                    e->var = i;
                return e;
            }
        if (!strcmp(name, "pi")) {
            rdsph_expr *e = node(E_NUM, NULL, NULL);
            if (e)
                e->num = M_PI;
            return e;
        }
        ps->p -= n;
        fail(ps, "unknown name (variables: x y z r theta phi pi)");
        return NULL;
    }
    fail(ps, *ps->p ? "unexpected character" : "unexpected end of expression");
    return NULL;
}

static rdsph_expr *parse_unary(parser *ps);

static rdsph_expr *parse_power(parser *ps)
{
    rdsph_expr *a = parse_atom(ps);
    skip(ps);
    if (*ps->p == '^') {
        ps->p++;
        return node(E_POW, a, parse_unary(ps));
    }
    return a;
}

static rdsph_expr *parse_unary(parser *ps)
{
    if (ps->err || !enter(ps))
        return NULL;
    rdsph_expr *r;
    skip(ps);
    if (*ps->p == '-') {
        ps->p++;
        r = node(E_NEG, parse_unary(ps), NULL);
    } else if (*ps->p == '+') {
        ps->p++;
        r = parse_unary(ps);
    } else
        r = parse_power(ps);
    ps->depth--;
    return r;
}

static rdsph_expr *parse_term(parser *ps)
{
    rdsph_expr *a = parse_unary(ps);
    for (; !ps->err;) {
        skip(ps);
        char c = *ps->p;
        if (c != '*' && c != '/')
            break;
        ps->p++;
        a = node(c == '*' ? E_MUL : E_DIV, a, parse_unary(ps));
    }
    return a;
}

static rdsph_expr *parse_expr(parser *ps)
{
    if (ps->err || !enter(ps))
        return NULL;
    rdsph_expr *a = parse_term(ps);
    for (; !ps->err;) {
        skip(ps);
        char c = *ps->p;
        if (c != '+' && c != '-')
            break;
        ps->p++;
        a = node(c == '+' ? E_ADD : E_SUB, a, parse_term(ps));
    }
    ps->depth--;
    return a;
}

rdsph_expr *rdsph_expr_parse(const char *text, char *msg, size_t len)
{
    parser ps = {text, text, msg, len, 0, 0, 0};
    rdsph_expr *e = parse_expr(&ps);
    skip(&ps);
    if (!ps.err && *ps.p)
        fail(&ps, "unexpected text after the expression");
    if (ps.err) {
        rdsph_expr_free(e);
        return NULL;
    }
    return e;
}

double rdsph_expr_eval(const rdsph_expr *e, const double *x, int dim)
{
    switch (e->op) {
    case E_NUM:
        return e->num;
    case E_VAR:
        switch (e->var) {
        case V_X:
            return x[0];
        case V_Y:
            return x[1];
        case V_Z:
            return dim == 3 ? x[2] : 0;
        case V_R:
            return dim == 3 ? sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) : hypot(x[0], x[1]);
        case V_THETA:
            return dim == 3 ? atan2(hypot(x[0], x[1]), x[2]) : atan2(x[1], x[0]);
        default:
            return atan2(x[1], x[0]);
        }
    case E_NEG:
        return -rdsph_expr_eval(e->a, x, dim);
    case E_ADD:
        return rdsph_expr_eval(e->a, x, dim) + rdsph_expr_eval(e->b, x, dim);
    case E_SUB:
        return rdsph_expr_eval(e->a, x, dim) - rdsph_expr_eval(e->b, x, dim);
    case E_MUL:
        return rdsph_expr_eval(e->a, x, dim) * rdsph_expr_eval(e->b, x, dim);
    case E_DIV:
        return rdsph_expr_eval(e->a, x, dim) / rdsph_expr_eval(e->b, x, dim);
    case E_POW:
        return pow(rdsph_expr_eval(e->a, x, dim), rdsph_expr_eval(e->b, x, dim));
    default: {
        double a = rdsph_expr_eval(e->a, x, dim), b = e->b ? rdsph_expr_eval(e->b, x, dim) : 0;
        switch (e->fn) {
        case 0:
            return sin(a);
        case 1:
            return cos(a);
        case 2:
            return tan(a);
        case 3:
            return exp(a);
        case 4:
            return log(a);
        case 5:
            return sqrt(a);
        case 6:
            return fabs(a);
        case 7:
            return tanh(a);
        case 8:
            return erf(a);
        case 9:
            return erfc(a);
        case 10:
            return fmin(a, b);
        default:
            return fmax(a, b);
        }
    }
    }
}

void rdsph_expr_free(rdsph_expr *e)
{
    if (!e)
        return;
    rdsph_expr_free(e->a);
    rdsph_expr_free(e->b);
    free(e);
}
