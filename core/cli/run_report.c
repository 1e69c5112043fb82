/* run_report.c — the closing lines of `rdsph run`: positivity, where the
 * time went, the peak memory, the ranks' shares (run.c prints the rest). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../case/case.h"
#include "../integrate/sim.h"
#include "cli.h"

/* Round-off below zero set to zero (C: booked, the balance takes it off;
 * Gamma: the eq. (11) value the model reads), and the surface masses
 * surface diffusion left below zero, refilled from their neighbours. */
void rdsph_run_positivity_report(const rdsph_sim *s)
{
    const rdsph_case *c = s->c;
    for (int sp = 0; sp < c->nsp; sp++) {
        const double n = s->ledger[RDSPH_LEDGER_NCLIP(sp)];
        if (n > 0)
            printf("  positivity: %s below zero by round-off at %.0f particle-steps, set to zero "
                   "(floor %.3g; %.3g of mass added, booked as clipped:%s)\n",
                   c->sp[sp].name, n, s->sc.cmin[sp], s->ledger[RDSPH_LEDGER_CLIP(sp)],
                   c->sp[sp].name);
    }
    if (s->ctx.g_zeroed)
        printf("  positivity: Gamma below zero by round-off at %ld particle-steps, set to zero\n",
               s->ctx.g_zeroed);
    if (s->ctx.g_below) {
        double x[3] = {0, 0, 0};
        rdsph_lat_pos(&s->sc.L, (size_t)s->ctx.g_worst_i, x);
        const int k = s->ctx.g_worst_k;
        printf("  positivity: Gamma below its floor at %ld particle-steps (the surface operator's "
               "undershoot ahead of a front; time.surface_positivity: refill keeps it >= 0, "
               "docs/method.md); lowest %.3g (%.2g of its scale) of %s on '%s' at x = (%g, %g, "
               "%g), t = %g\n",
               s->ctx.g_below, s->ctx.g_worst, s->ctx.g_worst_rel,
               c->sp[c->ifc[k].slot_species[s->ctx.g_worst_a]].name, c->ifc[k].name, x[0], x[1],
               c->dim == 3 ? x[2] : 0.0, s->ctx.g_worst_t);
    }
    if (s->ctx.g_filled) {
        double all = 0; /* the surface mass at the end (collective, as the summary's) */
        for (int sp = 0; sp < c->nsp; sp++) {
            double bulk, surf;
            rdsph_sim_mass(s, sp, &bulk, &surf, NULL);
            all += surf;
        }
        printf("  positivity: surface diffusion left m below zero at %ld particle-steps (its "
               "undershoot at the band's fringes); each refilled from its band neighbours, "
               "%.3g of mass moved (%.2g of the surface mass; docs/method.md)\n",
               s->ctx.g_filled, s->ctx.g_moved, all > 0 ? s->ctx.g_moved / all : 0.0);
    }
}

const char *rdsph_run_fmt_seconds(double t)
{
    static char buf[4][64]; /* (four in one printf) */
    static int k;
    char *b = buf[k = (k + 1) % 4];
    if (t < 120)
        snprintf(b, sizeof buf[0], "%.3g s", t);
    else if (t < 7200)
        snprintf(b, sizeof buf[0], "%.0f min %.0f s", floor(t / 60), fmod(t, 60));
    else
        snprintf(b, sizeof buf[0], "%.0f h %.0f min", floor(t / 3600), fmod(t, 3600) / 60);
    return b;
}

/* Peak resident set size of this process in MiB (VmHWM), or 0. */
double rdsph_run_peak_mib(void)
{
    return rdsph_mem_peak(); /* (over RDSPH_MEMTRACE's resets too) */
}

/* The decomposition, for the plan: one line a rank. */
void rdsph_run_print_ranks(const rdsph_par *par, const rdsph_lattice *L, FILE *f)
{
    double total = 0;
    for (int r = 0; r < par->size; r++)
        total += par->weight[r];
    fprintf(f,
            "  distributed: %d ranks, slabs along %c (boundaries on multiples of %d planes, "
            "balancing particles + 6 x band particles; halo %d planes):\n",
            par->size, "xyz"[par->axis], RDSPH_PAR_PLANES, RDSPH_PAR_HALO);
    for (int r = 0; r < par->size; r++) {
        const int a = par->lo[r] > L->g[par->axis] ? par->lo[r] : L->g[par->axis];
        const int b = par->lo[r + 1] < L->g[par->axis] + L->n[par->axis]
                          ? par->lo[r + 1]
                          : L->g[par->axis] + L->n[par->axis];
        fprintf(f, "    rank %d: planes %d-%d of %d, load %.1f %%\n", r, a - L->g[par->axis],
                b - 1 - L->g[par->axis], L->n[par->axis], 100 * par->weight[r] / total);
    }
}

static double secs(const rdsph_effect *e, int setup)
{
    return setup ? e->setup_seconds : e->seconds;
}

/* Effects with time in it (setup: their set-up's, else their steps'),
 * largest first, into order; their sum. */
static double by_time(const rdsph_plan *p, int setup, int *order, int *n)
{
    double sum = 0;
    *n = 0;
    for (int i = 0; i < p->n; i++)
        if (secs(&p->e[i], setup) > 0 && (setup || p->e[i].type->apply))
            order[(*n)++] = i, sum += secs(&p->e[i], setup);
    for (int a = 1; a < *n; a++)
        for (int b = a; b > 0 && secs(&p->e[order[b]], setup) > secs(&p->e[order[b - 1]], setup);
             b--) {
            const int t = order[b];
            order[b] = order[b - 1], order[b - 1] = t;
        }
    return sum;
}

/* Where the run's time went: the set-up (each effect's state and dt limit,
 * then the scene and the rest), each stepped effect, the outputs (and what
 * is left: the loop, halos, checks), largest first; an effect's set-up
 * under 0.005 s is not named. */
void rdsph_run_time_report(const rdsph_sim *s, double total, const rdsph_run_stats *st)
{
    const rdsph_plan *p = &s->plan;
    int order[RDSPH_PLAN_MAX], n = 0;
    char name[160];
    /* the file's creation and the first output are the outputs' */
    const double setup = total - st->wall - st->open_seconds;
    const double built = by_time(p, 1, order, &n);
    printf("  time: set-up %.2f s (", setup);
    for (int k = 0; k < n && p->e[order[k]].setup_seconds >= 0.005; k++) {
        rdsph_plan_label(p, order[k], &s->sc, name, sizeof name);
        printf("%s %.2f, ", name, p->e[order[k]].setup_seconds);
    }
    printf("the scene and the rest %.2f), ", setup - built > 0 ? setup - built : 0.0);
    const double stepped = by_time(p, 0, order, &n),
                 other = st->wall - stepped - st->output_seconds;
    printf("stepping %.2f s (", stepped);
    for (int k = 0; k < n; k++) {
        rdsph_plan_label(p, order[k], &s->sc, name, sizeof name);
        printf("%s%s %.2f", k ? ", " : "", name, p->e[order[k]].seconds);
    }
    printf("), outputs %.2f s (the file's creation and the first %.2f), the rest %.2f s\n",
           st->open_seconds + st->output_seconds, st->open_seconds, other > 0 ? other : 0.0);
}

double rdsph_run_print_estimate(rdsph_sim *s, long steps, int dry, double spent, double *probed)
{
    char why[256], cache[1024] = "(no cache directory)", load[160] = "";
    double est = rdsph_estimate(s, steps, s->c->nout, why, sizeof why);
    if (!dry && est > 1) { /* the machine's load matters: measured (40 ms) */
        s->share = rdsph_estimate_share(s);
        est /= s->share;
        if (probed)
            *probed = s->share;
    }
    if (!isfinite(est)) {
        if (dry)
            printf("  no wall-time estimate: %s\n", why);
        else
            printf("  no wall-time estimate yet (%s; 'rdsph run --dry-run' calibrates, and "
                   "every run refines it)\n",
                   why);
        return NAN;
    }
    const double total = s->setup_wall + est; /* the set-up's as it took */
    if (dry) {
        rdsph_estimate_cache_path(cache, sizeof cache);
        if (s->share < 0.95) /* the machine as loaded now, and idle */
            snprintf(load, sizeof load,
                     " at the %.0f %% of this machine's speed it gets now; idle %s", 100 * s->share,
                     rdsph_run_fmt_seconds(s->share * total));
        printf("  estimated wall time on this machine: %s (set-up %s, as it took now, then the "
               "steps and outputs %s%s; calibrated on this case in %.2f s; cached in %s)\n",
               rdsph_run_fmt_seconds(total), rdsph_run_fmt_seconds(s->setup_wall),
               rdsph_run_fmt_seconds(est), load, spent, cache);
    } else {
        if (s->share < 0.95)
            snprintf(load, sizeof load, ", at the %.0f %% of this machine's speed it got",
                     100 * s->share);
        printf("  estimated wall time: %s (set-up %s, then the steps and outputs %s by this "
               "machine's calibration%s)\n",
               rdsph_run_fmt_seconds(total), rdsph_run_fmt_seconds(s->setup_wall),
               rdsph_run_fmt_seconds(est), load);
    }
    return total;
}

void rdsph_run_learn(rdsph_sim *s, const rdsph_run_stats *st, double f0)
{
    /* the share the stepping got, before and after it (where it took long
     * enough for the machine's load to matter) */
    const double f1 = st->wall >= 1 ? rdsph_estimate_share(s) : 1;
    s->share = st->wall < 1 ? 1 : isfinite(f0) && f0 > 0 ? 0.5 * (f0 + f1) : f1;
    rdsph_estimate_learn(s, st->output_seconds, st->outputs - 1, st->open_seconds);
}
