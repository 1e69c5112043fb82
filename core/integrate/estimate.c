/* estimate.c — how long a run will take on this machine.  Every effect's
 * applications are timed as the run goes (rdsph_effect.seconds); their cost
 * per item (particle, or band particle for interface effects) per
 * application is kept per machine in a small cache, and a plan's wall time
 * is the sum over its effects of cost x items x applications, plus the
 * outputs.  `rdsph run --dry-run` calibrates on the case itself; every run
 * refines the cache.  The cache: $RDSPH_CACHE_DIR, $XDG_CACHE_HOME/rdsph or
 * ~/.cache/rdsph, file "calibration", lines
 *     MACHINE TYPE DIM THREADS SECONDS_PER_ITEM ITEMS
 * with MACHINE a hash of the CPU model and core count, and ITEMS the items
 * of the run that measured it: a cost per item is kept for each size to
 * within a factor of 3, and an estimate takes the nearest size's (a small
 * case's cost per item is mostly the fixed cost of an application: a
 * 3,600-particle case's had put a 640,000-particle one's estimate at 3.4x
 * its time).  Lines of five fields (no ITEMS) are read as of unknown
 * size, the farthest from any.  The exchange's TYPE carries its model
 * (interface-exchange/langmuir); a model not yet measured takes another
 * model's cost.
 *
 * The costs are kept as on an idle machine: each is measured with the
 * share of the machine's speed the work got (rdsph_estimate_share, a
 * probe before and after it) and multiplied by it, and an estimate
 * divides by the share measured when it is made, so that a calibration on
 * a busy host does not inflate the estimates of runs on an idle one, nor
 * one on an idle host shrink them on a busy one. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "sim.h"

/* A default for outputs until a run has measured them: seconds per
 * particle and field written (deflate level 1, measured 1e-7 on a 2-core
 * EPYC). */
#define OUTPUT_DEFAULT 1e-7

static unsigned long machine_hash(void)
{
    char model[256] = "unknown";
    FILE *f = fopen("/proc/cpuinfo", "r");
    char line[512];
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, "model name", 10)) {
            snprintf(model, sizeof model, "%s", line);
            break;
        }
    if (f)
        fclose(f);
    unsigned long h = 1469598103934665603UL;
    for (const char *p = model; *p; p++)
        h = (h ^ (unsigned char)*p) * 1099511628211UL;
    return h ^ (unsigned long)sysconf(_SC_NPROCESSORS_ONLN);
}

static int threads_now(void)
{
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

_Thread_local const char *rdsph_estimate_dir;

int rdsph_estimate_cache_path(char *path, size_t len)
{
    const char *d = getenv("RDSPH_CACHE_DIR"), *x = getenv("XDG_CACHE_HOME"), *h = getenv("HOME");
    if (rdsph_estimate_dir && *rdsph_estimate_dir) /* the C API's context says */
        d = rdsph_estimate_dir;
    if (d && *d)
        snprintf(path, len, "%s", d);
    else if (x && *x)
        snprintf(path, len, "%s/rdsph", x);
    else if (h && *h)
        snprintf(path, len, "%s/.cache/rdsph", h);
    else
        return -1;
    return 0;
}

typedef struct entry {
    unsigned long machine;
    char type[96];
    int dim, threads;
    double cost, items; /* items 0: unknown */
} entry;

#define MAXENT 1024

static int cache_read(entry *e, int max)
{
    char dir[1024], path[1100];
    if (rdsph_estimate_cache_path(dir, sizeof dir))
        return 0;
    snprintf(path, sizeof path, "%s/calibration", dir);
    FILE *f = fopen(path, "r");
    int n = 0;
    char line[256];
    while (f && fgets(line, sizeof line, f)) {
        if (n == max) { /* full: the oldest line goes (not a probe's: the idle baseline) */
            int k = 0;
            while (k < max - 1 && !strncmp(e[k].type, "probe/", 6))
                k++;
            memmove(e + k, e + k + 1, sizeof *e * (size_t)(max - 1 - k));
            n--;
        }
        e[n].items = 0;
        const int got = sscanf(line, "%lx %95s %d %d %lg %lg", &e[n].machine, e[n].type, &e[n].dim,
                               &e[n].threads, &e[n].cost, &e[n].items);
        if (got >= 5 && isfinite(e[n].cost) && e[n].cost > 0 &&
            (got == 5 || (isfinite(e[n].items) && e[n].items >= 0)))
            n++;
    }
    if (f)
        fclose(f);
    return n;
}

/* how far apart two sizes are: |log(a / b)|, unknown sizes the farthest */
static double size_gap(double a, double b)
{
    return a > 0 && b > 0 ? fabs(log(a / b)) : HUGE_VAL;
}

/* Items an application of e works on. */
static double items(const rdsph_sim *s, const rdsph_effect *e)
{
    if (e->type->target == RDSPH_TARGET_INTERFACE && e->target < RDSPH_MAXIF &&
        s->sc.band[e->target])
        return (double)s->sc.band[e->target]->nbi + 1;
    return (double)s->sc.L.nint;
}

/* What e's cost is kept under: its type, and its variant where the type
 * has one (the exchange's model, bulk diffusion's scheme). */
static void key_of(const rdsph_sim *s, const rdsph_effect *e, char *key, size_t len)
{
    const char *v =
        e->type->variant && e->state ? e->type->variant(e->state, &s->sc, e->target) : NULL;
    if (v)
        snprintf(key, len, "%s/%s", e->type->name, v);
    else
        snprintf(key, len, "%s", e->type->name);
}

/* The sweeps one application of e takes at the run's dt (its type's
 * work; 1 without) */
static double work_of(const rdsph_sim *s, const rdsph_effect *e)
{
    return e->type->work && e->state ? e->type->work(e->state, s->dt) : 1.0;
}

/* Applications of e in a run of `steps` steps with `outputs` outputs. */
static double applications(const rdsph_effect *e, long steps, int outputs)
{
    if (!e->type->apply)
        return 0;
    if (e->every == 1)
        return (double)steps;
    if (e->every > 1)
        return (double)steps / e->every + outputs;
    return outputs;
}

/* The entry of (m, type, dim, th) measured at the size nearest to items
 * (the latest of equals), or NULL; type ending in '/': any type it begins. */
static const entry *find(const entry *t, int n, unsigned long m, const char *type, int dim, int th,
                         double items)
{
    const entry *best = NULL;
    double gap = HUGE_VAL;
    const size_t k = strlen(type);
    const int prefix = k > 0 && type[k - 1] == '/';
    for (int i = n - 1; i >= 0; i--)
        if (t[i].machine == m && t[i].dim == dim && t[i].threads == th &&
            (prefix ? !strncmp(t[i].type, type, k) : !strcmp(t[i].type, type)) &&
            (!best || size_gap(t[i].items, items) < gap))
            best = &t[i], gap = size_gap(t[i].items, items);
    return best;
}

double rdsph_estimate(const rdsph_sim *s, long steps, int outputs, char *why, size_t len)
{
    entry t[MAXENT];
    const int n = cache_read(t, MAXENT);
    const unsigned long m = machine_hash();
    const int th = threads_now(), dim = s->c->dim;
    double total = 0;
    for (int i = 0; i < s->plan.n; i++) {
        const rdsph_effect *e = &s->plan.e[i];
        const double a = applications(e, steps, outputs);
        if (a <= 0 || !(work_of(s, e) > 0)) /* (no work: the coupled exchange, in bulk's stages) */
            continue;
        char key[96];
        key_of(s, e, key, sizeof key);
        const entry *c = find(t, n, m, key, dim, th, items(s, e));
        if (!c && strchr(key, '/')) { /* without its variant (older caches), or another's */
            char any[100];
            snprintf(any, sizeof any, "%s/", e->type->name);
            if (!(c = find(t, n, m, e->type->name, dim, th, items(s, e))))
                c = find(t, n, m, any, dim, th, items(s, e));
        }
        if (!c) {
            snprintf(why, len, "no calibration of %s in %dD with %d threads on this machine yet",
                     key, dim, th);
            return NAN;
        }
        total += c->cost * items(s, e) * a * work_of(s, e);
    }
    const double ofields = (double)s->sc.L.nint * 3 * s->c->nsp;
    const entry *o = find(t, n, m, "output", dim, th, ofields);
    total += (o ? o->cost : OUTPUT_DEFAULT) * ofields * outputs;
    /* the file's creation with the first output (its particles and tables) */
    const entry *op = find(t, n, m, "output-open", dim, th, ofields);
    total += (op ? op->cost : OUTPUT_DEFAULT) * ofields;
    snprintf(why, len, "%d calibrations cached", n);
    return total / (s->share > 0 ? s->share : 1.0);
}

/* The cache's entries written (atomically: a file renamed into place);
 * failures only lose the cache. */
static void cache_write(const entry *t, int n)
{
    char dir[1024], path[1100], tmp[1200];
    if (rdsph_estimate_cache_path(dir, sizeof dir))
        return;
    /* mkdir -p of the cache directory; failures only lose the cache */
    for (char *p = dir + 1; *p; p++)
        if (*p == '/') {
            *p = 0;
            mkdir(dir, 0755);
            *p = '/';
        }
    mkdir(dir, 0755);
    snprintf(path, sizeof path, "%s/calibration", dir);
    snprintf(tmp, sizeof tmp, "%s.%ld", path, (long)getpid());
    FILE *f = fopen(tmp, "w");
    if (!f)
        return;
    fprintf(f, "# rdsph calibration: machine type dimension threads seconds-per-item items\n");
    for (int i = 0; i < n; i++)
        fprintf(f, "%lx %s %d %d %.6g %.6g\n", t[i].machine, t[i].type, t[i].dim, t[i].threads,
                t[i].cost, t[i].items);
    if (fclose(f) == 0)
        rename(tmp, path);
    else
        remove(tmp);
}

/* The machine's speed now, as the share of it a run's threads get: a
 * short parallel loop of fixed work on the threads the simulation's loops
 * use (statically scheduled, as the sweeps are: where another process
 * shares a core with one thread, the loop runs at that thread's pace; a
 * lattice below the parallel grain runs on one thread, which a busy
 * process beside it does not slow), timed 7 times, the median; against the
 * fastest such time this machine has shown with as many threads and this
 * build (the cache's "probe/WORK/BUILD" entry, updated when beaten), so
 * the share is 1 on an idle machine (within 10 % of the best counts as
 * idle: the probe's own spread) and about 1/2 with a busy process beside
 * 2 threads on 2 cores.  A share below 1/20 is taken for a baseline that
 * is not this machine's (another build's, an edited cache): it is
 * replaced, and the share is 1.  About 40 ms. */
#define PROBE_WORK 4000000L

static double probe_once(int th)
{
    const double t0 = rdsph_wtime();
    double sink = 0;
#pragma omp parallel num_threads(th) reduction(+ : sink)
    {
        double x = 1.0, y = 0.5;
        for (long k = 0; k < PROBE_WORK; k++) /* a dependent chain: ~5 ms */
            x = x * 0.9999999 + y, y = y * 0.9999998 + 1e-9;
        sink += x + y;
    }
    const double t = rdsph_wtime() - t0;
    return sink > 0 ? t : t + 1e-9; /* (the sum is used) */
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* the build's mark in the probe's key: the compiler and what it was asked
 * to use (the loop's speed is the code's) */
static unsigned long build_hash(void)
{
    const char *v = __VERSION__
#ifdef __OPTIMIZE__
        " O"
#endif
#ifdef __AVX2__
        " avx2"
#endif
#ifdef __AVX512F__
        " avx512f"
#endif
#ifdef __FMA__
        " fma"
#endif
        ;
    unsigned long h = 5381;
    for (const char *p = v; *p; p++)
        h = h * 33 + (unsigned char)*p;
    return h & 0xffffffu;
}

double rdsph_estimate_share(const rdsph_sim *s)
{
    const int th = s && (double)s->sc.L.nint < rdsph_omp_grain ? 1 : threads_now();
    double t[7];
    for (int k = 0; k < 7; k++)
        t[k] = probe_once(th);
    qsort(t, 7, sizeof *t, cmp_double);
    const double now = t[3];
    entry e[MAXENT];
    int n = cache_read(e, MAXENT - 1);
    const unsigned long m = machine_hash();
    char key[48];
    snprintf(key, sizeof key, "probe/%ld/%lx", PROBE_WORK, build_hash());
    entry *c = (entry *)find(e, n, m, key, 0, th, 1);
    if (!c) {
        c = &e[n++];
        c->machine = m, c->dim = 0, c->threads = th, c->items = 1, c->cost = HUGE_VAL;
        snprintf(c->type, sizeof c->type, "%s", key);
    }
    const double best = c->cost;
    const double f = now > 0 && best < HUGE_VAL ? best / now : 1.0;
    if (now < best || f < 0.05) { /* beaten, or not this machine's baseline */
        c->cost = now;
        cache_write(e, n);
    }
    /* (within 10 % of the best is an idle machine's spread: 1) */
    return f >= 0.9 || f < 0.05 ? 1.0 : f;
}

void rdsph_estimate_learn(const rdsph_sim *s, double output_seconds, int outputs,
                          double open_seconds)
{
    entry t[MAXENT];
    int n = cache_read(t, MAXENT - RDSPH_PLAN_MAX - 1);
    /* a cost per item for each size to within a factor of 3 */
    const double same = log(3.0);
    const unsigned long m = machine_hash();
    const int th = threads_now(), dim = s->c->dim;
    const double share = s->share > 0 ? s->share : 1.0; /* the costs as on an idle machine */
    int changed = 0;
    for (int i = 0; i <= s->plan.n + 1; i++) {
        char type[96];
        double cost, size;
        if (i < s->plan.n) {
            const rdsph_effect *e = &s->plan.e[i];
            if (!e->type->apply || e->runs < 2 || !(e->seconds > 0))
                continue;
            size = items(s, e);
            key_of(s, e, type, sizeof type);
            const double done = e->type->work_done && e->state ? e->type->work_done(e->state) : NAN;
            cost =
                e->seconds * share / ((done > 0 ? done : (double)e->runs * work_of(s, e)) * size);
        } else if (i == s->plan.n) {
            if (outputs < 2 || !(output_seconds > 0))
                continue;
            snprintf(type, sizeof type, "output");
            size = (double)s->sc.L.nint * 3 * s->c->nsp;
            cost = output_seconds * share / ((double)outputs * size);
        } else {
            if (!(open_seconds > 0))
                continue;
            snprintf(type, sizeof type, "output-open");
            size = (double)s->sc.L.nint * 3 * s->c->nsp;
            cost = open_seconds * share / size;
        }
        entry *c = (entry *)find(t, n, m, type, dim, th, size);
        if (!c || !(size_gap(c->items, size) <= same)) {
            c = &t[n++];
            c->machine = m, c->dim = dim, c->threads = th;
            snprintf(c->type, sizeof c->type, "%s", type);
        }
        c->cost = cost, c->items = size; /* the latest measurement: machines change */
        changed = 1;
    }
    if (changed)
        cache_write(t, n);
}

double rdsph_estimate_calibrate(rdsph_sim *s, double budget)
{
    const double f0 = rdsph_estimate_share(s), t0 = rdsph_wtime();
    /* two steps at least (an effect's first application allocates), more
     * while within a fifth of the budget; a multirate effect (every m
     * steps, or at outputs) is applied over its window after each step
     * until it has run twice, not stepped 2m times (surface diffusion
     * every 173 steps of a 256^3 image took the calibration past 15 s) */
    for (int k = 0; k < 2 || (k < 400 && rdsph_wtime() - t0 < 0.2 * budget); k++) {
        if (rdsph_sim_step(s, s->dt))
            break;
        int bad = 0;
        for (int i = 0; i < s->plan.n && !bad; i++) {
            const rdsph_effect *e = &s->plan.e[i];
            if (e->every != 1 && e->type->apply && e->runs < 2)
                bad = rdsph_sim_apply_effect(s, i, (e->every > 1 ? e->every : 1) * s->dt);
        }
        if (bad || (rdsph_wtime() - t0 > budget && k >= 1))
            break;
    }
    s->share = 0.5 * (f0 + rdsph_estimate_share(s)); /* the calibration's, and now */
    rdsph_estimate_learn(s, 0, 0, 0);
    return rdsph_wtime() - t0;
}
