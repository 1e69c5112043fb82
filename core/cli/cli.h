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
/* The directory of the installed rdsph Python package (rdsph.read,
 * rdsph.plot), or -1. */
#include <stddef.h>
int rdsph_cli_python_dir(char *dir, size_t len);

#include "../integrate/sim.h"

/* What a run reports besides its output file. */
typedef struct rdsph_run_stats {
    double wall;              /* seconds of stepping and writing */
    int outputs;              /* outputs written */
    char xmf[1024];           /* the XDMF file beside the output */
    double flux[RDSPH_MAXSP]; /* surface mass gained per time over the last step */
} rdsph_run_stats;

/* SIGINT, SIGTERM and SIGHUP from now on set a flag that rdsph_run_loop
 * stops at (the state is written first, then it returns 128 + the
 * signal); rdsph_run_interrupted() returns the signal, or 0. */
void rdsph_run_catch_interrupt(void);
int rdsph_run_interrupted(void);

int rdsph_run_loop(rdsph_sim *s, const rdsph_case *c, const char *outfile, int resume, int quiet,
                   rdsph_run_stats *st, void (*on_output)(const rdsph_sim *s, void *arg),
                   void *arg);

#endif
