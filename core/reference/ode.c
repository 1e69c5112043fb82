/* ode.c — Langmuir references by GSL odeiv2 (Runge-Kutta Prince-Dormand
 * 8(9), rtol 1e-12): the competitive adsorption of section 4.3 (the paper
 * compares with an RK4 finite-difference solution) and Langmuir adsorption
 * in a closed box with bulk depletion. */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <math.h>

#include "reference.h"

typedef struct comp_par {
    const double *k;
    int no, nc;
    double co, cc;
} comp_par;

static double ipow(double x, int n)
{
    double r = 1;
    for (int i = 0; i < n; i++)
        r *= x;
    return r;
}

static int comp_rhs(double t, const double y[], double f[], void *p)
{
    (void)t;
    const comp_par *q = p;
    double v = 1 - y[0] - y[1];
    f[0] = q->k[0] * q->co * ipow(v, q->no) - q->k[1] * ipow(y[0], q->no);
    f[1] = q->k[2] * q->cc * ipow(v, q->nc) - q->k[3] * ipow(y[1], q->nc);
    return GSL_SUCCESS;
}

int rdsph_ref_competitive(const double k[4], int n_oxy, int n_chr, double c_oxy, double c_chr,
                          double t, double G[2])
{
    comp_par p = {k, n_oxy, n_chr, c_oxy, c_chr};
    gsl_odeiv2_system sys = {comp_rhs, NULL, 2, &p};
    gsl_odeiv2_driver *d =
        gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6, 1e-14, 1e-12);
    double y[2] = {0, 0}, t0 = 0;
    int rc = t > 0 ? gsl_odeiv2_driver_apply(d, &t0, t, y) : GSL_SUCCESS;
    gsl_odeiv2_driver_free(d);
    G[0] = y[0], G[1] = y[1];
    return rc == GSL_SUCCESS ? 0 : -1;
}

typedef struct lang_par {
    double k1, k2, gmax, apv;
} lang_par;

static int lang_rhs(double t, const double y[], double f[], void *p)
{
    (void)t;
    const lang_par *q = p;
    double S = q->k1 * y[0] * (q->gmax - y[1]) - q->k2 * y[1];
    f[0] = -S * q->apv;
    f[1] = S;
    return GSL_SUCCESS;
}

int rdsph_ref_langmuir_closed(double k1, double k2, double gmax, double area_per_volume, double C0,
                              double G0, double t, double *C, double *G)
{
    lang_par p = {k1, k2, gmax, area_per_volume};
    gsl_odeiv2_system sys = {lang_rhs, NULL, 2, &p};
    gsl_odeiv2_driver *d =
        gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6, 1e-14, 1e-12);
    double y[2] = {C0, G0}, t0 = 0;
    int rc = t > 0 ? gsl_odeiv2_driver_apply(d, &t0, t, y) : GSL_SUCCESS;
    gsl_odeiv2_driver_free(d);
    *C = y[0], *G = y[1];
    return rc == GSL_SUCCESS ? 0 : -1;
}
