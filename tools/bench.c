/* bench.c — tools/bench: particle-steps per second of each effect on a
 * 3D porous-like scene (128 x 128 x 64 = 1,048,576 particles, dx = 0.25,
 * overlapping-sphere structure, Langmuir with surface diffusion), fast
 * kernels against their *_naive twins in the same run, one and two OpenMP
 * threads, median of repeats; and the memory of the state per particle.
 *   build/tools/rdsph-bench [REPEATS]        (default 5) */
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
    "time: {end: 8}\n";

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

static double time_it(rdsph_sim *s, const char *name, int reps, int threads, size_t count)
{
    omp_set_num_threads(threads);
    double t[64];
    apply(s, name, s->dt * 1e-3); /* warm-up */
    for (int r = 0; r < reps; r++) {
        double t0 = rdsph_wtime();
        apply(s, name, s->dt * 1e-3);
        t[r] = rdsph_wtime() - t0;
    }
    return (double)count / median(t, reps);
}

int main(int argc, char **argv)
{
    int reps = argc > 1 ? atoi(argv[1]) : 5;
    if (reps < 1 || reps > 64)
        reps = 5;
    rdsph_case c;
    rdsph_sim s, sn;
    rdsph_err err;
    const double rss0 = rss_mib();
    if (rdsph_case_load(&c, "bench.yaml", scene, NULL, 0, &err) ||
        rdsph_sim_init(&s, &c, 0, &err)) {
        rdsph_err_print(&err);
        return 1;
    }
    const double rss1 = rss_mib(); /* one simulation; the naive twin's comes after */
    if (rdsph_sim_init(&sn, &c, RDSPH_SIM_NAIVE, &err)) {
        rdsph_err_print(&err);
        return 1;
    }
    const size_t np = s.sc.L.nint, nb = s.sc.band[0]->nbi;
    FILE *cpu = fopen("/proc/cpuinfo", "r");
    char model[256] = "unknown";
    if (cpu) {
        char line[512];
        while (fgets(line, sizeof line, cpu))
            if (!strncmp(line, "model name", 10)) {
                char *p = strchr(line, ':');
                snprintf(model, sizeof model, "%s", p ? p + 2 : line);
                model[strcspn(model, "\n")] = 0;
                break;
            }
        fclose(cpu);
    }
    printf("# rdsph-bench: %zu particles (%zu in the band), median of %d repeats\n", np, nb, reps);
    printf("# machine: %s, %d logical CPUs\n", model, omp_get_num_procs());
    printf("effect,threads,particle_steps_per_s\n");
    struct {
        const char *name, *effect;
        size_t count;
        int naive;
    } e[] = {{"bulk-diffusion", "bulk-diffusion", np, 0},
             {"bulk-diffusion_naive", "bulk-diffusion-naive", np, 1},
             {"surface-diffusion", "surface-diffusion", nb, 0},
             {"surface-average", "surface-average", nb, 0},
             {"interface-exchange", "interface-exchange", nb, 0},
             {"full-step", NULL, np, 0}};
    double one[8] = {0}, two[8] = {0};
    for (int k = 0; k < 6; k++) {
        int r = e[k].naive ? 1 : reps;
        rdsph_sim *sk = e[k].naive ? &sn : &s;
        one[k] = time_it(sk, e[k].effect, r, 1, e[k].count);
        two[k] = time_it(sk, e[k].effect, r, 2, e[k].count);
        printf("%s,1,%.4g\n%s,2,%.4g\n", e[k].name, one[k], e[k].name, two[k]);
        fflush(stdout);
    }
    printf("# bulk diffusion, one core: %.3g particle-steps/s (naive pair loop %.3g: %.0fx)\n",
           one[0], one[1], one[0] / one[1]);
    printf("# speed-up 1 -> 2 threads: bulk %.2fx, surface diffusion %.2fx, averaging %.2fx, "
           "exchange %.2fx, full step %.2fx\n",
           two[0] / one[0], two[2] / one[2], two[3] / one[3], two[4] / one[4], two[5] / one[5]);
    /* the state's arrays: per mobile species C, D, held, W and the rates over
     * the lattice with ghosts; per interface particle the band (index,
     * mirror source and flips, area, m and G per slot), the exchange's
     * increments and restore copies, the surface-diffusion scratch, and its
     * share of the particle-to-band map */
    double per_bulk = (double)s.sc.L.np * 33 / (double)np;
    const int ns = rdsph_scene_slots(&s.sc, 0);
    double band = (double)s.sc.L.np * 4 +
                  (double)s.sc.band[0]->nb * (8 + 8 + 1 + 8 + 16.0 * ns + 8.0 * ns + 32 + 8.0 * ns);
    printf("# memory: resident %.1f MiB after set-up (%.1f MiB before); the species' bulk fields "
           "%.1f bytes per particle (C, D, held, W, rates with the ghost frame), the band %.1f "
           "bytes per interface particle\n",
           rss1, rss0, per_bulk, band / (double)nb);
    printf("# state estimate: %.1f MiB\n", rdsph_sim_memory(&c, &s) / 1048576.0);
    rdsph_sim_fini(&s);
    rdsph_sim_fini(&sn);
    rdsph_case_fini(&c);
    return 0;
}
