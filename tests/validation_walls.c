/* validation_walls.c — no flux through solid, whatever its thickness: a
 * solid plate one, two or three particles thick sealing half of a box,
 * flat and at 45 degrees, in 2D and 3D, and a generated porous structure
 * with sealed pores.  The species starts at 1 in a region and 0 elsewhere;
 * after the run every face-connected region of the pores keeps its mass to
 * round-off and one that started empty is exactly empty, with the fast
 * path and its naive twin.  Before the pairs were cut by the
 * geometry (bulk_walls.c) a one-particle plate let 7 % through. */
#include <unistd.h>

#include "runcase.h"
#include "tap.h"

/* the face-connected components of the fluid (phase 0): a label per
 * particle (0: not fluid), their count in *nc */
static int *components(const rdsph_lattice *L, int *nc)
{
    int *lab = calloc(L->np, sizeof(int));
    size_t *q = malloc(sizeof(size_t) * L->np);
    const long st[6] = {
        1, -1, L->N[0], -(long)L->N[0], (long)L->N[0] * L->N[1], -(long)L->N[0] * L->N[1]};
    *nc = 0;
    for (size_t s0 = 0; s0 < L->np; s0++) {
        if (lab[s0] || !rdsph_lat_interior(L, s0) || L->phase[s0] != 0)
            continue;
        size_t h = 0, t = 0;
        lab[s0] = ++*nc, q[t++] = s0;
        while (h < t) {
            const size_t i = q[h++];
            for (int k = 0; k < 2 * L->dim; k++) {
                const size_t j = (size_t)((long)i + st[k]);
                if (!lab[j] && rdsph_lat_interior(L, j) && L->phase[j] == 0)
                    lab[j] = *nc, q[t++] = j;
            }
        }
    }
    free(q);
    return lab;
}

/* each component's mass of species 0 (m[0..nc]), the bulk's and, with an
 * interface, the surface mass of its band particles (they lie in the gas) */
static void masses(const rdsph_sim *s, const int *lab, int nc, double *m)
{
    for (int k = 0; k <= nc; k++)
        m[k] = 0;
    for (size_t i = 0; i < s->sc.L.np; i++)
        if (lab[i])
            m[lab[i]] += s->st.C[0][i] * s->sc.L.V * rdsph_vol(s->sc.vol[0], (long)i);
    for (int k = 0; k < s->sc.c->nif; k++) {
        const rdsph_band *b = s->sc.band[k];
        for (size_t e = 0; e < b->nbi; e++)
            if (lab[b->idx[e]])
                m[lab[b->idx[e]]] += s->st.m[k][0][e];
    }
}

/* one scene: the geometry and the initial values given; every
 * face-connected component of the pores keeps its mass, an empty one stays
 * exactly empty */
static void scene(const char *what, int dim, const char *geometry, const char *region, int naive,
                  int surface)
{
    char text[3000];
    snprintf(text, sizeof text,
             "description: %s\n"
             "dimension: %d\n"
             "dx: 0.125\n"
             "domain: {min: [0, 0%s], max: [4, 2%s]}\n"
             "phases: [gas, solid]\n"
             "geometry:\n%s"
             "species:\n"
             "  - name: A\n"
             "    diffusivity: {gas: 1.0}\n"
             "    initial: {gas: 0, regions: [{region: %s, value: 1}]}\n"
             "%s"
             "time: {end: 0.5}\n"
             "output: {file: walls.h5}\n",
             what, dim, dim == 3 ? ", 0" : "", dim == 3 ? ", 1" : "", geometry, region,
             surface ? "    surface_diffusivity: 0.5\n"
                       "interfaces:\n"
                       "  - {name: wall, phases: [gas, solid], model: langmuir, slots: {species: "
                       "A}, parameters: {k1: 2.0, k2: 0.5, Gmax: 1.0}}\n"
                     : "");
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load_flags(&c, &s, "walls.yaml", text, NULL, 0, naive ? RDSPH_SIM_NAIVE : 0) ==
                    0,
                "%s: loads", what))
        return;
    int nc = 0;
    int *lab = components(&s.sc.L, &nc);
    double *m0 = malloc(sizeof(double) * (size_t)(nc + 1)),
           *m1 = malloc(sizeof(double) * (size_t)(nc + 1));
    masses(&s, lab, nc, m0);
    const size_t np = s.sc.L.np;
    double *c0 = malloc(sizeof(double) * np);
    if (c0)
        memcpy(c0, s.st.C[0], sizeof(double) * np);
    long cut = 0, bcut = 0;
    for (int e = 0; e < s.plan.n; e++) {
        char d[256] = "";
        if (s.plan.e[e].type == &rdsph_bulk_diffusion_type) {
            s.plan.e[e].type->describe(s.plan.e[e].state, &s.sc, d, sizeof d);
            const char *p = strstr(d, "Dirichlet corrections, ");
            cut = p ? atol(p + strlen("Dirichlet corrections, ")) : -1;
        }
    }
    if (surface)
        bcut = s.sc.band[0]->npaircut;
    const int ok = rc_advance(&s, 0.5) == 0;
    masses(&s, lab, nc, m1);
    int empty = 0, leak = 0, moved = 0;
    double worst = 0, total = 0;
    for (int k = 1; k <= nc; k++) {
        total += m0[k];
        if (m0[k] == 0)
            empty++, leak |= m1[k] != 0;
        else
            worst = fmax(worst, fabs(m1[k] - m0[k]));
    }
    for (size_t i = 0; c0 && i < np && !moved; i++) /* the run did something */
        moved = s.st.C[0][i] != c0[i];
    free(c0);
    char how[64];
    snprintf(how, sizeof how, "%s%s", naive ? " (naive twin)" : "",
             surface ? " (adsorbing walls, surface diffusion)" : "");
    tap_ok(ok && empty > 0 && !leak && moved,
           "%s%s: %d pore region%s, %d of them empty at the start and exactly empty at t = 0.5 "
           "(%s pairs cut in the plan: %ld, band pairs cut: %ld)",
           what, how, nc, nc == 1 ? "" : "s", empty, naive ? "fast path's" : "the", cut, bcut);
    tap_ok(ok && worst <= 1e-13 * total, "%s%s: each region's mass kept to %.1e", what, how,
           worst / total);
    free(lab), free(m0), free(m1);
    rc_free(&c, &s);
}

/* the band's area of a plate or channel against its faces' exact area:
 * |A / exact - 1| <= tol */
static const char *const solid_wall =
    "phases: [gas, solid]\n"
    "species:\n"
    "  - {name: A, diffusivity: {gas: 1.0}, initial: 1.0}\n"
    "interfaces:\n"
    "  - {name: wall, phases: [gas, solid], model: langmuir, slots: {species: A}, "
    "parameters: {k1: 2.0, k2: 0.5, Gmax: 1.0}}\n";

static double area_of(const char *what, int dim, const char *geometry, const char *phases)
{
    char text[2400];
    snprintf(text, sizeof text,
             "description: '%s'\n"
             "dimension: %d\n"
             "dx: 0.125\n"
             "domain: {min: [0, 0%s], max: [4, 2%s]}\n"
             "geometry:\n%s%s"
             "time: {end: 0.01}\n"
             "output: {file: walls.h5}\n",
             what, dim, dim == 3 ? ", 0" : "", dim == 3 ? ", 1" : "", geometry, phases);
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load_flags(&c, &s, "walls.yaml", text, NULL, 0, 0) == 0, "%s: loads", what))
        return NAN;
    double a = 0;
    for (size_t e = 0; e < s.sc.band[0]->nbi; e++)
        a += s.sc.band[0]->A[e];
    rc_free(&c, &s);
    return a;
}

static void area_scene_in(const char *what, int dim, const char *geometry, const char *phases,
                          double exact, double tol)
{
    const double a = area_of(what, dim, geometry, phases);
    if (isnan(a))
        return;
    tap_ok(fabs(a / exact - 1) <= tol, "%s: band area %.5f, exact %.5f (%+.2f %%, limit %.2g %%)",
           what, a, exact, 100 * (a / exact - 1), 100 * tol);
}

static void area_scene(const char *what, int dim, const char *geometry, double exact, double tol)
{
    area_scene_in(what, dim, geometry, solid_wall, exact, tol);
}

/* a 2D voxel image (32 x 16 over [0,4] x [0,2]) of a 45-degree plate t
 * voxels thick along x: the voxels with 0 <= x - y - 8 < t */
static void diagonal_image(const char *path, int t)
{
    unsigned char im[16][32];
    for (int y = 0; y < 16; y++)
        for (int x = 0; x < 32; x++)
            im[y][x] = x - y - 8 >= 0 && x - y - 8 < t;
    FILE *f = fopen(path, "wb");
    if (f)
        fwrite(im, 1, sizeof im, f), fclose(f);
}

/* ---- the flux along lattice-aligned walls (bulk_parallel.c) ----
 * Fluid and solid slabs nf particles thick along x in the box [0, 2] x
 * [0, 1] (x [0, 0.5]), symmetry on every face: the mode 1 + cos(pi x / 2)
 * decays at D (pi / 2)^2 with the slabs as without them (the layered
 * medium's D_eff is exactly eps D).  The decay rate over t in [0.2, 0.4]
 * without the slabs over the rate with them on the same lattice (which
 * cancels the stencil's own error) is the tortuosity factor the walls'
 * discretisation adds: exactly 1.  Returns it. */
static double mode_rate(int dim, int nf, int slabs, int naive)
{
    const double dx = dim == 3 ? 1.0 / 16 : 1.0 / 32, H = 2 * nf * dx;
    char geo[4096] = "", *w = geo;
    if (slabs) {
        w += sprintf(w, "geometry:\n");
        for (double y0 = 0; y0 < 1 - 1e-9; y0 += H)
            w += sprintf(w,
                         dim == 3 ? "  - {shape: box, min: [-1, %.17g, -1], max: [3, %.17g, 2], "
                                    "phase: solid}\n"
                                  : "  - {shape: box, min: [-1, %.17g], max: [3, %.17g], "
                                    "phase: solid}\n",
                         y0, y0 + H / 2);
    }
    char text[8192];
    snprintf(text, sizeof text,
             "dimension: %d\ndx: %.17g\ndomain: {min: [%s], max: [%s], boundaries: {x-: symmetry, "
             "x+: symmetry, y-: symmetry, y+: symmetry%s}}\nphases: [gas, solid]\n%s"
             "species: [{name: A, diffusivity: {gas: 1.0}, initial: \"1 + cos(pi*x/2)\"}]\n"
             "time: {end: 0.4, dt: %.17g}\n",
             dim, dx, dim == 3 ? "0, 0, 0" : "0, 0", dim == 3 ? "2, 1, 0.5" : "2, 1",
             dim == 3 ? ", z-: symmetry, z+: symmetry" : "", geo, 0.1 * dx * dx);
    rdsph_case c;
    rdsph_sim s;
    if (rc_load_flags(&c, &s, "layers.yaml", text, NULL, 0, naive ? RDSPH_SIM_NAIVE : 0))
        return NAN;
    double amp[2] = {0, 0};
    for (int q = 0; q < 2; q++) {
        if (rc_advance(&s, 0.2 * (q + 1))) {
            rc_free(&c, &s);
            return NAN;
        }
        const rdsph_lattice *L = &s.sc.L;
        double num = 0, den = 0;
        for (size_t i = 0; i < L->np; i++) {
            double x[3];
            if (rdsph_lat_pos(L, i, x) || L->phase[i] != 0)
                continue;
            const double wt = cos(M_PI * x[0] / 2);
            num += s.st.C[0][i] * wt, den += wt * wt;
        }
        amp[q] = num / den;
    }
    rc_free(&c, &s);
    return log(amp[0] / amp[1]) / 0.2;
}

static void layered(void)
{
    static const int widths[4] = {1, 2, 4, 8};
    for (int dim = 2; dim <= 3; dim++)
        for (int q = 0; q < 4; q++)
            for (int naive = 0; naive < 2 && (naive == 0 || (dim == 2 && q == 1)); naive++) {
                const double tau =
                    mode_rate(dim, widths[q], 0, naive) / mode_rate(dim, widths[q], 1, naive);
                /* measured: 1 + 1.0e-5, 5e-6, 2e-6, 1e-6 (2D), 3.7e-5, 1.9e-5, 8e-6,
                 * 3e-6 (3D); before the factor 1.75, 1.27, 1.11, 1.045 (2D); the
                 * limits 3 x these */
                static const double lim[2][4] = {{3e-5, 1.5e-5, 6e-6, 3e-6},
                                                 {1.1e-4, 6e-5, 2.4e-5, 8e-6}};
                tap_ok(fabs(tau - 1) <= lim[dim - 2][q],
                       "layers %d particles thick (%dD%s): tortuosity factor 1 %+.2e (exact 1, "
                       "limit %.1e: 3 x the measured)",
                       widths[q], dim, naive ? ", naive twin" : "", tau - 1, lim[dim - 2][q]);
            }
}

int main(void)
{
    tap_plan(3 * 3 * 9 + 4 * 3 + 3 * 5 * 2 + 3 + 9);
    layered();
    /* the band's area on both faces of a thin plate (eq. (7) with the
     * stencil split by the geometry, band_split.c): before, a plate one
     * particle thick carried 46 % of it, two 92 %, three 96 %; a 45-degree
     * voxel plate 35 %, 71 %, 83 %; a channel one particle wide 0 */
    static const double flat[3] = {0.08, 1e-9, 1e-9}; /* limits: 2-3x the measured */
    static const double diag[3] = {0.10, 0.08, 0.06};
    static const double film[3] = {0.08, 1e-9, 1e-9};
    for (int t = 0; t < 3; t++) {
        char g[400], what[128], path[64];
        const double x0 = 1.9375 - 0.06, x1 = 1.9375 + 0.125 * t + 0.06;
        snprintf(g, sizeof g, "  - {shape: box, min: [%g, -1], max: [%g, 3], phase: solid}\n", x0,
                 x1);
        snprintf(what, sizeof what, "area: flat plate %d particle%s thick (2D)", t + 1,
                 t ? "s" : "");
        area_scene(what, 2, g, 4.0, flat[t]);
        snprintf(g, sizeof g,
                 "  - {shape: box, min: [%g, -1, -1], max: [%g, 3, 2], phase: solid}\n", x0, x1);
        snprintf(what, sizeof what, "area: flat plate %d particle%s thick (3D)", t + 1,
                 t ? "s" : "");
        area_scene(what, 3, g, 4.0, flat[t]);
        snprintf(g, sizeof g,
                 "  - {shape: box, min: [-1, -1], max: [5, 3], phase: solid}\n"
                 "  - {shape: box, min: [%g, -1], max: [%g, 3], phase: gas}\n",
                 x0, x1);
        snprintf(what, sizeof what, "area: channel %d particle%s wide (2D)", t + 1, t ? "s" : "");
        area_scene(what, 2, g, 4.0, flat[t]);
        /* the image in a scratch directory, not wherever the test runs */
        char dir[] = "/tmp/rdsph-walls.XXXXXX";
        const int have_dir = mkdtemp(dir) != NULL;
        snprintf(path, sizeof path, "%s/walls-diagonal-%d.raw", have_dir ? dir : ".", t + 1);
        diagonal_image(path, t + 1);
        snprintf(g, sizeof g,
                 "  - {shape: image, file: %s, format: raw, dims: [32, 16], dtype: uint8, "
                 "phase: solid}\n",
                 path);
        snprintf(what, sizeof what, "area: 45-degree voxel plate %d voxel%s thick (2D)", t + 1,
                 t ? "s" : "");
        area_scene(what, 2, g, 4 * 1.4142135623730951, diag[t]);
        remove(path);
        if (have_dir)
            rmdir(dir);
        /* a film of gas t particles thick between a liquid and a solid: the
         * gas-liquid interface is one face (the solid is no side of it) */
        snprintf(g, sizeof g,
                 "  - {shape: box, min: [-1, -1], max: [1.8775, 3], phase: liquid}\n"
                 "  - {shape: box, min: [%g, -1], max: [5, 3], phase: solid}\n",
                 x1);
        snprintf(what, sizeof what, "area: gas film %d particle%s thick on a solid (2D)", t + 1,
                 t ? "s" : "");
        area_scene_in(what, 2, g,
                      "phases: [gas, liquid, solid]\n"
                      "species:\n"
                      "  - {name: A, diffusivity: {gas: 1.0, liquid: 0.5}, initial: 1.0}\n"
                      "interfaces:\n"
                      "  - {name: gl, phases: [gas, liquid], model: robin, slots: {species: A}, "
                      "parameters: {K: 1.0, Ceq: 0.5}}\n",
                      2.0, film[t]);
    }
    /* a plate thinner than a particle off the particles' centres, and its
     * mirror image: the same area (the faces' order does not decide) */
    const double a = area_of(
                     "area: plate 0.12 thick at 1.8675 (2D)", 2,
                     "  - {shape: box, min: [1.8675, -1], max: [1.9875, 3], phase: solid}\n",
                     solid_wall),
                 b = area_of(
                     "area: plate 0.12 thick at 1.8875 (2D)", 2,
                     "  - {shape: box, min: [1.8875, -1], max: [2.0075, 3], phase: solid}\n",
                     solid_wall);
    tap_ok(fabs(a - b) <= 1e-12 * a && fabs(a / 4 - 1) <= 0.31,
           "area: a plate 0.12 thick off the centres and its mirror image: %.6f and %.6f (exact 4, "
           "limit 31 %%)",
           a, b);
    static const char *const thick[] = {"0.125", "0.25", "0.375"}; /* the 45-degree slab's */
    for (int t = 0; t < 3; t++)
        for (int v = 0; v < 3; v++) {
            /* the bulk alone, its naive twin, and with adsorbing walls */
            const int naive = v == 1, surface = v == 2;
            char g[600], what[128];
            /* a flat plate at x = 2, t particles thick */
            /* particles sit at (i + 1/2) dx: the plate holds t + 1 of them from x = 1.9375 */
            const double x0 = 1.9375 - 0.06, x1 = 1.9375 + 0.125 * t + 0.06;
            snprintf(g, sizeof g, "  - {shape: box, min: [%g, -1], max: [%g, 3], phase: solid}\n",
                     x0, x1);
            snprintf(what, sizeof what, "flat plate %d particle%s thick (2D)", t + 1, t ? "s" : "");
            scene(what, 2, g, "{shape: box, max: [1, 3]}", naive, surface);
            /* at 45 degrees: the slab |(x - 2) - (y - 1)| / sqrt 2 < t/2 */
            snprintf(g, sizeof g,
                     "  - shape: difference\n"
                     "    phase: solid\n"
                     "    of:\n"
                     "      - {shape: half-space, point: [%.17g, 1], normal: [0.70710678118654752, "
                     "-0.70710678118654752]}\n"
                     "      - {shape: half-space, point: [%.17g, 1], normal: "
                     "[0.70710678118654752, -0.70710678118654752]}\n",
                     2 + 0.5 * atof(thick[t]) * 1.4142135623730951,
                     2 - 0.5 * atof(thick[t]) * 1.4142135623730951);
            snprintf(what, sizeof what, "45-degree plate %d particle%s thick (2D)", t + 1,
                     t ? "s" : "");
            scene(what, 2, g,
                  "{shape: half-space, point: [1.5, 1], normal: [0.70710678118654752, "
                  "-0.70710678118654752]}",
                  naive, surface);
            snprintf(g, sizeof g,
                     "  - {shape: box, min: [%g, -1, -1], max: [%g, 3, 2], phase: solid}\n", x0,
                     x1);
            snprintf(what, sizeof what, "flat plate %d particle%s thick (3D)", t + 1, t ? "s" : "");
            scene(what, 3, g, "{shape: box, max: [1, 3, 2]}", naive, surface);
        }
    /* a generated structure: the pores with no face-connected path to the
     * source pore stay empty */
    for (int v = 0; v < 4; v++)
        scene("blobs, porosity 0.35 (3D, sealed pores)", 3,
              "  - {shape: porous, generator: blobs, porosity: 0.35, feature_size: 0.25, seed: 7, "
              "phase: solid}\n",
              "{shape: box, max: [0.5, 3, 2]}", v & 1, v >> 1);
    return tap_done();
}
