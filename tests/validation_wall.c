/* validation_wall.c — a planar Robin wall at an arbitrary offset from the
 * lattice, at steady state, against the exact linear solution: slab
 * a < x < a + 1, C = 1 held beyond x = a + 1, D dC/dx = K (C - Ceq) at x = a,
 * so C = C_w + (1 - C_w)(x - a), C_w = (D + K Ceq)/(D + K).  Reading the
 * concentration at the wall (band_wall.c), the field beyond the band's own
 * deviation (which decays by ~25 a layer: x > a + 10 dx) is exact to
 * round-off wherever the wall cuts the lattice (the cut cell on either side,
 * or on a cell face): the wall flux is exact.  The band's total area is
 * exact too; each
 * band particle's own C (time.exchange_reads: particle) is off by O(dx)
 * (the check that the test can fail).  TAP output. */
#include "runcase.h"
#include "tap.h"

static const double K = 3, Ceq = 0.2, D = 0.05, dx = 0.025;

/* worst far-field error at steady state and the band's area per unit length */
static int run(double a, const char *reads, double *far, double *area)
{
    char text[2048];
    const int n = (int)lround((a + 1 + 4 * dx) / dx);
    snprintf(text, sizeof text,
             "dimension: 2\ndx: %g\ndomain: {min: [0, 0], max: [%.17g, %.17g]}\n"
             "phases: [gas, solid]\n"
             "geometry: [{shape: box, min: [-1, -1], max: [%.17g, 10], phase: solid}]\n"
             "species: [{name: A, diffusivity: {gas: %g}, initial: 0.0}]\n"
             "interfaces: [{name: wall, phases: [gas, solid], model: robin, slots: {species: A}, "
             "parameters: {K: %g, Ceq: %g}}]\n"
             "reservoirs: [{name: outer, region: {shape: box, min: [%.17g, -1], max: [100, 100]}, "
             "values: {A: 1.0}}]\n"
             "time: {end: 600, exchange_reads: %s}\n",
             dx, n * dx, 6 * dx, a, D, K, Ceq, a + 1, reads);
    rdsph_case c;
    rdsph_sim s;
    if (rc_load(&c, &s, "wall.yaml", text, NULL, 0) || rc_advance(&s, 600))
        return -1;
    const double Cw = (D + K * Ceq) / (D + K);
    *far = 0;
    for (size_t i = 0; i < s.sc.L.np; i++) {
        double x[3];
        if (rdsph_lat_pos(&s.sc.L, i, x) || s.sc.L.phase[i] != 0 || x[0] < a + 10 * dx ||
            x[0] > a + 1)
            continue;
        *far = fmax(*far, fabs(s.st.C[0][i] - (Cw + (1 - Cw) * (x[0] - a))));
    }
    *area = 0;
    for (size_t e = 0; e < s.sc.band[0]->nbi; e++)
        *area += s.sc.band[0]->A[e];
    *area /= 6 * dx;
    rc_free(&c, &s);
    return 0;
}

int main(void)
{
    /* the wall on a cell face, in a fluid cell, in a solid cell, near a centre */
    const double offsets[] = {0.3, 0.3062, 0.3137, 0.32};
    tap_plan(9);
    for (int k = 0; k < 4; k++) {
        double far, area;
        int ok = run(offsets[k], "wall", &far, &area) == 0;
        /* measured 4e-13 to 3.6e-12 (the steady state to t = 600) */
        tap_ok(ok && far <= 1e-11,
               "wall at x = %g: the far field is exact, worst |C - C_exact| %.2e (limit 1e-11)",
               offsets[k], far);
        /* measured 1 - 2e-16; it was 0.981 with the cut cell on the solid side */
        tap_ok(ok && fabs(area - 1) <= 1e-15,
               "wall at x = %g: band area per unit length 1 %+.1e (limit 1e-15)", offsets[k],
               area - 1);
    }
    double far, area;
    int ok = run(0.3137, "particle", &far, &area) == 0;
    /* measured 1.7e-2 */
    tap_ok(ok && far >= 5e-4,
           "the band particles' own C (the paper's reading) leaves the far field %.2e off", far);
    return tap_done();
}
