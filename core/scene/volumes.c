/* volumes.c — the particles' volumes where a wall cuts the lattice
 * (`domain.walls: cut`, the default).
 *
 * A particle takes the phase of its centre, so a phase on the lattice is a
 * staircase of whole cells: its volume is off by whatever the cells the
 * wall cuts hold of the other phase, a sum that does not converge with dx
 * (the number of lattice points in a disk, Gauss's circle problem: the
 * annulus 1 < r < 2 is -0.26 % off at dx = 0.05 and +0.03 % at 0.025).  The
 * no-flux wall's error follows it: the annulus fills too fast at one dx and
 * too slow at the next, orders scattering from -0.3 to 4.2.
 *
 * Each cell j that the wall cuts holds a fraction f_j^p of phase p
 * (supersampled from the geometry, as the colour function's); what differs
 * from the staircase, e_j^p = f_j^p - [phase_j = p], is shared equally
 * among the particles of phase p in the 3^dim cells about j.  A particle's
 * volume is V (1 + the shares it receives), and each phase's total is its
 * cut cells' (to the supersampling).  The bulk balance becomes
 * V_i dC_i/dt = sum of the pair fluxes of eq. (12), unchanged: mass moves
 * exactly, a steady state is the same, only how fast a cut particle
 * fills changes.  Species by species, a volume is kept at or above
 * min(1, FLOOR W_i / sum lap), W_i / sum lap the share of the stencil a
 * particle exchanges with, so that no row of the operator exceeds an
 * interior row's diagonal and the explicit limit of eq. (12) stands: a
 * particle below takes what it lacks from the particles of its box that
 * have room (docs/method.md).
 *
 * Gathered particle by particle in a fixed order: the same bits on any
 * number of threads and ranks.  Mirror images across symmetry faces take
 * part as the particles they stand for, so that a mirrored domain gets the
 * full domain's volumes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "scene.h"

#define MAXP 4 /* phases met in one 3^dim box */
/* no row's diagonal above 1/FLOOR of an interior row's: the operator's
 * largest eigenvalue then stayed below the interior's (power iteration on
 * the annulus at dx = 0.1, 0.05, 0.025: 0.997-0.999 of it; with 1.0 the
 * coarsest went 3.3 % above) */
#define FLOOR 1.1

typedef struct cut {
    unsigned char np, ph[MAXP];
    float e[MAXP];         /* e_j^p */
    unsigned char n[MAXP]; /* particles of phase p in the box that take a share */
} cut;

/* a ghost that stands for a particle: beyond symmetry and periodic faces
 * only */
static int mirror(const rdsph_case *c, unsigned char faces)
{
    for (int f = 0; f < 2 * c->dim; f++)
        if ((faces >> f & 1) && c->face[f].kind != RDSPH_FACE_SYMMETRY &&
            c->face[f].kind != RDSPH_FACE_PERIODIC)
            return 0;
    return 1;
}

/* Species sp's volumes: vf, but none below f_i = W_i / sum lap (W_i the
 * stencil's weights over the neighbours the species reaches): a particle
 * below takes what it lacks from the particles of its box that are above
 * theirs, in proportion to their room, so that the phase's volume stays
 * (any still short are raised to f_i).  *out: a new array, or NULL where
 * no particle is below (vf serves). */
static int floor_volumes(const rdsph_scene *sc, int sp, const double *vf, const unsigned char *part,
                         const unsigned char *lab, const long *box, int nb, size_t a0, size_t a1,
                         double **out)
{
    const rdsph_lattice *L = &sc->L;
    const rdsph_stencil *st = &L->st;
    const double *D = sc->D[sp];
    const size_t np = L->np;
    *out = NULL;
    double *fl = calloc(np, sizeof(double)); /* the floor, then the room (< 0: lacks) */
    double *R = calloc(np, sizeof(double));  /* what a particle that lacks can take */
    double *v = malloc(sizeof(double) * np);
    if (!fl || !R || !v) {
        free(fl), free(R), free(v);
        return -1;
    }
    long below = 0;
#pragma omp parallel for schedule(static) reduction(+ : below)
    for (size_t i = a0; i < a1; i++) {
        if (!(D[i] > 0) || !rdsph_lat_interior(L, i))
            continue;
        double w = 0;
        for (int q = 0; q < st->n; q++)
            w += D[(long)i + st->off[q]] > 0 ? st->lap[q] : 0;
        fl[i] = vf[i] - fmin(1.0, FLOOR * w / st->lapsum);
        below += fl[i] < 0;
    }
    if (!rdsph_par_any(L, below > 0)) {
        free(fl), free(R), free(v);
        return 0;
    }
    for (size_t q = 0; q < L->nghost; q++)
        fl[L->ghost[q]] = part[L->ghost[q]] ? fl[L->gsrc[q]] : 0;
#pragma omp parallel for schedule(static)
    for (size_t i = a0; i < a1; i++) {
        if (!(fl[i] < 0) || !rdsph_lat_interior(L, i))
            continue;
        double r = 0;
        for (int b = 0; b < nb; b++) {
            const long j = (long)i + box[b];
            if (part[j] && lab[j] == lab[i] && fl[j] > 0)
                r += fl[j];
        }
        R[i] = r;
    }
    for (size_t q = 0; q < L->nghost; q++)
        R[L->ghost[q]] = part[L->ghost[q]] ? R[L->gsrc[q]] : 0;
    size_t r0, r1;
    rdsph_lat_reach(L, &r0, &r1);
    for (size_t i = r0; i < r1; i++)
        v[i] = vf[i];
#pragma omp parallel for schedule(static)
    for (size_t j = a0; j < a1; j++) {
        if (!(D[j] > 0) || !rdsph_lat_interior(L, j))
            continue;
        if (fl[j] < 0) { /* raised to its floor */
            v[j] = vf[j] - fl[j];
            continue;
        }
        if (!(fl[j] > 0))
            continue;
        double give = 0;
        for (int b = 0; b < nb; b++) {
            const long i = (long)j + box[b];
            if (part[i] && lab[i] == lab[j] && fl[i] < 0 && R[i] > 0)
                give += fmin(-fl[i], R[i]) * fl[j] / R[i];
        }
        v[j] = vf[j] - fmin(give, fl[j]);
    }
    for (size_t q = 0; q < L->nghost; q++)
        v[L->ghost[q]] = v[L->gsrc[q]];
    free(fl), free(R);
    *out = v;
    return 0;
}

/* The volumes of one class map pl (the phases a species dissolves in are
 * class 1, the others 0; with one phase a class, as for a species
 * insoluble in all but one, the classes are the phases) into *out (NULL:
 * no cell is cut between classes); lab: the particles' classes, set here. */
static int class_volumes(rdsph_scene *sc, const unsigned char *pl, const unsigned char *part,
                         unsigned char *lab, int *cid, const long *box, int nb, size_t a0,
                         size_t a1, double **out)
{
    const rdsph_lattice *L = &sc->L;
    const size_t np = L->np;
    double *vf = malloc(sizeof(double) * np);
    cut *cuts = NULL;
    size_t ncut = 0, cap = 0;
    int rc = -1;
    *out = NULL;
    if (!vf)
        return -1;
    for (size_t i = 0; i < np; i++)
        lab[i] = pl[L->phase[i]];
    size_t r0, r1;
    rdsph_lat_reach(L, &r0, &r1);
    for (size_t i = r0; i < r1; i++)
        vf[i] = 1, cid[i] = -1;
    /* the cut cells (interior), their fractions and shares */
    for (size_t j = a0; j < a1; j++) {
        if (!rdsph_lat_interior(L, j))
            continue;
        cut k = {0};
        int mixed = 0;
        for (int b = 0; b < nb; b++)
            mixed |= lab[(long)j + box[b]] != lab[j];
        if (!mixed)
            continue;
        for (int b = 0; b < nb; b++) {
            const long i = (long)j + box[b];
            if (!part[i])
                continue;
            int s = 0;
            while (s < k.np && k.ph[s] != lab[i])
                s++;
            if (s == k.np && k.np < MAXP)
                k.ph[k.np++] = lab[i];
            if (s < MAXP)
                k.n[s]++;
        }
        for (int s = 0; s < k.np; s++)
            k.e[s] = (float)(rdsph_geometry_fraction_of(&sc->geo, L, j, pl, k.ph[s],
                                                        L->dim == 3 ? 4 : 8) -
                             (k.ph[s] == lab[j]));
        if (ncut == cap) {
            cap = cap ? 2 * cap : 4096;
            if (rdsph_grow(&cuts, cap, sizeof *cuts))
                goto done;
        }
        cid[j] = (int)ncut;
        cuts[ncut++] = k;
    }
    for (size_t q = 0; q < L->nghost; q++)
        if (part[L->ghost[q]])
            cid[L->ghost[q]] = cid[L->gsrc[q]]; /* a mirror cell: its source's */
    /* each particle gathers its shares, in box order */
    long changed = 0;
#pragma omp parallel for schedule(dynamic, 4096) reduction(+ : changed)
    for (size_t i = a0; i < a1; i++) {
        if (!rdsph_lat_interior(L, i))
            continue;
        double v = 1;
        for (int b = 0; b < nb; b++) {
            const int k = cid[(long)i + box[b]];
            if (k < 0)
                continue;
            const cut *ck = &cuts[k];
            for (int s = 0; s < ck->np; s++)
                if (ck->ph[s] == lab[i] && ck->n[s])
                    v += ck->e[s] / ck->n[s];
        }
        vf[i] = v;
        changed += v != 1;
    }
    for (size_t q = 0; q < L->nghost; q++)
        vf[L->ghost[q]] = vf[L->gsrc[q]];
    rc = 0;
    if (rdsph_par_any(L, changed > 0)) /* a wall cuts a cell */
        *out = vf, vf = NULL;
done:
    free(vf), free(cuts);
    return rc;
}

/* Each species' volumes by the phases it dissolves in (its class map):
 * cells cut between phases that both dissolve it are whole for it (a jump
 * of the diffusivity, not a wall: bulk_jumps.c), cells cut between a
 * phase that dissolves it and one that does not get the soluble part's
 * volume.  One computation per distinct map. */
int rdsph_scene_volumes(rdsph_scene *sc, rdsph_err *err)
{
    const rdsph_case *c = sc->c;
    const rdsph_lattice *L = &sc->L;
    if (!c->walls_cut || c->nph < 2 || rdsph_geometry_cell_aligned(&sc->geo))
        return 0; /* voxels on the lattice's cells: no wall cuts one */
    const size_t np = L->np;
    long box[27];
    int nb = 0;
    for (int dz = L->dim == 3 ? -1 : 0; dz <= (L->dim == 3 ? 1 : 0); dz++)
        for (int dy = -1; dy <= 1; dy++)
            for (int dx = -1; dx <= 1; dx++)
                box[nb++] = (long)rdsph_lat_index(L, L->g[0] + dx, L->g[1] + dy, L->g[2] + dz) -
                            (long)rdsph_lat_index(L, L->g[0], L->g[1], L->g[2]);
    /* who stands for a particle: interior ones, and mirror images */
    unsigned char *part = calloc(np, 1), *lab = malloc(np);
    int *cid = malloc(sizeof(int) * np);
    int rc = -1;
    unsigned char map[RDSPH_MAXSP][RDSPH_MAXPH];
    double *vmap[RDSPH_MAXSP] = {0};
    int nmap = 0, of[RDSPH_MAXSP];
    if (!part || !cid || !lab)
        goto done;
    for (size_t i = L->w0; i < L->w1; i++)
        part[i] = (unsigned char)rdsph_lat_interior(L, i);
    for (size_t q = 0; q < L->nghost; q++)
        part[L->ghost[q]] = (unsigned char)mirror(c, L->gface[q]);
    /* a distributed run's window: phases are known within it, so boxes of
     * boxes stay two planes inside (the steps read only planes far within) */
    size_t a0 = L->w0, a1 = L->w1;
    if (L->par) {
        const size_t pl = (size_t)(L->dim == 3 ? L->N[0] * L->N[1] : L->N[0]);
        a0 = L->w0 > 0 ? L->w0 + 2 * pl : 0;
        a1 = L->w1 < np ? L->w1 - 2 * pl : np;
    }
    /* the species' class maps, each computed once */
    for (int sp = 0; sp < sc->nsp; sp++) {
        unsigned char m[RDSPH_MAXPH];
        const int nph = c->nph < RDSPH_MAXPH ? c->nph : RDSPH_MAXPH;
        int ns = 0;
        for (int p = 0; p < nph; p++)
            m[p] = (unsigned char)(c->sp[sp].soluble[p] != 0), ns += m[p];
        if (ns == 1) /* the phases themselves (the soluble one's volume is the same) */
            for (int p = 0; p < nph; p++)
                m[p] = (unsigned char)p;
        int k = 0;
        while (k < nmap && memcmp(map[k], m, (size_t)c->nph))
            k++;
        if (k == nmap) {
            memcpy(map[nmap], m, (size_t)c->nph);
            if (class_volumes(sc, m, part, lab, cid, box, nb, a0, a1, &vmap[nmap]))
                goto done;
            nmap++;
        }
        of[sp] = k;
    }
    /* the maps are the scene's from here (so that a failure below frees each once) */
    for (int k = 0; k < nmap; k++)
        sc->vmap[k] = vmap[k], vmap[k] = NULL;
    /* species by species: no row above an interior row's diagonal (the
     * floor's donors are the particles of the same class) */
    for (int sp = 0; sp < sc->nsp; sp++) {
        const double *vf = sc->vmap[of[sp]];
        if (!vf)
            continue;
        for (size_t i = 0; i < np; i++)
            lab[i] = map[of[sp]][L->phase[i]];
        if (floor_volumes(sc, sp, vf, part, lab, box, nb, a0, a1, &sc->vol[sp]))
            goto done;
        if (!sc->vol[sp])
            sc->vol[sp] = sc->vmap[of[sp]];
    }
    /* for the plan: how many particles have their own volume, and its range
     * (the first species' map that cuts a cell); the maps are the scene's */
    const double *v = NULL;
    for (int k = 0; k < nmap && !v; k++)
        v = sc->vmap[k];
    if (v) {
        double cnt = 0, lo = HUGE_VAL, hi = 0;
        for (size_t i = L->w0; i < L->w1; i++)
            if (rdsph_lat_interior(L, i) && rdsph_par_owns(L, (long)i) && v[i] != 1)
                cnt++, lo = fmin(lo, v[i]), hi = fmax(hi, v[i]);
        rdsph_par_sum(L, &cnt, &sc->ncut, 1);
        sc->cut_hi = rdsph_par_max(L, hi, NULL);
        sc->cut_lo = -rdsph_par_max(L, -lo, NULL);
    }
    sc->vf = v ? (double *)v : NULL;
    rc = 0;
done:
    for (int k = 0; k < nmap; k++)
        free(vmap[k]);
    free(part), free(cid), free(lab);
    if (rc)
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the cut cells' volumes");
    return 0;
}
