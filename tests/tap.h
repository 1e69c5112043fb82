/* tap.h — a minimal TAP producer for rdsph's tests: one line per check
 * (GSL gsl_test style), a plan at the end, exit status 1 on any failure. */
#ifndef RDSPH_TAP_H
#define RDSPH_TAP_H

#include <math.h>
#include <stdarg.h>
#include <stdio.h>

static int tap_n, tap_fail;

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

/* |got - want| <= tol, printing both */
static inline int tap_near(double got, double want, double tol, const char *what)
{
    return tap_ok(fabs(got - want) <= tol, "%s: got %.10g, want %.10g (|diff| %.3g, tol %.3g)",
                  what, got, want, fabs(got - want), tol);
}

static inline int tap_done(void)
{
    printf("1..%d\n", tap_n);
    return tap_fail ? 1 : 0;
}

#endif
