/* bulk_sharp.c — the pairs beside a curved wall that carries an interface.
 *
 * Where the exchange takes a wall's flux as the sharp sink (band_wall.c:
 * As_i the flux of the wall's own field psi that particle i keeps over its
 * open pairs), the operator with the sink is exact for psi, and the
 * weighted pairs of bulk_curved.c make it exact for the fields of second
 * degree along the wall.  A flux that varies along the wall needs one
 * condition more per tangent: the mixed moments sum_j lap_ij f_ij (n . e)
 * (t . e) = 0 (the field s t, whose flux at the wall is t; bulk_curved.c
 * holds them as softly as the tangential second moments).  Without them,
 * or with the pairs as they were, the two-disc scene's Robin and Langmuir
 * walls were first order (docs/validation.md).  The factors then move the
 * normal flux between the rows beside the wall, so the sinks follow them
 * (below), and a sink may fall below 0: the particle gains where the wall
 * takes.  The exchange limits such a particle where the wall gives (it
 * gives what it holds, exchange.c), and spreads its share of the
 * mismatch by the positive part (exchange_commit.c). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bulk_curved.h"

/* the difference psi(x_a + e) - psi(x_a) of the wall's own field (band_wall.c: unit gradient into
 * the fluid, -n here, curvature kap), in units of dx */
double rdsph_bulk_sharp_psi(const curved *w, int dim, long a, const double *e)
{
    const double *n = w->nrm[a];
    const double ne = (n[0] * e[0] + n[1] * e[1] + n[2] * e[2]) * w->ih;
    const double ee = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) * w->ih * w->ih;
    const double k = w->kap[a] / w->ih, d = -w->s[a];
    return -(1 - k * d) * ne + 0.5 * (k / (dim - 1) * (ee - ne * ne) - k * ne * ne);
}

/* 1 if interface k's exchange takes species sp */
static int takes(const rdsph_scene *sc, int k, int sp)
{
    int t = 0;
    for (int a = 0; a < rdsph_scene_slots(sc, k); a++)
        t |= sc->c->ifc[k].slot_species[a] == sp;
    return t;
}

/* 1 if particle i's wall carries a band that takes species sp's flux as
 * the sharp sink (band_wall.c) in step with bulk diffusion, -1 if it
 * carries one that does not (its band sets the flux there), 0 if it
 * carries none.  Not sharp: the paper's sink or a particle's own C read;
 * a Strang-split exchange (it is set up before bulk diffusion publishes
 * its sinks, and takes the band's); a model that does not read C (the
 * exchange limits a sink below 0 only where it reads the wall); and a
 * particle whose sink the band set to 0 (a concave corner) or to its area
 * (no lead known). */
int rdsph_bulk_sharp_wall(const rdsph_scene *sc, int sp, long i)
{
    int any = 0;
    for (int k = 0; k < sc->c->nif; k++) {
        const rdsph_band *bd = sc->band[k];
        if (!bd || bd->map[i] < 0 || !takes(sc, k, sp))
            continue; /* (a wall to this species, whatever its band does) */
        if (!bd->As || !sc->c->exchange_reads_wall || rdsph_scene_strang(sc))
            return -1;
        for (int a = 0; a < rdsph_scene_slots(sc, k); a++)
            if (sc->c->ifc[k].slot_species[a] == sp &&
                !(rdsph_model_reads(sc->c->ifc[k].plugin, a) & RDSPH_READS_C))
                return -1;
        const long e = bd->map[i];
        if (e >= (long)bd->nbi || !(bd->As[e] > 0) || bd->As[e] == bd->A[e])
            return -1;
        any = 1;
    }
    return any;
}

/* The sharp sinks of the walls with an interface whose particles are
 * weighted follow their factors, As_i = 2 V^2 sum_j lap_ij f_ij (psi_j -
 * psi_i) (band_wall.c), so that the operator with the sink stays exact for
 * psi: per interface a copy of the band's As in b->cv_sink, with the
 * factors' change added (the particles whose band set As to 0 or to A
 * are not weighted: rdsph_bulk_sharp_wall).  A sink may come out below 0;
 * the plan counts them.  Each rank
 * computes its own particles' and takes its halo's from their owners.  -1
 * if out of memory (collective). */
int rdsph_bulk_sharp_sinks(bulk *b, const curved *w, long a0, long a1)
{
    const rdsph_scene *sc = b->sc;
    const rdsph_lattice *L = &sc->L;
    const rdsph_stencil *st = &L->st;
    int oom = 0, want[RDSPH_MAXIF] = {0};
    for (int k = 0; k < sc->c->nif; k++) {
        const rdsph_band *bd = sc->band[k];
        want[k] = bd && bd->As && sc->c->exchange_reads_wall && takes(sc, k, b->sp);
        if (want[k] && !(b->cv_sink[k] = malloc(sizeof(double) * (bd->nbi + 1))))
            oom = 1;
        else if (want[k])
            memcpy(b->cv_sink[k], bd->As, sizeof(double) * bd->nbi);
    }
    if (rdsph_par_any(L, oom))
        return -1;
    double neg = 0, nsh = 0;
    for (long a = a0; a < a1; a++) {
        if (!w->sharp[a])
            continue;
        const long i = b->cv_i[a];
        double acc = 0;
        for (int k = 0; k < st->n; k++) {
            const double f = b->cv_f[a * st->n + k];
            if (f != 0)
                acc += st->lap[k] * (f - rdsph_bulk_parallel_base(b, i, k)) *
                       rdsph_bulk_sharp_psi(w, L->dim, a, st->e[k]) * L->dx;
        }
        nsh++;
        for (int k = 0; k < sc->c->nif; k++) {
            const rdsph_band *bd = sc->band[k];
            double *s = b->cv_sink[k];
            const long e = s ? bd->map[i] : -1;
            if (e < 0 || e >= (long)bd->nbi || !(bd->As[e] > 0) || bd->As[e] == bd->A[e])
                continue;
            s[e] += 2 * L->V * L->V * acc;
            neg += s[e] < 0;
        }
    }
    for (int k = 0; k < sc->c->nif; k++) /* the same order on every rank */
        if (rdsph_par_any(L, want[k])) {
            double none = 0;
            rdsph_par_halo_list(L, want[k] ? sc->band[k]->idx : NULL,
                                want[k] ? (long)sc->band[k]->nbi : 0,
                                want[k] ? b->cv_sink[k] : &none);
        }
    double tot[2] = {nsh, neg}, all[2];
    rdsph_par_sum(L, tot, all, 2);
    b->cv_stats[7] = all[0], b->cv_stats[8] = all[1];
    return 0;
}

void rdsph_bulk_curved_publish(const void *state, rdsph_scene *sc, int sp)
{
    const bulk *b = state;
    for (int k = 0; k < sc->c->nif; k++)
        sc->sink[sp][k] = b->cv_sink[k];
}
