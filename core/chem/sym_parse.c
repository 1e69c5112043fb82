/* sym_parse.c — text to sym nodes.  Grammar (as the case's expressions):
 *   expr := term (('+'|'-') term)*     term := unary (('*'|'/') unary)*
 *   unary := '-' unary | power          power := atom ('^' unary)?
 *   atom := number | name | name '(' expr (',' expr)* ')' | '(' expr ')' */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sym_impl.h"

#define MAX_DEPTH 64

typedef struct parser {
    rdsph_sym *s;
    const char *text, *p;
    int (*lookup)(void *u, const char *name);
    void *u;
    char *msg;
    size_t len;
    int col, err, depth;
    int ops, max_ops; /* operations parsed; the cap (0: none) */
} parser;

static const struct {
    const char *name;
    int op, nargs;
} fns[] = {{"exp", SYM_EXP, 1},   {"log", SYM_LOG, 1}, {"sqrt", SYM_SQRT, 1}, {"sin", SYM_SIN, 1},
           {"cos", SYM_COS, 1},   {"tan", SYM_TAN, 1}, {"tanh", SYM_TANH, 1}, {"erf", SYM_ERF, 1},
           {"erfc", SYM_ERFC, 1}, {"abs", SYM_ABS, 1}, {"min", SYM_MIN, 2},   {"max", SYM_MAX, 2},
           {"pow", SYM_POW, 2}};
#define NFNS ((int)(sizeof fns / sizeof fns[0]))

static int fail_at(parser *ps, const char *at, const char *what)
{
    if (!ps->err) {
        snprintf(ps->msg, ps->len, "%s", what);
        ps->col = (int)(at - ps->text) + 1;
    }
    ps->err = 1;
    return 0;
}

/* One more operation; 0 when over the cap (the error is set). */
static int count(parser *ps)
{
    if (!ps->max_ops || ++ps->ops <= ps->max_ops)
        return 1;
    char m[96];
    snprintf(m, sizeof m, "the expression has more than %d operations", ps->max_ops);
    return fail_at(ps, ps->p, m);
}

static void skip(parser *ps)
{
    while (isspace((unsigned char)*ps->p))
        ps->p++;
}

static int parse_expr(parser *ps);

static int parse_call(parser *ps, const char *at, const char *name)
{
    int f = -1;
    for (int i = 0; i < NFNS; i++)
        if (!strcmp(name, fns[i].name))
            f = i;
    if (f < 0)
        return fail_at(ps, at,
                       "unknown function (allowed: exp log sqrt sin cos tan tanh erf erfc abs "
                       "min max pow)");
    ps->p++; /* '(' */
    if (!count(ps))
        return 0;
    int a = parse_expr(ps), b = 0;
    skip(ps);
    if (fns[f].nargs == 2) {
        if (*ps->p != ',')
            return fail_at(ps, ps->p, "this function takes two arguments: expected ','");
        ps->p++;
        b = parse_expr(ps);
        skip(ps);
    }
    if (*ps->p != ')')
        return fail_at(ps, ps->p, "expected ')'");
    ps->p++;
    return rdsph_sym_op(ps->s, fns[f].op, a, b, 0);
}

static int parse_atom(parser *ps)
{
    skip(ps);
    const char *at = ps->p;
    if (*ps->p == '(') {
        ps->p++;
        const int e = parse_expr(ps);
        skip(ps);
        if (*ps->p != ')')
            return fail_at(ps, ps->p, "expected ')'");
        ps->p++;
        return e;
    }
    if (isdigit((unsigned char)*ps->p) || *ps->p == '.') {
        char *end;
        const double v = strtod(ps->p, &end);
        if (end == ps->p)
            return fail_at(ps, at, "expected a number");
        if (!isfinite(v))
            return fail_at(ps, at, "a number out of the range of doubles");
        ps->p = end;
        return rdsph_sym_const(ps->s, v);
    }
    if (isalpha((unsigned char)*ps->p) || *ps->p == '_') {
        char name[64];
        size_t n = 0;
        while (isalnum((unsigned char)*ps->p) || *ps->p == '_') {
            if (n + 1 >= sizeof name)
                return fail_at(ps, at, "name longer than 63 characters");
            name[n++] = *ps->p++;
        }
        name[n] = 0;
        skip(ps);
        if (*ps->p == '(')
            return parse_call(ps, at, name);
        if (!strcmp(name, "pi"))
            return rdsph_sym_const(ps->s, M_PI);
        const int id = ps->lookup(ps->u, name);
        if (id < 0) {
            char m[160];
            snprintf(m, sizeof m, "unknown name '%s'", name);
            return fail_at(ps, at, m);
        }
        return id;
    }
    return fail_at(ps, at, *ps->p ? "unexpected character" : "unexpected end of expression");
}

static int parse_unary(parser *ps);

static int parse_power(parser *ps)
{
    const int a = parse_atom(ps);
    skip(ps);
    if (ps->err || *ps->p != '^')
        return a;
    ps->p++;
    if (!count(ps))
        return 0;
    return rdsph_sym_op(ps->s, SYM_POW, a, parse_unary(ps), 0);
}

static int parse_unary(parser *ps)
{
    if (ps->err)
        return 0;
    if (++ps->depth > MAX_DEPTH)
        return fail_at(ps, ps->p, "the expression nests deeper than 64 levels");
    int r;
    skip(ps);
    if (*ps->p == '-') {
        ps->p++;
        r = count(ps) ? rdsph_sym_neg(ps->s, parse_unary(ps)) : 0;
    } else if (*ps->p == '+') {
        ps->p++;
        r = parse_unary(ps);
    } else
        r = parse_power(ps);
    ps->depth--;
    return r;
}

static int parse_term(parser *ps)
{
    int a = parse_unary(ps);
    for (; !ps->err;) {
        skip(ps);
        const char c = *ps->p;
        if (c != '*' && c != '/')
            break;
        ps->p++;
        if (!count(ps))
            break;
        const int b = parse_unary(ps);
        a = rdsph_sym_op(ps->s, c == '*' ? SYM_MUL : SYM_DIV, a, b, 0);
    }
    return a;
}

static int parse_expr(parser *ps)
{
    if (ps->err)
        return 0;
    if (++ps->depth > MAX_DEPTH)
        return fail_at(ps, ps->p, "the expression nests deeper than 64 levels");
    int a = parse_term(ps);
    for (; !ps->err;) {
        skip(ps);
        const char c = *ps->p;
        if (c != '+' && c != '-')
            break;
        ps->p++;
        if (!count(ps))
            break;
        const int b = parse_term(ps);
        a = rdsph_sym_op(ps->s, c == '+' ? SYM_ADD : SYM_SUB, a, b, 0);
    }
    ps->depth--;
    return a;
}

int rdsph_sym_parse(rdsph_sym *s, const char *text, int (*lookup)(void *u, const char *name),
                    void *u, char *msg, size_t len, int *col)
{
    return rdsph_sym_parse_max(s, text, lookup, u, 0, msg, len, col);
}

int rdsph_sym_parse_max(rdsph_sym *s, const char *text, int (*lookup)(void *u, const char *name),
                        void *u, int max_ops, char *msg, size_t len, int *col)
{
    parser ps = {s, text, text, lookup, u, msg, len, 0, 0, 0, 0, max_ops};
    const int e = parse_expr(&ps);
    skip(&ps);
    if (!ps.err && *ps.p)
        fail_at(&ps, ps.p, "unexpected text after the expression");
    if (!ps.err && rdsph_sym_failed(s))
        fail_at(&ps, text, "the expression is too large (out of memory)");
    if (ps.err) {
        *col = ps.col;
        return -1;
    }
    return e;
}
