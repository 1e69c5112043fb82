/* api.h — what the C API's files share (private to the core). */
#ifndef RDSPH_API_H
#define RDSPH_API_H

#include <signal.h>

#include <rdsph/model.h>
#include <rdsph/rdsph.h>

#include "../case/case.h"
#include "../integrate/sim.h"
#include "../io/output.h"
#include "../plugin/plugin.h"

#define RDSPH_API_GEOMETRIES 8
struct rdsph_context {
    rdsph_error error;  /* the last call's */
    rdsph_registry reg; /* registered models and the plugin path */
    int threads;
    char cache[1024];           /* the estimates' calibration cache, or "" */
    volatile sig_atomic_t stop; /* rdsph_context_interrupt: advances stop at the next step */
    int share;                  /* simulations borrow their geometry from geo[] */
    struct {
        rdsph_case *owner; /* the context's own copy of the case that built it */
        char *images;      /* its images' sizes and content hashes */
        rdsph_shared sh;
    } geo[RDSPH_API_GEOMETRIES];
};

/* What the API adds to a simulation (rdsph_sim.api). */
typedef struct rdsph_api_sim {
    rdsph_context *ctx;
    rdsph_output out; /* the output rdsph_sim_write appends to */
    int open;
} rdsph_api_sim;

/* The context's error: cleared, set from a core error, set from a format;
 * each returns the code (ctx may be NULL). */
void rdsph_api_clear(rdsph_context *ctx);
int rdsph_api_fail(rdsph_context *ctx, const rdsph_err *e);
int rdsph_api_failf(rdsph_context *ctx, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* Close the simulation's output, if open (fields.c). */
void rdsph_api_output_close(rdsph_sim *s);

#endif
