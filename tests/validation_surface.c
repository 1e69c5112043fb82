
/* validation_surface.c — interfacial chemistry and surface transport against
 * independent references:
 *  - competitive adsorption (section 4.3): interface-mean Gamma_oxy and
 *    Gamma_chr within 6e-4 of the GSL ODE (rtol 1e-12) at every output time
 *    to t = 10, and within 1.5e-8 of 1/3 (eq. (17)) at t = 40;
 *  - surface diffusion alone on a circle R = 1 (2D, dx = 0.05) and a sphere
 *    R = 1 (3D, dx = 0.1): Gamma = 1 + 0.5 cos(theta) decays as one mode at
 *    the Laplace-Beltrami rate D_s/R^2 (circle), 2 D_s/R^2 (sphere), within
 *    2.5 % (measured +1.25-1.28 %), with surface mass conserved to 2e-15;
 *    with bulk diffusion setting dt, the multirate run (surface diffusion
 *    every m steps) changes that rate by less than the single-rate error;
 *  - Langmuir adsorption in a closed box reaches the equilibrium of eq. (19)
 *    with the bulk depletion accounted for, mass conserved to 8e-13.
 * Limits are 2-3 x what rdsph measures (docs/validation.md). */
#include "reference/reference.h"
#include "runcase.h"
#include "tap.h"

static char text_buf[4096];

static double mean_G(const rdsph_sim *s, int k, int a)
{
    double m = 0, A = 0;
    for (size_t e = 0; e < s->sc.band[k]->nbi; e++) {
        m += s->st.m[k][a][e];
        A += s->sc.band[k]->A[e];
    }
    return m / A;
}

static void competitive(void)
{
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load(&c, &s, "competitive-adsorption.yaml", NULL, NULL, 0) == 0,
                "competitive-adsorption.yaml loads"))
        return;
    const double k[4] = {1, 1, 1, 1};
    double worst = 0, tw = 0;
    int ok = 1, nbulk = 0;
    for (int i = 0; i < s.plan.n; i++)
        nbulk += !strcmp(s.plan.e[i].type->name, "bulk-diffusion");
    tap_ok(nbulk == 0,
           "competitive: the bulk held everywhere has no bulk diffusion in the plan "
           "(%d effects of it)",
           nbulk);
    for (int n = 1; n <= 40 && ok; n++) { /* every output time (0.25) to t = 10 */
        double t = 0.25 * n, G[2];
        ok = rc_advance(&s, t) == 0;
        rdsph_ref_competitive(k, 2, 3, 1, 1, t, G);
        for (int a = 0; a < 2; a++) {
            double d = fabs(mean_G(&s, 0, a) - G[a]);
            if (d > worst)
                worst = d, tw = t;
        }
    }
    /* time.exchange: auto is SDIRK2 here (the bulk is held: no exchange
     * reads a wall); with backward Euler this was 2.4e-4.  The bulk is
     * held everywhere, so it does not diffuse and dt is what the
     * exchange's accuracy allows (time.tolerance 1e-6 at the end): 1.1e-7
     * when bulk diffusion's limit set a dt 0.56 x as long */
    tap_ok(ok && worst <= 1e-6,
           "competitive adsorption: max |<Gamma> - ODE| over outputs to t = 10 is %.2e at t = %g "
           "(limit 1e-6: 2.9 x the measured 3.5e-7)",
           worst, tw);
    ok = ok && rc_advance(&s, 40) == 0;
    tap_near(mean_G(&s, 0, 0), 1.0 / 3, 1.5e-8,
             "competitive: <Gamma_oxy> at t = 40 vs the equilibrium 1/3 of eq. (17)");
    {
        /* with surface diffusion as well: its limit (0.32) says nothing of
         * the chemistry; the exchange's accuracy sets dt, surface diffusion
         * runs at its own step */
        rdsph_case c2;
        rdsph_sim s2;
        const char *sd[] = {"species.oxy.surface_diffusivity=0.01"};
        const int l2 = rc_load(&c2, &s2, "competitive-adsorption.yaml", NULL, sd, 1) == 0;
        tap_ok(l2 && strstr(s2.dt_limit, "exchange's accuracy") && s2.dt < 0.01 && s2.multirate > 1,
               "competitive with surface diffusion: dt %.3g (%s), surface diffusion every %d "
               "steps",
               l2 ? s2.dt : 0, l2 ? s2.dt_limit : "not loaded", l2 ? s2.multirate : 0);
        if (l2)
            rc_free(&c2, &s2);
    }
    tap_near(mean_G(&s, 0, 1), 1.0 / 3, 1.5e-8,
             "competitive: <Gamma_chr> at t = 40 vs the equilibrium 1/3 of eq. (17)");
    /* the overshoot of the paper's Fig. 5: Gamma_oxy peaks above 1/3 */
    rc_free(&c, &s);
}

/* The exchange's order in dt (time.exchange: sdirk2 against implicit, the
 * backward Euler), at fixed dx, on competitive adsorption with unequal
 * rates and a held bulk (the ODE of eqs. (15)-(16) is the reference): the
 * diffusivity is small so that dt is free to vary.  Also the default dt of
 * the shipped diffusivity, mass conservation and positivity. */
static double comp_error_t(const char *scheme, double dt, double D, int *ok, double *drift,
                           const char *extra, double *dtout, char *limit, size_t len);

static double comp_error(const char *scheme, double dt, double D, int *ok, double *drift)
{
    return comp_error_t(scheme, dt, D, ok, drift, NULL, NULL, NULL, 0);
}

static double comp_error_t(const char *scheme, double dt, double D, int *ok, double *drift,
                           const char *extra, double *dtout, char *limit, size_t len)
{
    char sets[5][64];
    snprintf(sets[0], sizeof sets[0], "time.exchange=%s", scheme);
    snprintf(sets[1], sizeof sets[1], "time.dt=%.17g", dt);
    snprintf(sets[2], sizeof sets[2], "species.oxy.diffusivity.gas=%g", D);
    snprintf(sets[3], sizeof sets[3], "species.chr.diffusivity.gas=%g", D);
    snprintf(sets[4], sizeof sets[4], "%s", extra ? extra : "time.safety=0.9");
    /* dt <= 0: dt auto, the other settings kept */
    const char *sp[5] = {sets[0], dt > 0 ? sets[1] : sets[2], sets[2], sets[3], sets[4]};
    static const char text[] =
        "dimension: 2\ndx: 0.05\ndomain: {min: [-1.5, -1.5], max: [1.5, 1.5]}\n"
        "phases: [gas, solid]\ngeometry: [{shape: disk, center: [0, 0], radius: 1, phase: solid}]\n"
        "species: [{name: oxy, diffusivity: {gas: 1}, initial: 0.6},\n"
        "          {name: chr, diffusivity: {gas: 1}, initial: 1.4}]\n"
        "interfaces: [{name: s, phases: [gas, solid], model: competitive_langmuir,\n"
        "  slots: {oxy: oxy, chr: chr}, parameters: {k1_oxy: 2, k2_oxy: 0.5, k1_chr: 0.7, "
        "k2_chr: 0.3}}]\n"
        "reservoirs: [{name: bulk, region: {shape: all}, values: {oxy: 0.6, chr: 1.4}}]\n"
        "time: {end: 4}\n";
    rdsph_case c;
    rdsph_sim s;
    *ok = 0;
    if (rc_load(&c, &s, "/comp-order.yaml", text, sp, dt > 0 || D != 1 ? 5 : 1))
        return NAN;
    if (dtout)
        *dtout = s.dt;
    if (limit)
        snprintf(limit, len, "%s", s.dt_limit);
    const double k[4] = {2, 0.5, 0.7, 0.3};
    double worst = 0;
    int good = 1;
    for (int n = 1; n <= 8 && good; n++) {
        double t = 0.5 * n, G[2];
        good = rc_advance(&s, t) == 0;
        rdsph_ref_competitive(k, 2, 3, 0.6, 1.4, t, G);
        for (int a = 0; a < 2; a++)
            worst = fmax(worst, fabs(mean_G(&s, 0, a) - G[a]));
    }
    *drift = 0; /* bulk + surface - initial - what the reservoir gave, relative */
    for (int sp = 0; sp < 2; sp++) {
        double b, m;
        rdsph_sim_mass(&s, sp, &b, &m, NULL);
        *drift = fmax(*drift, fabs(b + m - s.mass0[sp] - s.inflow[sp]) / fabs(s.mass0[sp]));
    }
    *ok = good;
    rc_free(&c, &s);
    return worst;
}

static void exchange_order(void)
{
    const double dts[3] = {0.05, 0.025, 0.0125};
    double e2[3], e1[3], drift = 0, d;
    int ok = 1, k;
    for (int i = 0; i < 3; i++) {
        e2[i] = comp_error("sdirk2", dts[i], 1e-3, &k, &d);
        ok &= k, drift = fmax(drift, d);
        e1[i] = comp_error("implicit", dts[i], 1e-3, &k, &d);
        ok &= k;
    }
    const double p2a = log2(e2[0] / e2[1]), p2b = log2(e2[1] / e2[2]);
    const double p1 = log2(e1[1] / e1[2]);
    printf(
        "# max |<Gamma> - ODE| to t = 4, dt = 0.05, 0.025, 0.0125: SDIRK2 %.3e %.3e %.3e (orders "
        "%.2f, %.2f); backward Euler %.3e %.3e %.3e (order %.2f)\n",
        e2[0], e2[1], e2[2], p2a, p2b, e1[0], e1[1], e1[2], p1);
    /* measured: orders 1.88, 1.94; backward Euler 0.97 */
    tap_ok(ok && p2a >= 1.8 && p2b >= 1.8 && e2[2] <= 3e-5,
           "SDIRK2 exchange: order %.2f, %.2f in dt at fixed dx (>= 1.8), error %.2e at dt = "
           "0.0125 (limit 3e-5: 2.8 x the measured 1.07e-5)",
           p2a, p2b, e2[2]);
    tap_ok(ok && p1 >= 0.8 && p1 <= 1.2, "backward Euler exchange: order %.2f (first)", p1);
    /* measured 6.3e-16 */
    tap_ok(drift <= 2e-15,
           "SDIRK2 exchange: mass conserved to %.1e (limit 2e-15: 3 x the measured)", drift);
    /* the shipped D: the bulk held everywhere does not diffuse, so dt is
     * the exchange's accuracy as for D = 0 below */
    const double ed = comp_error("sdirk2", 0, 1, &k, &d);
    /* D = 0 (a well-mixed bulk): nothing but the exchange's accuracy sets
     * dt (time.tolerance, default 1e-6 on Gamma at the end); before, dt
     * was end/100 and the error 2.6e-2 */
    double hdt;
    char lim[300];
    const double e0 = comp_error_t("sdirk2", 0, 0, &k, &d, NULL, &hdt, lim, sizeof lim);
    printf("# D = 0, SDIRK2: dt = %.4g (%s): max |<Gamma> - ODE| %.3g\n", hdt, lim, e0);
    /* measured 2.6e-7 with dt = 1.9e-3 */
    tap_ok(k && strstr(lim, "exchange's accuracy") && e0 <= 1e-4 && e0 <= 7e-7,
           "D = 0: dt %.3g set by the exchange's accuracy, error %.2e (goal 1e-4; limit 7e-7: 2.7 "
           "x the measured 2.6e-7)",
           hdt, e0);
    const double eb =
        comp_error_t("implicit", 0, 0, &k, &d, "time.tolerance=1e-4", &hdt, lim, sizeof lim);
    printf("# D = 0, backward Euler, time.tolerance 1e-4: dt = %.4g: error %.3g\n", hdt, eb);
    /* measured 3.6e-5 with dt = 1.8e-4 (the estimate is conservative) */
    tap_ok(k && eb <= 1e-4, "D = 0, backward Euler: time.tolerance 1e-4 met (%.2e)", eb);
    /* measured 2.6e-7 (9.8e-8 when bulk diffusion set dt) */
    tap_ok(k && ed <= 2e-5 && ed <= 7e-7,
           "SDIRK2 at the default dt: max |<Gamma> - ODE| %.2e (goal 2e-5; limit 7e-7: 2.7 x "
           "the measured 2.6e-7)",
           ed);
}

/* amplitude of the cos(theta) mode of Gamma, area weighted */
static double mode(const rdsph_sim *s, int dim)
{
    const rdsph_band *b = s->sc.band[0];
    double num = 0, den = 0;
    for (size_t e = 0; e < b->nbi; e++) {
        double x[3];
        rdsph_lat_pos(&s->sc.L, (size_t)b->idx[e], x);
        double ct = dim == 3 ? x[2] / sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
                             : x[0] / hypot(x[0], x[1]);
        num += b->A[e] * s->st.G[0][0][e] * ct;
        den += b->A[e] * ct * ct;
    }
    return num / den;
}

static void surface_diffusion(int dim)
{
    const double Ds = 0.1, T = 1.5;
    snprintf(text_buf, sizeof text_buf,
             "dimension: %d\ndx: %s\ndomain: {min: [%s], max: [%s]}\nphases: [out, in]\n"
             "geometry: [{shape: %s, center: [%s], radius: 1, phase: in}]\n"
             "species: [{name: A, diffusivity: {out: 0, in: 0}, initial: 0, "
             "surface_diffusivity: %g, initial_surface: \"1 + 0.5*cos(theta)\"}]\n"
             "interfaces: [{name: s, phases: [out, in], model: noflux, slots: {species: A}}]\n"
             "time: {end: %g}\n",
             dim, dim == 3 ? "0.1" : "0.05", dim == 3 ? "-1.5, -1.5, -1.5" : "-1.5, -1.5",
             dim == 3 ? "1.5, 1.5, 1.5" : "1.5, 1.5", dim == 3 ? "sphere" : "disk",
             dim == 3 ? "0, 0, 0" : "0, 0", Ds, T);
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load(&c, &s, "surface.yaml", text_buf, NULL, 0) == 0, "%dD surface scene loads",
                dim))
        return;
    double a0 = mode(&s, dim);
    int ok = rc_advance(&s, 0.5) == 0;
    double a1 = mode(&s, dim);
    ok = ok && rc_advance(&s, T) == 0;
    double a2 = mode(&s, dim);
    double rate = -log(a2 / a1) / (T - 0.5), want = (dim == 3 ? 2 : 1) * Ds;
    printf("# %dD: mode amplitude %.5f -> %.5f -> %.5f, rate %.5f (Laplace-Beltrami %.5f), "
           "%zu band particles, dt = %.3g\n",
           dim, a0, a1, a2, rate, want, s.sc.band[0]->nbi, s.dt);
    /* measured +0.20 % (circle, dx = 0.05) and +0.77 % (sphere, dx = 0.1)
     * with eq. (10) on the band (surface_norm.c); before, +0.66 % and +0.92 % */
    const double lim = dim == 3 ? 0.020 : 0.005;
    tap_ok(ok && fabs(rate / want - 1) <= lim,
           "%s: cos(theta) mode decays at %.4f, Laplace-Beltrami rate %.4f (%+.2f%%, limit %.1f%%)",
           dim == 3 ? "sphere" : "circle", rate, want, 100 * (rate / want - 1), 100 * lim);
    double drift = rc_mass_drift(&s, 0);
    tap_ok(drift <= 2e-15, "%s: surface mass conserved to %.2e (limit 2e-15) over %ld steps",
           dim == 3 ? "sphere" : "circle", drift, s.st.step);
    rc_free(&c, &s);
}

/* amplitude of the second harmonic (cos 2 theta on the circle, Y2 on the
 * sphere) of Gamma about its mean, area weighted */
static int mode2_sin; /* the circle's sin 2 theta instead of cos 2 theta */

static double mode2(const rdsph_sim *s, int dim)
{
    const rdsph_band *b = s->sc.band[0];
    double num = 0, den = 0, mean = 0, area = 0;
    for (size_t e = 0; e < b->nbi; e++)
        mean += b->A[e] * s->st.G[0][0][e], area += b->A[e];
    mean /= area;
    for (size_t e = 0; e < b->nbi; e++) {
        double x[3];
        rdsph_lat_pos(&s->sc.L, (size_t)b->idx[e], x);
        double f;
        if (dim == 3) {
            const double c = x[2] / sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
            f = (3 * c * c - 1) / 2;
        } else {
            const double r2 = x[0] * x[0] + x[1] * x[1];
            f = mode2_sin ? 2 * x[0] * x[1] / r2 : (x[0] * x[0] - x[1] * x[1]) / r2;
        }
        num += b->A[e] * (s->st.G[0][0][e] - mean) * f;
        den += b->A[e] * f * f;
    }
    return num / den;
}

/* The second-harmonic scene (a circle, or a sphere in its octant) at dx,
 * to time T, into text_buf; time_extra adds to the time section. */
static int harmonic_quarter; /* the circle in its quarter x, y > 0 (symmetry faces) */

static void harmonic_text(int dim, const char *dx, double Ds, double T, const char *time_extra)
{
    snprintf(text_buf, sizeof text_buf,
             "dimension: %d\ndx: %s\ndomain: {min: [%s], max: [%s]}\nphases: [out, in]\n"
             "geometry: [{shape: %s, center: [%s], radius: 1, phase: in}]\n"
             "species: [{name: A, diffusivity: {out: 0, in: 0}, initial: 0, "
             "surface_diffusivity: %g, initial_surface: \"%s\"}]\n"
             "interfaces: [{name: s, phases: [out, in], model: noflux, slots: {species: A}}]\n"
             "time: {end: %g%s}\n",
             dim, dx,
             dim == 3           ? "0, 0, 0"
             : harmonic_quarter ? "0, 0"
                                : "-1.5, -1.5",
             dim == 3 ? "1.5, 1.5, 1.5" : "1.5, 1.5", dim == 3 ? "sphere" : "disk",
             dim == 3 ? "0, 0, 0" : "0, 0", Ds,
             dim == 3    ? "1 + 0.25*(3*z*z/(x*x + y*y + z*z) - 1)"
             : mode2_sin ? "1 + 0.5*sin(2*theta)"
                         : "1 + 0.5*cos(2*theta)",
             T, time_extra);
}

/* The second harmonic decays at the Laplace-Beltrami rate l(l+1) Ds/R^2
 * (sphere, l = 2) or k^2 Ds/R^2 (circle, k = 2); measured at dx = 0.05 and
 * 0.025, the error must be within 0.15 % (circle) and 0.08 % (sphere) at
 * 0.025 and fall with dx.  The
 * sphere runs in its octant (the symmetry faces are exact mirrors). */
static void second_harmonic(int dim)
{
    const double Ds = 0.1, T = 1.0, t1 = 0.1, want = (dim == 3 ? 6 : 4) * Ds;
    const char *dxs[2] = {"0.05", "0.025"};
    double err[2] = {0, 0};
    for (int r = 0; r < 2; r++) {
        harmonic_text(dim, dxs[r], Ds, T, "");
        rdsph_case c;
        rdsph_sim s;
        if (!tap_ok(rc_load(&c, &s, "harmonic.yaml", text_buf, NULL, 0) == 0,
                    "%dD second-harmonic scene loads at dx = %s", dim, dxs[r]))
            return;
        int ok = rc_advance(&s, t1) == 0;
        const double a1 = mode2(&s, dim);
        ok = ok && rc_advance(&s, T) == 0;
        const double a2 = mode2(&s, dim), rate = -log(a2 / a1) / (T - t1);
        err[r] = ok ? rate / want - 1 : NAN;
        printf("# %dD dx = %s: second harmonic %.5f -> %.5f, rate %.5f (Laplace-Beltrami %.3f, "
               "%+.3f%%), %zu band particles\n",
               dim, dxs[r], a1, a2, rate, want, 100 * err[r], s.sc.band[0]->nbi);
        rc_free(&c, &s);
    }
    /* measured +0.307 % and +0.055 % (circle), +0.245 % and +0.029 % (sphere)
     * with eq. (10) normalised on the band (surface_norm.c); before, +0.515 %
     * and +0.252 %, +0.351 % and +0.135 %; before the band kept the
     * particles beyond a cut cell, +1.24 % and +0.92 % (circle, a plateau:
     * +0.86 % at dx = 0.0125) */
    const double lim = dim == 3 ? 0.0008 : 0.0015;
    tap_ok(fabs(err[1]) <= lim,
           "%s: the second harmonic decays within %+.3f%% of its rate at dx = 0.025 (limit "
           "%.2f%%)",
           dim == 3 ? "sphere, Y2" : "circle, cos 2 theta", 100 * err[1], 100 * lim);
    tap_ok(fabs(err[1]) <= 0.75 * fabs(err[0]),
           "%s: the error falls with dx (%+.3f%% at 0.05, %+.3f%% at 0.025)",
           dim == 3 ? "sphere, Y2" : "circle, cos 2 theta", 100 * err[0], 100 * err[1]);
}

/* The rate error of the second harmonic over [t1, T] in the scene of
 * harmonic_text with time_extra; *drift (if not NULL) gets the larger of
 * itself and the run's mass drift.  NAN, and *ok = 0, if it fails. */
static double harmonic_run(int dim, const char *dx, double Ds, double t1, double T,
                           const char *time_extra, int *ok, double *drift)
{
    const double want = (dim == 3 ? 6 : 4) * Ds;
    harmonic_text(dim, dx, Ds, T, time_extra);
    rdsph_case c;
    rdsph_sim s;
    if (rc_load(&c, &s, "harmonic_dt.yaml", text_buf, NULL, 0))
        return *ok = 0, NAN;
    int r = rc_advance(&s, t1) == 0;
    const double a1 = mode2(&s, dim);
    r = r && rc_advance(&s, T) == 0;
    const double err = -log(mode2(&s, dim) / a1) / (T - t1) / want - 1;
    if (drift)
        *drift = fmax(*drift, rc_mass_drift(&s, 0));
    rc_free(&c, &s);
    *ok = *ok && r;
    return r ? err : NAN;
}

/* The same mode at a fixed small dt (4e-4: the rate moves by under 1e-6 of
 * itself from there to 2e-4 and 1e-4), over t in [0.1, 0.6], where the
 * rate's error is the space discretisation's alone.  At the stable dt
 * above, the time error is positive and offsets the space error, which is
 * negative (3D at dx = 0.05: +0.245 % at the stable dt, -1.02 % here).
 * Measured: circle -0.1381 % and -0.0724 % at dx = 0.025 and 0.0125 (it
 * levels off: tools/surface-study, four levels), sphere -1.046 % and
 * -0.278 % at 0.05 and 0.025; the limits are 2.5x these, and the error
 * must fall to 0.6x at most over a halving of dx. */
static void harmonic_space(int dim)
{
    const double Ds = 0.1, T = 0.6, t1 = 0.1;
    const char *dxs[2] = {dim == 3 ? "0.05" : "0.025", dim == 3 ? "0.025" : "0.0125"};
    const double lim[2] = {2.5 * (dim == 3 ? 1.046e-2 : 1.381e-3),
                           2.5 * (dim == 3 ? 2.78e-3 : 7.24e-4)};
    double err[2] = {NAN, NAN};
    int ok = 1;
    for (int r = 0; r < 2 && ok; r++)
        err[r] = harmonic_run(dim, dxs[r], Ds, t1, T, ", dt: 4e-4", &ok, NULL);
    const char *what = dim == 3 ? "sphere, Y2" : "circle, cos 2 theta";
    tap_ok(ok, "%s at dt = 4e-4: the scenes load and run at dx = %s and %s", what, dxs[0], dxs[1]);
    tap_ok(fabs(err[0]) <= lim[0] && fabs(err[1]) <= lim[1],
           "%s at dt = 4e-4 (the space error alone): %+.4f %% and %+.4f %% (limits %.3f %% and "
           "%.3f %%)",
           what, 100 * err[0], 100 * err[1], 100 * lim[0], 100 * lim[1]);
    tap_ok(fabs(err[1]) <= 0.6 * fabs(err[0]),
           "%s at dt = 4e-4: the space error falls with dx "
           "(%.2fx a halving, at most 0.6x)",
           what, fabs(err[1] / err[0]));
}

/* A generated structure has no signed distance for the foot points: the
 * consistent operator is refused there, at the key's position, before
 * anything runs. */
static void consistent_refused(void)
{
    static const char text[] =
        "dimension: 2\ndx: 0.25\ndomain: {min: [0, 0], max: [8, 8]}\nphases: [air, solid]\n"
        "geometry: [{shape: porous, generator: blobs, porosity: 0.5, feature_size: 2, seed: 3, "
        "phase: solid}]\n"
        "species: [{name: A, diffusivity: {air: 1}, initial: 1, surface_diffusivity: 1, "
        "initial_surface: 0}]\n"
        "interfaces: [{name: s, phases: [air, solid], model: noflux, slots: {species: A}}]\n"
        "time: {end: 0.1,\n       surface_diffusion: consistent}\n";
    rdsph_case c;
    rdsph_sim s;
    rdsph_err err;
    int rc = rdsph_case_load(&c, "porous.yaml", text, NULL, 0, &err);
    if (!rc)
        rc = rdsph_sim_init(&s, &c, 0, &err), rdsph_sim_fini(&s);
    const char *msg = rc ? rc_err(&err) : "";
    printf("# %s\n", msg);
    tap_ok(rc == RDSPH_EINPUT && strstr(msg, "porous.yaml:9:27:") &&
               strstr(msg, "consistent needs a geometry of shapes"),
           "consistent on a generated structure: refused at the key (code %d)", rc);
    rdsph_case_fini(&c);
}

/* The consistent operator (`time.surface_diffusion: consistent`,
 * surface_pairs.c) at the fixed dt of harmonic_space (the space error
 * alone): the rate of the circle's cos 2 theta and sin 2 theta (fluxes
 * peaking on the lattice's diagonals and on its axes) and of the sphere's
 * Y2 in its octant (mirror images across three symmetry faces) must
 * converge at order >= 1.5; measured (tools/surface-study, dt = 2e-4):
 * circle -0.059 / -0.017 / -0.0046 % (cos) and -0.064 / -0.015 / -0.0045 %
 * (sin) at dx = 0.025 / 0.0125 / 0.00625, sphere -1.50 / -0.360 / -0.086 /
 * -0.022 % at dx = 0.1 ... 0.0125, where the paper's operator keeps
 * -0.07 % and -0.13 % on the circle.  The limits are 2.5x the values this
 * test measures (printed); the quarter circle must give the whole
 * circle's rate (the solve of the weights restricted to the symmetric
 * part: equal to 1.5e-13 when it converges; 3.5e-8 apart as truncated,
 * limit 1e-7), and surface mass stays conserved to round-off. */
static void consistent_mode(int dim, int sin_mode, double lim0, double lim1)
{
    const double Ds = 0.1, T = 0.6, t1 = 0.1;
    const char *dxs[3] = {dim == 3 ? "0.1" : "0.025", dim == 3 ? "0.05" : "0.0125", "0.025"};
    double err[3] = {NAN, NAN, NAN}, drift = 0;
    int ok = 1;
    mode2_sin = sin_mode;
    for (int r = 0; r < (dim == 2 && !sin_mode ? 3 : 2) && ok; r++) {
        harmonic_quarter = r == 2;
        err[r] = harmonic_run(dim, dxs[r], Ds, t1, T, ", dt: 4e-4, surface_diffusion: consistent",
                              &ok, &drift);
    }
    harmonic_quarter = 0, mode2_sin = 0;
    const char *what = dim == 3   ? "sphere, Y2"
                       : sin_mode ? "circle, sin 2 theta"
                                  : "circle, cos 2 theta";
    const double order = log(fabs(err[0] / err[1])) / log(2);
    tap_ok(ok && fabs(err[0]) <= lim0 && fabs(err[1]) <= lim1,
           "consistent, %s at dt = 4e-4: %+.4f %% and %+.4f %% at dx = %s and %s (limits %.3f %% "
           "and %.4f %%)",
           what, 100 * err[0], 100 * err[1], dxs[0], dxs[1], 100 * lim0, 100 * lim1);
    tap_ok(order >= 1.5, "consistent, %s: order %.2f (at least 1.5)", what, order);
    if (dim == 2 && !sin_mode) {
        tap_ok(fabs(err[2] - err[0]) <= 1e-7,
               "consistent, the quarter circle (two symmetry faces) decays at the whole circle's "
               "rate: %.2e apart (limit 1e-7)",
               fabs(err[2] - err[0]));
        tap_ok(drift <= 2e-15, "consistent: surface mass conserved to %.2e (limit 2e-15)", drift);
        consistent_refused();
    }
}

/* Multirate against single rate where it engages: the same mode with the
 * species also diffusing in the bulk (D = 1 on both sides, the noflux
 * model keeps bulk and surface apart), so bulk diffusion sets dt and
 * surface diffusion runs every m steps.  The error multirate adds to the
 * decay rate must not exceed the single-rate run's own error. */
static void multirate_mode(int dim, double Ds)
{
    const double T = 1.5, want = (dim == 3 ? 2 : 1) * Ds;
    double rate[3] = {0, 0, 0}, dt0 = 0;
    char fine[64] = "";
    int m[3] = {0, 0, 0}, stages = 0, ok = 1;
    /* single rate, multirate, and (D_s = 1) single rate at an eighth of
     * the dt: the time-converged reference the two are measured against */
    for (int on = 0; on < (Ds < 0.5 ? 2 : 3); on++) {
        snprintf(text_buf, sizeof text_buf,
                 "dimension: %d\ndx: %s\ndomain: {min: [%s], max: [%s]}\nphases: [out, in]\n"
                 "geometry: [{shape: %s, center: [%s], radius: 1, phase: in}]\n"
                 "species: [{name: A, diffusivity: {out: 1, in: 1}, initial: \"2 + x\", "
                 "surface_diffusivity: %g, initial_surface: \"1 + 0.5*cos(theta)\"}]\n"
                 "interfaces: [{name: s, phases: [out, in], model: noflux, slots: {species: A}}]\n"
                 "time: {end: %g, multirate: %s%s}\n",
                 dim, dim == 3 ? "0.1" : "0.05", dim == 3 ? "-1.5, -1.5, -1.5" : "-1.5, -1.5",
                 dim == 3 ? "1.5, 1.5, 1.5" : "1.5, 1.5", dim == 3 ? "sphere" : "disk",
                 dim == 3 ? "0, 0, 0" : "0, 0", Ds, T, on == 1 ? "true" : "false",
                 on == 2 ? fine : "");
        rdsph_case c;
        rdsph_sim s;
        if (!tap_ok(rc_load(&c, &s, "mr.yaml", text_buf, NULL, 0) == 0, "%dD multirate scene loads",
                    dim))
            return;
        if (on == 0)
            dt0 = s.dt, snprintf(fine, sizeof fine, ", dt: %.17g", s.dt / 8);
        ok = ok && rc_advance(&s, 0.5) == 0;
        const double a1 = mode(&s, dim);
        ok = ok && rc_advance(&s, T) == 0;
        rate[on] = -log(mode(&s, dim) / a1) / (T - 0.5);
        m[on] = s.multirate;
        if (on == 1)
            stages = s.sd_stages;
        rc_free(&c, &s);
    }
    if (Ds < 0.5) { /* Heun windows (m ~ 35) */
        const double single = fabs(rate[0] / want - 1), added = fabs(rate[1] / rate[0] - 1);
        /* (with eq. (10) normalised on the band, surface_norm.c, the
         * single-rate error of the circle fell to 0.001 %: the window's own
         * time error, 0.006 %, is held to 0.02 %) */
        tap_ok(ok && m[0] == 1 && m[1] > 2 && stages == 2 && added <= fmax(single, 2e-4),
               "%s with bulk diffusion, D_s = %g: surface diffusion every %d steps (Heun) changes "
               "the decay rate by %.3f%% (%.5f against %.5f single rate), no more than the "
               "single-rate error %.3f%% or 0.02%%",
               dim == 3 ? "sphere" : "circle", Ds, m[1], 100 * added, rate[1], rate[0],
               100 * single);
        return;
    }
    /* D_s = 1: the limits are close (Heun's m would be 3) and RKL2
     * stretches the window to time.multirate_window.  Forward Euler at the
     * bulk's dt has a time error of its own (lambda dt / 2 in the rate),
     * which here offsets part of the space error: the two runs are
     * measured against the single rate at dt / 8 */
    const double e_single = fabs(rate[0] / rate[2] - 1), e_multi = fabs(rate[1] / rate[2] - 1);
    tap_ok(ok && m[0] == 1 && m[1] > 2 && stages >= 3 && e_multi <= e_single,
           "%s with bulk diffusion, D_s = %g: surface diffusion every %d steps (RKL2, %d stages) "
           "is %.3f%% off the decay rate at dt / 8 (%.5f against %.5f), single rate at dt = "
           "%.3g %.3f%% (%.5f); the space error %+.2f%%",
           dim == 3 ? "sphere" : "circle", Ds, m[1], stages, 100 * e_multi, rate[1], rate[2], dt0,
           100 * e_single, rate[0], 100 * (rate[2] / want - 1));
}

static void langmuir_closed(void)
{
    const double k1 = 1.0, k2 = 0.2, gmax = 1.0, C0 = 0.8;
    snprintf(
        text_buf, sizeof text_buf,
        "dimension: 2\ndx: 0.05\ndomain: {min: [0, 0], max: [2, 2], boundaries: {x-: no-flux}}\n"
        "phases: [gas, solid]\n"
        "geometry: [{shape: disk, center: [1.0, 1.1], radius: 0.55, phase: solid}]\n"
        "species: [{name: A, diffusivity: {gas: 1.0}, initial: %g}]\n"
        "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}, "
        "parameters: {k1: %g, k2: %g, Gmax: %g}}]\ntime: {end: 40}\n",
        C0, k1, k2, gmax);
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load(&c, &s, "closed.yaml", text_buf, NULL, 0) == 0, "closed Langmuir loads"))
        return;
    double b0, m0, area;
    rdsph_sim_mass(&s, 0, &b0, &m0, &area);
    const double vol = b0 / C0;
    int ok = rc_advance(&s, 40) == 0;
    /* eq. (19) with depletion: C V + G A = C0 V, G = k1 Gmax C / (k1 C + k2) */
    double apv = area / vol;
    double qa = k1, qb = k2 + k1 * gmax * apv - k1 * C0, qc = -k2 * C0;
    double Ceq = (-qb + sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
    double Geq = k1 * gmax * Ceq / (k1 * Ceq + k2);
    double b, m;
    rdsph_sim_mass(&s, 0, &b, &m, NULL);
    tap_ok(ok, "closed Langmuir runs to t = 40 (%ld steps)", s.st.step);
    /* locally, every interface particle sits on eq. (19) at its own C */
    double worst = 0;
    for (size_t e = 0; e < s.sc.band[0]->nbi; e++) {
        double cl = s.st.C[0][s.sc.band[0]->idx[e]];
        worst = tap_max(worst, fabs(s.st.G[0][0][e] - k1 * gmax * cl / (k1 * cl + k2)));
    }
    /* measured 9.3e-7 */
    tap_ok(worst <= 2.8e-6,
           "closed Langmuir: max |Gamma_i - eq. (19)(C_i)| = %.2e (limit 2.8e-6: 3 x the measured "
           "9.3e-7)",
           worst);
    /* globally, the depletion-corrected prediction */
    tap_ok(fabs(b / vol / Ceq - 1) <= 5e-7,
           "closed Langmuir: mean C %.9f vs %.9f predicted with depletion (rel %.1e, limit 5e-7)",
           b / vol, Ceq, fabs(b / vol / Ceq - 1));
    /* measured 6.1e-8 */
    tap_ok(fabs(mean_G(&s, 0, 0) / Geq - 1) <= 1.8e-7,
           "closed Langmuir: <Gamma> %.9f vs %.9f predicted (rel %.1e, limit 1.8e-7)",
           mean_G(&s, 0, 0), Geq, fabs(mean_G(&s, 0, 0) / Geq - 1));
    double cref, gref;
    rdsph_ref_langmuir_closed(k1, k2, gmax, apv, C0, 0, 40, &cref, &gref);
    tap_near(Geq, gref, 1e-12, "closed Langmuir: eq. (19) root agrees with the GSL ODE at t = 40");
    tap_ok(rc_mass_drift(&s, 0) <= 8e-13, "closed Langmuir: mass conserved to %.2e (limit 8e-13)",
           rc_mass_drift(&s, 0));
    rc_free(&c, &s);
}

int main(int argc, char **argv)
{
    const char *what = argc > 1 ? argv[1] : "all";
    const char *const modes[] = {"competitive", "circle",   "sphere",    "langmuir",
                                 "order",       "harmonic", "consistent"};
    const int checks[] = {6, 10, 10, 7, 6, 14, 9};
    int plan = 0;
    for (int k = 0; k < 7; k++)
        plan += !strcmp(what, "all") || !strcmp(what, modes[k]) ? checks[k] : 0;
    tap_plan(plan);
    if (!strcmp(what, "all") || !strcmp(what, "competitive"))
        competitive();
    if (!strcmp(what, "all") || !strcmp(what, "circle"))
        surface_diffusion(2), multirate_mode(2, 0.1), multirate_mode(2, 1);
    if (!strcmp(what, "all") || !strcmp(what, "sphere"))
        surface_diffusion(3), multirate_mode(3, 0.1), multirate_mode(3, 1);
    if (!strcmp(what, "all") || !strcmp(what, "langmuir"))
        langmuir_closed();
    if (!strcmp(what, "all") || !strcmp(what, "order"))
        exchange_order();
    if (!strcmp(what, "all") || !strcmp(what, "harmonic"))
        second_harmonic(2), second_harmonic(3), harmonic_space(2), harmonic_space(3);
    if (!strcmp(what, "all") || !strcmp(what, "consistent")) /* limits: 2.5x the measured */
        consistent_mode(2, 0, 2.5 * 5.79e-4, 2.5 * 1.66e-4),
            consistent_mode(2, 1, 2.5 * 6.50e-4, 2.5 * 1.52e-4),
            consistent_mode(3, 0, 2.5 * 1.487e-2, 2.5 * 3.64e-3);
    return tap_done();
}
