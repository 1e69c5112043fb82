/* cli.h — the rdsph subcommands. Each takes argc/argv after the subcommand
 * name and returns an exit code. */
#ifndef RDSPH_CLI_H
#define RDSPH_CLI_H

int rdsph_cli_plugins(int argc, char **argv);
int rdsph_cli_check_plugin(int argc, char **argv);
int rdsph_cli_new_plugin(int argc, char **argv);
int rdsph_cli_run(int argc, char **argv);
int rdsph_cli_profile(int argc, char **argv);
int rdsph_cli_series(int argc, char **argv);
int rdsph_cli_reference(int argc, char **argv);
int rdsph_cli_compare(int argc, char **argv);
int rdsph_cli_plot(int argc, char **argv);
int rdsph_cli_converge(int argc, char **argv);
int rdsph_cli_upscale(int argc, char **argv);
/* The directory of the installed rdsph Python package (rdsph.read,
 * rdsph.plot), or -1. */
#include <stddef.h>
int rdsph_cli_python_dir(char *dir, size_t len);
/* Run /usr/bin/python3 (or $RDSPH_PYTHON) -m MODULE ARGS... (NULL-ended)
 * with the package first on PYTHONPATH and wait; its exit status, or
 * RDSPH_EFAIL with a message naming `rdsph CMD` when it cannot run. */
int rdsph_cli_python(const char *cmd, const char *module, char *const *args);

/* A subcommand's options, one table that both the parser (rdsph_cli_next)
 * and the help (rdsph_cli_help, the manual page, shell completion) read:
 * the long name (--name), the key rdsph_cli_next returns for it (with
 * short set, -KEY too), the value's name (NULL: a flag) and its help
 * (lines joined by '\n'; NULL: an alias, not shown).  The table ends with a {NULL}. */
typedef struct rdsph_cli_opt {
    const char *name;
    int key, short_too;
    const char *value, *help;
} rdsph_cli_opt;
/* A subcommand: its name, one-line summary, positional arguments
 * ("CASE.yaml"), what it does (before the options), its options, what
 * follows them (signals, exit codes) and its function (argc/argv after the
 * name; returns an rdsph code). */
typedef struct rdsph_cli_cmd {
    const char *name, *summary, *args, *text;
    const rdsph_cli_opt *opts;
    const char *after;
    int (*fn)(int argc, char **argv);
} rdsph_cli_cmd;
#define RDSPH_CLI_MAXOPTS 32
/* getopt_long over argv (argv[0] the subcommand's name) with cmd's table:
 * the next option's key, -1 at the end, -2 after rdsph's message for an
 * unknown option or a missing value. */
int rdsph_cli_next(const rdsph_cli_cmd *cmd, int argc, char **argv);
/* The help of cmd, made from its table. */
#include <stdio.h>
void rdsph_cli_help(const rdsph_cli_cmd *cmd, FILE *f);
extern const rdsph_cli_cmd rdsph_cli_run_cmd, rdsph_cli_compare_cmd, rdsph_cli_converge_cmd,
    rdsph_cli_upscale_cmd, rdsph_cli_plugins_cmd, rdsph_cli_check_plugin_cmd,
    rdsph_cli_new_plugin_cmd, rdsph_cli_profile_cmd, rdsph_cli_plot_cmd, rdsph_cli_series_cmd,
    rdsph_cli_reference_cmd;

/* Options (opts.c).  rdsph_cli_getopt is getopt_long over argv (argv[0]
 * the subcommand's name) that prints rdsph's message for an unknown option
 * or a missing value and returns -2 then. */
#include <getopt.h>
int rdsph_cli_getopt(const char *cmd, int argc, char **argv, const char *shortopts,
                     const struct option *longopts);
/* An error of subcommand cmd (NULL: rdsph itself), "rdsph CMD: error:
 * MESSAGE", through rdsph's one error type and formatter (util.h); returns
 * code. */
int rdsph_cli_error(const char *cmd, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* Strict numbers: the whole text, finite, within [lo, hi]; else a message
 * naming cmd, the option, the bounds and the value, and -1. */
int rdsph_cli_double(const char *cmd, const char *opt, const char *val, double lo, double hi,
                     double *out);
int rdsph_cli_long(const char *cmd, const char *opt, const char *val, long lo, long hi, long *out);
/* nmin..nmax numbers separated by sep; returns the count or -1. */
int rdsph_cli_list(const char *cmd, const char *opt, const char *val, char sep, int nmin, int nmax,
                   double *out);
/* 0 if path can be read, else "rdsph CMD: error: PATH: REASON (the WHAT)". */
int rdsph_cli_file(const char *cmd, const char *what, const char *path);
/* A JSON string, escaped (a byte that is not UTF-8 as U+FFFD; plugins.c). */
#include <stdio.h>
void rdsph_cli_json_str(FILE *f, const char *s);
/* A JSON number, or null where it is not finite (plugins.c). */
void rdsph_cli_json_num(FILE *f, double v);

#include "../integrate/sim.h"

/* A case file's model, "CASE.yaml:ENTRY" (an interface or a bulk
 * reaction, a plugin or a mechanism): the case stays loaded while the
 * model is in use. */
typedef struct rdsph_cli_case_model {
    rdsph_case c;
    int loaded;
    const double *params;
} rdsph_cli_case_model;
/* Whether spec is CASE.yaml:ENTRY (or .yml), the file into file; the
 * opener of such a model for the battery (u: an rdsph_cli_case_model). */
int rdsph_cli_case_spec(const char *spec, char *file, size_t len, const char **entry);
int rdsph_cli_case_model_open(void *u, const char *spec, rdsph_plugin **pl, rdsph_err *err);
void rdsph_cli_case_model_close(void *u, rdsph_plugin *pl);

/* What a run reports besides its output file. */
typedef struct rdsph_run_stats {
    double wall;              /* seconds of stepping and writing */
    int outputs;              /* outputs written */
    char xmf[1024];           /* the XDMF file beside the output */
    double flux[RDSPH_MAXSP]; /* surface mass gained per time over the last step */
    double output_seconds;    /* of writing the outputs after the first */
    double open_seconds;      /* of creating the file (or reopening it) and the first output */
} rdsph_run_stats;

/* SIGINT, SIGTERM and SIGHUP from now on set a flag that rdsph_run_loop
 * stops at (the state is written first, then it returns 128 + the
 * signal); rdsph_run_interrupted() returns the signal, or 0. */
void rdsph_run_catch_interrupt(void);
/* Clear the flag (a new command in the same process). */
void rdsph_run_reset_interrupt(void);
int rdsph_run_interrupted(void);

int rdsph_run_loop(rdsph_sim *s, const rdsph_case *c, const char *outfile, int resume, int quiet,
                   rdsph_run_stats *st, void (*on_output)(const rdsph_sim *s, void *arg),
                   void *arg);

/* The run summary's parts (run_report.c): round-off set to zero and Gamma
 * below its floor; "12.3 s", "4 min 10 s", "2 h 5 min" (a static buffer);
 * the peak resident memory in MiB; the ranks' shares; where the time went. */
void rdsph_run_positivity_report(const rdsph_sim *s);
const char *rdsph_run_fmt_seconds(double t);
/* The wall-time estimate of the run of s in `steps` steps, set-up
 * included, printed (a dry run's after its calibration of `spent`
 * seconds: for the machine as loaded then, and idle; a run's measures the
 * machine's load first, into s->share and *probed, where the estimate is
 * over 1 s);
 * the total, or NaN without a calibration. */
double rdsph_run_print_estimate(rdsph_sim *s, long steps, int dry, double spent, double *probed);
/* Feed the run's measured costs to the calibration cache, with the share
 * of the machine the stepping got (f0: measured before it, NaN if not). */
void rdsph_run_learn(rdsph_sim *s, const rdsph_run_stats *st, double f0);
double rdsph_run_peak_mib(void);
struct rdsph_par;
void rdsph_run_print_ranks(const struct rdsph_par *par, const rdsph_lattice *L, FILE *f);
void rdsph_run_time_report(const rdsph_sim *s, double total, const rdsph_run_stats *st);

#endif
