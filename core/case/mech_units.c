/* mech_units.c — values with units in a mechanism ("2.0e6 cm^3/mol/s"):
 * a unit is a product of powers of m cm mm um nm km L (length), mol kmol
 * mmol umol (amount), kg g mg (mass), s ms us min h (time); the case says
 * in which units its lengths, quantities and times are (the mechanism's
 * 'units'), a value is converted into them, and its dimension is checked
 * against what its place needs (a rate constant of a given order). */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mech_impl.h"

static const struct {
    const char *name;
    int dim; /* MD_L, MD_N, MD_M, MD_T */
    int pow;
    double si;
} units[] = {
    {"m", MD_L, 1, 1},      {"cm", MD_L, 1, 1e-2},   {"mm", MD_L, 1, 1e-3},   {"um", MD_L, 1, 1e-6},
    {"nm", MD_L, 1, 1e-9},  {"km", MD_L, 1, 1e3},    {"L", MD_L, 3, 1e-3},    {"mol", MD_N, 1, 1},
    {"kmol", MD_N, 1, 1e3}, {"mmol", MD_N, 1, 1e-3}, {"umol", MD_N, 1, 1e-6}, {"kg", MD_M, 1, 1},
    {"g", MD_M, 1, 1e-3},   {"mg", MD_M, 1, 1e-6},   {"s", MD_T, 1, 1},       {"ms", MD_T, 1, 1e-3},
    {"us", MD_T, 1, 1e-6},  {"min", MD_T, 1, 60},    {"h", MD_T, 1, 3600}};
#define NUNITS ((int)(sizeof units / sizeof units[0]))

int rdsph_mech_unit_parse(const char *s, mech_dim *d, char *msg, size_t len)
{
    memset(d, 0, sizeof *d);
    d->f = 1;
    int sign = 1, any = 0;
    const char *p = s;
    for (;;) {
        while (isspace((unsigned char)*p))
            p++;
        if (!*p)
            break;
        if (*p == '*' || *p == '/') {
            if (!any) {
                snprintf(msg, len, "a unit cannot start with '%c'", *p);
                return -1;
            }
            sign = *p == '/' ? -1 : sign;
            p++;
            continue;
        }
        char name[16];
        int k = 0;
        while ((isalnum((unsigned char)*p)) && k < 15)
            name[k++] = *p++;
        name[k] = 0;
        int e = 1;
        if (*p == '^') {
            char *end;
            const long v = strtol(p + 1, &end, 10);
            if (end == p + 1 || v < -12 || v > 12) {
                snprintf(msg, len, "'^' in a unit takes an integer in [-12, 12]");
                return -1;
            }
            e = (int)v, p = end;
        }
        if (!strcmp(name, "1") && e == 1) {
            any = 1;
            continue;
        }
        int u = -1;
        for (int i = 0; i < NUNITS; i++)
            if (!strcmp(units[i].name, name))
                u = i;
        if (u < 0) {
            snprintf(msg, len,
                     "unknown unit '%s' (allowed: m cm mm um nm km L, mol kmol mmol umol, kg g "
                     "mg, s ms us min h, with ^N, * and /)",
                     name);
            return -1;
        }
        d->e[units[u].dim] += sign * e * units[u].pow;
        d->f *= pow(units[u].si, sign * e);
        any = 1;
    }
    if (!any) {
        snprintf(msg, len, "empty unit");
        return -1;
    }
    return 0;
}

void rdsph_mech_dim_text(const mech_dim *d, char *buf, size_t len)
{
    static const char *const nm[MD_N_DIMS] = {"length", "amount", "mass", "time"};
    size_t o = 0;
    buf[0] = 0;
    for (int i = 0; i < MD_N_DIMS && o < len; i++) {
        if (!d->e[i])
            continue;
        o += (size_t)snprintf(buf + o, len - o, "%s%s", o ? " " : "", nm[i]);
        if (d->e[i] != 1 && o < len)
            o += (size_t)snprintf(buf + o, len - o, "^%d", d->e[i]);
    }
    if (!o)
        snprintf(buf, len, "dimensionless");
}

/* A number, or "VALUE UNIT" converted to the case's units with dimension
 * want (NULL: any, the number as given). */
int rdsph_mech_value(const rdsph_mech *m, rdsph_err *e, const rdsph_node *n, const char *what,
                     const mech_dim *want, double *out)
{
    if (n->kind != RDSPH_NODE_SCALAR)
        return rdsph_at(e, n, "%s must be a number or \"VALUE UNIT\"", what);
    char *end;
    const double v = strtod(n->value, &end);
    if (end == n->value || !isfinite(v))
        return rdsph_at(e, n, "%s = '%s' is not a number", what, n->value);
    while (isspace((unsigned char)*end))
        end++;
    if (!*end) {
        *out = v;
        return 0;
    }
    if (!m->has_units)
        return rdsph_at(e, n,
                        "%s has a unit ('%s'): say in which units the case's lengths, "
                        "quantities and times are, e.g. units: {length: m, quantity: mol, time: "
                        "s} in the mechanism",
                        what, end);
    mech_dim d;
    char msg[256];
    if (rdsph_mech_unit_parse(end, &d, msg, sizeof msg))
        return rdsph_at(e, n, "%s: %s", what, msg);
    /* the case's quantity is an amount or a mass: the other is no quantity */
    const int q = m->cu_mass ? MD_M : MD_N, other = m->cu_mass ? MD_N : MD_M;
    if (d.e[other])
        return rdsph_at(e, n, "%s is in '%s', but the case's quantities are %s (units.quantity)",
                        what, end, m->cu_mass ? "masses" : "amounts");
    if (want) {
        mech_dim got = d;
        got.e[MD_N] = got.e[MD_M] = 0;
        got.e[MD_N] = d.e[q];
        int same = 1;
        for (int i = 0; i < MD_N_DIMS; i++)
            same &= got.e[i] == want->e[i];
        if (!same) {
            char g[96], w[96];
            rdsph_mech_dim_text(&got, g, sizeof g);
            rdsph_mech_dim_text(want, w, sizeof w);
            return rdsph_at(e, n, "%s has units '%s' (%s); it needs %s", what, end, g, w);
        }
    }
    *out = v * d.f /
           (pow(m->cu[MD_L], d.e[MD_L]) * pow(m->cu[q], d.e[q]) * pow(m->cu[MD_T], d.e[MD_T]));
    return 0;
}

/* The mechanism's units: {length, quantity, time, activation-energy}. */
int rdsph_mech_units(rdsph_mech *m, rdsph_err *e, const rdsph_node *v, char *eaunit, size_t len)
{
    static const char *const keys[] = {"length", "quantity", "time", "activation-energy"};
    TRY(rdsph_want(e, v, RDSPH_NODE_MAP, "'units' ({length, quantity, time, activation-energy})"));
    TRY(rdsph_keys_allowed(e, v, "the mechanism's units", keys, 4));
    static const int dims[3] = {MD_L, -1, MD_T};
    int n = 0;
    for (int k = 0; k < 3; k++) {
        const rdsph_node *u = rdsph_node_get((rdsph_node *)v, keys[k]);
        if (!u)
            continue;
        n++;
        TRY(rdsph_want(e, u, RDSPH_NODE_SCALAR, keys[k]));
        mech_dim d;
        char msg[256];
        if (rdsph_mech_unit_parse(u->value, &d, msg, sizeof msg))
            return rdsph_at(e, u, "units.%s: %s", keys[k], msg);
        int single = 1, which = -1;
        for (int i = 0; i < MD_N_DIMS; i++)
            if (d.e[i])
                single &= d.e[i] == 1 && which < 0, which = i;
        const int ok = single && (dims[k] >= 0 ? which == dims[k] : which == MD_N || which == MD_M);
        if (!ok)
            return rdsph_at(e, u, "units.%s = '%s' is not a unit of %s", keys[k], u->value,
                            k == 0   ? "length"
                            : k == 1 ? "amount or mass"
                                     : "time");
        if (k == 1)
            m->cu_mass = which == MD_M, m->cu[which] = d.f;
        else
            m->cu[dims[k]] = d.f;
    }
    if (n && n < 3)
        return rdsph_at(e, v, "the mechanism's units need all of length, quantity and time");
    m->has_units = n == 3;
    const rdsph_node *u = rdsph_node_get((rdsph_node *)v, "activation-energy");
    if (u) {
        TRY(rdsph_want(e, u, RDSPH_NODE_SCALAR, "'activation-energy'"));
        snprintf(eaunit, len, "%s", u->value);
    }
    return 0;
}

/* "2.0 cm^3/mol/s": a number followed by text */
int rdsph_mech_has_unit(const char *s)
{
    char *end;
    strtod(s, &end);
    if (end == s)
        return 0;
    while (isspace((unsigned char)*end))
        end++;
    return *end != 0;
}

/* A rate constant given with a unit, once the orders are known: its value
 * in the case's units, checked against the dimension mass action needs. */
int rdsph_mech_rate_units(const rdsph_mech *m, rdsph_err *e, mech_rate *r, const mech_term *t,
                          int nt)
{
    if (!r->unit)
        return 0;
    for (int q = 0; q < nt; q++)
        if (t[q].order != floor(t[q].order))
            return rdsph_at(e, r->unit, "a rate constant with a unit needs integer orders");
    mech_dim want = {{0}, 1};
    want.e[MD_L] = m->kind == RDSPH_MODEL_BULK ? -3 : -2;
    want.e[MD_N] = 1;
    want.e[MD_T] = -1;
    for (int q = 0; q < nt; q++) {
        want.e[MD_L] += (int)lround(t[q].order) * (t[q].form == F_GAS ? 3 : 2);
        want.e[MD_N] -= (int)lround(t[q].order);
    }
    double v;
    TRY(rdsph_mech_value(
        m, e, r->unit,
        r->kind == RATE_ARRHENIUS ? "pre-exponential factor 'A'" : "rate constant 'k'", &want, &v));
    if (!(v >= 0))
        return rdsph_at(e, r->unit, "a rate constant must be >= 0, got %g", v);
    if (r->kind == RATE_ARRHENIUS)
        r->k *= v, r->A = v;
    else
        r->k = v;
    return 0;
}
