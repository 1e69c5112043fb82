/* post_read.c — the checked reader of output files behind `rdsph profile`
 * and `rdsph series` (post.c).
 *
 * Both read the output through one checked reader (out_open): the file
 * must be an rdsph output as docs/output-format.md lays it out, every table
 * of the type and size it says (positions finite, phase indices within the
 * phases table, dx finite and positive and agreeing with the positions),
 * and every field read is one number per particle.  A file that is not is
 * refused with one line "rdsph CMD: error: FILE: what is wrong (what was
 * expected)", exit 2, as rdsph.read refuses it.  NaN or Inf in a field is
 * data: series sums it (NaN), profile leaves it out and says so.  Outputs
 * without `complete` (cut by a crash) are left out, as a restart does. */
#include <hdf5.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "../util.h"
#include "cli.h"
#include "post.h"

/* One line on stderr: "rdsph CMD: error: FILE: MESSAGE" (control
 * characters a file's names may hold printed as spaces); returns -1. */
__attribute__((format(printf, 2, 3))) int rdsph_post_bad(const out_file *o, const char *fmt, ...)
{
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    for (char *c = msg; *c; c++)
        if ((unsigned char)*c < 32 || *c == 127)
            *c = ' ';
    rdsph_cli_error(o->cmd, RDSPH_EINPUT, "%s: %s", o->path, msg);
    return -1;
}

/* A name from the file, printable: other bytes as '?', cut at 40. */
static const char *show(char *buf, size_t len, const char *s)
{
    size_t u = 0;
    for (; *s && u + 4 < len && u < 40; s++)
        buf[u++] = (*s >= 32 && *s < 127) ? *s : '?';
    if (*s)
        buf[u++] = '.', buf[u++] = '.', buf[u++] = '.';
    buf[u] = 0;
    return buf;
}

static const char *holds(H5T_class_t c)
{
    return c == H5T_STRING     ? "text"
           : c == H5T_INTEGER  ? "integers"
           : c == H5T_FLOAT    ? "numbers"
           : c == H5T_COMPOUND ? "a compound type"
                               : "values of another type";
}

/* Where an attribute is, for messages: "attribute 'dx'" or "attribute
 * 'time' of steps/000002". */
static const char *where(char *buf, size_t len, const char *obj, const char *name)
{
    snprintf(buf, len, "attribute '%s'%s%s", name, *obj ? " of " : "", obj);
    return buf;
}

/* Open attribute name of object obj (its path for messages: "" the file):
 * 0 and *a, 1 where it is absent and not required, -1 (said). */
static int attr_open(const out_file *o, hid_t obj, const char *path, const char *name, int required,
                     hid_t *a)
{
    char w[256];
    if (H5Aexists(obj, name) <= 0) {
        if (!required)
            return 1;
        return rdsph_post_bad(o, "no %s (an rdsph output has it)", where(w, sizeof w, path, name));
    }
    if ((*a = H5Aopen(obj, name, H5P_DEFAULT)) < 0)
        return rdsph_post_bad(o, "%s cannot be read", where(w, sizeof w, path, name));
    return 0;
}

/* n numbers of an attribute (finite where asked): 0, 1 absent (not
 * required), -1 (said). */
int rdsph_post_attr_nums(const out_file *o, hid_t obj, const char *path, const char *name, int n,
                         int required, int finite, double *v)
{
    hid_t a;
    const int rc = attr_open(o, obj, path, name, required, &a);
    if (rc)
        return rc;
    char w[256];
    where(w, sizeof w, path, name);
    hid_t t = H5Aget_type(a), sp = H5Aget_space(a);
    const H5T_class_t c = H5Tget_class(t);
    const hssize_t cnt = H5Sget_simple_extent_npoints(sp);
    int bad = 0;
    if (c != H5T_INTEGER && c != H5T_FLOAT)
        bad = rdsph_post_bad(o, "%s holds %s (expected %s)", w, holds(c),
                             n > 1 ? "numbers" : "a number");
    else if (cnt != n)
        bad = rdsph_post_bad(o, "%s has %lld values (expected %d)", w, (long long)cnt, n);
    else if (H5Aread(a, H5T_NATIVE_DOUBLE, v) < 0)
        bad = rdsph_post_bad(o, "%s cannot be read", w);
    for (int i = 0; !bad && finite && i < n; i++)
        if (!isfinite(v[i]))
            bad = rdsph_post_bad(o, "%s is %g (expected a finite number)", w, v[i]);
    H5Sclose(sp);
    H5Tclose(t);
    H5Aclose(a);
    return bad;
}

/* The strings of an open attribute (fixed or variable length, one or a
 * list): one allocation, the pointer array then the text; NULL (said). */
static char **attr_strings(const out_file *o, hid_t a, const char *w, int *count)
{
    hid_t t = H5Aget_type(a), sp = H5Aget_space(a);
    const H5T_class_t c = H5Tget_class(t);
    const hssize_t cnt = H5Sget_simple_extent_npoints(sp);
    const int vlen = H5Tis_variable_str(t) > 0;
    const size_t width = vlen ? 0 : H5Tget_size(t);
    char **res = NULL, *raw = NULL;
    if (c != H5T_STRING)
        rdsph_post_bad(o, "%s holds %s (expected text)", w, holds(c));
    else if (H5Sget_simple_extent_ndims(sp) > 1 || cnt < 0 || cnt > INT32_MAX / 2)
        rdsph_post_bad(o, "%s is not a list of names", w);
    else if (!(raw = calloc((size_t)cnt + 1, vlen ? sizeof(char *) : width + 1)) ||
             H5Aread(a, t, raw) < 0)
        rdsph_post_bad(o, "%s cannot be read", w);
    else {
        size_t total = 0;
        for (hssize_t i = 0; i < cnt; i++)
            total += (vlen ? strlen(((char **)raw)[i] ? ((char **)raw)[i] : "")
                           : strnlen(raw + (size_t)i * width, width)) +
                     1;
        res = malloc(sizeof(char *) * ((size_t)cnt + 1) + total + 1);
        char *text = res ? (char *)(res + cnt + 1) : NULL;
        for (hssize_t i = 0; res && i < cnt; i++) {
            const char *s = vlen ? ((char **)raw)[i] : raw + (size_t)i * width;
            const size_t l = vlen ? strlen(s ? s : "") : strnlen(s, width);
            res[i] = text;
            memcpy(text, s ? s : "", l);
            text[l] = 0;
            text += l + 1;
        }
        if (!res)
            rdsph_post_bad(o, "%s is too large to read", w);
        else
            *count = (int)cnt;
        for (hssize_t i = 0; vlen && i < cnt; i++)
            H5free_memory(((char **)raw)[i]);
    }
    free(raw);
    H5Sclose(sp);
    H5Tclose(t);
    return res;
}

/* A table of names (phases, species; columns: chemistry_columns, whose
 * entries are "kind:name[:name]"): a list of strings, or rdsph 0.1's one
 * string "a,b"; each a valid name, none twice.  NULL where absent and not
 * required (*count 0) or malformed (said, *count -1). */
char **rdsph_post_attr_names(const out_file *o, const char *name, int columns, int required,
                             int *count)
{
    hid_t a;
    char w[256], s1[64];
    *count = -1;
    const int rc = attr_open(o, o->f, "", name, required, &a);
    if (rc)
        return rc > 0 ? (*count = 0, NULL) : NULL;
    where(w, sizeof w, "", name);
    int n = 0;
    char **v = attr_strings(o, a, w, &n);
    H5Aclose(a);
    if (v && n == 1 && !v[0][0]) /* rdsph 0.1: joined, none */
        n = 0;
    if (v && n == 1 && strchr(v[0], ',')) { /* rdsph 0.1: joined */
        char *joined = v[0];
        int k = 1;
        for (char *c = joined; *c; c++)
            k += *c == ',';
        char **w2 = malloc(sizeof(char *) * (size_t)(k + 1) + strlen(joined) + 1);
        char *text = w2 ? (char *)(w2 + k + 1) : NULL;
        if (w2) {
            strcpy(text, joined);
            n = 0;
            for (char *save = NULL, *tok = strtok_r(text, ",", &save); tok;
                 tok = strtok_r(NULL, ",", &save))
                w2[n++] = tok;
        }
        free(v);
        v = w2;
    }
    for (int i = 0; v && i < n; i++) {
        int ok = columns ? v[i][0] != 0 : rdsph_name_valid(v[i], RDSPH_NAME_DASH);
        for (const char *c = v[i]; ok && columns && *c; c++)
            ok = *c > 32 && *c < 127 && *c != ',' && *c != '"';
        for (int j = 0; ok && j < i; j++)
            if (!strcmp(v[i], v[j])) {
                rdsph_post_bad(o, "%s names '%s' twice (expected each once)", w, v[i]);
                free(v);
                return NULL;
            }
        if (!ok) {
            rdsph_post_bad(
                o, "%s: entry %d of %d, '%s', is not a %s", w, i + 1, n, show(s1, sizeof s1, v[i]),
                columns ? "column name (printable, no ',' or '\"')"
                        : "name (expected a letter, then letters, digits, '_' or '-', at "
                          "most 63)");
            free(v);
            return NULL;
        }
    }
    if (v)
        *count = n;
    return v;
}

/* Does the path (a/b/c) lead to an object: every component checked. */
static int exists(hid_t f, const char *path)
{
    char buf[512];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *c = buf;; c++)
        if (*c == '/' || !*c) {
            const char end = *c;
            *c = 0;
            if (H5Lexists(f, buf, H5P_DEFAULT) <= 0 || H5Oexists_by_name(f, buf, H5P_DEFAULT) <= 0)
                return 0;
            if (!end)
                return 1;
            *c = '/';
        }
}

/* What a dataset must be: rows values (cols 0) or rows x cols numbers. */
typedef struct ds_spec {
    size_t rows;     /* 0: any count, returned in *got */
    int cols;        /* 0: a vector */
    int required;    /* else *absent says it is not there */
    const char *why; /* why it should be there */
    const char *per; /* a row per what: "particle", "phase" */
} ds_spec;

/* Dataset name as doubles, as w says; NULL where it is absent and not
 * required (*absent 1), or malformed (said). */
static double *ds_read(const out_file *o, const char *name, ds_spec w, size_t *got, int *absent)
{
    const size_t rows = w.rows;
    const int cols = w.cols, required = w.required;
    const char *why = w.why;
    if (absent)
        *absent = 0;
    if (!exists(o->f, name)) {
        if (!required && absent)
            *absent = 1;
        else
            rdsph_post_bad(o, "no dataset %s (%s)", name, why);
        return NULL;
    }
    hid_t d = H5Dopen2(o->f, name, H5P_DEFAULT);
    if (d < 0) {
        hid_t g = H5Gopen2(o->f, name, H5P_DEFAULT);
        rdsph_post_bad(o, "%s is %s, not a dataset (%s)", name, g >= 0 ? "a group" : "damaged",
                       why);
        if (g >= 0)
            H5Gclose(g);
        return NULL;
    }
    hid_t t = H5Dget_type(d), sp = H5Dget_space(d);
    const H5T_class_t c = H5Tget_class(t);
    hsize_t dims[H5S_MAX_RANK] = {0};
    const int rank = H5Sget_simple_extent_dims(sp, dims, NULL);
    const int want = cols ? 2 : 1;
    double *buf = NULL;
    if (c != H5T_INTEGER && c != H5T_FLOAT)
        rdsph_post_bad(o, "%s holds %s (expected numbers)", name, holds(c));
    else if (rank != want || (rows && dims[0] != rows) || (cols && dims[1] != (hsize_t)cols)) {
        char shape[128] = "";
        for (int r = 0, u = 0; r < rank && u < 100; r++)
            u += snprintf(shape + u, sizeof shape - (size_t)u, "%s%llu", r ? " x " : "",
                          (unsigned long long)dims[r]);
        if (rows)
            rdsph_post_bad(o, "%s has %s%s%s (expected one value per %s: %zu)", name,
                           rank == 1 ? "" : "shape [", shape,
                           rank != 1      ? "]"
                           : dims[0] == 1 ? " value"
                                          : " values",
                           w.per, rows);
        else
            rdsph_post_bad(o, "%s has shape [%s] (expected [N x %d])", name, shape, cols);
    } else if (dims[0] > SIZE_MAX / sizeof(double) / (size_t)(cols ? cols : 1) ||
               !(buf = malloc(sizeof(double) * (size_t)dims[0] * (size_t)(cols ? cols : 1) + 1)))
        rdsph_post_bad(o, "%s is too large to read (%llu rows)", name, (unsigned long long)dims[0]);
    else if (H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) {
        rdsph_post_bad(o, "%s cannot be read, its data are damaged (HDF5 cannot decode them)",
                       name);
        free(buf);
        buf = NULL;
    }
    if (buf && got)
        *got = (size_t)dims[0];
    H5Sclose(sp);
    H5Tclose(t);
    H5Dclose(d);
    return buf;
}

/* The first non-finite value of v[n], or -1. */
static long first_nonfinite(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return (long)i;
    return -1;
}

/* The complete outputs (those with `complete`; files that never write it:
 * those with a time), in order, and their times. */
static int out_steps(out_file *o)
{
    if (!exists(o->f, "steps"))
        return rdsph_post_bad(o, "no group steps (an rdsph output keeps its outputs there)");
    hid_t g = H5Gopen2(o->f, "steps", H5P_DEFAULT);
    H5G_info_t info;
    if (g < 0 || H5Gget_info(g, &info) < 0) {
        if (g >= 0)
            H5Gclose(g);
        return rdsph_post_bad(o, "steps is not a group (an rdsph output keeps its outputs there)");
    }
    const size_t m = (size_t)info.nlinks;
    o->step = calloc(m + 1, sizeof *o->step);
    o->time = calloc(m + 1, sizeof *o->time);
    unsigned char *done = calloc(m + 1, 1);
    int rc = o->step && o->time && done ? 0 : rdsph_post_bad(o, "out of memory for %zu outputs", m);
    int any = 0, k = 0;
    for (size_t i = 0; !rc && i < m; i++) { /* by name: 000000, 000001, ... */
        char name[64], s1[64];
        const ssize_t l = H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, (hsize_t)i, name,
                                             sizeof name, H5P_DEFAULT);
        int digits = l == 6;
        for (int c = 0; digits && c < 6; c++)
            digits = name[c] >= '0' && name[c] <= '9';
        hid_t s = digits ? H5Gopen2(g, name, H5P_DEFAULT) : -1;
        if (s < 0) {
            rc = rdsph_post_bad(o, "steps/%s is not an output (expected groups steps/NNNNNN)",
                                l < 0 ? "?" : show(s1, sizeof s1, name));
            break;
        }
        memcpy(o->step[i], name, 7);
        done[i] = (unsigned char)(H5Aexists(s, "complete") > 0 ? 2 : H5Aexists(s, "time") > 0);
        any |= done[i] == 2;
        H5Gclose(s);
    }
    for (size_t i = 0; !rc && i < m; i++) {
        if (done[i] != (any ? 2 : 1))
            continue;
        char path[16];
        snprintf(path, sizeof path, "steps/%s", o->step[i]);
        hid_t s = H5Gopen2(o->f, path, H5P_DEFAULT);
        rc = rdsph_post_attr_nums(o, s, path, "time", 1, 1, 1, &o->time[k]);
        memmove(o->step[k++], o->step[i], 8);
        H5Gclose(s);
    }
    o->ns = k;
    free(done);
    H5Gclose(g);
    return rc;
}

/* The file's scalars: dimension, dx, volume, the natural axis. */
static int out_scalars(out_file *o)
{
    double dim, v[3];
    if (rdsph_post_attr_nums(o, o->f, "", "dimension", 1, 1, 1, &dim))
        return -1;
    if (dim != 2 && dim != 3)
        return rdsph_post_bad(o, "attribute 'dimension' is %g (expected 2 or 3)", dim);
    o->dim = (int)dim;
    if (rdsph_post_attr_nums(o, o->f, "", "dx", 1, 1, 1, &o->dx))
        return -1;
    if (!(o->dx > 0))
        return rdsph_post_bad(
            o, "attribute 'dx' is %g (expected the particle spacing, a positive length)", o->dx);
    o->V = pow(o->dx, o->dim);
    const int rc = rdsph_post_attr_nums(o, o->f, "", "volume", 1, 0, 1, v);
    if (rc < 0)
        return -1;
    if (rc == 0 && !(v[0] > 0))
        return rdsph_post_bad(
            o, "attribute 'volume' is %g (expected a particle's volume, positive)", v[0]);
    if (rc == 0)
        o->V = v[0];
    int na = 0;
    char **ax = rdsph_post_attr_names(o, "natural_axis", 1, 0, &na);
    if (na < 0)
        return -1;
    static const char *const axes[] = {"r", "rs", "rc", "x", "y", "z"};
    int ok = na == 0;
    for (int i = 0; na == 1 && i < 6; i++)
        ok |= !strcmp(ax[0], axes[i]);
    if (ok && na == 1)
        snprintf(o->axis, sizeof o->axis, "%s", ax[0]);
    free(ax);
    if (!ok)
        return rdsph_post_bad(o, "attribute 'natural_axis' is not one of r, rs, rc, x, y, z");
    const int c = rdsph_post_attr_nums(o, o->f, "", "natural_axis_centre", 3, 0, 1, o->centre);
    o->has_centre = c == 0;
    return c < 0 ? -1 : 0;
}

/* Positions (finite), phases (indices into the phases table), and where
 * the file has n (not rdsph 0.1) the lattice: n's product is the particle
 * count and the positions span (n - 1) dx along each axis. */
static int out_particles(out_file *o)
{
    const ds_spec need = {0, 3, 1, "an rdsph output has it", "particle"};
    o->pos = ds_read(o, "particles/position", need, &o->N, NULL);
    if (!o->pos)
        return -1;
    if (o->N == 0)
        return rdsph_post_bad(o, "particles/position has no rows (expected at least one particle)");
    long bad = first_nonfinite(o->pos, 3 * o->N);
    if (bad >= 0)
        return rdsph_post_bad(o,
                              "particles/position is not finite at particle %ld (expected finite "
                              "coordinates)",
                              bad / 3);
    const ds_spec one = {o->N, 0, 1, need.why, "particle"};
    double *ph = ds_read(o, "particles/phase", one, NULL, NULL);
    o->phase = ph ? malloc(sizeof(int) * o->N) : NULL;
    for (size_t i = 0; o->phase && i < o->N; i++) {
        if (!(ph[i] >= 0 && ph[i] < o->P && ph[i] == floor(ph[i]))) {
            rdsph_post_bad(o,
                           "particles/phase is %g at particle %zu (expected an index into the %d "
                           "phases, 0 to %d)",
                           ph[i], i, o->P, o->P - 1);
            free(o->phase);
            o->phase = NULL;
            break;
        }
        o->phase[i] = (int)ph[i];
    }
    free(ph);
    if (!o->phase)
        return -1;
    double n[3], lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    const int rc = rdsph_post_attr_nums(o, o->f, "", "n", 3, 0, 1, n);
    if (rc)
        return rc < 0 ? -1 : 0;
    if (!(n[0] >= 1 && n[1] >= 1 && n[2] >= 1) || n[0] != floor(n[0]) || n[1] != floor(n[1]) ||
        n[2] != floor(n[2]) || n[0] * n[1] * n[2] != (double)o->N)
        return rdsph_post_bad(
            o,
            "attribute 'n' is [%g, %g, %g] (expected particles along x, y, z, %zu "
            "in all as particles/position has)",
            n[0], n[1], n[2], o->N);
    double big = o->dx;
    for (size_t i = 0; i < o->N; i++)
        for (int d = 0; d < 3; d++) {
            const double x = o->pos[3 * i + d];
            lo[d] = fmin(lo[d], x), hi[d] = fmax(hi[d], x), big = fmax(big, fabs(x));
        }
    for (int d = 0; d < 3; d++) {
        const double span = hi[d] - lo[d], want = (n[d] - 1) * o->dx;
        if (fabs(span - want) > 1e-6 * fmax(span, want) + 1e-12 * (big + o->dx))
            return rdsph_post_bad(
                o,
                "attribute 'dx' = %g does not fit the positions: they span %g along "
                "%c (expected %g particles at dx: %g)",
                o->dx, span, "xyz"[d], n[d], want);
    }
    return 0;
}

static double *out_table(const out_file *o, const char *table, const char *sp, int *absent);

/* Which phases dissolve each species (species/SP/soluble, one per phase),
 * and the species' interface areas and cut-cell volumes where there are. */
static int out_species(out_file *o)
{
    o->soluble = calloc((size_t)o->S * (size_t)o->P + 1, 1);
    o->area = calloc((size_t)o->S + 1, sizeof *o->area);
    o->vol = calloc((size_t)o->S + 1, sizeof *o->vol);
    if (!o->soluble || !o->area || !o->vol)
        return rdsph_post_bad(o, "out of memory for %d species", o->S);
    char why[96];
    snprintf(why, sizeof why, "attribute 'species' lists %d; each has one", o->S);
    const ds_spec w = {(size_t)o->P, 0, 1, why, "phase"};
    for (int s = 0; s < o->S; s++) {
        char name[128];
        snprintf(name, sizeof name, "species/%s/soluble", o->species[s]);
        double *v = ds_read(o, name, w, NULL, NULL);
        if (!v)
            return -1;
        for (int p = 0; p < o->P; p++)
            o->soluble[(size_t)s * (size_t)o->P + (size_t)p] = v[p] != 0;
        free(v);
        int absent = 0;
        o->area[s] = out_table(o, "surface_area", o->species[s], &absent);
        if (!o->area[s] && !absent)
            return -1;
        o->vol[s] = out_table(o, "volume", o->species[s], &absent);
        if (!o->vol[s] && !absent)
            return -1;
    }
    return 0;
}

void rdsph_post_close(out_file *o)
{
    free(o->phases), free(o->species), free(o->pos), free(o->phase), free(o->soluble);
    free(o->step), free(o->time);
    for (int s = 0; s < o->S && o->area && o->vol; s++)
        free(o->area[s]), free(o->vol[s]);
    free(o->area), free(o->vol);
    if (o->f >= 0)
        H5Fclose(o->f);
    o->f = -1;
}

/* Is there an HDF5 signature at 0, 512, 1024, ... (a user block). */
static int hdf5_signature(const char *path)
{
    FILE *fp = fopen(path, "rb");
    int yes = 0;
    for (long at = 0; fp && !yes && at < (1L << 30); at = at ? 2 * at : 512) {
        unsigned char sig[8];
        if (fseek(fp, at, SEEK_SET) || fread(sig, 1, 8, fp) != 8)
            break;
        yes = !memcmp(sig, "\211HDF\r\n\032\n", 8);
    }
    if (fp)
        fclose(fp);
    return yes;
}

/* Open and check an output; 0, or -1 (said, and *o closed). */
int rdsph_post_open(out_file *o, const char *cmd, const char *path)
{
    memset(o, 0, sizeof *o);
    o->cmd = cmd, o->path = path, o->f = -1;
    struct stat sb;
    memset(&sb, 0, sizeof sb);
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode))
        return rdsph_post_bad(o, "is %s (expected an rdsph output file)",
                              S_ISDIR(sb.st_mode) ? "a directory" : "not a regular file");
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    if (!hdf5_signature(path))
        return rdsph_post_bad(o,
                              "not an HDF5 file (expected an rdsph output: HDF5, from rdsph run)");
    o->f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (o->f < 0)
        return rdsph_post_bad(o,
                              "HDF5 cannot open it (an HDF5 file cut short or damaged: %lld bytes)",
                              (long long)sb.st_size);
    if (H5Aexists(o->f, "dimension") <= 0 && H5Aexists(o->f, "species") <= 0) {
        rdsph_post_bad(
            o, "not an rdsph output (it has no 'dimension' or 'species' attribute; rdsph run "
               "writes them)");
        rdsph_post_close(o);
        return -1;
    }
    int rc = out_scalars(o);
    if (!rc && (o->phases = rdsph_post_attr_names(o, "phases", 0, 1, &o->P)) == NULL && o->P != 0)
        rc = -1;
    if (!rc && (o->species = rdsph_post_attr_names(o, "species", 0, 1, &o->S)) == NULL && o->S != 0)
        rc = -1;
    if (!rc)
        rc = out_steps(o);
    if (!rc)
        rc = out_particles(o);
    if (!rc)
        rc = out_species(o);
    if (rc)
        rdsph_post_close(o);
    return rc;
}

/* Field KIND/SP of output k, one value per particle: NULL where absent
 * (*absent 1) or malformed (said). */
double *rdsph_post_field(const out_file *o, int k, char kind, const char *sp, int *absent)
{
    char name[128], last[128], why[160];
    snprintf(name, sizeof name, "steps/%s/%c/%s", o->step[k], kind, sp);
    snprintf(last, sizeof last, "steps/%s/%c/%s", o->step[o->ns - 1], kind, sp);
    /* the last output decides which fields there are: every output has them */
    const int req = k != o->ns - 1 && exists(o->f, last);
    snprintf(why, sizeof why, "the last output has %c:%s; every output should", kind, sp);
    const ds_spec w = {o->N, 0, req, why, "particle"};
    return ds_read(o, name, w, NULL, absent);
}

/* A per-particle table of species sp (particles/surface_area/SP,
 * particles/volume/SP): finite; NULL where absent (*absent) or malformed. */
static double *out_table(const out_file *o, const char *table, const char *sp, int *absent)
{
    char name[128];
    snprintf(name, sizeof name, "particles/%s/%s", table, sp);
    const ds_spec w = {o->N, 0, 0, "", "particle"};
    double *v = ds_read(o, name, w, NULL, absent);
    const long bad = v ? first_nonfinite(v, o->N) : -1;
    if (bad >= 0) {
        rdsph_post_bad(o, "%s is not finite at particle %ld (expected finite %ss)", name, bad,
                       strcmp(table, "volume") ? "area" : "volume");
        free(v);
        return NULL;
    }
    return v;
}

int rdsph_post_species_index(const out_file *o, const char *sp)
{
    for (int s = 0; s < o->S; s++)
        if (!strcmp(o->species[s], sp))
            return s;
    return -1;
}

/* "a, b, c" of the species, at most 8, for messages. */
const char *rdsph_post_species_list(const out_file *o, char *buf, size_t len)
{
    rdsph_join(buf, len, (const char *const *)o->species, o->S < 8 ? o->S : 8);
    if (o->S > 8)
        snprintf(buf + strlen(buf), len - strlen(buf), ", ... (%d in all)", o->S);
    return buf;
}

char **rdsph_post_attr_names_of(const out_file *o, const char *obj, const char *name, int *count)
{
    *count = -1;
    hid_t d = H5Oopen(o->f, obj, H5P_DEFAULT), a;
    if (d < 0) {
        rdsph_post_bad(o, "cannot open /%s", obj);
        return NULL;
    }
    char w[256], s1[64];
    int n = 0;
    char **v = NULL;
    if (!attr_open(o, d, obj, name, 1, &a)) {
        where(w, sizeof w, obj, name);
        v = attr_strings(o, a, w, &n);
        H5Aclose(a);
    }
    H5Oclose(d);
    for (int i = 0; v && i < n; i++) {
        int ok = v[i][0] != 0;
        for (const char *c = v[i]; ok && *c; c++)
            ok = *c > 32 && *c < 127 && *c != ',' && *c != '"';
        if (!ok) {
            rdsph_post_bad(o, "%s: entry %d, '%s', is not a column name (printable, no ',')", w,
                           i + 1, show(s1, sizeof s1, v[i]));
            free(v);
            return NULL;
        }
    }
    if (v)
        *count = n;
    return v;
}
