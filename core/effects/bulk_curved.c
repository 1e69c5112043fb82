/* bulk_curved.c — the pairs beside a curved wall.
 *
 * Beside a wall the pairs that reach into it are dropped (no flux crosses
 * it), and the kept stencil is no longer the full one: its first moment
 * along the wall is not zero where the lattice meets the wall obliquely,
 * and its second moment along the wall falls short of a full stencil's.
 * A field that varies along the wall then sees an operator whose local
 * error does not vanish with dx, and the flux along the wall is lost in
 * the rows within the kernel's reach (the lattice-aligned case of the same
 * loss is bulk_parallel.c's).  On two off-centre discs against a P2
 * finite-element solution the error fell as dx^1.1-1.4, its maximum, at
 * single particles next to the walls, not at all.
 *
 * Here every particle i within the kernel's reach of a wall of an analytic
 * shape (the wall's normal n_i, pointing into the wall, and its distance
 * d_i along it are the geometry's) asks that the operator be exact, at i,
 * for the fields of second degree that satisfy the no-flux condition on
 * the wall's tangent plane: with s = n_i . (x - x_wall) and t along it,
 *     sum_j lap_ij f_ij (t . e_ij)            = 0
 *     sum_j lap_ij f_ij (t . e_ij)(t' . e_ij) = m vol_i delta(t, t')
 *     sum_j lap_ij f_ij (2 s_i n . e_ij + (n . e_ij)^2) = m vol_i
 * (d - 1, 1 and d(d - 1)/2 conditions: 3 in 2D, 6 in 3D), m the full
 * stencil's second moment along an axis, vol_i the particle's volume over
 * V (volumes.c) and f_ij the pair's factor on its weight.  The factors of
 * the pairs between two such particles are the unknowns, f_ij = f0_ij +
 * x_ij with f0 what the pair had (bulk_parallel.c's), the same number at
 * both ends: the pair's fluxes stay equal and opposite, mass is conserved
 * exactly.  Of the x that meet the conditions the least-norm one (sum
 * x^2 / iw) is taken: x = W^-1 B^T lambda with (B W^-1 B^T + mu) lambda =
 * r, B the conditions' coefficients, r their residuals, by conjugate
 * gradients preconditioned by the diagonal; mu is MU of a full stencil's
 * first-moment scale for the first moments and the no-flux quadratic, MU2
 * times that for the tangential second moments (met as far as they agree
 * with the rest and with the factors' bounds).  A pair whose factor would
 * leave [FMIN, FMAX] weighs more (iw, continuously) and the conditions are
 * solved again, ROUNDS at most; what is left outside is held at the
 * bound.  The pairs with other particles keep their weights: a particle
 * beyond the kernel's reach of the wall has a full stencil and is exact
 * already.  Walls with an interface whose band takes the flux as the
 * sharp sink add the mixed moments, and their sinks follow the factors
 * (bulk_sharp.c); other walls with an interface are left alone (their
 * band sets the flux at the wall), and walls along a lattice plane are
 * bulk_parallel.c's.
 *
 * The particles whose pairs it changes take the general path, or the fast
 * path's short lists of their pairs' excess (bulk_parallel.c); the stable
 * step adds the perturbation's bound (see the end of rdsph_bulk_curved). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bulk_curved.h"

#ifndef RDSPH_CURVED_CG_TOL
#define RDSPH_CURVED_CG_TOL 1e-12
#endif
#define CG_TOL RDSPH_CURVED_CG_TOL /* relative residual of the conditions */
#ifndef RDSPH_CURVED_CG_MAX        /* (a study may set them) */
#define RDSPH_CURVED_CG_MAX 1000   /* a round (the next continues from it) */
#endif
#define CG_MAX  RDSPH_CURVED_CG_MAX
#define MAXCOND 9
#ifndef RDSPH_CURVED_MU
#define RDSPH_CURVED_MU 1e-5
#endif
#define MU RDSPH_CURVED_MU /* of the blocks' mean diagonal */
#ifndef RDSPH_CURVED_MU2
#define RDSPH_CURVED_MU2 300
#endif
#ifndef RDSPH_CURVED_FMIN
#define RDSPH_CURVED_FMIN 0.25
#endif
#define MU2    RDSPH_CURVED_MU2  /* ... times that for the second moments (mu_of) */
#define FMIN   RDSPH_CURVED_FMIN /* the least factor a pair takes without weighing more */
#define FMAX   (1 / FMIN)        /* the largest */
#define ROUNDS 10

/* the position of particle i in the list, or -1 (par.h's search) */
static long find(const curved *w, long i)
{
    const long q = rdsph_par_lower(w->idx, w->n, i);
    return q < w->n && w->idx[q] == i ? q : -1;
}

/* the conditions' functions of particle a at offset e (into g[]) */
static void conds(const curved *w, int dim, long a, const double *e, double *g)
{
    const double *n = w->nrm[a];
    double t[2][3] = {{0}};
    if (dim == 2) {
        t[0][0] = -n[1], t[0][1] = n[0];
    } else { /* two tangents: n x (the axis least along n), then n x t0 */
        int ax = 0;
        for (int q = 1; q < 3; q++)
            if (fabs(n[q]) < fabs(n[ax]))
                ax = q;
        double u[3] = {0, 0, 0};
        u[ax] = 1;
        t[0][0] = n[1] * u[2] - n[2] * u[1], t[0][1] = n[2] * u[0] - n[0] * u[2],
        t[0][2] = n[0] * u[1] - n[1] * u[0];
        const double l = sqrt(t[0][0] * t[0][0] + t[0][1] * t[0][1] + t[0][2] * t[0][2]);
        for (int q = 0; q < 3; q++)
            t[0][q] /= l;
        t[1][0] = n[1] * t[0][2] - n[2] * t[0][1], t[1][1] = n[2] * t[0][0] - n[0] * t[0][2],
        t[1][2] = n[0] * t[0][1] - n[1] * t[0][0];
    }
    double te[2] = {0, 0}, ne = 0;
    for (int q = 0; q < 3; q++)
        te[0] += t[0][q] * e[q], te[1] += t[1][q] * e[q], ne += n[q] * e[q];
    te[0] *= w->ih, te[1] *= w->ih, ne *= w->ih; /* in units of dx: the conditions compare */
    int c = 0;
    g[c++] = te[0];
    if (dim == 3)
        g[c++] = te[1];
    g[c++] = 2 * w->s[a] * ne + ne * ne;
    g[c++] = te[0] * te[0];
    if (dim == 3)
        g[c++] = te[1] * te[1],
        g[c++] = 1.4142135623730951 * te[0] * te[1]; /* (a norm the frame keeps) */
    if (w->nc == w->nbase)
        return;
    if (!w->sharp[a]) { /* a bare wall beside sharp ones: no condition */
        for (; c < w->nc; c++)
            g[c] = 0;
        return;
    }
    /* the mixed moments, so that a flux varying along the wall is exact
     * (the sharp sink As follows the normal one: psi_flux) */
    g[c++] = ne * te[0];
    if (dim == 3)
        g[c++] = ne * te[1];
}

/* The conditions' fields are stored field by field: f[c n + a] for
 * condition c of particle a. */

/* the regularisation of condition c, in units of mu: the first moments
 * (the flux along the wall) are met closely, the second moments as far
 * as they agree with the first and with the factors' bounds */
static double mu_of(const curved *w, int c)
{
    return c < (w->nbase == 3 ? 2 : 3) ? 1.0 : MU2;
}

/* The conditions' coefficients per pair and end (the weight lap
 * included) into w->G, mu, and the inverse of the diagonal of
 * B W^-1 B^T + mu into P (n blocks of nc x nc, off the diagonal zero: the
 * blocks' own coupling made the solve stall). */
static void coefficients(curved *w, const rdsph_lattice *L, double *P)
{
    const int nc = w->nc;
    const long n = w->n;
    memset(P, 0, sizeof(double) * (size_t)(n * nc * nc));
    for (long p = 0; p < w->np; p++) {
        for (int end = 0; end < 2; end++) {
            const long a = end ? w->pb[p] : w->pa[p];
            double *g = w->G + (2 * p + end) * nc;
            if (a < 0) {
                memset(g, 0, sizeof(double) * (size_t)nc);
                continue;
            }
            conds(w, L->dim, a, L->st.e[end ? w->pkb[p] : w->pk[p]], g);
            for (int c = 0; c < nc; c++)
                g[c] *= L->st.lap[w->pk[p]];
            for (int c = 0; c < nc; c++)
                for (int d = 0; d < nc; d++)
                    P[(a * nc + c) * nc + d] += w->iw[p] * g[c] * g[d];
        }
    }
    /* mu from the stencil alone (a first moment's diagonal over a full
     * stencil): the same in a run and in its part cut by symmetry planes */
    double scale = 0;
    for (int k = 0; k < L->st.n; k++)
        for (int d = 0; d < L->dim; d++)
            scale += pow(L->st.lap[k] * L->st.e[k][d] * w->ih, 2) / L->dim;
    w->mu = MU * scale;
    for (long i = 0; i < n; i++) {
        double B[MAXCOND * MAXCOND], J[MAXCOND * MAXCOND], col[MAXCOND];
        double *bi = P + i * nc * nc;
        memcpy(B, bi, sizeof(double) * (size_t)(nc * nc));
        for (int c = 0; c < nc; c++)
            B[c * nc + c] += w->mu * mu_of(w, c);
        for (int c = 0; c < nc; c++) /* Jacobi: the blocks' own coupling made it stall */
            for (int d = 0; d < nc; d++)
                B[c * nc + d] = c == d ? B[c * nc + d] : 0;
        for (int d = 0; d < nc; d++) { /* the inverse, column by column */
            memcpy(J, B, sizeof(double) * (size_t)(nc * nc));
            for (int c = 0; c < nc; c++)
                col[c] = c == d;
            if (rdsph_exchange_solve(nc, J, col))
                for (int c = 0; c < nc; c++)
                    col[c] = c == d ? 1 / B[d * nc + d] : 0;
            for (int c = 0; c < nc; c++)
                bi[c * nc + d] = col[c];
        }
    }
}

/* z = P r */
static void precond(const curved *w, const double *P, const double *r, double *z)
{
    const int nc = w->nc;
    for (long i = 0; i < w->n; i++)
        for (int c = 0; c < nc; c++) {
            double v = 0;
            for (int d = 0; d < nc; d++)
                v += P[(i * nc + c) * nc + d] * r[d * w->n + i];
            z[c * w->n + i] = v;
        }
}

/* y = B x: the conditions' sums from the pairs' values x (y at the
 * particles whose pairs are all here: every one this rank owns) */
static void bx(const curved *w, const double *x, double *y)
{
    const int nc = w->nc;
    const long n = w->n;
    memset(y, 0, sizeof(double) * (size_t)(n * nc));
    for (long p = 0; p < w->np; p++) {
        const double *ga = w->G + 2 * p * nc, *gb = ga + nc;
        for (int q = 0; q < nc; q++)
            y[q * n + w->pa[p]] += ga[q] * x[p];
        if (w->pb[p] >= 0)
            for (int q = 0; q < nc; q++)
                y[q * n + w->pb[p]] += gb[q] * x[p];
    }
}

/* x = W^-1 B^T y, y current at both ends of every pair (the halo's) */
static void btx(const curved *w, const double *y, double *x)
{
    const int nc = w->nc;
    const long n = w->n;
    for (long p = 0; p < w->np; p++) {
        const double *ga = w->G + 2 * p * nc, *gb = ga + nc;
        double v = 0;
        for (int q = 0; q < nc; q++)
            v += ga[q] * y[q * n + w->pa[p]];
        if (w->pb[p] >= 0)
            for (int q = 0; q < nc; q++)
                v += gb[q] * y[q * n + w->pb[p]];
        x[p] = v * w->iw[p];
    }
}

/* the sum over the particles this rank owns of sum_c a b, the same bits
 * on any number of ranks and threads (par.h) */
static double dot(const curved *w, const rdsph_lattice *L, const double *a, const double *b,
                  double *tmp)
{
    for (long i = 0; i < w->n; i++) {
        double s = 0;
        for (int c = 0; c < w->nc; c++)
            s += a[c * w->n + i] * b[c * w->n + i];
        tmp[i] = s;
    }
    return rdsph_par_psum(L, w->idx, w->n, tmp, NULL);
}

static void halo(const curved *w, const rdsph_lattice *L, double *f)
{
    for (int c = 0; c < w->nc; c++)
        rdsph_par_halo_list(L, w->idx, w->n, f + c * w->n);
}

/* lambda from (B W^-1 B^T + mu I) lambda = r, conjugate gradients
 * preconditioned by the blocks, from lambda's value on entry (the last
 * round's); x = W^-1 B^T lambda.  0, or -1 if out of memory. */
static int solve(curved *w, const rdsph_lattice *L, const double *r, double *lam, double *x,
                 int *iters, double *res)
{
    const long m = w->n * w->nc;
    const size_t vb = sizeof(double) * (size_t)(m + 1);
    double *rr = malloc(vb), *p = malloc(vb), *q = malloc(vb), *z = malloc(vb),
           *P = malloc(sizeof(double) * (size_t)(m * w->nc + 1)),
           *tmp = malloc(sizeof(double) * (size_t)(w->n + 1)),
           *t = malloc(sizeof(double) * (size_t)(w->np + 1));
    int rc = -1;
    /* every rank takes the same branch around the collective calls */
    if (rdsph_par_any(L, !rr || !p || !q || !z || !P || !tmp || !t))
        goto out;
    coefficients(w, L, P);
    halo(w, L, lam); /* r - A lambda */
    btx(w, lam, t);
    bx(w, t, q);
    for (long i = 0; i < m; i++)
        rr[i] = r[i] - q[i] - w->mu * mu_of(w, (int)(i / w->n)) * lam[i];
    precond(w, P, rr, z);
    memcpy(p, z, vb);
    const double r0 = sqrt(dot(w, L, r, r, tmp));
    double rz = dot(w, L, rr, z, tmp), rn = sqrt(dot(w, L, rr, rr, tmp));
    int it = 0;
    for (; it < CG_MAX && rn > CG_TOL * r0; it++) {
        halo(w, L, p);
        btx(w, p, t);
        bx(w, t, q);
        for (long i = 0; i < m; i++)
            q[i] += w->mu * mu_of(w, (int)(i / w->n)) * p[i];
        const double pq = dot(w, L, p, q, tmp);
        if (!(pq > 0))
            break;
        const double a = rz / pq;
        for (long i = 0; i < m; i++)
            lam[i] += a * p[i], rr[i] -= a * q[i];
        precond(w, P, rr, z);
        const double rz1 = dot(w, L, rr, z, tmp);
        for (long i = 0; i < m; i++)
            p[i] = z[i] + rz1 / rz * p[i];
        rz = rz1, rn = sqrt(dot(w, L, rr, rr, tmp));
    }
    halo(w, L, lam);
    btx(w, lam, x);
    *iters = it, *res = r0 > 0 ? rn / r0 : 0;
    rc = 0;
out:
    free(rr), free(p), free(q), free(z), free(P), free(tmp), free(t);
    return rc;
}

/* the kept entries of particle i: D > 0 at both ends, not cut */
static int kept(const bulk *b, long i, int k)
{
    const uint64_t *cut = rdsph_bulk_cut_mask(b, i);
    const long j = i + b->sc->L.st.off[k];
    return b->D[j] > 0 && !(cut && (cut[k >> 6] >> (k & 63) & 1));
}

/* the particles beside an analytic wall: normal, distance */
static long collect(const bulk *b, curved *w)
{
    const rdsph_scene *sc = b->sc;
    const rdsph_lattice *L = &sc->L;
    const unsigned char *held = sc->held[b->sp];
    const int *sol = sc->c->sp[b->sp].soluble;
    long cap = 1024, n = 0;
    w->idx = malloc(sizeof(long) * (size_t)cap);
    w->nrm = malloc(sizeof(double[3]) * (size_t)cap);
    w->s = malloc(sizeof(double) * (size_t)cap);
    w->sharp = malloc((size_t)cap);
    w->kap = malloc(sizeof(double) * (size_t)cap);
    if (!w->idx || !w->nrm || !w->s || !w->sharp || !w->kap)
        return -1;
    double reach = 0; /* the kernel's reach, and a cell more */
    for (int k = 0; k < L->st.n; k++)
        reach = fmax(reach, L->st.r[k]);
    reach += L->dx;
    for (size_t i = L->w0; i < L->w1; i++) {
        if (!rdsph_lat_interior(L, i) || !(b->D[i] > 0) || held[i] || (b->ws && b->ws[i] != 0))
            continue; /* (a wall along a lattice plane: bulk_parallel.c's) */
        int wall = 0;
        for (int k = 0; k < L->st.n && !wall; k++) {
            const long j = (long)i + L->st.off[k];
            wall = !(b->D[j] > 0) && !sol[L->phase[j]]; /* (an image across a mirror too) */
        }
        double x[3], g[3], dk = 0, kap = 0;
        /* a wall that carries an interface: its band sets the flux at it,
         * and only a sharp sink's is weighted (with the mixed moments) */
        const int band = wall ? rdsph_bulk_sharp_wall(sc, b->sp, (long)i) : 0;
        if (!wall || band < 0 || rdsph_lat_pos(L, i, x) ||
            rdsph_geometry_normal(&sc->geo, L->phase[i], x, g) ||
            (band && rdsph_band_wall_curvature(&sc->geo, L->phase[i], x, L->dim, L->dx, L->h, g,
                                               &dk, &kap)))
            continue;
        const double nw[3] = {-g[0], -g[1], -g[2]};
        const double d = rdsph_geometry_exit(&sc->geo, x, nw, L->phase[i], reach);
        if (!(d >= 0))
            continue;
        if (n == cap) {
            cap *= 2;
            long *ni = realloc(w->idx, sizeof(long) * (size_t)cap);
            if (ni)
                w->idx = ni;
            double(*nn)[3] = realloc(w->nrm, sizeof(double[3]) * (size_t)cap);
            if (nn)
                w->nrm = nn;
            double *ns = realloc(w->s, sizeof(double) * (size_t)cap);
            if (ns)
                w->s = ns;
            unsigned char *nb = realloc(w->sharp, (size_t)cap);
            if (nb)
                w->sharp = nb;
            double *nk = realloc(w->kap, sizeof(double) * (size_t)cap);
            if (nk)
                w->kap = nk;
            if (!ni || !nn || !ns || !nb || !nk)
                return -1;
        }
        w->idx[n] = (long)i;
        memcpy(w->nrm[n], nw, sizeof nw);
        w->s[n] = -d / L->dx;
        w->sharp[n] = band > 0;
        w->kap[n] = kap;
        n++;
    }
    w->n = n;
    return n;
}

/* The other end of particle a's stencil entry k if its factor is an
 * unknown listed from a (in *kb its entry from that end), else -1: both
 * beside the wall, and a the lower; or j a mirror image across symmetry
 * faces of particle s beside the wall (the pair stands for the pair of s
 * and a's image: one unknown), a <= s, a == s giving *kb = k and -1. */
static long partner(const bulk *b, const curved *w, long a, int k, int *kb)
{
    const rdsph_lattice *L = &b->sc->L;
    const rdsph_stencil *st = &L->st;
    const long i = w->idx[a], j = i + st->off[k];
    *kb = -1;
    if (rdsph_lat_interior(L, (size_t)j)) {
        const long bj = st->off[k] > 0 ? find(w, j) : -1;
        if (bj >= 0)
            for (*kb = 0; st->off[*kb] != -st->off[k]; ++*kb)
                ;
        if (bj >= 0 && !kept(b, j, *kb)) /* both ends keep it, or neither counts it */
            return *kb = -1, -1;
        return bj;
    }
    const long q = rdsph_par_lower(L->ghost, (long)L->nghost, j);
    if (q >= (long)L->nghost || L->ghost[q] != j)
        return -1;
    for (int f = 0; f < 2 * L->dim; f++)
        if ((L->gface[q] >> f & 1) && b->sc->c->face[f].kind != RDSPH_FACE_SYMMETRY)
            return -1;
    const long s = L->gsrc[q], bs = find(w, s);
    if (bs < 0 || s < i)
        return -1;
    /* from s, the image of i: -e with the crossed axes' components mirrored */
    long off = 0, stride = 1;
    for (int d = 0; d < L->dim; d++) {
        const int crossed = (L->gface[q] >> (2 * d) & 3) != 0;
        const long o = lround(st->e[k][d] / L->dx);
        off += (crossed ? o : -o) * stride;
        stride *= L->N[d];
    }
    for (int q2 = 0; q2 < st->n; q2++)
        if (st->off[q2] == off)
            *kb = q2;
    if (*kb < 0 || !kept(b, s, *kb))
        return *kb = -1, -1;
    if (s == i) { /* its own image: one end */
        *kb = k;
        return -1;
    }
    return bs;
}

int rdsph_bulk_curved_on(const bulk *b)
{
    return b->sc->c->walls_cut == 2 && rdsph_geometry_analytic(&b->sc->geo);
}

/* What the plan reports (bulk diffusion's describe): over the ranks, the
 * particles each owns ([a0, a1) of cv_i), their pairs, those clipped at a
 * bound, the solve's iterations and residual, the factors' range
 * (collective). */
static void report(bulk *b, const curved *w, long a0, long a1, long clipped, double fmin_,
                   double fmax_, int iters, double res)
{
    const rdsph_lattice *L = &b->sc->L;
    /* what the plan reports: over the ranks, the pairs from the particles
     * each owns */
    long own = a1 - a0, ownp = 0;
    for (long p = 0; p < w->np; p++)
        ownp += w->pa[p] >= a0 && w->pa[p] < a1;
    double tot[3] = {(double)own, (double)ownp, (double)clipped}, all[3];
    rdsph_par_sum(L, tot, all, 3);
    b->cv_stats[6] = all[2];
    b->cv_stats[0] = all[0], b->cv_stats[1] = all[1], b->cv_stats[2] = iters, b->cv_stats[3] = res;
    b->cv_stats[4] = -rdsph_par_max(L, -fmin_, NULL),
    b->cv_stats[5] = rdsph_par_max(L, fmax_, NULL);
}

/* How far the final factors meet each group of conditions, at worst over
 * the particles [a0, a1) this rank owns and then over the ranks, in units
 * of m vol (collective): into b->cv_stats[9..12]; and the mean signed
 * deviation of the tangential second moments (cv_stats[13]: their soft
 * hold leaves them short on average, about 1.5 % on the discs and the
 * spheres here, whatever dx). */
static void moments_met(bulk *b, const curved *w, long a0, long a1, double m)
{
    const rdsph_lattice *L = &b->sc->L;
    const rdsph_stencil *st = &L->st;
    const int dim = L->dim, nb = w->nbase;
    double worst[4] = {0, 0, 0, 0}, mean[2] = {0, 0}; /* the tangential ones' signed sum, count */
    for (long a = a0; a < a1; a++) {
        const long i = b->cv_i[a];
        const double mv = m * rdsph_vol(b->vol, i);
        double S[MAXCOND] = {0}, g[MAXCOND];
        for (int k = 0; k < st->n; k++) {
            if (!kept(b, i, k))
                continue;
            const double f = b->cv_f[a * st->n + k];
            conds(w, dim, a, st->e[k], g);
            for (int c = 0; c < w->nc; c++)
                S[c] += st->lap[k] * (f != 0 ? f : rdsph_bulk_parallel_base(b, i, k)) * g[c];
        }
        for (int c = 0; c < w->nc; c++) {
            const int grp = c < dim - 1 ? 0 : c == dim - 1 ? 1 : c < nb ? 2 : 3;
            const double target = c == dim - 1 || (c >= dim && c < dim + dim - 1) ? mv : 0;
            worst[grp] = fmax(worst[grp], fabs(S[c] - target) / mv);
            if (grp == 2 && target > 0)
                mean[0] += (S[c] - target) / mv, mean[1] += 1;
        }
    }
    for (int q = 0; q < 4; q++)
        b->cv_stats[9 + q] = rdsph_par_max(L, worst[q], NULL);
    double all[2];
    rdsph_par_sum(L, mean, all, 2);
    b->cv_stats[13] = all[1] > 0 ? all[0] / all[1] : 0;
}

/* The stable step's growth factor b->wrow (collective): the largest
 * eigenvalue grows by at most the perturbation's norm, Gershgorin's bound
 * on the factors' change (2 sum_j lap |f - f0| / vol), over the
 * interior's largest, the stencil's symbol (bulk_diffusion.c). */
static void stable_growth(bulk *b, long a0, long a1)
{
    const rdsph_lattice *L = &b->sc->L;
    const rdsph_stencil *st = &L->st;
    const double best = rdsph_bulk_symbol_max(L);
    double grow = 0;
    for (long a = a0; a < a1; a++) { /* this rank's: the ranks' largest below */
        double d = 0;
        const long i = b->cv_i[a];
        for (int k = 0; k < st->n; k++) {
            const double f = b->cv_f[a * st->n + k];
            if (f != 0)
                d += st->lap[k] * fabs(f - rdsph_bulk_parallel_base(b, i, k));
        }
        grow = fmax(grow, 2 * d / rdsph_vol(b->vol, i));
    }
    /* each term's largest over the ranks (a sum of the ranks' own would
     * depend on where each largest lies) */
    const double w0 = rdsph_par_max(L, b->wrow, NULL); /* two collectives, in this order */
    b->wrow = w0 + rdsph_par_max(L, grow, NULL) / best;
}

/* The conditions' right-hand sides r (their targets, m vol for the
 * squares and 0 otherwise, less what the pairs' present factors give) and
 * the unknowns: the pairs between two of the particles, each once. */
static void targets(const bulk *b, curved *w, double m, double *r)
{
    const rdsph_lattice *L = &b->sc->L;
    const rdsph_stencil *st = &L->st;
    for (long a = 0; a < w->n; a++) {
        const long i = w->idx[a];
        const double vol = rdsph_vol(b->vol, i);
        const long n = w->n; /* targets: m vol for the squares, 0 otherwise */
        if (L->dim == 2)
            r[2 * n + a] = m * vol;
        else
            r[3 * n + a] = r[4 * n + a] = m * vol;
        for (int k = 0; k < st->n; k++) {
            if (!kept(b, i, k))
                continue;
            double g[MAXCOND];
            conds(w, L->dim, a, st->e[k], g);
            const double c = st->lap[k] * rdsph_bulk_parallel_base(b, i, k);
            for (int q = 0; q < w->nc; q++)
                r[q * w->n + a] -= c * g[q];
            int kb = -1;
            const long bj = partner(b, w, a, k, &kb);
            if (bj >= 0 || kb >= 0) {
                w->pa[w->np] = a, w->pb[w->np] = bj, w->pk[w->np] = k, w->pkb[w->np] = kb;
                w->iw[w->np++] = bj >= 0 ? 1 : 2; /* a pair with its image: once for two */
            }
        }
        r[(L->dim - 1) * w->n + a] += m * vol; /* the no-flux quadratic's target */
    }
}

int rdsph_bulk_curved(bulk *b, unsigned char *mix)
{
    const rdsph_scene *sc = b->sc;
    const rdsph_lattice *L = &sc->L;
    const rdsph_stencil *st = &L->st;
    if (!rdsph_bulk_curved_on(b))
        return 0;
    curved w;
    memset(&w, 0, sizeof w);
    int rc = -1;
    double *r = NULL, *x = NULL, *lam = NULL;
    /* collective from here: every rank takes the same branches */
    if (rdsph_par_any(L, collect(b, &w) < 0))
        goto out;
    if (!rdsph_par_any(L, w.n > 0)) {
        rc = 0;
        goto out;
    }
    w.nbase = L->dim == 2 ? 3 : 6;
    long nsharp = 0;
    for (long a = 0; a < w.n; a++)
        nsharp += w.sharp[a];
    w.nc = w.nbase + (rdsph_par_any(L, nsharp > 0) ? L->dim - 1 : 0);
    w.ih = 1 / L->dx;
    double m = 0;
    for (int k = 0; k < st->n; k++)
        m += st->lap[k] * st->e[k][0] * st->e[k][0] / (L->dx * L->dx);
    /* the pairs between two of them, each once (from its lower end) */
    const long cap = w.n * st->n;
    w.pa = malloc(sizeof(long) * (size_t)(cap + 1));
    w.pb = malloc(sizeof(long) * (size_t)(cap + 1));
    w.pk = malloc(sizeof(int) * (size_t)(cap + 1));
    w.pkb = malloc(sizeof(int) * (size_t)(cap + 1));
    w.iw = malloc(sizeof(double) * (size_t)(cap + 1));
    r = calloc((size_t)(w.n * w.nc) + 1, sizeof(double));
    if (rdsph_par_any(L, !w.pa || !w.pb || !w.pk || !w.pkb || !w.iw || !r))
        goto out;
    targets(b, &w, m, r);
    x = malloc(sizeof(double) * (size_t)(w.np + 1));
    w.G = malloc(sizeof(double) * (size_t)(2 * w.np * w.nc + 1));
    lam = calloc((size_t)(w.n * w.nc + 1), sizeof(double));
    if (rdsph_par_any(L, !x || !w.G || !lam))
        goto out;
    int iters = 0;
    double res = 0;
    /* a pair whose factor would fall below FMIN weighs more, and the
     * conditions are solved again (a few rounds) */
    for (int round = 0; round < ROUNDS; round++) {
        if (solve(&w, L, r, lam, x, &iters, &res))
            goto out;
        int low = 0;
        for (long p = 0; p < w.np; p++) {
            /* a continuous penalty (the same bits need not decide alike in
             * a run and its mirrored part: a pair just inside a bound is
             * weighed as one just outside) */
            const double f = rdsph_bulk_parallel_base(b, w.idx[w.pa[p]], w.pk[p]) + x[p];
            /* (a pair beyond the halo's reach has no true x: it decides nothing) */
            const int own = rdsph_par_owns(L, w.idx[w.pa[p]]) ||
                            (w.pb[p] >= 0 && rdsph_par_owns(L, w.idx[w.pb[p]]));
            if (f < FMIN)
                w.iw[p] *= pow(fmax(f, 0.01 * FMIN) / FMIN, 2), low |= own;
            else if (f > FMAX)
                w.iw[p] *= pow(FMAX / f, 2), low |= own;
        }
        if (!rdsph_par_any(L, low))
            break;
    }
    /* the factors: a row of st.n per particle, both ends of each pair */
    b->cv_n = w.n;
    b->cv_i = w.idx, w.idx = NULL;
    /* 0: the parallel factor (the pairs' filled below) */
    b->cv_f = calloc((size_t)(b->cv_n * st->n + 1), sizeof(double));
    if (rdsph_par_any(L, !b->cv_f))
        goto out;
    double fmin_ = 1, fmax_ = 1;
    long clipped = 0, a0, a1;
    rdsph_par_span(L, b->cv_i, b->cv_n, &a0, &a1);
    for (long p = 0; p < w.np; p++) {
        const int k = w.pk[p];
        const long i = b->cv_i[w.pa[p]];
        const double f0 = rdsph_bulk_parallel_base(b, i, k) + x[p];
        const double f = fmin(fmax(f0, FMIN), FMAX); /* what the rounds left outside */
        clipped += f != f0 && w.pa[p] >= a0 && w.pa[p] < a1;
        b->cv_f[w.pa[p] * st->n + k] = f;
        if (w.pb[p] >= 0)
            b->cv_f[w.pb[p] * st->n + w.pkb[p]] = f;
        if (w.pa[p] >= a0 && w.pa[p] < a1)
            fmin_ = fmin(fmin_, f), fmax_ = fmax(fmax_, f);
    }
    for (long a = 0; a < b->cv_n; a++)
        mix[b->cv_i[a]] = 1;
    if (w.nc > w.nbase && rdsph_bulk_sharp_sinks(b, &w, a0, a1))
        goto out;
    report(b, &w, a0, a1, clipped, fmin_, fmax_, iters, res);
    moments_met(b, &w, a0, a1, m);
    stable_growth(b, a0, a1);
    rc = 0;
out:
    free(w.idx), free(w.nrm), free(w.s), free(w.sharp), free(w.kap), free(w.pa), free(w.pb),
        free(w.pk), free(w.pkb), free(w.iw), free(w.G);
    free(r), free(x), free(lam);
    return rc;
}

double rdsph_bulk_curved_pair(const bulk *b, long i, int k)
{
    const long q = rdsph_par_lower(b->cv_i, b->cv_n, i);
    return q < b->cv_n && b->cv_i[q] == i ? b->cv_f[q * b->sc->L.st.n + k] : 0;
}
