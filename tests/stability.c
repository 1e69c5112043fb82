/* stability.c — hard cases stay bounded, positive and conservative, or are
 * refused up front (the `stability` suite).  Argument: the case to run;
 * see main().  Each asserts bounds at every step, conservation in closed
 * scenes and an expected value. */
#include <time.h>

#include "effects/effect.h"
#include "runcase.h"
#include "tap.h"

static char text[8192];

#define BOX2                                                                                       \
    "dimension: 2\ndx: 0.05\ndomain: {min: [0, 0], max: [1.5, 1.5]}\nphases: [gas, solid]\n"       \
    "geometry: [{shape: disk, center: [0.7, 0.8], radius: 0.4, phase: solid}]\n"

/* Steps to t, recording after every step the lowest C and the largest
 * excursion of Gamma outside [glo, ghi]; the callers assert on both. */
static int bounded_run(rdsph_sim *s, double t, int sp, double glo, double ghi, double *worst_c,
                       double *worst_g)
{
    *worst_c = HUGE_VAL;
    *worst_g = 0;
    while (s->st.t < t - 1e-12) {
        double dt = tap_min(s->dt, t - s->st.t);
        if (rdsph_sim_step(s, dt) || rdsph_sim_sync(s)) {
            printf("# %s\n", s->fail.message);
            return -1;
        }
        for (size_t i = 0; i < s->sc.L.np; i++)
            if (rdsph_lat_interior(&s->sc.L, i) && s->sc.D[sp][i] > 0)
                *worst_c = tap_min(*worst_c, s->st.C[sp][i]);
        for (int k = 0; k < s->c->nif; k++)
            for (int a = 0; a < rdsph_scene_slots(&s->sc, k); a++)
                for (size_t e = 0; e < s->sc.band[k]->nbi; e++) {
                    double g = s->st.G[k][a][e], loc = s->st.m[k][a][e] / s->sc.band[k]->A[e];
                    double over = tap_max(tap_max(glo - g, g - ghi), tap_max(glo - loc, loc - ghi));
                    *worst_g = tap_max(*worst_g, over);
                }
    }
    return 0;
}

static void stiff_langmuir(void)
{
    const double k1 = 1e6, k2 = 2e5;
    snprintf(text, sizeof text,
             BOX2
             "species: [{name: A, diffusivity: {gas: 1}, initial: 0.9}]\n"
             "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}, "
             "parameters: {k1: %g, k2: %g, Gmax: 1}}]\ntime: {end: 24}\n",
             k1, k2);
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load(&c, &s, "stiff.yaml", text, NULL, 0) == 0, "stiff Langmuir loads"))
        return;
    printf("# dt = %.3g set by %s; k1 dt = %.3g\n", s.dt, s.dt_limit, k1 * s.dt);
    double wc, wg;
    int ok = bounded_run(&s, 24, 0, 0, 1, &wc, &wg) == 0;
    tap_ok(ok && wc >= -1e-12 && wg <= 1e-12,
           "stiff Langmuir (k1 = 1e6, k2 = 2e5, k1 dt = %.0f): min C %.3g >= -1e-12, Gamma within "
           "[0, Gmax] (worst excursion %.2g) at every step",
           k1 * s.dt, wc, wg);
    /* at steady state each particle's Gamma (m/A, and the eq. (11) average)
     * sits on eq. (19) at the concentration at the wall it reads: the
     * eq. (11) average <C> about it (no flux: no lead) */
    const rdsph_band *bd = s.sc.band[0];
    double *ac = calloc(bd->nb + 1, sizeof(double)), *cb = calloc(bd->nb + 1, sizeof(double));
    for (size_t e = 0; e < bd->nbi; e++)
        ac[e] = bd->A[e] * s.st.C[0][bd->idx[e]];
    rdsph_band_average(bd, &s.sc.L, 1, &ac, &cb);
    double worst = 0, worst_avg = 0;
    for (size_t e = 0; e < s.sc.band[0]->nbi; e++) {
        double cl = cb[e], geq = k1 * cl / (k1 * cl + k2);
        worst = tap_max(worst, fabs(s.st.m[0][0][e] / s.sc.band[0]->A[e] - geq));
        worst_avg = tap_max(worst_avg, fabs(s.st.G[0][0][e] - geq));
    }
    tap_ok(ok && worst <= 2e-10 && worst_avg <= 2e-10, /* measured 7.6e-11, 6.6e-11 */
           "stiff Langmuir at t = 24: Gamma on eq. (19) at the wall (<C>) within %.2e (eq. (11) "
           "average "
           "%.2e)",
           worst, worst_avg);
    free(ac), free(cb);
    tap_ok(rc_mass_drift(&s, 0) <= 2e-13, "stiff Langmuir: mass drift %.2e (limit 2e-13)",
           rc_mass_drift(&s, 0));
    rc_free(&c, &s);
}

static void stiff_competitive(void)
{
    snprintf(text, sizeof text,
             BOX2 "species: [{name: O, diffusivity: {gas: 1}, initial: 1}, {name: R, diffusivity: "
                  "{gas: 1}, initial: 1}]\n"
                  "interfaces: [{name: w, phases: [gas, solid], model: competitive_langmuir, "
                  "slots: {oxy: O, chr: R}, "
                  "parameters: {k1_oxy: 1e4, k2_oxy: 1e4, k1_chr: 1e4, k2_chr: 1e4}}]\n"
                  "reservoirs: [{name: bulk, region: {shape: all}, values: {O: 1, R: 1}}]\ntime: "
                  "{end: 0.5, dt: 1e-3}\n"); /* the held bulk does not diffuse: k dt = 10 */
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load(&c, &s, "comp.yaml", text, NULL, 0) == 0, "stiff competitive loads"))
        return;
    double worst = 0, worst_eq = 0;
    int ok = 1;
    while (ok && s.st.t < 0.5 - 1e-12) {
        ok = rdsph_sim_step(&s, tap_min(s.dt, 0.5 - s.st.t)) == 0 && rdsph_sim_sync(&s) == 0;
        for (size_t e = 0; e < s.sc.band[0]->nbi; e++) {
            double go = s.st.G[0][0][e], gc = s.st.G[0][1][e], v = 1 - go - gc;
            worst = tap_max(worst, tap_max(tap_max(-go, go - 1),
                                           tap_max(tap_max(-gc, gc - 1), tap_max(-v, v - 1))));
        }
    }
    for (size_t e = 0; e < s.sc.band[0]->nbi; e++)
        for (int a = 0; a < 2; a++)
            worst_eq = tap_max(worst_eq, fabs(s.st.G[0][a][e] - 1.0 / 3));
    tap_ok(ok && worst <= 1e-12,
           "stiff competitive (rates x 1e4, k dt = %.0f): both coverages and "
           "the vacancy in [0, 1] at every step (worst excursion %.2g)",
           1e4 * s.dt, worst);
    tap_ok(worst_eq <= 1e-15, "stiff competitive: equilibrium 1/3 of eq. (17) reached within %.2e",
           worst_eq);
    rc_free(&c, &s);
}

static void contrast(void)
{
    /* bulk 1e4 vs 1e-4 between phases, surface 1e-4 .. bulk; pure diffusion:
     * values stay within the initial range [0.2, 1] */
    snprintf(text, sizeof text,
             "dimension: 2\ndx: 0.05\ndomain: {min: [0, 0], max: [1, 1]}\nphases: [fast, slow]\n"
             "geometry: [{shape: disk, center: [0.5, 0.5], radius: 0.3, phase: slow}]\n"
             "species: [{name: A, diffusivity: {fast: 1e4, slow: 1e-4}, initial: \"0.6 + "
             "0.4*sin(7*x)*cos(5*y)\", "
             "surface_diffusivity: 1e-4, initial_surface: \"0.6 + 0.4*cos(theta)\"}]\n"
             "interfaces: [{name: w, phases: [fast, slow], model: noflux, slots: {species: A}}]\n"
             "time: {end: 1e-3}\n");
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load(&c, &s, "contrast.yaml", text, NULL, 0) == 0, "contrast scene loads"))
        return;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (size_t i = 0; i < s.sc.L.np; i++)
        if (rdsph_lat_interior(&s.sc.L, i))
            lo = tap_min(lo, s.st.C[0][i]), hi = tap_max(hi, s.st.C[0][i]);
    double over = 0;
    int ok = 1;
    while (ok && s.st.t < 1e-3 - 1e-15) {
        ok = rdsph_sim_step(&s, tap_min(s.dt, 1e-3 - s.st.t)) == 0;
        for (size_t i = 0; i < s.sc.L.np; i++)
            if (rdsph_lat_interior(&s.sc.L, i))
                over = tap_max(over, tap_max(lo - s.st.C[0][i], s.st.C[0][i] - hi));
    }
    tap_ok(ok && over <= 1e-9,
           "diffusivity contrast 1e-4 : 1e4 (%ld steps): no value outside the "
           "initial range [%.4f, %.4f] by more than 1e-9 (worst %.2e)",
           s.st.step, lo, hi, over);
    tap_ok(rc_mass_drift(&s, 0) <= 4e-14, "contrast: mass drift %.2e (limit 4e-14)",
           rc_mass_drift(&s, 0));
    rc_free(&c, &s);
}

static void fringes(void)
{
    /* a one-particle-thick throat between two solids, isolated single solid
     * particles, and two disks almost touching */
    snprintf(text, sizeof text,
             "dimension: 2\ndx: 0.05\ndomain: {min: [0, 0], max: [2, 1]}\nphases: [gas, solid]\n"
             "geometry:\n"
             "  - {shape: box, min: [0.2, 0.0], max: [0.6, 0.46], phase: solid}\n"
             "  - {shape: box, min: [0.2, 0.49], max: [0.6, 1.0], phase: solid}\n"
             "  - {shape: box, min: [1.02, 0.32], max: [1.03, 0.33], phase: solid}\n"
             "  - {shape: box, min: [1.02, 0.72], max: [1.03, 0.73], phase: solid}\n"
             "  - {shape: disk, center: [1.45, 0.5], radius: 0.2, phase: solid}\n"
             "  - {shape: disk, center: [1.8505, 0.5], radius: 0.2, phase: solid}\n"
             "species: [{name: A, diffusivity: {gas: 1}, initial: \"0.5 + 0.4*x/2\", "
             "surface_diffusivity: 0.5, initial_surface: 0.3}]\n"
             "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}, "
             "parameters: {k1: 5, k2: 1, Gmax: 1}}]\ntime: {end: 2}\n");
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load(&c, &s, "fringe.yaml", text, NULL, 0) == 0, "fringe geometry loads"))
        return;
    /* the throat is one particle row (y = 0.475) and the two specks are one
     * particle each */
    int throat = 0, specks = 0;
    for (size_t i = 0; i < s.sc.L.np; i++) {
        double x[3];
        if (rdsph_lat_pos(&s.sc.L, i, x))
            continue;
        if (x[0] > 0.2 && x[0] < 0.6 && s.sc.L.phase[i] == 0)
            throat++;
        if (x[0] > 0.9 && x[0] < 1.1 && s.sc.L.phase[i] == 1)
            specks++;
    }
    tap_ok(throat == 8 && specks == 2,
           "fringes: a one-particle throat (%d gas particles in the "
           "8-particle-long slot) and two single-particle solids (%d)",
           throat, specks);
    double amin = HUGE_VAL, amax = 0;
    for (size_t e = 0; e < s.sc.band[0]->nbi; e++)
        amin = tap_min(amin, s.sc.band[0]->A[e]), amax = tap_max(amax, s.sc.band[0]->A[e]);
    printf("# %zu band particles, areas %.2e .. %.2e\n", s.sc.band[0]->nbi, amin, amax);
    double wc, wg;
    int ok = bounded_run(&s, 2, 0, 0, 1, &wc, &wg) == 0;
    tap_ok(ok && wc >= -1e-12, "fringes: bulk C stays >= -1e-12 (min %.3g)", wc);
    /* Gamma (eq. (11) average) within the model's range [0, Gmax]; the local
     * m/A of sliver particles may stray, which is what eq. (11) is for */
    double gout = 0;
    for (size_t e = 0; e < s.sc.band[0]->nbi; e++)
        gout = tap_max(gout, tap_max(-s.st.G[0][0][e], s.st.G[0][0][e] - 1));
    tap_ok(ok && gout <= 1e-9, "fringes: Gamma within [0, Gmax] (worst excursion %.2e)", gout);
    tap_ok(rc_mass_drift(&s, 0) <= 2e-14, "fringes: mass drift %.2e (limit 2e-14)",
           rc_mass_drift(&s, 0));
    rc_free(&c, &s);
}

static void saturation(void)
{
    snprintf(text, sizeof text,
             BOX2
             "species: [{name: A, diffusivity: {gas: 1}, initial: 10, "
             "initial_surface: 0.999999999999}]\n"
             "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}, "
             "parameters: {k1: 1e5, k2: 1e-3, Gmax: 1}}]\ntime: {end: 1}\n");
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load(&c, &s, "sat.yaml", text, NULL, 0) == 0, "saturation loads"))
        return;
    double wc, wg;
    int ok = bounded_run(&s, 1, 0, 0, 1, &wc, &wg) == 0;
    tap_ok(ok && wg <= 1e-12,
           "saturation: Gamma = Gmax - 1e-12 under strong adsorption never "
           "exceeds Gmax (worst excursion %.2e)",
           wg);
    rc_free(&c, &s);
}

static void explicit_refusal(void)
{
    snprintf(text, sizeof text,
             BOX2
             "species: [{name: A, diffusivity: {gas: 1}, initial: 1}]\n"
             "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}, "
             "parameters: {k1: 1e4, k2: 1}}]\ntime: {end: 1, exchange: explicit}\n");
    rdsph_case c;
    rdsph_sim s;
    rdsph_err err;
    int rc = rdsph_case_load(&c, "explicit.yaml", text, NULL, 0, &err);
    if (!rc)
        rc = rdsph_sim_init(&s, &c, 0, &err);
    tap_ok(rc == RDSPH_EINPUT && strstr(rc_err(&err), "stable only for dt <") &&
               strstr(rc_err(&err), "time.exchange: implicit"),
           "stiff explicit exchange refused before stepping: %s", rc ? rc_err(&err) : "(accepted)");
    rdsph_sim_fini(&s);
    rdsph_case_fini(&c);
    const char *sets[] = {"time.allow_switch=true"};
    if (tap_ok(rc_load(&c, &s, "explicit.yaml", text, sets, 1) == 0, "allow_switch: accepted")) {
        tap_ok(s.sc.implicit == 1, "allow_switch: switched to the implicit exchange (and said so)");
        rc_free(&c, &s);
    }
}

static void robin_long(const char *root)
{
    (void)root;
    rdsph_case c;
    rdsph_sim s;
    const char *sets[] = {"time.end=1000", "output.times=[1000]"};
    if (!tap_ok(rc_load(&c, &s, "annulus-robin.yaml", NULL, sets, 2) == 0, "Robin annulus loads"))
        return;
    /* steps of the planned dt throughout: the steady state of a split
     * scheme with the second-order exchange (time.exchange: sdirk2)
     * depends on dt at O(dt^2), so a shortened step to land on a time
     * would move it */
    const long half = (long)(500 / s.dt);
    int ok = 1;
    for (long k = 0; k < half && ok; k++)
        ok = rdsph_sim_step(&s, s.dt) == 0;
    double *c500 = malloc(sizeof(double) * s.sc.L.np);
    memcpy(c500, s.st.C[0], sizeof(double) * s.sc.L.np);
    for (long k = 0; k < half && ok; k++)
        ok = rdsph_sim_step(&s, s.dt) == 0;
    double *c1000 = malloc(sizeof(double) * s.sc.L.np); /* the run's own state, as at 500 */
    memcpy(c1000, s.st.C[0], sizeof(double) * s.sc.L.np);
    ok = ok && rdsph_sim_sync(&s) == 0;
    /* steady profile: alpha + beta ln r with D u'(1) = K (u(1) - Ceq), u(2) = 1 */
    const double D = 0.1, K = 1, Ceq = 0.5;
    const double beta = K * (1 - Ceq) / (D + K * log(2.0)), alpha = 1 - beta * log(2.0);
    double se = 0, drift = 0;
    long n = 0;
    for (size_t i = 0; i < s.sc.L.np; i++) {
        double x[3];
        if (rdsph_lat_pos(&s.sc.L, i, x) || s.sc.L.phase[i] != 0)
            continue;
        double r = hypot(x[0], x[1]);
        if (r < 1 || r > 2)
            continue;
        double e = s.st.C[0][i] - (alpha + beta * log(r));
        se += e * e;
        n++;
        drift = tap_max(drift, fabs(c1000[i] - c500[i]));
    }
    free(c500), free(c1000);
    double rms = sqrt(se / (double)n);
    tap_ok(ok && rms <= 0.015,
           "Robin annulus at t = 1000 (%ld steps): RMS error %.3f%% against the "
           "analytic steady profile (validation bound 1.5%%)",
           s.st.step, 100 * rms);
    tap_ok(drift <= 5e-15, "Robin annulus: no drift between t = 500 and 1000 (max |dC| %.2e)",
           drift);
    rc_free(&c, &s);
}

static double step_time(rdsph_sim *s, int n)
{
    double t0 = rdsph_wtime();
    for (int k = 0; k < n; k++)
        if (rdsph_sim_step(s, s->dt)) {
            printf("# step failed: %s\n", s->fail.message);
            return NAN; /* a failed step fails the check that reads this */
        }
    return (rdsph_wtime() - t0) / n;
}

static void units(void)
{
    /* the Langmuir scene in units where C and Gmax are scaled by f: the
     * dimensionless problem (k1 C, k2, G/Gmax) is unchanged */
    double ref[3] = {0, 0, 0}, got;
    const double f[3] = {1.0, 1e-12, 1e12};
    for (int q = 0; q < 3; q++) {
        snprintf(
            text, sizeof text,
            BOX2
            "species: [{name: A, diffusivity: {gas: 1}, initial: %.17g, "
            "min_concentration: %.17g}]\n"
            "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}, "
            "parameters: {k1: %.17g, k2: 0.2, Gmax: %.17g}}]\ntime: {end: 1}\n",
            0.8 * f[q], -1e-12 * f[q], 1.0 / f[q], f[q]);
        rdsph_case c;
        rdsph_sim s;
        if (rc_load(&c, &s, "units.yaml", text, NULL, 0) || rc_advance(&s, 1)) {
            tap_ok(0, "scaled Langmuir (x %g) runs", f[q]);
            continue;
        }
        double b, m, a;
        rdsph_sim_mass(&s, 0, &b, &m, &a);
        got = m / a / f[q];
        if (q == 0)
            ref[0] = got;
        else
            tap_ok(fabs(got / ref[0] - 1) <= 1.3e-15, /* measured 4.4e-16 */
                   "concentrations and capacity x %g: dimensionless "
                   "<Gamma>/Gmax %.12f vs %.12f (rel %.1e, limit 1.3e-15)",
                   f[q], got, ref[0], fabs(got / ref[0] - 1));
        rc_free(&c, &s);
    }
    /* denormals: concentrations down to 1e-300 stay finite (what they cost
     * a step is a speed figure: tools/bench measures it, no timed test) */
    rdsph_case cd[2];
    rdsph_sim sd[2];
    int loaded = 1;
    for (int q = 0; q < 2; q++) {
        snprintf(
            text, sizeof text,
            BOX2
            "species: [{name: A, diffusivity: {gas: 1}, initial: %s}]\n"
            "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}}]\n"
            "time: {end: 1}\n",
            q ? "\"1e-300*exp(-20*x)\"" : "\"exp(-20*x)\"");
        if (rc_load(&cd[q], &sd[q], "tiny.yaml", text, NULL, 0)) {
            loaded = 0;
            if (q)
                rc_free(&cd[0], &sd[0]);
            break;
        }
    }
    if (!tap_ok(loaded, "the unit-scale and 1e-300 scenes load"))
        return;
    for (int q = 0; q < 2; q++)
        step_time(&sd[q], 60);
    int finite = 1;
    for (size_t i = 0; i < sd[1].sc.L.np; i++)
        finite &= isfinite(sd[1].st.C[0][i]);
    for (size_t e = 0; e < sd[1].sc.band[0]->nbi; e++)
        finite &= isfinite(sd[1].st.G[0][0][e]);
    tap_ok(finite, "concentrations down to 1e-300: no NaN or Inf");
    for (int q = 0; q < 2; q++)
        rc_free(&cd[q], &sd[q]);
}

/* A front reaching a strongly adsorbing wall: C = 1 beyond x = 1.3, 0 nearer
 * the disk, so that a band particle's own C is far below the <C> about it
 * through which the exchange reads the wall: it gives what it holds and no
 * more (exchange.c), C stays >= 0 and mass is conserved. */
static void front(void)
{
    snprintf(text, sizeof text,
             BOX2 "species: [{name: A, diffusivity: {gas: 1}, initial: {gas: 0, regions: [{region: "
                  "{shape: box, min: [1.3, 0], max: [1.5, 1.5]}, value: 1}]}}]\n"
                  "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: "
                  "A}, parameters: {k1: 1e4, k2: 1, Gmax: 1}}]\ntime: {end: 2}\n");
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load(&c, &s, "front.yaml", text, NULL, 0) == 0, "front loads"))
        return;
    double wc, wg;
    int ok = bounded_run(&s, 2, 0, 0, 1, &wc, &wg) == 0;
    tap_ok(ok && wc >= -1e-12 && wg <= 1e-12,
           "a front on a strongly adsorbing wall (k1 = 1e4): min C %.3g >= -1e-12, Gamma within "
           "[0, Gmax] (worst excursion %.2g) at every step; %ld particle-steps gave all they held",
           wc, wg, s.ctx.wall_limited);
    tap_ok(rc_mass_drift(&s, 0) <= 8e-15, "front: mass drift %.2e (limit 8e-15)",
           rc_mass_drift(&s, 0));
    rc_free(&c, &s);
}

/* Cut cells (domain.walls: cut) at the explicit limit: a no-flux disk (2D)
 * and sphere (3D) at a coarse dx, time.safety = 1, from a step: the
 * volume-weighted norm of C - <C> never grows (forward Euler's iteration
 * is a contraction there only if no cut row lifts the operator's largest
 * eigenvalue above the interior's, volumes.c), mass stays, and each
 * phase's volume is its cut cells' (within the supersampling). */
static void cutcells(void)
{
    static const char *const geo[2] = {
        "dimension: 2\ndx: 0.1\ndomain: {min: [0, 0], max: [3, 3]}\nphases: [gas, solid]\n"
        "geometry: [{shape: disk, center: [1.43, 1.51], radius: 0.97, phase: solid}]\n",
        "dimension: 3\ndx: 0.1\ndomain: {min: [0, 0, 0], max: [1.6, 1.6, 1.6]}\nphases: [gas, "
        "solid]\ngeometry: [{shape: sphere, center: [0.77, 0.81, 0.79], radius: 0.53, phase: "
        "solid}]\n"};
    const double solid[2] = {M_PI * 0.97 * 0.97, 4.0 / 3 * M_PI * 0.53 * 0.53 * 0.53};
    const double box[2] = {9, 1.6 * 1.6 * 1.6};
    for (int d = 0; d < 2; d++) {
        snprintf(text, sizeof text,
                 "%sspecies: [{name: A, diffusivity: {gas: 1}, initial: {gas: 0, regions: "
                 "[{region: {shape: half-space, point: %s, normal: %s}, value: "
                 "1}]}}]\ntime: {end: 1000, safety: 1}\n",
                 geo[d], d ? "[1.1, 0, 0]" : "[1.9, 0]", d ? "[-1, 0, 0]" : "[-1, 0]");
        rdsph_case c;
        rdsph_sim s;
        if (!tap_ok(rc_load(&c, &s, "cut.yaml", text, NULL, 0) == 0, "%dD cut cells load", 2 + d))
            return;
        const rdsph_lattice *L = &s.sc.L;
        const double *vol = s.sc.vol[0];
        double vg = 0, n0 = 0;
        for (size_t i = 0; i < L->np; i++)
            if (rdsph_lat_interior(L, i) && s.sc.D[0][i] > 0)
                vg += L->V * (vol ? vol[i] : 1.0);
        const double ev = fabs(vg - (box[d] - solid[d])) / (box[d] - solid[d]);
        double grow = 0, mean = 0;
        int ok = vol != NULL;
        for (long k = 0; k < 3000 && ok; k++) {
            double m = 0, w = 0, n = 0;
            for (size_t i = 0; i < L->np; i++)
                if (rdsph_lat_interior(L, i) && s.sc.D[0][i] > 0)
                    m += vol[i] * s.st.C[0][i], w += vol[i];
            mean = m / w;
            for (size_t i = 0; i < L->np; i++)
                if (rdsph_lat_interior(L, i) && s.sc.D[0][i] > 0)
                    n += vol[i] * (s.st.C[0][i] - mean) * (s.st.C[0][i] - mean);
            if (k > 0)
                grow = tap_max(grow, sqrt(n / n0) - 1);
            n0 = n;
            ok = rdsph_sim_step(&s, s.dt) == 0;
            if (!ok)
                printf("# step %ld: %s\n", k, s.fail.message);
        }
        printf("# %dD: dt = %.4g (%s), gas volume off by %.2e of the true, %ld steps\n", 2 + d,
               s.dt, s.dt_limit, ev, (long)s.st.step);
        tap_ok(ok && grow <= 1e-12,
               "%dD cut cells at time.safety = 1: the norm of C - <C> never grows (largest "
               "step-to-step growth %.2e)",
               2 + d, grow);
        /* measured: drift 7.3e-14 and 4.4e-12 (the same with the staircase: round-off
         * over 3,000 steps), volume 2.1e-4 and 9.3e-5 off (the staircase's: 9.8e-4 in 3D) */
        const double dmax[2] = {2e-13, 1.2e-11}, vmax[2] = {6e-4, 3e-4};
        tap_ok(rc_mass_drift(&s, 0) <= dmax[d] && ev <= vmax[d],
               "%dD cut cells: mass drift %.2e (limit %.1e), the gas volume off by %.2e (limit "
               "%.0e)",
               2 + d, rc_mass_drift(&s, 0), dmax[d], ev, vmax[d]);
        rc_free(&c, &s);
    }
}

/* Explicit diffusion at the stability limit is not positivity preserving
 * (dt times the operator's row sum is 1.5 at time.safety 0.9 in 3D, 1.29
 * in 2D): a spike of one particle, its neighbours empty, would go to 1 -
 * 1.5 = -0.5 of itself in one step.  The step is taken again in parts
 * (bulk_diffusion.c): C >= 0 at every step, mass exact, and the parts
 * counted in the run's statistics. */
static void positive(void)
{
    for (int d = 2; d <= 3; d++) {
        snprintf(text, sizeof text,
                 "dimension: %d\ndx: 0.1\ndomain: {min: [%s], max: [%s]}\nphases: [gas]\n"
                 "species: [{name: A, diffusivity: {gas: 1}, initial: {gas: 0, regions: [{region: "
                 "{shape: box, min: [%s], max: [%s]}, value: 1}]}}]\ntime: {end: 0.05}\n",
                 d, d == 3 ? "0, 0, 0" : "0, 0", d == 3 ? "1.6, 1.6, 1.6" : "1.6, 1.6",
                 d == 3 ? "0.72, 0.72, 0.72" : "0.72, 0.72",
                 d == 3 ? "0.78, 0.78, 0.78" : "0.78, 0.78");
        rdsph_case c;
        rdsph_sim s;
        if (!tap_ok(rc_load(&c, &s, "spike.yaml", text, NULL, 0) == 0, "%dD spike loads", d))
            return;
        double wc, wg;
        int ok = bounded_run(&s, 0.05, 0, 0, 0, &wc, &wg) == 0;
        tap_ok(ok && wc >= 0 && s.ctx.bulk_split >= 1 && rc_mass_drift(&s, 0) <= 5e-14,
               "%dD spike at time.safety 0.9: min C %.3g >= 0 at every step (%ld steps taken "
               "again in up to %d parts), mass drift %.1e (limit 5e-14: 3 x the 3D spike's)",
               d, wc, s.ctx.bulk_split, s.ctx.bulk_parts, rc_mass_drift(&s, 0));
        rc_free(&c, &s);
    }
}

/* Round-off below zero: a sharp front of a at a fast Langmuir-Hinshelwood
 * wall with concentrations of order f (rates rescaled: the dimensionless
 * problem is the same).  At f = 1e6 the increments the wall takes leave C
 * some 1e-14 below zero beside it, 1e-20 of the scale: an absolute floor
 * (the old default, -1e-12 whatever the scale, stopped the unscaled rates'
 * run at t = 0.005 with C = -1.8e-12) fails on round-off.  The floor
 * relative to the scale sets such values to zero, books what that added,
 * and the run matches the f = 1 run in dimensionless terms; an absolute
 * floor below the round-off still stops, naming the species, particle,
 * time and effect. */
static void roundoff(void)
{
    double ref = 0;
    const double f[2] = {1.0, 1e6};
    for (int q = 0; q < 3; q++) {
        const double s1 = f[q < 2 ? q : 1];
        char floor[64] = "";
        if (q == 2)
            snprintf(floor, sizeof floor, ", min_concentration: -1e-14");
        snprintf(
            text, sizeof text,
            "dimension: 2\ndx: 0.1\ndomain: {min: [-1.5, -1.5], max: [1.5, 1.5]}\n"
            "phases: [gas, solid]\n"
            "geometry: [{shape: disk, center: [0, 0], radius: 0.8, phase: solid}]\n"
            "species:\n"
            "  - {name: a, diffusivity: {gas: 1.0}, initial: \"%.17g*0.5*(1+tanh(x/0.01))\"%s}\n"
            "  - {name: b, diffusivity: {gas: 1.0}, initial: %.17g}\n"
            "  - {name: p, diffusivity: {gas: 1.0}, initial: 0.0}\n"
            "interfaces: [{name: wall, phases: [gas, solid], model: langmuir_hinshelwood, "
            "slots: {a: a, b: b, p: p}, parameters: {ka_a: %.17g, ka_b: %.17g, kr: %.17g, "
            "Gmax: %.17g}}]\ntime: {end: 0.5}\n",
            s1, floor, s1, 1000 / s1, 1000 / s1, 5 / s1, 5 * s1);
        rdsph_case c;
        rdsph_sim s;
        if (!tap_ok(rc_load(&c, &s, "roundoff.yaml", text, NULL, 0) == 0,
                    "round-off front (x %g) loads", s1))
            return;
        const int rc = rc_advance(&s, 0.5);
        if (q == 2) {
            const char *m = s.fail.message;
            tap_ok(rc != 0 && strstr(m, "negative concentration of species 'a' at particle") &&
                       strstr(m, " t = ") && strstr(m, "effect interface-exchange"),
                   "an absolute min_concentration -1e-14 at the scale 1e6 stops, named: %s", m);
            rc_free(&c, &s);
            continue;
        }
        double b, m, a;
        rdsph_sim_mass(&s, 0, &b, &m, &a);
        const double got = m / a / s1, n = s.ledger[RDSPH_LEDGER_NCLIP(0)];
        double worst = 0;
        for (int sp = 0; sp < 3; sp++) {
            double bs, ms;
            rdsph_sim_mass(&s, sp, &bs, &ms, NULL);
            const double d = bs + ms - s.mass0[sp] + s.ledger[RDSPH_LEDGER_CONV(sp)] -
                             s.ledger[RDSPH_LEDGER_CLIP(sp)];
            worst = tap_max(worst, fabs(d) / fmax(fabs(s.mass0[sp]), fabs(bs) + fabs(ms)));
        }
        if (q == 0)
            ref = got;
        else
            /* measured: 84 values set, balance 1.3e-15, <Gamma_a>/Gmax 2.2e-16 apart */
            tap_ok(rc == 0 && n > 0 && worst <= 4e-15 && fabs(got / ref - 1) <= 1e-15,
                   "the scale 1e6 runs to the end: %.0f values of a set to zero (%.2g of its "
                   "mass, booked), balances %.1e with the book (limit 4e-15: 3 x the measured), "
                   "<Gamma_a> / Gmax %.12f vs %.12f at the scale 1 (rel %.1e, limit 1e-15: the "
                   "measured is one rounding, 2.2e-16)",
                   n, s.ledger[RDSPH_LEDGER_CLIP(0)] / s.mass0[0], worst, got, ref,
                   fabs(got / ref - 1));
        rc_free(&c, &s);
    }
    /* allow_negative: nothing is round-off (a first-order decay of C = -1
     * in a closed box stays at -exp(-k t)) */
    rdsph_case c;
    rdsph_sim s;
    if (rc_load(&c, &s, "negative.yaml",
                "dimension: 2\ndx: 0.1\ndomain: {min: [0, 0], max: [1, 1]}\nphases: [gas]\n"
                "species: [{name: A, diffusivity: {gas: 1}, initial: -1, allow_negative: true}]\n"
                "reactions: [{name: decay, phase: gas, model: first_order, slots: {a: A}, "
                "parameters: {k: 1.0}}]\ntime: {end: 0.1}\n",
                NULL, 0) ||
        rc_advance(&s, 0.1)) {
        tap_ok(0, "allow_negative with a bulk reaction runs");
        return;
    }
    double b, m;
    rdsph_sim_mass(&s, 0, &b, &m, NULL);
    const double want = -exp(-0.1); /* the box is 1 x 1 */
    /* measured: 8.5e-8 relative (the reaction's time error) */
    tap_ok(s.ledger[RDSPH_LEDGER_NCLIP(0)] == 0 && fabs(b / want - 1) <= 2.5e-7,
           "allow_negative: a decaying C = -1 keeps its sign (bulk mass %.9f, -exp(-k t) = %.9f, "
           "limit 2.5e-7 relative; %.0f values set to zero)",
           b, want, s.ledger[RDSPH_LEDGER_NCLIP(0)]);
    rc_free(&c, &s);
}

/* A Gamma front on three walls with strong surface diffusion (D_s = 1,
 * multirate RKL2 windows): the operator takes the surface mass of fringe
 * particles below zero (under time.surface_positivity: report, the
 * default, m < 0 and the count of Gamma below its floor show it); under
 * refill every m and Gamma stays >= 0 at every step, the refills are
 * counted, mass is conserved, and a genuine negative stops the step,
 * naming the species, particle, time and effect. */
static const char *front_text =
    "dimension: 2\ndx: 0.05\ndomain: {min: [0, 0], max: [2, 1]}\nphases: [gas, solid]\n"
    "geometry: [{shape: disk, center: [0.5, 0.5], radius: 0.3, phase: solid}, {shape: disk, "
    "center: [1.13, 0.42], radius: 0.31, phase: solid}, {shape: box, min: [1.5, 0.1], max: [1.83, "
    "0.77], phase: solid}]\n"
    "species: [{name: A, diffusivity: {gas: 1}, initial: 0.2, surface_diffusivity: 1, "
    "initial_surface: \"0.45 + 0.45*tanh((0.8 - x)/0.03)\"}]\n"
    "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}, "
    "parameters: {k1: 1, k2: 0.2, Gmax: 1}}]\ntime: {end: 0.3}\n";

static void refill(void)
{
    const char *sets[2] = {"time.surface_positivity=report", "time.surface_positivity=refill"};
    double wg[2] = {0, 0}, drift = 1;
    long filled = 0;
    for (int r = 0; r < 2; r++) {
        rdsph_case c;
        rdsph_sim s;
        if (!tap_ok(rc_load(&c, &s, "front.yaml", front_text, sets + r, 1) == 0,
                    "Gamma front loads (%s)", sets[r]))
            return;
        double wc;
        if (bounded_run(&s, 0.3, 0, 0, HUGE_VAL, &wc, &wg[r]))
            wg[r] = NAN;
        if (r == 1)
            filled = s.ctx.g_filled, drift = rc_mass_drift(&s, 0);
        rc_free(&c, &s);
    }
    /* measured: 0.24 of Gamma's scale below zero in some m/A (report) */
    tap_ok(wg[0] > 1e-3,
           "report: the surface operator takes m below zero at fringes (m/A down to %.3g)", -wg[0]);
    tap_ok(wg[1] == 0 && filled > 0,
           "refill: every m and Gamma >= 0 at every step (worst excursion %.3g), %ld "
           "particle-steps refilled",
           wg[1], filled);
    /* measured 8.8e-16 */
    tap_ok(drift <= 2.5e-15, "refill: mass conserved to %.2e (limit 2.5e-15)", drift);
    /* a genuine negative (poisoned m, far more than the neighbourhood
     * holds): eq. (11) leaves Gamma below its floor, and the run stops */
    rdsph_case c;
    rdsph_sim s;
    if (rc_load(&c, &s, "front.yaml", front_text, sets + 1, 1) || rdsph_sim_step(&s, s.dt)) {
        tap_ok(0, "refill: a genuine negative stops the step");
        return;
    }
    const rdsph_band *b = s.sc.band[0];
    s.st.m[0][0][b->nbi / 2] = -1e3; /* surface diffusion runs within 15 steps */
    int rc = 0;
    for (int n = 0; n < 16 && !rc; n++)
        rc = rdsph_sim_step(&s, s.dt);
    tap_ok(rc == RDSPH_ENUMERIC && strstr(s.fail.message, "below its floor") &&
               strstr(s.fail.message, "'A'") && strstr(s.fail.message, "particle") &&
               strstr(s.fail.message, "t = ") && strstr(s.fail.message, "effect surface-"),
           "refill: a genuine negative stops the run, naming species, particle, time and "
           "effect (%d: %s)",
           rc, s.fail.message);
    rc_free(&c, &s);
}

int main(int argc, char **argv)
{
    const char *w = argc > 1 ? argv[1] : "all";
    int all = !strcmp(w, "all");
    const char *const modes[] = {"langmuir", "competitive", "contrast", "fringes", "saturation",
                                 "explicit", "long",        "units",    "front",   "cutcells",
                                 "positive", "roundoff",    "refill"};
    const int checks[] = {4, 3, 3, 5, 2, 3, 3, 4, 3, 6, 4, 6, 6};
    int plan = 0;
    for (int k = 0; k < 13; k++)
        plan += all || !strcmp(w, modes[k]) ? checks[k] : 0;
    tap_plan(plan);
    if (all || !strcmp(w, "langmuir"))
        stiff_langmuir();
    if (all || !strcmp(w, "competitive"))
        stiff_competitive();
    if (all || !strcmp(w, "contrast"))
        contrast();
    if (all || !strcmp(w, "fringes"))
        fringes();
    if (all || !strcmp(w, "saturation"))
        saturation();
    if (all || !strcmp(w, "explicit"))
        explicit_refusal();
    if (all || !strcmp(w, "long"))
        robin_long(RDSPH_SOURCE_ROOT);
    if (all || !strcmp(w, "units"))
        units();
    if (all || !strcmp(w, "front"))
        front();
    if (all || !strcmp(w, "cutcells"))
        cutcells();
    if (all || !strcmp(w, "positive"))
        positive();
    if (all || !strcmp(w, "roundoff"))
        roundoff();
    if (all || !strcmp(w, "refill"))
        refill();
    return tap_done();
}
