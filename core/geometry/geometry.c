/* geometry.c — phase labels on the lattice from the case's shapes.
 *
 * Primitives are evaluated at particle centres, so a disk of radius R at
 * spacing dx is the set of lattice points within R (area error O(dx^1.5)).
 * The porous generators are seeded (GSL mt19937) and threshold their field
 * at the lattice quantile of the requested porosity, so the porosity is hit
 * to one particle and the result is reproducible bit for bit. */
#include "geometry.h"

#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int rdsph_porous_generate(int gen, double porosity, double feature, unsigned long seed, int dim,
                          const int *n, double dx, unsigned char *label)
{
    const size_t N = (size_t)n[0] * (size_t)n[1] * (size_t)(dim == 3 ? n[2] : 1);
    const int nz = dim == 3 ? n[2] : 1;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    double *f = calloc(N, sizeof *f);
    if (!rng || !f) {
        gsl_rng_free(rng);
        free(f);
        return -1;
    }
    gsl_rng_set(rng, seed);
    double L[3] = {n[0] * dx, n[1] * dx, nz * dx};
    double vol = L[0] * L[1] * (dim == 3 ? L[2] : 1);
    double rad = 0.5 * feature;
    int rc = 0;
    if (gen == RDSPH_POROUS_BLOBS) {
        /* sum of Gaussian blobs of random sign: a smooth random field whose
         * correlation length is the feature size */
        double sig = 0.5 * feature;
        size_t nb = (size_t)(4.0 * vol / pow(feature, dim)) + 8;
        int reach = (int)ceil(3 * sig / dx);
        for (size_t b = 0; b < nb; b++) {
            double c[3] = {0, 0, 0};
            for (int d = 0; d < dim; d++)
                c[d] = gsl_rng_uniform(rng) * L[d];
            double amp = gsl_rng_uniform(rng) < 0.5 ? -1.0 : 1.0;
            int lo[3], hi[3];
            for (int d = 0; d < 3; d++) {
                if (d >= dim) {
                    lo[d] = 0, hi[d] = 0;
                    continue;
                }
                int ci = (int)floor(c[d] / dx);
                lo[d] = ci - reach, hi[d] = ci + reach;
            }
            for (int z = lo[2]; z <= hi[2]; z++)
                for (int y = lo[1]; y <= hi[1]; y++)
                    for (int x = lo[0]; x <= hi[0]; x++) {
                        int xi[3] = {x, y, z};
                        double r2 = 0;
                        int in = 1;
                        for (int d = 0; d < dim; d++) {
                            if (xi[d] < 0 || xi[d] >= n[d])
                                in = 0;
                            double dd = (xi[d] + 0.5) * dx - c[d];
                            r2 += dd * dd;
                        }
                        if (!in)
                            continue; /* no wrap: sides are symmetry planes */
                        size_t i =
                            ((size_t)z * (size_t)n[1] + (size_t)y) * (size_t)n[0] + (size_t)x;
                        f[i] += amp * exp(-0.5 * r2 / (sig * sig));
                    }
        }
    } else {
        /* overlapping spheres: distance to the nearest sphere surface, a
         * field whose level set 0 is the union; spheres are added until the
         * union covers the solid fraction, then thresholded at the quantile */
        for (size_t i = 0; i < N; i++)
            f[i] = HUGE_VAL;
        double solid = 1 - porosity;
        size_t covered = 0;
        size_t maxs = (size_t)(50.0 * vol / pow(rad, dim)) + 16;
        int reach = (int)ceil(rad / dx) + 1;
        for (size_t s = 0; s < maxs && (double)covered < solid * (double)N; s++) {
            double c[3] = {0, 0, 0};
            for (int d = 0; d < dim; d++)
                c[d] = gsl_rng_uniform(rng) * L[d];
            int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
            for (int d = 0; d < dim; d++) {
                int ci = (int)floor(c[d] / dx);
                lo[d] = ci - reach < 0 ? 0 : ci - reach;
                hi[d] = ci + reach >= n[d] ? n[d] - 1 : ci + reach;
            }
            for (int z = lo[2]; z <= hi[2]; z++)
                for (int y = lo[1]; y <= hi[1]; y++)
                    for (int x = lo[0]; x <= hi[0]; x++) {
                        int xi[3] = {x, y, z};
                        double r2 = 0;
                        for (int d = 0; d < dim; d++) {
                            double dd = (xi[d] + 0.5) * dx - c[d];
                            r2 += dd * dd;
                        }
                        size_t i =
                            ((size_t)z * (size_t)n[1] + (size_t)y) * (size_t)n[0] + (size_t)x;
                        double v = sqrt(r2) - rad;
                        if (v <= 0 && f[i] > 0)
                            covered++;
                        if (v < f[i])
                            f[i] = v;
                    }
        }
        for (size_t i = 0; i < N; i++)
            f[i] = -f[i]; /* larger = more solid, as for blobs */
    }
    /* threshold: the (1 - porosity) largest values are solid */
    double *sorted = malloc(N * sizeof *sorted);
    if (!sorted) {
        rc = -1;
        goto done;
    }
    memcpy(sorted, f, N * sizeof *sorted);
    qsort(sorted, N, sizeof *sorted, cmp_double);
    size_t npore = (size_t)llround(porosity * (double)N);
    if (npore >= N)
        npore = N - 1;
    double thr = sorted[npore];
    /* ties at the threshold: count-based assignment keeps the fraction exact */
    size_t below = 0;
    for (size_t i = 0; i < N; i++)
        below += f[i] < thr;
    size_t ties_pore = npore - below;
    for (size_t i = 0; i < N; i++) {
        if (f[i] < thr)
            label[i] = 0;
        else if (f[i] == thr && ties_pore > 0) {
            label[i] = 0;
            ties_pore--;
        } else
            label[i] = 1;
    }
    free(sorted);
done:
    free(f);
    gsl_rng_free(rng);
    return rc;
}

/* Resolve lattice-dependent shapes (image, porous) into vox over the
 * interior lattice, recursively. */
static int resolve(const rdsph_case *c, const rdsph_lattice *L, rdsph_shape *s)
{
    for (int i = 0; i < s->nkids; i++)
        if (resolve(c, L, &s->kids[i]))
            return -1;
    if (s->kind == RDSPH_SHAPE_POROUS && !s->vox) {
        s->vox = malloc(L->nint);
        if (!s->vox)
            return -1;
        s->vd[0] = L->n[0], s->vd[1] = L->n[1], s->vd[2] = L->n[2];
        if (rdsph_porous_generate(s->gen, s->porosity, s->feature, s->seed, L->dim, L->n, L->dx,
                                  s->vox))
            return -1;
    }
    return 0;
}

/* inside test including voxel shapes, at position x */
static int inside(const rdsph_case *c, const rdsph_shape *s, const double *x)
{
    if (s->kind == RDSPH_SHAPE_IMAGE || s->kind == RDSPH_SHAPE_POROUS) {
        int idx[3] = {0, 0, 0};
        for (int d = 0; d < c->dim; d++) {
            double u = (x[d] - c->lo[d]) / (c->hi[d] - c->lo[d]);
            int k = (int)floor(u * s->vd[d]);
            if (k < 0)
                k = 0;
            if (k >= s->vd[d])
                k = s->vd[d] - 1;
            idx[d] = k;
        }
        size_t i = ((size_t)idx[2] * (size_t)s->vd[1] + (size_t)idx[1]) * (size_t)s->vd[0] +
                   (size_t)idx[0];
        int in = s->vox[i] != 0;
        return s->invert ? !in : in;
    }
    if (s->kind == RDSPH_SHAPE_UNION || s->kind == RDSPH_SHAPE_DIFFERENCE) {
        int in;
        if (s->kind == RDSPH_SHAPE_UNION) {
            in = 0;
            for (int i = 0; i < s->nkids && !in; i++)
                in = inside(c, &s->kids[i], x);
        } else {
            in = inside(c, &s->kids[0], x);
            for (int i = 1; i < s->nkids && in; i++)
                in = !inside(c, &s->kids[i], x);
        }
        return s->invert ? !in : in;
    }
    return rdsph_shape_inside(s, x, c->dim);
}

int rdsph_geometry_mask(const rdsph_case *c, const rdsph_lattice *L, rdsph_shape *s,
                        unsigned char *mask, rdsph_err *err)
{
    if (resolve(c, L, s))
        return rdsph_err_set(err, RDSPH_EFAIL, "out of memory rasterising a shape");
    for (size_t i = 0; i < L->np; i++) {
        double x[3];
        rdsph_lat_pos(L, i, x);
        mask[i] = (unsigned char)inside(c, s, x);
    }
    return 0;
}

int rdsph_geometry_phase_at(const rdsph_case *c, const double *x)
{
    int p = 0;
    for (int g = 0; g < c->ngeo; g++)
        if (inside(c, &c->geo[g], x))
            p = c->geo_phase[g];
    return p;
}

double rdsph_geometry_fraction(const rdsph_case *c, const rdsph_lattice *L, size_t i, int p,
                               int sub)
{
    double x0[3], x[3] = {0, 0, 0};
    rdsph_lat_pos(L, i, x0);
    const int sz = L->dim == 3 ? sub : 1;
    int hit = 0, tot = 0;
    for (int a = 0; a < sub; a++)
        for (int b = 0; b < sub; b++)
            for (int k = 0; k < sz; k++) {
                x[0] = x0[0] + ((a + 0.5) / sub - 0.5) * L->dx;
                x[1] = x0[1] + ((b + 0.5) / sub - 0.5) * L->dx;
                x[2] = L->dim == 3 ? x0[2] + ((k + 0.5) / sub - 0.5) * L->dx : 0;
                hit += rdsph_geometry_phase_at(c, x) == p;
                tot++;
            }
    return (double)hit / tot;
}

int rdsph_geometry_rasterise(rdsph_case *c, rdsph_lattice *L, rdsph_err *err)
{
    memset(L->phase, 0, L->np);
    for (int g = 0; g < c->ngeo; g++)
        if (resolve(c, L, &c->geo[g]))
            return rdsph_err_set(err, RDSPH_EFAIL, "out of memory rasterising the geometry");
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < L->np; i++) {
        double x[3];
        if (rdsph_lat_pos(L, i, x))
            continue;
        unsigned char p = 0;
        for (int g = 0; g < c->ngeo; g++)
            if (inside(c, &c->geo[g], x))
                p = (unsigned char)c->geo_phase[g];
        L->phase[i] = p;
    }
    for (size_t k = 0; k < L->nghost; k++)
        L->phase[L->ghost[k]] = L->phase[L->gsrc[k]];
    return 0;
}
