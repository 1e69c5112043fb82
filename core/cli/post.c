/* post.c — `rdsph profile` and `rdsph series`: CSV from output files. */
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../util.h"
#include "cli.h"

#define RDSPH_LEDGER_MAX_COLUMNS 1024 /* the chemistry's columns (integrate/ledger.c) */

/* A vector attribute of n doubles; -1 unless it has exactly n. */
static int read_attr_vec(hid_t obj, const char *name, double *v, int n)
{
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    if (a < 0)
        return -1;
    hid_t sp = H5Aget_space(a);
    const hssize_t cnt = H5Sget_simple_extent_npoints(sp);
    H5Sclose(sp);
    herr_t rc = cnt == n ? H5Aread(a, H5T_NATIVE_DOUBLE, v) : -1;
    H5Aclose(a);
    return rc < 0 ? -1 : 0;
}

static int read_attr_num(hid_t obj, const char *name, double *v)
{
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    if (a < 0)
        return -1;
    herr_t rc = H5Aread(a, H5T_NATIVE_DOUBLE, v);
    H5Aclose(a);
    return rc < 0 ? -1 : 0;
}

/* A string attribute, or an array of strings joined with ',' (the
 * phases and species tables). */
static char *read_attr_str(hid_t obj, const char *name)
{
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    if (a < 0)
        return NULL;
    hid_t t = H5Aget_type(a), sp = H5Aget_space(a);
    const size_t n = H5Tget_size(t);
    const hssize_t cnt = H5Sget_simple_extent_npoints(sp);
    char *raw = cnt > 0 && H5Tget_class(t) == H5T_STRING && !H5Tis_variable_str(t)
                    ? calloc((size_t)cnt * n + 1, 1)
                    : NULL;
    char *s = raw ? calloc((size_t)cnt * (n + 1) + 1, 1) : NULL;
    if (s && H5Aread(a, t, raw) >= 0) {
        size_t u = 0;
        for (hssize_t i = 0; i < cnt; i++) {
            const char *v = raw + (size_t)i * n;
            const size_t l = strnlen(v, n);
            if (i)
                s[u++] = ',';
            memcpy(s + u, v, l);
            u += l;
        }
        s[u] = 0;
    }
    free(raw);
    H5Sclose(sp);
    H5Tclose(t);
    H5Aclose(a);
    return s;
}

static double *read_ds(hid_t f, const char *name, size_t *n)
{
    hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    if (d < 0)
        return NULL;
    hid_t sp = H5Dget_space(d);
    hssize_t cnt = H5Sget_simple_extent_npoints(sp);
    double *buf = malloc(sizeof(double) * (size_t)(cnt > 0 ? cnt : 1));
    if (buf && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) {
        free(buf);
        buf = NULL;
    }
    H5Sclose(sp);
    H5Dclose(d);
    if (n)
        *n = (size_t)cnt;
    return buf;
}

static int nsteps(hid_t f)
{
    hid_t g = H5Gopen2(f, "steps", H5P_DEFAULT);
    if (g < 0)
        return 0;
    H5G_info_t info;
    H5Gget_info(g, &info);
    H5Gclose(g);
    return (int)info.nlinks;
}

static double step_time(hid_t f, int k)
{
    char name[64];
    snprintf(name, sizeof name, "steps/%06d", k);
    hid_t g = H5Gopen2(f, name, H5P_DEFAULT);
    double t = NAN;
    if (g >= 0) {
        read_attr_num(g, "time", &t);
        H5Gclose(g);
    }
    return t;
}

static hid_t open_out(const char *path)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0)
        fprintf(stderr, "%s: error: cannot open as an rdsph HDF5 output\n", path);
    return f;
}

int rdsph_cli_profile(int argc, char **argv)
{
    const char *file = NULL, *axis = NULL, *field = NULL;
    double t = NAN, ctr[3] = {NAN, NAN, NAN}, lo = NAN, hi = NAN, v2[3];
    long bins = 20;
    static const struct option longopts[] = {
        {"axis", required_argument, NULL, 'a'},   {"field", required_argument, NULL, 'f'},
        {"time", required_argument, NULL, 't'},   {"bins", required_argument, NULL, 'b'},
        {"center", required_argument, NULL, 'c'}, {"centre", required_argument, NULL, 'c'},
        {"range", required_argument, NULL, 'r'},  {NULL, 0, NULL, 0}};
    optind = 0;
    for (int ch; (ch = rdsph_cli_getopt("profile", argc + 1, argv - 1, "", longopts)) != -1;) {
        int m;
        switch (ch) {
        case 'a':
            axis = optarg;
            break;
        case 'f':
            field = optarg;
            break;
        case 't':
            if (rdsph_cli_double("profile", "--time", optarg, -HUGE_VAL, HUGE_VAL, &t))
                return RDSPH_EINPUT;
            break;
        case 'b':
            if (rdsph_cli_long("profile", "--bins", optarg, 1, 100000, &bins))
                return RDSPH_EINPUT;
            break;
        case 'c':
            if ((m = rdsph_cli_list("profile", "--center", optarg, ',', 2, 3, v2)) < 0)
                return RDSPH_EINPUT;
            for (int d = 0; d < m; d++)
                ctr[d] = v2[d];
            break;
        case 'r':
            if (rdsph_cli_list("profile", "--range", optarg, ',', 2, 2, v2) < 0)
                return RDSPH_EINPUT;
            lo = v2[0], hi = v2[1];
            if (!(lo < hi)) {
                fprintf(stderr,
                        "rdsph profile: error: --range takes LO,HI with LO < HI, got '%s'\n",
                        optarg);
                return RDSPH_EINPUT;
            }
            break;
        default:
            return RDSPH_EINPUT;
        }
    }
    if (optind < argc + 1)
        file = argv[optind - 1];
    if (optind + 1 < argc + 1) {
        fprintf(stderr, "rdsph profile: error: one output file, got '%s' and '%s'\n", file,
                argv[optind]);
        return RDSPH_EINPUT;
    }
    if (!file || !field || (strncmp(field, "C:", 2) && strncmp(field, "G:", 2))) {
        fprintf(stderr, "rdsph profile: error: usage: rdsph profile OUT.h5 --field "
                        "C:SPECIES|G:SPECIES [--axis r|rs|rc|x|y|z] [--time T] [--bins N]\n");
        return RDSPH_EINPUT;
    }
    if (rdsph_cli_file("profile", "output file", file))
        return RDSPH_EINPUT;
    hid_t f = open_out(file);
    if (f < 0)
        return RDSPH_EINPUT;
    int rc = RDSPH_EINPUT;
    double dim = 2;
    read_attr_num(f, "dimension", &dim);
    /* the axis: given, or the output's natural axis (and its centre) */
    char *natural = axis ? NULL : read_attr_str(f, "natural_axis");
    static char axis_buf[8];
    if (!axis) {
        snprintf(axis_buf, sizeof axis_buf, "%s", natural ? natural : dim == 3 ? "z" : "r");
        axis = axis_buf;
        double nc[3];
        if (natural && isnan(ctr[0]) && H5Aexists(f, "natural_axis_centre") > 0) {
            hid_t at = H5Aopen(f, "natural_axis_centre", H5P_DEFAULT);
            if (at >= 0 && H5Aread(at, H5T_NATIVE_DOUBLE, nc) >= 0)
                ctr[0] = nc[0], ctr[1] = nc[1], ctr[2] = nc[2];
            if (at >= 0)
                H5Aclose(at);
        }
    }
    free(natural);
    /* r: in the x-y plane in 2D; in 3D the spherical radius (rs; say rc for
     * the distance from the z axis) */
    const int ax = !strcmp(axis, "x")    ? 0
                   : !strcmp(axis, "y")  ? 1
                   : !strcmp(axis, "z")  ? 2
                   : !strcmp(axis, "rc") ? 3
                   : !strcmp(axis, "rs") ? 4
                   : !strcmp(axis, "r")  ? (dim == 3 ? 4 : 3)
                                         : -1;
    if (ax < 0) {
        fprintf(
            stderr,
            "rdsph profile: error: --axis takes r, rs, rc, x, y or z, got '%s' (r: the distance "
            "from --center in 2D, the spherical radius in 3D; rc: from the z axis)\n",
            axis);
        H5Fclose(f);
        return RDSPH_EINPUT;
    }
    int ns = nsteps(f), k = ns - 1;
    if (ns == 0) {
        fprintf(stderr, "%s: error: no outputs in the file\n", file);
        H5Fclose(f);
        return RDSPH_EINPUT;
    }
    if (!isnan(t)) {
        double best = HUGE_VAL;
        for (int q = 0; q < ns; q++) {
            double d = fabs(step_time(f, q) - t);
            if (d < best)
                best = d, k = q;
        }
    }
    const char *sp = field + 2;
    size_t n = 0, nw;
    double *pos = read_ds(f, "particles/position", &n);
    double *ph = read_ds(f, "particles/phase", NULL);
    char name[512];
    snprintf(name, sizeof name, "steps/%06d/%c/%s", k, field[0], sp);
    double *val = read_ds(f, name, NULL);
    double *wgt = NULL, *sol = NULL;
    if (field[0] == 'G') {
        snprintf(name, sizeof name, "particles/surface_area/%s", sp);
        wgt = read_ds(f, name, &nw);
    } else {
        snprintf(name, sizeof name, "species/%s/soluble", sp);
        sol = read_ds(f, name, &nw);
    }
    if (!pos || !ph || !val || (!wgt && !sol)) {
        char *spl = read_attr_str(f, "species");
        fprintf(stderr,
                "%s: error: no field %s in output %d (species: %s; G exists only for "
                "species on an interface)\n",
                file, field, k, spl ? spl : "?");
        free(spl);
        goto out;
    }
    n /= 3;
    if (isnan(ctr[0])) { /* default centre: middle of the particle cloud */
        double mn[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, mx[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
        for (size_t i = 0; i < n; i++)
            for (int d = 0; d < 3; d++)
                mn[d] = fmin(mn[d], pos[3 * i + d]), mx[d] = fmax(mx[d], pos[3 * i + d]);
        for (int d = 0; d < 3; d++)
            ctr[d] = 0.5 * (mn[d] + mx[d]);
    }
    if (isnan(ctr[2]))
        ctr[2] = 0;
    double *coord = malloc(sizeof(double) * n), *w = malloc(sizeof(double) * n);
    if (!coord || !w) {
        free(coord), free(w);
        goto out;
    }
    double cmin = HUGE_VAL, cmax = -HUGE_VAL;
    for (size_t i = 0; i < n; i++) {
        const double *x = pos + 3 * i;
        coord[i] =
            ax < 3    ? x[ax]
            : ax == 3 ? hypot(x[0] - ctr[0], x[1] - ctr[1])
                      : sqrt((x[0] - ctr[0]) * (x[0] - ctr[0]) + (x[1] - ctr[1]) * (x[1] - ctr[1]) +
                             (x[2] - ctr[2]) * (x[2] - ctr[2]));
        w[i] = wgt ? wgt[i] : sol[(int)ph[i]];
        if (w[i] > 0)
            cmin = fmin(cmin, coord[i]), cmax = fmax(cmax, coord[i]);
    }
    if (!isnan(lo))
        cmin = lo, cmax = hi;
    if (!(cmax > cmin)) {
        cmax = cmin + 1;
    }
    double *sw = calloc((size_t)bins, sizeof(double)), *sv = calloc((size_t)bins, sizeof(double));
    if (sw && sv) {
        double width = (cmax - cmin) / (double)bins;
        for (size_t i = 0; i < n; i++) {
            if (!(w[i] > 0))
                continue;
            long b = (long)floor((coord[i] - cmin) / width);
            if (b == bins && coord[i] <= cmax)
                b = bins - 1;
            if (b < 0 || b >= bins)
                continue;
            sw[b] += w[i];
            sv[b] += w[i] * val[i];
        }
        const char *const what[] = {"x", "y", "z",
                                    dim == 3 ? "rc: distance from the z axis through the centre"
                                             : "r: distance from the centre",
                                    "rs: distance from the centre (spherical radius)"};
        printf("# %s at t = %.9g (output %d); axis %s, centre (%g, %g, %g)\n%s,%s\n", file,
               step_time(f, k), k, what[ax], ctr[0], ctr[1], ctr[2], axis, field);
        for (long b = 0; b < bins; b++)
            if (sw[b] > 0)
                printf("%.9g,%.12g\n", cmin + (b + 0.5) * width, sv[b] / sw[b]);
        rc = 0;
    }
    free(sw), free(sv), free(coord), free(w);
out:
    free(pos), free(ph), free(val), free(wgt), free(sol);
    H5Fclose(f);
    return rc;
}

int rdsph_cli_series(int argc, char **argv)
{
    static const struct option longopts[] = {{NULL, 0, NULL, 0}};
    optind = 0;
    if (rdsph_cli_getopt("series", argc + 1, argv - 1, "", longopts) != -1)
        return RDSPH_EINPUT;
    if (optind != 1 || argc != 1) {
        fprintf(stderr, "rdsph series: error: usage: rdsph series OUT.h5\n");
        return RDSPH_EINPUT;
    }
    if (rdsph_cli_file("series", "output file", argv[0]))
        return RDSPH_EINPUT;
    hid_t f = open_out(argv[0]);
    if (f < 0)
        return RDSPH_EINPUT;
    char *species = read_attr_str(f, "species");
    if (!species) {
        fprintf(stderr,
                "%s: error: not an rdsph output: it has no 'species' attribute (an rdsph "
                "output lists its species there)\n",
                argv[0]);
        H5Fclose(f);
        return RDSPH_EINPUT;
    }
    double V = 1;
    read_attr_num(f, "volume", &V);
    int ns = nsteps(f);
    char *names[64];
    int nsp = 0;
    for (char *save = NULL, *tok = strtok_r(species, ",", &save); tok && nsp < 64;
         tok = strtok_r(NULL, ",", &save))
        names[nsp++] = tok;
    /* the chemistry's columns (uptake, release, conversion per interface,
     * production per reaction: docs/output-format.md), where there are any */
    char *chem =
        H5Aexists(f, "chemistry_columns") > 0 ? read_attr_str(f, "chemistry_columns") : NULL;
    int nchem = 0;
    printf("time");
    for (int s = 0; s < nsp; s++)
        printf(",bulk:%s,surface:%s,meanG:%s", names[s], names[s], names[s]);
    for (char *save = NULL, *tok = chem ? strtok_r(chem, ",", &save) : NULL; tok;
         tok = strtok_r(NULL, ",", &save), nchem++)
        printf(",%s", tok);
    printf("\n");
    for (int k = 0; k < ns; k++) {
        printf("%.12g", step_time(f, k));
        for (int s = 0; s < nsp; s++) {
            char name[512];
            size_t n = 0;
            snprintf(name, sizeof name, "steps/%06d/C/%s", k, names[s]);
            double *C = read_ds(f, name, &n);
            snprintf(name, sizeof name, "particles/volume/%s", names[s]);
            double *vol = H5Lexists(f, "particles/volume", H5P_DEFAULT) > 0 &&
                                  H5Lexists(f, name, H5P_DEFAULT) > 0
                              ? read_ds(f, name, NULL)
                              : NULL;
            double bulk = 0; /* in units of V; cut cells by their volumes */
            for (size_t i = 0; C && i < n; i++)
                bulk += vol ? C[i] * vol[i] / V : C[i];
            free(vol);
            snprintf(name, sizeof name, "steps/%06d/m/%s", k, names[s]);
            double *m = read_ds(f, name, &n);
            snprintf(name, sizeof name, "particles/surface_area/%s", names[s]);
            double *A = read_ds(f, name, NULL);
            double ms = 0, as = 0;
            for (size_t i = 0; m && A && i < n; i++)
                ms += m[i], as += A[i];
            printf(",%.15g,%.15g,%.15g", C ? bulk * V : NAN, ms, as > 0 ? ms / as : 0.0);
            free(C), free(m), free(A);
        }
        if (nchem > 0) {
            char name[64];
            double v[RDSPH_LEDGER_MAX_COLUMNS];
            snprintf(name, sizeof name, "steps/%06d", k);
            hid_t g = H5Gopen2(f, name, H5P_DEFAULT);
            const int have = g >= 0 && H5Aexists(g, "chemistry") > 0 &&
                             nchem <= RDSPH_LEDGER_MAX_COLUMNS &&
                             read_attr_vec(g, "chemistry", v, nchem) == 0;
            for (int q = 0; q < nchem; q++)
                printf(have ? ",%.15g" : ",", v[q]);
            if (g >= 0)
                H5Gclose(g);
        }
        printf("\n");
    }
    free(chem);
    free(species);
    H5Fclose(f);
    return 0;
}
