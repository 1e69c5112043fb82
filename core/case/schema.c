/* schema.c — typed, position-reporting access to YAML nodes. */
#include "schema.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAXNAME 64

static int vat(rdsph_err *e, const char *file, int line, int col, const char *fmt, va_list ap)
{
    char body[RDSPH_ERRLEN];
    vsnprintf(body, sizeof body, fmt, ap);
    return rdsph_err_at(e, RDSPH_EINPUT, file, line, col, "%s", body);
}

int rdsph_at(rdsph_err *e, const rdsph_node *n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = vat(e, n->file, n->line, n->col, fmt, ap);
    va_end(ap);
    return rc;
}

int rdsph_at_key(rdsph_err *e, const rdsph_node *map, int i, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    /* a key added by an override lives in the override, not the file */
    const rdsph_node *kid = map->kids[i];
    int from_override = kid->file != map->file;
    int rc =
        vat(e, from_override ? kid->file : map->file, from_override ? kid->line : map->kline[i],
            from_override ? kid->col : map->kcol[i], fmt, ap);
    va_end(ap);
    return rc;
}

static const char *kind_name(rdsph_node_kind k)
{
    return k == RDSPH_NODE_MAP ? "a mapping" : k == RDSPH_NODE_SEQ ? "a list" : "a value";
}

int rdsph_want(rdsph_err *e, const rdsph_node *n, rdsph_node_kind k, const char *what)
{
    if (n->kind == k)
        return 0;
    if (n->kind == RDSPH_NODE_SCALAR)
        return rdsph_at(e, n, "%s must be %s, got '%s'", what, kind_name(k), n->value);
    return rdsph_at(e, n, "%s must be %s, got %s", what, kind_name(k), kind_name(n->kind));
}

int rdsph_keys_allowed(rdsph_err *e, const rdsph_node *map, const char *what,
                       const char *const *allowed, int nallowed)
{
    for (int i = 0; i < map->n; i++) {
        int ok = 0;
        for (int j = 0; j < nallowed && !ok; j++)
            ok = strcmp(map->keys[i], allowed[j]) == 0;
        if (ok)
            continue;
        char list[1024], hint[128];
        rdsph_join(list, sizeof list, allowed, nallowed);
        return rdsph_at_key(e, map, i, "unknown key '%s' in %s%s; allowed: %s", map->keys[i], what,
                            rdsph_did_you_mean(hint, sizeof hint, map->keys[i], allowed, nallowed),
                            list);
    }
    return 0;
}

int rdsph_num(rdsph_err *e, const rdsph_node *n, const char *what, double lo, double hi,
              int open_lo, double *out)
{
    char range[128];
    if (open_lo && isinf(hi))
        snprintf(range, sizeof range, "a number > %g", lo);
    else if (isinf(lo) && isinf(hi))
        snprintf(range, sizeof range, "a number");
    else if (isinf(hi))
        snprintf(range, sizeof range, "a number >= %g", lo);
    else
        snprintf(range, sizeof range, "a number in %s%g, %g]", open_lo ? "(" : "[", lo, hi);
    if (n->kind != RDSPH_NODE_SCALAR)
        return rdsph_at(e, n, "%s must be %s, got %s", what, range, kind_name(n->kind));
    char *end;
    errno = 0;
    double v = strtod(n->value, &end);
    if (n->quoted || end == n->value || *end != 0 || errno == ERANGE || !isfinite(v))
        return rdsph_at(e, n, "%s must be %s, got '%s'", what, range, n->value);
    if (v < lo || v > hi || (open_lo && v == lo))
        return rdsph_at(e, n, "%s must be %s, got %s", what, range, n->value);
    *out = v;
    return 0;
}

int rdsph_int(rdsph_err *e, const rdsph_node *n, const char *what, long lo, long hi, long *out)
{
    if (n->kind != RDSPH_NODE_SCALAR)
        return rdsph_at(e, n, "%s must be an integer in [%ld, %ld], got %s", what, lo, hi,
                        kind_name(n->kind));
    char *end;
    errno = 0;
    long v = strtol(n->value, &end, 10);
    if (n->quoted || end == n->value || *end || errno || v < lo || v > hi)
        return rdsph_at(e, n, "%s must be an integer in [%ld, %ld], got '%s'", what, lo, hi,
                        n->value);
    *out = v;
    return 0;
}

int rdsph_bool(rdsph_err *e, const rdsph_node *n, const char *what, int *out)
{
    static const char *const t[] = {"true", "false", "yes", "no", "on", "off"};
    int idx;
    if (rdsph_choice(e, n, what, t, 6, &idx))
        return RDSPH_EINPUT;
    *out = idx % 2 == 0;
    return 0;
}

int rdsph_choice(rdsph_err *e, const rdsph_node *n, const char *what, const char *const *choices,
                 int nchoices, int *idx)
{
    char list[1024];
    rdsph_join(list, sizeof list, choices, nchoices);
    if (n->kind != RDSPH_NODE_SCALAR)
        return rdsph_at(e, n, "%s must be one of %s, got %s", what, list, kind_name(n->kind));
    for (int i = 0; i < nchoices; i++)
        if (strcmp(n->value, choices[i]) == 0) {
            *idx = i;
            return 0;
        }
    char hint[128];
    return rdsph_at(e, n, "%s: unknown value '%s'%s; allowed: %s", what, n->value,
                    rdsph_did_you_mean(hint, sizeof hint, n->value, choices, nchoices), list);
}

int rdsph_vec(rdsph_err *e, const rdsph_node *n, const char *what, int dim, double *out)
{
    if (n->kind != RDSPH_NODE_SEQ || n->n != dim)
        return rdsph_at(e, n, "%s must be a list of %d numbers (dimension is %d)", what, dim, dim);
    for (int i = 0; i < dim; i++)
        if (rdsph_num(e, n->kids[i], what, -HUGE_VAL, HUGE_VAL, 0, &out[i]))
            return RDSPH_EINPUT;
    return 0;
}

int rdsph_name(rdsph_err *e, const rdsph_node *n, const char *what, char *out)
{
    if (n->kind != RDSPH_NODE_SCALAR)
        return rdsph_at(e, n, "%s must be a name, got %s", what, kind_name(n->kind));
    const char *s = n->value;
    if (!rdsph_name_valid(s, RDSPH_NAME_DASH))
        return rdsph_at(e, n,
                        "%s '%s' is not a valid name: use letters, digits, '_' or '-', "
                        "starting with a letter, at most %d characters",
                        what, s, MAXNAME - 1);
    strcpy(out, s);
    return 0;
}
