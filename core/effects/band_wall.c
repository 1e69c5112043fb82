/* band_wall.c — where a one-sided band meets its wall: the bulk's sharp
 * sink As_i, and the distance ell_i by which each band particle's
 * concentration leads the concentration at the wall, so that the exchange
 * can read the wall's value instead of the particle's own (docs/method.md,
 * "the concentration at the wall", "the sharp sink").
 *
 * Where the bulk is quasi-steady across the band (its diffusion time dx^2/D
 * is short against everything else), the discrete field there is the wall's
 * own field plus the band's response to where the sink is taken, so that
 *
 *     C_i = C_w + (F/D) ell_i,    ell_i = psi(d_i) + u_i,
 *
 * with psi the wall's own field (harmonic, unit gradient at the wall: to
 * second order psi(d) = d - kappa d^2/2, d the distance from the wall along
 * the normal, kappa the sum of the principal curvatures) and u the band's
 * response, the solution of the lattice Laplacian of eq. (12) (the bulk
 * operator, with no flux into the phase that does not carry the species)
 *
 *     2V sum_j lap_ij (u_j - u_i) = As_i/V - 2V sum_j lap_ij (psi_j - psi_i),
 *
 * i.e. a unit flux absorbed by the sink minus the unit flux of psi that
 * particle i keeps over its open pairs.  The sharp sink is that flux itself,
 * As_i = 2V^2 sum_{j open} lap_ij (psi_j - psi_i), clipped at 0 (concave
 * voxel corners), so u vanishes but where it is clipped; with the areas of
 * eq. (7) as the sink (A_i in place of As_i) u carried a first-order lead.
 * u vanishes beyond the band (solved on the band and two stencils beyond
 * it, zero further out; where the band fills a pore, particles more than
 * four stencil hops from the field beyond are left at ell = 0, read their
 * own C and keep As = A).  The system is symmetric positive definite
 * (mirror images across symmetry faces fold onto their sources
 * symmetrically) and is solved by conjugate gradients, once: the geometry
 * is static.
 *
 * The normal and curvature are the geometry's where it is analytic (the
 * analytic gradient of the carrying phase's signed distance, and the
 * divergence of that field by central differences); else (voxels) the averaged normalised colour
 * gradients and a corrected divergence of them.  On a circle the averaged
 * normal's direction errs with the lattice's orientation, and the steady
 * state kept a cos 4 theta error (2e-6 of C0 on the annulus) that did not
 * converge with dx.
 *
 * Next to the wall a particle carrying much area can lead the wall by a
 * negative ell; the exchange reads the wall through the eq. (11) averages
 * <C> and <ell> about the particle (exchange.c), which are the wall's
 * value on a locally uniform patch and keep the local solve well posed. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "effect.h"

/* distance from x along -n (n points into the carrying phase) to the first
 * point that is not in phase carry, within 4h; NaN if there is none */
static double wall_distance(const rdsph_geometry *g, const double *x, const double *n, int carry,
                            double h)
{
    const double dir[3] = {-n[0], -n[1], -n[2]};
    return rdsph_geometry_exit(g, x, dir, carry, 4 * h);
}

typedef struct sys {
    const rdsph_lattice *L;
    double *xo;         /* lattice layout: x at open unknowns (and their ghosts), else 0 */
    const int *sj, *su; /* the open particles that are unknowns, and their unknown */
    long nsj;
    const double *diag; /* sum of lap_ij over open neighbours */
    const long *upart;  /* unknown -> particle */
    long nu;
} sys;

/* y = M x, M u_i = sum_j lap_ij (u_i - u_j) over open neighbours: x is
 * scattered into the lattice (zero where there is no unknown or the
 * neighbour is closed), so that a row is the stencil's lines (lattice.h),
 * no lookups and no branches */
static void apply(const sys *s, const double *x, double *y)
{
    double *restrict xo = s->xo;
    rdsph_lines ln;
    rdsph_stencil_lines(s->L, s->L->st.lap, 0.0, &ln);
#pragma omp parallel for schedule(static)
    for (long k = 0; k < s->nsj; k++)
        xo[s->sj[k]] = x[s->su[k]];
    rdsph_par_halo(s->L, xo, 1, 0); /* the neighbouring slabs' unknowns */
#pragma omp parallel for schedule(static)
    for (long r = 0; r < s->nu; r++)
        y[r] = s->diag[r] * x[r] - rdsph_lines_dot(&ln, xo + s->upart[r]);
}

/* 3 x 3 inverse (dim 2: the z row and column are the identity); 0 if singular */
static int inv3(const double m[9], double o[9])
{
    const double d = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
                     m[2] * (m[3] * m[7] - m[4] * m[6]);
    if (!(fabs(d) > 0))
        return 0;
    o[0] = (m[4] * m[8] - m[5] * m[7]) / d, o[1] = (m[2] * m[7] - m[1] * m[8]) / d;
    o[2] = (m[1] * m[5] - m[2] * m[4]) / d, o[3] = (m[5] * m[6] - m[3] * m[8]) / d;
    o[4] = (m[0] * m[8] - m[2] * m[6]) / d, o[5] = (m[2] * m[3] - m[0] * m[5]) / d;
    o[6] = (m[3] * m[7] - m[4] * m[6]) / d, o[7] = (m[1] * m[6] - m[0] * m[7]) / d;
    o[8] = (m[0] * m[4] - m[1] * m[3]) / d;
    return 1;
}

/* The unknowns of the lead's solve: the band, then the open interior
 * particles within two stencils of it, by layers (lay: 1 the band, 2 and 3
 * the layers; a layer's particles marked by the threads, then taken in
 * lattice order), numbered in lattice order (uid; the solve's sums then
 * run by lattice planes, rdsph_par_psum, the same on any number of ranks),
 * their particles in *upartp, their count in *nup.  -1 if out of memory. */
static int wall_unknowns(const rdsph_band *b, const rdsph_lattice *L, const unsigned char *open,
                         const int *src, int *uid, long **upartp, long *nup)
{
    const rdsph_stencil *st = &L->st;
    const size_t np = L->np, nbi = b->nbi;
    size_t r0, r1;
    rdsph_lat_reach(L, &r0, &r1);
    long nu = 0;
    unsigned char *lay = calloc(np, 1), *nxt = calloc(np, 1);
    if (!lay || !nxt) {
        free(lay), free(nxt);
        return -1;
    }
    const long lr0 = (long)r0, lr1 = (long)r1;
    for (size_t e = 0; e < nbi; e++)
        lay[b->idx[e]] = 1;
    for (int l = 1; l <= 2; l++) {
#pragma omp parallel for schedule(static)
        for (long i = lr0; i < lr1; i++) {
            if (lay[i] != l)
                continue;
            for (int q = 0; q < st->n; q++) {
                const long j = src[i + st->off[q]];
                if (uid[j] < 0 /* within the window */ && !lay[j] && open[j] &&
                    rdsph_lat_interior(L, (size_t)j))
#pragma omp atomic write
                    nxt[j] = 1;
            }
        }
#pragma omp parallel for schedule(static)
        for (long i = lr0; i < lr1; i++)
            if (nxt[i])
                lay[i] = (unsigned char)(l + 1), nxt[i] = 0;
    }
    free(nxt);
    for (long i = lr0; i < lr1; i++)
        nu += lay[i] != 0;
    long *upart = malloc(sizeof(long) * ((size_t)nu + 1));
    if (!upart) {
        free(lay);
        return -1;
    }
    nu = 0;
    for (long i = lr0; i < lr1; i++)
        if (lay[i])
            upart[nu] = i, uid[i] = (int)nu++;
    free(lay);
    for (size_t q = 0; q < L->nghost; q++)
        uid[L->ghost[q]] = uid[L->gsrc[q]];
    *upartp = upart, *nup = nu;
    return 0;
}

/* Where the band and its two stencils fill a pore (or a channel), there
 * is no field beyond the band to lead, and the system would be a Neumann
 * problem of the whole pore space: the unknowns more than four stencil
 * hops from an open particle beyond them are marked in free_u (they read
 * their own C, ell = 0, and are held at u = 0 in the solve).  -1 if out
 * of memory. */
static int wall_anchors(const rdsph_lattice *L, const unsigned char *open, const int *uid,
                        const long *upart, long nu, unsigned char *free_u)
{
    const rdsph_stencil *st = &L->st;
    unsigned char *hop = malloc((size_t)nu + 1);
    if (!hop)
        return -1;
#pragma omp parallel for schedule(static)
    for (long k = 0; k < nu; k++) { /* the sources: next to an open particle beyond */
        unsigned char h = 255;
        for (int q = 0; q < st->n && h; q++) {
            const long j = upart[k] + st->off[q];
            if (open[j] && uid[j] < 0)
                h = 0;
        }
        hop[k] = h;
    }
    /* level by level, from each particle of the level to its neighbours
     * not reached yet (the neighbours are mutual, mirror images too: a
     * symmetry face's ghost of k is a neighbour of c exactly when c's is
     * one of k).  Threads mark a particle with the same value, so the
     * levels do not depend on their order: the pass visits the level's
     * particles only (most of the unknowns of a pore the band fills are
     * never reached). */
    for (int h = 0; h < 4; h++) {
#pragma omp parallel for schedule(static)
        for (long k = 0; k < nu; k++) {
            unsigned char hk;
#pragma omp atomic read
            hk = hop[k];
            if (hk != h)
                continue;
            for (int q = 0; q < st->n; q++) {
                const long j = upart[k] + st->off[q];
                const long c = open[j] ? uid[j] : -1;
                if (c < 0)
                    continue;
                unsigned char hc;
#pragma omp atomic read
                hc = hop[c];
                if (hc == 255)
#pragma omp atomic write
                    hop[c] = (unsigned char)(h + 1);
            }
        }
    }
    for (long k = 0; k < nu; k++)
        free_u[k] = hop[k] == 255;
    free(hop);
    return 0;
}

/* The normals nav: averaged normalised colour gradients (as the areas
 * are measured along) wherever the colour varies, into the carrying phase
 * (sgn), ghosts mirrored; the gradients cgrad normalised once, in place
 * (the caller's are spent).  -1 if out of memory. */
static int wall_normals(const rdsph_lattice *L, double *cgrad, double sgn, float *nav)
{
    const rdsph_stencil *st = &L->st;
    const size_t np = L->np;
    const long lnp = (long)np;
#pragma omp parallel for schedule(static)
    for (long i = 0; i < lnp; i++) {
        double *g = cgrad + 3 * i;
        const double m = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        if (m > 0)
            g[0] /= m, g[1] /= m, g[2] /= m;
    }
    /* each component's average along the stencil's lines (lattice.h), from
     * a copy of it (the sums replace the component in place) */
    double *comp = malloc(sizeof(double) * np);
    unsigned char *has = malloc(np);
    if (!comp || !has) {
        free(comp), free(has);
        return -1;
    }
    rdsph_lines ln;
    rdsph_stencil_lines(L, st->W, st->W0, &ln);
    const long lw0 = (long)L->w0, lw1 = (long)L->w1;
#pragma omp parallel for schedule(static)
    for (long i = lw0; i < lw1; i++) {
        const double *g = cgrad + 3 * i;
        has[i] = rdsph_lat_interior(L, (size_t)i) && g[0] * g[0] + g[1] * g[1] + g[2] * g[2] > 0;
    }
    for (int d = 0; d < 3; d++) {
#pragma omp parallel for schedule(static)
        for (long i = 0; i < lnp; i++)
            comp[i] = cgrad[3 * i + d];
#pragma omp parallel for schedule(static)
        for (long i = lw0; i < lw1; i++)
            if (has[i])
                cgrad[3 * i + d] = rdsph_lines_dot(&ln, comp + i); /* 0 where the colour is flat */
    }
    free(comp);
#pragma omp parallel for schedule(static)
    for (long i = lw0; i < lw1; i++) {
        if (!has[i])
            continue;
        const double *n = cgrad + 3 * i;
        const double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int d = 0; d < 3; d++)
            nav[3 * i + d] = l > 0 ? (float)(sgn * n[d] / l) : 0.0f;
    }
    free(has);
    for (size_t q = 0; q < L->nghost; q++)
        for (int d = 0; d < 3; d++) {
            const int flip = (L->gface[q] >> (2 * d) & 3u) != 0;
            nav[3 * L->ghost[q] + d] = (flip ? -1 : 1) * nav[3 * L->gsrc[q] + d];
        }
    return 0;
}

/* The geometry's own normal ng (into phase carry) at x, the distance to
 * the wall along it (NaN if none within 4h) and the curvature carried to
 * the wall (the divergence of the normal field by central differences,
 * over 1 - kappa d / (dim - 1), within 1/(3h)): 0, or -1 where the
 * geometry has no normal there. */
int rdsph_band_wall_curvature(const rdsph_geometry *geo, int carry, const double *x, int dim,
                              double dx, double h, double *ng, double *dist, double *kap)
{
    if (rdsph_geometry_normal(geo, carry, x, ng))
        return -1;
    double k = 0;
    const double hk = 1e-2 * dx;
    for (int d = 0; d < dim; d++) {
        double xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]}, np_[3], nm[3];
        xp[d] += hk, xm[d] -= hk;
        if (rdsph_geometry_normal(geo, carry, xp, np_) || rdsph_geometry_normal(geo, carry, xm, nm))
            return -1;
        k += (np_[d] - nm[d]) / (2 * hk);
    }
    *dist = wall_distance(geo, x, ng, carry, h);
    const double di = isfinite(*dist) ? *dist : 0, den = 1 - k * di / (dim - 1);
    k = den > 0.5 ? k / den : k;
    const double kmax = 1 / (3 * h);
    *kap = k > kmax ? kmax : k < -kmax ? -kmax : k;
    return 0;
}

/* The distance to the wall along the normal (dist) and the curvature
 * kappa = div n at the wall (kap) of each band entry: from the geometry
 * where it has normals (and those into nav, after all are read), else the
 * divergence by a first-order corrected gradient over the neighbours that
 * have a normal; kappa_i / (1 - kappa_i d/(dim - 1)) carried to the wall
 * (equal principal curvatures), bounded by 1/(3h) (a voxel staircase has
 * no curvature the band could resolve).  gn: 4 per entry, zeroed. */
static void wall_curvature(const rdsph_band *b, const rdsph_scene *sc, int carry, float *nav,
                           double *kap, double *dist, double *gn)
{
    const rdsph_lattice *L = &sc->L;
    const rdsph_stencil *st = &L->st;
    const size_t nbi = b->nbi;
    const double h = L->h;
    const int dim = L->dim, analytic = gn != NULL;
#pragma omp parallel for schedule(dynamic, 256)
    for (size_t e = 0; e < nbi; e++) {
        const long i = b->idx[e];
        const double ni[3] = {nav[3 * i], nav[3 * i + 1], nav[3 * i + 2]};
        double x[3];
        rdsph_lat_pos(L, (size_t)i, x);
        double ng[3];
        if (analytic &&
            !rdsph_band_wall_curvature(&sc->geo, carry, x, dim, L->dx, h, ng, &dist[e], &kap[e])) {
            gn[4 * e + 3] = 1; /* into nav after the loop: neighbours read it */
            for (int d = 0; d < 3; d++)
                gn[4 * e + d] = ng[d];
            continue;
        }
        dist[e] = wall_distance(&sc->geo, x, ni, carry, h);
        double M[9] = {0}, G[9] = {0}, Mi[9];
        for (int q = 0; q < st->n; q++) {
            const float *nj = nav + 3 * (size_t)(i + st->off[q]);
            if (!(nj[0] * nj[0] + nj[1] * nj[1] + nj[2] * nj[2] > 0))
                continue;
            for (int a = 0; a < 3; a++)
                for (int c = 0; c < 3; c++) {
                    M[3 * a + c] += st->W[q] * st->e[q][a] * st->e[q][c];
                    G[3 * a + c] += st->W[q] * (nj[a] - ni[a]) * st->e[q][c];
                }
        }
        if (dim == 2)
            M[8] = 1, G[8] = 0;
        double k = 0;
        if (inv3(M, Mi))
            for (int a = 0; a < 3; a++)
                for (int c = 0; c < 3; c++)
                    k += G[3 * a + c] * Mi[3 * c + a];
        const double di = isfinite(dist[e]) ? dist[e] : 0, den = 1 - k * di / (dim - 1);
        k = den > 0.5 ? k / den : k;
        const double kmax = 1 / (3 * h);
        kap[e] = k > kmax ? kmax : k < -kmax ? -kmax : k;
    }
    for (size_t e = 0; gn && e < nbi; e++)
        if (gn[4 * e + 3] > 0)
            for (int d = 0; d < 3; d++)
                nav[3 * b->idx[e] + d] = (float)gn[4 * e + d];
}

/* M u = -As_i/(2 V^2) + sum_j lap_ij (psi_j - psi_i) on the band, 0
 * beyond, psi(x_i + e) - psi_i = (1 - kappa d_i) n.e + e.H e/2 to second
 * order, H = kappa/(dim - 1) (I - n n) - kappa n n (trace 0: psi is
 * harmonic): the sharp sinks b->As and the right-hand side rhs. */
static void wall_rhs(rdsph_band *b, const rdsph_lattice *L, const unsigned char *open,
                     const int *uid, const unsigned char *free_u, const float *nav,
                     const double *kap, const double *dist, double *rhs)
{
    const rdsph_stencil *st = &L->st;
    const size_t nbi = b->nbi;
    const double V = L->V;
    const int dim = L->dim;
#pragma omp parallel for schedule(static)
    for (size_t e = 0; e < nbi; e++) {
        const long i = b->idx[e];
        const double n[3] = {nav[3 * i], nav[3 * i + 1], nav[3 * i + 2]}, k = kap[e];
        const double di = isfinite(dist[e]) ? dist[e] : 0;
        double acc = 0;
        for (int q = 0; q < st->n; q++)
            if (open[i + st->off[q]]) {
                const double *eq = st->e[q];
                const double ne = n[0] * eq[0] + n[1] * eq[1] + n[2] * eq[2];
                const double ee = eq[0] * eq[0] + eq[1] * eq[1] + eq[2] * eq[2];
                const double quad = k / (dim - 1) * (ee - ne * ne) - k * ne * ne;
                acc += st->lap[q] * ((1 - k * di) * ne + 0.5 * quad);
            }
        const long ku = uid[i];
        const double as = free_u[ku] ? b->A[e] : acc > 0 ? 2 * V * V * acc : 0;
        b->As[e] = as;
        rhs[ku] = free_u[ku] ? 0 : acc - as / (2 * V * V);
    }
}

/* The lead's correction u by conjugate gradients, Jacobi-preconditioned
 * (the diagonal is smaller next to the wall, where the stencil is cut),
 * over the unknowns the solve moves (aid: -1 for the held ones).  *up and
 * *aidp are the caller's to free; *solved: the residual met.  -1 if out of
 * memory. */
static int wall_solve(const rdsph_lattice *L, const unsigned char *open, const int *uid,
                      const long *upart, long nu, const unsigned char *free_u, const double *rhs,
                      double **up, int **aidp, int *solved)
{
    const rdsph_stencil *st = &L->st;
    const size_t np = L->np;
    /* the solve's unknowns: those it moves (the held ones stay 0), in
     * lattice order; most of a pore the band fills is held, and its rows
     * would only carry zeros through every vector operation */
    long na = 0;
    int *aid = *aidp = malloc(sizeof(int) * ((size_t)nu + 1));
    long *apart = NULL;
    if (!aid)
        return -1;
    for (long k = 0; k < nu; k++)
        aid[k] = free_u[k] ? -1 : (int)na++;
    /* the open particles that are unknowns the solve moves (ghosts of
     * symmetry faces included: they are their sources' unknowns) */
    long nsj = 0;
    for (size_t j = L->w0; j < L->w1; j++)
        nsj += open[j] && uid[j] >= 0 && aid[uid[j]] >= 0;
    const size_t va = sizeof(double) * ((size_t)na + 1);
    apart = malloc(sizeof(long) * ((size_t)na + 1));
    double *u = calloc((size_t)na + 1, sizeof(double));
    double *r = malloc(va), *p = malloc(va), *Ap = malloc(va);
    double *z = malloc(va), *dg = malloc(va), *diag = malloc(va), *xo = calloc(np, sizeof(double));
    int *sj = malloc(sizeof(int) * (size_t)(nsj + 1)),
        *su = malloc(sizeof(int) * (size_t)(nsj + 1));
    if (!apart || !u || !r || !p || !Ap || !z || !dg || !diag || !xo || !sj || !su) {
        free(apart), free(z), free(dg), free(diag), free(xo), free(sj),
            free(su); /* aid: the caller's */
        free(u), free(r), free(p), free(Ap);
        return -1;
    }
    for (long k = 0; k < nu; k++)
        if (aid[k] >= 0)
            apart[aid[k]] = upart[k], r[aid[k]] = rhs[k];
    nsj = 0;
    for (size_t j = L->w0; j < L->w1; j++)
        if (open[j] && uid[j] >= 0 && aid[uid[j]] >= 0)
            sj[nsj] = (int)j, su[nsj++] = aid[uid[j]];
            /* conjugate gradients, Jacobi-preconditioned (the diagonal is smaller
             * next to the wall, where the stencil is cut) */
#pragma omp parallel for schedule(static)
    for (long k = 0; k < na; k++) {
        double a = 0;
        for (int q = 0; q < st->n; q++)
            a += open[apart[k] + st->off[q]] ? st->lap[q] : 0;
        diag[k] = a;
        dg[k] = a > 0 ? 1 / a : 1;
    }
    const sys s = {L, xo, sj, su, nsj, diag, apart, na};
    for (long k = 0; k < na; k++)
        z[k] = dg[k] * r[k], p[k] = z[k];
    double rz = rdsph_par_psum(L, apart, na, r, z), rr = rdsph_par_psum(L, apart, na, r, r);
    const double rr0 = rr, stop = 1e-8 * rr; /* 1e-4 of the residual */
    int it = 0;
    for (; it < 1000 && rr > stop && rr < 1e6 * rr0; it++) {
        apply(&s, p, Ap);
        const double pAp = rdsph_par_psum(L, apart, na, p, Ap);
        if (!(pAp > 0))
            break;
        const double alpha = rz / pAp;
#pragma omp parallel for schedule(static)
        for (long k = 0; k < na; k++)
            u[k] += alpha * p[k], r[k] -= alpha * Ap[k], z[k] = dg[k] * r[k];
        const double rzn = rdsph_par_psum(L, apart, na, r, z), beta = rzn / rz;
#pragma omp parallel for schedule(static)
        for (long k = 0; k < na; k++)
            p[k] = z[k] + beta * p[k];
        rz = rzn;
        rr = rdsph_par_psum(L, apart, na, r, r);
    }
    free(apart), free(z), free(dg), free(diag), free(xo), free(sj), free(su);
    free(r), free(p), free(Ap);
    *up = u;
    *solved = rr <= stop;
    return 0;
}

/* ell = psi(d) + u; all 0 (each particle's own C) if the solve failed;
 * the entries without a lead counted into *unresolved. */
static void wall_leads(rdsph_band *b, const int *uid, const int *aid, const unsigned char *free_u,
                       const double *u, const double *kap, const double *dist, double h, int solved,
                       long *unresolved)
{
    const size_t nbi = b->nbi;
    long bad = 0;
    for (size_t e = 0; e < nbi; e++) {
        const long k = uid[b->idx[e]];
        const double d = dist[e], ell = d - 0.5 * kap[e] * d * d + (aid[k] >= 0 ? u[aid[k]] : 0);
        if (!solved)
            b->As[e] = b->A[e]; /* no lead known: the spread sink it was solved for */
        if (!solved || free_u[k])
            b->ell[e] = 0, bad++;
        else if (isfinite(ell))
            b->ell[e] = ell < -3 * h ? -3 * h : ell < 6 * h ? ell : 6 * h;
        else
            b->ell[e] = 0, bad++;
    }
    if (unresolved)
        *unresolved = bad;
}

int rdsph_band_wall(rdsph_band *b, const rdsph_scene *sc, int carry, double sgn, int sp,
                    double *cgrad, long *unresolved)
{
    const rdsph_lattice *L = &sc->L;
    const size_t np = L->np, nbi = b->nbi;
    const int analytic = rdsph_geometry_analytic(&sc->geo);
    int rc = -1, solved = 0;
    long nu = 0;
    unsigned char *open = calloc(np, 1);
    int *src = calloc(np, sizeof(int)), *uid = calloc(np, sizeof(int)); /* zero beyond the window */
    int *aid = NULL;
    long *upart = NULL; /* unknown -> particle, once the unknowns are counted */
    /* averaged normals, into the carrying phase (single precision: they
     * set directions, and a plane's are exact) */
    float *nav = calloc(3 * np, sizeof(float));
    double *kap = malloc(sizeof(double) * (nbi + 1)), *dist = malloc(sizeof(double) * (nbi + 1));
    double *rhs = NULL, *u = NULL;
    /* the geometry's normals (and a flag), where it has them */
    double *gn = analytic ? calloc(4 * (nbi + 1), sizeof(double)) : NULL;
    unsigned char *free_u = NULL; /* unknowns of unanchored components */
    b->ell = calloc(nbi + 1, sizeof(double));
    b->As = calloc(nbi + 1, sizeof(double));
    if (!b->As || !open || !src || !uid || !nav || !kap || !dist || !b->ell || (analytic && !gn))
        goto done;
    size_t r0, r1; /* held, and the stencil's reach */
    rdsph_lat_reach(L, &r0, &r1);
    for (size_t i = r0; i < r1; i++)
        src[i] = (int)i, uid[i] = -1;
    for (size_t q = 0; q < L->nghost; q++)
        src[L->ghost[q]] = L->gsrc[q];
    /* a neighbour exchanges as the bulk operator lets it: the carrying
     * phase, and not a ghost of a no-flux face (D = 0 there) */
    for (size_t i = L->w0; i < L->w1; i++)
        open[i] = L->phase[i] == carry && (rdsph_lat_interior(L, i) || sc->D[sp][i] > 0);
    if (wall_unknowns(b, L, open, src, uid, &upart, &nu) || !(free_u = malloc((size_t)nu + 1)) ||
        wall_anchors(L, open, uid, upart, nu, free_u) || wall_normals(L, cgrad, sgn, nav))
        goto done;
    wall_curvature(b, sc, carry, nav, kap, dist, gn);
    if (!(rhs = calloc((size_t)nu, sizeof(double))))
        goto done;
    wall_rhs(b, L, open, uid, free_u, nav, kap, dist, rhs);
    free(nav); /* the largest of the set-up's arrays: gone before the solve's */
    nav = NULL;
    if (wall_solve(L, open, uid, upart, nu, free_u, rhs, &u, &aid, &solved))
        goto done;
    wall_leads(b, uid, aid, free_u, u, kap, dist, L->h, solved, unresolved);
    rc = 0;
done:
    free(open), free(src), free(uid), free(upart), free(nav), free(kap), free(dist), free(gn);
    free(rhs), free(u), free(free_u), free(aid);
    if (rc) {
        free(b->ell), free(b->As);
        b->ell = NULL, b->As = NULL;
    }
    return rc;
}
