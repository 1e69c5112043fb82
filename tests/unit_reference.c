/* unit_reference.c — the validation references reproduce published and
 * independently computed values: the hollow-cylinder series (Carslaw &
 * Jaeger) for the no-flux, Neumann and Robin walls to 1e-6, and the
 * competitive-Langmuir ODE peak and equilibrium; the spherical-shell series
 * against an independent Crank-Nicolson solution (measured 3e-8 to 5e-8). */
#include <math.h>

#include <gsl/gsl_linalg.h>
#include <stdio.h>

#include "reference/reference.h"
#include "tap.h"

static void check(double D, double K, double Ceq, double q0, double r, double t, double want,
                  const char *what)
{
    rdsph_cylinder_ref c;
    rdsph_cylinder_ref_init(&c, 1, 2, 1, D, K, Ceq, q0, 2000);
    char buf[160];
    snprintf(buf, sizeof buf, "%s C(%g, %g) (%d terms)", what, r, t, c.n);
    tap_near(rdsph_cylinder_ref_eval(&c, r, t), want, 1e-6, buf);
    rdsph_cylinder_ref_fini(&c);
}

/* The spherical shell by finite differences on u = r C (nodes r_i = a + i h,
 * u_N = b C0, the wall condition u_r = H u - g by a ghost node), Crank-Nicolson
 * after four backward-Euler half steps (Rannacher's start, for the jump at
 * r = b): independent of the series in sphere.c. */
static double shell_fd(double D, double K, double Ceq, double r, double t)
{
    enum { N = 2000 };
    const double a = 1, b = 2, h = (b - a) / N, H = (K + D / a) / D, g = a * K * Ceq / D;
    static double u[N + 1], lo[N], di[N], up[N], rhs[N], x[N];
    for (int i = 0; i < N; i++)
        u[i] = 0;
    u[N] = b;
    const int steps = 2500;
    const double dt = t / steps;
    gsl_vector_view vd = gsl_vector_view_array(di, N), vr = gsl_vector_view_array(rhs, N),
                    vx = gsl_vector_view_array(x, N), ve = gsl_vector_view_array(up, N - 1),
                    vf = gsl_vector_view_array(lo, N - 1);
    for (int s = 0; s < steps + 2; s++) { /* 4 halves, then steps - 2 whole steps */
        const int be = s < 4;
        const double k = be ? dt / 2 : dt, th = be ? 1 : 0.5, m = D * k / (h * h);
        for (int i = 0; i < N; i++) {
            /* L u_i = u_{i-1} - 2 u_i + u_{i+1}, the ghost u_{-1} = u_1 - 2h (H u_0 - g) */
            double Lu = i == 0 ? 2 * u[1] - 2 * u[0] - 2 * h * (H * u[0] - g)
                               : u[i - 1] - 2 * u[i] + u[i + 1];
            rhs[i] = u[i] + (1 - th) * m * Lu + th * m * (i == 0 ? 2 * h * g : 0);
            di[i] = 1 + th * m * (2 + (i == 0 ? 2 * h * H : 0));
            if (i < N - 1)
                up[i] = -th * m * (i == 0 ? 2 : 1), lo[i] = -th * m;
        }
        rhs[N - 1] += th * m * u[N];
        gsl_linalg_solve_tridiag(&vd.vector, &ve.vector, &vf.vector, &vr.vector, &vx.vector);
        for (int i = 0; i < N; i++)
            u[i] = x[i];
    }
    const double f = (r - a) / h;
    const int i = (int)f;
    return ((1 - (f - i)) * u[i] + (f - i) * u[i < N ? i + 1 : N]) / r;
}

int main(void)
{
    tap_plan(20);
    check(1, 0, 0, 0, 1.0, 0.5, 0.72694762, "no-flux D=1");
    check(1, 0, 0, 0.1, 1.0, 1, 0.87810820, "Neumann D=1 q0=0.1");
    check(1, 0, 0, 0.1, 1.5, 5, 0.97123170, "Neumann D=1 q0=0.1");
    check(0.1, 1, 0.5, 0, 1.25, 0.5, 0.14851178, "Robin D=0.1 K=1 Ceq=0.5");
    check(0.1, 1, 0.5, 0, 1.0, 5, 0.55754002, "Robin D=0.1 K=1 Ceq=0.5");
    /* boundary data: C(b) = C0 at all times, C(r, 0) = 0 inside */
    rdsph_cylinder_ref c;
    rdsph_cylinder_ref_init(&c, 1, 2, 1, 0.1, 1, 0.5, 0, 2000);
    tap_near(rdsph_cylinder_ref_eval(&c, 2.0, 0.3), 1.0, 1e-9, "Robin C(b, 0.3) = C0");
    tap_near(rdsph_cylinder_ref_eval(&c, 1.5, 0.01), 0.0, 1e-6, "Robin C(1.5, 0.01) ~ 0");
    /* the wall condition D C_r = K (C - Ceq) at a, by a centred difference */
    double h = 1e-5, t = 0.7;
    double dcdr =
        (rdsph_cylinder_ref_eval(&c, 1 + h, t) - rdsph_cylinder_ref_eval(&c, 1 - h, t)) / (2 * h);
    tap_near(0.1 * dcdr, 1 * (rdsph_cylinder_ref_eval(&c, 1, t) - 0.5), 1e-6,
             "Robin wall condition at t = 0.7");
    rdsph_cylinder_ref_fini(&c);
    /* Neumann steady state at the wall: 1 - q0 ln 2 = 0.9307 (DESIGN's 0.931) */
    rdsph_cylinder_ref_init(&c, 1, 2, 1, 1, 0, 0, 0.1, 2000);
    tap_near(rdsph_cylinder_ref_eval(&c, 1, 100), 1 - 0.1 * log(2), 1e-12, "Neumann steady C(a)");
    rdsph_cylinder_ref_fini(&c);

    /* the spherical shell: the series against finite differences, the
     * wall condition and the steady state (alpha/r + beta) */
    rdsph_sphere_ref sr;
    rdsph_sphere_ref_init(&sr, 1, 2, 1, 0.1, 1, 0.5, 0, 4000);
    for (int q = 0; q < 3; q++) {
        const double rq[] = {1.0, 1.3, 1.75}, tq[] = {0.5, 2.0, 0.5};
        char what[96];
        snprintf(what, sizeof what, "sphere Robin C(%g, %g) against finite differences", rq[q],
                 tq[q]);
        tap_near(rdsph_sphere_ref_eval(&sr, rq[q], tq[q]), shell_fd(0.1, 1, 0.5, rq[q], tq[q]),
                 2e-6, what);
    }
    {
        const double hh = 1e-5, tw = 0.7;
        double dcdr =
            (rdsph_sphere_ref_eval(&sr, 1 + hh, tw) - rdsph_sphere_ref_eval(&sr, 1 - hh, tw)) /
            (2 * hh);
        tap_near(0.1 * dcdr, rdsph_sphere_ref_eval(&sr, 1, tw) - 0.5, 1e-6,
                 "sphere Robin wall condition");
    }
    /* steady: D C'(1) = -D alpha = K (alpha + beta - Ceq), alpha/2 + beta = 1 */
    tap_near(rdsph_sphere_ref_eval(&sr, 1, 200), 0.5 + 0.1 * (1 / 1.2) / 1, 1e-10,
             "sphere Robin steady C(a)");
    rdsph_sphere_ref_fini(&sr);

    /* competitive Langmuir: peak of G_oxy and the equilibrium 1/3 */
    const double k[4] = {1, 1, 1, 1};
    double best = 0, tbest = 0, G[2];
    for (double tt = 2.0; tt <= 2.6; tt += 1e-3) {
        rdsph_ref_competitive(k, 2, 3, 1, 1, tt, G);
        if (G[0] > best)
            best = G[0], tbest = tt;
    }
    /* refine the peak by golden-section search around tbest */
    double lo = tbest - 2e-3, hi = tbest + 2e-3;
    for (int it = 0; it < 60; it++) {
        double m1 = hi - 0.618034 * (hi - lo), m2 = lo + 0.618034 * (hi - lo), g1[2], g2[2];
        rdsph_ref_competitive(k, 2, 3, 1, 1, m1, g1);
        rdsph_ref_competitive(k, 2, 3, 1, 1, m2, g2);
        if (g1[0] > g2[0])
            hi = m2;
        else
            lo = m1;
    }
    rdsph_ref_competitive(k, 2, 3, 1, 1, 0.5 * (lo + hi), G);
    tap_near(G[0], 0.3536742, 5e-8, "competitive peak of G_oxy");
    tap_near(0.5 * (lo + hi), 2.27432, 5e-6, "competitive time of the peak");
    rdsph_ref_competitive(k, 2, 3, 1, 1, 200, G);
    tap_near(G[0], 1.0 / 3, 1e-10, "competitive equilibrium G_oxy");
    tap_near(G[1], 1.0 / 3, 1e-10, "competitive equilibrium G_chr");
    /* closed-box Langmuir conserves C + G a/V and reaches eq. (19) */
    double C, Gl;
    rdsph_ref_langmuir_closed(1, 0.2, 1, 0.5, 1, 0, 100, &C, &Gl);
    tap_near(C + 0.5 * Gl, 1.0, 1e-11, "closed Langmuir conserves mass");
    tap_near(Gl, C / (C + 0.2), 1e-10, "closed Langmuir reaches eq. (19)");
    return tap_done();
}
