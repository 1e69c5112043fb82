/* plugin.h — loading reaction-model plugins (include/rdsph/model.h) and
 * checking them before use; the conformance battery of check-plugin. */
#ifndef RDSPH_PLUGIN_H
#define RDSPH_PLUGIN_H

#include <rdsph/model.h>

#include "../util.h"

typedef struct rdsph_plugin {
    void *handle;
    char *path;        /* file it was loaded from */
    rdsph_model model; /* validated copy; optional members beyond the
                          plugin's struct_size are NULL */
    int v2;            /* gives rates() (J and R apart); else source(), S = J = R */
} rdsph_plugin;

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

/* Load NAME (searched, see rdsph_plugin_search_dirs) or PATH (anything
 * containing '/' or ending in ".so").  Runs every loader check; on failure
 * returns RDSPH_EINPUT with a message naming the file and the fix. */
int rdsph_plugin_open(const char *name_or_path, rdsph_plugin **out, rdsph_err *err);

/* The plugin code running on this thread (model name, "source()" ...), or
 * NULL: set around every call into a plugin during a run (guard.c). */
extern _Thread_local const char *rdsph_plugin_model, *rdsph_plugin_fn;
/* Report a fatal signal in plugin code by model and function (guard.c). */
void rdsph_plugin_guard_install(void);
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

#endif
