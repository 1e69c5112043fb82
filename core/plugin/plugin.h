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
} rdsph_plugin;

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
