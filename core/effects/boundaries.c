/* boundaries.c — the ghost frame of the box faces, refreshed before the
 * bulk operators read it.
 *
 * The frame mirrors the interior (symmetry planes): phases, C and
 * diffusivities are reflected, so the pair fluxes across the face cancel.
 * A no-flux face reflects C but gives the ghosts D = 0: the harmonic mean of
 * eq. (12) then carries nothing across.  A fixed face holds its ghosts at the
 * given concentration (Dirichlet through the frame; the exact placement of
 * C0 on the face is bulk_diffusion.c's Dirichlet correction).  Ghosts with
 * D = 0 hold C = 0, which the bulk fast path relies on. */
#include <stdlib.h>

#include "effect.h"

typedef struct boundaries {
    const rdsph_scene *sc;
} boundaries;

static int b_wants(const rdsph_scene *sc, int target)
{
    (void)target;
    return sc->nsp > 0 && sc->L.nghost > 0;
}

static void *b_alloc(const rdsph_scene *sc, int target, rdsph_err *err)
{
    (void)target;
    boundaries *b = malloc(sizeof *b);
    if (!b) {
        rdsph_err_set(err, RDSPH_EFAIL, "out of memory");
        return NULL;
    }
    b->sc = sc;
    return b;
}

/* The ghosts from their mirror sources (0 where D = 0), then the
 * fixed-face ghosts, which come after the interior reservoir entries. */
void rdsph_ghosts_refresh(const rdsph_scene *sc, int sp, double *C)
{
    const rdsph_lattice *L = &sc->L;
    const double *restrict D = sc->D[sp];
    const long *restrict ghost = L->ghost, *restrict gsrc = L->gsrc;
    const long ng = (long)L->nghost, f0 = (long)sc->nfix_interior[sp], f1 = (long)sc->nfix[sp];
#pragma omp parallel for schedule(static) if (ng >= RDSPH_OMP_GRAIN)
    for (long q = 0; q < ng; q++)
        C[ghost[q]] = D[ghost[q]] > 0 ? C[gsrc[q]] : 0.0;
#pragma omp parallel for schedule(static) if (f1 - f0 >= RDSPH_OMP_GRAIN)
    for (long q = f0; q < f1; q++)
        C[sc->fix[sp][q]] = sc->fixval[sp][q];
}

static int b_apply(void *state, rdsph_ctx *ctx, double dt, rdsph_fail *err)
{
    (void)dt, (void)err;
    const rdsph_scene *sc = ((boundaries *)state)->sc;
    for (int sp = 0; sp < sc->nsp; sp++)
        rdsph_ghosts_refresh(sc, sp, ctx->state->C[sp]);
    return 0;
}

const rdsph_effect_type rdsph_boundaries_type = {
    .name = "ghost-frame",
    .target = RDSPH_TARGET_SCENE,
    .reads = "C",
    .writes = "C (ghosts)",
    .wants = b_wants,
    .alloc = b_alloc,
    .apply = b_apply,
    .free = free,
};
