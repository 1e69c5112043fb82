/* tap.h — a minimal TAP producer for rdsph's tests: the plan first
 * (tap_plan), one line per check (GSL gsl_test style), exit status 1 on any
 * failure or when the number of checks run differs from the plan, so a
 * scene that fails before its checks fails the test. */
#ifndef RDSPH_TAP_H
#define RDSPH_TAP_H

#include <math.h>
#include <stdarg.h>
#include <stdio.h>

static int tap_n, tap_fail, tap_planned = -1;

/* Announce n checks; call once, before the first. */
static inline void tap_plan(int n)
{
    tap_planned = n;
    printf("1..%d\n", n);
    fflush(stdout);
}

static inline int tap_ok(int ok, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static inline int tap_ok(int ok, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    printf("%s %d - ", ok ? "ok" : "not ok", ++tap_n);
    vprintf(fmt, ap);
    printf("\n");
    va_end(ap);
    fflush(stdout);
    tap_fail += !ok;
    return ok;
}

/* A check that cannot run here, with the reason (counts as planned). */
static inline void tap_skip(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static inline void tap_skip(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    printf("ok %d - # SKIP ", ++tap_n);
    vprintf(fmt, ap);
    printf("\n");
    va_end(ap);
    fflush(stdout);
}

/* |got - want| <= tol, printing both; NaN never passes */
static inline int tap_near(double got, double want, double tol, const char *what)
{
    return tap_ok(fabs(got - want) <= tol, "%s: got %.10g, want %.10g (|diff| %.3g, tol %.3g)",
                  what, got, want, fabs(got - want), tol);
}

/* NaN-aware max and min for accumulating errors: a NaN in either argument
 * gives NaN (fmax would drop it), so the check on the result fails. */
static inline double tap_max(double a, double b)
{
    return isnan(a) || isnan(b) ? NAN : a > b ? a : b;
}
static inline double tap_min(double a, double b)
{
    return isnan(a) || isnan(b) ? NAN : a < b ? a : b;
}

static inline int tap_done(void)
{
    if (tap_planned < 0) {
        printf("not ok %d - the test announced no plan (tap_plan)\n1..%d\n", tap_n + 1, tap_n + 1);
        return 1;
    }
    if (tap_n != tap_planned) {
        printf("# planned %d checks, ran %d\n", tap_planned, tap_n);
        return 1;
    }
    return tap_fail ? 1 : 0;
}

#endif
