/* validation_jumps.c — second order at a jump of the diffusivity inside one
 * soluble region: D = 0.1 | 0.03 across a plane, aligned with the lattice,
 * tilted by 30 degrees (2D) and oblique to all three axes (3D).  The
 * initial profile exp(-((s - 0.05) / 0.15)^2), s the signed distance from
 * the plane, stays a function of s; the reference is a 1D finite-volume
 * solve along s (60,000 cells, the jump on a face, Crank-Nicolson with
 * GSL's tridiagonal solver), compared in the box's interior, where the
 * faces' mirrors (which do not fit a tilted profile) have not reached.
 * The time step is small (safety 0.2) so that the error is the space
 * discretisation's; the orders are asserted (at least 1.8 over the finer
 * pair of levels, RMS, and 1.7 for the maximum; the 3D coarsest level is
 * not yet asymptotic: 1.72 there), and each level's RMS and maximum error
 * against limits at 3x the measured.  Before the segments' diffusivities
 * (bulk_jumps.c) and the cut cells by solubility (volumes.c) the tilted
 * jump converged at first order. */
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_vector.h>

#include "runcase.h"
#include "tap.h"

#define D1   0.1
#define D2   0.03
#define NREF 60000
#define LREF 3.0

/* the 1D reference at time T on cell centres s_k = -L + (k + 1/2) h */
static double *reference(double T, double width)
{
    const double h = 2 * LREF / NREF, dt = 1e-5;
    const int steps = (int)lround(T / dt);
    gsl_vector *di = gsl_vector_alloc(NREF), *up = gsl_vector_alloc(NREF - 1),
               *lo = gsl_vector_alloc(NREF - 1), *rhs = gsl_vector_alloc(NREF),
               *c = gsl_vector_alloc(NREF);
    double *f = malloc(sizeof(double) * NREF); /* face conductances / h^2 */
    for (int k = 0; k < NREF - 1; k++) {
        const double sa = -LREF + (k + 0.5) * h, sb = sa + h;
        const double da = sa < 0 ? D1 : D2, db = sb < 0 ? D1 : D2;
        f[k] = 2 * da * db / (da + db) / (h * h);
    }
    for (int k = 0; k < NREF; k++) {
        const double s = -LREF + (k + 0.5) * h, u = (s - 0.05) / width;
        gsl_vector_set(c, (size_t)k, exp(-u * u));
    }
    for (int k = 0; k < NREF; k++) { /* I - dt/2 A */
        const double a = (k > 0 ? f[k - 1] : 0) + (k < NREF - 1 ? f[k] : 0);
        gsl_vector_set(di, (size_t)k, 1 + 0.5 * dt * a);
        if (k < NREF - 1)
            gsl_vector_set(up, (size_t)k, -0.5 * dt * f[k]),
                gsl_vector_set(lo, (size_t)k, -0.5 * dt * f[k]);
    }
    for (int n = 0; n < steps; n++) {
        for (int k = 0; k < NREF; k++) { /* (I + dt/2 A) c */
            const double ck = gsl_vector_get(c, (size_t)k);
            double a = 0;
            if (k > 0)
                a += f[k - 1] * (gsl_vector_get(c, (size_t)k - 1) - ck);
            if (k < NREF - 1)
                a += f[k] * (gsl_vector_get(c, (size_t)k + 1) - ck);
            gsl_vector_set(rhs, (size_t)k, ck + 0.5 * dt * a);
        }
        gsl_linalg_solve_tridiag(di, up, lo, rhs, c);
    }
    double *out = malloc(sizeof(double) * NREF);
    for (int k = 0; k < NREF; k++)
        out[k] = gsl_vector_get(c, (size_t)k);
    gsl_vector_free(di), gsl_vector_free(up), gsl_vector_free(lo), gsl_vector_free(rhs);
    gsl_vector_free(c), free(f);
    return out;
}

/* the reference at s, each side from its own cells (the profile has a kink
 * at the jump): linear, extrapolated into the half cell before the face */
static double ref_at(const double *r, double s)
{
    const double h = 2 * LREF / NREF;
    long k = (long)floor((s + LREF) / h - 0.5); /* the cell centre at or below s */
    const long mid = NREF / 2;                  /* the first cell with s > 0 */
    if (s < 0 && k > mid - 2)
        k = mid - 2;
    if (s >= 0 && k < mid)
        k = mid;
    if (k < 0)
        k = 0;
    if (k > NREF - 2)
        k = NREF - 2;
    const double sk = -LREF + (k + 0.5) * h, w = (s - sk) / h;
    return r[k] * (1 - w) + r[k + 1] * w;
}

typedef struct scene {
    const char *what;
    int dim;
    double n[3];  /* the plane's unit normal (D2 on its side) */
    double lo[3]; /* the compared box */
    double hi[3];
    double T, width; /* the end, and the profile's width */
    double dx[3];
    double rms_limit[3], max_limit[3];
    double order0; /* the least order over the coarser pair of levels */
} scene;

static void run_scene(const scene *sc)
{
    double *r = reference(sc->T, sc->width);
    double rms[3], mx[3];
    for (int l = 0; l < 3; l++) {
        char text[2048], nrm[160], sexpr[200];
        const int three = sc->dim == 3;
        if (three) {
            snprintf(nrm, sizeof nrm, "[%.17g, %.17g, %.17g]", -sc->n[0], -sc->n[1], -sc->n[2]);
            snprintf(sexpr, sizeof sexpr,
                     "(x - 0.4) * %.17g + (y - 0.4) * %.17g + (z - 0.4) * %.17g", sc->n[0],
                     sc->n[1], sc->n[2]);
        } else {
            snprintf(nrm, sizeof nrm, "[%.17g, %.17g]", -sc->n[0], -sc->n[1]);
            snprintf(sexpr, sizeof sexpr, "(x - 2) * %.17g + (y - 1) * %.17g", sc->n[0], sc->n[1]);
        }
        snprintf(text, sizeof text,
                 "description: a jump of the diffusivity across a plane\n"
                 "dimension: %d\n"
                 "dx: %g\n"
                 "domain: {min: [0, 0%s], max: [%s]}\n"
                 "phases: [a, b]\n"
                 "geometry:\n"
                 "  - {shape: half-space, point: [%s], normal: %s, phase: b}\n"
                 "species:\n"
                 "  - name: A\n"
                 "    diffusivity: {a: %g, b: %g}\n"
                 "    initial: \"exp(-(((%s) - 0.05) / %g)^2)\"\n"
                 "time: {end: %g, safety: 0.2}\n"
                 "output: {file: jumps.h5}\n",
                 sc->dim, sc->dx[l], three ? ", 0" : "", three ? "0.8, 0.8, 0.8" : "4, 2",
                 three ? "0.4, 0.4, 0.4" : "2, 1", nrm, D1, D2, sexpr, sc->width, sc->T);
        rdsph_case c;
        rdsph_sim s;
        if (rc_load(&c, &s, "jumps.yaml", text, NULL, 0) || rc_advance(&s, sc->T)) {
            tap_ok(0, "%s, dx = %g: runs", sc->what, sc->dx[l]);
            free(r);
            return;
        }
        const rdsph_lattice *L = &s.sc.L;
        const double c0[3] = {three ? 0.4 : 2, three ? 0.4 : 1, three ? 0.4 : 0};
        double sum = 0, worst = 0;
        long cnt = 0;
        for (size_t i = 0; i < L->np; i++) {
            double x[3];
            if (rdsph_lat_pos(L, i, x))
                continue;
            int in = 1;
            for (int d = 0; d < sc->dim; d++)
                in &= x[d] > sc->lo[d] && x[d] < sc->hi[d];
            if (!in)
                continue;
            double sd = 0;
            for (int d = 0; d < sc->dim; d++)
                sd += (x[d] - c0[d]) * sc->n[d];
            const double e = s.st.C[0][i] - ref_at(r, sd);
            sum += e * e, worst = fmax(worst, fabs(e)), cnt++;
        }
        rms[l] = sqrt(sum / (double)cnt), mx[l] = worst;
        tap_ok(rms[l] <= sc->rms_limit[l] && mx[l] <= sc->max_limit[l],
               "%s, dx = %g: RMS error %.3e (limit %.1e), max %.3e (limit %.1e), %ld particles",
               sc->what, sc->dx[l], rms[l], sc->rms_limit[l], mx[l], sc->max_limit[l], cnt);
        rc_free(&c, &s);
    }
    for (int l = 1; l < 3; l++) {
        const double o = log(rms[l - 1] / rms[l]) / log(sc->dx[l - 1] / sc->dx[l]),
                     om = log(mx[l - 1] / mx[l]) / log(sc->dx[l - 1] / sc->dx[l]);
        const double need = l == 1 ? sc->order0 : 1.8;
        tap_ok(o >= need && om >= need - 0.1,
               "%s: order %.2f (RMS), %.2f (max) from dx = %g to %g (at least %.2g, %.2g)",
               sc->what, o, om, sc->dx[l - 1], sc->dx[l], need, need - 0.1);
    }
    free(r);
}

int main(void)
{
    tap_plan(3 * 5);
    const double c30 = 0.86602540378443865, s30 = 0.5;
    /* the normal oblique to all three axes: (2, 1.5, 1) / |.| */
    const double nn = sqrt(4 + 2.25 + 1);
    const scene sc[3] = {
        {"aligned jump (2D)",
         2,
         {1, 0, 0},
         {1.5, 0.8, 0},
         {2.5, 1.2, 0},
         0.05,
         0.15,
         {0.02, 0.01, 0.005},
         {2.3e-3, 5.7e-4, 1.5e-4},
         {8.0e-3, 2.1e-3, 5.2e-4},
         1.8},
        {"jump tilted by 30 degrees (2D)",
         2,
         {c30, s30, 0},
         {1.5, 0.8, 0},
         {2.5, 1.2, 0},
         0.05,
         0.15,
         {0.02, 0.01, 0.005},
         {2.0e-3, 5.1e-4, 1.3e-4},
         {8.1e-3, 1.9e-3, 4.8e-4},
         1.8},
        {"oblique jump (3D)",
         3,
         {2 / nn, 1.5 / nn, 1 / nn},
         {0.3, 0.3, 0.3},
         {0.5, 0.5, 0.5},
         0.005,
         0.15,
         {0.02, 0.01, 0.005},
         {3.9e-3, 1.2e-3, 3.1e-4},
         {1.5e-2, 4.7e-3, 1.3e-3},
         1.6}, /* (the coarsest level, 7 particles across the profile, is not yet asymptotic) */
    };
    for (int k = 0; k < 3; k++)
        run_scene(&sc[k]);
    return tap_done();
}
