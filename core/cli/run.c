/* run.c — `rdsph run`: load and validate a case, print the plan, step it
 * with progress, write outputs, and close with a summary and mass balance. */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "../case/case.h"
#include "../io/output.h"
#include "../integrate/sim.h"
#include "cli.h"

/* SIGINT (Ctrl-C), SIGTERM (what batch schedulers send at the time limit)
 * and SIGHUP stop the run at the next step boundary: the state is written
 * as a last output and rdsph exits 128 + the signal.  While that is
 * written, the three are blocked, so a second one waits until the file is
 * complete. */
static volatile sig_atomic_t interrupted;
static void on_signal(int sig)
{
    interrupted = sig;
}

void rdsph_run_reset_interrupt(void)
{
    interrupted = 0;
}

void rdsph_run_catch_interrupt(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
}

static void block_signals(int block)
{
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    sigprocmask(block ? SIG_BLOCK : SIG_UNBLOCK, &set, NULL);
}

int rdsph_run_interrupted(void)
{
    return interrupted;
}

static void progress(const rdsph_sim *s, double t_end, double wall, int tty, int final)
{
    if (!tty)
        return;
    double frac = s->st.t / t_end;
    int w = 30, fill = (int)(frac * w);
    double eta = frac > 0 ? wall * (1 - frac) / frac : 0;
    fprintf(stderr, "\r  [%.*s%*s] %5.1f%%  t = %-10.4g step %-8ld ETA %6.0f s", fill,
            "==============================", w - fill, "", 100 * frac, s->st.t, s->st.step,
            final ? 0.0 : eta);
    if (final)
        fputc('\n', stderr);
    fflush(stderr);
}

/* Is this process the one that writes (rank 0 of a distributed run)? */
static int is_root(const rdsph_sim *s)
{
    return !rdsph_par_on(&s->sc.L) || s->sc.L.par->rank == 0;
}

/* An output: in a distributed run every rank writes its particles into
 * the one file (collectively), and every rank learns the outcome. */
static int output_write(rdsph_output *o, rdsph_sim *s, rdsph_err *err)
{
    if (rdsph_series_record(&o->ser, s, 1)) /* the series' row at the output's time */
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the series");
    if (!rdsph_par_on(&s->sc.L))
        return rdsph_output_write(o, s, err);
    rdsph_sim_collect(s);                   /* the inflow over the ranks */
    int rc = rdsph_output_write(o, s, err); /* every rank writes its particles' rows */
    rc = rdsph_par_agree(&s->sc.L, rc, NULL, 0, NULL, 0);
    if (rc && !is_root(s))
        rdsph_err_set(err, rc, "rank 0 could not write the output");
    return rc;
}

/* Write the state as an output between the scheduled ones (a checkpoint,
 * an interrupt): the fields synchronised for readers, the run's own state
 * (between multirate steps) stored for a restart and put back after. */
static int write_state(rdsph_output *o, rdsph_sim *s, rdsph_err *err)
{
    rdsph_snapshot raw;
    if (rdsph_snapshot_take(&raw, s))
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the state output");
    o->raw = &raw;
    int rc = rdsph_sim_sync(s);
    if (rc)
        rdsph_err_set(err, rc, "%s", s->fail.message);
    else
        rc = output_write(o, s, err);
    o->raw = NULL;
    rdsph_snapshot_restore(&raw, s);
    rdsph_snapshot_free(&raw);
    return rc;
}

/* The command's --set overrides as shell words (" --set KEY=VALUE",
 * quoted where the shell would split or expand them), for the lines that
 * say how to continue a run: a restart must resolve to the same case. */
static char run_sets[8192];

static void sets_quote(const char *const *sets, int n)
{
    size_t w = 0;
    run_sets[0] = 0;
    for (int i = 0; i < n; i++) {
        const char *v = sets[i];
        int plain = *v != 0;
        for (const char *p = v; *p; p++)
            plain &= (*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') ||
                     (*p >= '0' && *p <= '9') || strchr("_./:=,+-@%", *p) != NULL;
        char q[2048];
        size_t k = 0;
        if (!plain)
            q[k++] = '\'';
        const char *p = v;
        for (; *p && k + 5 < sizeof q; p++)
            if (*p == '\'' && !plain)
                memcpy(q + k, "'\\''", 4), k += 4;
            else
                q[k++] = *p;
        if (!plain)
            q[k++] = '\'';
        q[k] = 0;
        const int m = snprintf(run_sets + w, sizeof run_sets - w, " --set %s", q);
        if (*p || m < 0 || (size_t)m >= sizeof run_sets - w) {
            run_sets[0] = 0; /* too long to repeat (a value or all): none, not a part */
            return;
        }
        w += (size_t)m;
    }
}

/* What the run loop's step hook keeps between steps. */
typedef struct loop_hook {
    rdsph_output *o;
    rdsph_err *err;
    rdsph_run_stats *st;
    FILE *info;
    int tty, final; /* final: the interval to the last output */
    double t0, last, last_ckpt, last_dt, lag;
    double before[RDSPH_MAXSP]; /* surface masses before the final step */
} loop_hook;

/* Before each step: progress on a terminal, a wall-clock checkpoint, an
 * interrupt (returns 128 + the signal), and the masses before the final
 * step (the run's flux over it). */
static int loop_step(rdsph_sim *s, double dt, int last, void *arg)
{
    loop_hook *h = arg;
    const rdsph_case *c = s->c;
    const double now = rdsph_wtime();
    if (h->tty && now - h->last > 0.2) {
        progress(s, c->t_end, now - h->t0, h->tty, 0);
        h->last = now;
    }
    int ckpt = c->checkpoint_every > 0 && now - h->last_ckpt >= c->checkpoint_every;
    if (rdsph_par_on(&s->sc.L)) { /* rank 0's clock decides, a signal to any rank stops all */
        int fl[2] = {interrupted, is_root(s) && ckpt};
        rdsph_par_agree(&s->sc.L, 0, NULL, 0, fl, 2);
        interrupted = fl[0], ckpt = fl[1];
    }
    if (interrupted) /* also one that came before the first step */
        return 128 + interrupted;
    if (rdsph_series_record(&h->o->ser, s, 0)) { /* a row when its time has come */
        rdsph_err_set(h->err, RDSPH_ENOMEM, "out of memory for the series");
        rdsph_err_print(h->err);
        return RDSPH_ENOMEM;
    }
    if (ckpt && s->st.step > 0) { /* a state output between the scheduled ones */
        if (write_state(h->o, s, h->err)) {
            rdsph_err_print(h->err);
            return h->err->code ? h->err->code : RDSPH_EFAIL;
        }
        if (h->info)
            fprintf(stderr, "  checkpoint: output %d at t = %g (step %ld)\n", h->o->nsteps - 1,
                    s->st.t, s->st.step);
        h->last_ckpt = now;
    }
    if (last && h->final && h->st) {
        for (int sp = 0; sp < c->nsp; sp++) {
            double b;
            rdsph_sim_mass(s, sp, &b, &h->before[sp], NULL);
        }
        /* a Strang-split exchange is half a step behind here: the flux
         * below spans that half and the final step */
        for (int i = 0; i < s->plan.n; i++)
            if (s->plan.e[i].strang && s->plan.e[i].pending > h->lag)
                h->lag = s->plan.e[i].pending;
    }
    h->last_dt = dt;
    return 0;
}

/* An interrupt between steps: the state written as a last output and the
 * command that continues the run; returns 128 + sig. */
static int interrupted_stop(rdsph_sim *s, rdsph_output *o, const char *outfile, loop_hook *h,
                            int sig)
{
    const rdsph_case *c = s->c;
    if (h->tty)
        fputc('\n', stderr);
    block_signals(1);
    /* the fields synchronised for the reader, the run's own state
     * (between multirate steps) kept for a restart */
    const int wrc = write_state(o, s, h->err);
    const int written = o->nsteps;
    rdsph_output_close(o);
    block_signals(0);
    if (wrc)
        rdsph_err_print(h->err);
    fprintf(stderr, "rdsph: %s at t = %g; %s %s as output %d\n",
            sig == SIGINT    ? "interrupted"
            : sig == SIGTERM ? "terminated (SIGTERM)"
                             : "hung up (SIGHUP)",
            s->st.t, wrc ? "could not write the state to" : "state written to", outfile,
            written - 1);
    if (!wrc)
        fprintf(stderr, "rdsph: to continue: rdsph run %s%s --restart %s\n", c->file, run_sets,
                outfile);
    if (h->st) {
        h->st->wall = rdsph_wtime() - h->t0;
        h->st->outputs = written;
    }
    return 128 + sig;
}

/* Step a built simulation to the case's end, writing every output time to
 * outfile (and its XDMF), with progress on a terminal.  Returns 0, the
 * numerical or I/O code, or 128 + the signal when interrupted (SIGINT,
 * SIGTERM, SIGHUP; the state at that point
 * is written as a last output).  st (may be NULL) receives the wall time and
 * the flux into the interfaces over the last step; on_output is called
 * after every output written. */
int rdsph_run_loop(rdsph_sim *s, const rdsph_case *c, const char *outfile, int resume, int quiet,
                   rdsph_run_stats *st, void (*on_output)(const rdsph_sim *s, void *arg), void *arg)
{
    rdsph_err err;
    rdsph_output o;
    FILE *info = quiet ? NULL : stdout;
    int rc = 0;
    const double t_open = rdsph_wtime();
    if (resume) { /* continue in outfile from its last complete output */
        rc = rdsph_output_resume_par(&o, outfile, s, &err); /* rank 0 reads, the others take */
        if (!rc && info)
            fprintf(stderr, "  restarting from output %d of %s at t = %g (step %ld)\n",
                    o.nsteps - 1, outfile, s->st.t, s->st.step);
    } else {
        rc = rdsph_output_open(&o, outfile, s, &err); /* rank 0 opens, the others send */
        if (!rc)
            rc = output_write(&o, s, &err);
    }
    if (rc) {
        rdsph_err_print(&err);
        rdsph_output_close(&o);
        return rc;
    }
    if (st)
        st->open_seconds = rdsph_wtime() - t_open;
    rdsph_memtrace("the output file and its first output");
    if (on_output)
        on_output(s, arg);
    rdsph_run_catch_interrupt();
    rdsph_plugin_guard_install();
    loop_hook h = {.o = &o, .err = &err, .st = st, .info = info, .tty = !quiet && isatty(2)};
    h.t0 = h.last = h.last_ckpt = rdsph_wtime();
    const int tty = h.tty;
    const double t0 = h.t0;
    double out_s = 0;
    int next = 0;
    while (next < c->nout && c->tout[next] <= s->st.t + 1e-12 * c->t_end)
        next++;
    while (next < c->nout) {
        h.final = next == c->nout - 1;
        rc = rdsph_sim_advance_to(s, c->tout[next], loop_step, &h);
        if (rc == RDSPH_ENUMERIC) {
            if (tty)
                fputc('\n', stderr);
            char buf[RDSPH_ERRLEN + 600];
            fprintf(stderr, "%s\n",
                    rdsph_err_format(&s->fail, "numerical failure", buf, sizeof buf));
            fprintf(stderr, "rdsph: outputs up to t = %g are in %s\n",
                    o.nsteps ? o.times[o.nsteps - 1] : 0.0, outfile);
            break;
        }
        if (rc > 128) /* interrupted between steps */
            return interrupted_stop(s, &o, outfile, &h, rc - 128);
        if (rc && s->fail.code == rc && s->fail.message[0]) { /* an effect's: out of memory */
            char buf[RDSPH_ERRLEN + 600];
            if (tty)
                fputc('\n', stderr);
            fprintf(stderr, "%s\n", rdsph_err_format(&s->fail, "error", buf, sizeof buf));
            break;
        }
        if (rc)
            break; /* a checkpoint could not be written (printed) */
        rdsph_memtrace("the steps to the next output");
        const double tw = rdsph_wtime();
        rc = output_write(&o, s, &err);
        out_s += rdsph_wtime() - tw;
        rdsph_memtrace("the output");
        if (rc) {
            rdsph_err_print(&err);
            break;
        }
        if (on_output)
            on_output(s, arg);
        if (!tty && info)
            fprintf(stderr, "  output %d at t = %g (step %ld, %.1f s)\n", o.nsteps - 1, s->st.t,
                    s->st.step, rdsph_wtime() - t0);
        next++;
    }
    const double last_dt = h.last_dt, lag = h.lag;
    const double *before = h.before;
    double wall = rdsph_wtime() - t0;
    if (!rc)
        progress(s, c->t_end, wall, tty, 1);
    if (st) {
        st->wall = wall;
        st->output_seconds = out_s;
        st->outputs = o.nsteps;
        snprintf(st->xmf, sizeof st->xmf, "%s", o.xmf ? o.xmf : "");
        rdsph_sim_collect(s);
        for (int sp = 0; sp < c->nsp; sp++) {
            double b, m;
            rdsph_sim_mass(s, sp, &b, &m, NULL);
            st->flux[sp] = last_dt > 0 ? (m - before[sp]) / (last_dt + lag) : 0;
        }
    }
    if (rdsph_output_close(&o) && !rc) {
        rdsph_err e;
        rdsph_err_at(&e, RDSPH_EFAIL, outfile, 0, 0, "closing the output failed: %s",
                     errno ? strerror(errno) : "HDF5 could not write what it held");
        rdsph_err_print(&e);
        rc = RDSPH_EFAIL;
    }
    return rc;
}

static int run_cmd(int argc, char **argv, int nranks);

int rdsph_cli_run(int argc, char **argv)
{
    int rank = 0;
    const int nranks = rdsph_par_init(&argc, &argv, &rank);
    if (rank > 0) { /* rank 0 speaks for a distributed run */
        FILE *a = freopen("/dev/null", "w", stdout), *b = freopen("/dev/null", "w", stderr);
        (void)a, (void)b;
    }
    const int rc = run_cmd(argc, argv, nranks);
    rdsph_par_finalize();
    return rc;
}

/* --dry-run: the resolved and effective case, the plan, and the wall time
 * estimated from a calibration on this case now (kept in the machine's
 * cache for the runs) */
static void dry_run(rdsph_sim *s, const rdsph_case *c, const char *file)
{
    printf("# resolved case (%s, overrides applied)\n%s", file, c->resolved);
    printf("# effective values (defaults applied)\n%s", c->effective ? c->effective : "");
    rdsph_sim_print_plan(s, stdout);
    /* the estimate: calibrated on this case now (the state is not used
     * after), kept in the machine's cache for the runs */
    const double spent = rdsph_estimate_calibrate(s, 2.0);
    rdsph_run_print_estimate(s, rdsph_sim_planned_steps(s), 1, spent, NULL);
}

/* The exchange's and Gamma's statistics over the ranks into rank 0's */
static void gather_stats(rdsph_sim *s)
{
    int most = (int)s->ctx.newton_iters_max;
    const double lim = (double)s->ctx.wall_limited;
    double all;
    rdsph_par_agree(&s->sc.L, 0, NULL, 0, &most, 1);
    rdsph_par_sum(&s->sc.L, &lim, &all, 1);
    s->ctx.newton_iters_max = most, s->ctx.wall_limited = (long)all;
    const double g[4] = {(double)s->ctx.g_zeroed, (double)s->ctx.g_below, (double)s->ctx.g_filled,
                         s->ctx.g_moved};
    double gall[4];
    rdsph_par_sum(&s->sc.L, g, gall, 4);
    s->ctx.g_zeroed = (long)gall[0], s->ctx.g_below = (long)gall[1];
    s->ctx.g_filled = (long)gall[2], s->ctx.g_moved = gall[3];
    double pay[5] = {s->ctx.g_worst, s->ctx.g_worst_t, (double)s->ctx.g_worst_k,
                     (double)s->ctx.g_worst_a, (double)s->ctx.g_worst_i};
    for (int q = 0; q < 5; q++)
        rdsph_par_max(&s->sc.L, s->ctx.g_worst_rel, &pay[q]);
    s->ctx.g_worst = pay[0], s->ctx.g_worst_t = pay[1], s->ctx.g_worst_k = (int)pay[2];
    s->ctx.g_worst_a = (int)pay[3], s->ctx.g_worst_i = (long)pay[4];
}

/* The run's closing summary: speed, the estimate's ratio, the time
 * report, halo traffic, mass balance, the ledger and what the exchange and
 * positivity did, how to continue it, memory, and how to look at it */
static void print_summary(rdsph_sim *s, const rdsph_case *c, const rdsph_run_stats *st,
                          const char *file, const char *outfile, double est, double t_begin,
                          double all_hwm, double halo_mb, long halo_n, double halo_s)
{
    double wall = st->wall;
    printf("done: %ld steps in %.2f s, %.3g particle-steps/s, %d outputs in %s (and %s)\n",
           s->st.step, wall, wall > 0 ? (double)s->st.step * (double)s->sc.L.nint / wall : 0.0,
           st->outputs, outfile, st->xmf);
    /* the estimate's whole, set-up included; and the part it predicted
     * (the set-up it took as measured) */
    const double whole = rdsph_wtime() - t_begin, rest = whole - s->setup_wall;
    if (isfinite(est) && whole > 0)
        printf("  estimated %s beforehand: %.2f x the time taken (%.2f s, set-up included; the "
               "steps and outputs alone %.2f x)\n",
               rdsph_run_fmt_seconds(est), est / whole, whole,
               rest > 0 ? (est - s->setup_wall) / rest : 0.0);
    rdsph_run_time_report(s, rdsph_wtime() - t_begin, st);
    if (rdsph_par_on(&s->sc.L) && s->st.step > 0)
        printf("  halo messages: rank 0 sent %.3g MB per step in %.1f messages (%.3g MB in "
               "all), %.3g ms per step in the exchanges (%.1f %% of the stepping)\n",
               halo_mb / (double)s->st.step, (double)halo_n / (double)s->st.step, halo_mb,
               1e3 * halo_s / (double)s->st.step, wall > 0 ? 100 * halo_s / wall : 0.0);
    for (int sp = 0; sp < c->nsp; sp++) {
        double b, m;
        rdsph_sim_mass(s, sp, &b, &m, NULL);
        double ref = fmax(fabs(s->mass0[sp]), fabs(b) + fabs(m));
        double bal = b + m - s->mass0[sp] - s->inflow[sp] + s->ledger[RDSPH_LEDGER_CONV(sp)] -
                     s->ledger[RDSPH_LEDGER_CLIP(sp)];
        printf("  mass %-8s bulk %.10g surface %.10g inflow %.6g balance error %.2e%s\n",
               c->sp[sp].name, b, m, s->inflow[sp], ref > 0 ? bal / ref : 0.0,
               ref > 0 ? " (relative)" : "");
    }
    rdsph_sim_print_ledger(s, stdout);
    if (s->ctx.newton_iters_max)
        printf("  implicit exchange: at most %ld Newton iterations per step\n",
               s->ctx.newton_iters_max);
    if (s->ctx.wall_limited)
        printf("  reading the wall: %ld particle-steps gave all they held (ahead of a front, "
               "where the band is not in step with the flux; docs/method.md)\n",
               s->ctx.wall_limited);
    if (s->ctx.rk_sub)
        printf("  bulk diffusion by accuracy: %ld RKL2 sub-steps (%ld given back), %.1f stages "
               "each, their error estimate within time.tolerance %g of the fields' largest "
               "values\n",
               s->ctx.rk_sub, s->ctx.rk_back, (double)s->ctx.rk_stages / (double)s->ctx.rk_sub,
               c->tolerance_given ? c->tolerance : 1e-3);
    if (s->ctx.bulk_split) {
        const long *by = s->ctx.bulk_split_by;
        printf("  bulk diffusion: %ld steps taken again in up to %d parts:", s->ctx.bulk_split,
               s->ctx.bulk_parts);
        if (by[0])
            printf(" %ld where the whole step would have left C below 0 ahead of a front%s", by[0],
                   by[1] || by[2] ? ";" : "");
        if (by[1])
            printf(" %ld where RKL2 would have needed more than 4000 stages%s", by[1],
                   by[2] ? ";" : "");
        if (by[2])
            printf(" %ld where a stage's exchange or the step's end went astray", by[2]);
        printf(" (docs/stability.md)\n");
    }
    rdsph_run_positivity_report(s);
    printf("  to continue it: raise time.end and run: rdsph run %s%s --restart %s\n", file,
           run_sets, outfile);
    const double hwm = rdsph_run_peak_mib();
    if (hwm > 0 && rdsph_par_on(&s->sc.L))
        printf("  peak memory %.1f MiB (resident) on rank 0, %.1f MiB on the largest rank\n", hwm,
               all_hwm);
    else if (hwm > 0)
        printf("  peak memory %.1f MiB (resident)\n", hwm);
    double ctr[3];
    printf("to draw it: rdsph plot %s; profiles as CSV: rdsph profile %s --axis %s --field "
           "C:%s\n",
           outfile, outfile, rdsph_output_natural_axis(c, ctr), c->sp[0].name);
}

/* rdsph run's options */
static const rdsph_cli_opt run_opts_table[] = {
    {"output", 'o', 1, "OUT.h5", "output file (default: output.file of the case)"},
    {"set", 's', 0, "KEY=VALUE",
     "override a value; KEY is the dotted path in the\ncase file, sequence entries addressed by "
     "name,\ne.g. --set species.A.diffusivity.gas=0.5"},
    {"dry-run", 'n', 0, NULL,
     "print the resolved case and the plan, and the estimated\nwall time (calibrated on the case "
     "in a few steps, kept\nin ~/.cache/rdsph); nothing is written"},
    {"restart", 'r', 0, "OUT.h5",
     "continue in OUT.h5 from its last complete output (an\ninterrupted run, or time.end raised); "
     "the result is\nbitwise that of an uninterrupted run"},
    {"threads", 't', 0, "N",
     "OpenMP threads (default: time.threads of the case, else\nOMP_NUM_THREADS, else every core); "
     "results are bitwise\nthe same for every N"},
    {"quiet", 'q', 1, NULL, "print only errors: no plan, progress or summary"},
    {"naive", 'N', 0, NULL,
     "the reference (naive) kernels instead of the fast ones,\nfor comparisons (one rank)"},
    {NULL, 0, 0, NULL, NULL}};
const rdsph_cli_cmd rdsph_cli_run_cmd = {
    "run",
    "run a case file",
    "CASE.yaml",
    "Validates CASE.yaml, loads its reaction plugins, rasterises its\n"
    "geometry, prints the plan (effects, particle counts, memory, dt) and\n"
    "time-steps it, writing HDF5 (and an XDMF file beside it).\n",
    run_opts_table,
    "SIGINT, SIGTERM and SIGHUP stop the run at the next step: the state is\n"
    "written as a last output (a second signal waits for the write).  With\n"
    "time.checkpoint_every: SECONDS the state is also written every SECONDS\n"
    "of wall time.  Every output holds the whole state.\n"
    "Exit codes: 0 ok, 1 I/O failure, 2 bad input, 3 numerical failure,\n"
    "4 a plugin ended the process, 5 out of memory, 128 + N on signal N\n"
    "(SIGINT 130, SIGTERM 143, SIGHUP 129).\n",
    rdsph_cli_run};

typedef struct run_opts {
    const char *file, *out, *restart;
    const char *sets[64];
    int nsets, dry, quiet, threads, naive;
} run_opts;

static int parse_run(int argc, char **argv, run_opts *o)
{
    memset(o, 0, sizeof *o);
    optind = 0;
    for (int ch; (ch = rdsph_cli_next(&rdsph_cli_run_cmd, argc + 1, argv - 1)) != -1;) {
        long t;
        switch (ch) {
        case 'n':
            o->dry = 1;
            break;
        case 'q':
            o->quiet = 1;
            break;
        case 'N':
            o->naive = 1; /* the *_naive kernels, for comparisons */
            break;
        case 'o':
            o->out = optarg;
            break;
        case 'r':
            o->restart = optarg;
            break;
        case 's':
            if (o->nsets == 64) {
                return rdsph_cli_error("run", RDSPH_EINPUT, "at most 64 --set overrides");
            }
            o->sets[o->nsets++] = optarg;
            break;
        case 't':
            if (rdsph_cli_long("run", "--threads", optarg, 1, 1024, &t))
                return RDSPH_EINPUT;
            o->threads = (int)t;
            break;
        default:
            return RDSPH_EINPUT;
        }
    }
    for (int i = optind; i < argc + 1; i++) {
        if (!o->file)
            o->file = argv[i - 1];
        else {
            return rdsph_cli_error("run", RDSPH_EINPUT, "more than one case file ('%s' and '%s')",
                                   o->file, argv[i - 1]);
        }
    }
    if (!o->file) {
        return rdsph_cli_error("run", RDSPH_EINPUT, "give a case file: rdsph run CASE.yaml");
    }
    if (rdsph_cli_file("run", "case file", o->file))
        return RDSPH_EINPUT;
    if (o->restart && rdsph_cli_file("run", "output to restart from", o->restart))
        return RDSPH_EINPUT;
    return 0;
}

static int run_cmd(int argc, char **argv, int nranks)
{
    const double t_begin = rdsph_wtime();
    run_opts o;
    int rc = parse_run(argc, argv, &o);
    if (rc)
        return rc;
    const char *file = o.file, *out = o.out, *restart = o.restart;
    const char *const *sets = o.sets;
    const int nsets = o.nsets, dry = o.dry, quiet = o.quiet, threads = o.threads, naive = o.naive;
    sets_quote(sets, nsets);
    rdsph_run_catch_interrupt(); /* a signal during set-up stops at the first step */
    rdsph_case c;
    rdsph_err err;
    rc = rdsph_case_load(&c, file, NULL, sets, nsets, &err);
    if (rc) {
        rdsph_err_print(&err);
        rdsph_case_fini(&c);
        return rc;
    }
#ifdef _OPENMP
    if (threads || c.threads)
        omp_set_num_threads(threads ? threads : c.threads);
#endif
    rdsph_sim s;
    rdsph_par par;
    memset(&par, 0, sizeof par);
    if (nranks > 1 && !dry) { /* a distributed run: each rank builds its window */
        if (naive) {
            rdsph_cli_error("run", RDSPH_EINPUT, "--naive runs on one rank (mpirun -np 1)");
            rdsph_case_fini(&c);
            return RDSPH_EINPUT;
        }
        if (rdsph_par_open(&par) < 0) {
            rdsph_cli_error("run", RDSPH_ENOMEM, "out of memory");
            rdsph_case_fini(&c);
            return RDSPH_ENOMEM;
        }
    }
    rdsph_plugin_guard_install(); /* set-up calls the models too (the accuracy estimate) */
    rc = rdsph_sim_init_par(&s, &c, naive ? RDSPH_SIM_NAIVE : 0, par.size > 1 ? &par : NULL, &err);
    if (!rc && dry) /* a run checks it when it opens the output, after the path */
        rc = rdsph_output_reference_check(&c, &err);
    if (rc) {
        rdsph_err_print(&err);
        rdsph_sim_fini(&s);
        rdsph_par_fini(&par);
        rdsph_case_fini(&c);
        return rc;
    }
    rdsph_sim_distribute(&s, &par);
    s.setup_wall = rdsph_wtime() - t_begin; /* the case and its plugins loaded too */
    FILE *info = quiet ? NULL : stdout;
    if (dry) {
        dry_run(&s, &c, file);
        rdsph_sim_fini(&s);
        rdsph_case_fini(&c);
        return 0;
    }
    const long planned = rdsph_sim_planned_steps(&s);
    double est = NAN, f0 = NAN; /* f0: the share measured before the steps */
    if (info) {
        printf("rdsph: %s%s%s\n", file, c.description[0] ? " — " : "", c.description);
        rdsph_sim_print_plan(&s, stdout);
        if (rdsph_par_on(&s.sc.L))
            rdsph_run_print_ranks(&par, &s.sc.L, stdout);
        if (!restart) {
            est = rdsph_run_print_estimate(&s, planned, 0, 0, &f0);
        }
        fflush(stdout);
    }
    if (restart && out && strcmp(restart, out)) {
        rdsph_cli_error("run", RDSPH_EINPUT,
                        "--restart %s continues in that file; -o %s names another "
                        "(drop -o)",
                        restart, out);
        rdsph_sim_fini(&s);
        rdsph_par_fini(&par);
        rdsph_case_fini(&c);
        return RDSPH_EINPUT;
    }
    if (restart)
        out = restart;
    const char *outfile = out ? out : c.outfile;
    rdsph_run_stats st;
    rc = rdsph_run_loop(&s, &c, outfile, restart != NULL, quiet, &st, NULL, NULL);
    if (rdsph_par_on(&s.sc.L))
        gather_stats(&s);
    /* every rank's peak memory (the ranks all print, rank 0's is seen) */
    const double all_hwm = rc ? 0 : rdsph_par_max(&s.sc.L, rdsph_run_peak_mib(), NULL);
    double halo_mb, halo_s;
    long halo_n;
    rdsph_par_traffic(&halo_mb, &halo_n, &halo_s);
    halo_mb /= 1e6;
    if (!rc && info)
        print_summary(&s, &c, &st, file, outfile, est, t_begin, all_hwm, halo_mb, halo_n, halo_s);
    if (!rc && !restart && !rdsph_par_on(&s.sc.L)) /* the calibration is of one process */
        rdsph_run_learn(&s, &st, f0);
    rdsph_sim_fini(&s);
    rdsph_par_fini(&par);
    rdsph_case_fini(&c);
    return rc;
}
