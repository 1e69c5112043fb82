/* unit_reference.c — the validation references reproduce published and
 * independently computed values: the hollow-cylinder series (Carslaw &
 * Jaeger) for the no-flux, Neumann and Robin walls to 1e-6, and the
 * competitive-Langmuir ODE peak and equilibrium. */
#include <math.h>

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

int main(void)
{
    tap_plan(15);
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
