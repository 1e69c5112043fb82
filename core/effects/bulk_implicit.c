/* bulk_implicit.c — bulk diffusion stepped implicitly (time.bulk:
 * implicit; RKL2 is bulk_rkl2.c): the two-stage, L-stable SDIRK2 of Alexander (1977) on the
 * step's own operator, eq. (12) with its walls, jumps, cut cells and
 * Dirichlet corrections (bulk_operator.c), so that dt is set by accuracy,
 * not by the explicit limit 0.52 h^2 / D.
 *
 * With M = diag(vol) and F(C) = M dC/dt (the rates at C times the
 * volumes), gamma = 1 - 1/sqrt(2), a step of h from C is
 *   (M / (gamma h) + A) d1 = F(C),                      Y1 = C + d1,
 *   (M / (gamma h) + A) d2 = F(C) + (1 - gamma) / gamma F(Y1), Y2 = C + d2,
 *   C' = C + h M^-1 ((1 - gamma) F(Y1) + gamma F(Y2)),
 * A = -M R0 the operator with the held values taken as zero (bulk_solve.h:
 * conjugate gradients with a multigrid preconditioner, to RTOL).  With the
 * stages solved exactly C' = Y2 (the scheme is stiffly accurate); taking
 * C' from the stages' rates instead makes the step conservative to
 * round-off whatever the solver's residual: every pair's flux enters both
 * ends with opposite signs, as in the explicit step.  Order 2 in dt; the
 * error of a stage's solve enters C' as h times its residual.
 *
 * What it does not keep: C >= 0 at any dt.  Its stability function
 * R(z) = (1 + (1 - 2 gamma) z) / (1 - gamma z)^2 is negative below
 * z = -2.41, so a sharp front undershoots at large dt; values in
 * [floor, 0) are round-off and set to zero (booked), below the floor the
 * step fails with the particle named, the run stopping with time.dt to
 * reduce.  One process (the solver's compact cells are the domain's);
 * refused on MPI ranks at set-up. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bulk_rates.h"
#include "bulk_solve.h"

#define GAMMA (1 - 0.70710678118654752440) /* 1 - 1 / sqrt(2) */
#define RTOL  1e-6 /* the stages' residual, relative to their right-hand sides */
#define MAXIT 500

typedef struct rdsph_bulk_imp {
    rdsph_bulk_solver S;
    unsigned char *held;             /* np: the particles held (ghosts included) */
    double h_mg;                     /* the step the preconditioner's shift is for */
    double *f0, *k1, *d1, *d2, *rhs; /* nc */
    double *rs;                      /* per lattice row: the step's inflow, clipped mass, count */
    long solves, iters;
    double worst; /* the largest residual a stage's solve ended at */
} rdsph_bulk_imp;

void rdsph_bulk_implicit_free(rdsph_bulk_imp *I)
{
    if (!I)
        return;
    rdsph_bulk_solver_free(&I->S);
    free(I->held), free(I->f0), free(I->k1), free(I->d1), free(I->d2), free(I->rhs);
    free(I->rs), free(I);
}

double rdsph_bulk_implicit_bytes(const rdsph_scene *sc)
{
    const double np = (double)sc->L.np, nc = (double)sc->L.nint;
    return rdsph_bulk_solver_bytes(np, nc) + np + 40 * nc;
}

static rdsph_bulk_imp *imp_new(const bulk *b)
{
    const rdsph_scene *sc = b->sc;
    const rdsph_lattice *L = &sc->L;
    rdsph_bulk_imp *I = calloc(1, sizeof *I);
    if (!I)
        return NULL;
    if (rdsph_bulk_solver_init(&I->S, sc, b)) {
        free(I);
        return NULL;
    }
    const size_t nc = I->S.nc;
    I->held = calloc(L->np, 1);
    I->f0 = malloc(sizeof(double) * nc), I->k1 = malloc(sizeof(double) * nc);
    I->d1 = malloc(sizeof(double) * nc), I->d2 = malloc(sizeof(double) * nc);
    I->rhs = malloc(sizeof(double) * nc);
    I->rs = malloc(sizeof(double) * 3 * (size_t)L->n[1] * (size_t)L->n[2]);
    if (!I->held || !I->f0 || !I->k1 || !I->d1 || !I->d2 || !I->rhs || !I->rs) {
        rdsph_bulk_implicit_free(I);
        return NULL;
    }
    for (size_t q = 0; q < sc->nfix[b->sp]; q++)
        I->held[sc->fix[b->sp][q]] = 1;
    for (size_t c = 0; c < nc; c++) {
        const long i = I->S.cell[c];
        I->S.u[c] = b->D[i] > 0 && !I->held[i];
    }
    return I;
}

/* out = F(C + d) over the solved cells (d NULL: F(C)) */
static void rates_at(rdsph_bulk_imp *I, const bulk *b, const double *C, const double *d,
                     double *out)
{
    rdsph_bulk_solver *S = &I->S;
    double *f = S->field;
#pragma omp parallel for schedule(static) if (S->nc >= RDSPH_OMP_GRAIN)
    for (size_t c = 0; c < S->nc; c++) {
        const long i = S->cell[c];
        f[i] = C[i] + (d && S->u[c] ? d[c] : 0.0);
    }
    rdsph_bulk_diffusion_rate(b, f, S->out, 0);
#pragma omp parallel for schedule(static) if (S->nc >= RDSPH_OMP_GRAIN)
    for (size_t c = 0; c < S->nc; c++)
        out[c] = S->u[c] ? rdsph_vol(S->vol, S->cell[c]) * S->out[S->cell[c]] : 0.0;
}

/* a stage's solve; -1 where it stopped far from RTOL (its residual in
 * *res) */
static int solve(rdsph_bulk_imp *I, double *x, const double *rhs, int guess, double *res)
{
    int it;
    rdsph_bulk_solver_cg(&I->S, x, rhs, guess, RTOL, MAXIT, 0, &it, res);
    I->solves++, I->iters += it;
    if (*res > I->worst)
        I->worst = *res;
    return *res > 100 * RTOL ? -1 : 0;
}

/* C' = C + h ((1 - gamma) k1 + gamma k2) / vol (k2 = F(Y2)): the bounds
 * checked (a value
 * in [floor, 0) is round-off, set to zero and booked; below the floor
 * the step fails, C as it was), the inflow booked by lattice row */
static int commit(rdsph_bulk_imp *I, bulk *b, rdsph_ctx *ctx, double h, const double *k2,
                  rdsph_err *err)
{
    const rdsph_lattice *L = &b->sc->L;
    const rdsph_bulk_solver *S = &I->S;
    const size_t nc = S->nc;
    const int sp = b->sp;
    double *C = ctx->state->C[sp];
    const double cmin = b->cmin, zlo = isfinite(cmin) ? cmin : 0.0;
    const long nx = L->n[0], nr = (long)(nc / (size_t)nx);
    double *rs = I->rs, bad = 0;
    long first = -1;
#pragma omp parallel for schedule(static) if (nc >= RDSPH_OMP_GRAIN)
    for (long r = 0; r < nr; r++) {
        double net = 0, cl = 0, n0 = 0;
        for (size_t c = (size_t)(r * nx); c < (size_t)((r + 1) * nx); c++) {
            if (!S->u[c])
                continue;
            const long i = S->cell[c];
            const double v = rdsph_vol(S->vol, i);
            const double u = C[i] + h * ((1 - GAMMA) * I->k1[c] + GAMMA * k2[c]) / v;
            const double z = u < 0 && u >= zlo ? u : 0.0;
            I->d1[c] = u - z;
            net += (u - C[i]) * v, cl += z * v, n0 += z != 0;
            if (!(u >= cmin)) {
#pragma omp critical(rdsph_bulk_implicit_bad)
                if (first < 0 || i < first)
                    first = i, bad = u;
            }
        }
        rs[3 * r] = net, rs[3 * r + 1] = cl, rs[3 * r + 2] = n0;
    }
    b->negative = first >= 0 && isfinite(bad), b->why = 0;
    if (first >= 0)
        return rdsph_err_numeric(err, RDSPH_ENUMERIC, sp, -1, first,
                                 isfinite(bad) ? "negative concentration (the bulk step "
                                                 "undershoots at this dt, in 64 parts too: "
                                                 "reduce time.dt)"
                                               : "non-finite concentration",
                                 "C = %g", bad);
    double net = 0, cl = 0, ncl = 0;
    for (long r = 0; r < nr; r++)
        net += rs[3 * r], cl += rs[3 * r + 1], ncl += rs[3 * r + 2];
#pragma omp parallel for schedule(static) if (nc >= RDSPH_OMP_GRAIN)
    for (size_t c = 0; c < nc; c++)
        if (S->u[c])
            C[S->cell[c]] = I->d1[c];
    if (b->book || b->ndir)
        rdsph_book(ctx->inflow, RDSPH_MAXSP, sp, net * L->V);
    rdsph_clip_book(ctx, sp, -cl * L->V, ncl);
    return 0;
}

int rdsph_bulk_implicit_step(void *state, rdsph_ctx *ctx, double h, rdsph_err *err)
{
    bulk *b = state;
    const rdsph_scene *sc = b->sc;
    const int sp = b->sp;
    if (!b->imp && !(b->imp = imp_new(b)))
        return rdsph_err_numeric(err, RDSPH_ENOMEM, sp, -1, -1, "out of memory", "%s", "");
    rdsph_bulk_imp *I = b->imp;
    rdsph_bulk_solver *S = &I->S;
    const size_t nc = S->nc;
    S->sigma = 1 / (GAMMA * h);
    /* the preconditioner's shift is the step's: rebuilt when it changes (a
     * step shortened to land on an output, one taken in parts), so that
     * nothing depends on the steps before and a restart continues bit for
     * bit */
    if (h != I->h_mg) {
        if (rdsph_bulk_solver_precond(S, sc, sp, I->held, S->sigma))
            return rdsph_err_numeric(err, RDSPH_ENOMEM, sp, -1, -1, "out of memory", "%s", "");
        I->h_mg = h;
    }
    double *C = ctx->state->C[sp];
    /* stage 1 from 0, stage 2 from stage 1's increment: nothing carried
     * from step to step, so a restart continues bit for bit (the last
     * step's increments as guesses took a third fewer iterations) */
    double res = 0;
    rates_at(I, b, C, NULL, I->f0);
    int bad = solve(I, I->d1, I->f0, 0, &res);
    rates_at(I, b, C, I->d1, I->k1);
    const double a = (1 - GAMMA) / GAMMA;
#pragma omp parallel for schedule(static) if (nc >= RDSPH_OMP_GRAIN)
    for (size_t c = 0; c < nc; c++)
        I->rhs[c] = I->f0[c] + a * I->k1[c], I->d2[c] = I->d1[c];
    if (!bad)
        bad = solve(I, I->d2, I->rhs, 1, &res);
    if (bad) { /* C as it was: not a dip below the floor, so not taken in parts */
        b->negative = 0;
        return rdsph_err_numeric(err, RDSPH_ENUMERIC, sp, -1, -1,
                                 "the implicit bulk step's solve did not converge",
                                 "residual %.3g of its right-hand side after %d iterations, "
                                 "not %.0e (reduce time.dt)",
                                 res, MAXIT, RTOL);
    }
    rates_at(I, b, C, I->d2, I->rhs); /* F(Y2) */
    return commit(I, b, ctx, h, I->rhs, err);
}

void rdsph_bulk_implicit_describe(const bulk *b, char *buf, size_t len)
{
    const rdsph_bulk_imp *I = b->imp;
    if (b->implicit == RDSPH_BULK_RKL2) {
        rdsph_bulk_rkl2_describe(b, buf, len);
        return;
    }
    if (!I || !I->solves)
        snprintf(buf, len,
                 "; implicit, SDIRK2 (L-stable, order 2), conjugate gradients with a "
                 "multigrid preconditioner to %.0e",
                 RTOL);
    else
        snprintf(buf, len,
                 "; implicit, SDIRK2: %ld solves, %.1f CG iterations each, residuals to %.1e",
                 I->solves, (double)I->iters / (double)I->solves, I->worst);
}

double rdsph_bulk_implicit_iterations(const bulk *b)
{
    const rdsph_bulk_imp *I = b->imp;
    return I && I->solves ? (double)I->iters / (double)I->solves : 16.0;
}

/* the cost model's key: the scheme, where it is not forward Euler; and
 * the sweeps a step takes (RKL2's stages and its first rate; SDIRK2's
 * conjugate-gradient iterations, about 5 sweeps each, 16 a stage until
 * measured, and its three rates) */
const char *rdsph_bulk_variant(const void *state, const rdsph_scene *sc, int target)
{
    (void)target;
    const int how = ((const bulk *)state)->implicit;
    if (how == RDSPH_BULK_RKL2 && sc->exchange_scheme == RDSPH_EXCHANGE_COUPLED)
        return "rkl2-coupled"; /* its stages take the exchanges too */
    return how == RDSPH_BULK_RKL2 ? "rkl2" : how == RDSPH_BULK_SDIRK2 ? "implicit" : NULL;
}

double rdsph_bulk_work(const void *state, double dt)
{
    const bulk *b = state;
    if (b->implicit == RDSPH_BULK_RKL2) { /* (dt: auto: a sub-step a step, and its error's
                                             rate; the start's shorter ones are not known) */
        const int s = rdsph_bulk_rkl2_stages(b, dt);
        return (s < 0 ? 4000 : s) + 1 + b->sc->c->dt_auto; /* (-1: beyond 4000) */
    }
    if (b->implicit == RDSPH_BULK_SDIRK2)
        return 3 + 2 * 5 * rdsph_bulk_implicit_iterations(b);
    return 1;
}

double rdsph_bulk_work_done(const void *state)
{
    const bulk *b = state; /* each (sub-)step's rate at its start, its stages, and
                              under dt: auto the error estimate's rate at its end */
    if (b->implicit != RDSPH_BULK_RKL2)
        return NAN;
    return (double)(b->rk_stages + b->rk_steps + b->rk_sub + b->rk_rejected);
}

/* Whether an exchange of species sp runs in its stages (time.exchange:
 * coupled): it then reads and writes the surface masses (over the areas
 * its exchanges hold) */
static int bulk_couples(const rdsph_scene *sc, int sp)
{
    const rdsph_case *c = sc->c;
    if (c->exchange_scheme != RDSPH_EXCHANGE_COUPLED)
        return 0;
    for (int k = 0; k < c->nif; k++)
        for (int a = 0; a < c->ifc[k].plugin->model.nslots; a++)
            if (c->ifc[k].slot_species[a] == sp)
                return 1;
    return 0;
}

unsigned rdsph_bulk_reads(const rdsph_scene *sc, int sp)
{
    return RDSPH_F_C | RDSPH_F_CFRAME | (bulk_couples(sc, sp) ? RDSPH_F_M : 0u);
}

unsigned rdsph_bulk_writes(const rdsph_scene *sc, int sp)
{
    return RDSPH_F_C | (bulk_couples(sc, sp) ? RDSPH_F_M : 0u);
}
