/* scene.h — what the case describes, on the lattice, before anything
 * evolves: the lattice and its phase map (geometry rasterised), each
 * species' diffusivity per particle, the Dirichlet particles (reservoirs
 * and fixed faces), and the interface bands (built by the interface-band
 * effect, static).  The scene is built once from a read-only case; the plan
 * reads it to decide which effects run.  Private to the core. */
#ifndef RDSPH_SCENE_H
#define RDSPH_SCENE_H

#include <stdint.h>

#include <rdsph/model.h>

#include "../case/case.h"
#include "../geometry/geometry.h"
#include "../lattice/lattice.h"
#include "../par/par.h"

/* round-off, relative to a species' scale: the default floor of C and Gamma */
#define RDSPH_ROUNDOFF 1e-10

/* The interface band of one interface: particles with |grad c| > 0 on the
 * sides that carry it.  Entries [0, nbi) are interior particles, the rest
 * mirror images of them in the ghost frame. */
typedef struct rdsph_band {
    size_t nb, nbi;
    long *idx;           /* particle index */
    long *src;           /* ghost entries: band index of the mirror source */
    unsigned char *flip; /* ghost entries: axes reflected (bit d) */
    int *map;            /* particle -> band index or -1 (np entries) */
    double *A;           /* area A_i = |grad c_i| V_i, eq. (7) */
    double *nrm;         /* averaged normals (3 nb), tangential surface diffusion only */
    double *ell;         /* one-sided: C_i = C_wall + ell_i (F/D), nbi (band_wall.c), or NULL */
    double *As;          /* one-sided: the bulk's sink area (band_wall.c), nbi, or NULL */
    long ell_unresolved; /* band particles with no wall along their normal (ell = 0) */
    double *avg;         /* nbi: 1 / sum_j W_ij A_j of eq. (11) (self included) */
    /* The band's pairs a thin wall cuts (interface_band.c): the interior
     * entries whose band neighbours are not all connected to them through
     * the carrying phase (ascending), with their masks of cut stencil
     * entries (2 words each); eq. (9)-(11) and the normals skip those pairs */
    long ncut, npaircut;
    long *cut_e;
    uint64_t *cut_m;
    /* The band's blocks for the row-vectorised sweeps (eq. (9)-(11)): the
     * lattice's particles in groups of eight consecutive ones that hold
     * interior band entries, each starting at a band particle (blocks do
     * not share a band particle, but a block's last lanes can be the
     * first of the next block's: a sweep writes a block's band lanes
     * only), in tiles of RDSPH_BAND_TILE lattice rows in y within slabs of
     * RDSPH_BAND_SLAB planes in z, each from the slab's bottom plane up, so
     * that the five planes of rows the stencil reads around a tile stay in
     * the core's cache for the next plane.  A block's band entries are
     * consecutive, from be0, in the order of its lanes. */
    size_t nblk;
    long *blk;           /* lattice index of a block's first lane */
    int *be0;            /* band entry of its first band lane */
    unsigned char *bits; /* bit l: lane l is an interior band entry */
    int onesided;        /* one side of the interface carries the band */
    /* a distributed run's totals over the ranks (the plan's counts), or 0 */
    size_t nall;
    long unresolved_all;
    int cached; /* owned by an rdsph_shared, not by its effect */
} rdsph_band;

/* What cases with one geometry share (rdsph compare: variants that change
 * only species, interfaces, models, time or output): the lattice with its
 * phase map and stencil weights, the generated geometry and the interface
 * bands with their areas.  Built on first use and counted. */
#define RDSPH_SHARED_MAXBANDS 64
typedef struct rdsph_shared {
    char *key; /* geometry key (rdsph_case.geometry_key) of what is held */
    int built;
    rdsph_lattice L;
    rdsph_geometry geo;
    size_t nphase[RDSPH_MAXPH];
    int nbands;
    struct {
        int ph0, ph1, sides, normals, wall; /* wall: built with the wall's leads */
        rdsph_band *b;
    } band[RDSPH_SHARED_MAXBANDS];
    long geometry_builds, band_builds; /* how many times each was built */
} rdsph_shared;

void rdsph_shared_fini(rdsph_shared *sh);

typedef struct rdsph_scene {
    const rdsph_case *c;
    rdsph_geometry geo;     /* the phase geometry (generated voxels live here) */
    rdsph_geometry regions; /* the initial regions' and reservoirs' shapes */
    rdsph_lattice L;
    size_t nphase[RDSPH_MAXPH]; /* interior particles per phase */
    int nsp;
    double *D[RDSPH_MAXSP]; /* diffusivity per particle; 0 if insoluble or no-flux ghost */
    /* positivity (sim.c): each species' concentration scale and floor, and
     * the floor of each interface slot's Gamma; a value in [floor, 0) is
     * round-off and set to zero, one below the floor stops the run */
    double cscale[RDSPH_MAXSP], cmin[RDSPH_MAXSP]; /* by default cmin = -RDSPH_ROUNDOFF cscale */
    double gmin[RDSPH_MAXIF][RDSPH_MODEL_MAX_SLOTS], gscale[RDSPH_MAXIF][RDSPH_MODEL_MAX_SLOTS];
    /* cut cells (volumes.c): each particle's volume over V, or NULL (all
     * 1); vol[sp] the same with species sp's stability floor (often vf) */
    double *vf, *vol[RDSPH_MAXSP];
    double *vmap[RDSPH_MAXSP];   /* the volumes of each class map (volumes.c); vf is one of them */
    double ncut, cut_lo, cut_hi; /* particles with their own volume, its range over V */
    /* Dirichlet particles: interior reservoir particles first, then
     * fixed-face ghosts; src is the reservoir index r or -1 - face */
    long *fix[RDSPH_MAXSP];
    double *fixval[RDSPH_MAXSP];
    /* flux faces: ghosts that mirror their source plus offset, the linear
     * continuation of the profile whose gradient lets q in (2 s q / D, s
     * the ghost's distance beyond the face) */
    long *fluxg[RDSPH_MAXSP];
    double *fluxoff[RDSPH_MAXSP];
    size_t nfluxg[RDSPH_MAXSP];
    int *fixsrc[RDSPH_MAXSP];
    size_t nfix[RDSPH_MAXSP], nfix_interior[RDSPH_MAXSP];
    unsigned char *held[RDSPH_MAXSP]; /* 1 at interior Dirichlet particles */
    int open_faces;                   /* any fixed face */
    /* resolved options */
    int implicit;        /* implicit exchange (may be switched on by time.allow_switch) */
    int exchange_scheme; /* RDSPH_EXCHANGE_EULER or _SDIRK2: time.exchange resolved */
    int naive;           /* plan the *_naive twins (tests, benchmarks) */
    const rdsph_band *band[RDSPH_MAXIF]; /* set by the plan from the band effect */
    /* the sharp sink of interface k for species sp where the weighted
     * pairs beside its wall change it (bulk_curved.c), nbi entries, else
     * NULL (the band's As): published by species sp's bulk diffusion */
    const double *sink[RDSPH_MAXSP][RDSPH_MAXIF];
    /* time.exchange: coupled: interface k's exchange, published for the
     * RKL2 stages of its species' bulk diffusion (exchange_rate.c), else NULL */
    void *couple[RDSPH_MAXIF];
    rdsph_shared *shared; /* geometry and bands borrowed from here, or NULL */
    int borrowed;         /* L and geo belong to shared */
} rdsph_scene;

/* Build the scene of a validated case: lattice, geometry, diffusivities,
 * Dirichlet lists.  No field of the state is allocated here.  With shared
 * (may be NULL), the lattice and geometry come from it when its key is the
 * case's (built into it on first use); the case that built it must outlive
 * every scene that borrows from it. */
int rdsph_scene_init(rdsph_scene *sc, const rdsph_case *c, rdsph_shared *shared, rdsph_err *err);
/* The same on the ranks of a distributed run (par opened, rdsph_par_open:
 * the slabs are chosen here, decompose.c, and the scene holds this rank's
 * window of planes only); par NULL or of one rank: rdsph_scene_init. */
int rdsph_scene_init_par(rdsph_scene *sc, const rdsph_case *c, rdsph_shared *shared, rdsph_par *par,
                         rdsph_err *err);
/* Particle i's volume over V in the volumes vol (sc->vol[sp]): 1 without cut cells. */
static inline double rdsph_vol(const double *vol, long i)
{
    return vol ? vol[i] : 1.0;
}

/* volumes.c: the volumes of the particles where a wall cuts the lattice
 * (sc->vf, sc->vol; left NULL with domain.walls: staircase). */
int rdsph_scene_volumes(rdsph_scene *sc, rdsph_err *err);
/* decompose.c: choose the slabs from the geometry (before the phase map)
 * and narrow the lattice to this rank's window. */
int rdsph_scene_decompose(rdsph_par *par, const rdsph_case *c, rdsph_lattice *L,
                          const rdsph_geometry *geo, rdsph_err *err);
void rdsph_scene_fini(rdsph_scene *sc);

/* Slots of interface k's model (the band itself does not depend on them). */
static inline int rdsph_scene_slots(const rdsph_scene *sc, int k)
{
    return sc->c->ifc[k].plugin->model.nslots;
}

/* Any slot species of interface k is mobile on its surface. */
int rdsph_scene_surface_diffusion(const rdsph_scene *sc, int k);

#endif
