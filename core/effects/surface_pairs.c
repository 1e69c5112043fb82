/* surface_pairs.c — surface diffusion from symmetric pair weights whose
 * tangential moments are exact at every band particle
 * (`time.surface_diffusion: consistent`, docs/method.md).
 *
 *   dm_i/dt = D_s sum_j w_ij (Gamma_j - Gamma_i),   w_ij = w_ji >= 0,
 *
 * over i's band neighbours (not cut by a thin wall; mirror images as the
 * pairs they stand for).  A symmetric w conserves the surface mass to
 * round-off.  With u_ij the tangential offset of j's foot point on the
 * surface from i's (in i's tangent plane), each particle's weights satisfy
 *
 *   sum_j w_ij u_ij = 0,   sum_j w_ij u_ij u_ij^T = 2 A_i P_i,
 *
 * so that a Gamma constant along normals and linear along the surface has
 * no rate at any particle, and a quadratic one the rate A_i D_s Lap_s
 * Gamma.  The paper's eq. (9)-(10) meet neither condition particle by
 * particle where the lattice meets a thin band at an angle; the rate of
 * error that leaves (an O(h) ripple with an O(1) share of the energy) does
 * not fall with dx: the circle's second harmonic kept -0.07 % (cos) and
 * -0.13 % (sin), the sphere's Y2 converged at order 1.6.
 *
 * The weights are the least change to positive base weights (the kernel's
 * Laplacian weights times the harmonic mean of the ends' areas over their
 * band stencils' tangential moments) that meets the conditions: w = w0 +
 * w0^2 (g_i . mu_i + g_j . mu_j) with the conditions' functions g (u and
 * its products, in units of h) and one multiplier mu per condition and
 * particle, from block-Jacobi preconditioned conjugate gradients on the
 * normal equations (with a ridge, RIDGE).  A pair the solve takes below 0
 * or above 10 times its base weight has its change damped (its w0^2 scaled
 * down) and the solve repeats; what is still outside is clamped, so the
 * weights are >= 0.  Where the band is no smooth surface (a box's corners,
 * a thin plate's edges) the conditions cannot all be met; the plan counts
 * the particles left beyond UNMET.
 *
 * Foot points and normals come from the geometry's signed distances (x -
 * d n, n its gradient), so the operator needs shapes: on voxel images and
 * generated structures (no distance) the band's averaged normals at the
 * particles were tried and failed at the structure's edges and necks
 * (porous Case 2 at dx = 0.5: two thirds of the pairs damped, the moments
 * 15x off), and it is refused there.  Mirror images take their source's,
 * reflected. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "surface_diffusion.h"

#define NCMAX 5 /* conditions per particle: 2 (2D), 5 (3D) */
/* A solve stops when every particle's conditions hold to CG_TOL of its
 * second moment, or after CG_MAX iterations.  The conditions couple the
 * band along its length (a first moment moved from one particle is moved
 * to its neighbours), so the normal equations are conditioned like a
 * Laplacian over the band and the last digits converge slowly; the decay
 * rates depend on them little (the circle's second harmonic moved by
 * 1.0-1.1e-5 of itself at dx = 0.0125 and under 1e-6 at 0.00625 between
 * 200 and 1000 iterations, 7.6e-5 at 0.05 against a converged solve: a
 * few % of each level's error): the rate's error is quadratic in a
 * first-moment residual. */
#define CG_MAX 400
#define CG_TOL 1e-4
#define ROUNDS 4 /* solves while a weight leaves [WMIN, WMAX] of its base */
#define WMIN   0.0
#define WMAX   10.0
/* The normal equations get a ridge of RIDGE times their diagonal: where a
 * particle's conditions cannot all be met (on voxel walls, a fringe
 * particle whose neighbours lie near a line), the solve meets them as
 * nearly as the ridge allows instead of growing without bound. */
#define RIDGE 1e-4
/* A particle whose conditions stay off by more than UNMET of its second
 * moment (a box's corners, a thin plate's edges: the band is no smooth
 * surface there) is counted, and the plan says how many: the operator is
 * first order at those particles. */
#define UNMET 1e-2

typedef struct {
    long key[3]; /* lower end, upper end, reflected axes */
    long ent;    /* the row entry */
} pkey;

static int cmp_key(const void *a, const void *b)
{
    const pkey *x = a, *y = b;
    for (int k = 0; k < 3; k++)
        if (x->key[k] != y->key[k])
            return x->key[k] < y->key[k] ? -1 : 1;
    return x->ent < y->ent ? -1 : x->ent > y->ent;
}

/* whether sorted key k is the pair of key k - 1 */
static int same_pair(const pkey *K, long k)
{
    return k > 0 && K[k].key[0] == K[k - 1].key[0] && K[k].key[1] == K[k - 1].key[1] &&
           K[k].key[2] == K[k - 1].key[2];
}

/* foot points p and normals n (3 nb each) of every band entry: x - d n
 * from a signed distance d and its gradient n.  The interface is part of
 * both its phases' boundaries, and each phase's distance is to the nearest
 * point of its whole boundary, so neither exceeds the distance to the
 * interface; where a third phase's surface is nearer to one of them (two
 * disks close together), that one is the smaller: the larger is taken.
 * -1 where a particle has neither. */
static int feet(const surfdiff *sd, double *p, double *n)
{
    const rdsph_band *b = sd->b;
    const rdsph_lattice *L = &sd->sc->L;
    const rdsph_interface *f = &sd->sc->c->ifc[sd->k];
    int bad = 0;
    for (size_t e = 0; e < b->nbi; e++) {
        double x[3], n1[3], *pe = p + 3 * e, *ne = n + 3 * e;
        rdsph_lat_pos(L, (size_t)b->idx[e], x);
        double d = rdsph_geometry_distance(&sd->sc->geo, f->ph[0], x, ne);
        const double d1 = rdsph_geometry_distance(&sd->sc->geo, f->ph[1], x, n1);
        if (isfinite(d1) && !(fabs(d) >= fabs(d1))) /* x - d1 n1 is the same foot */
            for (int q = 0; q < 3; q++)
                d = d1, ne[q] = n1[q];
        bad |= !isfinite(d);
        for (int q = 0; q < 3; q++)
            pe[q] = isfinite(d) ? x[q] - d * ne[q] : x[q];
    }
    for (size_t e = b->nbi; e < b->nb; e++) { /* the source's, reflected */
        double xg[3], xs[3];
        const long s = b->src[e];
        rdsph_lat_pos(L, (size_t)b->idx[e], xg);
        rdsph_lat_pos(L, (size_t)b->idx[s], xs);
        for (int q = 0; q < 3; q++) {
            const int f = b->flip[e] >> q & 1;
            p[3 * e + q] = f ? xg[q] + xs[q] - p[3 * s + q] : p[3 * s + q];
            n[3 * e + q] = f ? -n[3 * s + q] : n[3 * s + q];
        }
    }
    return bad ? -1 : 0;
}

/* an orthonormal tangent basis t1, t2 (3D) of the normal n */
static void tangents(const double *n, int dim, double *t1, double *t2)
{
    if (dim == 2) {
        t1[0] = -n[1], t1[1] = n[0], t1[2] = 0;
        t2[0] = t2[1] = t2[2] = 0;
        return;
    }
    const double a[3] = {fabs(n[0]) < 0.6 ? 1 : 0, fabs(n[0]) < 0.6 ? 0 : 1, 0};
    t1[0] = a[1] * n[2] - a[2] * n[1], t1[1] = a[2] * n[0] - a[0] * n[2];
    t1[2] = a[0] * n[1] - a[1] * n[0];
    const double l = sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
    for (int q = 0; q < 3; q++)
        t1[q] /= l;
    t2[0] = n[1] * t1[2] - n[2] * t1[1], t2[1] = n[2] * t1[0] - n[0] * t1[2];
    t2[2] = n[0] * t1[1] - n[1] * t1[0];
}

/* The set-up's arrays: row entries (e's neighbours f), their pairs and
 * conditions' functions. */
typedef struct {
    long nent, npair;
    int nc;
    long *row;  /* nbi + 1 */
    int *col;   /* nent: the neighbour's band entry */
    long *pid;  /* nent: its pair */
    double *g;  /* nc nent: the conditions' functions at the row's end */
    long *pe;   /* 2 npair: the pair's row entries (the second -1 for a
                 * particle and its own mirror image, or a pair whose
                 * reciprocal is missing) */
    long *po;   /* 2 npair: the rows' owners */
    double *w0; /* npair */
    double *c;  /* npair: w0^2, damped where a weight fell low */
    double *b;  /* nc nbi: the conditions' right-hand sides */
} pset;

/* y = B diag(c) B^T mu (the normal equations), and s = B^T mu */
static void normal_apply(const pset *P, long nbi, const double *mu, double *s, double *y)
{
    const int nc = P->nc;
    const long *pe = P->pe;
#pragma omp parallel for schedule(static) if (P->npair >= RDSPH_OMP_GRAIN)
    for (long p = 0; p < P->npair; p++) {
        double v = 0;
        for (int h = 0; h < 2; h++) {
            const long k = pe[2 * p + h];
            if (k < 0)
                continue;
            const double *g = P->g + (size_t)nc * k;
            const double *m = mu + (size_t)nc * P->po[2 * p + h];
            for (int q = 0; q < nc; q++)
                v += g[q] * m[q];
        }
        s[p] = P->c[p] * v;
    }
#pragma omp parallel for schedule(static) if (nbi >= RDSPH_OMP_GRAIN)
    for (long e = 0; e < nbi; e++) {
        double a[NCMAX] = {0};
        for (long k = P->row[e]; k < P->row[e + 1]; k++)
            for (int q = 0; q < nc; q++)
                a[q] += P->g[(size_t)nc * k + q] * s[P->pid[k]];
        for (int q = 0; q < nc; q++)
            y[(size_t)nc * e + q] = a[q];
    }
}

/* the largest violation of a particle's conditions r (the residual of the
 * normal equations' right-hand side), relative to its second moment */
static double worst(const pset *P, long nbi, const double *r)
{
    const int nc = P->nc, s2 = nc == 2 ? 1 : 2;
    double w = 0;
    for (long e = 0; e < nbi; e++) {
        const double ref = P->b[(size_t)nc * e + s2];
        for (int q = 0; q < nc && ref > 0; q++)
            w = fmax(w, fabs(r[(size_t)nc * e + q]) / ref);
    }
    return w;
}

static double dot(const double *a, const double *b, long n)
{
    double s = 0; /* in order: the same on any number of threads */
    for (long i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

/* the inverses of the normal equations' diagonal blocks (nc x nc, one a
 * particle: Sum c g g^T over its row) with the ridge (RIDGE of the
 * diagonal, 1e-9 of the trace, 1 for an empty block), by Gauss-Jordan; the
 * ridge into dg, which the solve adds to the operator */
static void blocks(const pset *P, long nbi, double *Binv, double *dg)
{
    const int nc = P->nc;
#pragma omp parallel for schedule(static) if (nbi >= RDSPH_OMP_GRAIN)
    for (long e = 0; e < nbi; e++) {
        double M[NCMAX][2 * NCMAX] = {{0}};
        for (long k = P->row[e]; k < P->row[e + 1]; k++) {
            const double *g = P->g + (size_t)nc * k, c = P->c[P->pid[k]];
            for (int a = 0; a < nc; a++)
                for (int b = 0; b < nc; b++)
                    M[a][b] += c * g[a] * g[b];
        }
        double tr = 0;
        for (int a = 0; a < nc; a++)
            tr += M[a][a], M[a][nc + a] = 1;
        for (int a = 0; a < nc; a++) { /* the ridge (RIDGE's head) */
            dg[(size_t)nc * e + a] = RIDGE * M[a][a] + 1e-9 * tr + (tr > 0 ? 0 : 1);
            M[a][a] += dg[(size_t)nc * e + a];
        }
        for (int a = 0; a < nc; a++) { /* SPD: no pivoting */
            const double d = M[a][a];
            for (int b = 0; b < 2 * nc; b++)
                M[a][b] /= d;
            for (int r = 0; r < nc; r++)
                if (r != a) {
                    const double f = M[r][a];
                    for (int b = 0; b < 2 * nc; b++)
                        M[r][b] -= f * M[a][b];
                }
        }
        double *o = Binv + (size_t)nc * nc * e;
        for (int a = 0; a < nc; a++)
            for (int b = 0; b < nc; b++)
                o[a * nc + b] = M[a][nc + b];
    }
}

/* z = the preconditioner (the diagonal blocks' inverses) applied to r */
static void precond(const double *Binv, int nc, long nbi, const double *r, double *z)
{
#pragma omp parallel for schedule(static) if (nbi >= RDSPH_OMP_GRAIN)
    for (long e = 0; e < nbi; e++)
        for (int a = 0; a < nc; a++) {
            double v = 0;
            for (int b = 0; b < nc; b++)
                v += Binv[((size_t)nc * e + a) * nc + b] * r[(size_t)nc * e + b];
            z[(size_t)nc * e + a] = v;
        }
}

/* mu solving the normal equations for the residual r0 of the base
 * weights, by block-Jacobi preconditioned conjugate gradients; the
 * iterations returned (-1 out of memory) */
static int solve(const pset *P, long nbi, const double *r0, double *mu)
{
    const int nc = P->nc;
    const long n = (long)nc * nbi;
    double *r = malloc(sizeof(double) * (size_t)(n + 1)),
           *z = malloc(sizeof(double) * (size_t)(n + 1));
    double *d = malloc(sizeof(double) * (size_t)(n + 1)),
           *q = malloc(sizeof(double) * (size_t)(n + 1));
    double *Bi = malloc(sizeof(double) * (size_t)nc * (size_t)(n + 1));
    double *s = malloc(sizeof(double) * (size_t)(P->npair + 1));
    double *dg = malloc(sizeof(double) * (size_t)(n + 1));
    int it = -1;
    if (!r || !z || !d || !q || !Bi || !s || !dg)
        goto out;
    blocks(P, nbi, Bi, dg);
    for (long i = 0; i < n; i++)
        mu[i] = 0, r[i] = r0[i];
    precond(Bi, nc, nbi, r, z);
    for (long i = 0; i < n; i++)
        d[i] = z[i];
    const double r00 = sqrt(dot(r, r, n));
    double rz = dot(r, z, n);
    for (it = 0; it < CG_MAX && r00 > 0; it++) {
        if (worst(P, nbi, r) <= CG_TOL)
            break;
        normal_apply(P, nbi, d, s, q);
        for (long i = 0; i < n; i++)
            q[i] += dg[i] * d[i];
        const double dq = dot(d, q, n);
        if (!(dq > 0))
            break;
        const double al = rz / dq;
        for (long i = 0; i < n; i++)
            mu[i] += al * d[i], r[i] -= al * q[i];
        precond(Bi, nc, nbi, r, z);
        const double rz1 = dot(r, z, n);
        for (long i = 0; i < n; i++)
            d[i] = z[i] + rz1 / rz * d[i];
        rz = rz1;
    }
out:
    free(r), free(z), free(d), free(q), free(Bi), free(s), free(dg);
    return it;
}

static void pset_free(pset *P)
{
    free(P->row), free(P->col), free(P->pid), free(P->g), free(P->pe), free(P->po);
    free(P->w0), free(P->c), free(P->b);
}

/* the row entries of the interior entries: neighbours in the band that no
 * thin wall cuts (qi: their stencil entries) */
static int rows(const surfdiff *sd, pset *P, int **qi)
{
    const rdsph_band *b = sd->b;
    const rdsph_stencil *st = &sd->sc->L.st;
    const long nbi = (long)b->nbi;
    P->row = malloc(sizeof(long) * (size_t)(nbi + 1));
    if (!P->row)
        return -1;
    P->row[0] = 0;
    for (long e = 0; e < nbi; e++) {
        const uint64_t *cut = rdsph_band_cut_mask(b, e);
        long c = 0;
        for (int q = 0; q < st->n; q++)
            c += b->map[b->idx[e] + st->off[q]] >= 0 && !rdsph_cut(cut, q);
        P->row[e + 1] = P->row[e] + c;
    }
    P->nent = P->row[nbi];
    P->col = malloc(sizeof(int) * (size_t)(P->nent + 1));
    *qi = malloc(sizeof(int) * (size_t)(P->nent + 1));
    if (!P->col || !*qi)
        return -1;
    for (long e = 0; e < nbi; e++) {
        const uint64_t *cut = rdsph_band_cut_mask(b, e);
        long k = P->row[e];
        for (int q = 0; q < st->n; q++) {
            const int f = b->map[b->idx[e] + st->off[q]];
            if (f >= 0 && !rdsph_cut(cut, q))
                P->col[k] = f, (*qi)[k++] = q;
        }
    }
    return 0;
}

/* the pairs: the row entries grouped by (lower end, upper end, reflected
 * axes), a mirror image standing for its source; the pairs' ends whose
 * reciprocal is missing counted in *lone */
static int pairs(const surfdiff *sd, pset *P, long *lone)
{
    const rdsph_band *b = sd->b;
    pkey *K = malloc(sizeof(pkey) * (size_t)(P->nent + 1));
    P->pid = malloc(sizeof(long) * (size_t)(P->nent + 1));
    if (!K || !P->pid) {
        free(K);
        return -1;
    }
    for (long e = 0, k = 0; e < (long)b->nbi; e++)
        for (; k < P->row[e + 1]; k++) {
            const long f = P->col[k], s = f < (long)b->nbi ? f : b->src[f];
            K[k].key[0] = e < s ? e : s, K[k].key[1] = e < s ? s : e;
            K[k].key[2] = f < (long)b->nbi ? 0 : b->flip[f], K[k].ent = k;
        }
    qsort(K, (size_t)P->nent, sizeof *K, cmp_key);
    long np = 0;
    for (long k = 0; k < P->nent; k++)
        np += !same_pair(K, k);
    P->npair = np;
    P->pe = malloc(sizeof(long) * 2 * (size_t)(np + 1));
    P->po = malloc(sizeof(long) * 2 * (size_t)(np + 1));
    if (!P->pe || !P->po) {
        free(K);
        return -1;
    }
    *lone = 0;
    for (long k = 0, p = -1; k < P->nent; k++) {
        const long ent = K[k].ent;
        if (!same_pair(K, k))
            p++, P->pe[2 * p] = ent, P->pe[2 * p + 1] = -1;
        else if (P->pe[2 * p + 1] < 0)
            P->pe[2 * p + 1] = ent;
        P->pid[ent] = p;
    }
    free(K);
    for (long p = 0; p < np; p++) /* the owners, and the lone ends */
        for (int h = 0; h < 2; h++) {
            const long k = P->pe[2 * p + h];
            long lo = 0, hi = (long)b->nbi;
            while (k >= 0 && hi - lo > 1) { /* the row holding k */
                const long mid = (lo + hi) / 2;
                if (P->row[mid] <= k)
                    lo = mid;
                else
                    hi = mid;
            }
            P->po[2 * p + h] = k >= 0 ? lo : -1;
        }
    for (long p = 0; p < np; p++) {
        const long k = P->pe[2 * p], f = P->col[k], e = P->po[2 * p];
        const long s = f < (long)b->nbi ? f : b->src[f];
        /* one end only: a particle and its own image, or a lost reciprocal */
        if (P->pe[2 * p + 1] < 0 && s != e)
            ++*lone;
    }
    return 0;
}

/* the conditions' functions of each row entry, the base weights and the
 * right-hand sides */
static int conditions(const surfdiff *sd, pset *P, const int *qi, const double *pf,
                      const double *nf)
{
    const rdsph_band *b = sd->b;
    const rdsph_lattice *L = &sd->sc->L;
    const int dim = L->dim, nc = dim == 2 ? 2 : 5;
    const long nbi = (long)b->nbi;
    P->nc = nc;
    P->g = malloc(sizeof(double) * (size_t)nc * (size_t)(P->nent + 1));
    P->w0 = malloc(sizeof(double) * (size_t)(P->npair + 1));
    P->c = malloc(sizeof(double) * (size_t)(P->npair + 1));
    P->b = malloc(sizeof(double) * (size_t)nc * (size_t)(nbi + 1));
    double *a = malloc(sizeof(double) * (size_t)(nbi + 1));
    if (!P->g || !P->w0 || !P->c || !P->b || !a) {
        free(a);
        return -1;
    }
    const double h = L->h;
    /* a full stencil's moment in a plane, the floor of a particle's (one
     * whose neighbours lie along its normal has none: its base weights
     * would grow without bound) */
    double mfull = 0;
    for (int q = 0; q < L->st.n; q++)
        mfull += L->st.lap[q] *
                 (L->st.e[q][0] * L->st.e[q][0] + L->st.e[q][1] * L->st.e[q][1] +
                  L->st.e[q][2] * L->st.e[q][2]) /
                 (h * h) * (dim - 1) / dim;
#pragma omp parallel for schedule(static) if (nbi >= RDSPH_OMP_GRAIN)
    for (long e = 0; e < nbi; e++) {
        double t1[3], t2[3], m = 0;
        tangents(nf + 3 * e, dim, t1, t2);
        for (long k = P->row[e]; k < P->row[e + 1]; k++) {
            const double *pe = pf + 3 * e, *pj = pf + 3 * (size_t)P->col[k];
            const double u[3] = {pj[0] - pe[0], pj[1] - pe[1], pj[2] - pe[2]};
            const double x = (u[0] * t1[0] + u[1] * t1[1] + u[2] * t1[2]) / h;
            const double y = (u[0] * t2[0] + u[1] * t2[1] + u[2] * t2[2]) / h;
            double *g = P->g + (size_t)nc * k;
            if (dim == 2)
                g[0] = x, g[1] = x * x;
            else
                g[0] = x, g[1] = y, g[2] = x * x, g[3] = y * y, g[4] = x * y;
            m += L->st.lap[qi[k]] * (x * x + y * y);
        }
        /* the base weight's share of the particle: its area over its band
         * stencil's tangential moment (in units of h^2) */
        a[e] = b->A[e] / (h * h) * 2 * (dim - 1) / fmax(m, 0.2 * mfull);
        double *r = P->b + (size_t)nc * e;
        for (int q = 0; q < nc; q++)
            r[q] = 0;
        r[dim == 2 ? 1 : 2] = 2 * b->A[e] / (h * h);
        if (dim == 3)
            r[3] = r[2];
    }
    for (long p = 0; p < P->npair; p++) {
        const long k = P->pe[2 * p], e = P->po[2 * p], f = P->col[k];
        const long s = f < nbi ? f : b->src[f];
        const double hm = a[e] + a[s] > 0 ? 2 * a[e] * a[s] / (a[e] + a[s]) : 0;
        const int single = P->pe[2 * p + 1] < 0, lonely = single && s != e;
        P->w0[p] = lonely ? 0 : L->st.lap[qi[k]] * hm;
        /* a particle and its own image: in the whole domain one pair whose
         * change both ends' multipliers set alike (twice one end's), where
         * every other pair here stands for two of the whole domain's; so
         * the solve is the whole domain's restricted to its symmetric part */
        P->c[p] = (single && !lonely ? 2 : 1) * P->w0[p] * P->w0[p];
    }
    free(a);
    return 0;
}

/* the weights, solved in rounds (the file's head); the round's iterations
 * into *iters, the pairs damped into *damped; -1 out of memory */
static int weights(const surfdiff *sd, pset *P, double *w, long *iters, long *damped, double *resid,
                   long *unmet)
{
    const long nbi = (long)sd->b->nbi, n = (long)P->nc * nbi;
    double *r0 = malloc(sizeof(double) * (size_t)(n + 1));
    double *mu = malloc(sizeof(double) * (size_t)(n + 1));
    double *y = malloc(sizeof(double) * (size_t)(n + 1));
    int rc = -1;
    if (!r0 || !mu || !y)
        goto out;
    for (long e = 0; e < nbi; e++)
        for (int q = 0; q < P->nc; q++) {
            double v = P->b[(size_t)P->nc * e + q];
            for (long k = P->row[e]; k < P->row[e + 1]; k++)
                v -= P->g[(size_t)P->nc * k + q] * P->w0[P->pid[k]];
            r0[(size_t)P->nc * e + q] = v;
        }
    *iters = 0, *damped = 0;
    for (int round = 0; round < ROUNDS; round++) {
        const int it = solve(P, nbi, r0, mu);
        if (it < 0)
            goto out;
        *iters += it;
        normal_apply(P, nbi, mu, w, y); /* w = the change */
        long low = 0;
        for (long p = 0; p < P->npair; p++) {
            w[p] += P->w0[p];
            if (w[p] < WMIN * P->w0[p] || w[p] > WMAX * P->w0[p])
                low++, P->c[p] *= 0.1;
        }
        *damped += low;
        if (!low)
            break;
    }
    for (long p = 0; p < P->npair; p++)
        w[p] = fmin(fmax(w[p], WMIN * P->w0[p]), WMAX * P->w0[p]);
    /* the conditions' largest residual, relative to the second moment */
    for (long e = 0; e < nbi; e++)
        for (int q = 0; q < P->nc; q++) {
            double v = P->b[(size_t)P->nc * e + q];
            for (long k = P->row[e]; k < P->row[e + 1]; k++)
                v -= P->g[(size_t)P->nc * k + q] * w[P->pid[k]];
            y[(size_t)P->nc * e + q] = v;
        }
    *resid = worst(P, nbi, y);
    for (long e = 0; e < nbi; e++) { /* the particles whose conditions could not be met */
        const double ref = P->b[(size_t)P->nc * e + (P->nc == 2 ? 1 : 2)];
        int bad = 0;
        for (int q = 0; q < P->nc; q++)
            bad |= ref > 0 && fabs(y[(size_t)P->nc * e + q]) > UNMET * ref;
        *unmet += bad;
    }
    rc = 0;
out:
    free(r0), free(mu), free(y);
    return rc;
}

int rdsph_sd_pairs_build(surfdiff *sd, rdsph_err *err)
{
    const rdsph_band *b = sd->b;
    const char *name = sd->sc->c->ifc[sd->k].name;
    const rdsph_case *c = sd->sc->c;
    const rdsph_pos *at = c->surfdiff_at.file[0] ? &c->surfdiff_at : &c->time_at;
    if (rdsph_par_on(&sd->sc->L))
        return rdsph_err_at(err, RDSPH_EINPUT, at->file, at->line, at->col,
                            "time.surface_diffusion: consistent runs on one rank only (on MPI "
                            "ranks: diffuse or tangential)");
    if (!rdsph_geometry_analytic(&sd->sc->geo))
        return rdsph_err_at(err, RDSPH_EINPUT, at->file, at->line, at->col,
                            "time.surface_diffusion: consistent needs a geometry of shapes "
                            "(disk, sphere, box, ...: a signed distance for the surface's foot "
                            "points); with voxel images or porous generators use diffuse or "
                            "tangential");
    pset P = {0};
    int *qi = NULL;
    double *pf = malloc(sizeof(double) * 3 * (b->nb + 1));
    double *nf = malloc(sizeof(double) * 3 * (b->nb + 1));
    double *w = NULL;
    long lone = 0;
    int rc = -1;
    if (!pf || !nf)
        goto oom;
    if (feet(sd, pf, nf)) {
        rc = rdsph_err_at(err, RDSPH_EINPUT, at->file, at->line, at->col,
                          "interface '%s': time.surface_diffusion: consistent found a band "
                          "particle where the geometry gives no surface (use diffuse or "
                          "tangential)",
                          name);
        goto out;
    }
    if (rows(sd, &P, &qi) || pairs(sd, &P, &lone) || conditions(sd, &P, qi, pf, nf))
        goto oom;
    w = malloc(sizeof(double) * (size_t)(P.npair + 1));
    if (!w || weights(sd, &P, w, &sd->p_iters, &sd->p_damped, &sd->p_resid, &sd->p_unmet))
        goto oom;
    sd->prow = P.row, sd->pcol = P.col, P.row = NULL, P.col = NULL;
    sd->pw = malloc(sizeof(double) * (size_t)(P.nent + 1));
    if (!sd->pw)
        goto oom;
    for (long k = 0; k < P.nent; k++)
        sd->pw[k] = w[P.pid[k]];
    sd->p_pairs = P.npair, sd->p_lone = lone, sd->p_ent = P.nent;
    rc = 0;
    goto out;
oom:
    rc = rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the surface diffusion on '%s'", name);
out:
    pset_free(&P);
    free(qi), free(pf), free(nf), free(w);
    return rc;
}

void rdsph_sd_pairs_rate(const surfdiff *sd, double Ds, const double *G, double *dm)
{
    const long nbi = (long)sd->b->nbi;
    const long *restrict row = sd->prow;
    const int *restrict col = sd->pcol;
    const double *restrict w = sd->pw;
#pragma omp parallel for schedule(static) if (nbi >= RDSPH_OMP_GRAIN / 8)
    for (long e = 0; e < nbi; e++) {
        const double Ge = G[e];
        double s = 0;
        for (long k = row[e]; k < row[e + 1]; k++)
            s += w[k] * (G[col[k]] - Ge);
        dm[e] = Ds * s;
    }
}
