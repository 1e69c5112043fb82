/* conformance.c — the battery `rdsph check-plugin` runs over a reaction
 * model, in the manner of SUNDIALS' test_nvector.c: one PASS/FAIL line per
 * check so that any failure is uniquely identified.
 *
 * Checks: the loader checks; the analytic Jacobian against central finite
 * differences at NSTATES seeded random states; the declared coupling is
 * honest both ways; outputs are finite; results do not depend on the block
 * size or on the number of threads; a declared equilibrium has |S| <= 1e-12;
 * default parameters pass the model's own validator. */
#include "conformance.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

static unsigned long long rng_state;
double rdsph_cf_urand(void) /* xorshift64*, seeded: reproducible states */
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return (double)((rng_state * 2685821657736338717ULL) >> 11) * 0x1.0p-53;
}

/* What the battery's child process shares with its parent: the plugin
 * function being called (so a crash, an exit or a hang is named), the
 * counts and the model, and whether the battery ran to its end. */
probe *rdsph_cf_sh; /* NULL: not isolated */

void rdsph_cf_calling(const char *fn)
{
    if (rdsph_cf_sh)
        snprintf(rdsph_cf_sh->fn, sizeof rdsph_cf_sh->fn, "%s", fn);
}

void rdsph_cf_report(battery *b, const char *name, int pass, const char *detail)
{
    b->nchecks++;
    b->nfail += !pass;
    if (rdsph_cf_sh)
        rdsph_cf_sh->nchecks = b->nchecks, rdsph_cf_sh->nfail = b->nfail;
    if (b->json) {
        fprintf(b->out, "%s{\"check\": \"%s\", \"pass\": %s, \"detail\": \"",
                b->nchecks > 1 ? ",\n    " : "\n    ", name, pass ? "true" : "false");
        for (const char *c = detail; *c; c++) {
            if (*c == '"' || *c == '\\')
                fputc('\\', b->out);
            fputc(*c, b->out);
        }
        fputs("\"}", b->out);
    } else {
        fprintf(b->out, "%s %s: %s\n", pass ? "PASS" : "FAIL", name, detail);
    }
}

static double draw_param(const rdsph_model_param *q)
{
    double lo = q->min, hi = q->max;
    if (isfinite(lo) && isfinite(hi))
        return lo + (hi - lo) * rdsph_cf_urand();
    double ref = (!q->required && q->def != 0.0) ? fabs(q->def) : 1.0;
    if (lo >= 0.0) /* positive: log-uniform over two decades around ref */
        return fmax(lo, ref * pow(10.0, 2.0 * rdsph_cf_urand() - 1.0));
    return ref * (2.0 * rdsph_cf_urand() - 1.0);
}

void rdsph_cf_draw_params(battery *b, double *p)
{
    char msg[256];
    for (int tries = 0; tries < 50; tries++) {
        for (int k = 0; k < b->np; k++)
            p[k] = draw_param(&b->m->params[k]);
        if (!b->m->validate ||
            (rdsph_cf_calling("validate()"), b->m->validate)(p, msg, sizeof msg) == 0)
            return;
        /* a validator may want whole numbers (exponents): try those */
        for (int k = 0; k < b->np; k++)
            if (isfinite(b->m->params[k].min) && isfinite(b->m->params[k].max))
                p[k] = round(p[k]);
        if ((rdsph_cf_calling("validate()"), b->m->validate)(p, msg, sizeof msg) == 0)
            return;
    }
    for (int k = 0; k < b->np; k++) /* fall back to the defaults */
        p[k] = b->m->params[k].required ? 1.0 : b->m->params[k].def;
}

void rdsph_cf_fmt_state(battery *b, size_t s, char *buf, size_t len)
{
    size_t u = 0;
    for (int a = 0; a < b->ns && u < len; a++)
        u += (size_t)snprintf(buf + u, len - u, "%sC_%s=%.6g G_%s=%.6g", a ? " " : "",
                              b->m->slots[a].name, b->C[rdsph_idx(a, NSTATES, s)],
                              b->m->slots[a].name, b->G[rdsph_idx(a, NSTATES, s)]);
    for (int k = 0; k < b->np && u < len; k++)
        u += (size_t)snprintf(buf + u, len - u, " %s=%.6g", b->m->params[k].name,
                              b->p[s * (size_t)b->np + k]);
}

/* Evaluate S or J at one state s (block of 1). */
static int eval1(battery *b, size_t s, const double *c, const double *g, double *S, double *dC,
                 double *dG)
{
    const double *p = b->p + s * (size_t)b->np;
    if (S && (rdsph_cf_calling("source()"), rdsph_plugin_source)(b->pl, p, 1, c, g, S))
        return -1;
    if (dC) {
        memset(dC, 0, sizeof(double) * (size_t)(b->ns * b->ns));
        memset(dG, 0, sizeof(double) * (size_t)(b->ns * b->ns));
        if ((rdsph_cf_calling("jacobian()"), rdsph_plugin_jacobian)(b->pl, p, 1, c, g, dC, dG))
            return -1;
    }
    return 0;
}

static void get_state(battery *b, size_t s, double *c, double *g)
{
    for (int a = 0; a < b->ns; a++) {
        c[a] = b->C[rdsph_idx(a, NSTATES, s)];
        g[a] = b->G[rdsph_idx(a, NSTATES, s)];
    }
}

static const char *input_name(battery *b, int j, char *buf, size_t len);

static void check_jacobian(battery *b)
{
    const int ns = b->ns, nin = 2 * ns;
    double c[NS], g[NS], S[NS], Sp[NS], Sm[NS], dC[NS2], dG[NS2], fd[2 * NS2];
    double worst = 0.0, wan = 0.0, wfd = 0.0;
    size_t ws = 0;
    int failed_eval = 0, wa = 0, wj = 0;
    for (size_t s = 0; s < NSTATES; s++) {
        get_state(b, s, c, g);
        if (eval1(b, s, c, g, S, dC, dG)) {
            failed_eval = 1;
            break;
        }
        for (int j = 0; j < nin; j++) {
            double *x = j < ns ? &c[j] : &g[j - ns];
            double x0 = *x, h = 1e-6 * fmax(fabs(x0), 1.0);
            *x = x0 + h;
            eval1(b, s, c, g, Sp, NULL, NULL);
            *x = x0 - h;
            eval1(b, s, c, g, Sm, NULL, NULL);
            *x = x0;
            for (int a = 0; a < ns; a++)
                fd[a * nin + j] = (Sp[a] - Sm[a]) / (2.0 * h);
        }
        double num = 0.0, da = 0.0, dfd = 0.0;
        for (int a = 0; a < ns; a++)
            for (int j = 0; j < nin; j++) {
                double an = j < ns ? dC[a * ns + j] : dG[a * ns + j - ns];
                num += (an - fd[a * nin + j]) * (an - fd[a * nin + j]);
                da += an * an;
                dfd += fd[a * nin + j] * fd[a * nin + j];
            }
        double den = sqrt(fmax(da, dfd));
        double rel = den > 1e-300 ? sqrt(num) / den : 0.0;
        if (!(rel <= worst) || isnan(rel)) {
            worst = isnan(rel) ? INFINITY : rel;
            ws = s;
            /* the entry that differs most at this state, to name it */
            double big = -1;
            for (int a = 0; a < ns; a++)
                for (int j = 0; j < nin; j++) {
                    const double an = j < ns ? dC[a * ns + j] : dG[a * ns + j - ns];
                    const double d = fabs(an - fd[a * nin + j]);
                    if (d > big || isnan(d))
                        big = isnan(d) ? INFINITY : d, wa = a, wj = j, wan = an,
                        wfd = fd[a * nin + j];
                }
        }
    }
    char st[512], msg[900];
    if (failed_eval) {
        rdsph_cf_report(b, "jacobian", 0, "source or jacobian returned an error");
        return;
    }
    rdsph_cf_fmt_state(b, ws, st, sizeof st);
    char in[80];
    snprintf(msg, sizeof msg,
             "%d states, worst relative Frobenius error %.3g (limit %g) at "
             "state %zu, most in dS_%s/d%s: analytic %.9g, finite difference %.9g; state: %s",
             NSTATES, worst, JAC_TOL, ws, b->m->slots[wa].name, input_name(b, wj, in, sizeof in),
             wan, wfd, st);
    rdsph_cf_report(b, "jacobian", worst <= JAC_TOL, msg);
}

static const char *input_name(battery *b, int j, char *buf, size_t len)
{
    snprintf(buf, len, "%s_%s", j < b->ns ? "C" : "G", b->m->slots[j < b->ns ? j : j - b->ns].name);
    return buf;
}

static void check_coupling(battery *b)
{
    const int ns = b->ns, nin = 2 * ns;
    double c[NS], g[NS], S[NS], Sq[NS], dC[NS2], dG[NS2];
    unsigned char seen[512] = {0};
    char msg[600], n1[80];
    for (size_t s = 0; s < NSTATES; s++) {
        get_state(b, s, c, g);
        eval1(b, s, c, g, S, dC, dG);
        for (int j = 0; j < nin; j++) {
            double *x = j < ns ? &c[j] : &g[j - ns];
            double x0 = *x;
            *x = x0 + 0.1 * fmax(fabs(x0), 0.1) + 0.01234;
            eval1(b, s, c, g, Sq, NULL, NULL);
            *x = x0;
            for (int a = 0; a < ns; a++) {
                int declared = b->m->coupling[a * nin + j] != 0;
                double an = j < ns ? dC[a * ns + j] : dG[a * ns + j - ns];
                if (!declared && (Sq[a] != S[a] || an != 0.0)) {
                    snprintf(msg, sizeof msg,
                             "S_%s changes with %s, but the coupling declares "
                             "no dependence: declare it in the coupling table",
                             b->m->slots[a].name, input_name(b, j, n1, sizeof n1));
                    rdsph_cf_report(b, "coupling", 0, msg);
                    return;
                }
                if (declared && (Sq[a] != S[a] || an != 0.0))
                    seen[a * nin + j] = 1;
            }
        }
    }
    for (int a = 0; a < ns; a++)
        for (int j = 0; j < nin; j++)
            if (b->m->coupling[a * nin + j] && !seen[a * nin + j]) {
                snprintf(msg, sizeof msg,
                         "coupling declares S_%s depends on %s, but it never "
                         "changed over %d states: remove the entry",
                         b->m->slots[a].name, input_name(b, j, n1, sizeof n1), NSTATES);
                rdsph_cf_report(b, "coupling", 0, msg);
                return;
            }
    rdsph_cf_report(b, "coupling", 1,
                    "undeclared inputs leave every source exactly unchanged; every "
                    "declared entry is active somewhere");
}

/* Evaluate all NSTATES states in blocks of bs; states with equal parameters
 * are needed for a block call, so blocks are made of the parameter set of
 * their first state (p_block) and compared bitwise by the caller. */
/* Canaries: CANARY values before the start and past the end of each
 * block the plugin sees, checked after every call (a write outside a
 * block is memory corruption in `rdsph run`, where the blocks sit in the
 * exchange's workspace; S[-1] must be blamed on the function that wrote
 * it, not on the next one). */
#define CANARY 16
static const double canary_value = -0x1.badc0ffee0ddp+1000;

/* a block of n doubles with CANARY guards on both sides (free with
 * canary_free); zeroed when zero is set */
static double *canary_alloc(size_t n, int zero)
{
    double *v =
        zero ? calloc(n + 2 * CANARY, sizeof(double)) : malloc(sizeof(double) * (n + 2 * CANARY));
    return v ? v + CANARY : NULL;
}

static void canary_free(double *v)
{
    if (v)
        free(v - CANARY);
}

static void canary_set(double *v, size_t n)
{
    for (size_t k = 0; k < CANARY; k++)
        v[-1 - (ptrdiff_t)k] = v[n + k] = canary_value;
}

static int canary_ok(const double *v, size_t n)
{
    for (size_t k = 0; k < CANARY; k++)
        if (v[n + k] != canary_value || v[-1 - (ptrdiff_t)k] != canary_value)
            return 0;
    return 1;
}

static int eval_blocks(battery *b, size_t bs, const double *p, double *S, double *dC, double *dG)
{
    const int ns = b->ns;
    double *c = canary_alloc((size_t)ns * bs, 0);
    double *g = canary_alloc((size_t)ns * bs, 0);
    double *s = canary_alloc((size_t)ns * bs, 0);
    double *jc = canary_alloc((size_t)(ns * ns) * bs, 1);
    double *jg = canary_alloc((size_t)(ns * ns) * bs, 1);
    int rc = (c && g && s && jc && jg) ? 0 : -1;
    for (size_t s0 = 0; rc == 0 && s0 < NSTATES; s0 += bs) {
        size_t n = NSTATES - s0 < bs ? NSTATES - s0 : bs;
        for (int a = 0; a < ns; a++)
            for (size_t i = 0; i < n; i++) {
                c[rdsph_idx(a, n, i)] = b->C[rdsph_idx(a, NSTATES, s0 + i)];
                g[rdsph_idx(a, n, i)] = b->G[rdsph_idx(a, NSTATES, s0 + i)];
            }
        memset(jc, 0, sizeof(double) * (size_t)(ns * ns) * n);
        memset(jg, 0, sizeof(double) * (size_t)(ns * ns) * n);
        const size_t nv = (size_t)ns * n, nj = (size_t)(ns * ns) * n;
        canary_set(c, nv), canary_set(g, nv), canary_set(s, nv), canary_set(jc, nj),
            canary_set(jg, nj);
        if ((rdsph_cf_calling("source()"), rdsph_plugin_source)(b->pl, p, n, c, g, s))
            rc = -1;
        else if (!canary_ok(s, nv) || !canary_ok(c, nv) || !canary_ok(g, nv) ||
                 !canary_ok(jc, nj) || !canary_ok(jg, nj)) {
            b->overrun = "source()";
            rc = -1;
        } else if ((rdsph_cf_calling("jacobian()"), rdsph_plugin_jacobian)(b->pl, p, n, c, g, jc,
                                                                           jg))
            rc = -1;
        else if (!canary_ok(jc, nj) || !canary_ok(jg, nj) || !canary_ok(c, nv) ||
                 !canary_ok(g, nv) || !canary_ok(s, nv)) {
            b->overrun = "jacobian()";
            rc = -1;
        }
        for (int a = 0; a < ns; a++)
            for (size_t i = 0; i < n; i++)
                S[rdsph_idx(a, NSTATES, s0 + i)] = s[rdsph_idx(a, n, i)];
        for (int e = 0; e < ns * ns; e++)
            for (size_t i = 0; i < n; i++) {
                dC[(size_t)e * NSTATES + s0 + i] = jc[(size_t)e * n + i];
                dG[(size_t)e * NSTATES + s0 + i] = jg[(size_t)e * n + i];
            }
    }
    canary_free(c), canary_free(g), canary_free(s), canary_free(jc), canary_free(jg);
    return rc;
}

/* S and J finite at every state of the battery, with its own parameters */
static void check_finite(battery *b)
{
    double c[NS], g[NS], S[NS], dC[NS2], dG[NS2];
    int bad = -1;
    for (size_t s = 0; s < NSTATES && bad < 0; s++) {
        get_state(b, s, c, g);
        eval1(b, s, c, g, S, dC, dG);
        for (int a = 0; a < b->ns * b->ns; a++)
            if ((a < b->ns && !isfinite(S[a])) || !isfinite(dC[a]) || !isfinite(dG[a]))
                bad = (int)s;
    }
    char msg[600], st[512] = "";
    if (bad >= 0)
        rdsph_cf_fmt_state(b, (size_t)bad, st, sizeof st);
    snprintf(msg, sizeof msg,
             bad >= 0 ? "non-finite source or Jacobian at state %d: %s"
                      : "S and J finite at %d states%s",
             bad >= 0 ? bad : NSTATES, st);
    rdsph_cf_report(b, "finite", bad < 0, msg);
}

static void check_finite_and_blocks(battery *b)
{
    const int ns = b->ns;
    const size_t nS = (size_t)ns * NSTATES, nJ = (size_t)(ns * ns) * NSTATES;
    double *ref = malloc(sizeof(double) * (nS + 2 * nJ));
    double *cur = malloc(sizeof(double) * (nS + 2 * nJ));
    const double *p = b->p; /* one parameter set for the block checks */
    char msg[600];
    if (!ref || !cur || eval_blocks(b, NSTATES, p, ref, ref + nS, ref + nS + nJ)) {
        if (b->overrun) {
            snprintf(msg, sizeof msg,
                     "memory corruption: %s wrote outside its block arrays (before index 0 "
                     "or past the n values of a slot-major block of %d)",
                     b->overrun, NSTATES);
            rdsph_cf_report(b, "memory", 0, msg);
        } else
            rdsph_cf_report(b, "finite", 0, "source or jacobian returned an error");
        goto done;
    }
    check_finite(b); /* over the domain: every state with its own parameters */
    static const size_t sizes[] = {1, 7, 64};
    int ok = 1;
    size_t badsize = 0;
    for (int k = 0; k < 3 && ok; k++) {
        if (eval_blocks(b, sizes[k], p, cur, cur + nS, cur + nS + nJ) ||
            memcmp(ref, cur, sizeof(double) * (nS + 2 * nJ)) != 0) {
            ok = 0;
            badsize = sizes[k];
        }
    }
    if (ok)
        rdsph_cf_report(b, "block-size", 1, "n = 1, 7, 64, 1000 bitwise equal");
    else {
        snprintf(msg, sizeof msg, "block of %zu differs from block of %d", badsize, NSTATES);
        rdsph_cf_report(b, "block-size", 0, msg);
    }
    /* two threads, each on half of the block */
    {
        int terr = 0;
        double *half = cur;
        memset(half, 0, sizeof(double) * (nS + 2 * nJ));
        double *cc = malloc(sizeof(double) * nS), *gg = malloc(sizeof(double) * nS);
        double *ss = malloc(sizeof(double) * nS);
        double *jc = calloc(nJ, sizeof(double)), *jg = calloc(nJ, sizeof(double));
        const size_t h = NSTATES / 2;
        if (!cc || !gg || !ss || !jc || !jg)
            terr = 1;
        for (int t = 0; t < 2 && !terr; t++) {
            size_t off = t ? h : 0, n = t ? NSTATES - h : h;
            for (int a = 0; a < ns; a++)
                for (size_t i = 0; i < n; i++) {
                    cc[off * ns + rdsph_idx(a, n, i)] = b->C[rdsph_idx(a, NSTATES, off + i)];
                    gg[off * ns + rdsph_idx(a, n, i)] = b->G[rdsph_idx(a, NSTATES, off + i)];
                }
        }
        int nthreads = 1;
#pragma omp parallel num_threads(2) reduction(| : terr)
        {
            int t = 0;
#ifdef _OPENMP
            t = omp_get_thread_num();
#pragma omp single
            nthreads = omp_get_num_threads();
#endif
            for (int part = 0; part < 2; part++) {
                if (nthreads == 2 && part != t)
                    continue;
                if (nthreads != 2 && t != 0)
                    continue;
                size_t off = part ? h : 0, n = part ? NSTATES - h : h;
                if ((rdsph_cf_calling("source()"), rdsph_plugin_source)(
                        b->pl, p, n, cc + off * ns, gg + off * ns, ss + off * ns) ||
                    (rdsph_cf_calling("jacobian()"),
                     rdsph_plugin_jacobian)(b->pl, p, n, cc + off * ns, gg + off * ns,
                                            jc + off * ns * ns, jg + off * ns * ns))
                    terr |= 1;
            }
        }
        for (int part = 0; part < 2 && !terr; part++) {
            size_t off = part ? h : 0, n = part ? NSTATES - h : h;
            for (int a = 0; a < ns; a++)
                for (size_t i = 0; i < n; i++)
                    half[rdsph_idx(a, NSTATES, off + i)] = ss[off * ns + rdsph_idx(a, n, i)];
            for (int e = 0; e < ns * ns; e++)
                for (size_t i = 0; i < n; i++) {
                    half[nS + (size_t)e * NSTATES + off + i] =
                        jc[off * ns * ns + (size_t)e * n + i];
                    half[nS + nJ + (size_t)e * NSTATES + off + i] =
                        jg[off * ns * ns + (size_t)e * n + i];
                }
        }
        int same = !terr && memcmp(ref, half, sizeof(double) * (nS + 2 * nJ)) == 0;
        snprintf(msg, sizeof msg, "%d OpenMP thread%s, halves of the block: %s", nthreads,
                 nthreads == 1 ? "" : "s", same ? "bitwise equal to one call" : "results differ");
        rdsph_cf_report(b, "threads", same, msg);
        free(cc), free(gg), free(ss), free(jc), free(jg);
    }
done:
    free(ref);
    free(cur);
}

static void check_equilibrium(battery *b)
{
    if (!b->m->equilibrium) {
        rdsph_cf_report(b, "equilibrium", 1, "no equilibrium declared (skipped)");
        return;
    }
    double c[NS], g[NS], S[NS], worst = 0.0;
    size_t ws = 0;
    for (size_t s = 0; s < NSTATES; s++) {
        get_state(b, s, c, g);
        const double *p = b->p + s * (size_t)b->np;
        if ((rdsph_cf_calling("equilibrium()"), b->m->equilibrium)(p, 1, c, g) ||
            (rdsph_cf_calling("source()"), rdsph_plugin_source)(b->pl, p, 1, c, g, S)) {
            worst = INFINITY;
            ws = s;
            break;
        }
        for (int a = 0; a < b->ns; a++)
            if (!(fabs(S[a]) <= worst)) {
                worst = isnan(S[a]) ? INFINITY : fabs(S[a]);
                ws = s;
            }
    }
    char msg[600], st[512];
    rdsph_cf_fmt_state(b, ws, st, sizeof st);
    snprintf(msg, sizeof msg,
             "worst |S| at the declared equilibrium %.3g "
             "(limit %g) at state %zu: %s",
             worst, EQ_TOL, ws, st);
    rdsph_cf_report(b, "equilibrium", worst <= EQ_TOL, msg);
}

void rdsph_cf_check_defaults(battery *b)
{
    double p[RDSPH_MODEL_MAX_PARAMS];
    char msg[300] = "", out[400];
    int req = 0;
    for (int k = 0; k < b->np; k++) {
        p[k] = b->m->params[k].def;
        req |= b->m->params[k].required;
    }
    if (req || !b->m->validate) {
        rdsph_cf_report(b, "parameters", 1, "bounds well formed; defaults inside them");
        return;
    }
    msg[0] = 0;
    int bad = (rdsph_cf_calling("validate()"), b->m->validate)(p, msg, sizeof msg);
    msg[sizeof msg - 1] = 0; /* a message that filled the buffer is cut, not over-read */
    snprintf(out, sizeof out, "defaults %s the model's validator%s%s", bad ? "fail" : "pass",
             bad ? ": " : "", msg);
    rdsph_cf_report(b, "parameters", !bad, out);
}

/* The battery itself (in the child process): the header and one line (or
 * JSON object) per check; the summary is the parent's. */
static int battery_run(const char *name, int json, const rdsph_model_opener *op, FILE *out)
{
    battery b = {0};
    b.json = json;
    b.out = out;
    rdsph_plugin *pl = NULL;
    rdsph_err err;
    if (json)
        fprintf(b.out, "{\"plugin\": \"%s\", \"checks\": [", name);
    if (op ? op->open(op->u, name, &pl, &err) : rdsph_plugin_open(name, &pl, &err)) {
        char quoted[RDSPH_ERRLEN + 600];
        rdsph_cf_report(&b, "load", 0, rdsph_err_format(&err, NULL, quoted, sizeof quoted));
        return 1;
    }
    b.m = &pl->model;
    b.pl = pl;
    if (rdsph_cf_sh) {
        snprintf(rdsph_cf_sh->model, sizeof rdsph_cf_sh->model, "%s", b.m->name ? b.m->name : "");
        snprintf(rdsph_cf_sh->path, sizeof rdsph_cf_sh->path, "%s", pl->path);
    }
    b.ns = b.m->nslots;
    b.np = b.m->nparams;
    char msg[1300];
    snprintf(msg, sizeof msg, "%s %s from %s (ABI %u, %s, %d slot%s, %d parameter%s)", b.m->name,
             b.m->version ? b.m->version : "?", pl->path, b.m->abi,
             b.m->kind == RDSPH_MODEL_BULK ? "bulk model"
             : pl->v2                      ? "wall model, J and R"
                                           : "wall model, S",
             b.ns, b.ns == 1 ? "" : "s", b.np, b.np == 1 ? "" : "s");
    rdsph_cf_report(&b, "load", 1, msg);

    rng_state = 0x2385a1f07c3e9d11ULL; /* fixed seed: reproducible battery */
    b.p = malloc(sizeof(double) * (size_t)(b.np ? b.np : 1) * NSTATES);
    b.C = malloc(sizeof(double) * (size_t)b.ns * NSTATES);
    b.G = malloc(sizeof(double) * (size_t)b.ns * NSTATES);
    if (!b.p || !b.C || !b.G) {
        rdsph_cf_report(&b, "memory", 0, "out of memory");
        goto done;
    }
    for (size_t s = 0; s < NSTATES; s++) {
        double *p = b.p + s * (size_t)b.np;
        rdsph_cf_draw_params(&b, p);
        for (int a = 0; a < b.ns; a++) {
            double cmax = 2.0, gmax = 1.0;
            if (rdsph_plugin_has_domain(pl))
                rdsph_cf_calling("domain()"), rdsph_plugin_domain(pl, p, a, &cmax, &gmax);
            b.C[rdsph_idx(a, NSTATES, s)] = cmax * rdsph_cf_urand();
            b.G[rdsph_idx(a, NSTATES, s)] = gmax * rdsph_cf_urand();
        }
    }
    rdsph_cf_check_defaults(&b);
    if (pl->v2) /* rates(): J and R apart, or a bulk model's r (conformance_v2.c) */
        rdsph_cf_check_v2(&b, pl);
    else {
        check_finite_and_blocks(&b);
        check_jacobian(&b);
        check_coupling(&b);
        check_equilibrium(&b);
    }
done:
    rdsph_cf_calling("");
    free(b.p), free(b.C), free(b.G);
    if (op)
        op->close(op->u, pl);
    else
        rdsph_plugin_close(pl);
    return b.nfail ? 1 : 0;
}

/* The battery in a child process, so that a plugin that crashes, aborts,
 * exits or hangs is reported as a failure naming the function, and
 * `check-plugin X && deploy` cannot pass by accident.  The time limit is
 * RDSPH_CHECK_TIMEOUT seconds (default 60). */
int rdsph_conformance_run(const char *name, int json)
{
    return rdsph_conformance_run_with(name, json, NULL);
}

int rdsph_conformance_run_with(const char *name, int json, const rdsph_model_opener *op)
{
    /* shared memory for parent and child: /dev/zero mapped shared (POSIX) */
    const int zfd = open("/dev/zero", O_RDWR);
    rdsph_cf_sh = zfd < 0
                      ? MAP_FAILED
                      : mmap(NULL, sizeof *rdsph_cf_sh, PROT_READ | PROT_WRITE, MAP_SHARED, zfd, 0);
    if (zfd >= 0)
        close(zfd);
    if (rdsph_cf_sh == MAP_FAILED) {
        rdsph_cf_sh = NULL;
        return battery_run(name, json, op, stdout); /* no isolation rather than none */
    }
    memset(rdsph_cf_sh, 0, sizeof *rdsph_cf_sh);
    snprintf(rdsph_cf_sh->fn, sizeof rdsph_cf_sh->fn, "its constructor (while loading)");
    double limit = 60;
    const char *tl = getenv("RDSPH_CHECK_TIMEOUT");
    if (tl && atof(tl) > 0)
        limit = atof(tl);
    fflush(stdout);
    const pid_t pid = fork();
    if (pid == 0) {
        rdsph_plugin_guard_off();
        /* the battery's lines on a stream of their own; what the plugin
         * prints to stdout goes to stderr, so it cannot corrupt them (the
         * JSON of --json above all) */
        const int keep = dup(STDOUT_FILENO);
        FILE *out = keep >= 0 ? fdopen(keep, "w") : NULL;
        if (out)
            dup2(STDERR_FILENO, STDOUT_FILENO);
        else
            out = stdout;
        setvbuf(out, NULL, _IONBF, 0); /* what was printed survives a crash */
        battery_run(name, json, op, out);
        fflush(out);
        rdsph_cf_sh->done = 1;
        _exit(0);
    }
    int status = 0, timed_out = 0;
    if (pid < 0)
        status = -1;
    else {
        const double t0 = rdsph_wtime();
        for (;;) {
            pid_t w = waitpid(pid, &status, WNOHANG);
            if (w == pid || (w < 0 && errno != EINTR))
                break;
            if (rdsph_wtime() - t0 > limit) {
                kill(pid, SIGKILL);
                waitpid(pid, &status, 0);
                timed_out = 1;
                break;
            }
            struct timespec ts = {0, 5000000};
            nanosleep(&ts, NULL);
        }
    }
    battery b = {0};
    b.json = json, b.out = stdout, b.nchecks = rdsph_cf_sh->nchecks, b.nfail = rdsph_cf_sh->nfail;
    char msg[512];
    char where[256];
    if (rdsph_cf_sh->model[0] && rdsph_cf_sh->fn[0])
        snprintf(where, sizeof where, "%s of model '%s'", rdsph_cf_sh->fn, rdsph_cf_sh->model);
    else
        snprintf(where, sizeof where, "%s", rdsph_cf_sh->fn[0] ? rdsph_cf_sh->fn : "the battery");
    const char *fn = where;
    int bad = 1;
    if (pid < 0)
        snprintf(msg, sizeof msg, "could not start the battery's process: %s", strerror(errno));
    else if (timed_out)
        snprintf(msg, sizeof msg, "timeout: %s did not return within %g s (RDSPH_CHECK_TIMEOUT)",
                 fn, limit);
    else if (WIFSIGNALED(status))
        snprintf(msg, sizeof msg, "crash: signal %d (%s) in %s%s", WTERMSIG(status),
                 strsignal(WTERMSIG(status)), fn,
                 WTERMSIG(status) == SIGABRT ? " (abort, or the C library found its heap "
                                               "corrupted)"
                                             : "");
    else if (!rdsph_cf_sh->done)
        snprintf(msg, sizeof msg, "exit: the plugin's code ended the process (status %d) in %s",
                 WIFEXITED(status) ? WEXITSTATUS(status) : -1, fn);
    else
        bad = 0;
    if (bad) {
        if (!json)
            fflush(stdout);
        rdsph_cf_report(&b, "isolation", 0, msg);
    }
    if (json)
        fprintf(b.out,
                "\n  ],\n  \"model\": \"%s\",\n  \"file\": \"%s\",\n"
                "  \"pass\": %s\n}\n",
                rdsph_cf_sh->model, rdsph_cf_sh->path, b.nfail ? "false" : "true");
    else
        printf("%d of %d checks passed\n", b.nchecks - b.nfail, b.nchecks);
    munmap(rdsph_cf_sh, sizeof *rdsph_cf_sh);
    rdsph_cf_sh = NULL;
    return b.nfail ? 1 : 0;
}
