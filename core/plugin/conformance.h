/* conformance.h — what the battery's parts share (conformance.c runs the
 * battery and its version-1 checks, conformance_v2.c the checks of a
 * version-2 model's rates).  Private to the core. */
#ifndef RDSPH_CONFORMANCE_H
#define RDSPH_CONFORMANCE_H

#include <stdio.h>

#include "plugin.h"

#define NS  RDSPH_MODEL_MAX_SLOTS
#define NS2 (RDSPH_MODEL_MAX_SLOTS * RDSPH_MODEL_MAX_SLOTS)

#define NSTATES 1000
#define JAC_TOL 1e-6
#define EQ_TOL  1e-12

typedef struct battery {
    const rdsph_model *m;
    const rdsph_plugin *pl;
    int ns, np;
    double *p;     /* NSTATES x np, state-major */
    double *C, *G; /* slot-major blocks of NSTATES */
    int json, nfail, nchecks;
    FILE *out;
    const char *overrun; /* the function that wrote past a block, or NULL */
} battery;

/* What the battery's child process shares with its parent: the plugin
 * function being called (so a crash, an exit or a hang is named), the
 * counts and the model, and whether the battery ran to its end. */
typedef struct probe {
    char fn[64];
    volatile int done;
    int nchecks, nfail;
    char model[128], path[1024];
} probe;
extern probe *rdsph_cf_sh; /* NULL: not isolated */

double rdsph_cf_urand(void);
void rdsph_cf_calling(const char *fn);
void rdsph_cf_report(battery *b, const char *name, int pass, const char *detail);
void rdsph_cf_draw_params(battery *b, double *p);
void rdsph_cf_fmt_state(battery *b, size_t s, char *buf, size_t len);
void rdsph_cf_check_defaults(battery *b);
/* The checks of a version-2 model (conformance_v2.c). */
void rdsph_cf_check_v2(battery *b, const rdsph_plugin *pl);

#endif
