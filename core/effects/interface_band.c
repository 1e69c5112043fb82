/* interface_band.c — the interface band and its area, eq. (7) of Adami et
 * al.: with the colour function c (1 in the first phase of the interface,
 * 0 elsewhere) the band is where grad c does not vanish, and each band
 * particle carries the area A_i = |grad c_i| V_i.
 *
 * One-sided interfaces (the mapped species are insoluble on one side): only
 * the soluble side carries the band, and the other side's area is handed to
 * it (the paper's "special mapping", below).  Geometry is static, so the
 * band, the areas and (tangential surface diffusion) the normals are built
 * once, at plan time: this effect has no step of its own; its state is the
 * band the exchange, surface diffusion and surface average read. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "effect.h"

/* The colour function of interface k: 1 in its first phase, 0 elsewhere,
 * and, for cells the interface cuts, the fraction of the cell in the first
 * phase (supersampled from the geometry).  The paper's colour is binary;
 * the fraction keeps the sub-cell position of analytic shapes, which a
 * binary staircase loses: the band area then converges with dx instead of
 * carrying a lattice-dependent 1.5-3 % bias (voxel images stay binary). */
typedef struct work {
    const rdsph_scene *sc;
    double *colour;
    double *cgrad; /* colour gradients of candidate particles (3 per particle) */
    int analytic;  /* the geometry has signed distances: normals from it */
    int p0;        /* the colour's phase */
    float *unit;   /* the gradients' unit vectors (3 per particle: averaged normals) */
} work;

static void colour_build(const work *s, int k)
{
    const rdsph_lattice *L = &s->sc->L;
    const rdsph_stencil *st = &L->st;
    double *colour = s->colour;
    const int p0 = s->sc->c->ifc[k].ph[0];
    for (size_t i = L->w0; i < L->w1; i++)
        colour[i] = L->phase[i] == p0;
    /* voxels on the lattice's cells: each cell in one phase, the colour 0/1 */
    if (!rdsph_geometry_cell_aligned(&s->sc->geo)) {
#pragma omp parallel for schedule(dynamic, 256)
        for (size_t i = L->w0; i < L->w1; i++) {
            if (!rdsph_lat_interior(L, i))
                continue;
            int mixed = 0;
            for (int q = 0; q < st->n && !mixed; q++)
                mixed = L->phase[(long)i + st->off[q]] != L->phase[i];
            if (mixed)
                colour[i] = rdsph_geometry_fraction(&s->sc->geo, L, i, p0, L->dim == 3 ? 4 : 8);
        }
    }
    for (size_t q = 0; q < L->nghost; q++)
        colour[L->ghost[q]] = colour[L->gsrc[q]];
}

/* colour gradient of interface k at particle i (normalised lattice weights) */
static void colour_grad(const work *s, size_t i, double *g)
{
    const rdsph_lattice *L = &s->sc->L;
    const rdsph_stencil *st = &L->st;
    const double *colour = s->colour;
    const double ci = colour[i];
    g[0] = g[1] = g[2] = 0;
    for (int q = 0; q < st->n; q++) {
        double cj = colour[(long)i + st->off[q]];
        double w = L->V * (cj - ci) * st->lap[q];
        for (int d = 0; d < 3; d++)
            g[d] += w * st->e[q][d];
    }
}

/* |grad c_i| measured along the normal, A_i = V max(0, g_i . n_i): where the
 * geometry is analytic, the normal of the colour phase's signed distance
 * at x_i; else (voxels) the averaged n_i = sum_j W_ij g_j/|g_j| over nearby
 * interface particles (self included).  The averaged normal's direction
 * errs with the lattice's orientation, and the summed area of a circle kept
 * a +3e-4 bias that did not shrink with dx (it converges with the
 * geometry's normal: -5.2e-4, -1.8e-4, -3.8e-5, -3.7e-6 at dx = 0.05 to
 * 0.00625, an O(h^2) smoothing of the curved interface).
 * On a staircased interface the raw gradients scatter in direction from
 * particle to particle, and |g| >= n . g overestimates the area by 1.5-2 %
 * whatever dx; the projection removes the scatter (the sum then telescopes
 * across the band, as it does exactly for a lattice-aligned plane). */
static double projected_mag(const work *s, size_t i, const double *gi)
{
    const rdsph_lattice *L = &s->sc->L;
    const rdsph_stencil *st = &L->st;
    if (s->analytic) {
        double x[3], ng[3];
        rdsph_lat_pos(L, i, x);
        if (!rdsph_geometry_normal(&s->sc->geo, s->p0, x, ng)) {
            double p = gi[0] * ng[0] + gi[1] * ng[1] + gi[2] * ng[2];
            return p > 0 ? p : 0;
        }
    }
    const double gl = sqrt(gi[0] * gi[0] + gi[1] * gi[1] + gi[2] * gi[2]);
    double n[3] = {st->W0 * gi[0] / gl, st->W0 * gi[1] / gl, st->W0 * gi[2] / gl};
    for (int q = 0; q < st->n; q++) { /* the neighbours' unit gradients (0 where flat) */
        const float *u = s->unit + 3 * (size_t)((long)i + st->off[q]);
        for (int d = 0; d < 3; d++)
            n[d] += st->W[q] * u[d];
    }
    double nl = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    double p = (gi[0] * n[0] + gi[1] * n[1] + gi[2] * n[2]) / nl;
    return p > 0 ? p : 0;
}

static void band_free(void *state)
{
    rdsph_band *b = state;
    if (!b || b->cached)
        return;
    free(b->idx), free(b->src), free(b->flip), free(b->map), free(b->A), free(b->nrm), free(b->ell);
    free(b->As);
    free(b->avg), free(b->blk), free(b->be0), free(b->bits);
    free(b->cut_e), free(b->cut_m);
    free(b);
}

/* Where the colour is 0/1 (voxels on the lattice's cells), the particles
 * whose colour gradient can be non-zero: those with a jump of the colour
 * between two face neighbours in the box of the stencil's reach around
 * them (rdsph_lat_dilate); 1 = compute.  A path from a particle to any
 * stencil neighbour of another colour crosses such a jump inside the box.
 * Within the reach of the window's ends everything is computed.  NULL:
 * compute everywhere. */
static unsigned char *jump_mask(const work *s)
{
    const rdsph_lattice *L = &s->sc->L;
    const double *colour = s->colour;
    if (!rdsph_geometry_cell_aligned(&s->sc->geo))
        return NULL;
    const long np = (long)L->np, w0 = (long)L->w0, w1 = (long)L->w1;
    const long str[3] = {1, L->N[0], (long)L->N[0] * L->N[1]};
    unsigned char *a = calloc((size_t)np, 1), *t = malloc((size_t)np);
    if (!a || !t) {
        free(a), free(t);
        return NULL;
    }
    const long edge = (RDSPH_GHOST + 1) * str[L->dim - 1]; /* the reach's planes and one */
#pragma omp parallel for schedule(static)
    for (long i = w0 + edge; i < w1 - edge; i++) {
        unsigned char f = 0;
        for (int d = 0; d < L->dim; d++)
            f |= (colour[i] != colour[i + str[d]]) | (colour[i] != colour[i - str[d]]);
        a[i] = f;
    }
    const int rc = rdsph_lat_dilate(L, a, t);
    free(a);
    if (rc) {
        free(t);
        return NULL;
    }
    for (long i = w0; i < w0 + edge && i < w1; i++)
        t[i] = 1;
    for (long i = w1 - edge > w0 ? w1 - edge : w0; i < w1; i++)
        t[i] = 1;
    return t;
}

static void normals(rdsph_band *b, const rdsph_stencil *st, double *avg);
static int band_avg(rdsph_band *b, const rdsph_stencil *st);
static int band_blocks(rdsph_band *b, const rdsph_lattice *L);

static void *band_build(const rdsph_scene *sc, int k, int want_normals, rdsph_err *err);

/* The band of interface k: from the shared cache when the scene borrows
 * its geometry and an interface with the same phases, sides and normals
 * was built before, with the wall's leads if this case reads the wall (the
 * model does not matter); else built (and cached when shared). */
static void *band_alloc(const rdsph_scene *sc, int k, rdsph_err *err)
{
    const rdsph_interface *f = &sc->c->ifc[k];
    const int normals =
        sc->c->surfdiff_mode == RDSPH_SURFDIFF_TANGENTIAL && rdsph_scene_surface_diffusion(sc, k);
    rdsph_shared *sh = sc->shared;
    if (sh)
        for (int q = 0; q < sh->nbands; q++)
            if (sh->band[q].ph0 == f->ph[0] && sh->band[q].ph1 == f->ph[1] &&
                sh->band[q].sides == f->sides && sh->band[q].normals == normals &&
                sh->band[q].wall >= sc->c->exchange_reads_wall)
                return sh->band[q].b;
    rdsph_band *b = band_build(sc, k, normals, err);
    if (b && sh && sh->nbands < RDSPH_SHARED_MAXBANDS) {
        sh->band[sh->nbands].ph0 = f->ph[0];
        sh->band[sh->nbands].ph1 = f->ph[1];
        sh->band[sh->nbands].sides = f->sides;
        sh->band[sh->nbands].normals = normals;
        sh->band[sh->nbands].wall = sc->c->exchange_reads_wall;
        sh->band[sh->nbands++].b = b;
        sh->band_builds++;
        b->cached = 1;
    }
    return b;
}

/* The colour of interface k and its gradients at the particles that can
 * have one; where the geometry splits a stencil (band_split.c) the sides'
 * gradients replace eq. (7)'s sum and the largest gives the direction
 * (those particles in *splitp, sorted); the ghost frame's gradients
 * mirrored.  -1 if out of memory (*splitp is the caller's to free). */
static int band_gradients(work *wk, const rdsph_interface *f, int k, rdsph_band_side **splitp,
                          long *nsplitp)
{
    const rdsph_lattice *L = &wk->sc->L;
    colour_build(wk, k);
    double *cgrad = wk->cgrad;
    rdsph_band_side *split = NULL;
    unsigned char *jump = jump_mask(wk); /* (the others' gradients are 0: calloc) */
    /* where the geometry splits the stencil (band_split.c): the sides'
     * gradients replace eq. (7)'s sum; the largest gives the direction */
    long nsplit = 0, capsplit = 0;
    int split_oom = 0;
    rdsph_band_cells cells;
    rdsph_band_split_cells(L, &cells);
#pragma omp parallel for schedule(dynamic, 1024)
    for (size_t i = L->w0; i < L->w1; i++) {
        int ph = L->phase[i];
        if (!((ph == f->ph[0] || ph == f->ph[1]) && rdsph_lat_interior(L, i) && (!jump || jump[i])))
            continue;
        colour_grad(wk, i, cgrad + 3 * i);
        rdsph_band_side sd;
        if (!rdsph_band_split(L, &cells, wk->colour, f->ph[0], f->ph[1], i, &sd))
            continue;
        /* the largest side; sides equal to 1e-9 (the two faces of a
         * plate) keep the first, so that no rounding decides */
        int big = 0;
        double gmax = -1;
        for (int c = 0; c < sd.n; c++) {
            const double *g = sd.g[c], m = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
            if (m > gmax * (1 + 1e-9))
                gmax = m, big = c;
        }
        for (int d = 0; d < 3; d++)
            cgrad[3 * i + d] = sd.g[big][d];
#pragma omp critical(band_split)
        {
            if (nsplit == capsplit) {
                capsplit = capsplit ? 2 * capsplit : 256;
                if (rdsph_grow(&split, (size_t)capsplit, sizeof *split))
                    split_oom = 1, nsplit = 0, capsplit = 0;
            }
            if (!split_oom)
                split[nsplit++] = sd;
        }
    }
    free(jump);
    *splitp = split, *nsplitp = nsplit;
    if (split_oom)
        return -1;
    rdsph_band_split_sort(split, nsplit);
    /* the ghost frame mirrors the interior (as the colour does): gradients
     * reflected across each face the ghost lies beyond, so that the
     * averaged normals next to a symmetry plane see the mirrored side
     * exactly as the full domain would */
    for (size_t q = 0; q < L->nghost; q++)
        for (int d = 0; d < 3; d++) {
            const int flip = (L->gface[q] >> (2 * d) & 3u) != 0;
            cgrad[3 * L->ghost[q] + d] = (flip ? -1 : 1) * cgrad[3 * L->gsrc[q] + d];
        }
    return 0;
}

/* The areas of eq. (7) on both sides of interface f, into area (calloc'd,
 * the lattice's size): at the particles of its phases that touch the
 * other one, the split particles' from their sides; the ghost frame's
 * mirrored.  -1 if out of memory. */
static int band_two_sided(work *wk, const rdsph_interface *f, rdsph_band_side *split, long nsplit,
                          double *area)
{
    const rdsph_lattice *L = &wk->sc->L;
    const double *cgrad = wk->cgrad;
    /* the averaged normals' unit vectors, once (single precision: they set
     * directions; a lattice plane's are exact); analytic shapes read them
     * only where the geometry gives no normal */
    if (!(wk->unit = malloc(sizeof(float) * 3 * L->np)))
        return -1;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < L->np; i++) {
        const double *g = cgrad + 3 * i;
        const double m = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        for (int d = 0; d < 3; d++)
            wk->unit[3 * i + d] = m > 0 ? (float)(g[d] / m) : 0.0f;
    }
    /* areas of eq. (7) on both sides */
    /* reach: particles of the interface's phases with the other one in
     * their stencil */
    unsigned char *reach = calloc(L->np, 1), *touch = calloc(L->np, 1);
    if (!reach || !touch) {
        free(reach), free(touch);
        return -1;
    }
#pragma omp parallel for schedule(dynamic, 4096)
    for (size_t i = L->w0; i < L->w1; i++) {
        int ph = L->phase[i];
        int side = ph == f->ph[0] ? 0 : ph == f->ph[1] ? 1 : -1;
        if (side < 0 || !rdsph_lat_interior(L, i))
            continue;
        for (int q = 0; q < L->st.n && !reach[i]; q++)
            reach[i] = L->phase[(long)i + L->st.off[q]] == f->ph[1 - side];
    }
    for (size_t q = 0; q < L->nghost; q++)
        reach[L->ghost[q]] = reach[L->gsrc[q]];
#pragma omp parallel for schedule(dynamic, 4096)
    for (size_t i = L->w0; i < L->w1; i++) {
        int ph = L->phase[i];
        int side = ph == f->ph[0] ? 0 : ph == f->ph[1] ? 1 : -1;
        if (side < 0 || !rdsph_lat_interior(L, i))
            continue;
        /* the other phase of this interface must be within reach, or a
         * cell this interface cuts (its colour fraction is part of the
         * jump): a band against a third phase is not this interface's band */
        int touches = 0;
        for (int q = 0; q < L->st.n && !touches; q++) {
            const long j = (long)i + L->st.off[q];
            touches = L->phase[j] == f->ph[1 - side] ||
                      (wk->colour[j] > 0 && wk->colour[j] < 1 && reach[j]);
        }
        if (!touches)
            continue;
        touch[i] = 1;
        const double *g = cgrad + 3 * i;
        if (sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]) > 1e-9 / L->dx)
            area[i] = projected_mag(wk, i, g) * L->V;
    }
    free(reach);
    free(wk->unit);
    wk->unit = NULL;
    rdsph_band_split_areas(wk->sc, wk->analytic, wk->p0, touch, split, nsplit, area);
    free(touch);
    /* ghost areas mirror the interior's, for the one-sided hand-over below
     * (a particle next to a symmetry plane receives from the mirror images
     * as it would from the full domain's particles) */
    for (size_t q = 0; q < L->nghost; q++)
        area[L->ghost[q]] = area[L->gsrc[q]];
    return 0;
}

/* The band's interior entries: the particles held with an area (idx, A
 * and the unit colour gradients gc, grown as needed from *cap entries),
 * b->map set; their count in *nb.  -1 if out of memory. */
static int band_entries(rdsph_band *b, const rdsph_lattice *L, const double *area,
                        const double *cgrad, long **idxp, double **Ap, double **gcp, size_t *cap,
                        size_t *nbp)
{
    long *idx = *idxp;
    double *A = *Ap, *gc = *gcp;
    size_t nb = 0;
    int rc = 0;
    for (size_t i = L->w0; i < L->w1; i++) {
        if (!(area[i] > 0) || !rdsph_lat_interior(L, i))
            continue;
        if (nb == *cap) {
            *cap *= 2;
            if (rdsph_grow(&idx, *cap, sizeof *idx) || rdsph_grow(&A, *cap, sizeof *A) ||
                rdsph_grow(&gc, 3 * *cap, sizeof *gc))
                rc = -1;
            if (rc)
                break;
        }
        const double *g = cgrad + 3 * i;
        double mag = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        idx[nb] = (long)i;
        A[nb] = area[i];
        for (int d = 0; d < 3; d++)
            gc[3 * nb + d] = mag > 0 ? g[d] / mag : 0;
        b->map[i] = (int)nb;
        nb++;
    }
    *idxp = idx, *Ap = A, *gcp = gc, *nbp = nb;
    return rc;
}

/* The ghost images of band particles after its nb interior entries: the
 * band's idx and A (taken from *idxp and *Ap), src, flip, and the images'
 * mirrored gradients in *gcp.  -1 if out of memory. */
static int band_images(rdsph_band *b, const rdsph_lattice *L, long **idxp, double **Ap,
                       double **gcp, size_t nb)
{
    const int dim = L->dim;
    /* ghost images of band particles */
    size_t ng = 0;
    for (size_t q = 0; q < L->nghost; q++)
        ng += b->map[L->gsrc[q]] >= 0;
    b->nb = nb + ng;
    if (rdsph_grow(idxp, b->nb + 1, sizeof **idxp) || rdsph_grow(Ap, b->nb + 1, sizeof **Ap) ||
        rdsph_grow(gcp, 3 * (b->nb + 1), sizeof **gcp))
        return -1;
    long *idx = *idxp;
    double *A = *Ap, *gc = *gcp;
    b->src = malloc(sizeof(long) * (b->nb + 1));
    b->flip = calloc(b->nb + 1, 1);
    if (!b->src || !b->flip)
        return -1;
    b->idx = idx, b->A = A;
    *idxp = NULL, *Ap = NULL;
    for (size_t q = 0, e = nb; q < L->nghost; q++) {
        int src = b->map[L->gsrc[q]];
        if (src < 0)
            continue;
        b->idx[e] = L->ghost[q];
        b->src[e] = src;
        b->A[e] = b->A[src];
        unsigned char fl = 0;
        for (int d = 0; d < dim; d++)
            if (L->gface[q] & (3u << (2 * d)))
                fl |= (unsigned char)(1u << d);
        b->flip[e] = fl;
        for (int d = 0; d < 3; d++)
            gc[3 * e + d] = (fl >> d & 1 ? -1 : 1) * gc[3 * src + d];
        b->map[L->ghost[q]] = (int)e;
        e++;
    }
    for (size_t e = 0; e < nb; e++)
        b->src[e] = (long)e;
    return 0;
}

static void *band_build(const rdsph_scene *sc, int k, int want_normals, rdsph_err *err)
{
    const rdsph_lattice *L = &sc->L;
    const rdsph_interface *f = &sc->c->ifc[k];
    work wk = {sc, NULL, NULL, rdsph_geometry_analytic(&sc->geo), f->ph[0], NULL};
    rdsph_band *b = calloc(1, sizeof *b);
    double *area = NULL, *A = NULL, *gc = NULL;
    long *idx = NULL;
    rdsph_band_side *split = NULL; /* the particles whose stencil the geometry splits */
    long nsplit = 0;
    if (!b)
        goto oom;
    b->onesided = f->sides != 3;
    b->map = calloc(L->np, sizeof(int)); /* -1 on the particles held, 0 beyond */
    wk.colour = calloc(L->np, sizeof(double));
    wk.cgrad = calloc(3 * L->np, sizeof(double));
    if (!b->map || !wk.colour || !wk.cgrad)
        goto oom;
    size_t r0, r1; /* held, and the stencil's reach */
    rdsph_lat_reach(L, &r0, &r1);
    for (size_t i = r0; i < r1; i++)
        b->map[i] = -1;
    if (band_gradients(&wk, f, k, &split, &nsplit))
        goto oom;
    double *cgrad = wk.cgrad;
    /* areas of eq. (7) on both sides, then the band of the carrying sides */
    size_t cap = 1024, nb = 0;
    area = calloc(L->np, sizeof(double));
    idx = malloc(sizeof(long) * cap);
    A = malloc(sizeof(double) * cap);
    gc = malloc(sizeof(double) * 3 * cap);
    if (!idx || !A || !gc || !area || band_two_sided(&wk, f, split, nsplit, area))
        goto oom;
    if (f->sides != 3 &&
        rdsph_band_one_sided(L, f->sides == 1 ? f->ph[0] : f->ph[1], area, split, nsplit))
        goto oom;
    if (band_entries(b, L, area, cgrad, &idx, &A, &gc, &cap, &nb))
        goto oom;
    free(area), free(split);
    area = NULL, split = NULL;
    b->nbi = nb;
    b->idx = idx, b->A = A; /* as far as the wall needs them */
    int wall_rc = 0;
    free(wk.colour); /* not read past here: memory for the wall's solve */
    wk.colour = NULL;
    /* where the wall is, only where an exchange reads it */
    if (b->onesided && nb > 0 && sc->c->exchange_reads_wall) {
        const int carry = f->sides == 1 ? f->ph[0] : f->ph[1];
        wall_rc = rdsph_band_wall(b, sc, carry, f->sides == 1 ? 1.0 : -1.0, f->slot_species[0],
                                  cgrad, &b->ell_unresolved);
    }
    b->idx = NULL, b->A = NULL;
    if (wall_rc)
        goto oom;
    free(wk.colour), free(wk.cgrad);
    wk.colour = wk.cgrad = NULL;
    b->nbi = nb;
    if (band_images(b, L, &idx, &A, &gc, nb))
        goto oom;
    if (rdsph_band_cuts(b, sc, k))
        goto oom;
    /* normals only where tangential surface diffusion reads them */
    if (want_normals) {
        double *avg = malloc(sizeof(double) * 3 * (b->nb + 1));
        if (!avg)
            goto oom;
        b->nrm = gc; /* normalised colour gradients; averaged here */
        gc = NULL;
        normals(b, &L->st, avg);
        free(avg);
    }
    free(gc);
    gc = NULL;
    if (band_avg(b, &L->st) || band_blocks(b, L))
        goto oom;
    return b;
oom:
    free(idx), free(A), free(gc), free(area), free(wk.colour), free(wk.cgrad), free(wk.unit);
    free(split);
    band_free(b);
    rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the band of interface '%s'", f->name);
    return NULL;
}

/* The eq. (11) denominators (scene.h): the band's neighbours of each
 * interior entry, mirror images included, through the map. */
static int band_avg(rdsph_band *b, const rdsph_stencil *st)
{
    const long nbi = (long)b->nbi;
    b->avg = malloc(sizeof(double) * ((size_t)nbi + 1));
    if (!b->avg)
        return -1;
#pragma omp parallel for schedule(static)
    for (long e = 0; e < nbi; e++) {
        double den = st->W0 * b->A[e];
        const uint64_t *cut = rdsph_band_cut_mask(b, e);
        for (int q = 0; q < st->n; q++) {
            const int j = b->map[b->idx[e] + st->off[q]];
            if (j >= 0 && !rdsph_cut(cut, q))
                den += st->W[q] * b->A[j];
        }
        b->avg[e] = 1 / den;
    }
    return 0;
}

/* The blocks (scene.h): a tile of 16 rows reads 5 x 20 rows of each
 * field about it, 0.1 MB a field at 134 particles a row (whole planes
 * would be 0.7 MB).  The tiles come slab by slab of 16 planes in z, so that
 * the sweeps' static share of a thread is a range of planes, as the
 * bulk's rows and the band's entries are: what one effect writes, the next
 * reads on the same core (interleaved dynamic chunks gave 1.79x on two
 * threads in the surface diffusion, this order 1.97x).  A block starts at
 * the first band particle it holds and stays in its row: runs of three to
 * six band particles along x, the porous band's, fill 59 % of the lanes
 * this way and 48 % in blocks aligned to multiples of 8.  A block's result
 * does not depend on the order. */
#define RDSPH_BAND_TILE 16
#define RDSPH_BAND_SLAB 16
static int band_blocks(rdsph_band *b, const rdsph_lattice *L)
{
    const long N0 = L->N[0];
    long *first = malloc(sizeof(long) * (b->nbi + 1)); /* block start of each entry */
    if (!first)
        return -1;
    size_t n = 0;
    for (size_t e = 0, s = 0; e < b->nbi; e++) { /* interior entries ascend in the lattice */
        const long i = b->idx[e];
        if (e == 0 || i >= (long)s + 8 || i / N0 != (long)s / N0)
            s = (size_t)i, n++;
        first[e] = (long)s;
    }
    const int ny = (L->N[1] + RDSPH_BAND_TILE - 1) / RDSPH_BAND_TILE;
    const int nt = ny * ((L->N[2] + RDSPH_BAND_SLAB - 1) / RDSPH_BAND_SLAB);
    size_t *start = calloc((size_t)nt + 1, sizeof(size_t));
    b->nblk = n;
    b->blk = malloc(sizeof(long) * (n + 1));
    b->be0 = malloc(sizeof(int) * (n + 1));
    b->bits = calloc(n + 1, 1);
    if (!start || !b->blk || !b->be0 || !b->bits || b->nbi > 0x7fffffff) {
        free(start), free(first);
        return -1;
    }
#define TILE(i)                                                                                    \
    ((size_t)(i) / ((size_t)L->N[0] * (size_t)L->N[1]) / RDSPH_BAND_SLAB * (size_t)ny +            \
     (size_t)(i) / (size_t)L->N[0] % (size_t)L->N[1] / RDSPH_BAND_TILE)
    for (size_t e = 0; e < b->nbi; e++)
        if (e == 0 || first[e] != first[e - 1])
            start[TILE(first[e]) + 1]++;
    for (int t = 0; t < nt; t++)
        start[t + 1] += start[t];
    long k = -1;
    for (size_t e = 0; e < b->nbi; e++) { /* in lattice order within a tile */
        if (e == 0 || first[e] != first[e - 1]) {
            k = (long)start[TILE(first[e])]++;
            b->blk[k] = first[e];
            b->be0[k] = (int)e;
        }
        b->bits[k] |= (unsigned char)(1u << (b->idx[e] - first[e]));
    }
#undef TILE
    free(start), free(first);
    return 0;
}

/* Normals (section 3): the average of the normalised colour gradients of the
 * neighbouring band particles, normalised.  b->nrm holds the normalised
 * colour gradients on entry. */
static void normals(rdsph_band *b, const rdsph_stencil *st, double *avg)
{
    for (size_t e = 0; e < b->nbi; e++) {
        double n[3];
        for (int d = 0; d < 3; d++)
            n[d] = st->W0 * b->nrm[3 * e + d];
        const uint64_t *cut = rdsph_band_cut_mask(b, (long)e);
        for (int q = 0; q < st->n; q++) {
            int j = b->map[b->idx[e] + st->off[q]];
            if (j < 0 || rdsph_cut(cut, q))
                continue;
            for (int d = 0; d < 3; d++)
                n[d] += st->W[q] * b->nrm[3 * (size_t)j + d];
        }
        double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int d = 0; d < 3; d++)
            avg[3 * e + d] = l > 0 ? n[d] / l : 0;
    }
    for (size_t e = b->nbi; e < b->nb; e++)
        for (int d = 0; d < 3; d++)
            avg[3 * e + d] = (b->flip[e] >> d & 1 ? -1 : 1) * avg[3 * (size_t)b->src[e] + d];
    memcpy(b->nrm, avg, sizeof(double) * 3 * b->nb);
}

static void band_describe(const void *state, const rdsph_scene *sc, char *buf, size_t len)
{
    const rdsph_band *b = state;
    (void)sc;
    char wall[128] = "";
    const long unres = b->nall ? b->unresolved_all : b->ell_unresolved;
    if (b->ell && unres)
        snprintf(wall, sizeof wall,
                 ", reads C at the wall (%ld particles, in pores the band fills, their own)",
                 unres);
    else if (b->ell)
        snprintf(wall, sizeof wall, ", reads C at the wall");
    char cut[96] = "";
    if (b->npaircut)
        snprintf(cut, sizeof cut, ", %ld pairs cut by thin walls", b->npaircut);
    snprintf(buf, len, "%zu particles, %s%s%s%s", b->nall ? b->nall : b->nbi,
             b->onesided ? "one-sided" : "two-sided", b->nrm ? ", normals" : "", wall, cut);
}

/* the plan's memory figure: map over the lattice; idx, src, A, flip, m,
 * G (and the normals) per band particle */
static double band_bytes(const void *state, const rdsph_scene *sc, int k, double np)
{
    (void)sc, (void)k;
    const rdsph_band *b = state;
    const double nb = (double)b->nb + 1, ni = (double)b->nbi + 1;
    /* the map; per entry its particle, mirror source and flips, area,
     * normals; per interior entry the wall's leads and sink, eq. (11)'s
     * denominator; the cut entries and masks; the blocks */
    return np * 4 + nb * (8 + 8 + 1 + 8 + (b->nrm ? 24 : 0)) +
           ni * (8 + (b->ell ? 8 : 0) + (b->As ? 8 : 0)) + 24.0 * (double)b->ncut +
           13.0 * ((double)b->nblk + 1);
}

static int band_place(const rdsph_scene *sc, int k, rdsph_place *out)
{
    return rdsph_effect_every_interface(sc, k) ? rdsph_place_at(out, RDSPH_STEP_SETUP, 1, 0, 0) : 0;
}

const rdsph_effect_type rdsph_interface_band_type = {
    .name = "interface-band",
    .target = RDSPH_TARGET_INTERFACE,
    .reads = RDSPH_F_PHASES,
    .writes = RDSPH_F_A,
    .place = band_place,
    .alloc = band_alloc,
    .describe = band_describe,
    .free = band_free,
    .bytes = band_bytes,
    .publishes = 1,
};
