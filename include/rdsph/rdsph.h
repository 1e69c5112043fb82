/* rdsph/rdsph.h — the C API of librdsph: load a case, build a simulation,
 * advance it, read and write its fields, write outputs, restart, and
 * register reaction models from function pointers.  Reaction plugins
 * include only rdsph/model.h.  docs/api.md has a worked example.
 *
 * Conventions (as SUNDIALS and PETSc): every function that can fail
 * returns an rdsph_code (RDSPH_OK is 0) and leaves the message in its
 * context (rdsph_context_error); objects are opaque and made by
 * *_open/_create, freed by *_close/_destroy (NULL is accepted).  A case
 * outlives the simulations built from it; a context outlives both.
 * Nothing here keeps process-wide state except rdsph_malloc_setup and
 * the signal handlers the command line installs. */
#ifndef RDSPH_RDSPH_H
#define RDSPH_RDSPH_H

#include <stddef.h>

#include <rdsph/version.h> /* RDSPH_VERSION_MAJOR, _MINOR, _PATCH, _STRING */

#ifdef __cplusplus
extern "C" {
#endif

struct rdsph_model; /* rdsph/model.h */

/* What a function returns, and the rdsph command's exit codes. */
enum {
    RDSPH_OK = 0,
    RDSPH_EFAIL = 1,         /* internal or I/O failure (a file, the file system) */
    RDSPH_EINPUT = 2,        /* bad input: case file, override, option, plugin */
    RDSPH_ENUMERIC = 3,      /* numerical failure during a run */
    RDSPH_ENOMEM = 5,        /* out of memory (4 is the command's: a plugin ended it) */
    RDSPH_INTERRUPTED = 130, /* rdsph_context_interrupt (the command: 128 + the signal) */
};

/* The one error type: a code and the formatted message
 * ("FILE:LINE:COL: error: ..." where the input has a position). */
typedef struct rdsph_error {
    int code;
    char message[4096];
} rdsph_error;

/* What a code means, in a few words ("bad input", "numerical failure"; a
 * code rdsph does not know: "unknown error code").  The message of an
 * rdsph_error says what went wrong and where. */
const char *rdsph_strerror(int code);

/* Version string ("0.1.0") and the git revision the library was built
 * from ("v0.1.0-12-gabcdef" or "unknown"). */
const char *rdsph_version(void);
const char *rdsph_revision(void);

/* ---- the context: settings, registered models, the last error ---- */

typedef struct rdsph_context rdsph_context;

/* A new context (NULL when out of memory). */
rdsph_context *rdsph_context_new(void);
/* Free it and the models registered in it. */
void rdsph_context_free(rdsph_context *ctx);
/* The last error of a call made with this context (code RDSPH_OK and an
 * empty message when the last call succeeded). */
const rdsph_error *rdsph_context_error(const rdsph_context *ctx);
/* Directories searched for plugins named in cases, before
 * $RDSPH_PLUGIN_PATH and the installed ones (colon-separated; NULL or ""
 * clears it). */
int rdsph_context_set_plugin_path(rdsph_context *ctx, const char *dirs);
/* The directory of the calibration the estimates use (rdsph_plan_info's
 * seconds), before $RDSPH_CACHE_DIR and $XDG_CACHE_HOME/rdsph (NULL or
 * "" clears it). */
int rdsph_context_set_cache_dir(rdsph_context *ctx, const char *dir);
/* Threads for simulations created from now on (0: OpenMP's default). */
int rdsph_context_set_threads(rdsph_context *ctx, int threads);
/* With on, simulations created from now on borrow the lattice, phase map,
 * geometry and interface bands of a case with the same geometry (dx,
 * domain, phases, geometry, kernel) from the context, which builds each
 * once (from its own copy of the first case; at most 8): a sweep over
 * parameters builds the geometry once.  Fields and state stay each
 * simulation's own. */
int rdsph_context_share_geometry(rdsph_context *ctx, int on);
/* How many geometries the context has built (for a sweep: 1). */
long rdsph_context_geometry_builds(const rdsph_context *ctx);
/* Register an in-process reaction model: the same descriptor a plugin
 * exports (rdsph/model.h), checked as the loader checks a plugin, found
 * by its name in the cases loaded with this context (before any plugin
 * file of that name).  The descriptor and what it points to must outlive
 * the context. */
int rdsph_context_register_model(rdsph_context *ctx, const struct rdsph_model *model);
/* Ask the simulations of ctx being advanced to stop at the next step
 * (rdsph_sim_advance returns RDSPH_INTERRUPTED there, between two steps;
 * advancing again continues).  Async-signal-safe: for a signal handler or
 * another thread. */
void rdsph_context_interrupt(rdsph_context *ctx);
/* Run the conformance battery (rdsph check-plugin) on a model registered
 * in ctx, in a child process as the command does (a crash, an exit or a
 * hang of the model is a failed check, not the caller's); its report is
 * written to out_json (malloc'd JSON text, freed by the caller; may be
 * NULL).  Returns RDSPH_OK when every check passed, RDSPH_EINPUT when one
 * failed. */
int rdsph_context_check_model(rdsph_context *ctx, const char *name, char **out_json);

/* ---- cases ---- */

typedef struct rdsph_case rdsph_case;

/* Load and validate the case file at path with overrides ("KEY=VALUE",
 * as --set; may be NULL when n is 0). */
int rdsph_case_open(rdsph_context *ctx, const char *path, const char *const *overrides, int n,
                    rdsph_case **out);
/* The same from YAML text; name stands for the file in messages and
 * relative paths are taken from the current directory. */
int rdsph_case_open_string(rdsph_context *ctx, const char *text, const char *name,
                           const char *const *overrides, int n, rdsph_case **out);
void rdsph_case_close(rdsph_case *c);
/* The resolved case (every default written out) as YAML; owned by c. */
const char *rdsph_case_resolved(const rdsph_case *c);
int rdsph_case_dimension(const rdsph_case *c);
double rdsph_case_end_time(const rdsph_case *c);
/* The output times, n of them in *n (owned by c). */
const double *rdsph_case_output_times(const rdsph_case *c, int *n);
int rdsph_case_nspecies(const rdsph_case *c);
const char *rdsph_case_species(const rdsph_case *c, int i); /* NULL out of range */
int rdsph_case_nphases(const rdsph_case *c);
const char *rdsph_case_phase(const rdsph_case *c, int i);
int rdsph_case_ninterfaces(const rdsph_case *c);
const char *rdsph_case_interface(const rdsph_case *c, int k);

/* ---- simulations ---- */

typedef struct rdsph_sim rdsph_sim;

/* Build the scene, the plan, the fields and the initial state of c. */
int rdsph_sim_create(rdsph_context *ctx, const rdsph_case *c, rdsph_sim **out);
void rdsph_sim_destroy(rdsph_sim *s);
/* The plan as the command prints it (malloc'd text, freed by the caller). */
char *rdsph_sim_plan(const rdsph_sim *s);

/* What the plan says in numbers. */
typedef struct rdsph_plan_info {
    size_t particles;     /* interior particles */
    double memory_bytes;  /* the state's estimated size */
    double dt;            /* the step */
    const char *dt_limit; /* what sets it (owned by the simulation) */
    long steps;           /* steps planned to the case's end time */
    double seconds;       /* estimated wall time to the end (this machine's
                           * calibration; 0 when there is none) */
} rdsph_plan_info;
void rdsph_sim_plan_info(const rdsph_sim *s, rdsph_plan_info *info);

/* Step to time t (>= the current time, finite, at most 1e9 steps away),
 * the last step shortened to land on it, and bring every effect to t
 * (multirate effects catch up).  On a
 * numerical failure returns RDSPH_ENUMERIC, the message naming species,
 * particle, time, dt and the effect, and the fields as before that step. */
int rdsph_sim_advance(rdsph_sim *s, double t);
double rdsph_sim_time(const rdsph_sim *s);
long rdsph_sim_steps(const rdsph_sim *s);
/* The message of the last failure of s (empty when none). */
const char *rdsph_sim_error(const rdsph_sim *s);

/* The particle lattice: every field below is an array over it, the
 * slowest axis first (shape[0] = z in 3D, y in 2D), ghost layers
 * included; the interior particles are [lo[d], lo[d] + n[d]) on each
 * axis.  Particle (k, j, i) (z, y, x) sits at origin + (i, j, k) dx. */
typedef struct rdsph_grid {
    int dim;
    size_t shape[3]; /* with ghosts, slowest first (shape[0] = 1 in 2D) */
    size_t lo[3], n[3];
    double dx;
    double origin[3]; /* the position of particle (0, 0, 0) (a ghost) */
    double volume;    /* a particle's volume dx^dim (before cut cells) */
} rdsph_grid;
void rdsph_sim_grid(const rdsph_sim *s, rdsph_grid *g);
/* The bulk concentration of a species: shape[0] * shape[1] * shape[2]
 * doubles, read and written in place (write between advances; ghosts are
 * refreshed by the next step).  The pointer is valid until the next
 * rdsph_sim_advance (bulk diffusion writes into a second buffer and swaps
 * them): get it again after each advance.  NULL for an unknown or
 * surface-only species. */
double *rdsph_sim_concentration(rdsph_sim *s, const char *species);
/* Each particle's phase index (rdsph_case_phase), over the grid. */
const unsigned char *rdsph_sim_phases(const rdsph_sim *s);
/* 1 where the species dissolves (its diffusivity in the particle's phase
 * is given), into mask (the grid's size). */
int rdsph_sim_soluble(const rdsph_sim *s, const char *species, unsigned char *mask);
/* Each particle's volume (cut cells their own), into v (the grid's size). */
void rdsph_sim_volumes(const rdsph_sim *s, const char *species, double *v);

/* The band of an interface: its particles (n of them, lattice indices
 * into the grid arrays) and their areas (eq. 7).  NULL when the name is
 * unknown or the interface has no band. */
const long *rdsph_sim_band(const rdsph_sim *s, const char *interface, size_t *n,
                           const double **area);
/* The surface concentration Gamma (which 'G') or the surface mass (which
 * 'm') of a species on an interface: one double per band particle, read
 * in place; write m (not G) and call rdsph_sim_refresh.  Valid until the
 * next advance, as rdsph_sim_concentration. */
double *rdsph_sim_surface(rdsph_sim *s, const char *interface, const char *species, char which);
/* After fields were written: Gamma from the surface masses, every field
 * checked (finite at every particle, not below its floor where the
 * species dissolves), and the fields as they are taken as the mass
 * balance's reference (what was written is a source, not an error). */
int rdsph_sim_refresh(rdsph_sim *s);

typedef struct rdsph_species_balance {
    double bulk, surface; /* now */
    double initial;       /* bulk + surface at the start */
    double inflow;        /* through held values (faces, reservoirs) so far */
    double converted;     /* turned into other species by chemistry */
    double error;         /* |bulk + surface - initial - inflow + converted| / scale */
} rdsph_species_balance;
int rdsph_sim_mass_balance(const rdsph_sim *s, const char *species, rdsph_species_balance *b);

/* Write the current state as an output of path (the first call creates
 * the file, or refuses one another run writes; later calls with the same
 * path append to it; another path closes it and creates that one).
 * rdsph_sim_destroy closes it. */
int rdsph_sim_write(rdsph_sim *s, const char *path);
/* Close the output rdsph_sim_write writes (its lock released); a later
 * write of the same path creates it anew. */
int rdsph_sim_close_output(rdsph_sim *s);
/* Continue from the last complete output of path (written by this case,
 * with time and output free to differ); later writes append to it.  A
 * refused restart leaves the simulation as it was. */
int rdsph_sim_restart(rdsph_sim *s, const char *path);

/* ---- the command line, and the allocator ---- */

/* The allocator settings rdsph runs with, for a program's main() to call
 * before it allocates (glibc; elsewhere nothing): blocks below 32 MiB from
 * the heap, and up to 256 MiB of freed heap kept, so that the set-up's
 * temporaries and an output's buffers reuse pages already faulted in.  A
 * setting given in the environment (MALLOC_MMAP_THRESHOLD_,
 * MALLOC_TRIM_THRESHOLD_) stands. */
void rdsph_malloc_setup(void);

/* Run the rdsph command line with argv (as main would); returns the exit
 * code (0 ok, 2 bad input, 3 numerical failure).  Its interrupt handlers
 * (SIGINT, SIGTERM, SIGHUP) are put back as they were when it returns. */
int rdsph_cli_main(int argc, char **argv);

/* The rdsph command's crash reports, process-wide: a fatal signal in
 * plugin code is reported with the model and function, exit() from plugin
 * code ends the process with status 4, and validate() runs under a time
 * limit (SIGALRM).  For a program's main(); a library's host is left
 * alone unless it calls this. */
void rdsph_install_crash_reports(void);

#ifdef __cplusplus
}
#endif
#endif
