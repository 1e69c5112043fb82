/* validation_coupled.c — the interface exchange inside bulk diffusion's
 * RKL2 stages (time.bulk: rkl2, time.exchange: coupled) on the hollow
 * cylinder with a Robin inner wall (annulus-robin.yaml, dx = 0.05, C = 1
 * held at r >= 2, C = 0 at t = 0, K = 1, Ceq = 0.5; forward Euler's
 * stable step 0.0117):
 *   - the time error against the same scheme at dt = 0.0025 falls as
 *     dt^2 (order >= 1.8 at t = 1 and 2, C and Gamma);
 *   - the same dt with the exchange Lie-split about the RKL2 step
 *     (time.exchange: implicit) is far worse: the reason to couple;
 *   - against the series solution at dt = 0.04 (3.4 x the explicit step)
 *     the error stays that of space, as forward Euler's at its own step;
 *   - mass: the balance closes to round-off;
 *   - time.exchange: coupled without time.bulk: rkl2 is refused at its
 *     line and column;
 *   - time.bulk: auto chooses RKL2 by accuracy with the
 *     exchange coupled when time.tolerance is given (the same fields, bit
 *     for bit, as asking for them), forward Euler without it, and says
 *     why it keeps forward Euler where it must (bulk reactions, a stiff
 *     wall).
 * Limits are 2.5x the measured values; orders the measured less ~0.2. */
#include "reference/reference.h"
#include "runcase.h"
#include "tap.h"

typedef struct run_out {
    double *C[2], *m[2]; /* C and m at t = 1 and 2 */
    size_t np, nb;
    double rms_exact, balance;
    long sub, back; /* dt: auto: RKL2's sub-steps, those given back */
} run_out;

static const double T[2] = {1, 2};
#define AUTO_E4      9.26e-5 /* measured: 1.83e-4 / 9.26e-5 / 2.18e-5 at tolerance 1e-3 / -4 / -5 */
#define AUTO_E5      2.18e-5
#define WEIGHTED_RMS 3.77e-4 /* measured (cut walls: 4.6e-4) */

/* The Robin annulus with the exchange scheme ex at dt (0: forward Euler
 * at its step, ex ignored); -1 on failure. */
static int run_with(const char *ex, double dt, const char *more, run_out *o)
{
    char s_dt[64], s_ex[64];
    snprintf(s_dt, sizeof s_dt, "time.dt=%.17g", dt);
    snprintf(s_ex, sizeof s_ex, "time.exchange=%s", ex);
    const char *sets[8] = {"time.end=2", "output.times=[1, 2]", "reservoirs.outer.region.radius=2"};
    int ns = 3;
    if (dt > 0)
        sets[ns++] = "time.bulk=rkl2", sets[ns++] = s_dt, sets[ns++] = s_ex;
    char s_tol[64]; /* dt < 0: dt: auto, RKL2's sub-steps within tolerance -dt */
    snprintf(s_tol, sizeof s_tol, "time.tolerance=%.17g", -dt);
    if (dt < 0)
        sets[ns++] = "time.bulk=rkl2", sets[ns++] = s_tol, sets[ns++] = s_ex;
    if (more)
        sets[ns++] = more;
    rdsph_case c;
    rdsph_sim s;
    memset(o, 0, sizeof *o);
    if (rc_load(&c, &s, "annulus-robin.yaml", NULL, sets, ns))
        return -1;
    o->np = s.sc.L.np, o->nb = s.sc.band[0]->nbi;
    for (int k = 0; k < 2; k++) {
        if (rc_advance(&s, T[k]))
            return rc_free(&c, &s), -1;
        o->C[k] = malloc(sizeof(double) * o->np), o->m[k] = malloc(sizeof(double) * o->nb);
        memcpy(o->C[k], s.st.C[0], sizeof(double) * o->np);
        memcpy(o->m[k], s.st.m[0][0], sizeof(double) * o->nb);
    }
    o->rms_exact = rc_cylinder_rms(&c, &s, 0.1, 1.0, 0.5);
    o->balance = rc_balance(&s);
    o->sub = s.ctx.rk_sub, o->back = s.ctx.rk_back;
    printf("# %s%s%s dt = %g: %ld steps (%ld sub-steps, %ld given back), RMS against the series "
           "at t = 2 %.4e, balance %.2e\n",
           dt ? ex : "forward Euler", more ? ", " : "", more ? more : "", dt > 0 ? dt : s.dt,
           s.st.step, o->sub, o->back, o->rms_exact, o->balance);
    rc_free(&c, &s);
    return 0;
}

static int run(const char *ex, double dt, run_out *o)
{
    return run_with(ex, dt, NULL, o);
}

/* RMS of a - b over the n values where either is nonzero */
static double rms_diff(const double *a, const double *b, size_t n)
{
    double se = 0;
    long q = 0;
    for (size_t i = 0; i < n; i++)
        if (a[i] != 0 || b[i] != 0)
            se += (a[i] - b[i]) * (a[i] - b[i]), q++;
    return q ? sqrt(se / (double)q) : 0;
}

static void run_free(run_out *o)
{
    for (int k = 0; k < 2; k++)
        free(o->C[k]), free(o->m[k]);
}

static void refused(void)
{
    static const char text[] =
        "dimension: 2\ndx: 0.1\ndomain: {min: [0, 0], max: [1, 1], boundaries: {x-: {fixed: "
        "{A: 1}}}}\nphases: [gas]\nspecies: [{name: A, diffusivity: {gas: 1}, initial: 0}]\n"
        "time: {end: 0.1, dt: 0.01,\n       exchange: coupled}\n";
    rdsph_case c;
    rdsph_err err;
    const int rc = rdsph_case_load(&c, "coupled.yaml", text, NULL, 0, &err);
    const char *m = rc_err(&err);
    printf("# %s\n", m);
    tap_ok(rc == RDSPH_EINPUT && strstr(m, "coupled.yaml:7:18") && strstr(m, "time.bulk: rkl2"),
           "time.exchange: coupled without time.bulk: rkl2 is refused at coupled.yaml:7:18");
    if (!rc)
        rdsph_case_fini(&c);
    /* dt: auto with a tolerance of 0: nothing to step by */
    static const char tol0[] =
        "dimension: 2\ndx: 0.1\ndomain: {min: [0, 0], max: [1, 1], boundaries: {x-: {fixed: "
        "{A: 1}}}}\nphases: [gas]\nspecies: [{name: A, diffusivity: {gas: 1}, initial: 0}]\n"
        "time: {end: 0.1, bulk: rkl2, tolerance: 0}\n";
    rdsph_sim s;
    int r2 = rdsph_case_load(&c, "tol0.yaml", tol0, NULL, 0, &err);
    if (!r2)
        r2 = rdsph_sim_init(&s, &c, 0, &err), rdsph_sim_fini(&s), rdsph_case_fini(&c);
    m = rc_err(&err);
    printf("# %s\n", m);
    tap_ok(r2 == RDSPH_EINPUT && strstr(m, "tol0.yaml:6:41") && strstr(m, "nothing to step by"),
           "time.bulk: rkl2, dt: auto with time.tolerance 0 is refused at tol0.yaml:6:41");
}

/* time.bulk: auto: with time.tolerance 1e-4 the scheme is RKL2 by
 * accuracy with the exchange coupled (C at t = 2 bitwise that of asking for
 * it, ask); without a tolerance, forward Euler (fe); with a bulk reaction,
 * forward Euler, the plan saying why. */
static void auto_choice(const run_out *ask, const run_out *fe)
{
    const char *sets[] = {"time.end=2", "output.times=[1, 2]", "reservoirs.outer.region.radius=2",
                          "time.bulk=auto", "time.tolerance=1e-4"};
    rdsph_case c;
    rdsph_sim s;
    int same = 0, chose = 0;
    if (rc_load(&c, &s, "annulus-robin.yaml", NULL, sets, 5) == 0) {
        chose = c.bulk_implicit == RDSPH_BULK_RKL2 && c.exchange_scheme == RDSPH_EXCHANGE_COUPLED &&
                c.bulk_auto && strstr(c.bulk_why, "auto chose RKL2");
        printf("# %s\n", c.bulk_why);
        same = rc_advance(&s, 1) == 0 && rc_advance(&s, 2) == 0 &&
               !memcmp(s.st.C[0], ask->C[1], sizeof(double) * ask->np);
        rc_free(&c, &s);
    }
    tap_ok(chose && same,
           "time.bulk: auto with time.tolerance 1e-4: RKL2 by accuracy, exchange coupled (%s), C "
           "at t = 2 bitwise as asked for (%s)",
           chose ? "chosen" : "not chosen", same ? "same" : "differs");
    int efe = rc_load(&c, &s, "annulus-robin.yaml", NULL, sets, 4) == 0;
    if (efe) {
        efe = c.bulk_implicit == RDSPH_BULK_EXPLICIT && strstr(c.bulk_why, "no time.tolerance") &&
              rc_advance(&s, 1) == 0 && rc_advance(&s, 2) == 0 &&
              !memcmp(s.st.C[0], fe->C[1], sizeof(double) * fe->np);
        rc_free(&c, &s);
    }
    tap_ok(efe,
           "time.bulk: auto without time.tolerance: forward Euler, bitwise, the plan saying so");
    static const char rx[] =
        "dimension: 2\ndx: 0.1\ndomain: {min: [0, 0], max: [1, 1], boundaries: {x-: {fixed: "
        "{A: 1}}}}\nphases: [gas]\nspecies: [{name: A, diffusivity: {gas: 1}, initial: 0}, "
        "{name: B, diffusivity: {gas: 1}, initial: 0}, {name: P, diffusivity: {gas: 1}, initial: "
        "0}]\nreactions: [{name: r, phase: gas, model: bimolecular, slots: {a: A, b: B, c: P}}]\n"
        "time: {end: 0.1, tolerance: 1e-3, bulk: auto}\n";
    rdsph_err err;
    int kept = rdsph_case_load(&c, "rx.yaml", rx, NULL, 0, &err) == 0;
    if (kept) {
        kept = c.bulk_implicit == RDSPH_BULK_EXPLICIT && strstr(c.bulk_why, "bulk reactions");
        printf("# %s\n", c.bulk_why);
        rdsph_case_fini(&c);
    } else {
        printf("# %s\n", rc_err(&err));
        rdsph_case_fini(&c);
    }
    tap_ok(kept, "time.bulk: auto with bulk reactions keeps forward Euler and says why");
    /* a stiff wall (K = 1e7): RKL2's stages would be the exchange's (coupled, it
     * took 98 s where forward Euler with the implicit exchange takes 0.1 s) */
    const char *stiff[] = {
        "time.end=2",     "output.times=[1, 2]", "reservoirs.outer.region.radius=2",
        "time.bulk=auto", "time.tolerance=1e-4", "interfaces.wall.parameters.K=1e7"};
    int st = rdsph_case_load(&c, RDSPH_SOURCE_ROOT "/cases/annulus-robin.yaml", NULL, stiff, 6,
                             &err) == 0;
    if (!st) {
        printf("# %s\n", rc_err(&err));
        rdsph_case_fini(&c);
    } else {
        printf("# %s\n", c.bulk_why);
        st = c.bulk_implicit == RDSPH_BULK_EXPLICIT && strstr(c.bulk_why, "is stiff");
        rdsph_case_fini(&c);
    }
    tap_ok(st,
           "time.bulk: auto with a stiff wall (Robin K = 1e7) keeps forward Euler and says why");
}

int main(void)
{
    tap_plan(22);
    run_out ref, ex;
    const int ok = run("coupled", 0.0025, &ref) == 0 && run("coupled", 0, &ex) == 0;
    if (!tap_ok(ok, "the reference (coupled, dt = 0.0025) and forward Euler run"))
        return tap_done();
    /* measured: time errors at t = 2, C 1.10e-5 / 2.97e-6 / 7.5e-7, m
     * 2.2e-7 / 6.0e-8 / 1.5e-8 (orders 1.88-2.00); the series 4.73e-4 at
     * dt = 0.04 against forward Euler's 4.62e-4 (space); split 625 x */
    const double dts[3] = {0.04, 0.02, 0.01};
    double eC[3][2], eM[3][2];
    run_out o[3];
    int all = 1;
    for (int r = 0; r < 3; r++) {
        all &= run("coupled", dts[r], &o[r]) == 0;
        for (int k = 0; all && k < 2; k++)
            eC[r][k] = rms_diff(o[r].C[k], ref.C[k], ref.np),
            eM[r][k] = rms_diff(o[r].m[k], ref.m[k], ref.nb);
    }
    if (!tap_ok(all, "coupled runs at dt = 0.04, 0.02, 0.01"))
        return tap_done();
    for (int k = 0; k < 2; k++)
        printf("# coupled t = %g: time error C %.3e %.3e %.3e (orders %.2f %.2f), m %.3e %.3e "
               "%.3e (orders %.2f %.2f)\n",
               T[k], eC[0][k], eC[1][k], eC[2][k], log2(eC[0][k] / eC[1][k]),
               log2(eC[1][k] / eC[2][k]), eM[0][k], eM[1][k], eM[2][k], log2(eM[0][k] / eM[1][k]),
               log2(eM[1][k] / eM[2][k]));
    for (int k = 0; k < 2; k++) {
        const double oc = log2(eC[0][k] / eC[2][k]) / 2, om = log2(eM[0][k] / eM[2][k]) / 2;
        tap_ok(oc >= 1.8 && om >= 1.8,
               "t = %g: the time error falls with order %.2f (C), %.2f (m) over dt = 0.04 to "
               "0.01 (>= 1.8)",
               T[k], oc, om);
    }
    tap_ok(o[1].balance <= 2.5e-15, "the mass balance closes to %.2e (limit 2.5e-15)",
           o[1].balance);
    tap_ok(eC[0][1] <= 2.5 * 1.1e-5, "dt = 0.04: time error %.3e at t = 2 (limit %.3g)", eC[0][1],
           2.5 * 1.1e-5);
    /* against the series: the space error, once dt is resolved */
    tap_ok(o[0].rms_exact <= 2.5 * 4.73e-4,
           "dt = 0.04: RMS error against the series at t = 2 is %.3e (limit %.3g); forward "
           "Euler at its step: %.3e",
           o[0].rms_exact, 2.5 * 4.73e-4, ex.rms_exact);
    tap_ok(o[0].rms_exact <= 1.2 * ex.rms_exact,
           "dt = 0.04 (3.4 x forward Euler's step) is as close to the series as forward Euler "
           "(%.3e against %.3e, within 1.2 x)",
           o[0].rms_exact, ex.rms_exact);
    /* the same step with the exchange Lie-split about the RKL2 step */
    run_out sp;
    if (tap_ok(run("implicit", 0.04, &sp) == 0, "the split exchange runs at dt = 0.04")) {
        const double es = rms_diff(sp.C[1], ref.C[1], ref.np);
        tap_ok(es >= 10 * eC[0][1],
               "split about the RKL2 step the time error at dt = 0.04 is %.3e, %.0f x the "
               "coupled one (>= 10)",
               es, es / eC[0][1]);
        run_free(&sp);
    }
    /* dt: auto: RKL2's sub-steps by their error, tolerance 1e-3, 1e-4, 1e-5 */
    double ea[3];
    long nsub[3];
    int aok = 1;
    for (int r = 0; r < 3; r++) {
        run_out a;
        aok &= run("coupled", -pow(10, -3 - r), &a) == 0;
        ea[r] = aok ? rms_diff(a.C[1], ref.C[1], ref.np) : 0, nsub[r] = a.sub;
        if (aok && r == 1) {
            tap_ok(a.balance <= 2.5e-15, "dt: auto: the mass balance closes to %.2e", a.balance);
            auto_choice(&a, &ex);
        }
        run_free(&a);
    }
    if (tap_ok(aok, "dt: auto runs with time.tolerance 1e-3, 1e-4, 1e-5")) {
        printf("# dt: auto: time error at t = 2 %.3e %.3e %.3e in %ld %ld %ld sub-steps\n", ea[0],
               ea[1], ea[2], nsub[0], nsub[1], nsub[2]);
        tap_ok(ea[0] > 1.5 * ea[1] && ea[1] > 3 * ea[2] && nsub[0] < nsub[1] && nsub[1] < nsub[2],
               "dt: auto: a tenth of the tolerance takes more sub-steps to a smaller error "
               "(1.5x at 1e-3 to 1e-4, where the step's cap binds, 3x at 1e-4 to 1e-5)");
        tap_ok(ea[1] <= 2.5 * AUTO_E4 && ea[2] <= 2.5 * AUTO_E5 && ea[2] <= 3e-5,
               "dt: auto: time error %.3e at tolerance 1e-4 (limit %.3g), %.3e at 1e-5 (limit "
               "%.3g, and 3x the tolerance)",
               ea[1], 2.5 * AUTO_E4, ea[2], 2.5 * AUTO_E5);
    }
    /* weighted walls (their sharp sinks, some below 0: bulk_curved.c) */
    run_out wt;
    if (tap_ok(run_with("coupled", 0.02, "domain.walls=weighted", &wt) == 0,
               "weighted walls run coupled at dt = 0.02")) {
        tap_ok(wt.rms_exact <= 2.5 * WEIGHTED_RMS && wt.balance <= 2.5e-15,
               "weighted walls: RMS error against the series at t = 2 is %.3e (limit %.3g), "
               "balance %.2e",
               wt.rms_exact, 2.5 * WEIGHTED_RMS, wt.balance);
        run_free(&wt);
    }
    for (int r = 0; r < 3; r++)
        run_free(&o[r]);
    run_free(&ref), run_free(&ex);
    refused();
    return tap_done();
}
