/* geometry.c — phase labels on the lattice from the case's shapes.
 *
 * Primitives are evaluated at particle centres, so a disk of radius R at
 * spacing dx is the set of lattice points within R (area error O(dx^1.5)).
 * The porous generators are seeded (GSL mt19937) and threshold their field
 * at the lattice quantile of the requested porosity, so the porosity is hit
 * to one particle and the result is reproducible bit for bit. */
#include "geometry.h"

#include "shape.h"

#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The k-th smallest of a[0..n) (a is reordered): Hoare's selection with a
 * median-of-three pivot, O(n) on average; the value is the sorted array's
 * a[k], whatever the order it leaves. */
static double kth_smallest(double *a, long n, long k)
{
    long lo = 0, hi = n - 1;
    while (lo < hi) {
        const double x = a[lo], y = a[lo + (hi - lo) / 2], z = a[hi];
        const double pivot = x < y ? (y < z ? y : x < z ? z : x) : (x < z ? x : y < z ? z : y);
        long i = lo, j = hi;
        while (i <= j) {
            while (a[i] < pivot)
                i++;
            while (a[j] > pivot)
                j--;
            if (i <= j) {
                const double t = a[i];
                a[i++] = a[j], a[j--] = t;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            return a[k];
    }
    return a[k];
}

static void porous_blobs(gsl_rng *rng, double feature, int dim, const int *n, double dx,
                         const double *L, double vol, double *f)
{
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
                    size_t i = ((size_t)z * (size_t)n[1] + (size_t)y) * (size_t)n[0] + (size_t)x;
                    f[i] += amp * exp(-0.5 * r2 / (sig * sig));
                }
    }
}

static void porous_spheres(gsl_rng *rng, double porosity, double feature, int dim, const int *n,
                           double dx, const double *L, double vol, double *f)
{
    const size_t N = (size_t)n[0] * (size_t)n[1] * (size_t)(dim == 3 ? n[2] : 1);
    const double rad = 0.5 * feature;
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
                    size_t i = ((size_t)z * (size_t)n[1] + (size_t)y) * (size_t)n[0] + (size_t)x;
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

/* the (1 - porosity) N largest values of f are solid (1), the rest pore
 * (0), ties at the threshold counted so the fraction is exact; -1 if out of
 * memory */
static int porous_threshold(const double *f, size_t N, double porosity, unsigned char *label)
{
    double *sorted = malloc(N * sizeof *sorted);
    if (!sorted)
        return -1;
    memcpy(sorted, f, N * sizeof *sorted);
    size_t npore = (size_t)llround(porosity * (double)N);
    if (npore >= N)
        npore = N - 1;
    const double thr = kth_smallest(sorted, (long)N, (long)npore);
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
    return 0;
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
    int rc = 0;
    if (gen == RDSPH_POROUS_BLOBS)
        porous_blobs(rng, feature, dim, n, dx, L, vol, f);
    else
        porous_spheres(rng, porosity, feature, dim, n, dx, L, vol, f);
    if (porous_threshold(f, N, porosity, label))
        rc = -1;
    free(f);
    gsl_rng_free(rng);
    return rc;
}

/* The generated voxels of shape s, or NULL. */
static const unsigned char *generated(const rdsph_geometry *g, const rdsph_shape *s)
{
    for (int k = 0; k < g->ngen; k++)
        if (g->shape[k] == s)
            return g->vox[k];
    return NULL;
}

/* Resolve lattice-dependent shapes (porous generators) into voxels over the
 * interior lattice, recursively.  The case is not written. */
static int resolve(rdsph_geometry *g, const rdsph_lattice *L, const rdsph_shape *s)
{
    for (int i = 0; i < s->nkids; i++)
        if (resolve(g, L, &s->kids[i]))
            return -1;
    if (s->kind != RDSPH_SHAPE_POROUS || generated(g, s))
        return 0;
    if (g->ngen == g->cap) {
        int nc = g->cap ? 2 * g->cap : 4;
        const rdsph_shape **ns = realloc(g->shape, sizeof *ns * (size_t)nc);
        if (!ns)
            return -1;
        g->shape = ns;
        unsigned char **nv = realloc(g->vox, sizeof *nv * (size_t)nc);
        if (!nv)
            return -1;
        g->vox = nv;
        g->cap = nc;
    }
    unsigned char *v = malloc(L->nint);
    if (!v)
        return -1;
    if (rdsph_porous_generate(s->gen, s->porosity, s->feature, s->seed, L->dim, L->n, L->dx, v)) {
        free(v);
        return -1;
    }
    g->shape[g->ngen] = s;
    g->vox[g->ngen++] = v;
    return 0;
}

/* inside test including voxel shapes, at position x */
static int inside(const rdsph_geometry *g, const rdsph_shape *s, const double *x)
{
    const rdsph_case *c = g->c;
    if (s->kind == RDSPH_SHAPE_IMAGE || s->kind == RDSPH_SHAPE_POROUS) {
        const unsigned char *vox = s->kind == RDSPH_SHAPE_IMAGE ? s->vox : generated(g, s);
        const int *vd = s->kind == RDSPH_SHAPE_IMAGE ? s->vd : g->n;
        int idx[3] = {0, 0, 0};
        for (int d = 0; d < c->dim; d++) {
            double u = (x[d] - c->lo[d]) / (c->hi[d] - c->lo[d]);
            int k = (int)floor(u * vd[d]);
            if (k < 0)
                k = 0;
            if (k >= vd[d])
                k = vd[d] - 1;
            idx[d] = k;
        }
        size_t i =
            ((size_t)idx[2] * (size_t)vd[1] + (size_t)idx[1]) * (size_t)vd[0] + (size_t)idx[0];
        int in = vox[i] != 0;
        return s->invert ? !in : in;
    }
    if (s->kind == RDSPH_SHAPE_UNION || s->kind == RDSPH_SHAPE_DIFFERENCE) {
        int in;
        if (s->kind == RDSPH_SHAPE_UNION) {
            in = 0;
            for (int i = 0; i < s->nkids && !in; i++)
                in = inside(g, &s->kids[i], x);
        } else {
            in = inside(g, &s->kids[0], x);
            for (int i = 1; i < s->nkids && in; i++)
                in = !inside(g, &s->kids[i], x);
        }
        return s->invert ? !in : in;
    }
    return rdsph_shape_inside(s, x, c->dim);
}

static int shape_analytic(const rdsph_shape *s)
{
    if (s->kind == RDSPH_SHAPE_IMAGE || s->kind == RDSPH_SHAPE_POROUS)
        return 0;
    for (int i = 0; i < s->nkids; i++)
        if (!shape_analytic(&s->kids[i]))
            return 0;
    return 1;
}

int rdsph_geometry_init(rdsph_geometry *g, const rdsph_case *c, const rdsph_lattice *L, int parts,
                        rdsph_err *err)
{
    memset(g, 0, sizeof *g);
    g->c = c;
    for (int d = 0; d < 3; d++)
        g->n[d] = L->n[d];
    g->analytic = 1;
    for (int k = 0; k < c->ngeo; k++)
        g->analytic &= shape_analytic(&c->geo[k]);
    int bad = 0;
    for (int k = 0; k < c->ngeo && !bad && (parts & RDSPH_GEO_PHASES); k++)
        bad = resolve(g, L, &c->geo[k]);
    for (int sp = 0; sp < c->nsp && !bad && (parts & RDSPH_GEO_REGIONS); sp++)
        for (int r = 0; r < c->sp[sp].nreg && !bad; r++)
            bad = resolve(g, L, &c->sp[sp].reg[r]);
    for (int r = 0; r < c->nres && !bad && (parts & RDSPH_GEO_REGIONS); r++)
        bad = resolve(g, L, &c->res[r].shape);
    if (bad) {
        rdsph_geometry_fini(g);
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory generating the geometry");
    }
    return 0;
}

void rdsph_geometry_fini(rdsph_geometry *g)
{
    for (int k = 0; k < g->ngen; k++)
        free(g->vox[k]);
    free(g->vox);
    free(g->shape);
    memset(g, 0, sizeof *g);
}

void rdsph_geometry_mask(const rdsph_geometry *g, const rdsph_lattice *L, const rdsph_shape *s,
                         unsigned char *mask)
{
    for (size_t i = L->w0; i < L->w1; i++) {
        double x[3];
        rdsph_lat_pos(L, i, x);
        mask[i] = (unsigned char)inside(g, s, x);
    }
}

int rdsph_geometry_phase_at(const rdsph_geometry *g, const double *x)
{
    const rdsph_case *c = g->c;
    int p = 0;
    for (int k = 0; k < c->ngeo; k++)
        if (inside(g, &c->geo[k], x))
            p = c->geo_phase[k];
    return p;
}

double rdsph_geometry_fraction_of(const rdsph_geometry *g, const rdsph_lattice *L, size_t i,
                                  const unsigned char *map, int cls, int sub)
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
                const int ph = rdsph_geometry_phase_at(g, x);
                hit += (map ? map[ph] : ph) == cls;
                tot++;
            }
    return (double)hit / tot;
}

double rdsph_geometry_fraction(const rdsph_geometry *g, const rdsph_lattice *L, size_t i, int p,
                               int sub)
{
    return rdsph_geometry_fraction_of(g, L, i, NULL, p, sub);
}

int rdsph_geometry_cell_aligned(const rdsph_geometry *g)
{
    const rdsph_case *c = g->c;
    for (int k = 0; k < c->ngeo; k++) {
        const rdsph_shape *s = &c->geo[k];
        if (s->kind == RDSPH_SHAPE_POROUS)
            continue;
        if (s->kind != RDSPH_SHAPE_IMAGE)
            return 0;
        for (int d = 0; d < c->dim; d++)
            if (s->vd[d] != g->n[d])
                return 0;
    }
    return 1;
}

/* The phase of cell idx of a cell-aligned geometry: its centre's. */
static int cell_phase(const rdsph_geometry *g, const int *idx, const double *cs)
{
    const rdsph_case *c = g->c;
    double y[3] = {0, 0, 0};
    for (int d = 0; d < c->dim; d++)
        y[d] = c->lo[d] + (idx[d] + 0.5) * cs[d];
    return rdsph_geometry_phase_at(g, y);
}

/* The cells the ray x + t dir crosses, in order (Amanatides & Woo): the
 * first outside p ends it.  Beyond the domain the phase is that of the
 * edge cells (rdsph_geometry_phase_at clamps), so an axis stops there. */
static double exit_cells(const rdsph_geometry *g, const double *x, const double *dir, int p,
                         double tmax)
{
    const rdsph_case *c = g->c;
    int idx[3] = {0, 0, 0}, step[3] = {0, 0, 0};
    double cs[3] = {1, 1, 1}, next[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, delta[3] = {0, 0, 0};
    for (int d = 0; d < c->dim; d++) {
        cs[d] = (c->hi[d] - c->lo[d]) / g->n[d];
        int k = (int)floor((x[d] - c->lo[d]) / cs[d]);
        idx[d] = k < 0 ? 0 : k >= g->n[d] ? g->n[d] - 1 : k;
        if (dir[d] > 0)
            step[d] = 1, next[d] = (c->lo[d] + (idx[d] + 1) * cs[d] - x[d]) / dir[d];
        else if (dir[d] < 0)
            step[d] = -1, next[d] = (c->lo[d] + idx[d] * cs[d] - x[d]) / dir[d];
        delta[d] = step[d] ? cs[d] / fabs(dir[d]) : 0;
        if (idx[d] + step[d] < 0 || idx[d] + step[d] >= g->n[d])
            next[d] = HUGE_VAL;
    }
    if (cell_phase(g, idx, cs) != p)
        return 0;
    for (;;) {
        double t = HUGE_VAL;
        for (int d = 0; d < c->dim; d++)
            t = next[d] < t ? next[d] : t;
        if (!(t <= tmax))
            return NAN;
        for (int d = 0; d < c->dim; d++) /* every axis whose face lies at t */
            if (next[d] == t) {
                idx[d] += step[d];
                next[d] = idx[d] + step[d] < 0 || idx[d] + step[d] >= g->n[d] ? HUGE_VAL
                                                                              : next[d] + delta[d];
            }
        if (cell_phase(g, idx, cs) != p)
            return t < 0 ? 0 : t;
    }
}

double rdsph_geometry_exit(const rdsph_geometry *g, const double *x, const double *dir, int p,
                           double tmax)
{
    if (rdsph_geometry_cell_aligned(g))
        return exit_cells(g, x, dir, p, tmax);
    const int steps = 32;
    double prev = 0, y[3];
    for (int s = 1; s <= steps; s++) {
        double t = tmax * s / steps;
        for (int d = 0; d < 3; d++)
            y[d] = x[d] + t * dir[d];
        if (rdsph_geometry_phase_at(g, y) != p) {
            double lo = prev, hi = t;
            for (int it = 0; it < 40 && hi - lo > 2.5e-11 * tmax; it++) {
                double mid = 0.5 * (lo + hi);
                for (int d = 0; d < 3; d++)
                    y[d] = x[d] + mid * dir[d];
                if (rdsph_geometry_phase_at(g, y) != p)
                    hi = mid;
                else
                    lo = mid;
            }
            return 0.5 * (lo + hi);
        }
        prev = t;
    }
    return NAN;
}

int rdsph_geometry_analytic(const rdsph_geometry *g)
{
    return g->analytic;
}

/* Signed distance of phase p (> 0 inside), bounded, and its gradient g:
 * the shapes in order, each one's phase taking its inside (later wins, as
 * phase_at) -- a union with p's shapes, a difference with the others';
 * the gradient is the active term's (analytic, rdsph_shape_distance_grad). */
static double phase_distance(const rdsph_geometry *g, int p, const double *x, double *grad)
{
    const rdsph_case *c = g->c;
    double f = p == 0 ? HUGE_VAL : -HUGE_VAL;
    grad[0] = grad[1] = grad[2] = 0;
    for (int k = 0; k < c->ngeo; k++) {
        double gk[3];
        const double d = rdsph_shape_distance_grad(&c->geo[k], x, c->dim, gk);
        if (c->geo_phase[k] == p) {
            if (d > f)
                f = d, memcpy(grad, gk, sizeof gk);
        } else if (-d < f)
            f = -d, grad[0] = -gk[0], grad[1] = -gk[1], grad[2] = -gk[2];
    }
    return f;
}

double rdsph_geometry_distance(const rdsph_geometry *g, int p, const double *x, double *n)
{
    const int dim = g->c->dim;
    double nn = 0;
    n[0] = n[1] = n[2] = 0;
    if (!g->analytic)
        return NAN;
    const double f = phase_distance(g, p, x, n);
    for (int d = 0; d < dim; d++)
        nn += n[d] * n[d];
    /* an exact distance has |grad| = 1; none (an infinite distance: no
     * boundary of p) or a degenerate point gives no normal */
    if (!isfinite(f) || !(nn > 0.25))
        return NAN;
    nn = sqrt(nn);
    for (int d = 0; d < 3; d++)
        n[d] = d < dim ? n[d] / nn : 0;
    return f;
}

int rdsph_geometry_normal(const rdsph_geometry *g, int p, const double *x, double *n)
{
    return isfinite(rdsph_geometry_distance(g, p, x, n)) ? 0 : -1;
}

void rdsph_geometry_rasterise(const rdsph_geometry *g, rdsph_lattice *L)
{
    const rdsph_case *c = g->c;
    memset(L->phase + L->w0, 0, L->w1 - L->w0);
#pragma omp parallel for schedule(static)
    for (size_t i = L->w0; i < L->w1; i++) {
        double x[3];
        if (rdsph_lat_pos(L, i, x))
            continue;
        unsigned char p = 0;
        for (int k = 0; k < c->ngeo; k++)
            if (inside(g, &c->geo[k], x))
                p = (unsigned char)c->geo_phase[k];
        L->phase[i] = p;
    }
    for (size_t k = 0; k < L->nghost; k++)
        L->phase[L->ghost[k]] = L->phase[L->gsrc[k]];
}
