/* validation_mechanism.c — mechanisms written in the case file against
 * independent references:
 *  - the symbolic derivatives against closed forms, the block tape against
 *    one-point evaluation, shared subexpressions built once;
 *  - langmuir on an annulus, competitive_langmuir on the competitive case,
 *    langmuir_hinshelwood with the bulk held and in a closed box, and the
 *    bulk model bimolecular, each against the same chemistry written as
 *    equations (the shipped C plugins are the reference: to round-off);
 *  - a three-reaction mechanism with a surface intermediate, the bulk held,
 *    against a GSL ODE solve of the mean coverages; its last reaction as a
 *    rate expression gives bitwise the mass-action results;
 *  - an Arrhenius rate constant at the case's temperature.
 * Limits are 2-3 x what rdsph measures. */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include "chem/sym.h"
#include "runcase.h"
#include "tap.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static double mean_G(const rdsph_sim *s, int k, int a)
{
    double m = 0, A = 0;
    for (size_t e = 0; e < s->sc.band[k]->nbi; e++)
        m += s->st.m[k][a][e], A += s->sc.band[k]->A[e];
    return m / A;
}

/* ---- the symbolic core ---- */
typedef struct one_var {
    int x;
} one_var;

static int look_x(void *u, const char *name)
{
    return strcmp(name, "x") ? -1 : ((one_var *)u)->x;
}

static void sym_checks(void)
{
    rdsph_sym *s = rdsph_sym_new();
    one_var u = {rdsph_sym_var(s, 0)};
    char msg[128];
    int col;
    const int f = rdsph_sym_parse(s, "x^3*exp(-2*x) + sin(x)/x + sqrt(1 + x*x)", look_x, &u, msg,
                                  sizeof msg, &col);
    const int df = rdsph_sym_diff(s, f, u.x), d2f = rdsph_sym_diff(s, df, u.x);
    double worst = 0, worst2 = 0, big = 0, big2 = 0;
    for (int k = 1; k <= 50; k++) {
        const double x = 0.5 + 0.05 * k, e = exp(-2 * x), r = sqrt(1 + x * x);
        const double d1 = (3 * x * x - 2 * x * x * x) * e + (x * cos(x) - sin(x)) / (x * x) + x / r;
        const double d2 = (6 * x - 12 * x * x + 4 * x * x * x) * e +
                          (-x * x * sin(x) - 2 * x * cos(x) + 2 * sin(x)) / (x * x * x) +
                          1 / (r * r * r);
        worst = fmax(worst, fabs(rdsph_sym_eval1(s, df, &x) - d1));
        worst2 = fmax(worst2, fabs(rdsph_sym_eval1(s, d2f, &x) - d2));
        big = fmax(big, fabs(d1)), big2 = fmax(big2, fabs(d2));
    }
    worst /= big, worst2 /= big2;
    /* measured 2.0e-16 and 9.2e-16 (rounding: the closed forms are evaluated differently) */
    tap_ok(f >= 0 && worst <= 6e-16 && worst2 <= 2.8e-15,
           "symbolic derivatives of x^3 exp(-2x) + sin(x)/x + sqrt(1+x^2) against closed forms "
           "at 50 points in [0.55, 3]: first %.1e, second %.1e of their largest (limits 6e-16, "
           "2.8e-15)",
           worst, worst2);
    /* the tape over a block, bitwise the one-point evaluation */
    const int outs[3] = {f, df, d2f};
    rdsph_sym_tape *t = rdsph_sym_compile(s, outs, 3);
    enum { N = 1000 };
    static double xs[N], o[3][N];
    for (int i = 0; i < N; i++)
        xs[i] = 0.01 + 0.003 * i;
    const double *vin[1] = {xs};
    const size_t st[1] = {1};
    double *out[3] = {o[0], o[1], o[2]};
    rdsph_sym_tape_eval(t, N, NULL, vin, st, out);
    long bad = 0;
    for (int i = 0; i < N; i++)
        for (int q = 0; q < 3; q++)
            bad += o[q][i] != rdsph_sym_eval1(s, outs[q], &xs[i]);
    tap_ok(t && bad == 0,
           "the tape over a block of %d is bitwise the one-point evaluation (%ld "
           "differ)",
           N, bad);
    rdsph_sym_tape_free(t);
    /* one node for one subexpression, however often it is written */
    const int a =
        rdsph_sym_parse(s, "(x*x + 1)*(x*x + 1) - 2*(x*x+1)", look_x, &u, msg, sizeof msg, &col);
    const int o2[1] = {a};
    t = rdsph_sym_compile(s, o2, 1);
    int nv = 0, nu = 0;
    rdsph_sym_tape_size(t, &nv, &nu);
    tap_ok(nv == 5,
           "(x*x + 1)*(x*x + 1) - 2*(x*x+1) takes %d operations (x*x, +1, the product, "
           "2*, the difference: 5)",
           nv);
    rdsph_sym_tape_free(t);
    /* signs: (-x)(-x) = x^2, (-x)/(-2) = x/2, d erfc(exp(-x))/dx */
    const int sq = rdsph_sym_parse(s, "(-x)*(-x) + (-x)/(-2)", look_x, &u, msg, sizeof msg, &col);
    const int ef = rdsph_sym_parse(s, "erfc(exp(-x))", look_x, &u, msg, sizeof msg, &col);
    const int def = rdsph_sym_diff(s, ef, u.x);
    double sworst = 0, eworst = 0;
    for (int k = 0; k < 20; k++) {
        const double x = -1 + 0.13 * k, ex = exp(-x);
        sworst = fmax(sworst, fabs(rdsph_sym_eval1(s, sq, &x) - (x * x + x / 2)));
        const double want = 2 / sqrt(M_PI) * ex * exp(-ex * ex);
        eworst = fmax(eworst, fabs(rdsph_sym_eval1(s, def, &x) - want) / want);
    }
    /* measured 4.4e-16, 2.0e-16 */
    tap_ok(sworst <= 1.3e-15 && eworst <= 6e-16,
           "signs move out exactly: (-x)(-x) + (-x)/(-2) = x^2 + x/2 to %.1e, d erfc(exp(-x))/dx "
           "to %.1e relative (limits 1.3e-15, 6e-16)",
           sworst, eworst);
    /* an output that is a constant other than 0 (d(2x + 3)/dx = 2) is written */
    const int lin = rdsph_sym_parse(s, "2*x + 3", look_x, &u, msg, sizeof msg, &col);
    const int o3[2] = {rdsph_sym_diff(s, lin, u.x), lin};
    t = rdsph_sym_compile(s, o3, 2);
    double dv[4] = {-1, -1, -1, -1}, lv[4];
    double *out2[2] = {dv, lv};
    rdsph_sym_tape_eval(t, 4, NULL, vin, st, out2);
    tap_ok(dv[0] == 2 && dv[3] == 2 && lv[1] == 2 * xs[1] + 3,
           "a constant output is written: d(2x + 3)/dx = %g, %g over a block", dv[0], dv[3]);
    rdsph_sym_tape_free(t);
    rdsph_sym_free(s);
}

/* Largest |a - b| over the soluble particles' C and the band's Gamma of
 * two simulations of one geometry, relative to the largest value. */
static double field_diff(const rdsph_sim *x, const rdsph_sim *y, int nsp, int nif)
{
    double d = 0, big = 1e-300;
    for (int sp = 0; sp < nsp; sp++)
        for (size_t i = 0; i < x->sc.L.np; i++)
            d = fmax(d, fabs(x->st.C[sp][i] - y->st.C[sp][i])),
            big = fmax(big, fabs(y->st.C[sp][i]));
    for (int k = 0; k < nif; k++)
        for (int a = 0; a < rdsph_scene_slots(&x->sc, k); a++)
            for (size_t e = 0; e < x->sc.band[k]->nbi; e++)
                d = fmax(d, fabs(x->st.m[k][a][e] - y->st.m[k][a][e]) / x->sc.band[k]->A[e]),
                big = fmax(big, fabs(y->st.m[k][a][e]) / y->sc.band[k]->A[e]);
    return d / big;
}

/* The case as given and with sets applied, run to t: their difference. */
static double twin(const char *name, const char *text, const char *const *sets, int nsets, double t,
                   int nsp, int nif, int *ok)
{
    rdsph_case c1, c2;
    rdsph_sim s1, s2;
    *ok = 0;
    if (rc_load(&c1, &s1, name, text, NULL, 0))
        return NAN;
    if (rc_load(&c2, &s2, name, text, sets, nsets)) {
        rc_free(&c1, &s1);
        return NAN;
    }
    *ok = rc_advance(&s1, t) == 0 && rc_advance(&s2, t) == 0;
    const double d = field_diff(&s1, &s2, nsp, nif);
    rc_free(&c1, &s1);
    rc_free(&c2, &s2);
    return d;
}

static const char an_case[] =
    "description: Langmuir uptake on the inner wall of an annulus\n"
    "dimension: 2\n"
    "dx: 0.05\n"
    "domain: {min: [-2.25, -2.25], max: [2.25, 2.25]}\n"
    "phases: [gas, solid]\n"
    "geometry:\n"
    "  - {shape: disk, center: [0, 0], radius: 1.0, phase: solid}\n"
    "species:\n"
    "  - {name: cr, diffusivity: {gas: 0.1}, initial: 0.0}\n"
    "interfaces:\n"
    "  - {name: wall, phases: [gas, solid], model: langmuir, slots: {species: cr},\n"
    "     parameters: {k1: 2.0, k2: 0.3, Gmax: 0.5}}\n"
    "reservoirs:\n"
    "  - {name: outer, region: {shape: disk, center: [0, 0], radius: 2.0, invert: true},\n"
    "     values: {cr: 1.0}}\n"
    "time: {end: 1.0}\n"
    "output: {file: an.h5}\n";

#define SWAP                                                                                       \
    "interfaces.wall.model=null", "interfaces.wall.slots=null", "interfaces.wall.parameters=null"

static void plugins_as_mechanisms(void)
{
    int ok;
    const char *lang[] = {SWAP, "interfaces.wall.mechanism={site_density: 0.5, reactions: "
                                "[{equation: 'cr + (s) <=> cr(s)', rate: {k: 2.0}, reverse: {k: "
                                "0.3}}]}"};
    double d = twin("an.yaml", an_case, lang, 4, 1.0, 1, 1, &ok);
    /* measured 2.2e-16: the plugin's k1 C (Gmax - G) - k2 G contracts into
     * fused multiply-adds where the mechanism's sum of two rates does not */
    tap_ok(ok && d <= 6.6e-16,
           "langmuir on the annulus (bulk diffusing, t = 1) and its mechanism 'cr + (s) <=> "
           "cr(s)': C and Gamma differ by %.1e of their largest value (limit 6.6e-16: 3 x the "
           "measured 2.2e-16, one rounding)",
           d);
    const char *comp[] = {"interfaces.surface.model=null",
                          "interfaces.surface.slots=null",
                          "interfaces.surface.parameters=null",
                          "output.reference=none",
                          "time.end=5",
                          "interfaces.surface.mechanism={site_density: 1, reactions: ["
                          "{equation: 'oxy + (s) => oxy(s)', rate: {k: 1}, orders: {(s): 2}}, "
                          "{equation: 'oxy(s) => oxy + (s)', rate: {k: 1}, orders: {oxy(s): 2}}, "
                          "{equation: 'chr + (s) => chr(s)', rate: {k: 1}, orders: {(s): 3}}, "
                          "{equation: 'chr(s) => chr + (s)', rate: {k: 1}, orders: {chr(s): 3}}]}"};
    const char *base[] = {"output.reference=none", "time.end=5"};
    rdsph_case c1, c2;
    rdsph_sim s1, s2;
    ok = rc_load(&c1, &s1, "competitive-adsorption.yaml", NULL, base, 2) == 0;
    if (ok && rc_load(&c2, &s2, "competitive-adsorption.yaml", NULL, comp, 6)) {
        rc_free(&c1, &s1);
        ok = 0;
    }
    if (ok) {
        ok = rc_advance(&s1, 5.0) == 0 && rc_advance(&s2, 5.0) == 0;
        d = field_diff(&s1, &s2, 2, 1);
        rc_free(&c1, &s1), rc_free(&c2, &s2);
    }
    tap_ok(ok && d <= 1e-15,
           "competitive_langmuir (eqs. 15-16, n = 2 and 3) and four reactions with orders: "
           "Gamma at t = 5 differs by %.1e (limit 1e-15; measured bitwise equal)",
           ok ? d : NAN);
}

static const char lh_case[] =
    "description: Langmuir-Hinshelwood on a circle, the bulk held\n"
    "dimension: 2\n"
    "dx: 0.1\n"
    "domain: {min: [-1.5, -1.5], max: [1.5, 1.5]}\n"
    "phases: [gas, solid]\n"
    "geometry:\n"
    "  - {shape: disk, center: [0, 0], radius: 1.0, phase: solid}\n"
    "species:\n"
    "  - {name: a, diffusivity: {gas: 1.0}, initial: 1.0}\n"
    "  - {name: b, diffusivity: {gas: 1.0}, initial: 0.8}\n"
    "  - {name: p, diffusivity: {gas: 1.0}, initial: 0.0}\n"
    "interfaces:\n"
    "  - name: wall\n"
    "    phases: [gas, solid]\n"
    "    model: langmuir_hinshelwood\n"
    "    slots: {a: a, b: b, p: p}\n"
    "    parameters: {ka_a: 1.0, kd_a: 0.1, ka_b: 2.0, kd_b: 0.3, kr: 5.0}\n"
    "reservoirs:\n"
    "  - {name: bulk, region: {shape: all}, values: {a: 1.0, b: 0.8, p: 0.0}}\n"
    "time: {end: 4.0, tolerance: 1e-7}\n"
    "output: {file: lh.h5}\n";

#define LH_MECH                                                                                    \
    "interfaces.wall.mechanism={site_density: 1.0, species: [a, b, {name: p, composition: {a: "    \
    "1, b: 1}}], reactions: [{equation: 'a + (s) <=> a(s)', rate: {k: 1.0}, reverse: {k: 0.1}}, "  \
    "{equation: 'b + (s) <=> b(s)', rate: {k: 2.0}, reverse: {k: 0.3}}, {equation: 'a(s) + "       \
    "b(s) => p + 2 (s)', rate: {k: 5.0}}]}"

static void lh(void)
{
    int ok;
    const char *held[] = {SWAP, LH_MECH};
    double d = twin("lh.yaml", lh_case, held, 4, 2.0, 3, 1, &ok);
    /* measured 3.3e-15: the plugin's products and sums are contracted
     * differently (fused multiply-adds), and the differences stay in the
     * coverages' last bits */
    tap_ok(ok && d <= 1e-14,
           "langmuir_hinshelwood, bulk held, and its mechanism (three reactions, P released): C "
           "and Gamma at t = 2 differ by %.1e of their largest (limit 1e-14: 3 x the "
           "measured 3.3e-15)",
           d);
    const char *closed[] = {"reservoirs=[]", "time.dt=0.001", "time.tolerance=1e-6"};
    const char *closed_m[] = {"reservoirs=[]", "time.dt=0.001", "time.tolerance=1e-6", SWAP,
                              LH_MECH};
    rdsph_case c1, c2;
    rdsph_sim s1, s2;
    ok = rc_load(&c1, &s1, "lh.yaml", lh_case, closed, 3) == 0;
    if (ok && rc_load(&c2, &s2, "lh.yaml", lh_case, closed_m, 7)) {
        rc_free(&c1, &s1);
        ok = 0;
    }
    double units = NAN;
    if (ok) {
        ok = rc_advance(&s1, 1.0) == 0 && rc_advance(&s2, 1.0) == 0;
        d = field_diff(&s1, &s2, 3, 1);
        double b[3], m[3];
        for (int sp = 0; sp < 3; sp++)
            rdsph_sim_mass(&s2, sp, &b[sp], &m[sp], NULL);
        const double u0 = s2.mass0[0] + s2.mass0[2];
        units = fabs(b[0] + m[0] + b[2] + m[2] - u0 -
                     (s2.ledger[RDSPH_LEDGER_CLIP(0)] + s2.ledger[RDSPH_LEDGER_CLIP(2)])) /
                u0;
        rc_free(&c1, &s1), rc_free(&c2, &s2);
    }
    /* measured 3.5e-16 and 3.9e-15 */
    tap_ok(ok && d <= 1e-15 && units <= 1.2e-14,
           "Langmuir-Hinshelwood in a closed box, diffusing, to t = 1: the mechanism differs "
           "from the plugin by %.1e (limit 1e-15), its A units (from the compositions) are kept "
           "to %.1e (limit 1.2e-14)",
           d, units);
}

/* ---- the cathode's chemistry (docs/mechanisms.md's worked example) ---- */
static void cathode(void)
{
    int ok;
    const char *sets[] = {
        "dx=1",
        "time.end=2",
        "output.times=[2]",
        "interfaces.surface.model=null",
        "interfaces.surface.slots=null",
        "interfaces.surface.parameters=null",
        "interfaces.surface.mechanism={site_density: 1.0, species: [oxy, chr, {name: dep, "
        "composition: {chr: 1}}], parameters: {kdep: 0.5, Ko: 0.5}, reactions: [{equation: 'oxy "
        "+ (s) <=> oxy(s)', rate: {k: 1.0}, reverse: {k: 1.0}}, {equation: 'chr + (s) <=> "
        "chr(s)', rate: {k: 2.0}, reverse: {k: 0.2}}, {equation: 'chr(s) => dep(s)', rate: "
        "{expression: 'kdep * G_chr * C_oxy / (Ko + C_oxy)'}}]}"};
    const char *base[] = {"dx=1", "time.end=2", "output.times=[2]"};
    rdsph_case c1, c2;
    rdsph_sim s1, s2;
    double d = NAN;
    ok = rc_load(&c1, &s1, "cathode-poisoning.yaml", NULL, base, 3) == 0;
    if (ok && rc_load(&c2, &s2, "cathode-poisoning.yaml", NULL, sets, 7)) {
        rc_free(&c1, &s1);
        ok = 0;
    }
    if (ok) {
        ok = rc_advance(&s1, 2.0) == 0 && rc_advance(&s2, 2.0) == 0;
        d = field_diff(&s1, &s2, 3, 1);
        rc_free(&c1, &s1), rc_free(&c2, &s2);
    }
    /* measured 4.9e-16 */
    tap_ok(ok && d <= 1.5e-15,
           "chromium_poisoning on the porous cathode (dx = 1, t = 2) and its mechanism (two "
           "adsorptions, deposition by a rate expression): C and Gamma differ by %.1e of their "
           "largest (limit 1.5e-15: 3 x the measured 4.9e-16)",
           d);
}

/* ---- a surface intermediate, against an ODE ---- */
static const char im_case[] =
    "description: adsorption, isomerisation, Eley-Rideal release\n"
    "dimension: 2\n"
    "dx: 0.1\n"
    "domain: {min: [-1.5, -1.5], max: [1.5, 1.5]}\n"
    "phases: [gas, solid]\n"
    "geometry:\n"
    "  - {shape: disk, center: [0, 0], radius: 1.0, phase: solid}\n"
    "species:\n"
    "  - {name: a, diffusivity: {gas: 1.0}, initial: 1.0}\n"
    "  - {name: b, diffusivity: {gas: 1.0}, initial: 0.7}\n"
    "  - {name: p, diffusivity: {gas: 1.0}, initial: 0.0}\n"
    "  - {name: i, surface_only: true}\n"
    "interfaces:\n"
    "  - name: wall\n"
    "    phases: [gas, solid]\n"
    "    mechanism:\n"
    "      site_density: 0.8\n"
    "      species: [a, b, {name: i, composition: {a: 1}}, {name: p, composition: {a: 1, b: 1}}]\n"
    "      parameters: {kr: 3.0}\n"
    "      reactions:\n"
    "        - {equation: 'a + (s) <=> a(s)', rate: {k: 2.0}, reverse: {k: 0.5}}\n"
    "        - {equation: 'a(s) => i(s)', rate: {k: 1.5}}\n"
    "        - {equation: 'i(s) + b => p + (s)', rate: {k: 3.0}}\n"
    "reservoirs:\n"
    "  - {name: bulk, region: {shape: all}, values: {a: 1.0, b: 0.7, p: 0.0}}\n"
    "time: {end: 3.0, tolerance: 1e-7}\n"
    "output: {file: im.h5}\n";

static int im_rhs(double t, const double y[], double f[], void *p)
{
    (void)t, (void)p;
    const double vac = 0.8 - y[0] - y[1];
    f[0] = 2.0 * 1.0 * vac - 0.5 * y[0] - 1.5 * y[0];
    f[1] = 1.5 * y[0] - 3.0 * y[1] * 0.7;
    return GSL_SUCCESS;
}

static void intermediate(void)
{
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load(&c, &s, "im.yaml", im_case, NULL, 0) == 0,
                "a three-reaction mechanism with a surface intermediate loads"))
        return;
    gsl_odeiv2_system sys = {im_rhs, NULL, 2, NULL};
    gsl_odeiv2_driver *d =
        gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6, 1e-14, 1e-12);
    double y[2] = {0, 0}, t0 = 0, worst = 0;
    int ok = 1;
    for (int n = 1; n <= 12 && ok; n++) {
        const double t = 0.25 * n;
        ok = rc_advance(&s, t) == 0;
        gsl_odeiv2_driver_apply(d, &t0, t, y);
        worst = fmax(worst, fmax(fabs(mean_G(&s, 0, 0) - y[0]), fabs(mean_G(&s, 0, 2) - y[1])));
    }
    gsl_odeiv2_driver_free(d);
    /* measured 7.3e-8 (SDIRK2 at time.tolerance 1e-7) */
    tap_ok(ok && worst <= 2.2e-7,
           "adsorption, isomerisation to a surface intermediate, Eley-Rideal release: max "
           "|<Gamma> - ODE| of a(s) and i(s) to t = 3 is %.2e (limit 2.2e-7: 3 x the measured "
           "7.3e-8)",
           worst);
    rc_free(&c, &s);
    const char *expr[] = {"interfaces.wall.mechanism.reactions.2={equation: 'i(s) + b => p + "
                          "(s)', rate: {expression: 'kr * G_i * C_b'}}"};
    const double dd = twin("im.yaml", im_case, expr, 1, 1.0, 3, 1, &ok);
    tap_ok(ok && dd == 0,
           "the Eley-Rideal step as the rate expression 'kr * G_i * C_b' gives bitwise the "
           "mass-action results (difference %.1e)",
           dd);
}

/* ---- dissociative adsorption and a two-site adsorbate, against an ODE ---- */
static const char ds_case[] =
    "description: O2 adsorbs dissociatively, A takes two sites\n"
    "dimension: 2\n"
    "dx: 0.1\n"
    "domain: {min: [-1.5, -1.5], max: [1.5, 1.5]}\n"
    "phases: [gas, solid]\n"
    "geometry:\n"
    "  - {shape: disk, center: [0, 0], radius: 1.0, phase: solid}\n"
    "species:\n"
    "  - {name: o2, diffusivity: {gas: 1.0}, initial: 0.6}\n"
    "  - {name: o, surface_only: true}\n"
    "  - {name: a, diffusivity: {gas: 1.0}, initial: 0.9}\n"
    "interfaces:\n"
    "  - name: wall\n"
    "    phases: [gas, solid]\n"
    "    mechanism:\n"
    "      site_density: 1.2\n"
    "      species: [{name: o2, composition: {O: 2}}, {name: o, composition: {O: 1}},\n"
    "                {name: a, sites: 2}]\n"
    "      reactions:\n"
    "        - {equation: 'o2 + 2 (s) <=> 2 o(s)', rate: {k: 1.5}, reverse: {k: 0.4}}\n"
    "        - {equation: 'a + 2 (s) <=> a(s)', rate: {k: 0.8}, reverse: {k: 0.3}}\n"
    "reservoirs:\n"
    "  - {name: bulk, region: {shape: all}, values: {o2: 0.6, a: 0.9}}\n"
    "time: {end: 3.0, tolerance: 1e-7}\n"
    "output: {file: ds.h5}\n";

static int ds_rhs(double t, const double y[], double f[], void *p)
{
    (void)t, (void)p;
    const double vac = 1.2 - y[0] - 2 * y[1];
    f[0] = 2 * (1.5 * 0.6 * vac * vac - 0.4 * y[0] * y[0]);
    f[1] = 0.8 * 0.9 * vac * vac - 0.3 * y[1];
    return GSL_SUCCESS;
}

static void dissociative(void)
{
    rdsph_case c;
    rdsph_sim s;
    if (rc_load(&c, &s, "ds.yaml", ds_case, NULL, 0)) {
        tap_ok(0, "dissociative adsorption and a two-site adsorbate load");
        return;
    }
    gsl_odeiv2_system sys = {ds_rhs, NULL, 2, NULL};
    gsl_odeiv2_driver *d =
        gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6, 1e-14, 1e-12);
    double y[2] = {0, 0}, t0 = 0, worst = 0;
    int ok = 1;
    for (int n = 1; n <= 12 && ok; n++) {
        const double t = 0.25 * n;
        ok = rc_advance(&s, t) == 0;
        gsl_odeiv2_driver_apply(d, &t0, t, y);
        worst = fmax(worst, fmax(fabs(mean_G(&s, 0, 1) - y[0]), fabs(mean_G(&s, 0, 2) - y[1])));
    }
    gsl_odeiv2_driver_free(d);
    /* measured 4.1e-8 (SDIRK2 at time.tolerance 1e-7) */
    tap_ok(ok && worst <= 1.2e-7,
           "O2 + 2 (s) <=> 2 O(s) and A + 2 (s) <=> A(s) with A on two sites, one site density: "
           "max |<Gamma> - ODE| of O(s) and A(s) to t = 3 is %.2e (limit 1.2e-7: 3 x the measured "
           "4.1e-8)",
           worst);
    rc_free(&c, &s);
}

/* ---- Arrhenius at the case's temperature, and a bulk mechanism ---- */
static const char abc_case[] = "description: A + B -> C well mixed\n"
                               "dimension: 2\n"
                               "dx: 0.1\n"
                               "domain: {min: [0, 0], max: [1, 1]}\n"
                               "phases: [gas]\n"
                               "species:\n"
                               "  - {name: a, diffusivity: {gas: 0.1}, initial: 1.0}\n"
                               "  - {name: b, diffusivity: {gas: 0.1}, initial: 0.6}\n"
                               "  - {name: c, diffusivity: {gas: 0.1}, initial: 0.0}\n"
                               "reactions:\n"
                               "  - {name: abc, phase: gas, model: bimolecular,\n"
                               "     slots: {a: a, b: b, c: c}, parameters: {k: 2.0}}\n"
                               "time: {end: 1.0, dt: 0.002}\n"
                               "output: {file: abc.h5}\n";

static void bulk_and_arrhenius(void)
{
    int ok;
    const char *m[] = {"reactions.abc.model=null", "reactions.abc.slots=null",
                       "reactions.abc.parameters=null",
                       ("reactions.abc.mechanism={species: [a, b, {name: c, composition: {a: 1, b: "
                        "1}}], reactions: [{equation: 'a + b => c', rate: {k: 2.0}}]}")};
    const double d = twin("abc.yaml", abc_case, m, 4, 1.0, 3, 0, &ok);
    /* measured 0 */
    tap_ok(ok && d <= 1e-15,
           "bimolecular A + B -> C inside a phase and its mechanism 'a + b => c': C at t = 1 "
           "differs by %.1e (limit 1e-15; measured bitwise equal)",
           d);
    const char *arr[] = {"temperature=900", "reactions.abc.model=null", "reactions.abc.slots=null",
                         "reactions.abc.parameters=null",
                         ("reactions.abc.mechanism={species: [a, b, {name: c, composition: {a: "
                          "1, b: 1}}], units: {activation-energy: kJ/mol}, reactions: [{equation: "
                          "'a + b => c', rate-constant: {A: 3.0e4, b: 0.5, Ea: 80}}]}")};
    rdsph_case c;
    rdsph_sim s;
    double k = NAN;
    if (rc_load(&c, &s, "abc.yaml", abc_case, arr, 5) == 0) {
        k = c.rx[0].params[0];
        rc_free(&c, &s);
    }
    const double ref = 3.0e4 * sqrt(900.0) * exp(-80e3 / (8.314462618 * 900.0));
    tap_ok(fabs(k - ref) <= 4e-16 * ref,
           "Arrhenius rate constant A T^b exp(-Ea/RT) at T = 900 K (A = 3e4, b = 0.5, Ea = 80 "
           "kJ/mol): %.15g, expected %.15g",
           k, ref);
}

int main(void)
{
    tap_plan(16);
    sym_checks();
    plugins_as_mechanisms();
    lh();
    cathode();
    intermediate();
    dissociative();
    bulk_and_arrhenius();
    return tap_done();
}
