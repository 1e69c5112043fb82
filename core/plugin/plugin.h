/* plugin.h — loading reaction-model plugins (include/rdsph/model.h) and
 * checking them before use; the conformance battery of check-plugin. */
#ifndef RDSPH_PLUGIN_H
#define RDSPH_PLUGIN_H

#include <rdsph/model.h>

#include "../util.h"

/* A model the core evaluates itself, such as a mechanism written in the
 * case file (core/chem/mech.h): the descriptor's rates(), rates_jacobian()
 * and domain() are replaced by these, which take the model's own state. */
typedef struct rdsph_model_ops {
    void *ctx; /* NULL: a shared object's model, its descriptor's functions */
    int (*rates)(const void *ctx, const double *p, const rdsph_model_env *env, size_t n,
                 const double *C, const double *G, double *J, double *R);
    int (*rates_jacobian)(const void *ctx, const double *p, const rdsph_model_env *env, size_t n,
                          const double *C, const double *G, double *dJdC, double *dJdG,
                          double *dRdC, double *dRdG);
    void (*domain)(const void *ctx, const double *p, int slot, double *cmax, double *gmax);
    void (*free)(void *ctx);
    /* a model whose J and R are one S (version 1) */
    int (*source)(const void *ctx, const double *p, size_t n, const double *C, const double *G,
                  double *S);
    int (*jacobian)(const void *ctx, const double *p, size_t n, const double *C, const double *G,
                    double *dSdC, double *dSdG);
} rdsph_model_ops;

typedef struct rdsph_plugin {
    void *handle;
    char *path;        /* file it was loaded from (a mechanism: CASE:ENTRY) */
    rdsph_model model; /* validated copy; optional members beyond the
                          plugin's struct_size are NULL */
    int v2;            /* gives rates() (J and R apart); else source(), S = J = R */
    rdsph_model_ops ops;
} rdsph_plugin;

/* A version-2 model's rates, Jacobian and state domain, whichever kind of
 * model it is. */
static inline int rdsph_plugin_rates(const rdsph_plugin *pl, const double *p,
                                     const rdsph_model_env *env, size_t n, const double *C,
                                     const double *G, double *J, double *R)
{
    return pl->ops.ctx ? pl->ops.rates(pl->ops.ctx, p, env, n, C, G, J, R)
                       : pl->model.rates(p, env, n, C, G, J, R);
}
static inline int rdsph_plugin_rates_jacobian(const rdsph_plugin *pl, const double *p,
                                              const rdsph_model_env *env, size_t n, const double *C,
                                              const double *G, double *dJdC, double *dJdG,
                                              double *dRdC, double *dRdG)
{
    return pl->ops.ctx
               ? pl->ops.rates_jacobian(pl->ops.ctx, p, env, n, C, G, dJdC, dJdG, dRdC, dRdG)
               : pl->model.rates_jacobian(p, env, n, C, G, dJdC, dJdG, dRdC, dRdG);
}
/* A version-1 model's source and Jacobian, whichever kind of model it is. */
static inline int rdsph_plugin_source(const rdsph_plugin *pl, const double *p, size_t n,
                                      const double *C, const double *G, double *S)
{
    return pl->ops.ctx ? pl->ops.source(pl->ops.ctx, p, n, C, G, S)
                       : pl->model.source(p, n, C, G, S);
}
static inline int rdsph_plugin_jacobian(const rdsph_plugin *pl, const double *p, size_t n,
                                        const double *C, const double *G, double *dSdC,
                                        double *dSdG)
{
    return pl->ops.ctx ? pl->ops.jacobian(pl->ops.ctx, p, n, C, G, dSdC, dSdG)
                       : pl->model.jacobian(p, n, C, G, dSdC, dSdG);
}
/* Whether the model gives a state domain, and that domain. */
static inline int rdsph_plugin_has_domain(const rdsph_plugin *pl)
{
    return pl->ops.ctx ? pl->ops.domain != NULL : pl->model.domain != NULL;
}
static inline void rdsph_plugin_domain(const rdsph_plugin *pl, const double *p, int slot,
                                       double *cmax, double *gmax)
{
    if (pl->ops.ctx)
        pl->ops.domain(pl->ops.ctx, p, slot, cmax, gmax);
    else
        pl->model.domain(p, slot, cmax, gmax);
}

/* The role of slot a (RDSPH_ROLE_*; a version-1 model's are all bulk-and-surface). */
static inline int rdsph_model_role(const rdsph_model *m, int a)
{
    return m->roles                      ? m->roles[a]
           : m->kind == RDSPH_MODEL_BULK ? RDSPH_ROLE_BULK
                                         : RDSPH_ROLE_BULK_SURFACE;
}

/* What slot a's rates read (RDSPH_READS_C | RDSPH_READS_G): a version-1
 * model's declared reads, a version-2 model's from its couplings. */
static inline unsigned rdsph_model_reads(const rdsph_plugin *p, int a)
{
    const rdsph_model *m = &p->model;
    if (!p->v2)
        return m->slots[a].reads;
    unsigned r = 0;
    const int ns = m->nslots;
    for (int q = 0; q < ns; q++) {
        const unsigned char *rj = m->coupling_j ? m->coupling_j + 2 * ns * q : NULL;
        const unsigned char *rr = m->coupling_r + 2 * ns * q;
        r |= ((rj && rj[a]) || rr[a]) ? RDSPH_READS_C : 0u;
        r |= ((rj && rj[ns + a]) || rr[ns + a]) ? RDSPH_READS_G : 0u;
    }
    return r;
}

/* One particle of a wall model, either version: J, R (may be NULL) and the
 * Jacobians (may be NULL), each array zeroed first; a version-1 model's S
 * is both J and R.  t and x (3 doubles, or NULL) are the env.  Returns the
 * model's code. */
int rdsph_model_eval1(const rdsph_plugin *p, const double *par, double t, const double *x,
                      const double *C, const double *G, double *J, double *R, double *dJdC,
                      double *dJdG, double *dRdC, double *dRdG);

/* Models registered in process (the C API's context, api.c) and the
 * directories it searches first: while a case loads, the thread's
 * registry is consulted before any file (NULL: none). */
#define RDSPH_REGISTRY_MAX 64
typedef struct rdsph_registry {
    int n;
    const rdsph_model *m[RDSPH_REGISTRY_MAX];
    char path[1024]; /* colon-separated directories, or "" */
} rdsph_registry;
extern _Thread_local const rdsph_registry *rdsph_plugin_registry;
/* Check a descriptor as the loader checks a plugin's (path names it in
 * messages); *v2 set when it gives rates(). */
int rdsph_plugin_check_descriptor(const char *path, const rdsph_model *m, int *v2, rdsph_err *err);

/* Load NAME (searched, see rdsph_plugin_search_dirs) or PATH (anything
 * containing '/' or ending in ".so").  Runs every loader check; on failure
 * returns RDSPH_EINPUT with a message naming the file and the fix. */
int rdsph_plugin_open(const char *name_or_path, rdsph_plugin **out, rdsph_err *err);
/* PATH is a regular, complete ELF shared object of this machine whose
 * entry symbol (when its symbol table can be read) is a pointer-sized
 * data object; checked before dlopen runs any of its code (elf.c). */
int rdsph_plugin_check_elf(const char *path, rdsph_err *err);

/* The plugin code running on this thread (model name, "source()" ...), or
 * NULL: set around every call into a plugin during a run (guard.c). */
extern _Thread_local const char *rdsph_plugin_model, *rdsph_plugin_fn;
/* The exit status when plugin code ended the process itself (exit() in a
 * model function) or did not return from validate() in time. */
#define RDSPH_EXIT_PLUGIN 4
/* Report a fatal signal in, or exit() from, plugin code by model and
 * function (guard.c); idempotent. */
void rdsph_plugin_guard_install(void);
/* Turn the guard on for this process (the rdsph command; rdsph/rdsph.h). */
void rdsph_install_crash_reports(void);
/* No guard from now on (check-plugin's child: its parent reports). */
void rdsph_plugin_guard_off(void);
/* m's validate() (0 when it has none) under the guard, a time limit
 * (RDSPH_PLUGIN_TIMEOUT seconds, default 10) and with msg[len - 1]
 * terminated by rdsph. */
int rdsph_plugin_validate(const rdsph_model *m, const double *p, char *msg, size_t len);
void rdsph_plugin_close(rdsph_plugin *p);

/* The directories searched for a model name, in order: $RDSPH_PLUGIN_PATH
 * (colon-separated), the build tree (only when the running program lives
 * in it), the installed plugin directory relative to the program, and the
 * configured installed directory.  Returns the count written to dirs. */
int rdsph_plugin_search_dirs(char dirs[][1024], int max);

/* Every distinct model found in the search directories (first wins).
 * Plugins that fail the loader checks are reported through bad (may be
 * NULL) and skipped.  Returns the number in *out (caller frees each with
 * rdsph_plugin_close and the array with free). */
int rdsph_plugin_scan(rdsph_plugin ***out, void (*bad)(const char *msg));

/* Index of a parameter or slot by name, or -1. */
int rdsph_plugin_param_index(const rdsph_model *m, const char *name);
int rdsph_plugin_slot_index(const rdsph_model *m, const char *name);

/* Conformance battery (rdsph check-plugin).  Prints one PASS/FAIL line per
 * check to stdout (or a JSON object with json != 0).  Returns 0 only if
 * every check passes. */
int rdsph_conformance_run(const char *name_or_path, int json);
/* Who opens the model the battery checks: open(u, spec, ...) and close(u,
 * pl) instead of rdsph_plugin_open and rdsph_plugin_close (a case file's
 * mechanism, CASE.yaml:ENTRY).  op NULL: by name or path. */
typedef struct rdsph_model_opener {
    int (*open)(void *u, const char *spec, rdsph_plugin **pl, rdsph_err *err);
    void (*close)(void *u, rdsph_plugin *pl);
    void *u;
} rdsph_model_opener;
int rdsph_conformance_run_with(const char *spec, int json, const rdsph_model_opener *op);

#endif
