/* reservoirs.c — regions of interior particles held at a fixed
 * concentration, reset at the end of every step.  What the reset adds is
 * booked as inflow so the mass balance stays checkable in open scenes. */
#include <stdlib.h>

#include "effect.h"

typedef struct reservoirs {
    const rdsph_scene *sc;
} reservoirs;

static int r_wants(const rdsph_scene *sc, int target)
{
    (void)target;
    for (int sp = 0; sp < sc->nsp; sp++)
        if (sc->nfix_interior[sp] > 0)
            return 1;
    return 0;
}

static int r_place(const rdsph_scene *sc, int target, rdsph_place *out)
{
    return r_wants(sc, target) ? rdsph_place_at(out, RDSPH_STEP_END, 1, 0, 0) : 0;
}

static void *r_alloc(const rdsph_scene *sc, int target, rdsph_err *err)
{
    (void)target;
    reservoirs *r = malloc(sizeof *r);
    if (!r) {
        rdsph_err_set(err, RDSPH_ENOMEM, "out of memory");
        return NULL;
    }
    r->sc = sc;
    return r;
}

static int r_apply(void *state, rdsph_ctx *ctx, double dt, rdsph_err *err)
{
    (void)dt, (void)err;
    const rdsph_scene *sc = ((reservoirs *)state)->sc;
    for (int sp = 0; sp < sc->nsp; sp++) {
        double *C = ctx->state->C[sp], in = 0;
        for (size_t q = 0; q < sc->nfix_interior[sp]; q++) {
            const long i = sc->fix[sp][q];
            if (rdsph_par_owns(&sc->L, i)) /* each rank books its own */
                in += (sc->fixval[sp][q] - C[i]) * rdsph_vol(sc->vol[sp], i);
            C[i] = sc->fixval[sp][q];
        }
        rdsph_book(ctx->inflow, RDSPH_MAXSP, sp, in * sc->L.V);
    }
    return 0;
}

static void r_describe(const void *state, const rdsph_scene *sc, char *buf, size_t len)
{
    (void)state;
    size_t n = 0;
    buf[0] = 0;
    for (int r = 0; r < sc->c->nres && n < len; r++)
        n += (size_t)snprintf(buf + n, len - n, "%s%s", r ? ", " : "", sc->c->res[r].name);
}

const rdsph_effect_type rdsph_reservoirs_type = {
    .name = "reservoirs",
    .target = RDSPH_TARGET_SCENE,
    .reads = RDSPH_F_C,
    .writes = RDSPH_F_CHELD,
    .place = r_place,
    .alloc = r_alloc,
    .apply = r_apply,
    .describe = r_describe,
    .free = free,
};
