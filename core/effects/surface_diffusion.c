/* surface_diffusion.c — surface diffusion, eqs. (8)-(10) of Adami et al.
 *
 *   (10) grad Gamma_i = n sum_j (Gamma_i - Gamma_j) grad W_ij / sum_j r_ij W'_ij
 *        over interface particles only (full support is missing at fringes);
 *   lambda_i = D_s |grad c_i| P_i grad Gamma_i;
 *   (9)  dm_i/dt = sum_j (lambda_i V_i^2 + lambda_j V_j^2) . grad W_ij,
 * antisymmetric per pair, so surface mass is conserved to round-off.
 *
 * P is the tangential projector I - n n of eq. (8) in `tangential` mode.
 * The default `diffuse` mode keeps P = I: the diffuse-interface form
 * div(|grad c| D_s grad Gamma)/|grad c| (Raetz & Voigt), which equals eq. (8)
 * for Gamma constant along normals but also relaxes Gamma across the band;
 * with the projection the band's layers decouple and a cos(theta) mode on a
 * circle decays 13 % too slowly (DESIGN, measured).  |grad c_i| is A_i/V_i,
 * so the one-sided doubling carries over consistently. */
#include <math.h>
#include <stdlib.h>

#include "../sim.h"

/* dm = L(G) for slot a; G must be current (eq. 11) on all entries. */
static void surface_rate(rdsph_sim *s, int k, int a, const double *G, double *dm)
{
    rdsph_band *b = &s->band[k];
    const rdsph_lattice *L = &s->L;
    const rdsph_stencil *st = &L->st;
    const int dim = L->dim, tang = b->nrm != NULL;
    const double Ds = b->Ds[a], V = L->V;
    const long nbi = (long)b->nbi;
#pragma omp parallel for schedule(static)
    for (long e = 0; e < nbi; e++) {
        const long i = b->idx[e];
        double num[3] = {0, 0, 0}, den = 0;
        for (int q = 0; q < st->n; q++) {
            const int j = b->map[i + st->off[q]];
            if (j < 0)
                continue;
            const double dG = G[j] - G[e];
            for (int d = 0; d < 3; d++)
                num[d] += dG * st->e[q][d] * st->lap[q];
            den += st->r[q] * st->r[q] * st->lap[q];
        }
        double g[3] = {0, 0, 0};
        if (den > 0)
            for (int d = 0; d < dim; d++)
                g[d] = dim * num[d] / den;
        if (tang) {
            const double *n = b->nrm + 3 * e;
            double gn = g[0] * n[0] + g[1] * n[1] + g[2] * n[2];
            for (int d = 0; d < 3; d++)
                g[d] -= gn * n[d];
        }
        const double f = Ds * b->A[e] / V;
        for (int d = 0; d < 3; d++)
            b->lam[3 * e + d] = f * g[d];
    }
    for (size_t e = b->nbi; e < b->nb; e++) /* mirror images */
        for (int d = 0; d < 3; d++)
            b->lam[3 * e + d] = (b->flip[e] >> d & 1 ? -1 : 1) * b->lam[3 * (size_t)b->src[e] + d];
#pragma omp parallel for schedule(static)
    for (long e = 0; e < nbi; e++) {
        const long i = b->idx[e];
        const double *li = b->lam + 3 * e;
        double acc = 0;
        for (int q = 0; q < st->n; q++) {
            const int j = b->map[i + st->off[q]];
            if (j < 0)
                continue;
            const double *lj = b->lam + 3 * (size_t)j;
            acc += st->lap[q] * ((li[0] + lj[0]) * st->e[q][0] + (li[1] + lj[1]) * st->e[q][1] +
                                 (li[2] + lj[2]) * st->e[q][2]);
        }
        dm[e] = V * V * acc;
    }
}

void rdsph_surface_diffusion(rdsph_sim *s, int k, double dt)
{
    rdsph_band *b = &s->band[k];
    for (int a = 0; a < b->ns; a++) {
        if (!b->diffuse[a])
            continue;
        surface_rate(s, k, a, b->G[a], b->dm);
        for (size_t e = 0; e < b->nbi; e++)
            b->m[a][e] += dt * b->dm[e];
    }
    s->ops[RDSPH_OP_SURFACE_DIFFUSION]++;
}

/* Power iteration on the linear map m -> dm/dt (eq. 11 then eqs. 9-10): its
 * spectral radius rho gives the forward-Euler limit dt < 2/rho. */
double rdsph_surface_dt_limit(rdsph_sim *s, int k)
{
    rdsph_band *b = &s->band[k];
    double dsmax = 0;
    int amax = -1;
    for (int a = 0; a < b->ns; a++)
        if (b->diffuse[a] && b->Ds[a] > dsmax)
            dsmax = b->Ds[a], amax = a;
    if (amax < 0 || b->nbi == 0)
        return HUGE_VAL;
    double *save_m = malloc(sizeof(double) * b->nb), *save_G = malloc(sizeof(double) * b->nb);
    double *x = malloc(sizeof(double) * b->nb);
    if (!save_m || !save_G || !x) {
        free(save_m), free(save_G), free(x);
        return HUGE_VAL;
    }
    for (size_t e = 0; e < b->nb; e++) {
        save_m[e] = b->m[amax][e];
        save_G[e] = b->G[amax][e];
    }
    const long ops_avg = s->ops[RDSPH_OP_SURFACE_AVERAGE];
    unsigned long long r = 0x9e3779b97f4a7c15ULL;
    for (size_t e = 0; e < b->nbi; e++) {
        r ^= r << 13, r ^= r >> 7, r ^= r << 17;
        b->m[amax][e] = ((double)(r >> 11) * 0x1.0p-53 - 0.5) * b->A[e];
    }
    double rho = 0;
    for (int it = 0; it < 24; it++) {
        rdsph_surface_average(s, k);
        surface_rate(s, k, amax, b->G[amax], b->dm);
        double nx = 0, ny = 0;
        for (size_t e = 0; e < b->nbi; e++) {
            nx += b->m[amax][e] * b->m[amax][e];
            ny += b->dm[e] * b->dm[e];
        }
        if (!(nx > 0) || !(ny > 0))
            break;
        double est = sqrt(ny / nx);
        rho = fmax(rho, est);
        double sc = 1 / sqrt(ny);
        for (size_t e = 0; e < b->nbi; e++)
            b->m[amax][e] = b->dm[e] * sc;
    }
    for (size_t e = 0; e < b->nb; e++) {
        b->m[amax][e] = save_m[e];
        b->G[amax][e] = save_G[e];
    }
    s->ops[RDSPH_OP_SURFACE_AVERAGE] = ops_avg; /* estimation is not a step */
    free(save_m), free(save_G), free(x);
    /* the estimate approaches rho from below: 25 % margin */
    return rho > 0 ? 2.0 / (1.25 * rho) : HUGE_VAL;
}

/* x_e - x_f, its length and dW/dr, if f is a neighbour of e (r < 3h). */
static int naive_pair(const rdsph_lattice *L, const double *xs, size_t e, size_t f, double *d,
                      double *r, double *dw)
{
    double r2 = 0, w;
    for (int q = 0; q < 3; q++)
        d[q] = xs[3 * e + q] - xs[3 * f + q], r2 += d[q] * d[q];
    *r = sqrt(r2);
    if (*r == 0 || *r >= 3 * L->h * (1 - 1e-12))
        return 0;
    rdsph_kernel_eval(L->kernel, L->dim, *r, L->h, &w, dw);
    return 1;
}

/* The same operator as a plain pair loop over all interface particles with
 * the kernel evaluated per pair (tests compare it with surface_rate). */
void rdsph_surface_diffusion_naive(rdsph_sim *s, int k, double dt)
{
    rdsph_band *b = &s->band[k];
    const rdsph_lattice *L = &s->L;
    const int dim = L->dim;
    const double V = L->V, mu = L->st.mu;
    double *xs = malloc(sizeof(double) * 3 * (b->nb + 1));
    if (!xs)
        return;
    for (size_t e = 0; e < b->nb; e++)
        rdsph_lat_pos(L, (size_t)b->idx[e], xs + 3 * e);
    for (int a = 0; a < b->ns; a++) {
        if (!b->diffuse[a])
            continue;
        const double *G = b->G[a];
        for (size_t e = 0; e < b->nb; e++) { /* eq. (10) and the flux, ghosts too */
            double num[3] = {0, 0, 0}, den = 0;
            for (size_t f = 0; f < b->nb; f++) {
                double d[3], r, dw;
                if (!naive_pair(L, xs, e, f, d, &r, &dw))
                    continue;
                for (int q = 0; q < 3; q++) /* (G_i - G_j) grad_i W_ij */
                    num[q] += (G[e] - G[f]) * d[q] / r * dw;
                den += r * dw;
            }
            double g[3] = {0, 0, 0};
            if (den < 0)
                for (int q = 0; q < dim; q++)
                    g[q] = dim * num[q] / den;
            if (b->nrm) {
                const double *n = b->nrm + 3 * e;
                double gn = g[0] * n[0] + g[1] * n[1] + g[2] * n[2];
                for (int q = 0; q < 3; q++)
                    g[q] -= gn * n[q];
            }
            for (int q = 0; q < 3; q++)
                b->lam[3 * e + q] = b->Ds[a] * b->A[e] / V * g[q];
        }
        for (size_t e = 0; e < b->nbi; e++) { /* eq. (9) */
            double acc = 0;
            for (size_t f = 0; f < b->nb; f++) {
                double d[3], r, dw;
                if (!naive_pair(L, xs, e, f, d, &r, &dw))
                    continue;
                for (int q = 0; q < 3; q++)
                    acc += (b->lam[3 * e + q] + b->lam[3 * f + q]) * d[q] / r * dw / mu;
            }
            b->dm[e] = V * V * acc;
        }
        for (size_t e = 0; e < b->nbi; e++)
            b->m[a][e] += dt * b->dm[e];
    }
    free(xs);
    s->ops[RDSPH_OP_SURFACE_DIFFUSION]++;
}
