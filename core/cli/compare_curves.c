/* compare_curves.c — the curves of `rdsph compare` (compare.h): each
 * variant's series rows from its output, and its bulk profiles along the
 * case's natural axis. */
#include <hdf5.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../io/output.h"
#include "cli.h"
#include "compare.h"

/* Mean surface concentration of species sp: surface mass over area. */
double rdsph_compare_mean_gamma(const rdsph_sim *s, int sp, double *surf)
{
    double b, m, a;
    rdsph_sim_mass(s, sp, &b, &m, &a);
    if (surf)
        *surf = m;
    return a > 0 ? m / a : 0;
}

/* The variant's rows of series.csv from its output's fine series
 * (/series, a row every output.series_every): bulk and surface mass and
 * the mean Gamma (surface mass over the area) per species. */
int rdsph_compare_series_rows(const rdsph_compare_series *q, const char *h5, const rdsph_sim *s)
{
    const rdsph_case *c = s->c;
    hid_t f = H5Fopen(h5, H5F_ACC_RDONLY, H5P_DEFAULT);
    hid_t ds = f >= 0 ? H5Dopen2(f, "series", H5P_DEFAULT) : -1;
    hid_t sp = ds >= 0 ? H5Dget_space(ds) : -1;
    hsize_t dims[2] = {0, 0};
    int rc = sp < 0 || H5Sget_simple_extent_dims(sp, dims, NULL) != 2;
    double *v = rc ? NULL : malloc(sizeof(double) * (dims[0] * dims[1] + 1));
    rc = rc || !v ||
         (dims[0] && H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) < 0);
    /* the columns: time, step, then bulk, surface, inflow per species (series.c) */
    for (size_t r = 0; !rc && r < dims[0]; r++) {
        const double *row = v + r * dims[1];
        fprintf(q->f, "%s,%.10g", q->name, row[0]);
        for (int k = 0; k < c->nsp && 4 + 3 * (hsize_t)k < dims[1]; k++) {
            double b, m, a;
            rdsph_sim_mass(s, k, &b, &m, &a);
            fprintf(q->f, ",%.10g,%.10g,%.10g", row[2 + 3 * k], row[3 + 3 * k],
                    a > 0 ? row[3 + 3 * k] / a : 0.0);
        }
        fputc('\n', q->f);
    }
    free(v);
    if (sp >= 0)
        H5Sclose(sp);
    if (ds >= 0)
        H5Dclose(ds);
    if (f >= 0)
        H5Fclose(f);
    if (rc)
        rdsph_cli_error("compare", RDSPH_EFAIL, "%s: its series cannot be read back", h5);
    return rc ? RDSPH_EFAIL : 0;
}

rdsph_compare_axis rdsph_compare_axis_of(const rdsph_case *c)
{
    rdsph_compare_axis a = {0, -1, 0, {0, 0, 0}, NULL};
    a.name = rdsph_output_natural_axis(c, a.c);
    a.radial = a.name[0] == 'r';
    a.cyl_axis = !strcmp(a.name, "rc") ? 2 : c->dim == 2 ? 2 : -1; /* 2D: the x-y plane */
    a.dir = a.radial ? 0 : a.name[0] - 'x';
    return a;
}

static double coord(const rdsph_compare_axis *a, const double *x)
{
    if (!a->radial)
        return x[a->dir];
    double r2 = 0;
    for (int d = 0; d < 3; d++)
        if (d != a->cyl_axis)
            r2 += (x[d] - a->c[d]) * (x[d] - a->c[d]);
    return sqrt(r2);
}

/* Bulk profiles of every species along the axis at the end: mean C over
 * the interior particles where the species is soluble, in bins over the
 * range the particles span (one per lattice layer along a box axis, 40
 * along a radius). */
void rdsph_compare_profile(FILE *f, const char *name, const rdsph_sim *s,
                           const rdsph_compare_axis *ax)
{
    const rdsph_lattice *L = &s->sc.L;
    const rdsph_case *c = s->c;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (size_t i = 0; i < L->np; i++) {
        double x[3];
        if (rdsph_lat_pos(L, i, x))
            continue;
        double u = coord(ax, x);
        lo = fmin(lo, u), hi = fmax(hi, u);
    }
    if (!(hi > lo))
        return;
    const int nb = ax->radial ? 40 : L->n[ax->dir];
    double *sum = malloc(sizeof(double) * (size_t)nb);
    long *cnt = malloc(sizeof(long) * (size_t)nb);
    if (!sum || !cnt) {
        free(sum), free(cnt);
        return;
    }
    if (!ax->radial) { /* bin edges half a spacing outside the first and last layer */
        lo -= 0.5 * L->dx;
        hi += 0.5 * L->dx;
    }
    for (int sp = 0; sp < c->nsp; sp++) {
        for (int b = 0; b < nb; b++)
            sum[b] = 0, cnt[b] = 0;
        for (size_t i = 0; i < L->np; i++) {
            double x[3];
            if (rdsph_lat_pos(L, i, x) || !c->sp[sp].soluble[L->phase[i]])
                continue;
            int b = (int)((coord(ax, x) - lo) / (hi - lo) * nb);
            b = b < 0 ? 0 : b >= nb ? nb - 1 : b;
            sum[b] += s->st.C[sp][i];
            cnt[b]++;
        }
        for (int b = 0; b < nb; b++)
            if (cnt[b])
                fprintf(f, "%s,%s,%.10g,%.10g\n", name, c->sp[sp].name,
                        lo + (b + 0.5) * (hi - lo) / nb, sum[b] / (double)cnt[b]);
    }
    free(sum), free(cnt);
}
