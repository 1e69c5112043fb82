/* sphere.c — diffusion in the spherical shell a < r < b with C(b, t) = C0,
 * C(r, 0) = 0 and the wall condition D dC/dr|_a = K (C - Ceq) + q0 (the 3D
 * companion of cylinder.c; Carslaw & Jaeger, section 9.3).
 *
 * With u = r C the problem is u_t = D u_rr on a < r < b, u(b) = b C0 and
 * u_r(a) = H u(a) - g, H = (K + D/a)/D, g = a (K Ceq - q0)/D.  The steady
 * part is linear, u_s = alpha + beta r; the rest is
 *   sum_n c_n sin(lam_n (b - r)) exp(-D lam_n^2 t),
 * lam_n the roots of H sin(lam L) + lam cos(lam L) = 0 (L = b - a), one in
 * each ((n - 1/2) pi/L, n pi/L), refined with Brent's method, and c_n the
 * projection of -u_s in closed form.  Terms are kept until
 * exp(-D lam^2 0.01) < 1e-16. */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "reference.h"

static double eig_fn(double lam, void *p)
{
    const rdsph_sphere_ref *c = p;
    const double L = c->b - c->a, H = (c->K + c->D / c->a) / c->D;
    return H * sin(lam * L) + lam * cos(lam * L);
}

int rdsph_sphere_ref_init(rdsph_sphere_ref *c, double a, double b, double C0, double D, double K,
                          double Ceq, double q0, int maxterms)
{
    memset(c, 0, sizeof *c);
    if (!(a > 0 && b > a && D > 0 && K >= 0 && maxterms > 0))
        return -1;
    c->a = a, c->b = b, c->C0 = C0, c->D = D, c->K = K, c->Ceq = Ceq, c->q0 = q0;
    const double L = b - a, H = (K + D / a) / D, g = a * (K * Ceq - q0) / D;
    c->beta = (H * b * C0 - g) / (1 + H * L);
    c->alpha = b * C0 - c->beta * b;
    c->lam = malloc(sizeof(double) * (size_t)maxterms);
    c->coef = malloc(sizeof(double) * (size_t)maxterms);
    if (!c->lam || !c->coef)
        return -1;
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!s)
        return -1;
    gsl_function F = {eig_fn, c};
    const double lam_max = sqrt(37.0 / (D * 0.01));
    for (int n = 1; c->n < maxterms; n++) {
        double lo = (n - 0.5) * M_PI / L, hi = n * M_PI / L;
        if (lo > lam_max + 10 * M_PI / L)
            break;
        gsl_root_fsolver_set(s, &F, lo, hi);
        double lam = lo;
        for (int it = 0; it < 200; it++) {
            gsl_root_fsolver_iterate(s);
            lam = gsl_root_fsolver_root(s);
            if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), 0,
                                       1e-15) == GSL_SUCCESS)
                break;
        }
        /* with s = b - r: -u_s = -(alpha + beta b) + beta s against sin(lam s) on [0, L] */
        const double sl = sin(lam * L), cl = cos(lam * L);
        const double i0 = (1 - cl) / lam;                  /* int sin */
        const double i1 = sl / (lam * lam) - L * cl / lam; /* int s sin */
        const double num = -(c->alpha + c->beta * b) * i0 + c->beta * i1;
        const double den = L / 2 - sin(2 * lam * L) / (4 * lam);
        c->lam[c->n] = lam;
        c->coef[c->n] = num / den;
        c->n++;
    }
    gsl_root_fsolver_free(s);
    return 0;
}

double rdsph_sphere_ref_eval(const rdsph_sphere_ref *c, double r, double t)
{
    double w = 0;
    for (int n = 0; n < c->n; n++) {
        double e = exp(-c->D * c->lam[n] * c->lam[n] * t);
        if (e < 1e-18)
            break;
        w += c->coef[n] * sin(c->lam[n] * (c->b - r)) * e;
    }
    return (c->alpha + c->beta * r + w) / r;
}

void rdsph_sphere_ref_fini(rdsph_sphere_ref *c)
{
    free(c->lam);
    free(c->coef);
    memset(c, 0, sizeof *c);
}
