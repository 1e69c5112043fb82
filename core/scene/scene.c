/* scene.c — the scene of a case: lattice, phase map, diffusivities and
 * Dirichlet particles.  Static for the whole run; built before the plan. */
#include "scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int face_of_ghost(unsigned char faces, const rdsph_case *c, int kind)
{
    for (int f = 0; f < 2 * c->dim; f++)
        if ((faces >> f & 1) && c->face[f].kind == kind)
            return f;
    return -1;
}

typedef struct fixlist {
    long *i;
    double *v;
    int *src;
    size_t n, cap;
} fixlist;

static int fix_push(fixlist *l, long i, double v, int src)
{
    if (l->n == l->cap) {
        size_t nc = l->cap ? 2 * l->cap : 1024;
        if (rdsph_grow(&l->i, nc, sizeof *l->i) || rdsph_grow(&l->v, nc, sizeof *l->v) ||
            rdsph_grow(&l->src, nc, sizeof *l->src))
            return -1;
        l->cap = nc;
    }
    l->i[l->n] = i;
    l->v[l->n] = v;
    l->src[l->n++] = src;
    return 0;
}

static int species_init(rdsph_scene *sc, int sp, unsigned char *mask, rdsph_err *err)
{
    const rdsph_case *c = sc->c;
    const rdsph_lattice *L = &sc->L;
    const rdsph_species *S = &c->sp[sp];
    double *D = sc->D[sp] = calloc(L->np, sizeof(double));
    if (!D)
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for species '%s'", S->name);
    for (size_t i = L->w0; i < L->w1; i++) {
        int p = L->phase[i];
        D[i] = S->soluble[p] ? S->D[p] : 0.0;
    }
    fixlist l = {0};
    int ok = 1;
    for (int r = 0; r < c->nres && ok; r++) {
        if (!c->res[r].has[sp])
            continue;
        rdsph_geometry_mask(&sc->regions, L, &c->res[r].shape, mask);
        for (size_t i = L->w0; i < L->w1 && ok; i++)
            if (mask[i] && rdsph_lat_interior(L, i) && S->soluble[L->phase[i]])
                ok = fix_push(&l, (long)i, c->res[r].value[sp], r) == 0;
    }
    sc->nfix_interior[sp] = l.n;
    for (size_t q = 0; q < L->nghost && ok; q++) {
        const long g = L->ghost[q];
        D[g] = D[L->gsrc[q]];
        int f = face_of_ghost(L->gface[q], c, RDSPH_FACE_FIXED);
        double off = 0;
        int dead = face_of_ghost(L->gface[q], c, RDSPH_FACE_NOFLUX) >= 0;
        for (int ff = 0; ff < 2 * c->dim && !dead; ff++) {
            if (!(L->gface[q] >> ff & 1) || c->face[ff].kind != RDSPH_FACE_FLUX)
                continue;
            if (!c->face[ff].has[sp] || !(D[g] > 0)) { /* a flux face is no-flux for the rest */
                dead = 1;
                break;
            }
            double x[3];
            rdsph_lat_pos(L, (size_t)g, x);
            const int ax = ff / 2;
            const double s = ff % 2 ? x[ax] - c->hi[ax] : c->lo[ax] - x[ax];
            off += 2 * s * c->face[ff].value[sp] / D[g];
        }
        if (dead) {
            D[g] = 0.0;
            continue;
        }
        if (off != 0 && !(f >= 0 && c->face[f].has[sp])) { /* a fixed face's value decides */
            sc->open_faces = 1;                            /* the bulk books what crosses it */
            if (sc->nfluxg[sp] % 1024 == 0) {
                const size_t cap = sc->nfluxg[sp] + 1024;
                long *ng = realloc(sc->fluxg[sp], sizeof(long) * cap);
                double *no = ng ? realloc(sc->fluxoff[sp], sizeof(double) * cap) : NULL;
                if (ng)
                    sc->fluxg[sp] = ng;
                if (!ng || !no) {
                    ok = 0;
                    break;
                }
                sc->fluxoff[sp] = no;
            }
            sc->fluxg[sp][sc->nfluxg[sp]] = g;
            sc->fluxoff[sp][sc->nfluxg[sp]++] = off;
        }
        if (f < 0 || !c->face[f].has[sp] || D[g] <= 0.0)
            continue; /* beyond an insoluble particle a fixed face holds nothing */
        sc->open_faces = 1;
        ok = fix_push(&l, g, c->face[f].value[sp], -1 - f) == 0;
    }
    sc->fix[sp] = l.i;
    sc->fixval[sp] = l.v;
    sc->fixsrc[sp] = l.src;
    sc->nfix[sp] = l.n;
    /* a particle in two reservoirs keeps the later one's value */
    sc->held[sp] = ok ? calloc(L->np, 1) : NULL;
    if (!sc->held[sp])
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the reservoirs of '%s'",
                             S->name);
    for (size_t q = 0; q < sc->nfix_interior[sp]; q++)
        sc->held[sp][l.i[q]] = 1;
    return 0;
}

/* Lattice, generated geometry and phase map of case c. */
static int geometry_build(const rdsph_case *c, rdsph_lattice *L, rdsph_geometry *geo,
                          size_t *nphase, rdsph_par *par, rdsph_err *err)
{
    if (rdsph_lattice_init(L, c->dim, c->n, c->dx, c->lo, c->kernel))
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the lattice");
    rdsph_lattice_periodic(L, c->periodic);
    int rc = rdsph_geometry_init(geo, c, L, RDSPH_GEO_PHASES, err);
    if (rc)
        return rc;
    if (par && par->size > 1 && (rc = rdsph_scene_decompose(par, c, L, geo, err)))
        return rc;
    rdsph_geometry_rasterise(geo, L);
    double cnt[RDSPH_MAXPH] = {0}, all[RDSPH_MAXPH];
    for (size_t i = L->w0; i < L->w1; i++)
        if (rdsph_lat_interior(L, i) && rdsph_par_owns(L, (long)i))
            cnt[L->phase[i]]++;
    rdsph_par_sum(L, cnt, all, RDSPH_MAXPH); /* over the ranks */
    for (int p = 0; p < RDSPH_MAXPH; p++)
        nphase[p] = (size_t)all[p];
    return 0;
}

void rdsph_shared_fini(rdsph_shared *sh)
{
    for (int k = 0; k < sh->nbands; k++) {
        rdsph_band *b = sh->band[k].b;
        free(b->idx), free(b->src), free(b->flip), free(b->map), free(b->A), free(b->nrm);
        free(b->ell), free(b->As);
        free(b->avg), free(b->blk), free(b->be0), free(b->bits);
        free(b->cut_e), free(b->cut_m);
        free(b);
    }
    if (sh->built) {
        rdsph_geometry_fini(&sh->geo);
        rdsph_lattice_fini(&sh->L);
    }
    free(sh->key);
    memset(sh, 0, sizeof *sh);
}

/* Does an exchange read the concentration at the wall somewhere: a
 * one-sided interface with a slot species that diffuses and is not held at
 * a particle next to the other phase (band_wall.c, exchange.c)? */
static int reads_wall(const rdsph_scene *sc)
{
    const rdsph_case *c = sc->c;
    const rdsph_lattice *L = &sc->L;
    if (!c->exchange_reads_wall)
        return 0;
    for (int k = 0; k < c->nif; k++) {
        const rdsph_interface *f = &c->ifc[k];
        if (f->sides == 3 || !f->sides)
            continue;
        const int carry = f->sides == 1 ? f->ph[0] : f->ph[1], other = f->ph[f->sides == 1];
        for (int a = 0; a < f->plugin->model.nslots; a++) {
            const int sp = f->slot_species[a];
            if (!(rdsph_model_reads(f->plugin, a) & RDSPH_READS_C))
                continue; /* its source does not see C (Neumann) */
            for (size_t i = L->w0; i < L->w1; i++) {
                if (L->phase[i] != carry || !(sc->D[sp][i] > 0) || sc->held[sp][i] ||
                    !rdsph_lat_interior(L, i))
                    continue;
                for (int q = 0; q < L->st.n; q++)
                    if (L->phase[(long)i + L->st.off[q]] == other)
                        return 1;
            }
        }
    }
    return 0;
}

int rdsph_scene_init(rdsph_scene *sc, const rdsph_case *c, rdsph_shared *shared, rdsph_err *err)
{
    return rdsph_scene_init_par(sc, c, shared, NULL, err);
}

int rdsph_scene_init_par(rdsph_scene *sc, const rdsph_case *c, rdsph_shared *shared, rdsph_par *par,
                         rdsph_err *err)
{
    memset(sc, 0, sizeof *sc);
    sc->c = c;
    sc->nsp = c->nsp;
    sc->implicit = c->implicit;
    int rc = 0;
    if (shared && c->geometry_key && (!shared->built || !strcmp(shared->key, c->geometry_key))) {
        if (!shared->built) {
            if ((rc = geometry_build(c, &shared->L, &shared->geo, shared->nphase, NULL, err))) {
                rdsph_geometry_fini(&shared->geo);
                rdsph_lattice_fini(&shared->L);
                return rc;
            }
            shared->key = rdsph_strdup(c->geometry_key);
            shared->built = 1;
            shared->geometry_builds++;
        }
        sc->L = shared->L; /* borrowed: the arrays stay the shared object's */
        sc->geo = shared->geo;
        memcpy(sc->nphase, shared->nphase, sizeof sc->nphase);
        sc->shared = shared;
        sc->borrowed = 1;
    } else if ((rc = geometry_build(c, &sc->L, &sc->geo, sc->nphase, par, err)))
        return rc;
    if ((rc = rdsph_geometry_init(&sc->regions, c, &sc->L, RDSPH_GEO_REGIONS, err)))
        return rc;
    unsigned char *mask = calloc(sc->L.np, 1);
    if (!mask)
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory");
    for (int sp = 0; sp < c->nsp && !rc; sp++)
        rc = species_init(sc, sp, mask, err);
    free(mask);
    if (!rc)
        rc = rdsph_scene_volumes(sc, err);
    /* what the ranks' windows hold decides for all of them */
    sc->open_faces = rdsph_par_any(&sc->L, sc->open_faces);
    /* time.exchange: auto is SDIRK2 in a Strang splitting (second order in
     * dt) unless an exchange reads the wall, whose reconstruction wants the
     * band in step with the flux (Lie order, backward Euler) */
    sc->exchange_scheme = c->exchange_scheme;
    if (!rc && sc->exchange_scheme == RDSPH_EXCHANGE_AUTO)
        sc->exchange_scheme =
            rdsph_par_any(&sc->L, reads_wall(sc)) ? RDSPH_EXCHANGE_EULER : RDSPH_EXCHANGE_SDIRK2;
    return rc;
}

void rdsph_scene_fini(rdsph_scene *sc)
{
    for (int sp = 0; sp < RDSPH_MAXSP; sp++) {
        free(sc->D[sp]), free(sc->fix[sp]), free(sc->fixval[sp]), free(sc->fixsrc[sp]);
        free(sc->fluxg[sp]), free(sc->fluxoff[sp]);
        free(sc->held[sp]);
        int mapped = 0;
        for (int k = 0; k < RDSPH_MAXSP; k++)
            mapped |= sc->vmap[k] && sc->vol[sp] == sc->vmap[k];
        if (!mapped)
            free(sc->vol[sp]);
    }
    for (int k = 0; k < RDSPH_MAXSP; k++)
        free(sc->vmap[k]);
    rdsph_geometry_fini(&sc->regions);
    if (!sc->borrowed) {
        rdsph_geometry_fini(&sc->geo);
        rdsph_lattice_fini(&sc->L);
    }
    memset(sc, 0, sizeof *sc);
}

int rdsph_scene_surface_diffusion(const rdsph_scene *sc, int k)
{
    const rdsph_interface *f = &sc->c->ifc[k];
    for (int a = 0; a < f->plugin->model.nslots; a++)
        if (sc->c->sp[f->slot_species[a]].Ds[k] > 0)
            return 1;
    return 0;
}
