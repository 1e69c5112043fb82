/* sim.h — the simulation state and the plan.  The plan decides, from the
 * scene alone, which effects run and which fields exist; only those fields
 * are allocated (DESIGN: "simulate only the effects a scene calls for"). */
#ifndef RDSPH_SIM_H
#define RDSPH_SIM_H

#include <stdio.h>

#include "case/case.h"
#include "lattice/lattice.h"

enum {
    RDSPH_OP_BULK_DIFFUSION,
    RDSPH_OP_INTERFACE_BAND,
    RDSPH_OP_NORMALS,
    RDSPH_OP_SURFACE_AVERAGE,
    RDSPH_OP_SURFACE_DIFFUSION,
    RDSPH_OP_EXCHANGE,
    RDSPH_OP_RESERVOIR,
    RDSPH_OP_GHOSTS,
    RDSPH_NOPS
};
extern const char *const rdsph_op_names[RDSPH_NOPS];

/* The interface band of one interface: particles with |grad c| > 0 on the
 * sides that carry it.  Entries [0, nbi) are interior particles, the rest
 * mirror images of them in the ghost frame. */
typedef struct rdsph_band {
    size_t nb, nbi;
    long *idx;           /* particle index */
    long *src;           /* ghost entries: band index of the mirror source */
    unsigned char *flip; /* ghost entries: axes reflected (bit d) */
    int *map;            /* particle -> band index or -1 (np entries) */
    double *A;           /* area A_i = |grad c_i| V_i (eq. 7), doubled one-sided */
    double *nrm;         /* averaged normals (dim*nb), only for tangential mode */
    int ns;              /* model slots */
    double *m[16];       /* surface mass per slot (the conserved state) */
    double *G[16];       /* surface concentration per slot (eq. 11 average) */
    int diffuse[16];     /* slot has surface diffusion */
    double Ds[16];
    double *grad, *lam, *dm; /* surface-diffusion scratch, only if any diffuse */
    double onesided;         /* 2 if one side carries the band, else 1 */
} rdsph_band;

typedef struct rdsph_sim {
    rdsph_case *c;
    rdsph_lattice L;
    int nsp;
    double *C[RDSPH_MAXSP]; /* bulk concentration (np) */
    double *D[RDSPH_MAXSP]; /* diffusivity per particle (np); 0 if insoluble */
    int bulk[RDSPH_MAXSP];  /* plan: species has bulk diffusion */
    double *W[RDSPH_MAXSP]; /* fast path: sum of lap over neighbours with D > 0 */
    long *gen[RDSPH_MAXSP]; /* particles needing the general (non-uniform) path */
    size_t ngen[RDSPH_MAXSP];
    long *fix[RDSPH_MAXSP]; /* Dirichlet particles (reservoirs, fixed-face ghosts) */
    double *fixval[RDSPH_MAXSP];
    size_t nfix[RDSPH_MAXSP];
    size_t nfix_interior[RDSPH_MAXSP]; /* first entries are interior particles */
    unsigned char *held[RDSPH_MAXSP];  /* 1 at interior Dirichlet particles */
    int open_faces;                    /* any fixed face */
    /* Dirichlet corrections (boundaries.c): free particle i next to a fixed
     * particle j sees C_j* = C0 + beta (C0 - C_i), which puts C0 exactly on
     * the boundary between them; per particle, the sum of w over its fixed
     * neighbours and of w C0, applied as dC_i/dt += sum w C0 - C_i sum w. */
    size_t ndir[RDSPH_MAXSP];
    long *dir_i[RDSPH_MAXSP];
    double *dir_w[RDSPH_MAXSP], *dir_c0[RDSPH_MAXSP];
    double *scratch; /* np doubles */
    rdsph_band band[RDSPH_MAXIF];
    int has_band[RDSPH_MAXIF];
    int need_normals;
    double t, dt;
    long step;
    const char *dt_limit; /* which constraint sets dt */
    double dt_bulk, dt_surf, dt_exch;
    double mass0[RDSPH_MAXSP], inflow[RDSPH_MAXSP];
    long ops[RDSPH_NOPS]; /* how many times each operator ran */
    int newton_iters_max;
    long newton_iters_total;
    int use_naive; /* run the *_naive kernels (tests) */
    int implicit;
    size_t nphase[RDSPH_MAXPH];
    /* failure report */
    char fail[1024];
} rdsph_sim;

/* Build the state for a validated case: lattice, geometry, plan, initial
 * data.  On failure returns a code with err set. */
int rdsph_sim_init(rdsph_sim *s, rdsph_case *c, rdsph_err *err);
void rdsph_sim_fini(rdsph_sim *s);

/* Print the plan (effects and fields, particle counts, memory, dt). */
void rdsph_sim_print_plan(const rdsph_sim *s, FILE *f);
/* Estimated bytes of the state. */
double rdsph_sim_memory(const rdsph_case *c, const rdsph_sim *s);

/* Advance one step of size dt.  Returns 0, or RDSPH_ENUMERIC with s->fail
 * naming species, particle, time, dt and the effect. */
int rdsph_sim_step(rdsph_sim *s, double dt);

/* Total bulk and surface mass of a species over interior particles. */
void rdsph_sim_mass(const rdsph_sim *s, int sp, double *bulk, double *surf, double *area);

/* ---- effects (core/effects/, one file each) ---- */
void rdsph_bulk_diffusion(rdsph_sim *s, int sp, double dt);
void rdsph_bulk_diffusion_naive(rdsph_sim *s, int sp, double dt);
int rdsph_interface_band_build(rdsph_sim *s, int k, rdsph_err *err);
void rdsph_interface_normals(rdsph_sim *s, int k);
void rdsph_surface_average(rdsph_sim *s, int k);
void rdsph_surface_average_naive(rdsph_sim *s, int k);
void rdsph_surface_diffusion(rdsph_sim *s, int k, double dt);
void rdsph_surface_diffusion_naive(rdsph_sim *s, int k, double dt);
int rdsph_exchange(rdsph_sim *s, int k, double dt, int implicit);
void rdsph_boundaries_fill(rdsph_sim *s);
void rdsph_band_ghosts(rdsph_sim *s, int k);
void rdsph_reservoirs_apply(rdsph_sim *s);
int rdsph_dirichlet_build(rdsph_sim *s, int sp, const int *src, rdsph_err *err);
/* Rates at Dirichlet particles are zero; free neighbours get the correction. */
void rdsph_dirichlet_rates(rdsph_sim *s, int sp, double *out);
void rdsph_dirichlet_apply(rdsph_sim *s, int sp, double dt);

/* Stability limits of the discrete operators. */
double rdsph_bulk_dt_limit(const rdsph_sim *s);
double rdsph_surface_dt_limit(rdsph_sim *s, int k);
double rdsph_exchange_dt_limit(rdsph_sim *s, int k);

#endif
