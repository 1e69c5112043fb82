/* validation_symmetry.c — symmetry faces are exact mirrors: a half,
 * quarter or octant of a symmetric scene, cut by symmetry planes, gives
 * the full domain's answer on the particles they share (C, Gamma, band
 * areas) to 1e-10, in 2D (the Robin annulus; surface diffusion of a cos 2θ
 * mode on a circle) and 3D (a Robin sphere in a box); with weighted walls
 * (a bare disc and sphere, the Robin annulus and sphere) to the weights'
 * solve's tolerance, 4e-9.  TAP output. */
#include "runcase.h"
#include "tap.h"

/* Interior particle at position x of level s, or -1. */
static long at(const rdsph_sim *s, const double *x)
{
    const rdsph_lattice *L = &s->sc.L;
    int I[3] = {0, 0, 0};
    for (int a = 0; a < L->dim; a++) {
        const double u = (x[a] - L->lo[a]) / L->dx - 0.5;
        I[a] = (int)lround(u);
        if (fabs(u - I[a]) > 1e-6 || I[a] < 0 || I[a] >= L->n[a])
            return -1;
    }
    return (long)rdsph_lat_index(L, I[0] + L->g[0], I[1] + L->g[1],
                                 L->dim == 3 ? I[2] + L->g[2] : 0);
}

/* Area and area-weighted Gamma of species 0 at lattice particle i. */
static void surf(const rdsph_sim *s, long i, double *A, double *G, double *n)
{
    *A = *G = n[0] = n[1] = n[2] = 0;
    for (int k = 0; k < s->c->nif; k++) {
        const rdsph_band *b = s->sc.band[k];
        const int e = b ? b->map[i] : -1;
        if (e >= 0)
            *A += b->A[e], *G += b->A[e] * s->st.G[k][0][e];
        for (int d = 0; e >= 0 && b->nrm && d < 3; d++)
            n[d] = b->nrm[3 * e + d];
    }
}

/* Largest differences between the part and the full run on the part's
 * particles: C, band area, Gamma*A. */
static int compare(const char *what, const char *name, const char *text, const char *const *full,
                   int nfull, const char *const *part, int npart, double t, double tol)
{
    rdsph_case cf, cp;
    rdsph_sim sf, sp;
    if (rc_load(&cf, &sf, name, text, full, nfull) || rc_load(&cp, &sp, name, text, part, npart))
        return tap_ok(0, "%s: cases load", what);
    int ok = rc_advance(&sf, t) == 0 && rc_advance(&sp, t) == 0;
    double dC = 0, dA = 0, dG = 0, dN = 0, Asum = 0;
    size_t shared = 0, band = 0;
    const rdsph_lattice *L = &sp.sc.L;
    for (size_t i = 0; ok && i < L->np; i++) {
        if (!rdsph_lat_interior(L, i))
            continue;
        double x[3];
        rdsph_lat_pos(L, i, x);
        const long j = at(&sf, x);
        if (j < 0) {
            ok = 0;
            break;
        }
        shared++;
        dC = fmax(dC, fabs(sp.st.C[0][i] - sf.st.C[0][j]));
        double Ap, Gp, Af, Gf, np[3], nf[3];
        surf(&sp, (long)i, &Ap, &Gp, np);
        surf(&sf, j, &Af, &Gf, nf);
        for (int d = 0; d < 3; d++)
            dN = fmax(dN, fabs(np[d] - nf[d]));
        band += Ap > 0;
        Asum += Ap;
        dA = fmax(dA, fabs(Ap - Af));
        dG = fmax(dG, fabs(Gp - Gf));
    }
    printf("# %s: %zu shared particles (%zu on the band, area %.6g); max |dC| %.3g, |dA| %.3g, "
           "|d(G A)| %.3g, |d normal| %.3g\n",
           what, shared, band, Asum, dC, dA, dG, dN);
    const int bare = cp.nif == 0; /* no interface: no band to compare */
    rc_free(&cf, &sf);
    rc_free(&cp, &sp);
    return tap_ok(ok && shared > 0 && (band > 0 || bare) && dC <= tol && dA <= tol && dG <= tol &&
                      dN <= tol,
                  "%s equals the full domain to %g (C %.2g, area %.2g, Gamma %.2g, normals %.2g)",
                  what, tol, dC, dA, dG, dN);
}

static const char sphere[] =
    "description: a Robin sphere in a box\n"
    "dimension: 3\n"
    "dx: 0.1\n"
    "domain: {min: [-1, -1, -1], max: [1, 1, 1]}\n"
    "phases: [gas, solid]\n"
    "geometry:\n"
    "  - {shape: sphere, center: [0, 0, 0], radius: 0.45, phase: solid}\n"
    "species:\n"
    "  - {name: A, diffusivity: {gas: 1.0}, initial: 0, surface_diffusivity: 0.05}\n"
    "interfaces:\n"
    "  - {name: w, phases: [gas, solid], model: robin, slots: {species: A},\n"
    "     parameters: {K: 1, Ceq: 0.5}}\n"
    "reservoirs:\n"
    "  - {name: far, region: {shape: sphere, center: [0, 0, 0], radius: 0.9, invert: true},\n"
    "     values: {A: 1}}\n"
    "time: {end: 0.1, surface_diffusion: tangential}\n";

static const char mode2[] =
    "description: a cos 2 theta mode on a circle\n"
    "dimension: 2\n"
    "dx: 0.05\n"
    "domain: {min: [-1.5, -1.5], max: [1.5, 1.5]}\n"
    "phases: [out, in]\n"
    "geometry:\n"
    "  - {shape: disk, center: [0, 0], radius: 1.0, phase: in}\n"
    "species:\n"
    "  - {name: A, diffusivity: {out: 0, in: 0}, initial: 0, surface_diffusivity: 0.1,\n"
    "     initial_surface: \"1 + 0.5*cos(2*theta)\"}\n"
    "interfaces:\n"
    "  - {name: c, phases: [out, in], model: noflux, slots: {species: A}}\n"
    "time: {end: 1}\n";

/* bare no-flux walls (no interface): the pairs beside them are weighted
 * (bulk_curved.c), mirror images taking part as the pairs they stand for */
static const char bare2[] =
    "dimension: 2\ndx: 0.05\ndomain: {min: [-1.5, -1.5], max: [1.5, 1.5], walls: weighted}\n"
    "phases: [gas, solid]\n"
    "geometry: [{shape: disk, center: [0, 0], radius: 0.61, phase: solid}]\n"
    "species: [{name: A, diffusivity: {gas: 1}, initial: \"exp(-x*x) * (1 + 0.3*y*y)\"}]\n"
    "time: {end: 0.2}\n";
static const char bare3[] =
    "dimension: 3\ndx: 0.1\ndomain: {min: [-1.2, -1.2, -1.2], max: [1.2, 1.2, 1.2], walls: "
    "weighted}\n"
    "phases: [gas, solid]\n"
    "geometry: [{shape: sphere, center: [0, 0, 0], radius: 0.57, phase: solid}]\n"
    "species: [{name: A, diffusivity: {gas: 1}, initial: \"exp(-x*x) * (1 + 0.3*y*y + "
    "0.2*z*z)\"}]\n"
    "time: {end: 0.1}\n";

int main(void)
{
    const double tol = 1e-10;
    tap_plan(8);
    const char *quarter[] = {"domain.min=[0, 0]"}, *half[] = {"domain.min=[-2.25, 0]"};
    compare("the quarter Robin annulus", "annulus-robin.yaml", NULL, NULL, 0, quarter, 1, 0.5, tol);
    compare("the half Robin annulus", "annulus-robin.yaml", NULL, NULL, 0, half, 1, 0.5, tol);
    /* surface diffusion alone: dt from the operator's spectral radius,
     * which a quarter (only the modes symmetric about its planes) has
     * smaller; the same dt gives the same answer */
    const char *m0[] = {"time.dt=0.002"}, *mq[] = {"time.dt=0.002", "domain.min=[0, 0]"};
    compare("a quarter circle of surface diffusion", "mode2.yaml", mode2, m0, 1, mq, 2, 1.0, tol);
    const char *so[] = {"domain.min=[0, 0, 0]"};
    compare("the Robin sphere's octant", "sphere.yaml", sphere, NULL, 0, so, 1, 0.1, tol);
    /* weighted walls: their factors solve the whole domain's conditions
     * (mirror images as the pairs they stand for), to the solve's
     * tolerance (bulk_curved.c: 1000 iterations a round; measured 1.1e-14,
     * 8e-11, 1.3e-9 and 6.9e-10 below, 1e-12 with ten times more) */
    const double wtol = 4e-9;
    compare("the quarter of a disc's bare no-flux wall", "bare2.yaml", bare2, NULL, 0, quarter, 1,
            0.2, wtol);
    compare("the octant of a sphere's bare no-flux wall", "bare3.yaml", bare3, NULL, 0, so, 1, 0.1,
            wtol);
    /* walls with an interface weighted too (bulk_sharp.c): the mixed
     * moments and the sinks that follow the factors */
    const char *wf[] = {"domain.walls=weighted"},
               *wq[] = {"domain.walls=weighted", "domain.min=[0, 0]"},
               *wo[] = {"domain.walls=weighted", "domain.min=[0, 0, 0]"};
    compare("the quarter Robin annulus, its walls weighted", "annulus-robin.yaml", NULL, wf, 1, wq,
            2, 0.5, wtol);
    compare("the Robin sphere's octant, its walls weighted", "sphere.yaml", sphere, wf, 1, wo, 2,
            0.1, wtol);

    return tap_done();
}
