/* main.c — the rdsph command: subcommand dispatch, help and version. */
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <rdsph/rdsph.h>

#include "../util.h"
#include "cli.h"

typedef struct subcommand {
    const char *name;
    int (*fn)(int argc, char **argv);
    const char *summary;
    const char *usage;
} subcommand;

static const subcommand commands[] = {
    {"run", rdsph_cli_run, "run a case file",
     "rdsph run CASE.yaml [-o OUT.h5] [--set KEY=VALUE]... [--dry-run] [--restart OUT.h5]\n"
     "          [--threads N] [--quiet]\n"
     "\n"
     "Validates CASE.yaml, loads its reaction plugins, rasterises its\n"
     "geometry, prints the plan (effects, particle counts, memory, dt) and\n"
     "time-steps it, writing HDF5 (and an XDMF file beside it).\n"
     "  -o OUT.h5        output file (default: output.file of the case)\n"
     "  --set KEY=VALUE  override a value; KEY is the dotted path in the\n"
     "                   case file, sequence entries addressed by name,\n"
     "                   e.g. --set species.A.diffusivity.gas=0.5\n"
     "  --dry-run        print the resolved case and the plan, and the estimated\n"
     "                   wall time (calibrated on the case in a few steps, kept\n"
     "                   in ~/.cache/rdsph); nothing is written\n"
     "  --restart OUT.h5 continue in OUT.h5 from its last complete output (an\n"
     "                   interrupted run, or time.end raised); the result is\n"
     "                   bitwise that of an uninterrupted run\n"
     "  --threads N      OpenMP threads (default: time.threads of the case, else\n"
     "                   OMP_NUM_THREADS, else every core); results are bitwise\n"
     "                   the same for every N\n"
     "  -q, --quiet      print only errors: no plan, progress or summary\n"
     "SIGINT, SIGTERM and SIGHUP stop the run at the next step: the state is\n"
     "written as a last output (a second signal waits for the write).  With\n"
     "time.checkpoint_every: SECONDS the state is also written every SECONDS\n"
     "of wall time.  Every output holds the whole state.\n"
     "Exit codes: 0 ok, 1 I/O failure, 2 bad input, 3 numerical failure,\n"
     "128 + N on signal N (SIGINT 130, SIGTERM 143, SIGHUP 129).\n"},
    {"compare", rdsph_cli_compare, "run a case's variants on one geometry and compare them",
     "rdsph compare CASE.yaml [-o DIR] [--variant NAME:KEY=VALUE[;KEY=VALUE...]]...\n"
     "          [--set KEY=VALUE]... [--threads N] [--quiet]\n"
     "\n"
     "Runs every variant of CASE.yaml: the entries of its 'variants:' section\n"
     "({name: NAME, set: {KEY: VALUE, ...}}, KEY as for --set) and those given\n"
     "with --variant (which add a variant, or replace the file's of that name).\n"
     "All are validated before anything is written.  Variants that keep the\n"
     "geometry (dimension, dx, kernel, domain, phases, geometry) share one\n"
     "lattice, phase map and interface bands.  Writes DIR/NAME.h5 per variant\n"
     "(a normal output), DIR/summary.csv (per species: bulk and surface mass,\n"
     "mean Gamma, flux into the interface at the end, RMS difference of C from\n"
     "the first variant; wall seconds), DIR/series.csv, DIR/profiles.csv and\n"
     "the pictures DIR/series.png and DIR/profiles.png.\n"
     "  -o DIR           output directory (default: CASE-compare)\n"
     "  --set KEY=VALUE  override applied to every variant, before its own\n"
     "  --threads N      OpenMP threads, as for run\n"
     "  -q, --quiet      print only errors\n"
     "Exit codes: 0 ok, 2 bad input (nothing written), 3 numerical failure,\n"
     "128 + N on signal N (SIGINT 130, SIGTERM 143, SIGHUP 129): the variants\n"
     "already finished are complete.\n"},
    {"converge", rdsph_cli_converge, "what accuracy costs: the case on a ladder of dx",
     "rdsph converge CASE.yaml [--dx LIST | --levels N] [--field C:SP|G:SP]...\n"
     "          [--target ERR[%]] [--csv FILE] [-o DIR] [--set KEY=VALUE]... [--threads N]\n"
     "\n"
     "Runs the case at every spacing of the ladder (default: three levels,\n"
     "halving dx, the case's dx in the middle), compares each level with the\n"
     "finest on its own particles (the finest interpolated to them: cubic\n"
     "Lagrange, linear next to walls; Gamma: the area-weighted mean of the\n"
     "fine band in the coarse particle's cell), and estimates per field and\n"
     "output time the observed order and the error of every level by\n"
     "Richardson extrapolation (RMS over the particles that evolve; held\n"
     "particles and reservoirs excluded).  Prints a table, writes CSV rows\n"
     "dx,time,particles,steps,wall_s,error_estimate,observed_order,field,...\n"
     "and draws error against wall time.  Says when the ladder is not in the\n"
     "asymptotic range.  With an output.reference the true error is printed\n"
     "beside the estimate.\n"
     "  --dx LIST        the spacings, e.g. 0.1,0.05,0.025 (at least three)\n"
     "  --levels N       N halving levels (3..8) about the case's dx\n"
     "  --field F        C:SPECIES or G:SPECIES (default: every field)\n"
     "  --target ERR     predict dx and run time for this error (in the\n"
     "                   field's units, or ERR% of its range)\n"
     "  --csv FILE       the CSV (default DIR/converge.csv)\n"
     "  -o DIR           outputs of the levels, CSV, picture (default\n"
     "                   CASE-converge)\n"},
    {"upscale", rdsph_cli_upscale, "effective properties of a structure: D_eff, tortuosity, areas",
     "rdsph upscale CASE.yaml [-o RESULT.json] [--species NAME] [--axes xyz]\n"
     "          [--tolerance R] [--iterations N] [--field DIR] [--no-surfaces] [--uptake]\n"
     "          [--periodic]\n"
     "          [--set KEY=VALUE]... [--threads N] [-q]\n"
     "\n"
     "For each axis, the steady state of the species with C = 1 held on the\n"
     "axis' low face and C = 0 on its high face, mirrors (no flux) on the other\n"
     "faces, the case's geometry and diffusivities and none of its chemistry\n"
     "(conjugate gradients with a multigrid preconditioner, on the stepping\n"
     "operator itself).  Prints and writes the effective diffusivity\n"
     "D_eff = F L / A, the tortuosity factor tau = porosity D / D_eff\n"
     "(TauFactor's definition), the porosity, the percolating fraction of the\n"
     "pores, the closed pores (count, volume) and each interface's specific\n"
     "surface area from its band (eq. (7)).  docs/upscaling.md.\n"
     "  -o FILE          the results as JSON\n"
     "  --species NAME   the species (default: the first)\n"
     "  --axes LETTERS   the axes solved (default: all)\n"
     "  --tolerance R    relative residual of the solves (default 1e-7)\n"
     "  --iterations N   at most N iterations a solve (default 2000)\n"
     "  --field DIR      the steady states as DIR/upscale-x.h5 (and .xmf) ...\n"
     "  --periodic       the other faces periodic instead of mirrors (the case\n"
     "                   must have no interfaces in these solves: they are\n"
     "                   removed; the structure is taken as periodic)\n"
     "  --no-surfaces    skip the interfaces' areas (their bands' set-up)\n"
     "  --uptake         also run the case's chemistry as written to time.end and\n"
     "                   fit the volume-averaged uptake q_inf (1 - exp(-k t)):\n"
     "                   the effective capacity and rate, with and without\n"
     "                   surface diffusion\n"
     "  --set KEY=VALUE  override a case value first (as for run)\n"
     "Exit codes: 0 ok, 1 I/O or out of memory, 2 bad input, 3 a solve that\n"
     "did not converge.\n"},
    {"plugins", rdsph_cli_plugins, "list the reaction models found, or show one",
     "rdsph plugins [NAME|PATH|CASE.yaml:ENTRY] [--json]\n"
     "\n"
     "Without NAME: one line a model in the plugin search path (name,\n"
     "version, slots, summary, file).  With NAME (or the path of a .so): that\n"
     "model in full: file, species slots and what they read, parameters\n"
     "(default, bounds, unit, meaning), the coupling matrix, a declared\n"
     "equilibrium.  The search path: $RDSPH_PLUGIN_PATH (colon-separated),\n"
     "~/.local/lib/rdsph/plugins, the installed plugin directory.  With\n"
     "CASE.yaml:ENTRY: the model of that interface or reaction of a case file;\n"
     "for a mechanism also its species, reactions, rate laws and conservation\n"
     "laws (docs/mechanisms.md).\n"
     "  --json           the same as JSON (the form is in the installed\n"
     "                   docs, share/doc/rdsph/plugins-json.md)\n"},
    {"check-plugin", rdsph_cli_check_plugin, "run the conformance battery on a plugin",
     "rdsph check-plugin NAME|PATH|CASE.yaml:ENTRY [--json]\n"
     "\n"
     "Loads the model and runs every conformance check (loader checks,\n"
     "Jacobian against finite differences at 1000 random states, coupling\n"
     "honesty, finite outputs, block-size and thread independence, declared\n"
     "equilibrium).  One PASS/FAIL line per check; exit 0 only if all pass.\n"
     "CASE.yaml:ENTRY checks the model of a case file's interface or reaction\n"
     "(a plugin or a mechanism written as equations).\n"},
    {"new-plugin", rdsph_cli_new_plugin, "write a skeleton reaction plugin",
     "rdsph new-plugin NAME [DIR] [--kind wall|bulk | --from CASE.yaml:ENTRY]\n"
     "\n"
     "Writes DIR/NAME.c (default DIR: ./NAME) with a worked example and its\n"
     "Jacobian, and a Makefile that builds NAME.so with pkg-config --cflags\n"
     "rdsph.  Then: make && rdsph check-plugin ./NAME.so\n"
     "  (no --kind)   a one-slot wall model in contract-1 form (one source S)\n"
     "  --kind wall   a wall model of contract 2: J and R per slot, a\n"
     "                surface-only product, a conservation law\n"
     "  --kind bulk   a bulk model (reactions: in a phase): A <=> B\n"
     "  --from CASE.yaml:ENTRY  the C plugin equivalent to that entry's\n"
     "                mechanism (bitwise the same results, Jacobian included)\n"},
    {"profile", rdsph_cli_profile, "print a binned profile of a field as CSV",
     "rdsph profile OUT.h5 --axis r|x|y|z --field C:SPECIES|G:SPECIES\n"
     "          [--time T] [--bins N] [--center X,Y[,Z]]\n"
     "\n"
     "Bins the field over particles that carry it (bulk C over particles\n"
     "where the species is soluble, G over interface particles, area\n"
     "weighted) along the axis; r is the distance from --center (default\n"
     "the domain centre), in the x-y plane in 3D.  Prints 'r,C:A' style CSV\n"
     "at the output time nearest T (default the last).\n"},
    {"plot", rdsph_cli_plot, "draw an output: maps and profiles of every species (PNG)",
     "rdsph plot OUT.h5 [-o PNG] [--field C:SPECIES|G:SPECIES]... [--time T] [--dpi N]\n"
     "\n"
     "Draws, from the HDF5 file alone, a map and profiles of every species\n"
     "(or of the fields named): bulk C where the species dissolves (other\n"
     "phases grey), Gamma on the interface.  2D: the whole domain; 3D: the\n"
     "lattice plane nearest the centre.  Profiles follow the output's\n"
     "natural axis (r about the centre of disks, annuli and spheres, z for\n"
     "slabs) at up to five output times (--time: one).  When the case named\n"
     "an output.reference, the reference is drawn as lines and its RMS\n"
     "difference printed.  Runs /usr/bin/python3 (or $RDSPH_PYTHON) with\n"
     "numpy, h5py and matplotlib.\n"
     "  -o PNG           the picture (default: OUT.png)\n"
     "  --field F        C:SPECIES or G:SPECIES; repeatable\n"
     "  --time T         the output nearest T (default: the last)\n"},
    {"series", rdsph_cli_series, "print mass totals over time as CSV",
     "rdsph series OUT.h5 [--interface NAME] [--outputs]\n"
     "\n"
     "Prints the output's time series (output.series_every: 500 rows to the\n"
     "end by default, independent of the field outputs): time, step, per\n"
     "species the bulk and surface mass and the inflow, per interface and\n"
     "species the surface mass, uptake, release, the surface's gain and what\n"
     "was converted, and the inflow through each fixed face, flux face and\n"
     "reservoir.\n"
     "  --interface NAME only that interface's columns (with time and step)\n"
     "  --outputs        one row per field output instead: time, per species\n"
     "                   bulk mass, surface mass and mean surface concentration\n"
     "                   (what older outputs, without a series, give)\n"},
    {"reference", rdsph_cli_reference, "print an analytic or ODE reference as CSV",
     "rdsph reference cylinder --D D [--K K] [--Ceq C] [--q0 Q] [--r R0:R1:N] --t T1,T2,...\n"
     "rdsph reference sphere   (the same options as cylinder)\n"
     "rdsph reference competitive [--k K1o,K2o,K1c,K2c] [--n 2,3] [--C Co,Cc] --t T1,...\n"
     "\n"
     "cylinder: the hollow-cylinder solution (Carslaw & Jaeger) for a < r < b\n"
     "(--a 1 --b 2 --C0 1 by default) with C(b) = C0, C(r,0) = 0 and the wall\n"
     "condition D dC/dr = K (C - Ceq) + q0 at r = a.  sphere: the same in the\n"
     "spherical shell a < r < b (3D).  competitive: eq. (15) and eq. (16)\n"
     "at constant bulk concentrations by GSL odeiv2 (rtol 1e-12).\n"},
    {"help", NULL, "show help for a subcommand",
     "rdsph help [SUBCOMMAND]\n"
     "\n"
     "Without SUBCOMMAND: the list of subcommands.  'rdsph SUBCOMMAND --help'\n"
     "says the same as 'rdsph help SUBCOMMAND'.  The manual page (man rdsph)\n"
     "is made from these texts.\n"},
    {"version", NULL, "print version and git revision", "rdsph --version\n"},
};
#define NCOMMANDS ((int)(sizeof commands / sizeof commands[0]))

static void usage(FILE *f)
{
    fprintf(f,
            "rdsph %s — SPH reaction-diffusion with interfacial chemistry\n\n"
            "usage: rdsph SUBCOMMAND [ARGS]\n\nsubcommands:\n",
            rdsph_version());
    for (int i = 0; i < NCOMMANDS; i++)
        fprintf(f, "  %-13s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\n'rdsph help SUBCOMMAND' tells more.\n");
}

static const subcommand *find(const char *name)
{
    for (int i = 0; i < NCOMMANDS; i++)
        if (strcmp(commands[i].name, name) == 0)
            return &commands[i];
    return NULL;
}

static int unknown(const char *name)
{
    const char *names[NCOMMANDS];
    for (int i = 0; i < NCOMMANDS; i++)
        names[i] = commands[i].name;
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
        fprintf(f, ".SS %s \\- ", commands[i].name);
        roff(f, commands[i].summary, strlen(commands[i].summary));
        fprintf(f, ".nf\n");
        for (const char *p = commands[i].usage; *p;) {
            const char *e = strchr(p, '\n');
            const size_t l = e ? (size_t)(e - p) : strlen(p);
            roff(f, p, l);
            p += l + (e ? 1 : 0);
        }
        fprintf(f, ".fi\n");
    }
    fprintf(f, ".SH ENVIRONMENT\n.TP\n.B RDSPH_PLUGIN_PATH\nColon\\-separated directories "
               "searched for reaction plugins before ~/.local/lib/rdsph/plugins and the "
               "installed plugin directory.\n.TP\n.B OMP_NUM_THREADS\nThreads when neither "
               "\\-\\-threads nor time.threads is given.\n.TP\n.B RDSPH_PYTHON\nThe Python "
               "interpreter of rdsph plot (default /usr/bin/python3).\n");
    fprintf(f, ".SH EXIT STATUS\n0 success, 1 I/O failure, 2 bad input, 3 numerical failure, "
               "128 + N on signal N.\n");
    fprintf(f, ".SH FILES\nThe case format, output format and plugin guide are installed "
               "in share/doc/rdsph.\n");
    return 0;
}

/* Words for shell completion: the subcommands, or the options of one. */
static int complete(const char *sub)
{
    if (!sub) {
        for (int i = 0; i < NCOMMANDS; i++)
            printf("%s\n", commands[i].name);
        return 0;
    }
    const subcommand *s = find(sub);
    if (!s)
        return RDSPH_EINPUT;
    /* every "--word" and "-x" of the usage text, once */
    char seen[4096] = " ";
    for (const char *p = s->usage; *p; p++) {
        if (*p != '-' || (p > s->usage && p[-1] != ' ' && p[-1] != '[' && p[-1] != '\n'))
            continue;
        const char *q = p;
        while (*q == '-' || (*q >= 'a' && *q <= 'z') || (*q >= '0' && *q <= '9') ||
               (*q >= 'A' && *q <= 'Z'))
            q++;
        char w[64];
        snprintf(w, sizeof w, " %.*s ", (int)(q - p), p);
        if (q - p >= 2 && !strstr(seen, w) && strlen(seen) + strlen(w) < sizeof seen) {
            strcat(seen, w + 1);
            printf("%.*s\n", (int)(q - p), p);
        }
        p = q - 1;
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
            const subcommand *s = find(what);
            if (!s)
                return unknown(what);
            printf("%s: %s\n\nusage: %s", s->name, s->summary, s->usage);
            return 0;
        }
        usage(stdout);
        return 0;
    }
    const subcommand *s = find(cmd);
    if (!s || !s->fn)
        return unknown(cmd);
    for (int i = 2; i < argc && strcmp(argv[i], "--"); i++)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            printf("%s: %s\n\nusage: %s", s->name, s->summary, s->usage);
            return 0;
        }
    return rdsph_exit_status(s->fn(argc - 2, argv + 2)); /* the exit status from the code */
}
