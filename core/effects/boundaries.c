/* boundaries.c — box faces and reservoirs.
 *
 * The ghost frame mirrors the interior (symmetry planes): phases, C and
 * diffusivities are reflected, so the pair fluxes across the face cancel.
 * A no-flux face reflects C but gives the ghosts D = 0: the harmonic mean of
 * eq. (12) then carries nothing across.  A fixed face holds its ghosts at the
 * given concentration (Dirichlet through the frame).  Reservoirs are regions
 * of interior particles held at fixed concentration; what the reset adds is
 * booked as inflow so the mass balance stays checkable in open scenes. */
#include "../sim.h"

void rdsph_boundaries_fill(rdsph_sim *s)
{
    const rdsph_lattice *L = &s->L;
    for (int sp = 0; sp < s->nsp; sp++) {
        double *C = s->C[sp];
        for (size_t q = 0; q < L->nghost; q++)
            C[L->ghost[q]] = C[L->gsrc[q]];
        /* fixed-face ghosts come after the interior reservoir entries */
        for (size_t q = s->nfix_interior[sp]; q < s->nfix[sp]; q++)
            C[s->fix[sp][q]] = s->fixval[sp][q];
    }
    s->ops[RDSPH_OP_GHOSTS]++;
}

void rdsph_reservoirs_apply(rdsph_sim *s)
{
    int any = 0;
    for (int sp = 0; sp < s->nsp; sp++) {
        double *C = s->C[sp], in = 0;
        for (size_t q = 0; q < s->nfix_interior[sp]; q++) {
            long i = s->fix[sp][q];
            in += s->fixval[sp][q] - C[i];
            C[i] = s->fixval[sp][q];
        }
        s->inflow[sp] += in * s->L.V;
        any |= s->nfix_interior[sp] > 0;
    }
    if (any)
        s->ops[RDSPH_OP_RESERVOIR]++;
}
