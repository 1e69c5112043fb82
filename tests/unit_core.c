/* unit_core.c — the transport core: exact conservation for every shipped
 * plugin with surface diffusion on and off over 10,000 steps; the plan
 * (which operators run, which fields exist) for several scenes; fast
 * kernels against their *_naive twins; thread-count independence; and the
 * implicit exchange really reads the plugin's Jacobian. */
#include <omp.h>

#include "runcase.h"
#include "tap.h"

#define SCENE                                                                                      \
    "dimension: 2\ndx: 0.1\ndomain: {min: [0, 0], max: [2, 2]}\nphases: [gas, solid]\n"            \
    "geometry: [{shape: disk, center: [0.9, 1.1], radius: 0.6, phase: solid}]\n"

static char text[4096];

static const char *scene(const char *model, const char *species, const char *params, double ds,
                         const char *mode)
{
    snprintf(text, sizeof text,
             SCENE "species:\n%s"
                   "interfaces: [{name: w, phases: [gas, solid], model: %s, %s}]\n"
                   "time: {end: 1000, surface_diffusion: %s}\n",
             species, model, params, mode);
    (void)ds;
    return text;
}

static char sp1[512], sp2[768];

static void conservation(const char *model, const char *params, int two)
{
    for (int sd = 0; sd < 2; sd++) {
        double ds = sd ? 0.05 : 0.0;
        snprintf(sp1, sizeof sp1,
                 "  - {name: A, diffusivity: {gas: 1.0}, initial: {gas: 0.8, regions: [{region: "
                 "{shape: box, min: [0, 0], max: [0.5, 2]}, value: 1.3}]}, initial_surface: 0.21, "
                 "surface_diffusivity: %g, allow_negative: true}\n",
                 ds);
        snprintf(sp2, sizeof sp2,
                 "  - {name: O, diffusivity: {gas: 1.0}, initial: 0.7, initial_surface: 0.1, "
                 "surface_diffusivity: %g}\n"
                 "  - {name: R, diffusivity: {gas: 0.4}, initial: {gas: 0.5, regions: [{region: "
                 "{shape: box, min: [1.5, 0], max: [2, 2]}, value: 1.1}]}, initial_surface: 0.05, "
                 "surface_diffusivity: %g}\n",
                 ds, ds / 2);
        rdsph_case c;
        rdsph_sim s;
        if (rc_load(&c, &s, "conservation.yaml",
                    scene(model, two ? sp2 : sp1, params, ds, "diffuse"), NULL, 0)) {
            tap_ok(0, "%s loads", model);
            continue;
        }
        int ok = 1;
        for (int n = 0; n < 10000 && ok; n++)
            ok = rdsph_sim_step(&s, s.dt) == 0;
        double worst = 0;
        for (int sp = 0; sp < c.nsp; sp++)
            worst = tap_max(worst, rc_mass_drift(&s, sp));
        tap_ok(
            ok && worst <= 4e-13,
            "%s, surface diffusion %s: bulk + surface mass drift %.2e over 10000 steps (<= 4e-13)",
            model, sd ? "on" : "off", worst);
        /* multirate windows open with a half step, then one run a window */
        const long want_runs = !sd ? 0 : s.multirate > 1 ? 1 + 10000 / s.multirate : 10000;
        tap_ok(rdsph_sim_runs(&s, "surface-diffusion") == want_runs,
               "%s: surface diffusion ran %ld times (every %d steps)", model,
               rdsph_sim_runs(&s, "surface-diffusion"), s.multirate);
        rc_free(&c, &s);
    }
}

/* The plan as one string: "interface-band[w] ghost-frame bulk-diffusion[A] ..." */
static const char *plan_string(const rdsph_plan *p, const rdsph_case *c)
{
    static char buf[1024];
    size_t n = 0;
    buf[0] = 0;
    for (int i = 0; i < p->n && n < sizeof buf; i++) {
        const rdsph_effect *e = &p->e[i];
        const char *tg = e->type->target == RDSPH_TARGET_SPECIES     ? c->sp[e->target].name
                         : e->type->target == RDSPH_TARGET_INTERFACE ? c->ifc[e->target].name
                                                                     : NULL;
        n += (size_t)snprintf(buf + n, sizeof buf - n, "%s%s%s%s%s", i ? " " : "", e->type->name,
                              tg ? "[" : "", tg ? tg : "", tg ? "]" : "");
    }
    return buf;
}

/* Build the plan of a scene without allocating it, compare with want, then
 * run the simulation 10 steps and compare the run counts; band: "none",
 * or "one-sided"/"two-sided" with ", normals" when they must exist. */
static void plan_case(const char *what, const char *txt, const char *want, const char *runs,
                      const char *band)
{
    rdsph_case c;
    rdsph_sim s;
    rdsph_err err;
    if (rdsph_case_load(&c, "scene.yaml", txt, NULL, 0, &err)) {
        tap_ok(0, "%s: loads (%s)", what, rc_err(&err));
        rdsph_case_fini(&c);
        return;
    }
    rdsph_scene sc;
    rdsph_plan p;
    int ok = rdsph_scene_init(&sc, &c, NULL, &err) == 0;
    if (ok) {
        rdsph_plan_build(&p, &sc);
        int none = 1;
        for (int i = 0; i < p.n; i++)
            none &= p.e[i].state == NULL;
        for (int k = 0; k < RDSPH_MAXIF; k++)
            none &= sc.band[k] == NULL;
        tap_ok(!strcmp(plan_string(&p, &c), want) && none,
               "%s: plan built from the scene, nothing allocated: '%s' (want '%s')", what,
               plan_string(&p, &c), want);
        const int rc = rdsph_plan_check(&p, &sc, &err);
        tap_ok(rc == 0, "%s: the plan's reads and writes check (%s)", what,
               rc ? rc_err(&err) : "consistent");
        rdsph_plan_free(&p);
    } else
        tap_ok(0, "%s: scene builds (%s)", what, rc_err(&err));
    rdsph_scene_fini(&sc);
    if (rdsph_sim_init(&s, &c, 0, &err)) {
        tap_ok(0, "%s: simulation builds (%s)", what, rc_err(&err));
        rdsph_sim_fini(&s);
        rdsph_case_fini(&c);
        return;
    }
    int stepped = 1;
    for (int n = 0; n < 10 && stepped; n++)
        stepped = rdsph_sim_step(&s, s.dt) == 0;
    char got[512];
    size_t n = 0;
    got[0] = 0;
    for (int i = 0; i < s.plan.n && n < sizeof got; i++)
        n += (size_t)snprintf(got + n, sizeof got - n, "%s%ld", i ? " " : "", s.plan.e[i].runs);
    tap_ok(stepped && !strcmp(got, runs), "%s: 10 steps, runs per effect '%s' (want '%s')", what,
           got, runs);
    /* fields exist only for the interfaces of the plan */
    int fields = 1;
    for (int k = 0; k < RDSPH_MAXIF; k++)
        for (int a = 0; a < RDSPH_MODEL_MAX_SLOTS; a++) {
            int want_m = k < c.nif && a < rdsph_scene_slots(&s.sc, k);
            fields &= (s.st.m[k][a] != NULL) == want_m && (s.st.G[k][a] != NULL) == want_m;
        }
    tap_ok(fields, "%s: surface fields allocated exactly for the planned bands", what);
    const rdsph_band *b = s.sc.band[0];
    char got_band[64];
    snprintf(got_band, sizeof got_band, "%s%s",
             !b            ? "none"
             : b->onesided ? "one-sided"
                           : "two-sided",
             b && b->nrm ? ", normals" : "");
    tap_ok(!strcmp(got_band, band), "%s: band '%s' (want '%s')", what, got_band, band);
    rc_free(&c, &s);
}

static void plan_tests(void)
{
    /* (a) bulk only: no band, no surface arrays */
    snprintf(text, sizeof text,
             SCENE "species: [{name: A, diffusivity: {gas: 1}, initial: 1}]\n"
                   "time: {end: 1}\n");
    plan_case("bulk-only scene", text, "ghost-frame bulk-diffusion[A]", "10 10", "none");
    /* (b) Langmuir, no surface diffusion: band and exchange, no normals even
     * in tangential mode; the insoluble solid makes the band one-sided */
    snprintf(text, sizeof text,
             SCENE
             "species: [{name: A, diffusivity: {gas: 1}, initial: 1}]\n"
             "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}}]\n"
             "time: {end: 1, surface_diffusion: tangential}\n");
    plan_case("Langmuir without D_s", text,
              "interface-band[w] ghost-frame bulk-diffusion[A] interface-exchange[w] "
              "surface-average[w]",
              "1 10 10 10 0", "one-sided");
    /* (b2) the second-order exchange: first in the step (Strang, the
     * closing half of one step and the opening half of the next in one
     * application); the average outputs read follows it, the last change
     * of m */
    snprintf(text, sizeof text,
             SCENE
             "species: [{name: A, diffusivity: {gas: 1}, initial: 1}]\n"
             "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}}]\n"
             "time: {end: 1, exchange: sdirk2}\n");
    plan_case("SDIRK2 exchange", text,
              "interface-band[w] interface-exchange[w] surface-average[w] ghost-frame "
              "bulk-diffusion[A]",
              "1 10 0 10 10", "one-sided");
    /* (c) surface diffusion, tangential form: normals built with the band */
    snprintf(text, sizeof text,
             SCENE
             "species: [{name: A, diffusivity: {gas: 1}, initial: 1, "
             "surface_diffusivity: 0.1}]\n"
             "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}}]\n"
             "time: {end: 1, surface_diffusion: tangential, multirate: false}\n");
    plan_case("tangential surface diffusion", text,
              "interface-band[w] ghost-frame bulk-diffusion[A] surface-average[w] "
              "surface-diffusion[w] interface-exchange[w] surface-average[w]",
              "1 10 10 10 10 10 0", "one-sided, normals");
    /* (c2) the explicit exchange reads G: averaged before it (after surface
     * diffusion changed m) as well as before surface diffusion (after the
     * last step's exchange changed m), and at outputs after the exchange */
    snprintf(text, sizeof text,
             SCENE
             "species: [{name: A, diffusivity: {gas: 1}, initial: 1, "
             "surface_diffusivity: 0.1}]\n"
             "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}}]\n"
             "time: {end: 1, exchange: explicit, multirate: false}\n");
    plan_case("explicit exchange", text,
              "interface-band[w] ghost-frame bulk-diffusion[A] surface-average[w] "
              "surface-diffusion[w] surface-average[w] interface-exchange[w] surface-average[w]",
              "1 10 10 10 10 10 10 0", "one-sided");
    /* (d) diffuse form: no normals; species immobile in the bulk: no bulk
     * diffusion; soluble on both sides: a two-sided band */
    snprintf(text, sizeof text,
             SCENE
             "species: [{name: A, diffusivity: {gas: 0, solid: 0}, "
             "initial: 1, surface_diffusivity: 0.1}]\n"
             "interfaces: [{name: w, phases: [gas, solid], model: noflux, slots: {species: A}}]\n"
             "time: {end: 1}\n");
    /* no exchange reads a wall (two-sided, immobile bulk): time.exchange
     * auto is SDIRK2, Strang-split, first in the step; nothing reads the
     * ghost frame (no bulk diffusion): none is planned */
    plan_case("surface diffusion only", text,
              "interface-band[w] interface-exchange[w] surface-average[w] "
              "surface-diffusion[w] surface-average[w]",
              "1 10 10 10 0", "two-sided");
}

/* A plan put out of order, or missing an effect, is refused by name. */
static void plan_check_case(const char *what, rdsph_plan *p, const rdsph_scene *sc,
                            const char *want)
{
    rdsph_err err;
    const int rc = rdsph_plan_check(p, sc, &err);
    tap_ok(rc == RDSPH_EFAIL && strstr(err.message, want),
           "plan check: %s is refused, naming '%s' (%s)", what, want, rc ? err.message : "passed");
}

static void plan_check_tests(void)
{
    snprintf(text, sizeof text,
             SCENE
             "species: [{name: A, diffusivity: {gas: 1}, initial: 1, "
             "surface_diffusivity: 0.1}]\n"
             "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}}]\n"
             "time: {end: 1, multirate: false}\n");
    rdsph_case c;
    rdsph_scene sc;
    rdsph_plan p;
    rdsph_err err;
    if (rdsph_case_load(&c, "scene.yaml", text, NULL, 0, &err) ||
        rdsph_scene_init(&sc, &c, NULL, &err)) {
        tap_ok(0, "plan check scene builds (%s)", rc_err(&err));
        return;
    }
    /* band ghost-frame bulk average surface-diffusion exchange average(outputs) */
    rdsph_plan_build(&p, &sc);
    rdsph_effect t = p.e[3];
    p.e[3] = p.e[4], p.e[4] = t; /* surface diffusion before its average */
    plan_check_case("surface diffusion reading G after the exchange changed m", &p, &sc,
                    "reads G, stale: effect 6, interface-exchange[w], changes m");
    rdsph_plan_build(&p, &sc);
    t = p.e[1], p.e[1] = p.e[2], p.e[2] = t; /* bulk diffusion before the ghost frame */
    plan_check_case("bulk diffusion reading the frame the exchange made stale", &p, &sc,
                    "bulk-diffusion[A], reads C (ghosts), stale: effect 6, interface-exchange[w]");
    rdsph_plan_build(&p, &sc);
    for (int i = 0; i + 1 < p.n; i++) /* no band */
        p.e[i] = p.e[i + 1];
    p.n--;
    plan_check_case("an exchange without its band", &p, &sc,
                    "surface-average[w], reads A, which no earlier effect writes");
    rdsph_plan_free(&p);
    rdsph_scene_fini(&sc);
    rdsph_case_fini(&c);
}

static const char *mixed = SCENE
    "species:\n"
    "  - {name: A, diffusivity: {gas: 1.0, solid: 0.1}, initial: {gas: 0.2, regions: [{region: "
    "{shape: box, min: [0, 0], max: [0.7, 2]}, value: 1.0}]}, surface_diffusivity: 0.02}\n"
    "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}}]\n"
    "domain: {min: [0, 0], max: [2, 2], boundaries: {x-: no-flux, y+: {fixed: {A: 0.5}}}}\n"
    "time: {end: 1}\n";

/* Multirate: with bulk D = 1 against D_s = 0.01 the surface diffusion
 * (and the average that feeds it) runs every m-th step with m dt, catching
 * up at rdsph_sim_sync; mass stays exact; time.multirate: false turns it off. */
static void multirate_tests(void)
{
    char text[2048];
    rdsph_case c;
    rdsph_sim s;
    for (int on = 1; on >= 0; on--) {
        snprintf(text, sizeof text,
                 SCENE "species: [{name: A, diffusivity: {gas: 1}, initial: 1, "
                       "surface_diffusivity: 0.01, initial_surface: \"0.3 + 0.2 * x\"}]\n"
                       "interfaces: [{name: w, phases: [gas, solid], model: langmuir, "
                       "slots: {species: A}}]\n"
                       "time: {end: 1, multirate: %s}\n",
                 on ? "true" : "false");
        if (!tap_ok(rc_load(&c, &s, "mr.yaml", text, NULL, 0) == 0, "multirate scene loads"))
            return;
        const int m = s.multirate, want = on ? (int)floor(0.9 * s.dt_surf / s.dt) : 1;
        int ok = 1;
        for (int n = 0; n < 2 * m + 1 && ok; n++)
            ok = rdsph_sim_step(&s, s.dt) == 0;
        const long sd = rdsph_sim_runs(&s, "surface-diffusion");
        const long avg = rdsph_sim_runs(&s, "surface-average");
        ok = ok && rdsph_sim_sync(&s) == 0;
        const long sd2 = rdsph_sim_runs(&s, "surface-diffusion");
        const double drift = rc_mass_drift(&s, 0);
        if (on)
            /* symmetric windows: the first opens at step 1 with half its
             * time, the closing halves merge with the next openings (steps
             * m, 2m); the sync one step into the third window owes nothing
             * (its opening half covers it) */
            tap_ok(ok && m == want && m > 10 && sd == 3 && avg == 3 && sd2 == 3 && drift < 1e-13,
                   "multirate: surface diffusion every %d steps (want %d, > 10); after %d steps "
                   "it ran %ld times (want 3), its average %ld (want 3), after sync %ld (want 3); "
                   "mass drift %.1e",
                   m, want, 2 * m + 1, sd, avg, sd2, drift);
        else
            tap_ok(ok && m == 1 && sd == 3 && sd2 == 3,
                   "multirate: false: surface diffusion every step (%ld runs in 3 steps)", sd);
        rc_free(&c, &s);
    }
}

/* The fast plan against the naive twins on one scene, 50 steps: bulk C
 * and the surface concentrations; 3 results. */
static void fast_vs_naive(const char *what, const char *text, const char **sets, int nsets)
{
    rdsph_case c1, c2;
    rdsph_sim s1, s2;
    if (rc_load(&c1, &s1, "naive.yaml", text, sets, nsets) ||
        rc_load_flags(&c2, &s2, "naive.yaml", text, sets, nsets, RDSPH_SIM_NAIVE)) {
        tap_ok(0, "%s: scene loads", what);
        tap_skip("%s: no scene to step", what), tap_skip("%s: no scene to compare", what);
        return;
    }
    int stepped = 1;
    for (int n = 0; n < 50 && stepped; n++)
        stepped = rdsph_sim_step(&s1, s1.dt) == 0 && rdsph_sim_step(&s2, s1.dt) == 0;
    stepped = stepped && rdsph_sim_sync(&s1) == 0 && rdsph_sim_sync(&s2) == 0;
    tap_ok(stepped, "%s: fast and naive plans step 50 times", what);
    double dc = 0, dg = 0, scale = 0, gscale = 0;
    for (size_t i = 0; i < s1.sc.L.np; i++)
        if (rdsph_lat_interior(&s1.sc.L, i)) {
            dc = tap_max(dc, fabs(s1.st.C[0][i] - s2.st.C[0][i]));
            scale = tap_max(scale, fabs(s1.st.C[0][i]));
        }
    for (int k = 0; k < c1.nif && s1.sc.band[k]; k++) /* every band */
        for (size_t e = 0; e < s1.sc.band[k]->nbi; e++) {
            dg = tap_max(dg, fabs(s1.st.G[k][0][e] - s2.st.G[k][0][e]));
            gscale = tap_max(gscale, fabs(s1.st.G[k][0][e]));
        }
    /* 92-term sums in 3D: round-off grows faster over 50 steps than in 2D
     * (measured 2.3e-15 and 6.0e-14 relative) */
    const double ctol = s1.sc.L.dim == 3 ? 1.5e-13 : 4e-15;
    tap_ok(dc <= ctol * scale,
           "%s: bulk diffusion fast path vs naive pair loop: max |dC| %.2e (of %.2g, limit %.1e "
           "relative) after 50 steps",
           what, dc, scale, ctol);
    /* measured 1.0e-15 (2D) and 6.8e-15 (3D) relative */
    const double gtol = s1.sc.L.dim == 3 ? 2e-14 : 2.5e-15;
    tap_ok(
        dg <= gtol * gscale,
        "%s: surface diffusion (eq. (8), eq. (9) and eq. (10)) and averaging (eq. (11)), fast vs "
        "naive pair loops, with the exchange: max |dGamma| %.2e (of %.2g, limit %.1e relative) "
        "after 50 steps",
        what, dg, gscale, gtol);
    rc_free(&c1, &s1);
    rc_free(&c2, &s2);
}

/* 1, 2 and 3 OpenMP threads, every loop threaded (the grain lowered from
 * 32768 to 1, so that the small scenes run the threaded kernels): bitwise
 * the same C of every species and surface mass and Gamma of every
 * interface and slot after 200 steps */
static void threads_same(const char *what, const char *text, const char *const *sets, int nsets)
{
    rdsph_sim t[3];
    rdsph_case tc[3];
    const double grain = rdsph_omp_grain;
    rdsph_omp_grain = 1;
    int k = 0;
    for (; k < 3; k++) {
        omp_set_num_threads(k + 1);
        if (rc_load(&tc[k], &t[k], "threads.yaml", text, sets, nsets)) {
            tap_ok(0, "%s: loads", what);
            break;
        }
        for (int n = 0; n < 200; n++)
            if (rdsph_sim_step(&t[k], t[k].dt)) {
                printf("# thread test step failed: %s\n", t[k].fail.message);
                break;
            }
        rdsph_sim_sync(&t[k]);
    }
    if (k == 3) {
        long differ = 0;
        const rdsph_sim *a = &t[0];
        for (int q = 1; q < 3; q++) {
            const rdsph_sim *b = &t[q];
            for (int sp = 0; sp < a->c->nsp; sp++)
                differ += a->st.C[sp] && b->st.C[sp] &&
                          memcmp(a->st.C[sp], b->st.C[sp], sizeof(double) * a->sc.L.np) != 0;
            for (int f = 0; f < a->c->nif; f++)
                for (int sl = 0; a->sc.band[f] && sl < rdsph_scene_slots(&a->sc, f); sl++) {
                    const size_t nb = a->sc.band[f]->nb;
                    differ += memcmp(a->st.m[f][sl], b->st.m[f][sl], sizeof(double) * nb) != 0;
                    differ += memcmp(a->st.G[f][sl], b->st.G[f][sl],
                                     sizeof(double) * a->sc.band[f]->nbi) != 0;
                }
            /* the books too: the inflow and the ledger (uptake, release,
             * gain, clipped round-off) */
            differ += memcmp(a->inflow, b->inflow, sizeof a->inflow) != 0;
            differ += memcmp(a->ledger, b->ledger, sizeof a->ledger) != 0;
        }
        tap_ok(differ == 0,
               "%s: 1, 2 and 3 OpenMP threads with every loop threaded give bitwise equal C, "
               "surface mass, Gamma, inflow and ledger after 200 steps (%ld differ)",
               what, differ);
    }
    for (int q = 0; q < k; q++)
        rc_free(&tc[q], &t[q]);
    rdsph_omp_grain = grain;
    omp_set_num_threads(2);
}

#define TWO_BANDS                                                                                  \
    "dimension: 2\ndx: 0.05\ndomain: {min: [0, 0], max: [2, 2]}\nphases: [gas, s1, s2]\n"          \
    "geometry: [{shape: disk, center: [0.6, 1.0], radius: 0.3, phase: s1}, "                       \
    "{shape: disk, center: [1.25, 1.0], radius: 0.33, phase: s2}]\n"                               \
    "species: [{name: A, diffusivity: {gas: 1}, initial: \"0.5 + 0.4 * x\", "                      \
    "surface_diffusivity: {w1: 0.05, w2: 0.02}, initial_surface: 0.1}]\n"                          \
    "interfaces: [{name: w1, phases: [gas, s1], model: langmuir, slots: {species: A}}, "           \
    "{name: w2, phases: [gas, s2], model: langmuir, slots: {species: A}}]\n"                       \
    "time: {end: 1, multirate: false}\n"

/* 3D: a sphere cut by symmetry planes (mirrored band images), one-sided:
 * the exchange reads the wall */
static const char *sphere3d =
    "dimension: 3\ndx: 0.1\ndomain: {min: [0, 0, 0], max: [1.2, 1.2, 1.2], "
    "boundaries: {x-: symmetry, y-: symmetry, z+: {fixed: {A: 0.8}}}}\n"
    "phases: [gas, solid]\n"
    "geometry: [{shape: sphere, center: [0.2, 0.3, 0.5], radius: 0.55, phase: solid}]\n"
    "species: [{name: A, diffusivity: {gas: 1}, initial: \"0.5 + 0.3 * x\", "
    "surface_diffusivity: 0.05, initial_surface: \"0.2 + 0.2 * y * z\"}]\n"
    "interfaces: [{name: w, phases: [gas, solid], model: langmuir, "
    "slots: {species: A}}]\ntime: {end: 1, multirate: false}\n";

static void naive_tests(void)
{
    /* the scene text repeats 'domain': the later one is an override */
    const char *sets[] = {
        "domain={min: [0, 0], max: [2, 2], boundaries: {x-: no-flux, y+: {fixed: {A: 0.5}}}}"};
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", mixed);
    char *d = strstr(buf, "domain: {min: [0, 0], max: [2, 2], boundaries");
    if (d)
        *d = 0, strcat(buf, "time: {end: 1}\n");
    fast_vs_naive("2D, mixed D, no-flux and fixed faces", buf, sets, 1);
    /* 3D: a sphere cut by symmetry planes (mirrored band images) */
    fast_vs_naive("3D sphere, symmetry planes", sphere3d, NULL, 0);
    /* and with the tangential surface diffusion (the normals in the sweeps) */
    const char *tang[] = {"time.surface_diffusion=tangential"};
    fast_vs_naive("3D sphere, tangential surface diffusion", sphere3d, tang, 1);
    /* two interfaces carrying one species, each reading the wall: the
     * scratch lattice (rdsph_ctx_lattice) changes band within a step */
    fast_vs_naive("2D, two interfaces", TWO_BANDS, NULL, 0);
    /* the two discs' walls weighted: the naive twin takes the fast path's
     * sharp sinks (bulk_sharp.c) */
    const char *weighted[] = {"domain.walls=weighted"};
    fast_vs_naive("2D, two interfaces, walls weighted", TWO_BANDS, weighted, 1);

    /* thread-count independence, bitwise: a two-sided band, and a
     * one-sided one reading the wall (its plan-time solve reduces in
     * fixed chunks) */
    threads_same("2D, mixed D", buf, sets, 1);
    /* bulk diffusion by SDIRK2 (its conjugate gradients' sums by row) and
     * by RKL2, with the same fixed faces */
    const char *imp[] = {sets[0], "time.bulk=implicit", "time.dt=0.01"};
    threads_same("2D, mixed D, time.bulk: implicit", buf, imp, 3);
    const char *rkl[] = {sets[0], "time.bulk=rkl2", "time.dt=0.01"};
    threads_same("2D, mixed D, time.bulk: rkl2", buf, rkl, 3);
    /* and with the two interfaces' exchanges inside its stages */
    const char *cpl[] = {"time.bulk=rkl2", "time.dt=0.005", "time.exchange=coupled"};
    threads_same("two bands, time.exchange: coupled", TWO_BANDS, cpl, 3);
    const char *cpa[] = {"time.bulk=rkl2", "time.exchange=coupled", "time.tolerance=1e-4"};
    threads_same("two bands, coupled, RKL2 by accuracy (dt: auto)", TWO_BANDS, cpa, 3);
    threads_same("3D sphere reading the wall", sphere3d, NULL, 0);
    /* surface diffusion on two bands, and a wall mechanism of contract 2
     * (A* + B* -> P released) with a bulk reaction inside the gas */
    threads_same("two bands with surface diffusion", TWO_BANDS, NULL, 0);
    /* a Gamma front with strong surface diffusion under
     * time.surface_positivity: refill (fringe masses refilled at most steps) */
    const char *refill[] = {"time.surface_positivity=refill"};
    threads_same(
        "Gamma front, surface masses refilled",
        "dimension: 2\ndx: 0.05\ndomain: {min: [0, 0], max: [2, 1]}\nphases: [gas, solid]\n"
        "geometry: [{shape: disk, center: [0.5, 0.5], radius: 0.3, phase: solid}, {shape: disk, "
        "center: [1.13, 0.42], radius: 0.31, phase: solid}]\n"
        "species: [{name: A, diffusivity: {gas: 1}, initial: 0.2, surface_diffusivity: 1, "
        "initial_surface: \"0.45 + 0.45*tanh((0.8 - x)/0.03)\"}]\n"
        "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}, "
        "parameters: {k1: 1, k2: 0.2, Gmax: 1}}]\ntime: {end: 1, multirate: false}\n",
        refill, 1);
    threads_same(
        "Langmuir-Hinshelwood mechanism and a bulk reaction",
        "dimension: 2\ndx: 0.05\ndomain: {min: [0, 0], max: [2, 2]}\nphases: [gas, solid]\n"
        "geometry: [{shape: disk, center: [1, 1], radius: 0.4, phase: solid}]\n"
        "species: [{name: a, diffusivity: {gas: 1}, initial: \"0.5 + 0.4 * x\"}, {name: b, "
        "diffusivity: {gas: 1}, initial: 0.8}, {name: p, diffusivity: {gas: 1}, initial: 0}]\n"
        "interfaces: [{name: w, phases: [gas, solid], mechanism: {site_density: 1, species: [a, "
        "b, {name: p, composition: {a: 1, b: 1}}], reactions: [{equation: 'a + (s) <=> a(s)', "
        "rate: {k: 1}, reverse: {k: 0.1}}, {equation: 'b + (s) <=> b(s)', rate: {k: 2}, "
        "reverse: {k: 0.3}}, {equation: 'a(s) + b(s) => p + 2 (s)', rate: {k: 5}}]}}]\n"
        "reactions: [{name: decay, phase: gas, model: first_order, slots: {a: p}, parameters: "
        "{k: 0.5}}]\ntime: {end: 1}\n",
        NULL, 0);
}

static void jacobian_used(const char *fixdir)
{
    const char *names[3] = {"jac_exact", "jac_half", "jac_tenth"};
    int iters[3], failed[3], loaded[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++) {
        snprintf(
            text, sizeof text,
            SCENE
            "species: [{name: A, diffusivity: {gas: 1}, initial: 1}]\n"
            "interfaces: [{name: w, phases: [gas, solid], model: %s/%s.so, slots: {species: A}, "
            "parameters: {k1: 3e4, k2: 1e4}}]\ntime: {end: 1, newton_max: 60}\n",
            fixdir, names[k]);
        rdsph_case c;
        rdsph_sim s;
        iters[k] = -1;
        failed[k] = 1;
        if (rc_load(&c, &s, "/jac.yaml", text, NULL, 0))
            continue;
        loaded[k] = 1;
        failed[k] = 0;
        for (int n = 0; n < 20 && !failed[k]; n++)
            failed[k] = rdsph_sim_step(&s, s.dt) != 0;
        iters[k] = (int)s.ctx.newton_iters_max;
        printf("# %s: at most %d Newton iterations per step%s\n", names[k], iters[k],
               failed[k] ? " (failed to converge)" : "");
        rc_free(&c, &s);
    }
    tap_ok(loaded[0] && loaded[1] && loaded[2], "the three Jacobian fixtures load");
    tap_ok(!failed[0] && iters[0] <= 6, "exact Jacobian: Newton converges in %d iterations",
           iters[0]);
    tap_ok(loaded[1] && (failed[1] || iters[1] > 2 * iters[0]),
           "Jacobian scaled by 0.5: Newton %s (%d iterations): the Jacobian is read",
           failed[1] ? "fails" : "is slower", iters[1]);
    tap_ok(loaded[2] && (failed[2] || iters[2] > iters[1]),
           "Jacobian scaled by 0.1: %s (%d iterations)", failed[2] ? "fails" : "slower still",
           iters[2]);
}

/* Apply the plan's effect named `name` once with dt; return its code. */
static int apply_one(rdsph_sim *s, const char *name, double dt)
{
    for (int i = 0; i < s->plan.n; i++)
        if (!strcmp(s->plan.e[i].type->name, name))
            return s->plan.e[i].type->apply(s->plan.e[i].state, &s->ctx, dt, &s->fail);
    return -1;
}

/* Bitwise copy of the evolving fields (C of species 0, m of interface 0's slots). */
typedef struct snap {
    double *C, *m[2];
    size_t np, nb;
    int ns;
} snap;

static void snap_take(snap *q, const rdsph_sim *s)
{
    q->np = s->sc.L.np;
    q->C = malloc(sizeof(double) * q->np);
    memcpy(q->C, s->st.C[0], sizeof(double) * q->np);
    q->ns = s->sc.band[0] ? rdsph_scene_slots(&s->sc, 0) : 0;
    q->nb = q->ns ? s->sc.band[0]->nb : 0;
    for (int a = 0; a < q->ns && a < 2; a++) {
        q->m[a] = malloc(sizeof(double) * q->nb);
        memcpy(q->m[a], s->st.m[0][a], sizeof(double) * q->nb);
    }
}

static int snap_same(snap *q, const rdsph_sim *s)
{
    int same = memcmp(q->C, s->st.C[0], sizeof(double) * q->np) == 0;
    for (int a = 0; a < q->ns && a < 2; a++)
        same &= memcmp(q->m[a], s->st.m[0][a], sizeof(double) * q->nb) == 0;
    free(q->C);
    for (int a = 0; a < q->ns && a < 2; a++)
        free(q->m[a]);
    return same;
}

/* An effect that fails leaves the fields exactly as it found them: the
 * case in text (file names it) loaded, prepared (RESTORE_GHOSTS: the ghost
 * frame first; RESTORE_NAN_GAMMA: a NaN Gamma in the band), one effect
 * applied over mult x dt from a snapshot of C and m; it must fail
 * numerically at a particle (on the interface, for an interface's effect),
 * with `what` in its message when given, and leave C and m bitwise. */
enum { RESTORE_GHOSTS = 1, RESTORE_NAN_GAMMA = 2 };

static void restore_case(const char *file, int prep, const char *effect, double mult,
                         const char *what, const char *says)
{
    rdsph_case c;
    rdsph_sim s;
    if (rc_load(&c, &s, file, text, NULL, 0)) {
        tap_ok(0, "restore scene (%s) loads", effect);
        return;
    }
    if (prep == RESTORE_GHOSTS)
        apply_one(&s, "ghost-frame", 0);
    if (prep == RESTORE_NAN_GAMMA)
        s.st.G[0][0][s.sc.band[0]->nbi / 2] = NAN;
    snap q;
    snap_take(&q, &s);
    const int rc = apply_one(&s, effect, mult * s.dt);
    const int same = snap_same(&q, &s);
    const int where = strcmp(effect, "bulk-diffusion")
                          ? s.fail.interface == 0
                          : s.fail.species == 0 && s.fail.particle >= 0;
    tap_ok(rc == RDSPH_ENUMERIC && same && where && (!what || strstr(s.fail.message, what)),
           "%s (%s at particle %ld) leaves C and m bitwise as they were", says, s.fail.message,
           s.fail.particle);
    rc_free(&c, &s);
}

static void restore_tests(const char *fixdir)
{
    /* bulk diffusion at 40x its stable dt on a step profile: negative C */
    snprintf(text, sizeof text,
             SCENE "species: [{name: A, diffusivity: {gas: 1}, initial: {gas: 0, regions: "
                   "[{region: {shape: box, min: [0, 0], max: [1, 2]}, value: 1}]}}]\n"
                   "time: {end: 1}\n");
    restore_case("restore.yaml", RESTORE_GHOSTS, "bulk-diffusion", 40, NULL,
                 "bulk diffusion failing at 40x its stable dt");
    /* the exchange with a model whose source is NaN below C = 0.5 */
    snprintf(text, sizeof text,
             SCENE "species: [{name: A, diffusivity: {gas: 1}, initial: 0.3}]\n"
                   "interfaces: [{name: w, phases: [gas, solid], model: %s/nan_source.so, "
                   "slots: {species: A}}]\ntime: {end: 1}\n",
             fixdir);
    restore_case("/restore.yaml", 0, "interface-exchange", 1, NULL,
                 "the exchange failing on a NaN source");
    /* two slots whose Newton matrix has no pivot (a NaN Jacobian) below C
     * = 0.5: the two-slot vector update finds it and names the particle */
    snprintf(text, sizeof text,
             SCENE "species: [{name: A, diffusivity: {gas: 1}, initial: 0.3}, {name: B, "
                   "diffusivity: {gas: 1}, initial: 0.7}]\n"
                   "interfaces: [{name: w, phases: [gas, solid], model: %s/nan_jacobian2.so, "
                   "slots: {a: A, b: B}}]\ntime: {end: 1}\n",
             fixdir);
    restore_case("/restore.yaml", 0, "interface-exchange", 1, "singular Newton matrix",
                 "the exchange of two slots failing on a singular Newton matrix");
    /* a constant-flux sink far beyond what the bulk holds: the commit's
     * bound check fails after Newton has solved every block */
    snprintf(text, sizeof text,
             SCENE "species: [{name: A, diffusivity: {gas: 1}, initial: 0.01, "
                   "allow_negative: false}]\n"
                   "interfaces: [{name: w, phases: [gas, solid], model: neumann, "
                   "slots: {species: A}, parameters: {q0: 50}}]\ntime: {end: 1}\n");
    restore_case("restore.yaml", 0, "interface-exchange", 1, "negative concentration",
                 "the exchange's commit failing its bound");
    /* surface diffusion fed a non-finite Gamma */
    snprintf(text, sizeof text,
             SCENE "species: [{name: A, diffusivity: {gas: 1}, initial: 1, "
                   "surface_diffusivity: 0.1, initial_surface: 0.5}]\n"
                   "interfaces: [{name: w, phases: [gas, solid], model: langmuir, "
                   "slots: {species: A}}]\ntime: {end: 1}\n");
    restore_case("restore.yaml", RESTORE_NAN_GAMMA, "surface-diffusion", 1, NULL,
                 "surface diffusion of a NaN Gamma");
}

int main(int argc, char **argv)
{
    /* conservation 5 x 2 x 2, plans 4 x 4, fast vs naive 5 x 3, threads 2, multirate 4, Jacobian
     * and restore-on-failure 4 + 5 (they need the fixtures); the plans' checks 5 + 3; the
     * coupled exchange's threads 2 */
    tap_plan(24 + 21 + 15 + 4 + 4 + 11 + 2 + (argc > 1 ? 9 : 0));
    conservation("noflux", "slots: {species: A}", 0);
    conservation("neumann", "slots: {species: A}, parameters: {q0: 0.01}", 0);
    conservation("robin", "slots: {species: A}, parameters: {K: 0.5, Ceq: 0.3}", 0);
    conservation("langmuir", "slots: {species: A}, parameters: {k1: 2.0, k2: 0.3}", 0);
    conservation("competitive_langmuir", "slots: {oxy: O, chr: R}", 1);
    plan_tests();
    plan_check_tests();
    multirate_tests();
    naive_tests();
    if (argc > 1) {
        jacobian_used(argv[1]);
        restore_tests(argv[1]);
    }
    return tap_done();
}
