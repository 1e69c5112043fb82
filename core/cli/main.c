/* main.c — the rdsph command: subcommand dispatch, help and version. */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <rdsph/rdsph.h>

#include "../util.h"
#include "cli.h"

static const rdsph_cli_cmd help_cmd = {
    "help",
    "show help for a subcommand",
    "[SUBCOMMAND]",
    "Without SUBCOMMAND: the list of subcommands.  'rdsph SUBCOMMAND --help'\n"
    "says the same as 'rdsph help SUBCOMMAND'.  Each subcommand's help, its\n"
    "options, the manual page (rdsph help --man) and shell completion\n"
    "(rdsph help --complete [SUBCOMMAND]) are made from one table of its\n"
    "options, the one its parser reads.\n",
    NULL,
    NULL,
    NULL};
static const rdsph_cli_cmd version_cmd = {"version", "print version and git revision",
                                          "",        "'rdsph --version' says the same.\n",
                                          NULL,      NULL,
                                          NULL};

static const rdsph_cli_cmd *const commands[] = {
    &rdsph_cli_run_cmd,
    &rdsph_cli_compare_cmd,
    &rdsph_cli_converge_cmd,
    &rdsph_cli_upscale_cmd,
    &rdsph_cli_plugins_cmd,
    &rdsph_cli_check_plugin_cmd,
    &rdsph_cli_new_plugin_cmd,
    &rdsph_cli_profile_cmd,
    &rdsph_cli_plot_cmd,
    &rdsph_cli_series_cmd,
    &rdsph_cli_reference_cmd,
    &help_cmd,
    &version_cmd,
};
#define NCOMMANDS ((int)(sizeof commands / sizeof commands[0]))

static void usage(FILE *f)
{
    fprintf(f,
            "rdsph %s — SPH reaction-diffusion with interfacial chemistry\n\n"
            "usage: rdsph SUBCOMMAND [ARGS]\n\nsubcommands:\n",
            rdsph_version());
    for (int i = 0; i < NCOMMANDS; i++)
        fprintf(f, "  %-13s %s\n", commands[i]->name, commands[i]->summary);
    fprintf(f, "\n'rdsph help SUBCOMMAND' tells more.\n");
}

static const rdsph_cli_cmd *find(const char *name)
{
    for (int i = 0; i < NCOMMANDS; i++)
        if (strcmp(commands[i]->name, name) == 0)
            return commands[i];
    return NULL;
}

static int unknown(const char *name)
{
    const char *names[NCOMMANDS];
    for (int i = 0; i < NCOMMANDS; i++)
        names[i] = commands[i]->name;
    char hint[128];
    return rdsph_cli_error(NULL, RDSPH_EINPUT, "unknown subcommand '%s'%s; 'rdsph help' lists them",
                           name, rdsph_did_you_mean(hint, sizeof hint, name, names, NCOMMANDS));
}

/* roff-escape a line: backslashes, and a leading dot or quote */
static void roff(FILE *f, const char *line, size_t len)
{
    if (len && (line[0] == '.' || line[0] == '\''))
        fputs("\\&", f);
    for (size_t i = 0; i < len; i++) {
        if (line[i] == '\\')
            fputs("\\e", f);
        else if (line[i] == '-')
            fputs("\\-", f);
        else
            fputc(line[i], f);
    }
    fputc('\n', f);
}

/* The manual page rdsph(1), made from the subcommands' help texts. */
static int man_page(FILE *f)
{
    fprintf(f, ".TH RDSPH 1 \"\" \"rdsph %s\" \"User Commands\"\n", rdsph_version());
    fprintf(f, ".SH NAME\nrdsph \\- SPH reaction\\-diffusion with interfacial chemistry\n");
    fprintf(f, ".SH SYNOPSIS\n.B rdsph\n.I SUBCOMMAND\n[\\fIARGS\\fR]\n");
    fprintf(f, ".SH DESCRIPTION\nrdsph solves multi\\-species reaction\\-diffusion with "
               "reactions at interfaces, discretised with smoothed particle hydrodynamics on a "
               "lattice of particles.  Cases are YAML files; reaction models are plugins "
               "(shared objects).\n");
    fprintf(f, ".SH SUBCOMMANDS\n");
    for (int i = 0; i < NCOMMANDS; i++) {
        fprintf(f, ".SS %s \\- ", commands[i]->name);
        roff(f, commands[i]->summary, strlen(commands[i]->summary));
        fprintf(f, ".nf\n");
        char *text = NULL;
        size_t len = 0;
        FILE *m = open_memstream(&text, &len);
        if (!m)
            return RDSPH_EFAIL;
        rdsph_cli_help(commands[i], m);
        if (fclose(m) || !text) {
            free(text);
            return RDSPH_EFAIL;
        }
        const char *p = strstr(text, "\n\n"); /* past "NAME: SUMMARY" */
        for (p = p ? p + 2 : text; *p;) {
            const char *e = strchr(p, '\n');
            const size_t l = e ? (size_t)(e - p) : strlen(p);
            roff(f, p, l);
            p += l + (e ? 1 : 0);
        }
        free(text);
        fprintf(f, ".fi\n");
    }
    fprintf(f, ".SH ENVIRONMENT\n.TP\n.B RDSPH_PLUGIN_PATH\nColon\\-separated directories "
               "searched for reaction plugins before ~/.local/lib/rdsph/plugins and the "
               "installed plugin directory.\n.TP\n.B OMP_NUM_THREADS\nThreads when neither "
               "\\-\\-threads nor time.threads is given.\n.TP\n.B RDSPH_PYTHON\nThe Python "
               "interpreter of rdsph plot (default /usr/bin/python3).\n");
    fprintf(f, ".SH EXIT STATUS\n0 success, 1 I/O failure, 2 bad input, 3 numerical failure, "
               "4 a plugin ended the process, 5 out of memory, 128 + N on signal N.\n");
    fprintf(f, ".SH FILES\nThe case format, output format and plugin guide are installed "
               "in share/doc/rdsph.\n");
    return 0;
}

/* Words for shell completion: the subcommands, or the options of one. */
static int complete(const char *sub)
{
    if (!sub) {
        for (int i = 0; i < NCOMMANDS; i++)
            printf("%s\n", commands[i]->name);
        return 0;
    }
    const rdsph_cli_cmd *s = find(sub);
    if (!s)
        return RDSPH_EINPUT;
    for (const rdsph_cli_opt *o = s->opts; o && o->name; o++) {
        if (o->short_too)
            printf("-%c\n", (char)o->key);
        printf("--%s\n", o->name);
    }
    printf("--help\n");
    return 0;
}

static int cli_main(int argc, char **argv);

/* The command, with the interrupt handlers it installs put back after it
 * (rdsph_cli_main may run inside another program: rdsph.compare from
 * Python), and the interrupt flag of an earlier run cleared. */
int rdsph_cli_main(int argc, char **argv)
{
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
    struct sigaction old[3];
    for (int k = 0; k < 3; k++)
        sigaction(sigs[k], NULL, &old[k]);
    rdsph_run_reset_interrupt();
    const int rc = cli_main(argc, argv);
    for (int k = 0; k < 3; k++)
        sigaction(sigs[k], &old[k], NULL);
    return rc;
}

static int cli_main(int argc, char **argv)
{
    gsl_set_error_handler_off(); /* GSL status codes become ours */
    if (argc < 2) {
        usage(stderr);
        return RDSPH_EINPUT;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "version") == 0) {
        printf("rdsph %s (revision %s)\n", rdsph_version(), rdsph_revision());
        return 0;
    }
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
        const char *what = argc > 2 ? argv[2] : NULL;
        if (what && (!strcmp(what, "--help") || !strcmp(what, "-h")))
            what = "help";
        if (what && !strcmp(what, "--man"))
            return man_page(stdout);
        if (what && !strcmp(what, "--complete"))
            return complete(argc > 3 ? argv[3] : NULL);
        if (what) {
            const rdsph_cli_cmd *s = find(what);
            if (!s)
                return unknown(what);
            rdsph_cli_help(s, stdout);
            return 0;
        }
        usage(stdout);
        return 0;
    }
    const rdsph_cli_cmd *s = find(cmd);
    if (!s || !s->fn)
        return unknown(cmd);
    for (int i = 2; i < argc && strcmp(argv[i], "--"); i++)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            rdsph_cli_help(s, stdout);
            return 0;
        }
    return rdsph_exit_status(s->fn(argc - 2, argv + 2)); /* the exit status from the code */
}
