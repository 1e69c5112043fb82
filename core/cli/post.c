/* post.c — `rdsph profile` and `rdsph series`: CSV from output files,
 * read through the checked reader of post_read.c (a file that is not an
 * rdsph output as docs/output-format.md lays it out is refused with one
 * line and exit 2; NaN or Inf in a field is data). */
#include <hdf5.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../util.h"
#include "cli.h"
#include "post.h"

typedef struct profile_opts {
    const char *file, *axis, *field;
    double t, ctr[3], lo, hi;
    long bins;
} profile_opts;

static const rdsph_cli_opt profile_opts_table[] = {
    {"field", 'f', 0, "F", "C:SPECIES or G:SPECIES (required)"},
    {"axis", 'a', 0, "r|rs|rc|x|y|z",
     "the axis (default: the output's natural axis, else z\nin 3D and r in 2D): r the distance "
     "from --center (in\n2D; the spherical radius in 3D), rs the spherical\nradius, rc the "
     "distance from the z axis"},
    {"time", 't', 0, "T", "the output nearest T (default: the last)"},
    {"bins", 'b', 0, "N", "the bins (default 20)"},
    {"center", 'c', 0, "X,Y[,Z]", "the centre of r (default: the domain's; --centre too)"},
    {"centre", 'c', 0, "X,Y[,Z]", NULL},
    {"range", 'r', 0, "LO,HI", "the binned range of the axis (default: all of it)"},
    {NULL, 0, 0, NULL, NULL}};
const rdsph_cli_cmd rdsph_cli_profile_cmd = {
    "profile",
    "print a binned profile of a field as CSV",
    "OUT.h5",
    "Bins the field over particles that carry it (bulk C over particles\n"
    "where the species is soluble, G over interface particles, area\n"
    "weighted) along the axis.  Prints 'r,C:A' style CSV at the output time\n"
    "nearest T (default the last).\n",
    profile_opts_table,
    NULL,
    rdsph_cli_profile};

static int profile_args(int argc, char **argv, profile_opts *p)
{
    double v2[3];
    optind = 0;
    for (int ch; (ch = rdsph_cli_next(&rdsph_cli_profile_cmd, argc + 1, argv - 1)) != -1;) {
        int m;
        switch (ch) {
        case 'a':
            p->axis = optarg;
            break;
        case 'f':
            p->field = optarg;
            break;
        case 't':
            if (rdsph_cli_double("profile", "--time", optarg, -HUGE_VAL, HUGE_VAL, &p->t))
                return RDSPH_EINPUT;
            break;
        case 'b':
            if (rdsph_cli_long("profile", "--bins", optarg, 1, 100000, &p->bins))
                return RDSPH_EINPUT;
            break;
        case 'c':
            if ((m = rdsph_cli_list("profile", "--center", optarg, ',', 2, 3, v2)) < 0)
                return RDSPH_EINPUT;
            for (int d = 0; d < m; d++)
                p->ctr[d] = v2[d];
            break;
        case 'r':
            if (rdsph_cli_list("profile", "--range", optarg, ',', 2, 2, v2) < 0)
                return RDSPH_EINPUT;
            p->lo = v2[0], p->hi = v2[1];
            if (!(p->lo < p->hi)) {
                return rdsph_cli_error("profile", RDSPH_EINPUT,
                                       "--range takes LO,HI with LO < HI, got '%s'", optarg);
            }
            break;
        default:
            return RDSPH_EINPUT;
        }
    }
    if (optind < argc + 1)
        p->file = argv[optind - 1];
    if (optind + 1 < argc + 1) {
        return rdsph_cli_error("profile", RDSPH_EINPUT, "one output file, got '%s' and '%s'",
                               p->file, argv[optind]);
    }
    if (!p->file || !p->field || (strncmp(p->field, "C:", 2) && strncmp(p->field, "G:", 2))) {
        return rdsph_cli_error("profile", RDSPH_EINPUT,
                               "usage: rdsph profile OUT.h5 --field "
                               "C:SPECIES|G:SPECIES [--axis r|rs|rc|x|y|z] [--time T] [--bins N]");
    }
    return rdsph_cli_file("profile", "output file", p->file) ? RDSPH_EINPUT : 0;
}

/* Bin the weighted values along coord (weights w > 0, finite values) and
 * print the CSV. */
static int profile_print(const out_file *o, const profile_opts *p, int k, int ax,
                         const double *coord, const double *w, const double *val)
{
    double cmin = HUGE_VAL, cmax = -HUGE_VAL;
    size_t skipped = 0;
    for (size_t i = 0; i < o->N; i++)
        if (w[i] > 0 && isfinite(val[i]))
            cmin = fmin(cmin, coord[i]), cmax = fmax(cmax, coord[i]);
        else if (w[i] > 0)
            skipped++;
    if (!isnan(p->lo))
        cmin = p->lo, cmax = p->hi;
    if (!(cmax > cmin))
        cmax = cmin + 1;
    double *sw = calloc((size_t)p->bins, sizeof(double)),
           *sv = calloc((size_t)p->bins, sizeof(double));
    if (!sw || !sv) {
        free(sw), free(sv);
        return rdsph_post_bad(o, "out of memory for %ld bins", p->bins);
    }
    const double width = (cmax - cmin) / (double)p->bins;
    for (size_t i = 0; i < o->N; i++) {
        if (!(w[i] > 0) || !isfinite(val[i]))
            continue;
        long b = (long)floor((coord[i] - cmin) / width);
        if (b == p->bins && coord[i] <= cmax)
            b = p->bins - 1;
        if (b < 0 || b >= p->bins)
            continue;
        sw[b] += w[i];
        sv[b] += w[i] * val[i];
    }
    const char *const what[] = {"x", "y", "z",
                                o->dim == 3 ? "rc: distance from the z axis through the centre"
                                            : "r: distance from the centre",
                                "rs: distance from the centre (spherical radius)"};
    char note[96] = "";
    if (skipped)
        snprintf(note, sizeof note, "; %zu particles NaN or Inf, left out", skipped);
    printf("# %s at t = %.9g (output %d); axis %s, centre (%g, %g, %g)%s\n%s,%s\n", o->path,
           o->time[k], atoi(o->step[k]), what[ax], p->ctr[0], p->ctr[1], p->ctr[2], note, p->axis,
           p->field);
    for (long b = 0; b < p->bins; b++)
        if (sw[b] > 0)
            printf("%.9g,%.12g\n", cmin + (b + 0.5) * width, sv[b] / sw[b]);
    free(sw), free(sv);
    return 0;
}

/* The axis: x, y, z 0-2; 3 the distance from the centre in the x-y plane
 * (r in 2D, rc); 4 the spherical radius (rs, r in 3D); -1. */
static int axis_index(const char *axis, int dim)
{
    return !strcmp(axis, "x")    ? 0
           : !strcmp(axis, "y")  ? 1
           : !strcmp(axis, "z")  ? 2
           : !strcmp(axis, "rc") ? 3
           : !strcmp(axis, "rs") ? 4
           : !strcmp(axis, "r")  ? (dim == 3 ? 4 : 3)
                                 : -1;
}

/* The field's values and weights at output k: C by solubility, G by area. */
static int profile_data(const out_file *o, const char *field, int k, double **val, double **w)
{
    const char *sp = field + 2;
    const int s = rdsph_post_species_index(o, sp);
    int absent = 0;
    char list[600];
    *val = s >= 0 ? rdsph_post_field(o, k, field[0], sp, &absent) : NULL;
    if (!*val && (s < 0 || absent))
        return rdsph_post_bad(o,
                              "no field %s in output %d (species: %s; G exists only for species on "
                              "an interface)",
                              field, atoi(o->step[k]),
                              rdsph_post_species_list(o, list, sizeof list));
    if (!*val)
        return -1;
    if (field[0] == 'G' && !o->area[s])
        return rdsph_post_bad(o, "no dataset particles/surface_area/%s (G:%s is weighted by it)",
                              sp, sp);
    *w = malloc(sizeof(double) * o->N);
    for (size_t i = 0; *w && i < o->N; i++)
        (*w)[i] = field[0] == 'G' ? o->area[s][i]
                                  : o->soluble[(size_t)s * (size_t)o->P + (size_t)o->phase[i]];
    return *w ? 0 : rdsph_post_bad(o, "out of memory");
}

int rdsph_cli_profile(int argc, char **argv)
{
    profile_opts p = {NULL, NULL, NULL, NAN, {NAN, NAN, NAN}, NAN, NAN, 20};
    int rc = profile_args(argc, argv, &p);
    if (rc)
        return rc;
    out_file o;
    if (rdsph_post_open(&o, "profile", p.file))
        return RDSPH_EINPUT;
    /* the axis: given, or the output's natural axis (and its centre) */
    if (!p.axis) {
        p.axis = o.axis[0] ? o.axis : o.dim == 3 ? "z" : "r";
        if (o.axis[0] && o.has_centre && isnan(p.ctr[0]))
            memcpy(p.ctr, o.centre, sizeof p.ctr);
    }
    const int ax = axis_index(p.axis, o.dim);
    if (ax < 0) {
        rdsph_cli_error("profile", RDSPH_EINPUT,
                        "--axis takes r, rs, rc, x, y or z, got '%s' (r: the distance from "
                        "--center in 2D, the spherical radius in 3D; rc: from the z axis)",
                        p.axis);
        rdsph_post_close(&o);
        return RDSPH_EINPUT;
    }
    if (o.ns == 0) {
        rdsph_post_bad(&o, "no outputs in the file (expected steps/000000 at least)");
        rdsph_post_close(&o);
        return RDSPH_EINPUT;
    }
    int k = o.ns - 1; /* the last output, or the one nearest --time */
    for (int q = 0; !isnan(p.t) && q < o.ns; q++)
        if (q == 0 || fabs(o.time[q] - p.t) < fabs(o.time[k] - p.t))
            k = q;
    double *val = NULL, *w = NULL, *coord = malloc(sizeof(double) * o.N);
    rc = RDSPH_EINPUT;
    if (coord && !profile_data(&o, p.field, k, &val, &w)) {
        if (isnan(p.ctr[0])) { /* default centre: middle of the particle cloud */
            for (int d = 0; d < 3; d++) {
                double mn = HUGE_VAL, mx = -HUGE_VAL;
                for (size_t i = 0; i < o.N; i++)
                    mn = fmin(mn, o.pos[3 * i + d]), mx = fmax(mx, o.pos[3 * i + d]);
                p.ctr[d] = 0.5 * (mn + mx);
            }
        }
        if (isnan(p.ctr[2]))
            p.ctr[2] = 0;
        for (size_t i = 0; i < o.N; i++) {
            const double *x = o.pos + 3 * i, *c = p.ctr;
            coord[i] = ax < 3 ? x[ax]
                       : ax == 3
                           ? hypot(x[0] - c[0], x[1] - c[1])
                           : sqrt((x[0] - c[0]) * (x[0] - c[0]) + (x[1] - c[1]) * (x[1] - c[1]) +
                                  (x[2] - c[2]) * (x[2] - c[2]));
        }
        rc = profile_print(&o, &p, k, ax, coord, w, val) ? RDSPH_EINPUT : 0;
    }
    free(val), free(w), free(coord);
    rdsph_post_close(&o);
    return rc;
}

/* Output k's row from column 0 of row: per species bulk mass (C by the
 * particles' volumes; NaN without C), surface mass and mean Gamma, then
 * the chemistry's books and whether the output has them (1 or 0). */
static int series_row(const out_file *o, int k, int nchem, double *row)
{
    for (int s = 0; s < o->S; s++) {
        int absent = 0, mabsent = 0;
        double *C = rdsph_post_field(o, k, 'C', o->species[s], &absent);
        double *m = C || absent ? rdsph_post_field(o, k, 'm', o->species[s], &mabsent) : NULL;
        if ((!C && !absent) || (!m && !mabsent)) {
            free(C), free(m);
            return -1;
        }
        double bulk = 0, ms = 0, as = 0; /* bulk in units of V; cut cells by their volumes */
        for (size_t i = 0; C && i < o->N; i++)
            bulk += o->vol[s] ? C[i] * o->vol[s][i] / o->V : C[i];
        for (size_t i = 0; m && i < o->N; i++)
            ms += m[i], as += o->area[s] ? o->area[s][i] : 0;
        row[3 * s] = C ? bulk * o->V : NAN;
        row[3 * s + 1] = ms, row[3 * s + 2] = as > 0 ? ms / as : 0.0;
        free(C), free(m);
    }
    if (nchem == 0)
        return 0;
    double *chem = row + 3 * o->S;
    char path[16];
    snprintf(path, sizeof path, "steps/%s", o->step[k]);
    hid_t g = H5Gopen2(o->f, path, H5P_DEFAULT);
    const int rc = rdsph_post_attr_nums(o, g, path, "chemistry", nchem, 0, 0, chem);
    chem[nchem] = rc == 0;
    H5Gclose(g);
    return rc < 0 ? -1 : 0;
}

static void series_print(const out_file *o, char **cols, int nchem, const double *rows)
{
    const size_t width = 3 * (size_t)o->S + (size_t)nchem + 1;
    printf("time");
    for (int s = 0; s < o->S; s++)
        printf(",bulk:%s,surface:%s,meanG:%s", o->species[s], o->species[s], o->species[s]);
    for (int q = 0; q < nchem; q++)
        printf(",%s", cols[q]);
    printf("\n");
    for (int k = 0; k < o->ns; k++) {
        const double *r = rows + (size_t)k * width;
        printf("%.12g", o->time[k]);
        for (size_t c = 0; c < 3 * (size_t)o->S; c++)
            printf(",%.15g", r[c]);
        for (size_t c = 3 * (size_t)o->S; c + 1 < width; c++)
            printf(r[width - 1] != 0 ? ",%.15g" : ",", r[c]);
        printf("\n");
    }
}

/* The fine series (/series, docs/output-format.md): its rows as CSV, the
 * columns of one interface (and time, step) with iface; 1 when the file
 * has none (an older output: the per-output rows), -1 when it is bad. */
static int fine_series(out_file *o, const char *iface)
{
    if (H5Lexists(o->f, "series", H5P_DEFAULT) <= 0)
        return 1;
    int ncol = 0;
    char **cols = rdsph_post_attr_names_of(o, "series", "columns", &ncol);
    hid_t ds = cols ? H5Dopen2(o->f, "series", H5P_DEFAULT) : -1, sp = -1;
    hsize_t dims[2] = {0, 0};
    int rc = !cols ? -1 : 0;
    if (!rc && (ds < 0 || (sp = H5Dget_space(ds)) < 0 || H5Sget_simple_extent_ndims(sp) != 2 ||
                H5Sget_simple_extent_dims(sp, dims, NULL) < 0 || dims[1] != (hsize_t)ncol ||
                ncol < 2 || strcmp(cols[0], "time")))
        rc = rdsph_post_bad(o, "/series is not a table of its %d named columns", ncol);
    double *v = rc ? NULL : rdsph_xcalloc((size_t)(dims[0] * dims[1]) + 1, sizeof *v);
    if (!rc &&
        (!v || (dims[0] && H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) < 0)))
        rc = rdsph_post_bad(o, "/series cannot be read (%llu rows)", (unsigned long long)dims[0]);
    for (size_t r = 0; !rc && r < dims[0]; r++)
        if (!isfinite(v[r * dims[1]]) || (r && v[r * dims[1]] < v[(r - 1) * dims[1]]))
            rc = rdsph_post_bad(o, "/series row %zu has time %g (finite, not before the last)", r,
                                v[r * dims[1]]);
    char key[200];
    snprintf(key, sizeof key, ":%s:", iface ? iface : "");
    int *keep = rc ? NULL : calloc((size_t)ncol, sizeof(int)), nk = 0;
    for (int j = 0; keep && j < ncol; j++)
        keep[j] = j < 2 || !iface || strstr(cols[j], key), nk += keep[j];
    if (!rc && iface && nk == 2)
        rc = rdsph_post_bad(o, "no column of interface '%s' in /series", iface);
    for (int j = 0, first = 1; !rc && j < ncol; j++)
        if (keep[j])
            printf("%s%s", first ? "" : ",", cols[j]), first = 0;
    if (!rc)
        putchar('\n');
    for (size_t r = 0; !rc && r < dims[0]; r++) {
        for (int j = 0, first = 1; j < ncol; j++)
            if (keep[j])
                printf(j == 1 ? "%s%.0f" : "%s%.10g", first ? "" : ",", v[r * dims[1] + j]),
                    first = 0;
        putchar('\n');
    }
    free(keep), free(v), free(cols);
    if (sp >= 0)
        H5Sclose(sp);
    if (ds >= 0)
        H5Dclose(ds);
    return rc;
}

static const rdsph_cli_opt series_opts[] = {
    {"interface", 'i', 0, "NAME", "only that interface's columns (with time and step)"},
    {"outputs", 'o', 0, NULL,
     "one row per field output instead: time, per species\nbulk mass, surface mass and mean "
     "surface concentration\n(what older outputs, without a series, give)"},
    {NULL, 0, 0, NULL, NULL}};
const rdsph_cli_cmd rdsph_cli_series_cmd = {
    "series",
    "print mass totals over time as CSV",
    "OUT.h5",
    "Prints the output's time series (output.series_every: 500 rows to the\n"
    "end by default, independent of the field outputs): time, step, per\n"
    "species the bulk and surface mass and the inflow, per interface and\n"
    "species the surface mass, uptake, release, the surface's gain and what\n"
    "was converted, and the inflow through each fixed face, flux face and\n"
    "reservoir.\n",
    series_opts,
    NULL,
    rdsph_cli_series};

int rdsph_cli_series(int argc, char **argv)
{
    const char *iface = NULL;
    int outputs = 0;
    optind = 0;
    for (int ch; (ch = rdsph_cli_next(&rdsph_cli_series_cmd, argc + 1, argv - 1)) != -1;) {
        if (ch == 'i')
            iface = optarg;
        else if (ch == 'o')
            outputs = 1;
        else
            return RDSPH_EINPUT;
    }
    if (optind != argc) {
        return rdsph_cli_error("series", RDSPH_EINPUT,
                               "usage: rdsph series OUT.h5 [--interface NAME] "
                               "[--outputs]");
    }
    const char *file = argv[optind - 1];
    if (rdsph_cli_file("series", "output file", file))
        return RDSPH_EINPUT;
    out_file o;
    if (rdsph_post_open(&o, "series", file))
        return RDSPH_EINPUT;
    if (!outputs) { /* the fine series, where the file has one */
        const int f = fine_series(&o, iface);
        if (f <= 0) {
            rdsph_post_close(&o);
            return f ? RDSPH_EINPUT : 0;
        }
        if (iface) {
            rdsph_post_bad(&o, "--interface needs the fine series (/series), which this older "
                               "output lacks");
            rdsph_post_close(&o);
            return RDSPH_EINPUT;
        }
    }
    /* the chemistry's columns (uptake, release, conversion per interface,
     * production per reaction: docs/output-format.md), where there are any */
    int nchem = 0, rc = 0;
    char **cols = rdsph_post_attr_names(&o, "chemistry_columns", 1, 0, &nchem);
    const size_t width = 3 * (size_t)o.S + (size_t)(nchem > 0 ? nchem : 0) + 1;
    double *rows = rdsph_xcalloc((size_t)o.ns * width + 1, sizeof *rows);
    if (nchem < 0)
        rc = -1;
    else if (!rows)
        rc = rdsph_post_bad(&o, "out of memory for %d outputs of %zu columns", o.ns, width);
    /* every row computed (every field checked) before the CSV is printed */
    for (int k = 0; !rc && k < o.ns; k++)
        rc = series_row(&o, k, nchem, rows + (size_t)k * width);
    if (!rc)
        series_print(&o, cols, nchem, rows);
    free(rows), free(cols);
    rdsph_post_close(&o);
    return rc ? RDSPH_EINPUT : 0;
}
