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
            worst = fmax(worst, rc_mass_drift(&s, sp));
        tap_ok(
            ok && worst <= 1e-12,
            "%s, surface diffusion %s: bulk + surface mass drift %.2e over 10000 steps (<= 1e-12)",
            model, sd ? "on" : "off", worst);
        tap_ok(s.ops[RDSPH_OP_SURFACE_DIFFUSION] == (sd ? 10000 : 0),
               "%s: surface diffusion ran %ld times", model, s.ops[RDSPH_OP_SURFACE_DIFFUSION]);
        rc_free(&c, &s);
    }
}

static int run_scene(const char *txt, int steps, rdsph_case *c, rdsph_sim *s)
{
    if (rc_load(c, s, "scene.yaml", txt, NULL, 0))
        return -1;
    for (int n = 0; n < steps; n++)
        if (rdsph_sim_step(s, s->dt))
            return -1;
    return 0;
}

static void plan_tests(void)
{
    rdsph_case c;
    rdsph_sim s;
    /* (a) bulk only: no band, no surface arrays */
    snprintf(text, sizeof text,
             SCENE "species: [{name: A, diffusivity: {gas: 1}, initial: 1}]\n"
                   "time: {end: 1}\n");
    if (run_scene(text, 10, &c, &s) == 0) {
        tap_ok(s.ops[RDSPH_OP_BULK_DIFFUSION] == 10 && s.ops[RDSPH_OP_INTERFACE_BAND] == 0 &&
                   s.ops[RDSPH_OP_EXCHANGE] == 0 && s.ops[RDSPH_OP_SURFACE_AVERAGE] == 0,
               "bulk-only scene: bulk diffusion ran 10 times; no band, exchange or averaging");
        tap_ok(!s.has_band[0] && s.band[0].m[0] == NULL && s.band[0].map == NULL,
               "bulk-only scene: no surface arrays allocated");
    }
    rc_free(&c, &s);
    /* (b) Langmuir, no surface diffusion: band and exchange, no normals or gradients */
    snprintf(text, sizeof text,
             SCENE
             "species: [{name: A, diffusivity: {gas: 1}, initial: 1}]\n"
             "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}}]\n"
             "time: {end: 1, surface_diffusion: tangential}\n");
    if (run_scene(text, 10, &c, &s) == 0) {
        tap_ok(s.ops[RDSPH_OP_EXCHANGE] == 10 && s.ops[RDSPH_OP_SURFACE_DIFFUSION] == 0 &&
                   s.ops[RDSPH_OP_NORMALS] == 0 && s.ops[RDSPH_OP_INTERFACE_BAND] == 1,
               "Langmuir without D_s: band built once, exchange 10 times, no surface diffusion, "
               "no normals");
        tap_ok(s.band[0].m[0] && !s.band[0].grad && !s.band[0].nrm,
               "Langmuir without D_s: surface mass exists, no gradient or normal arrays");
        tap_ok(s.band[0].onesided == 2.0, "insoluble solid: the band is one-sided");
    }
    rc_free(&c, &s);
    /* (c) surface diffusion, tangential form: normals computed once */
    snprintf(text, sizeof text,
             SCENE
             "species: [{name: A, diffusivity: {gas: 1}, initial: 1, "
             "surface_diffusivity: 0.1}]\n"
             "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}}]\n"
             "time: {end: 1, surface_diffusion: tangential}\n");
    if (run_scene(text, 10, &c, &s) == 0)
        tap_ok(s.ops[RDSPH_OP_SURFACE_DIFFUSION] == 10 && s.ops[RDSPH_OP_NORMALS] == 1 &&
                   s.band[0].nrm && s.band[0].grad,
               "tangential surface diffusion: ran 10 times, normals computed once");
    rc_free(&c, &s);
    /* (d) diffuse form: no normals; species immobile in the bulk: no bulk diffusion */
    snprintf(text, sizeof text,
             SCENE
             "species: [{name: A, diffusivity: {gas: 0, solid: 0}, "
             "initial: 1, surface_diffusivity: 0.1}]\n"
             "interfaces: [{name: w, phases: [gas, solid], model: noflux, slots: {species: A}}]\n"
             "time: {end: 1}\n");
    if (run_scene(text, 10, &c, &s) == 0)
        tap_ok(s.ops[RDSPH_OP_BULK_DIFFUSION] == 0 && s.ops[RDSPH_OP_NORMALS] == 0 &&
                   !s.band[0].nrm && s.band[0].onesided == 1.0 &&
                   s.ops[RDSPH_OP_SURFACE_DIFFUSION] == 10,
               "surface diffusion only: no bulk diffusion, no normals, two-sided band");
    rc_free(&c, &s);
}

static const char *mixed = SCENE
    "species:\n"
    "  - {name: A, diffusivity: {gas: 1.0, solid: 0.1}, initial: {gas: 0.2, regions: [{region: "
    "{shape: box, min: [0, 0], max: [0.7, 2]}, value: 1.0}]}, surface_diffusivity: 0.02}\n"
    "interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}}]\n"
    "domain: {min: [0, 0], max: [2, 2], boundaries: {x-: no-flux, y+: {fixed: {A: 0.5}}}}\n"
    "time: {end: 1}\n";

static void naive_tests(void)
{
    rdsph_case c1, c2;
    rdsph_sim s1, s2;
    /* the scene text repeats 'domain': the later one is an override */
    const char *sets[] = {
        "domain={min: [0, 0], max: [2, 2], boundaries: {x-: no-flux, y+: {fixed: {A: 0.5}}}}"};
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", mixed);
    char *d = strstr(buf, "domain: {min: [0, 0], max: [2, 2], boundaries");
    if (d)
        *d = 0, strcat(buf, "time: {end: 1}\n");
    if (rc_load(&c1, &s1, "mixed.yaml", buf, sets, 1) ||
        rc_load(&c2, &s2, "mixed.yaml", buf, sets, 1)) {
        tap_ok(0, "mixed scene loads");
        return;
    }
    s2.use_naive = 1;
    for (int n = 0; n < 50; n++) {
        rdsph_sim_step(&s1, s1.dt);
        rdsph_sim_step(&s2, s1.dt);
    }
    double dc = 0, dg = 0, scale = 0;
    for (size_t i = 0; i < s1.L.np; i++)
        if (rdsph_lat_interior(&s1.L, i)) {
            dc = fmax(dc, fabs(s1.C[0][i] - s2.C[0][i]));
            scale = fmax(scale, fabs(s1.C[0][i]));
        }
    for (size_t e = 0; e < s1.band[0].nbi; e++)
        dg = fmax(dg, fabs(s1.band[0].G[0][e] - s2.band[0].G[0][e]));
    tap_ok(s1.ngen[0] > 0 && dc <= 1e-12 * scale,
           "bulk diffusion fast path vs naive pair loop (mixed D, no-flux and fixed faces, %zu "
           "general-path particles): max |dC| %.2e after 50 steps",
           s1.ngen[0], dc);
    tap_ok(dg <= 1e-12,
           "surface diffusion (eqs. 8-10) and averaging (eq. 11), fast vs naive "
           "pair loops, with the exchange: max |dGamma| %.2e after 50 steps",
           dg);
    rc_free(&c1, &s1);
    rc_free(&c2, &s2);

    /* thread-count independence, bitwise */
    rdsph_sim t[2];
    rdsph_case tc[2];
    for (int k = 0; k < 2; k++) {
        omp_set_num_threads(k + 1);
        if (rc_load(&tc[k], &t[k], "mixed.yaml", buf, sets, 1))
            return;
        for (int n = 0; n < 200; n++)
            rdsph_sim_step(&t[k], t[k].dt);
    }
    int same = memcmp(t[0].C[0], t[1].C[0], sizeof(double) * t[0].L.np) == 0 &&
               memcmp(t[0].band[0].m[0], t[1].band[0].m[0], sizeof(double) * t[0].band[0].nb) == 0;
    tap_ok(same, "1 and 2 OpenMP threads give bitwise equal C and surface mass after 200 steps");
    for (int k = 0; k < 2; k++)
        rc_free(&tc[k], &t[k]);
    omp_set_num_threads(2);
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
        iters[k] = s.newton_iters_max;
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

int main(int argc, char **argv)
{
    conservation("noflux", "slots: {species: A}", 0);
    conservation("neumann", "slots: {species: A}, parameters: {q0: 0.01}", 0);
    conservation("robin", "slots: {species: A}, parameters: {K: 0.5, Ceq: 0.3}", 0);
    conservation("langmuir", "slots: {species: A}, parameters: {k1: 2.0, k2: 0.3}", 0);
    conservation("competitive_langmuir", "slots: {oxy: O, chr: R}", 1);
    plan_tests();
    naive_tests();
    if (argc > 1)
        jacobian_used(argv[1]);
    return tap_done();
}
