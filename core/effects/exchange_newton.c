/* exchange_newton.c — the Newton update of a block of the implicit
 * exchange (exchange.c) for one and for two slots, as vector loops over the
 * block's entries: each entry's system is
 *   J delta' = -(delta - kappa S - r0),  J = I - kappa (-a dS/dC + gmul dS/dGamma)
 * (exchange.c says what a, gmul and r0 are), the arrays of the workspace
 * slot-major (a slot's n entries contiguous; the Jacobians' entry (a, c) at
 * (a ns + c) n).  An entry converged when every slot's correction is
 * within tol of its scale, or below the normal range.  Entries already
 * converged keep their increments; the work is done for all, without
 * branches, so that the compiler vectorises it.  Models of more slots take
 * solve_small in exchange.c, entry by entry. */
#include <math.h>

#include "exchange.h"

int rdsph_exchange_newton1(block_ws *w, size_t n, double kappa, double gmul, double tol, int *sing)
{
    int bad = 0, conv = 0;
    /* the workspace's arrays through restrict pointers and no
     * short-circuit tests: one vector loop (through w->, the compiler
     * kept a scalar one) */
    const double *restrict wa = w->a, *restrict dSdC = w->dSdC;
    const double *restrict dSdG = w->dSdG, *restrict Sv = w->S;
    const double *restrict r0 = w->r0, *restrict G0 = w->G0;
    const double *restrict C0 = w->C0, *restrict cb = w->cb;
    const double *restrict iratio = w->iratio;
    double *restrict dl = w->delta;
    int *restrict dn = w->done;
#pragma omp simd reduction(| : bad) reduction(+ : conv)
    for (size_t i = 0; i < n; i++) {
        const double J = 1 - kappa * (-wa[i] * dSdC[i] + gmul * dSdG[i]);
        const double r = -(dl[i] - kappa * Sv[i] - r0[i]) / J;
        const double d = dl[i] + r;
        const double scale = fabs(G0[i]) + fabs(d) + (fabs(C0[i]) + fabs(cb[i])) * iratio[i];
        /* below the normal range there is no relative precision */
        const int act = !dn[i];
        const int now = act & ((fabs(r) <= tol * scale) | (fabs(r) < RDSPH_NEWTON_TINY));
        bad |= act & !(J != 0);
        dl[i] = act ? d : dl[i];
        dn[i] |= now;
        conv += now;
    }
    *sing = bad;
    return conv;
}

/* Two slots (competitive adsorption): Gaussian elimination with the
 * larger pivot of the first column, the operations of solve_small for
 * n = 2 in its order, as selects. */
int rdsph_exchange_newton2(block_ws *w, size_t n, double kappa, double gmul, double tol, int *sing)
{
    int bad = 0, conv = 0;
    const double *restrict a0 = w->a, *restrict a1 = w->a + n;
    const double *restrict C00 = w->dSdC, *restrict C01 = w->dSdC + n;
    const double *restrict C10 = w->dSdC + 2 * n, *restrict C11 = w->dSdC + 3 * n;
    const double *restrict G00 = w->dSdG, *restrict G01 = w->dSdG + n;
    const double *restrict G10 = w->dSdG + 2 * n, *restrict G11 = w->dSdG + 3 * n;
    const double *restrict S0 = w->S, *restrict S1 = w->S + n;
    const double *restrict q0 = w->r0, *restrict q1 = w->r0 + n;
    const double *restrict g0 = w->G0, *restrict g1 = w->G0 + n;
    const double *restrict c0 = w->C0, *restrict c1 = w->C0 + n;
    const double *restrict b0 = w->cb, *restrict b1 = w->cb + n;
    const double *restrict ratio = w->ratio;
    double *restrict d0 = w->delta, *restrict d1 = w->delta + n;
    int *restrict dn = w->done;
#pragma omp simd reduction(| : bad) reduction(+ : conv)
    for (size_t i = 0; i < n; i++) {
        const double J00 = 1 - kappa * (-a0[i] * C00[i] + gmul * G00[i]);
        const double J01 = 0 - kappa * (-a1[i] * C01[i] + gmul * G01[i]);
        const double J10 = 0 - kappa * (-a0[i] * C10[i] + gmul * G10[i]);
        const double J11 = 1 - kappa * (-a1[i] * C11[i] + gmul * G11[i]);
        const double r0 = -(d0[i] - kappa * S0[i] - q0[i]);
        const double r1 = -(d1[i] - kappa * S1[i] - q1[i]);
        const int sw = fabs(J10) > fabs(J00); /* the pivot's row first */
        const double p0 = sw ? J10 : J00, p1 = sw ? J11 : J01, pr = sw ? r1 : r0;
        const double u0 = sw ? J00 : J10, u1 = sw ? J01 : J11, ur = sw ? r0 : r1;
        const double f = u0 / p0;
        const double e11 = u1 - f * p1, er = ur - f * pr;
        const double x1 = er / e11;
        const double x0 = (pr - p1 * x1) / p0;
        const double e0 = d0[i] + x0, e1 = d1[i] + x1;
        const double h = ratio[i] > 0 ? ratio[i] : 1;
        const double s0 = fabs(g0[i]) + fabs(e0) + (fabs(c0[i]) + fabs(b0[i])) / h;
        const double s1 = fabs(g1[i]) + fabs(e1) + (fabs(c1[i]) + fabs(b1[i])) / h;
        const int act = !dn[i];
        const int ok0 = (fabs(x0) <= tol * s0) | (fabs(x0) < RDSPH_NEWTON_TINY);
        const int ok1 = (fabs(x1) <= tol * s1) | (fabs(x1) < RDSPH_NEWTON_TINY);
        const int now = act & ok0 & ok1;
        bad |= act & (!(fabs(p0) > 0) | !(fabs(e11) > 0));
        d0[i] = act ? e0 : d0[i];
        d1[i] = act ? e1 : d1[i];
        dn[i] |= now;
        conv += now;
    }
    *sing = bad;
    return conv;
}

int rdsph_exchange_solve(int n, double *J, double *r)
{
    for (int c = 0; c < n; c++) {
        int p = c;
        for (int i = c + 1; i < n; i++)
            if (fabs(J[i * n + c]) > fabs(J[p * n + c]))
                p = i;
        if (!(fabs(J[p * n + c]) > 0))
            return -1;
        if (p != c) {
            for (int j = 0; j < n; j++) {
                double t = J[c * n + j];
                J[c * n + j] = J[p * n + j];
                J[p * n + j] = t;
            }
            double t = r[c];
            r[c] = r[p];
            r[p] = t;
        }
        for (int i = c + 1; i < n; i++) {
            double f = J[i * n + c] / J[c * n + c];
            for (int j = c; j < n; j++)
                J[i * n + j] -= f * J[c * n + j];
            r[i] -= f * r[c];
        }
    }
    for (int c = n - 1; c >= 0; c--) {
        double v = r[c];
        for (int j = c + 1; j < n; j++)
            v -= J[c * n + j] * r[j];
        r[c] = v / J[c * n + c];
    }
    return 0;
}
