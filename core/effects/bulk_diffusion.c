/* bulk_diffusion.c — bulk diffusion, eq. (12) of Adami et al.:
 *   dm_i/dt = sum_j 2 D_i D_j / (D_i + D_j) (V_i^2 + V_j^2) (C_i - C_j)/r_ij dW/dr,
 * with the harmonic inter-particle mean, which gives no flux into a phase
 * where the species is insoluble (D = 0 there).  On the lattice V_i = V and
 * the weights -W'/r are normalised (lattice.c), so dC_i/dt =
 * 2 V sum_j D_ij lap_j (C_j - C_i).
 *
 * Fast path: a particle whose neighbours have its own diffusivity or are
 * insoluble (C = 0 there, sim.c) gets 2 V D_i (sum_j lap_j C_j - C_i W_i):
 * a row-vectorised stencil sweep (stencil entry outer, x inner, which the
 * compiler turns into packed FMAs), walls included.  Particles with other
 * diffusivities around them (s->gen) are recomputed on the general path.  The
 * naive twin evaluates the kernel per pair, as a textbook SPH code would. */
#include <math.h>
#include <string.h>

#include "../sim.h"

static int bulk_update(rdsph_sim *s, int sp, double dt)
{
    const rdsph_lattice *L = &s->L;
    double *restrict C = s->C[sp];
    const double *restrict dC = s->scratch;
    const double cmin = s->c->sp[sp].cmin;
    const int nx = L->n[0];
    int bad = 0;
#pragma omp parallel for collapse(2) schedule(static) reduction(| : bad)
    for (int z = L->g[2]; z < L->g[2] + L->n[2]; z++)
        for (int y = L->g[1]; y < L->g[1] + L->n[1]; y++) {
            const size_t base = rdsph_lat_index(L, L->g[0], y, z);
            double *restrict c = C + base;
            const double *restrict d = dC + base;
            int b = 0;
#pragma omp simd reduction(| : b)
            for (int x = 0; x < nx; x++) {
                c[x] += dt * d[x];
                b |= !(c[x] >= cmin); /* also catches NaN */
            }
            bad |= b;
        }
    return bad;
}

void rdsph_bulk_diffusion(rdsph_sim *s, int sp, double dt)
{
    const rdsph_lattice *L = &s->L;
    const rdsph_stencil *st = &L->st;
    const double *restrict C = s->C[sp];
    const double *restrict D = s->D[sp];
    double *restrict out = s->scratch;
    const double *restrict W = s->W[sp];
    const double twoV = 2 * L->V;
    const int nx = L->n[0], ns = st->n;
#pragma omp parallel for collapse(2) schedule(static)
    for (int z = L->g[2]; z < L->g[2] + L->n[2]; z++)
        for (int y = L->g[1]; y < L->g[1] + L->n[1]; y++) {
            const size_t base = rdsph_lat_index(L, L->g[0], y, z);
            double *restrict o = out + base;
            const double *restrict c = C + base;
            const double *restrict d = D + base;
            const double *restrict wsum = W + base;
            for (int x = 0; x < nx; x++)
                o[x] = 0.0;
            for (int k = 0; k < ns; k++) {
                const double w = st->lap[k];
                const double *restrict ck = c + st->off[k];
#pragma omp simd
                for (int x = 0; x < nx; x++)
                    o[x] += w * ck[x];
            }
#pragma omp simd
            for (int x = 0; x < nx; x++)
                o[x] = twoV * d[x] * (o[x] - wsum[x] * c[x]);
        }
    /* general path: mixed diffusivity in the stencil */
    const long *gen = s->gen[sp];
    const long ng = (long)s->ngen[sp];
#pragma omp parallel for schedule(static)
    for (long q = 0; q < ng; q++) {
        const long i = gen[q];
        const double di = D[i], ci = C[i];
        double acc = 0.0;
        for (int k = 0; k < ns; k++) {
            const long j = i + st->off[k];
            const double sum = di + D[j];
            if (sum > 0.0)
                acc += 2.0 * di * D[j] / sum * st->lap[k] * (C[j] - ci);
        }
        out[i] = twoV * acc;
    }
    rdsph_dirichlet_rates(s, sp, out);
    if (s->open_faces ||
        s->nfix_interior[sp]) { /* net inflow through fixed faces, for the mass balance */
        double net = 0.0;
#pragma omp parallel for collapse(2) schedule(static) reduction(+ : net)
        for (int z = L->g[2]; z < L->g[2] + L->n[2]; z++)
            for (int y = L->g[1]; y < L->g[1] + L->n[1]; y++) {
                const size_t base = rdsph_lat_index(L, L->g[0], y, z);
                for (int x = 0; x < nx; x++)
                    net += out[base + (size_t)x];
            }
        s->inflow[sp] += net * dt * L->V;
    }
    int bad = bulk_update(s, sp, dt);
    rdsph_dirichlet_apply(s, sp, dt);
    if (bad)
        s->fail[0] = 1; /* located by the caller */
    s->ops[RDSPH_OP_BULK_DIFFUSION]++;
}

void rdsph_bulk_diffusion_naive(rdsph_sim *s, int sp, double dt)
{
    const rdsph_lattice *L = &s->L;
    const double *C = s->C[sp], *D = s->D[sp];
    double *out = s->scratch;
    const int R = 3, zr = L->dim == 3 ? R : 0;
    for (size_t i = 0; i < L->np; i++) {
        double xi[3];
        if (rdsph_lat_pos(L, i, xi))
            continue;
        double acc = 0.0;
        for (int oz = -zr; oz <= zr; oz++)
            for (int oy = -R; oy <= R; oy++)
                for (int ox = -R; ox <= R; ox++) {
                    long j = (long)i + ((long)oz * L->N[1] + oy) * L->N[0] + ox;
                    double xj[3];
                    rdsph_lat_pos(L, (size_t)j, xj);
                    double r2 = 0;
                    for (int d = 0; d < 3; d++)
                        r2 += (xi[d] - xj[d]) * (xi[d] - xj[d]);
                    double r = sqrt(r2);
                    if (r == 0 || r >= 3 * L->h * (1 - 1e-12))
                        continue;
                    double w, dw;
                    rdsph_kernel_eval(L->kernel, L->dim, r, L->h, &w, &dw);
                    double dsum = D[i] + D[j];
                    double dij = dsum > 0 ? 2 * D[i] * D[j] / dsum : 0;
                    /* eq. (12) with V_i = V_j = V, kernel moment normalised */
                    acc += dij * 2 * L->V * L->V * (C[i] - C[j]) / r * dw / L->st.mu;
                }
        out[i] = acc / L->V;
    }
    rdsph_dirichlet_rates(s, sp, out);
    if (s->open_faces || s->nfix_interior[sp]) {
        double net = 0.0;
        for (size_t i = 0; i < L->np; i++)
            if (rdsph_lat_interior(L, i))
                net += out[i];
        s->inflow[sp] += net * dt * L->V;
    }
    int bad = bulk_update(s, sp, dt);
    rdsph_dirichlet_apply(s, sp, dt);
    if (bad)
        s->fail[0] = 1;
    s->ops[RDSPH_OP_BULK_DIFFUSION]++;
}

double rdsph_bulk_dt_limit(const rdsph_sim *s)
{
    /* largest eigenvalue of the lattice operator for uniform D: its symbol
     * 2 V D sum_k lap_k (1 - cos(q . e_k)), maximised over wave vectors */
    const rdsph_lattice *L = &s->L;
    const rdsph_stencil *st = &L->st;
    double dmax = 0;
    for (int sp = 0; sp < s->nsp; sp++)
        for (int p = 0; p < s->c->nph; p++)
            if (s->bulk[sp] && s->c->sp[sp].D[p] > dmax)
                dmax = s->c->sp[sp].D[p];
    if (dmax <= 0)
        return HUGE_VAL;
    const int M = 24, mz = L->dim == 3 ? M : 0;
    double best = 0;
    for (int a = 0; a <= M; a++)
        for (int b = 0; b <= M; b++)
            for (int cz = 0; cz <= mz; cz++) {
                double q[3] = {M_PI * a / M / L->dx, M_PI * b / M / L->dx,
                               M_PI * cz / (M ? M : 1) / L->dx};
                double sum = 0;
                for (int k = 0; k < st->n; k++)
                    sum += st->lap[k] *
                           (1 - cos(q[0] * st->e[k][0] + q[1] * st->e[k][1] + q[2] * st->e[k][2]));
                if (sum > best)
                    best = sum;
            }
    return 2.0 / (2 * L->V * dmax * best);
}
