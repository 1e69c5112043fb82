/* sim.h — a simulation: the scene (static), the plan (the effects that
 * run, in order, each owning its state) and the evolving fields.  The plan
 * comes from the scene alone, and only the fields and operators it names
 * are allocated (DESIGN: "simulate only the effects a scene calls for"). */
#ifndef RDSPH_SIM_H
#define RDSPH_SIM_H

#include <stdio.h>

#include "../effects/effect.h"

/* the scene's effects at most: per interface its band, surface diffusion,
 * exchange and up to three averages (before each and at outputs) */
#define RDSPH_PLAN_MAX (4 + RDSPH_MAXSP + 6 * RDSPH_MAXIF + RDSPH_MAXRXN)

/* One planned effect: a type applied to a target. */
typedef struct rdsph_effect {
    const rdsph_effect_type *type;
    int target; /* species or interface index, 0 for the scene */
    void *state;
    long runs; /* steps applied (set-up effects: 1 once built) */
    /* Multirate: 1 = every step; m > 1 = every m-th step with the m steps'
     * dt; 0 = only when the state is synchronised (outputs, the end).
     * Time not yet applied is `pending`; rdsph_sim_sync applies it. */
    int every;
    int due;       /* steps since it last ran (multirate: into its window) */
    int multirate; /* surface diffusion or the average that goes with it */
    /* Multirate windows are symmetric (docs/method.md): a window of `win`
     * steps opens with half its time and closes with the other half,
     * merged with the next window's opening half; `pending` is the time
     * not yet applied (negative: applied ahead), `wsync` 1 when the window
     * ends where the caller synchronises (rdsph_sim_target). */
    int win, wsync;
    double pending;
    double seconds;       /* wall time of its applications so far */
    double setup_seconds; /* wall time of its set-up: its state, and its dt limit */
    /* Strang splitting of the exchange: applied first in each step over
     * the half step left from the previous one (`pending`) and the first
     * half of this one, so E(h/2) T(h) E(h/2) costs one application a
     * step; rdsph_sim_sync applies the closing half. */
    int strang;
} rdsph_effect;

typedef struct rdsph_plan {
    int n, overflow; /* overflow: more effects than RDSPH_PLAN_MAX (an internal error) */
    rdsph_effect e[RDSPH_PLAN_MAX];
} rdsph_plan;

/* Decide the effects of a scene, in step order, allocating nothing. */
void rdsph_plan_build(rdsph_plan *p, const rdsph_scene *sc);
/* Allocate the instances in plan order; the interface-band instances are
 * published in sc->band for the band operators planned after them. */
int rdsph_plan_alloc(rdsph_plan *p, rdsph_scene *sc, rdsph_err *err);
void rdsph_plan_free(rdsph_plan *p);
/* The plan's reads against its writes (RDSPH_F_* of each type): every
 * field an effect reads is there (the initial state's, or written at
 * set-up by an effect before it: an interface's areas by its band), and a
 * derived field (G of m, the ghost frame of C) is not read after what it
 * derives from changed, going round the step; RDSPH_EFAIL naming the
 * effects, else 0. */
int rdsph_plan_check(const rdsph_plan *p, const rdsph_scene *sc, rdsph_err *err);
/* One line per effect: "  3. bulk-diffusion[A]  reads C, writes C  (detail)". */
/* Run surface diffusion (and the average that goes with it) every m-th
 * step, with a second-order method of the given stages (2: Heun, >= 3:
 * RKL2). */
void rdsph_plan_multirate(rdsph_plan *p, int m, int stages);
void rdsph_plan_print(const rdsph_plan *p, const rdsph_scene *sc, FILE *f);
/* The plan's name of effect i, "bulk-diffusion[A]". */
void rdsph_plan_label(const rdsph_plan *p, int i, const rdsph_scene *sc, char *buf, size_t len);
/* The label and when it runs ("surface-average[w] multirate": step,
 * multirate, outputs, strang, set-up): what an output's "plan" attribute
 * lists, one a line, for a restart to find each effect's counters by. */
void rdsph_plan_key(const rdsph_plan *p, int i, const rdsph_scene *sc, char *buf, size_t len);

/* Options chosen at plan time. */
enum { RDSPH_SIM_NAIVE = 1 }; /* plan the *_naive twins */

typedef struct rdsph_sim {
    const rdsph_case *c;
    rdsph_scene sc;
    rdsph_plan plan;
    rdsph_state st;
    rdsph_ctx ctx;
    double dt;
    double t_sync;        /* where the caller next synchronises (rdsph_sim_target) */
    const char *dt_limit; /* which constraint sets dt */
    char dt_limit_buf[256];
    double exch_error; /* the exchange's estimated error at the end when above time.tolerance */
    int multirate;     /* surface diffusion every `multirate` steps (1: single rate) */
    int sd_stages;     /* ... with 1 (forward Euler), 2 (Heun) or >= 3 stages (RKL2) */
    double dt_bulk, dt_surf, dt_exch;
    /* the inflow, and what chemistry converted (effect.h), each followed by
     * the compensations of its sums (rdsph_book) */
    double mass0[RDSPH_MAXSP], inflow[2 * RDSPH_MAXSP];
    double inflow_part[2 * RDSPH_MAXSP]; /* distributed: this rank's share (par.c sums them) */
    double ledger[2 * RDSPH_LEDGER_N];
    double ledger_part[2 * RDSPH_LEDGER_N];
    /* the failure of the last step: filled by the effect, its message then
     * the whole line (species, particle, time, dt and the effect) */
    rdsph_err fail;
    void *api; /* what the C API adds (core/api), or NULL */
    /* the set-up's wall time, and the share of this machine's speed its
     * threads get (rdsph_estimate_share; 1 until measured): the estimates
     * keep costs as on an idle machine, and divide by it */
    double setup_wall, share;
} rdsph_sim;

/* What chemistry converted, as named columns (ledger.c): up to max names
 * and values; returns how many there are (0: no chemistry beyond
 * contract-1 exchange). */
#define RDSPH_LEDGER_NAME 160
#define RDSPH_LEDGER_MAX  1024 /* above the most there can be (8 + 8 models, 16 slots) */
int rdsph_sim_ledger(const rdsph_sim *s, char (*name)[RDSPH_LEDGER_NAME], double *val, int max);
/* The same, printed for the run summary. */
void rdsph_sim_print_ledger(const rdsph_sim *s, FILE *f);

/* Build scene, plan, fields and initial data for a validated case (flags:
 * RDSPH_SIM_*).  On failure returns a code with err set; rdsph_sim_fini is
 * safe afterwards. */
int rdsph_sim_init(rdsph_sim *s, const rdsph_case *c, int flags, rdsph_err *err);
/* The same, borrowing lattice, geometry and bands from shared (may be NULL;
 * see rdsph_scene_init). */
int rdsph_sim_init_shared(rdsph_sim *s, const rdsph_case *c, int flags, rdsph_shared *shared,
                          rdsph_err *err);
void rdsph_sim_fini(rdsph_sim *s);

/* Print the plan (effects, fields, particle counts, memory, dt). */
void rdsph_sim_print_plan(const rdsph_sim *s, FILE *f);
/* Estimated bytes of the state (before the scene exists when s is NULL). */
double rdsph_sim_memory(const rdsph_case *c, const rdsph_sim *s);

/* Advance one step of size dt.  Returns 0, or RDSPH_ENUMERIC with
 * s->fail.message naming species, particle, time, dt and the effect. */
int rdsph_sim_step(rdsph_sim *s, double dt);

/* Called before each step of rdsph_sim_advance_to with the dt it takes and
 * whether it lands on the target; a nonzero return stops there and is
 * returned (the state as it is, not synchronised). */
typedef int (*rdsph_step_hook)(rdsph_sim *s, double dt, int last, void *arg);
/* Step to target (>= the current time), the last step shortened to land
 * on it, then rdsph_sim_sync (advance.c: the one landing rule).  Returns 0,
 * RDSPH_ENUMERIC (s->fail.message), RDSPH_EINPUT for a target behind the
 * current time, or what hook returned. */
int rdsph_sim_advance_to(rdsph_sim *s, double target, rdsph_step_hook hook, void *arg);

/* The time the caller will next call rdsph_sim_sync at (an output, the
 * end): multirate windows are planned to end there.  Without it a window
 * is m steps of s->dt, and a sync inside one applies only what is owed. */
void rdsph_sim_target(rdsph_sim *s, double t);

/* Apply what multirate effects have pending (every > 1 or 0): after it
 * every field is at s->st.t.  The run loop calls it before each output;
 * call it before reading G or m after rdsph_sim_step. */
int rdsph_sim_sync(rdsph_sim *s);

/* Apply plan effect i once over tau, outside the step's order, its
 * multirate window's bookkeeping kept (the calibration's: the state is
 * not used after). */
int rdsph_sim_apply_effect(rdsph_sim *s, int i, double tau);

/* Times the effects named `name` were applied (set-up effects: built). */
long rdsph_sim_runs(const rdsph_sim *s, const char *name);

/* The largest dt below h0 for which the implicit exchange's error at
 * time.end stays within tol (step doubling at the initial state,
 * accuracy.c), or HUGE_VAL when h0 is accurate enough. */
double rdsph_sim_dt_accuracy(rdsph_sim *s, double h0, double tol);

/* The steps a run of the case takes (the run loop's arithmetic). */
long rdsph_sim_planned_steps(const rdsph_sim *s);

/* estimate.c: the wall time of `steps` steps with `outputs` outputs from
 * this machine's cached calibration (NaN, with why, when it has none for
 * an effect of the plan), the file's creation included; store the costs
 * this simulation measured (output_seconds over `outputs` outputs after
 * the first, open_seconds of the file's creation with the first; 0:
 * none); step s for a moment
 * (at least two applications of every effect, about budget seconds) and
 * store what it measured, returning the seconds spent.  The cache
 * directory: rdsph_estimate_cache_path. */
double rdsph_estimate(const rdsph_sim *s, long steps, int outputs, char *why, size_t len);
/* The cache directory the C API's context gives for this thread's calls,
 * before $RDSPH_CACHE_DIR (NULL: none). */
extern _Thread_local const char *rdsph_estimate_dir;
void rdsph_estimate_learn(const rdsph_sim *s, double output_seconds, int outputs,
                          double open_seconds);
double rdsph_estimate_calibrate(rdsph_sim *s, double budget);
/* The share of this machine's speed the threads of s's loops get now, in
 * (0, 1] (estimate.c: a short parallel probe against the fastest this
 * machine has shown; about 40 ms; s NULL: all the threads). */
double rdsph_estimate_share(const rdsph_sim *s);
int rdsph_estimate_cache_path(char *path, size_t len);

/* A simulation on the ranks of an MPI run (par/par.h: par opened with
 * rdsph_par_open; of one rank it is rdsph_sim_init): the slabs chosen and
 * this rank's window built.  distribute.c: the ranks' loads for the plan
 * and each rank's share of the inflow (after rdsph_sim_init_par); the
 * inflow over the ranks into s->inflow (collective). */
int rdsph_sim_init_par(rdsph_sim *s, const rdsph_case *c, int flags, rdsph_par *par,
                       rdsph_err *err);
void rdsph_sim_distribute(rdsph_sim *s, rdsph_par *par);
void rdsph_sim_collect(rdsph_sim *s);

/* The initial data (initial.c), in this order at set-up: species sp's bulk
 * field (mask: scratch of np bytes); every species' concentration scale
 * and floor (collective); the check that species sp's field is above its
 * floor; interface k's surface fields and its slots' floors of Gamma
 * (collective). */
int rdsph_sim_init_bulk(rdsph_sim *s, int sp, unsigned char *mask, rdsph_err *err);
void rdsph_sim_floors(rdsph_sim *s);
int rdsph_sim_check_bulk(const rdsph_sim *s, int sp, rdsph_err *err);
int rdsph_sim_init_surface(rdsph_sim *s, int k, rdsph_err *err);

/* Total bulk and surface mass of a species over interior particles. */
void rdsph_sim_mass(const rdsph_sim *s, int sp, double *bulk, double *surf, double *area);

#endif
