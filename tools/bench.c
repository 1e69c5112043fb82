/* bench.c — tools/bench: particle-steps per second of each effect on a
 * 3D porous-like scene (128 x 128 x 64 = 1,048,576 particles, dx = 0.25,
 * overlapping-sphere structure, Langmuir with surface diffusion), one and
 * two OpenMP threads taken in turn, median of repeats; the *_naive twins (the surface
 * ones are pair loops over the whole band, so on a 32 x 32 x 32 cut of
 * the same structure, with the fast kernels beside them); the limit of a
 * bulk stencil sweep on this machine, measured in the same run (the probe:
 * a row-vectorised sweep of the same 92-entry stencil with uniform D over
 * the same lattice); the whole step over one multirate cycle; the cost of
 * an output after 4 and after 4,000 outputs; the memory of the state;
 * the exchange of each shipped Langmuir-type plugin against the same
 * chemistry written as a mechanism in the case file (one thread, the two
 * timed in turn); what denormal-range concentrations cost a step.
 *   build/tools/rdsph-bench [REPEATS] [--mechanisms | --denormals]
 *   (default 5; the options run that part alone) */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <rdsph/rdsph.h>

#include "io/output.h"

#include "case/case.h"
#include "integrate/sim.h"

static const char *scene =
    "dimension: 3\ndx: 0.25\ndomain: {min: [0, 0, 0], max: [32, 32, 16], boundaries: "
    "{z-: no-flux, z+: {fixed: {Cr: 1.0}}}}\nphases: [air, solid]\n"
    "geometry: [{shape: porous, generator: spheres, porosity: 0.5, feature_size: 3.0, seed: 2011, "
    "phase: solid}]\n"
    "species: [{name: Cr, diffusivity: {air: 1.0}, initial: 0.5, surface_diffusivity: 0.1, "
    "initial_surface: 0.2}]\n"
    "interfaces: [{name: surface, phases: [air, solid], model: langmuir, slots: {species: Cr}}]\n"
    "time: {end: 8, multirate: %s}\n";

static double rss_mib(void) /* resident set size, from /proc/self/status */
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    double kb = 0;
    while (f && fgets(line, sizeof line, f))
        if (sscanf(line, "VmRSS: %lf kB", &kb) == 1)
            break;
    if (f)
        fclose(f);
    return kb / 1024;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Apply the plan's effect named `name` (and, for bulk diffusion, the ghost
 * frame it reads) once; the full step when name is NULL. */
static void apply(rdsph_sim *s, const char *name, double dt)
{
    if (!name) {
        rdsph_sim_step(s, dt);
        return;
    }
    for (int i = 0; i < s->plan.n; i++) {
        rdsph_effect *e = &s->plan.e[i];
        int ghost = !strncmp(name, "bulk-diffusion", 14) && e->type == &rdsph_boundaries_type;
        if ((ghost || !strcmp(e->type->name, name)) && e->type->apply) {
            e->type->apply(e->state, &s->ctx, dt, &s->fail);
            if (!ghost)
                return;
        }
    }
}

/* The rates on one and on two threads, taken in turn (1, 2, 1, 2, ...)
 * so that a spell of load on the host falls on both: run(arg) is timed
 * reps times on each; rate = count / median seconds.  With side, side(sarg)
 * is timed right after each timing of run, on as many threads (the probe
 * alongside an effect: a host whose second core is busy elsewhere shows
 * in the probe's speed-up in the same seconds); its rates to srate.
 * Each timing starts with its team running, as an effect's does in a run
 * (the effects of a step follow one another): an empty parallel region
 * first, since a worker that slept through the one-thread timing before
 * takes 30-45 us to wake here with rdsph's short spin (GOMP_SPINCOUNT=1000;
 * 2.4 us for a team that just ran), 1.4 % of the averaging's two-thread
 * time on the bench scene. */
typedef void (*timed_fn)(void *arg);

static void team_start(void)
{
#pragma omp parallel
    {
#pragma omp barrier
    }
}

static void time_pairs(timed_fn run, void *arg, int reps, double count, double rate[2],
                       timed_fn side, void *sarg, double scount, double srate[2])
{
    double t[2][64], u[2][64];
    for (int r = 0; r <= reps; r++)
        for (int h = 0; h < 2; h++) {
            omp_set_num_threads(h + 1);
            team_start();
            double t0 = rdsph_wtime();
            run(arg);
            if (r > 0) /* the first of each warms up */
                t[h][r - 1] = rdsph_wtime() - t0;
            if (side) {
                t0 = rdsph_wtime();
                side(sarg);
                if (r > 0)
                    u[h][r - 1] = rdsph_wtime() - t0;
            }
        }
    for (int h = 0; h < 2; h++) {
        rate[h] = count / median(t[h], reps);
        if (side)
            srate[h] = scount / median(u[h], reps);
    }
}

static void time_pair(timed_fn run, void *arg, int reps, double count, double rate[2])
{
    time_pairs(run, arg, reps, count, rate, NULL, NULL, 0, NULL);
}

typedef struct one_effect {
    rdsph_sim *s;
    const char *name;
} one_effect;

static void run_effect(void *arg)
{
    one_effect *o = arg;
    apply(o->s, o->name, o->s->dt * 1e-3);
}

/* One row of the probe over the stencil's n entries. */
static void probe_row(int n, const long *off, const double *lap, const double *restrict c,
                      double *restrict acc, int nx)
{
    for (int x = 0; x < nx; x++)
        acc[x] = 0;
    for (int q = 0; q < n; q++) {
        const double *restrict cj = c + off[q];
        const double w = lap[q];
#pragma omp simd
        for (int x = 0; x < nx; x++)
            acc[x] += w * (c[x] - cj[x]);
    }
}

static void probe_sweep(const rdsph_lattice *L, const double *C, double *dC)
{
    const int nx = L->n[0], n = L->st.n;
    const long *off = L->st.off;
    const double *lap = L->st.lap;
#pragma omp parallel for collapse(2) schedule(static)
    for (int z = L->g[2]; z < L->g[2] + L->n[2]; z++)
        for (int y = L->g[1]; y < L->g[1] + L->n[1]; y++) {
            const size_t b = rdsph_lat_index(L, L->g[0], y, z);
            probe_row(n, off, lap, C + b, dC + b, nx);
        }
}

typedef struct probe_state {
    const rdsph_lattice *L;
    double *C, *dC;
} probe_state;

static void probe_run(void *arg)
{
    probe_state *p = arg;
    probe_sweep(p->L, p->C, p->dC);
    double *restrict C = p->C;
    const double *restrict dC = p->dC;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < p->L->np; i++)
        C[i] -= 1e-4 * dC[i];
}

/* The probe: dC_i = sum_q lap_q (C_i - C_j) over the lattice's stencil with
 * D uniform, swept row by row (stencil entry outer, x inner, vectorised),
 * then C -= 1e-4 dC; its state on L, or p->C NULL if out of memory. */
static probe_state probe_new(const rdsph_lattice *L)
{
    const size_t bytes = (sizeof(double) * L->np + 63) / 64 * 64;
    probe_state p = {L, aligned_alloc(64, bytes), aligned_alloc(64, bytes)};
    if (!p.C || !p.dC) {
        free(p.C), free(p.dC);
        p.C = p.dC = NULL;
        return p;
    }
    unsigned long long r = 88172645463325252ULL;
    for (size_t i = 0; i < L->np; i++) {
        r ^= r << 13, r ^= r >> 7, r ^= r << 17;
        p.C[i] = (double)(r >> 11) * 0x1.0p-53;
        p.dC[i] = 0;
    }
    return p;
}

/* One multirate cycle (s->multirate steps, every effect run at least once)
 * per timing: particle-steps per second of the whole step. */
static void cycle_run(void *arg)
{
    rdsph_sim *s = arg;
    for (int n = 0; n < s->multirate; n++)
        rdsph_sim_step(s, s->dt * 1e-3);
}

/* A sweep over 16 MB of other memory, as a run's steps between two
 * outputs leave the caches. */
static void sweep_caches(void)
{
    static unsigned char *junk;
    const size_t n = (size_t)16 << 20;
    if (!junk)
        junk = calloc(n, 1);
    for (size_t i = 0; junk && i < n; i += 64)
        junk[i]++;
}

/* An output file and its XDMF companion, removed. */
static void remove_output(const char *path)
{
    char xmf[64];
    snprintf(xmf, sizeof xmf, "%.*s.xmf", (int)strlen(path), path);
    remove(path), remove(xmf);
}

/* One output of s into o, after a sweep of the caches if cold, timed
 * (seconds), or -1 on an error (printed). */
static double timed_output(rdsph_output *o, rdsph_sim *s, int cold)
{
    rdsph_err err;
    if (cold)
        sweep_caches();
    const double t0 = rdsph_wtime();
    if (rdsph_output_write(o, s, &err)) {
        rdsph_err_print(&err);
        return -1;
    }
    return rdsph_wtime() - t0;
}

/* nf files of four outputs of s, one after the other: the first output
 * of each to first[], outputs 2-4 to next[] (3 nf); 0 on success. */
static int files_of_four(rdsph_sim *s, int nf, double *first, double *next)
{
    for (int r = 0; r < nf; r++) {
        char path[] = "/tmp/rdsph-bench-four.XXXXXX";
        const int fd = mkstemp(path);
        if (fd < 0)
            return -1;
        close(fd);
        rdsph_output f;
        rdsph_err err;
        int rc = rdsph_output_open(&f, path, s, &err);
        const int opened = rc == 0;
        if (rc)
            rdsph_err_print(&err);
        for (int k = 0; !rc && k < 4; k++) {
            s->st.t = k;
            const double dt = timed_output(&f, s, 1);
            rc = dt < 0;
            if (k == 0)
                first[r] = dt;
            else
                next[3 * r + k - 1] = dt;
        }
        if (opened)
            rdsph_output_close(&f);
        remove_output(path);
        if (rc)
            return -1;
    }
    return 0;
}

/* Seconds per output (fields and XDMF) of a tiny 2D scene, each output
 * timed alone after a sweep of the caches (medians: a spell of load on the
 * host moves a mean of a few, not a median): in one file of n outputs,
 * over its outputs 1-64 (*first) and its last 64 (*last); and in files of
 * four outputs, 32 written before the long file and 32 after it (so that
 * the host's drift falls on both alike), the first output of each (*four1:
 * it writes the positions too) and the next three (*four). */
static void output_cost(int n, double *first, double *last, double *four, double *four1)
{
    rdsph_case c;
    rdsph_sim s;
    rdsph_err err;
    *first = *last = *four = *four1 = 0;
    const char *tiny =
        "dimension: 2\ndx: 0.1\ndomain: {min: [0, 0], max: [2, 2]}\nphases: [gas, solid]\n"
        "geometry: [{shape: disk, center: [1, 1], radius: 0.5, phase: solid}]\n"
        "species: [{name: A, diffusivity: {gas: 1}, initial: 1}]\n"
        "interfaces: [{name: w, phases: [gas, solid], model: langmuir, "
        "slots: {species: A}}]\ntime: {end: 1}\n";
    if (rdsph_case_load(&c, "tiny.yaml", tiny, NULL, 0, &err) || rdsph_sim_init(&s, &c, 0, &err)) {
        rdsph_err_print(&err);
        return;
    }
    double early[64], late[64], f1[64], f3[192];
    int ok = files_of_four(&s, 32, f1, f3) == 0;
    char path[] = "/tmp/rdsph-bench-out.XXXXXX";
    int fd = ok ? mkstemp(path) : -1;
    if (fd >= 0)
        close(fd);
    rdsph_output o;
    if (fd >= 0 && rdsph_output_open(&o, path, &s, &err) == 0) {
        for (int k = 0; ok && k < n; k++) {
            s.st.t = k;
            const int timed = (k >= 1 && k <= 64) || k >= n - 64;
            const double dt = timed_output(&o, &s, timed);
            ok = dt >= 0;
            if (k >= 1 && k <= 64)
                early[k - 1] = dt;
            else if (k >= n - 64)
                late[k - (n - 64)] = dt;
        }
        rdsph_output_close(&o);
    } else
        ok = 0;
    ok = ok && files_of_four(&s, 32, f1 + 32, f3 + 96) == 0;
    if (ok)
        *first = median(early, 64), *last = median(late, 64), *four1 = median(f1, 64),
        *four = median(f3, 192);
    if (fd >= 0)
        remove_output(path);
    rdsph_sim_fini(&s);
    rdsph_case_fini(&c);
}

static int load(rdsph_case *c, rdsph_sim *s, const char *text, int flags)
{
    rdsph_err err;
    if (rdsph_case_load(c, "bench.yaml", text, NULL, 0, &err) ||
        rdsph_sim_init(s, c, flags, &err)) {
        rdsph_err_print(&err);
        return -1;
    }
    return 0;
}

/* The bench scene's structure with other species and interface. */
static const char *mech_scene =
    "dimension: 3\ndx: 0.25\ndomain: {min: [0, 0, 0], max: [32, 32, 16], boundaries: "
    "{z-: no-flux, z+: {fixed: {%s}}}}\nphases: [air, solid]\n"
    "geometry: [{shape: porous, generator: spheres, porosity: 0.5, feature_size: 3.0, seed: 2011, "
    "phase: solid}]\nspecies: [%s]\ninterfaces: [{name: surface, phases: [air, solid], %s}]\n"
    "time: {end: 8, multirate: false}\n";

/* The exchange of a plugin and of its mechanism, timed in turn on one
 * thread: the mechanism's rate over the plugin's. */
static void mechanisms(int reps)
{
    static const char *const sp1 = "{name: Cr, diffusivity: {air: 1.0}, initial: 0.5, "
                                   "initial_surface: 0.2}";
    static const char *const sp2 = "{name: oxy, diffusivity: {air: 1.0}, initial: 0.5, "
                                   "initial_surface: 0.1}, {name: chr, diffusivity: {air: 1.0}, "
                                   "initial: 0.5, initial_surface: 0.1}";
    static const char *const sp3 = "{name: a, diffusivity: {air: 1.0}, initial: 0.5, "
                                   "initial_surface: 0.1}, {name: b, diffusivity: {air: 1.0}, "
                                   "initial: 0.5, initial_surface: 0.1}, {name: p, diffusivity: "
                                   "{air: 1.0}, initial: 0.0}";
    static const struct {
        const char *name, *fixed, *species, *plugin, *mech;
    } v[] = {
        {"langmuir", "Cr: 1.0", sp1, "model: langmuir, slots: {species: Cr}",
         "mechanism: {site_density: 1.0, reactions: [{equation: 'Cr + (s) <=> Cr(s)', rate: {k: "
         "1.0}, reverse: {k: 0.2}}]}"},
        {"competitive_langmuir", "oxy: 1.0, chr: 1.0", sp2,
         "model: competitive_langmuir, slots: {oxy: oxy, chr: chr}",
         "mechanism: {site_density: 1.0, reactions: [{equation: 'oxy + (s) => oxy(s)', rate: {k: "
         "1}, orders: {(s): 2}}, {equation: 'oxy(s) => oxy + (s)', rate: {k: 1}, orders: "
         "{oxy(s): 2}}, {equation: 'chr + (s) => chr(s)', rate: {k: 1}, orders: {(s): 3}}, "
         "{equation: 'chr(s) => chr + (s)', rate: {k: 1}, orders: {chr(s): 3}}]}"},
        {"langmuir_hinshelwood", "a: 1.0, b: 1.0", sp3,
         "model: langmuir_hinshelwood, slots: {a: a, b: b, p: p}",
         "mechanism: {site_density: 1.0, species: [a, b, {name: p, composition: {a: 1, b: 1}}], "
         "reactions: [{equation: 'a + (s) <=> a(s)', rate: {k: 1.0}, reverse: {k: 0.1}}, "
         "{equation: 'b + (s) <=> b(s)', rate: {k: 1.0}, reverse: {k: 0.1}}, {equation: 'a(s) + "
         "b(s) => p + 2 (s)', rate: {k: 5.0}}]}"}};
    printf("# mechanisms: the interface exchange of each plugin and of the same chemistry written "
           "as a mechanism, one thread, timed in turn, median of %d\n",
           reps);
    printf("model,plugin_particle_steps_per_s,mechanism_particle_steps_per_s,"
           "mechanism_over_plugin_time\n");
    omp_set_num_threads(1);
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) {
        char tp[4096], tm[4096];
        snprintf(tp, sizeof tp, mech_scene, v[k].fixed, v[k].species, v[k].plugin);
        snprintf(tm, sizeof tm, mech_scene, v[k].fixed, v[k].species, v[k].mech);
        rdsph_case cp, cm;
        rdsph_sim sp, sm;
        if (load(&cp, &sp, tp, 0))
            return;
        if (load(&cm, &sm, tm, 0)) {
            rdsph_sim_fini(&sp), rdsph_case_fini(&cp);
            return;
        }
        one_effect op = {&sp, "interface-exchange"}, om = {&sm, "interface-exchange"};
        double tpl[64], tme[64];
        for (int r = 0; r <= reps; r++) {
            double t0 = rdsph_wtime();
            run_effect(&op);
            const double t1 = rdsph_wtime();
            run_effect(&om);
            const double t2 = rdsph_wtime();
            if (r > 0)
                tpl[r - 1] = t1 - t0, tme[r - 1] = t2 - t1;
        }
        const double nb = (double)sp.sc.band[0]->nbi;
        const double a = nb / median(tpl, reps), b = nb / median(tme, reps);
        printf("%s,%.4g,%.4g,%.3f\n", v[k].name, a, b, a / b);
        fflush(stdout);
        rdsph_sim_fini(&sp), rdsph_sim_fini(&sm);
        rdsph_case_fini(&cp), rdsph_case_fini(&cm);
    }
}

/* What concentrations in the denormal range cost a step: a 2D Langmuir
 * box at C = exp(-20 x) and at 1e-300 times that, stepped in turn, the
 * fastest of 9 rounds of 40 steps each (was a timed test). */
static void denormals(void)
{
    static const char *const init[2] = {"\"exp(-20*x)\"", "\"1e-300*exp(-20*x)\""};
    rdsph_case c[2];
    rdsph_sim s[2];
    for (int q = 0; q < 2; q++) {
        char text[1024];
        snprintf(text, sizeof text,
                 "dimension: 2\ndx: 0.02\ndomain: {min: [0, 0], max: [2, 1]}\nphases: [gas, "
                 "solid]\ngeometry: [{shape: disk, center: [1, 0.5], radius: 0.3, phase: solid}]\n"
                 "species: [{name: A, diffusivity: {gas: 1}, initial: %s}]\ninterfaces: [{name: w, "
                 "phases: [gas, solid], model: langmuir, slots: {species: A}}]\ntime: {end: 1}\n",
                 init[q]);
        if (load(&c[q], &s[q], text, 0)) {
            if (q)
                rdsph_sim_fini(&s[0]), rdsph_case_fini(&c[0]);
            return;
        }
    }
    double best[2] = {HUGE_VAL, HUGE_VAL};
    for (int r = 0; r < 9; r++)
        for (int q = 0; q < 2; q++) {
            const double t0 = rdsph_wtime();
            for (int k = 0; k < 40; k++)
                rdsph_sim_step(&s[q], s[q].dt);
            best[q] = fmin(best[q], (rdsph_wtime() - t0) / 40);
        }
    printf("# denormal-range concentrations (1e-300 x): a step takes %.2fx the unit-scale one "
           "(%.3g s against %.3g s, fastest of 9 rounds of 40 steps)\n",
           best[1] / best[0], best[1], best[0]);
    for (int q = 0; q < 2; q++)
        rdsph_sim_fini(&s[q]), rdsph_case_fini(&c[q]);
}

/* the CPU's model name from /proc/cpuinfo, or "unknown" */
static void cpu_model(char *model, size_t len)
{
    FILE *cpu = fopen("/proc/cpuinfo", "r");
    snprintf(model, len, "unknown");
    if (!cpu)
        return;
    char line[512];
    while (fgets(line, sizeof line, cpu))
        if (!strncmp(line, "model name", 10)) {
            char *p = strchr(line, ':');
            snprintf(model, len, "%s", p ? p + 2 : line);
            model[strcspn(model, "\n")] = 0;
            break;
        }
    fclose(cpu);
}

/* the kernels' summary lines: one and two threads (one, two; the probe's
 * speed-up alongside each in ps), the whole step (full, fside alongside)
 * and the probe alone (pr) */
static void print_rates(const double *one, const double *two, const double *ps, const double *full,
                        const double *fside, const double *pr, int multirate)
{
    const double full1 = full[0], full2 = full[1], pr1 = pr[0], pr2 = pr[1];
    printf("# bulk diffusion, one core: %.3g particle-steps/s = %.2f x the probe (%.3g); naive "
           "pair loop %.3g: %.0fx\n",
           one[0], one[0] / pr1, pr1, one[1], one[0] / one[1]);
    printf("# surface diffusion %.3g, averaging %.3g, exchange %.3g interface particle-steps/s on "
           "one core; fast/naive on the cut: %.0fx, %.0fx\n",
           one[2], one[5], one[8], one[3] / one[4], one[6] / one[7]);
    printf("# whole step over one multirate cycle (%d steps, surface diffusion once, Heun): %.3g "
           "particle-steps/s on one core, %.3g on two\n",
           multirate, full1, full2);
    printf("# speed-up 1 -> 2 threads: bulk %.2fx, surface diffusion %.2fx, averaging %.2fx, "
           "exchange %.2fx, full step %.2fx, probe %.2fx\n",
           two[0] / one[0], two[2] / one[2], two[5] / one[5], two[8] / one[8], full2 / full1,
           pr2 / pr1);
    /* the probe scales about 2x on an idle 2-core machine (it reads its
     * lattice from each core's own cache): below 1.85x alongside an
     * effect, the host gave the second thread less than a core */
    const double fps = fside[1] / fside[0];
    const double lo = fmin(fmin(fmin(ps[0], ps[2]), fmin(ps[5], ps[8])), fps);
    printf("# the probe alongside each (its speed-up in the same seconds): bulk %.2fx, surface "
           "diffusion %.2fx, averaging %.2fx, exchange %.2fx, full step %.2fx%s\n",
           ps[0], ps[2], ps[5], ps[8], fps,
           lo < 1.85 ? " -- below 1.85x: the host's second core was not idle for this run's "
                       "two-thread figures"
                     : "");
}

int main(int argc, char **argv)
{
    rdsph_malloc_setup(); /* as the rdsph command runs */
    int reps = argc > 1 ? atoi(argv[1]) : 5;
    if (reps < 1 || reps > 60)
        reps = 5;
    if (argc > 2 && !strcmp(argv[2], "--mechanisms")) {
        mechanisms(reps);
        return 0;
    }
    if (argc > 2 && !strcmp(argv[2], "--denormals")) {
        denormals();
        return 0;
    }
    rdsph_case c, cs, csn, cb;
    rdsph_sim s, ss, ssn, sb;
    const double rss0 = rss_mib();
    /* the effects one by one single rate (surface diffusion a forward-Euler
     * step, as every step runs it); the whole step with multirate */
    char single[2048], multi[2048];
    snprintf(single, sizeof single, scene, "false");
    snprintf(multi, sizeof multi, scene, "true");
    if (load(&c, &s, single, 0))
        return 1;
    const double rss1 = rss_mib(); /* one simulation; the others come after */
    rdsph_case cm;
    rdsph_sim sm;
    if (load(&cm, &sm, multi, 0))
        return 1;
    /* the small cut for the naive surface twins, and the bulk naive twin */
    char small[2048];
    snprintf(small, sizeof small, "%s", single);
    char *d = strstr(small, "max: [32, 32, 16]");
    if (d)
        memcpy(d, "max: [ 8,  8,  8]", 17);
    if (load(&cs, &ss, small, 0) || load(&csn, &ssn, small, RDSPH_SIM_NAIVE) ||
        load(&cb, &sb, single, RDSPH_SIM_NAIVE))
        return 1;
    const size_t np = s.sc.L.nint, nb = s.sc.band[0]->nbi, nbs = ss.sc.band[0]->nbi;
    char model[256];
    cpu_model(model, sizeof model);
    printf(
        "# rdsph-bench: %zu particles (%zu in the band); naive surface twins on the %zu-particle "
        "cut (%zu in the band); median of %d repeats\n",
        np, nb, ss.sc.L.nint, nbs, reps);
    printf("# machine: %s, %d logical CPUs\n", model, omp_get_num_procs());
    printf("effect,threads,particle_steps_per_s,scene\n");
    struct {
        const char *name, *effect;
        rdsph_sim *sim;
        size_t count;
        int reps;
    } e[] = {{"bulk-diffusion", "bulk-diffusion", &s, np, reps},
             {"bulk-diffusion_naive", "bulk-diffusion-naive", &sb, np, 1},
             {"surface-diffusion", "surface-diffusion", &s, nb, reps},
             {"surface-diffusion(cut)", "surface-diffusion", &ss, nbs, reps},
             {"surface-diffusion_naive(cut)", "surface-diffusion-naive", &ssn, nbs, 1},
             {"surface-average", "surface-average", &s, nb, reps},
             {"surface-average(cut)", "surface-average", &ss, nbs, reps},
             {"surface-average_naive(cut)", "surface-average-naive", &ssn, nbs, 1},
             {"interface-exchange", "interface-exchange", &s, nb, reps}};
    const int ne = (int)(sizeof e / sizeof e[0]);
    /* the probe, timed alongside each fast effect of the bench scene and the
     * whole step (ps: its speed-up in the same seconds) */
    probe_state pst = probe_new(&s.sc.L);
    if (!pst.C) {
        fprintf(stderr, "rdsph-bench: out of memory for the probe\n");
        return 1;
    }
    double one[16] = {0}, two[16] = {0}, ps[16] = {0};
    for (int k = 0; k < ne; k++) {
        one_effect o = {e[k].sim, e[k].effect};
        double rate[2], side[2] = {0, 0};
        const int with = e[k].sim == &s;
        time_pairs(run_effect, &o, e[k].reps, (double)e[k].count, rate, with ? probe_run : NULL,
                   &pst, (double)s.sc.L.nint, side);
        one[k] = rate[0], two[k] = rate[1], ps[k] = with ? side[1] / side[0] : 0;
        const char *where = e[k].sim == &s || e[k].sim == &sb ? "bench" : "cut";
        printf("%s,1,%.4g,%s\n%s,2,%.4g,%s\n", e[k].name, one[k], where, e[k].name, two[k], where);
        fflush(stdout);
    }
    double full[2], pr[2], fside[2];
    time_pairs(cycle_run, &sm, reps, (double)sm.sc.L.nint * sm.multirate, full, probe_run, &pst,
               (double)s.sc.L.nint, fside);
    const double full1 = full[0], full2 = full[1];
    printf("full-step,1,%.4g,bench\nfull-step,2,%.4g,bench\n", full1, full2);
    time_pair(probe_run, &pst, reps, (double)s.sc.L.nint, pr);
    free(pst.C), free(pst.dC);
    const double pr1 = pr[0], pr2 = pr[1];
    printf("probe,1,%.4g,bench\nprobe,2,%.4g,bench\n", pr1, pr2);
    print_rates(one, two, ps, full, fside, pr, sm.multirate);
    omp_set_num_threads(1);
    double first, last, four, four1;
    output_cost(4000, &first, &last, &four, &four1);
    const double run4 = (four1 + 3 * four) / 4; /* an output of a run of four, the first included */
    printf(
        "# output cost (fields and XDMF, 400 particles; each output after a sweep of the caches; "
        "medians): %.3g ms per output over outputs 1-64 of 4,000, %.3g ms over outputs "
        "3936-3999; in files of four written before and after it, %.3g ms the first (it writes "
        "the positions too) and %.3g ms the next three: %.3g ms an output of a run of four, the "
        "4,000th output %.2fx that (%.2fx the next three)\n",
        1e3 * first, 1e3 * last, 1e3 * four1, 1e3 * four, 1e3 * run4, last / run4, last / four);
    printf("# memory: resident %.1f MiB after set-up of the bench scene (%.1f MiB before); "
           "state estimate %.1f MiB\n",
           rss1, rss0, rdsph_sim_memory(&c, &s) / 1048576.0);
    rdsph_sim_fini(&s), rdsph_sim_fini(&ss), rdsph_sim_fini(&ssn), rdsph_sim_fini(&sb);
    rdsph_sim_fini(&sm);
    rdsph_case_fini(&c), rdsph_case_fini(&cs), rdsph_case_fini(&csn), rdsph_case_fini(&cb);
    rdsph_case_fini(&cm);
    mechanisms(reps);
    denormals();
    return 0;
}
