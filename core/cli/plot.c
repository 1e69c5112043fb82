/* plot.c — `rdsph plot`: the picture of an output, drawn by the Python
 * module rdsph.plot (numpy, h5py, matplotlib from Debian) that is
 * installed with rdsph, run by /usr/bin/python3 (or $RDSPH_PYTHON). */
#define _XOPEN_SOURCE 700 /* realpath */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "../util.h"
#include "cli.h"

#ifndef RDSPH_DATADIR
#define RDSPH_DATADIR ""
#endif
#ifndef RDSPH_SOURCE_ROOT
#define RDSPH_SOURCE_ROOT ""
#endif

/* The directory holding the rdsph Python package: beside the installed
 * command (share/rdsph/python), the configured data directory, then the
 * source tree of a build-tree command. */
int rdsph_cli_python_dir(char *dir, size_t len)
{
    char exe[1024], cand[3][1200];
    ssize_t l = readlink("/proc/self/exe", exe, sizeof exe - 1);
    int n = 0;
    if (l > 0) {
        exe[l] = 0;
        char *slash = strrchr(exe, '/');
        if (slash)
            *slash = 0;
        snprintf(cand[n++], sizeof cand[0], "%s/../share/rdsph/python", exe);
    }
    snprintf(cand[n++], sizeof cand[0], "%s/python", RDSPH_DATADIR);
    snprintf(cand[n++], sizeof cand[0], "%s/tools/python", RDSPH_SOURCE_ROOT);
    for (int i = 0; i < n; i++) {
        char probe[1300];
        snprintf(probe, sizeof probe, "%s/rdsph/plot.py", cand[i]);
        if (access(probe, R_OK) == 0) {
            char *r = realpath(cand[i], NULL);
            snprintf(dir, len, "%s", r ? r : cand[i]);
            free(r);
            return 0;
        }
    }
    return -1;
}

int rdsph_cli_python(const char *cmd, const char *module, char *const *args)
{
    char dir[1200];
    if (rdsph_cli_python_dir(dir, sizeof dir)) {
        return rdsph_cli_error(cmd, RDSPH_EFAIL,
                               "the rdsph Python package (rdsph/plot.py) is not installed beside "
                               "this rdsph (looked in share/rdsph/python)");
    }
    const char *py = getenv("RDSPH_PYTHON");
    if (!py || !*py)
        py = "/usr/bin/python3";
    if (access(py, X_OK) != 0) {
        return rdsph_cli_error(cmd, RDSPH_EFAIL,
                               "%s: %s (install the Debian packages python3, python3-numpy, "
                               "python3-h5py and python3-matplotlib, or set RDSPH_PYTHON)",
                               py, strerror(errno));
    }
    int n = 0;
    while (args[n])
        n++;
    char **av = calloc((size_t)n + 4, sizeof *av);
    const char *old = getenv("PYTHONPATH");
    char *path = malloc(strlen(dir) + (old ? strlen(old) : 0) + 2);
    if (!av || !path) {
        free(av), free(path);
        return RDSPH_EFAIL;
    }
    sprintf(path, "%s%s%s", dir, old && *old ? ":" : "", old && *old ? old : "");
    av[0] = (char *)py, av[1] = "-m", av[2] = (char *)module;
    for (int i = 0; i < n; i++)
        av[3 + i] = args[i];
    fflush(NULL);
    const pid_t pid = fork();
    if (pid == 0) {
        setenv("PYTHONPATH", path, 1);
        execv(py, av);
        rdsph_cli_error(cmd, RDSPH_EFAIL, "cannot run %s: %s", py, strerror(errno));
        _exit(RDSPH_EFAIL);
    }
    free(av), free(path);
    int status = 0;
    if (pid < 0 || waitpid(pid, &status, 0) < 0)
        return RDSPH_EFAIL;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

static const rdsph_cli_opt plot_opts[] = {
    {"output", 'o', 1, "PNG", "the picture (default: OUT.png)"},
    {"field", 'f', 0, "F", "C:SPECIES or G:SPECIES; repeatable"},
    {"time", 't', 0, "T", "the output nearest T (default: the last)"},
    {"dpi", 'd', 0, "N", "the picture's resolution (default 110)"},
    {NULL, 0, 0, NULL, NULL}};
const rdsph_cli_cmd rdsph_cli_plot_cmd = {
    "plot",
    "draw an output: maps and profiles of every species (PNG)",
    "OUT.h5",
    "Draws, from the HDF5 file alone, a map and profiles of every species\n"
    "(or of the fields named): bulk C where the species dissolves (other\n"
    "phases grey), Gamma on the interface.  2D: the whole domain; 3D: the\n"
    "lattice plane nearest the centre.  Profiles follow the output's\n"
    "natural axis (r about the centre of disks, annuli and spheres, z for\n"
    "slabs) at up to five output times (--time: one).  When the case named\n"
    "an output.reference, the reference is drawn as lines and its RMS\n"
    "difference printed.  Runs /usr/bin/python3 (or $RDSPH_PYTHON) with\n"
    "numpy, h5py and matplotlib.\n",
    plot_opts,
    NULL,
    rdsph_cli_plot};

int rdsph_cli_plot(int argc, char **argv)
{
    /* the options checked here, then handed to rdsph.plot in its own form */
    enum { MAXARG = 2 * 64 + 8 };
    char *args[MAXARG];
    const char *file = NULL;
    int n = 0;
    double v;
    long d;
    optind = 0;
    for (int ch; (ch = rdsph_cli_next(&rdsph_cli_plot_cmd, argc + 1, argv - 1)) != -1;) {
        if (n + 3 > MAXARG)
            return rdsph_cli_error("plot", RDSPH_EINPUT, "too many options (at most %d)",
                                   (MAXARG - 3) / 2 + 1);
        if (ch == 't' && rdsph_cli_double("plot", "--time", optarg, -HUGE_VAL, HUGE_VAL, &v))
            return RDSPH_EINPUT;
        if (ch == 'd' && rdsph_cli_long("plot", "--dpi", optarg, 10, 1000, &d))
            return RDSPH_EINPUT;
        static const char *const py[] = {"-o", "--field", "--time", "--dpi"};
        const char *k = ch == 'o'   ? py[0]
                        : ch == 'f' ? py[1]
                        : ch == 't' ? py[2]
                        : ch == 'd' ? py[3]
                                    : NULL;
        if (!k)
            return RDSPH_EINPUT;
        args[n++] = (char *)k, args[n++] = optarg;
    }
    if (optind != argc)
        return rdsph_cli_error("plot", RDSPH_EINPUT,
                               "give one output file (see 'rdsph help plot')");
    file = argv[optind - 1];
    memmove(args + 1, args, sizeof(char *) * (size_t)n);
    args[0] = (char *)file;
    args[n + 1] = NULL;
    return rdsph_cli_python("plot", "rdsph.plot", args);
}
