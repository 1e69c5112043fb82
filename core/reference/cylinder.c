/* cylinder.c — the hollow-cylinder reference of Carslaw & Jaeger (paper
 * ref. [5]) used by the validation of section 4.
 *
 * C = u + w with the steady part u = alpha + beta ln r (u(b) = C0,
 * D u'(a) = K (u(a) - Ceq) + q0) and w = sum_n c_n phi_n(r) exp(-D lam_n^2 t),
 * phi_n(r) = J0(lam r) Y0(lam b) - Y0(lam r) J0(lam b), which vanishes at b;
 * the eigenvalues solve D phi'(a) = K phi(a), found by scanning for sign
 * changes and refining with Brent's method; c_n = -(u, phi_n)_r / (phi_n,
 * phi_n)_r with the weight r, by adaptive quadrature.  Terms are kept
 * until exp(-D lam^2 t) < 1e-16 at t = 0.01. */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_roots.h>
#include <gsl/gsl_sf_bessel.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "reference.h"

typedef struct par {
    const rdsph_cylinder_ref *c;
    double lam;
} par;

static double phi(const rdsph_cylinder_ref *c, double lam, double r)
{
    return gsl_sf_bessel_J0(lam * r) * gsl_sf_bessel_Y0(lam * c->b) -
           gsl_sf_bessel_Y0(lam * r) * gsl_sf_bessel_J0(lam * c->b);
}

static double dphi(const rdsph_cylinder_ref *c, double lam, double r)
{
    return -lam * (gsl_sf_bessel_J1(lam * r) * gsl_sf_bessel_Y0(lam * c->b) -
                   gsl_sf_bessel_Y1(lam * r) * gsl_sf_bessel_J0(lam * c->b));
}

static double eig_fn(double lam, void *p)
{
    const rdsph_cylinder_ref *c = ((par *)p)->c;
    return c->D * dphi(c, lam, c->a) - c->K * phi(c, lam, c->a);
}

static double steady(const rdsph_cylinder_ref *c, double r)
{
    return c->alpha + c->beta * log(r);
}

static double int_num(double r, void *p)
{
    const par *q = p;
    return steady(q->c, r) * phi(q->c, q->lam, r) * r;
}

static double int_den(double r, void *p)
{
    const par *q = p;
    double f = phi(q->c, q->lam, r);
    return f * f * r;
}

int rdsph_cylinder_ref_init(rdsph_cylinder_ref *c, double a, double b, double C0, double D,
                            double K, double Ceq, double q0, int maxterms)
{
    memset(c, 0, sizeof *c);
    c->a = a, c->b = b, c->C0 = C0, c->D = D, c->K = K, c->Ceq = Ceq, c->q0 = q0;
    c->beta = (K * (C0 - Ceq) + q0) / (D / a + K * log(b / a));
    c->alpha = C0 - c->beta * log(b);
    c->lam = malloc(sizeof(double) * (size_t)maxterms);
    c->coef = malloc(sizeof(double) * (size_t)maxterms);
    if (!c->lam || !c->coef)
        return -1;
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    gsl_integration_workspace *ws = gsl_integration_workspace_alloc(2000);
    par p = {c, 0};
    gsl_function F = {eig_fn, &p};
    const double step = 0.01 * M_PI / (b - a);
    double lo = 1e-6, flo = eig_fn(lo, &p);
    int rc = 0;
    /* terms needed: exp(-D lam^2 0.01) < 1e-16 */
    const double lam_max = sqrt(37.0 / (D * 0.01));
    while (c->n < maxterms && lo < lam_max + 10 * M_PI / (b - a)) {
        double hi = lo + step, fhi = eig_fn(hi, &p);
        if (flo == 0 || flo * fhi < 0) {
            gsl_root_fsolver_set(s, &F, lo, hi);
            double root = lo;
            for (int it = 0; it < 200; it++) {
                gsl_root_fsolver_iterate(s);
                root = gsl_root_fsolver_root(s);
                double xl = gsl_root_fsolver_x_lower(s), xu = gsl_root_fsolver_x_upper(s);
                if (gsl_root_test_interval(xl, xu, 0, 1e-15) == GSL_SUCCESS)
                    break;
            }
            p.lam = root;
            gsl_function N = {int_num, &p}, M = {int_den, &p};
            double num, den, err;
            gsl_integration_qag(&N, a, b, 1e-14, 1e-12, 2000, GSL_INTEG_GAUSS61, ws, &num, &err);
            gsl_integration_qag(&M, a, b, 1e-14, 1e-12, 2000, GSL_INTEG_GAUSS61, ws, &den, &err);
            c->lam[c->n] = root;
            c->coef[c->n] = -num / den;
            c->n++;
        }
        lo = hi;
        flo = fhi;
    }
    gsl_root_fsolver_free(s);
    gsl_integration_workspace_free(ws);
    return rc;
}

double rdsph_cylinder_ref_eval(const rdsph_cylinder_ref *c, double r, double t)
{
    double w = 0;
    for (int n = 0; n < c->n; n++) {
        double e = exp(-c->D * c->lam[n] * c->lam[n] * t);
        if (e < 1e-18)
            break;
        w += c->coef[n] * phi(c, c->lam[n], r) * e;
    }
    return steady(c, r) + w;
}

void rdsph_cylinder_ref_fini(rdsph_cylinder_ref *c)
{
    free(c->lam);
    free(c->coef);
    memset(c, 0, sizeof *c);
}
