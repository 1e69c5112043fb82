/* case.h — a validated case: the YAML case file (docs/case-format.md)
 * checked against the schema, plugins resolved, defaults and overrides
 * applied.  Everything downstream reads this struct, never the YAML. */
#ifndef RDSPH_CASE_H
#define RDSPH_CASE_H

#include <rdsph/model.h>

#include "../lattice/lattice.h"
#include "../plugin/plugin.h"
#include "../util.h"
#include "expr.h"
#include "node.h"

#define RDSPH_MAXPH       8  /* phases */
#define RDSPH_MAXSP       16 /* species */
#define RDSPH_MAXIF       8  /* interfaces */
#define RDSPH_MAXRES      8  /* reservoirs */
#define RDSPH_MAXRXN      8  /* bulk reactions */
#define RDSPH_NAMELEN     64
#define RDSPH_MAX_OUTPUTS 4096 /* output times of one run, t = 0 included */
#define RDSPH_MAX_STEPS   1e9  /* time steps of one run */

/* a box face: a mirror, no flux, held concentrations (value), or a
 * prescribed flux into the domain (value: mass per area per time; no-flux
 * for species it does not list), or periodic (with the opposite face: the
 * ghost frame beyond it is the other side's particles) */
enum {
    RDSPH_FACE_SYMMETRY,
    RDSPH_FACE_NOFLUX,
    RDSPH_FACE_FIXED,
    RDSPH_FACE_FLUX,
    RDSPH_FACE_PERIODIC
};
enum {
    RDSPH_SHAPE_ALL,
    RDSPH_SHAPE_BOX,
    RDSPH_SHAPE_SPHERE,
    RDSPH_SHAPE_SHELL,
    RDSPH_SHAPE_CYLINDER,
    RDSPH_SHAPE_HALFSPACE,
    RDSPH_SHAPE_UNION,
    RDSPH_SHAPE_DIFFERENCE,
    RDSPH_SHAPE_IMAGE,
    RDSPH_SHAPE_POROUS
};
enum { RDSPH_POROUS_BLOBS, RDSPH_POROUS_SPHERES };
enum { RDSPH_SURFDIFF_DIFFUSE, RDSPH_SURFDIFF_TANGENTIAL, RDSPH_SURFDIFF_CONSISTENT };
enum { RDSPH_REF_NONE, RDSPH_REF_CYLINDER, RDSPH_REF_KINETICS };
/* the implicit exchange's scheme; auto: SDIRK2 unless an exchange reads the
 * wall (then backward Euler, docs/method.md), resolved in the scene;
 * coupled: a rate inside bulk diffusion's RKL2 stages (exchange_rate.c) */
enum { RDSPH_EXCHANGE_EULER, RDSPH_EXCHANGE_SDIRK2, RDSPH_EXCHANGE_AUTO, RDSPH_EXCHANGE_COUPLED };

typedef struct rdsph_shape {
    int kind, invert;
    double c[3], r0, r1, lo[3], hi[3], n[3]; /* centre, radii, box, normal */
    int axis;                                /* cylinder axis 0..2 */
    int nkids;
    struct rdsph_shape *kids;
    /* image: voxel labels over [vlo, vhi] (default the domain box) */
    unsigned char *vox;
    char *file; /* image: the file it was read from */
    int vd[3];
    /* porous generator */
    int gen;
    double porosity, feature;
    unsigned long seed;
} rdsph_shape;

typedef struct rdsph_species {
    char name[RDSPH_NAMELEN];
    double D[RDSPH_MAXPH]; /* bulk diffusivity per phase, length^2/time */
    int soluble[RDSPH_MAXPH];
    int surface_only;       /* no bulk: Gamma on interfaces alone (insoluble everywhere) */
    double C0[RDSPH_MAXPH]; /* initial bulk concentration per phase */
    rdsph_expr *C0expr;     /* or an expression of position (all phases) */
    int nreg;               /* initial values by region, applied in order */
    rdsph_shape *reg;
    double *regval;
    double Ds[RDSPH_MAXIF];          /* surface diffusivity per interface */
    double G0[RDSPH_MAXIF];          /* initial surface concentration per interface */
    rdsph_expr *G0expr[RDSPH_MAXIF]; /* or expressions of position */
    double cmin;           /* run stops if C < cmin; NAN: relative to the scale (scene.h) */
    char *C0file, *G0file; /* where 'initial' and 'initial_surface' are */
    int C0line, C0col, G0line, G0col; /* (file NULL: not given) */
} rdsph_species;

/* Where a value was given (the case file, or an override "--set K=V"), for
 * refusals made after the case is loaded; file empty: not given. */
typedef struct rdsph_pos {
    char file[512];
    int line, col;
} rdsph_pos;

typedef struct rdsph_interface {
    char name[RDSPH_NAMELEN];
    int ph[2];
    rdsph_plugin *plugin;
    int slot_species[RDSPH_MODEL_MAX_SLOTS]; /* species index mapped to each model slot */
    double params[RDSPH_MODEL_MAX_PARAMS];
    int sides;     /* bit 0: phase ph[0] side carries the band, bit 1: ph[1] */
    int line, col; /* where the case file gives it */
} rdsph_interface;

/* A homogeneous reaction inside a phase: a bulk model (RDSPH_MODEL_BULK). */
typedef struct rdsph_reaction {
    char name[RDSPH_NAMELEN];
    int ph; /* the phase it runs in */
    rdsph_plugin *plugin;
    int slot_species[RDSPH_MODEL_MAX_SLOTS];
    double params[RDSPH_MODEL_MAX_PARAMS];
} rdsph_reaction;

typedef struct rdsph_face {
    int kind;
    double value[RDSPH_MAXSP];
    int has[RDSPH_MAXSP];
} rdsph_face;

typedef struct rdsph_reservoir {
    char name[RDSPH_NAMELEN];
    rdsph_shape shape;
    double value[RDSPH_MAXSP];
    int has[RDSPH_MAXSP];
} rdsph_reservoir;

/* time.bulk: forward Euler at its stable step, SDIRK2 (implicit), RKL2 */
enum { RDSPH_BULK_EXPLICIT, RDSPH_BULK_SDIRK2, RDSPH_BULK_RKL2 };

typedef struct rdsph_case {
    char *file;
    char description[256];
    int dim;
    double dx;
    int kernel;
    double lo[3], hi[3];
    int n[3];              /* particles per axis (n[2] = 1 in 2D) */
    rdsph_face face[6];    /* x-, x+, y-, y+, z-, z+ */
    int periodic;          /* bit a: axis a's faces are periodic */
    rdsph_pos periodic_at; /* where the first periodic face is given */
    int nph;
    char phase[RDSPH_MAXPH][RDSPH_NAMELEN];
    rdsph_pos phase_at[RDSPH_MAXPH]; /* where 'phases' names each */
    int ngeo;
    rdsph_shape *geo;
    int *geo_phase;
    int nsp;
    rdsph_species sp[RDSPH_MAXSP];
    int nif;
    rdsph_interface ifc[RDSPH_MAXIF];
    int nres;
    rdsph_reservoir res[RDSPH_MAXRES];
    int nrx;
    rdsph_reaction rx[RDSPH_MAXRXN];
    double temperature; /* kelvin, for mechanisms' Arrhenius rates (NAN: not given) */
    rdsph_pos end_at, dt_at, safety_at, exchange_at, time_at, surfdiff_at, bulk_at,
        tol_at;       /* time.*, for refusals */
    char notes[1024]; /* what the plan says of the case as given (a shape clipped ...) */
    double t_end, dt, safety;
    double tolerance; /* time.tolerance: the exchange's error on Gamma at the end (0: off) */
    int tolerance_given;
    int dt_auto, implicit, allow_switch, surfdiff_mode, threads;
    int bulk_implicit;       /* time.bulk: RDSPH_BULK_* (effects/bulk_implicit.c) */
    int bulk_auto;           /* time.bulk: auto (the default) chose it (time.c) */
    char bulk_why[320];      /* ... and why, for the plan (empty: nothing to say) */
    int surf_refill;         /* time.surface_positivity: refill (surface_positive.c), or report */
    int exchange_scheme;     /* RDSPH_EXCHANGE_*: backward Euler, or SDIRK2 with Strang splitting */
    int multirate;           /* time.multirate: slow effects at their own step (default 1) */
    int mr_window;           /* time.multirate_window: RKL2 stretches windows to it (16) */
    int exchange_reads_wall; /* time.exchange_reads: wall (1, default) or particle (0) */
    int walls_cut;           /* domain.walls: cut (1, default: cut cells' volumes), staircase (0),
                                or weighted (2: cut cells, and the pairs beside bare curved walls
                                weighted, effects/bulk_curved.c) */
    double
        checkpoint_every; /* time.checkpoint_every: wall seconds between state outputs (0: off) */
    int newton_max;
    double newton_tol;
    int nout;
    double *tout;
    char *outfile;
    int out_C, out_G, out_area;
    /* output.reference: the analytic or ODE reference the output carries
     * (RDSPH_REF_*); where it was given, for errors about it */
    int reference, ref_line, ref_col;
    int zlevel;          /* output.compression: deflate level 0..9 (default 1) */
    double series_every; /* output.series_every: time between series rows (0: every step) */
    char *resolved;      /* the case as YAML with the overrides applied */
    char *effective;     /* every effective value, defaults included, as YAML */
    char *geometry_key;  /* the geometry-defining sections as text: equal keys share
                            lattice, phases, bands (rdsph compare) */
} rdsph_case;

/* Load, override, validate and resolve a case file.  overrides are
 * "KEY=VALUE" strings.  On failure returns RDSPH_EINPUT with a message that
 * starts FILE:LINE:COL: error:. */
int rdsph_case_load(rdsph_case *c, const char *file, const char *text, const char *const *overrides,
                    int noverrides, rdsph_err *err);
void rdsph_case_fini(rdsph_case *c);

/* The model of the case's interface, else bulk reaction, named name, and
 * its parameters; NULL when the case has none of that name. */
rdsph_plugin *rdsph_case_entry_model(const rdsph_case *c, const char *name, const double **params);

/* The same with a variant of the case file's `variants:` section applied
 * (after overrides, before vsets: the command line's KEY=VALUE settings of
 * the variant), as rdsph compare runs it.  variant NULL: none. */
int rdsph_case_load_variant(rdsph_case *c, const char *file, const char *text,
                            const char *const *overrides, int noverrides, const char *variant,
                            const char *const *vsets, int nvsets, rdsph_err *err);

/* The variants a case file declares, checked: a list of {name: NAME, set:
 * {KEY: VALUE, ...}} with names valid (rdsph_name_valid) and unique.  Up
 * to max names are copied into names (NULL: count only); returns the count
 * in *n. */
int rdsph_case_variants(const char *file, const char *text, char (*names)[RDSPH_NAMELEN], int max,
                        int *n, rdsph_err *err);

void rdsph_shape_fini(rdsph_shape *s);

int rdsph_case_species_index(const rdsph_case *c, const char *name);
int rdsph_case_phase_index(const rdsph_case *c, const char *name);

#endif
