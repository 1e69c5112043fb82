/* compare.c — `rdsph compare`: run the variants of a case on one geometry
 * and tabulate and draw how they differ.
 *
 * Variants come from the case file's `variants:` section and from
 * --variant NAME:KEY=VALUE[;KEY=VALUE...] (which adds a variant, or
 * replaces the file's of that name).  All are validated before anything
 * is written.  Variants whose geometry key is equal (dimension, dx, kernel,
 * domain, phases, geometry) share one lattice, phase map, stencil and the
 * interface bands with their areas (rdsph_shared); each writes
 * DIR/NAME.h5, a normal rdsph output.  Then DIR/summary.csv (one row per
 * variant), DIR/series.csv and DIR/profiles.csv, and the pictures
 * DIR/series.png and DIR/profiles.png drawn from them by compare-plot. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "../case/case.h"
#include "../io/output.h"
#include "cli.h"
#include "compare.h"

#define MAXVAR  32
#define MAXSETS 32

typedef struct variant {
    char name[RDSPH_NAMELEN];
    int in_file;               /* apply the file's settings */
    char *spec;                /* the --variant argument (owned copy), or NULL */
    const char *sets[MAXSETS]; /* command-line KEY=VALUE, pointing into spec */
    int nsets;
    rdsph_case c;
    int loaded;
    int group; /* index of its shared geometry */
    /* results */
    double bulk[RDSPH_MAXSP], surf[RDSPH_MAXSP], gamma[RDSPH_MAXSP], flux[RDSPH_MAXSP];
    double rms[RDSPH_MAXSP], wall;
    int nchem; /* the chemistry's columns (integrate/ledger.c) at the end */
    char (*chem_name)[RDSPH_LEDGER_NAME];
    double *chem_val;
} variant;

/* The chemistry columns of every variant, in order of first appearance
 * (variants may differ in their models): up to max names in cols. */
static int chem_union(const variant *v, int nv, const char **cols, int max)
{
    int n = 0;
    for (int k = 0; k < nv; k++)
        for (int q = 0; q < v[k].nchem; q++) {
            int seen = 0;
            for (int j = 0; j < n && !seen; j++)
                seen = !strcmp(cols[j], v[k].chem_name[q]);
            if (!seen && n < max)
                cols[n++] = v[k].chem_name[q];
        }
    return n;
}

/* summary.csv's chemistry columns: the header, or a variant's values
 * (empty where its models have no such column) */
static void chem_csv(FILE *f, const variant *v, const char **cols, int n)
{
    for (int j = 0; j < n; j++) {
        if (!v) {
            fprintf(f, ",%s", cols[j]);
            continue;
        }
        int q = 0;
        while (q < v->nchem && strcmp(cols[j], v->chem_name[q]))
            q++;
        if (q < v->nchem)
            fprintf(f, ",%.10g", v->chem_val[q]);
        else
            fputs(",", f);
    }
}

/* "NAME:KEY=VALUE;KEY=VALUE" into v; 0 or an error message on stderr. */
static int parse_variant_arg(const char *arg, variant *v)
{
    memset(v, 0, sizeof *v);
    const char *colon = strchr(arg, ':');
    size_t nl = colon ? (size_t)(colon - arg) : 0;
    if (!colon || nl == 0 || nl >= RDSPH_NAMELEN) {
        return rdsph_cli_error("compare", RDSPH_EINPUT,
                               "--variant '%s': expected NAME:KEY=VALUE[;KEY=VALUE...]", arg);
    }
    memcpy(v->name, arg, nl);
    if (!rdsph_name_valid(v->name, RDSPH_NAME_DASH)) {
        return rdsph_cli_error("compare", RDSPH_EINPUT,
                               "--variant '%s': the name '%s' is not valid: use letters, "
                               "digits, '_' or '-', starting with a letter",
                               arg, v->name);
    }
    v->spec = rdsph_strdup(colon + 1);
    if (!v->spec)
        return rdsph_cli_error("compare", RDSPH_ENOMEM, "out of memory");
    char *save = NULL;
    for (char *p = strtok_r(v->spec, ";", &save); p; p = strtok_r(NULL, ";", &save)) {
        if (v->nsets == MAXSETS) {
            return rdsph_cli_error("compare", RDSPH_EINPUT, "--variant '%s': more than %d settings",
                                   arg, MAXSETS);
        }
        v->sets[v->nsets++] = p;
    }
    return 0;
}

static int mkdirs(const char *dir)
{
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", dir);
    for (char *p = buf + 1; *p; p++)
        if (*p == '/') {
            *p = 0;
            if (mkdir(buf, 0777) && errno != EEXIST)
                return -1;
            *p = '/';
        }
    return mkdir(buf, 0777) && errno != EEXIST ? -1 : 0;
}

/* The pictures: compare-plot next to the sources (build tree) or in the
 * installed data directory, run by Debian's python3. */
static void draw(const char *dir)
{
    /* beside the installed command first (relocatable installs), then the
     * configured data directory, then the source tree of a build */
    char rel[1200] = "";
    char exe[1024];
    ssize_t l = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (l > 0) {
        exe[l] = 0;
        char *slash = strrchr(exe, '/');
        if (slash) {
            *slash = 0;
            snprintf(rel, sizeof rel, "%s/../share/rdsph/compare-plot", exe);
        }
    }
    const char *cands[] = {rel, RDSPH_DATADIR "/compare-plot",
                           RDSPH_SOURCE_ROOT "/tools/compare-plot"};
    const char *script = NULL;
    for (int k = 0; k < 3 && !script; k++)
        if (cands[k][0] && access(cands[k], R_OK) == 0)
            script = cands[k];
    if (!script || access("/usr/bin/python3", X_OK) != 0) {
        fprintf(stderr, "rdsph compare: note: no pictures (needs /usr/bin/python3 with "
                        "matplotlib, and compare-plot); the CSV files are written\n");
        return;
    }
    pid_t pid = fork();
    if (pid == 0) {
        execl("/usr/bin/python3", "python3", script, dir, (char *)NULL);
        _exit(127);
    }
    int st = 0;
    if (pid < 0 || waitpid(pid, &st, 0) < 0 || !WIFEXITED(st) || WEXITSTATUS(st) != 0)
        fprintf(stderr,
                "rdsph compare: note: drawing the pictures failed (%s %s); the CSV "
                "files are written\n",
                script, dir);
}

static void print_row(FILE *f, const variant *v, const rdsph_case *c, int csv, const char **cols,
                      int ncols)
{
    fprintf(f, csv ? "%s" : "%-14s", v->name);
    for (int sp = 0; sp < c->nsp; sp++)
        fprintf(f, csv ? ",%.10g,%.10g,%.10g,%.10g,%.10g" : " %17.6g %17.6g %17.6g %17.5g %17.5g",
                v->bulk[sp], v->surf[sp], v->gamma[sp], v->flux[sp], v->rms[sp]);
    fprintf(f, csv ? ",%.3f" : " %8.2f", v->wall);
    if (csv)
        chem_csv(f, v, cols, ncols);
    fputc('\n', f);
}

static void print_head(FILE *f, const rdsph_case *c, int csv)
{
    static const char *const cols[] = {"bulk_mass", "surface_mass", "mean_gamma", "flux_to_surface",
                                       "rms_diff_C"};
    fprintf(f, csv ? "variant" : "%-14s", csv ? "" : "variant");
    for (int sp = 0; sp < c->nsp; sp++)
        for (int k = 0; k < 5; k++) {
            char h[96];
            snprintf(h, sizeof h, "%s:%s", cols[k], c->sp[sp].name);
            fprintf(f, csv ? ",%s" : " %17s", h);
        }
    fprintf(f, csv ? ",wall_s" : " %8s", "wall_s");
}

static const rdsph_cli_opt compare_options[] = {
    {"output", 'o', 1, "DIR", "output directory (default: CASE-compare)"},
    {"variant", 'v', 0, "NAME:KEY=VALUE[;KEY=VALUE...]",
     "add a variant, or replace the file's of that name"},
    {"set", 's', 0, "KEY=VALUE", "override applied to every variant, before its own"},
    {"threads", 't', 0, "N", "OpenMP threads, as for run"},
    {"quiet", 'q', 1, NULL, "print only errors"},
    {NULL, 0, 0, NULL, NULL}};
const rdsph_cli_cmd rdsph_cli_compare_cmd = {
    "compare",
    "run a case's variants on one geometry and compare them",
    "CASE.yaml",
    "Runs every variant of CASE.yaml: the entries of its 'variants:' section\n"
    "({name: NAME, set: {KEY: VALUE, ...}}, KEY as for --set) and those given\n"
    "with --variant (which add a variant, or replace the file's of that name).\n"
    "All are validated before anything is written.  Variants that keep the\n"
    "geometry (dimension, dx, kernel, domain, phases, geometry) share one\n"
    "lattice, phase map and interface bands.  Writes DIR/NAME.h5 per variant\n"
    "(a normal output), DIR/summary.csv (per species: bulk and surface mass,\n"
    "mean Gamma, flux into the interface at the end, RMS difference of C from\n"
    "the first variant; wall seconds), DIR/series.csv, DIR/profiles.csv and\n"
    "the pictures DIR/series.png and DIR/profiles.png.\n",
    compare_options,
    "Exit codes: 0 ok, 2 bad input (nothing written), 3 numerical failure,\n"
    "5 out of memory, 128 + N on signal N (SIGINT 130, SIGTERM 143, SIGHUP 129): the variants\n"
    "already finished are complete.\n",
    rdsph_cli_compare};

typedef struct compare_opts {
    const char *file, *dir;
    const char *sets[64];
    int nsets, quiet, threads;
} compare_opts;

/* The options and the case file; cli[0, *nclip) are the --variant
 * arguments parsed, which own their spec strings (the caller frees them,
 * whatever the outcome). */
static int compare_parse(int argc, char **argv, compare_opts *o, variant *cli, int *nclip)
{
    memset(o, 0, sizeof *o);
    int ncli = 0, rc = 0;
    optind = 0;
    for (int ch; (ch = rdsph_cli_next(&rdsph_cli_compare_cmd, argc + 1, argv - 1)) != -1;) {
        long t;
        switch (ch) {
        case 'o':
            o->dir = optarg;
            break;
        case 'q':
            o->quiet = 1;
            break;
        case 'v':
            if (ncli == MAXVAR)
                return rdsph_cli_error("compare", RDSPH_EINPUT, "at most %d variants", MAXVAR);
            rc = parse_variant_arg(optarg, &cli[ncli]);
            *nclip = ++ncli; /* its spec, even on failure, is the caller's to free */
            if (rc)
                return rc;
            break;
        case 's':
            if (o->nsets == 64)
                return rdsph_cli_error("compare", RDSPH_EINPUT, "at most 64 --set overrides");
            o->sets[o->nsets++] = optarg;
            break;
        case 't':
            if (rdsph_cli_long("compare", "--threads", optarg, 1, 1024, &t))
                return RDSPH_EINPUT;
            o->threads = (int)t;
            break;
        default:
            return RDSPH_EINPUT;
        }
    }
    for (int i = optind; i < argc + 1; i++) {
        if (o->file)
            return rdsph_cli_error("compare", RDSPH_EINPUT,
                                   "more than one case file ('%s' and '%s')", o->file, argv[i - 1]);
        o->file = argv[i - 1];
    }
    if (!o->file)
        return rdsph_cli_error("compare", RDSPH_EINPUT,
                               "give a case file: rdsph compare CASE.yaml");
    return rdsph_cli_file("compare", "case file", o->file) ? RDSPH_EINPUT : 0;
}

/* The variants into v[0, *nvp): the file's, then the command line's
 * (replacing the file's of the same name). */
static int compare_variants(const char *file, const variant *cli, int ncli, variant *v, int *nvp)
{
    rdsph_err err;
    char names[MAXVAR][RDSPH_NAMELEN];
    int nfile = 0, nv = 0, rc;
    if ((rc = rdsph_case_variants(file, NULL, names, MAXVAR, &nfile, &err))) {
        rdsph_err_print(&err);
        return rc;
    }
    if (nfile > MAXVAR) {
        rdsph_err_at(&err, RDSPH_EINPUT, file, 0, 0, "%d variants; at most %d are allowed", nfile,
                     MAXVAR);
        rdsph_err_print(&err);
        return RDSPH_EINPUT;
    }
    for (int k = 0; k < nfile; k++) {
        memset(&v[nv], 0, sizeof v[nv]);
        snprintf(v[nv].name, sizeof v[nv].name, "%s", names[k]);
        v[nv++].in_file = 1;
    }
    for (int k = 0; k < ncli; k++) {
        int j = 0;
        while (j < nv && strcmp(v[j].name, cli[k].name))
            j++;
        if (j == nv && nv == MAXVAR)
            return rdsph_cli_error("compare", RDSPH_EINPUT, "at most %d variants", MAXVAR);
        v[j] = cli[k]; /* replaces the file's variant of that name */
        nv += j == nv;
    }
    *nvp = nv;
    if (nv == 0) {
        rdsph_err_at(&err, RDSPH_EINPUT, file, 0, 0,
                     "nothing to compare: add a 'variants:' section (a list of {name: NAME, set: "
                     "{KEY: VALUE}}) or give --variant NAME:KEY=VALUE");
        rdsph_err_print(&err);
        return RDSPH_EINPUT;
    }
    return 0;
}

/* Every variant loaded and checked before anything is written; then the
 * geometry groups (equal geometry keys), members[g] variants in group g. */
static int compare_load(const compare_opts *o, variant *v, int nv, int *members, int *ngroups)
{
    rdsph_err err;
    int rc = 0;
    for (int k = 0; k < nv && !rc; k++) {
        rc = rdsph_case_load_variant(&v[k].c, o->file, NULL, o->sets, o->nsets,
                                     v[k].in_file ? v[k].name : NULL, v[k].sets, v[k].nsets, &err);
        if (!rc && (rc = rdsph_output_reference_check(&v[k].c, &err)))
            rdsph_case_fini(&v[k].c);
        if (rc) {
            fprintf(stderr, "rdsph compare: variant '%s':\n", v[k].name);
            rdsph_err_print(&err);
            rdsph_case_fini(&v[k].c);
        } else
            v[k].loaded = 1;
    }
    for (int k = 0; k < nv && !rc; k++) {
        int g = 0;
        while (g < k && strcmp(v[g].c.geometry_key, v[k].c.geometry_key))
            g++;
        v[k].group = g < k ? v[g].group : (*ngroups)++;
        members[v[k].group]++;
    }
    return rc;
}

/* The output directory (default CASE-compare, in outdir) and the two CSV
 * files of the curves. */
static int compare_open(compare_opts *o, char *outdir, size_t len, FILE **series, FILE **prof)
{
    char path[1300];
    if (!o->dir) {
        const char *base = strrchr(o->file, '/');
        base = base ? base + 1 : o->file;
        size_t l = strcspn(base, ".");
        snprintf(outdir, len, "%.*s-compare", (int)l, base);
        o->dir = outdir;
    }
    if (mkdirs(o->dir))
        return rdsph_cli_error("compare", RDSPH_EFAIL, "cannot create the directory %s: %s", o->dir,
                               strerror(errno));
    snprintf(path, sizeof path, "%s/series.csv", o->dir);
    *series = fopen(path, "w");
    snprintf(path, sizeof path, "%s/profiles.csv", o->dir);
    *prof = fopen(path, "w");
    if (!*series || !*prof)
        return rdsph_cli_error("compare", RDSPH_EFAIL, "cannot write in %s: %s", o->dir,
                               strerror(errno));
    return 0;
}

/* The CSV headers and which variants share a geometry. */
static void compare_heads(const variant *v, int nv, const int *members, int ngroups,
                          const char *file, FILE *series, FILE *prof, const rdsph_compare_axis *ax)
{
    const rdsph_case *c0 = &v[0].c;
    fprintf(series, "variant,t");
    for (int sp = 0; sp < c0->nsp; sp++)
        fprintf(series, ",bulk_mass:%s,surface_mass:%s,mean_gamma:%s", c0->sp[sp].name,
                c0->sp[sp].name, c0->sp[sp].name);
    fputc('\n', series);
    fprintf(prof, "variant,species,%s,C\n", ax->name);
    printf("rdsph compare: %s, %d variants\n", file, nv);
    for (int g = 0; g < ngroups; g++) {
        char list[1024] = "";
        size_t l = 0;
        for (int k = 0; k < nv; k++)
            if (v[k].group == g)
                l += (size_t)snprintf(list + l, sizeof list - l, "%s%s", l ? ", " : "", v[k].name);
        if (members[g] > 1)
            printf("  one geometry for %s\n", list);
        else if (ngroups > 1)
            printf("  %s changes the geometry (dx, domain, phases, geometry or kernel): "
                   "built on its own\n",
                   list);
    }
}

/* Variant k's results at the end of its run in s: masses, mean Gamma,
 * fluxes, the chemistry columns, and the RMS difference of C from the
 * first variant's (kept in first[], np0 particles), where both are
 * defined. */
static void compare_results(variant *v, int k, const rdsph_sim *s, const rdsph_run_stats *st,
                            double **first, size_t *np0)
{
    v[k].wall = st->wall;
    v[k].chem_name = malloc(sizeof *v[k].chem_name * RDSPH_LEDGER_MAX);
    v[k].chem_val = malloc(sizeof(double) * RDSPH_LEDGER_MAX);
    if (v[k].chem_name && v[k].chem_val) {
        const int nc = rdsph_sim_ledger(s, v[k].chem_name, v[k].chem_val, RDSPH_LEDGER_MAX);
        v[k].nchem = nc < RDSPH_LEDGER_MAX ? nc : RDSPH_LEDGER_MAX;
    }
    for (int sp = 0; sp < v[k].c.nsp; sp++) {
        double b;
        rdsph_sim_mass(s, sp, &b, &v[k].surf[sp], NULL);
        v[k].bulk[sp] = b;
        v[k].gamma[sp] = rdsph_compare_mean_gamma(s, sp, NULL);
        v[k].flux[sp] = st->flux[sp];
        const rdsph_lattice *L = &s->sc.L;
        if (k == 0) {
            first[sp] = malloc(sizeof(double) * L->np);
            if (first[sp])
                memcpy(first[sp], s->st.C[sp], sizeof(double) * L->np);
            *np0 = L->np;
        }
        double se = 0;
        long n = 0;
        if (first[sp] && L->np == *np0 && sp < v[0].c.nsp)
            for (size_t i = 0; i < L->np; i++)
                if (rdsph_lat_interior(L, i) && v[k].c.sp[sp].soluble[L->phase[i]]) {
                    const double d = s->st.C[sp][i] - first[sp][i];
                    se += d * d;
                    n++;
                }
        v[k].rms[sp] = n && L->np == *np0 ? sqrt(se / (double)n) : NAN;
    }
}

/* Every variant run in turn into dir, on its group's shared geometry. */
static int compare_runs(variant *v, int nv, const compare_opts *o, rdsph_shared *shared,
                        FILE *series, FILE *prof, const rdsph_compare_axis *ax)
{
    double *first[RDSPH_MAXSP] = {0};
    size_t np0 = 0;
    char path[1300];
    rdsph_err err;
    int rc = 0;
    for (int k = 0; k < nv && !rc; k++) {
        if (rdsph_run_interrupted()) {
            fprintf(stderr, "rdsph compare: interrupted before variant '%s'\n", v[k].name);
            rc = 128 + rdsph_run_interrupted();
            break;
        }
        rdsph_sim s;
        rdsph_plugin_guard_install();
        rc = rdsph_sim_init_shared(&s, &v[k].c, 0, &shared[v[k].group], &err);
        if (rc) {
            rdsph_err_print(&err);
            rdsph_sim_fini(&s);
            break;
        }
        snprintf(path, sizeof path, "%s/%s.h5", o->dir, v[k].name);
        if (!o->quiet)
            printf("  %-14s %zu particles, %ld steps of %.4g -> %s\n", v[k].name, s.sc.L.nint,
                   rdsph_sim_planned_steps(&s), s.dt, path);
        fflush(stdout);
        rdsph_compare_series q = {series, v[k].name};
        rdsph_run_stats st;
        rc = rdsph_run_loop(&s, &v[k].c, path, 0, 1, &st, NULL, NULL);
        if (!rc)
            rc = rdsph_compare_series_rows(&q, path, &s);
        if (!rc) {
            rdsph_compare_profile(prof, v[k].name, &s, ax);
            compare_results(v, k, &s, &st, first, &np0);
        }
        rdsph_sim_fini(&s);
    }
    for (int sp = 0; sp < RDSPH_MAXSP; sp++)
        free(first[sp]);
    return rc;
}

/* summary.csv and the table on stdout. */
static int compare_summary(const variant *v, int nv, int ngroups, const rdsph_shared *shared,
                           const char *dir)
{
    const rdsph_case *c0 = &v[0].c;
    char path[1300];
    int rc = 0;
    long geo = 0, bands = 0;
    for (int g = 0; g < ngroups; g++)
        geo += shared[g].geometry_builds, bands += shared[g].band_builds;
    if (ngroups == 1)
        printf("geometry built once for %d variants (%ld lattice and phase-map builds, "
               "%ld interface-band builds in all)\n",
               nv, geo, bands);
    else
        printf("%d variants on %d geometries (%ld lattice and phase-map builds, %ld "
               "interface-band builds in all): those that change the geometry are built "
               "on their own\n",
               nv, ngroups, geo, bands);
    snprintf(path, sizeof path, "%s/summary.csv", dir);
    FILE *sum = fopen(path, "w");
    if (!sum) {
        rc = rdsph_cli_error("compare", RDSPH_EFAIL, "cannot write %s: %s", path, strerror(errno));
    } else {
        const char *cols[RDSPH_LEDGER_MAX];
        const int ncols = chem_union(v, nv, cols, RDSPH_LEDGER_MAX);
        print_head(sum, c0, 1);
        chem_csv(sum, NULL, cols, ncols);
        fputc('\n', sum);
        for (int k = 0; k < nv; k++)
            print_row(sum, &v[k], c0, 1, cols, ncols);
        fclose(sum);
    }
    print_head(stdout, c0, 0);
    fputc('\n', stdout);
    for (int k = 0; k < nv; k++)
        print_row(stdout, &v[k], c0, 0, NULL, 0);
    printf("(masses at t = %g; flux_to_surface: surface mass gained per time over the "
           "last step; rms_diff_C: RMS of C minus the first variant's)\n",
           c0->t_end);
    return rc;
}

/* The command; cli[0, *nclip) are the --variant arguments parsed, which
 * own their spec strings (the caller frees them, whatever the outcome). */
static int compare(int argc, char **argv, variant *cli, int *nclip)
{
    compare_opts o;
    static variant v[MAXVAR];
    static rdsph_shared shared[MAXVAR];
    int nv = 0, ngroups = 0, members[MAXVAR] = {0};
    int rc = compare_parse(argc, argv, &o, cli, nclip);
    if (rc || (rc = compare_variants(o.file, cli, *nclip, v, &nv)))
        return rc;
    rdsph_run_catch_interrupt();
    rc = compare_load(&o, v, nv, members, &ngroups);
    char outdir[1024];
    FILE *series = NULL, *prof = NULL;
    if (!rc)
        rc = compare_open(&o, outdir, sizeof outdir, &series, &prof);
#ifdef _OPENMP
    if (!rc && (o.threads || v[0].c.threads))
        omp_set_num_threads(o.threads ? o.threads : v[0].c.threads);
#endif
    if (!rc) {
        const rdsph_compare_axis ax = rdsph_compare_axis_of(&v[0].c);
        compare_heads(v, nv, members, ngroups, o.file, series, prof, &ax);
        rc = compare_runs(v, nv, &o, shared, series, prof, &ax);
        if (!rc)
            rc = compare_summary(v, nv, ngroups, shared, o.dir);
    }
    if (series)
        fclose(series);
    if (prof)
        fclose(prof);
    if (!rc) {
        draw(o.dir);
        printf("outputs in %s/: NAME.h5 per variant (rdsph profile, series and plot read "
               "them), summary.csv, series.csv, profiles.csv, series.png, profiles.png\n",
               o.dir);
    }
    for (int g = 0; g < ngroups; g++)
        rdsph_shared_fini(&shared[g]);
    for (int k = 0; k < nv; k++) {
        if (v[k].loaded)
            rdsph_case_fini(&v[k].c);
        free(v[k].chem_name), free(v[k].chem_val); /* specs: cli's */
    }
    return rc;
}

int rdsph_cli_compare(int argc, char **argv)
{
    variant cli[MAXVAR];
    int ncli = 0;
    const int rc = compare(argc, argv, cli, &ncli);
    for (int k = 0; k < ncli; k++)
        free(cli[k].spec);
    return rc;
}
