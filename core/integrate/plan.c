/* plan.c — the plan: which effects a scene calls for, in step order.
 *
 * Building the plan asks each registered effect type where its instances
 * go (place(): its role in the step, effect.h) and allocates nothing;
 * allocating it builds every instance's own state in order.  The
 * integrators go role by role, the splitting's sequence:
 *   1. interface bands (set-up only: static geometry, built once);
 *   2. the Strang-split chemistry (SDIRK2 exchange, bulk reactions), the
 *      closing half of one step and the opening half of the next;
 *   3. bulk diffusion, eq. (12), per mobile species;
 *   4. surface diffusion, eqs. (8)-(10), per interface;
 *   5. the interface exchange, eq. (5), per interface (Lie);
 *   6. bulk reactions (Lie);
 *   7. reservoirs reset to their fixed concentrations.
 * The derivations, the ghost frame (mirror, no-flux and fixed faces) and
 * the eq. (11) average, have no role: they go where the declared reads and
 * writes call for them (place_derivations).  Every effect conserves bulk +
 * surface mass of each species exactly up to round-off; rdsph_plan_print
 * says the step's order in dt. */
#include <string.h>

#include "sim.h"

/* The effect types: a type is planned by its line here (in this order
 * within a role of the step) and its own place() (effect.h). */
static const rdsph_effect_type *const registry[] = {
    &rdsph_interface_band_type,    &rdsph_exchange_type,
    &rdsph_bulk_reaction_type,     &rdsph_boundaries_type,
    &rdsph_bulk_diffusion_type,    &rdsph_bulk_diffusion_naive_type,
    &rdsph_surface_average_type,   &rdsph_surface_average_naive_type,
    &rdsph_surface_diffusion_type, &rdsph_surface_diffusion_naive_type,
    &rdsph_reservoirs_type,
};
#define NTYPES ((int)(sizeof registry / sizeof registry[0]))

static int targets_of(const rdsph_effect_type *t, const rdsph_case *c)
{
    return t->target == RDSPH_TARGET_SPECIES     ? c->nsp
           : t->target == RDSPH_TARGET_INTERFACE ? c->nif
           : t->target == RDSPH_TARGET_REACTION  ? c->nrx
                                                 : 1;
}

static void add(rdsph_plan *p, const rdsph_effect_type *t, int target, const rdsph_place *at)
{
    if (p->n >= RDSPH_PLAN_MAX) { /* rdsph_plan_check refuses it */
        p->overflow = 1;
        return;
    }
    rdsph_effect *e = &p->e[p->n++];
    memset(e, 0, sizeof *e);
    e->type = t;
    e->target = target;
    e->every = at->every;
    e->multirate = at->multirate;
    e->strang = at->strang;
}

/* The plan's reads and writes of an instance (reads_at/writes_at where
 * they depend on the scene). */
static unsigned reads_of(const rdsph_effect *e, const rdsph_scene *sc)
{
    return e->type->reads_at ? e->type->reads_at(sc, e->target) : e->type->reads;
}

static unsigned writes_of(const rdsph_effect *e, const rdsph_scene *sc)
{
    return e->type->writes_at ? e->type->writes_at(sc, e->target) : e->type->writes;
}

/* Whether w, applied before reader r (cyclically), may have changed what r
 * reads of the fields in mask on target t: instances of one type act on
 * their own targets, an interface's fields (per_ifc) are its instances'
 * only (and a species' effect's, which may write them for all its
 * interfaces). */
static int touches(const rdsph_effect *w, const rdsph_effect *r, int t, const rdsph_scene *sc,
                   unsigned mask, int per_ifc)
{
    if (!w->type->apply || w->every == 0 || (w->type == r->type && w->target != r->target))
        return 0;
    if (per_ifc && w->type->target == RDSPH_TARGET_INTERFACE && w->target != t)
        return 0;
    return (writes_of(w, sc) & mask) != 0;
}

/* Walking back from position i of the step (cyclically, i itself the last:
 * its previous application) for derivation d read by r: the position of
 * the first effect that changes d's source before an instance of d
 * re-derives it (-1: fresh, d came first, or nothing changes the source
 * and the initial derivation stands). */
static int stale_at(const rdsph_plan *p, const rdsph_scene *sc, int i, const rdsph_effect *d,
                    const rdsph_effect *r)
{
    const unsigned src = reads_of(d, sc) & ~(RDSPH_F_A | RDSPH_F_PHASES);
    const int per_ifc = d->type->target == RDSPH_TARGET_INTERFACE;
    for (int k = 1; k <= p->n; k++) {
        const int j = (i - k + p->n) % p->n;
        const rdsph_effect *w = &p->e[j];
        if (w->type == d->type && w->target == d->target && w->every != 0)
            return -1;
        if (touches(w, r, d->target, sc, src, per_ifc))
            return j;
    }
    return -1;
}

static void insert(rdsph_plan *p, int at, const rdsph_effect *d, int every, int multirate)
{
    if (p->n >= RDSPH_PLAN_MAX) {
        p->overflow = 1;
        return;
    }
    memmove(p->e + at + 1, p->e + at, sizeof *p->e * (size_t)(p->n - at));
    p->n++;
    p->e[at] = *d;
    p->e[at].every = every, p->e[at].multirate = multirate, p->e[at].strang = 0;
}

/* The derivations (der, nd) where their reads and writes call for them:
 * before each integrator that reads a derived field whose source changed
 * since it was last derived, on that integrator's steps; and where outputs
 * read it (G), at outputs after the last change of its source. */
static void place_derivations(rdsph_plan *p, const rdsph_scene *sc, const rdsph_effect *der, int nd)
{
    for (int i = 0; i < p->n && !p->overflow; i++) {
        const rdsph_effect e = p->e[i]; /* (a copy: insertions move it) */
        if (!e.type->apply)
            continue;
        for (int q = 0; q < nd; q++) {
            const rdsph_effect *d = &der[q];
            const unsigned f = writes_of(d, sc) & RDSPH_F_DERIVED & reads_of(&e, sc);
            const int mine = d->type->target != RDSPH_TARGET_INTERFACE ||
                             (e.type->target == RDSPH_TARGET_INTERFACE && e.target == d->target);
            if (f && mine && stale_at(p, sc, i, d, &e) >= 0)
                insert(p, i++, d, e.strang ? 1 : e.every, e.multirate);
        }
    }
    for (int q = 0; q < nd && !p->overflow; q++) { /* outputs read G */
        const rdsph_effect *d = &der[q];
        if (!(writes_of(d, sc) & RDSPH_F_G) || !p->n)
            continue;
        const int j = stale_at(p, sc, p->n, d, d);
        if (j >= 0)
            insert(p, j + 1, d, 0, 0);
    }
}

void rdsph_plan_build(rdsph_plan *p, const rdsph_scene *sc)
{
    const rdsph_case *c = sc->c;
    rdsph_effect der[RDSPH_PLAN_MAX];
    int nd = 0;
    memset(p, 0, sizeof *p);
    for (int role = 0; role < RDSPH_NSTEPROLES; role++) /* role by role, type by type, by target */
        for (int q = 0; q < NTYPES; q++)
            for (int t = 0; t < targets_of(registry[q], c); t++) {
                rdsph_place at[RDSPH_MAXPLACES];
                const int n = registry[q]->place(sc, t, at);
                for (int a = 0; a < n; a++) {
                    if (at[a].role != role)
                        continue;
                    if (role != RDSPH_STEP_DERIVED) {
                        add(p, registry[q], t, &at[a]);
                        continue;
                    }
                    if (nd < RDSPH_PLAN_MAX) { /* placed below, by what reads it */
                        memset(&der[nd], 0, sizeof der[nd]);
                        der[nd].type = registry[q], der[nd].target = t, der[nd].every = 1;
                        nd++;
                    }
                }
            }
    place_derivations(p, sc, der, nd);
}

void rdsph_plan_multirate(rdsph_plan *p, int m, int stages)
{
    for (int i = 0; i < p->n; i++) {
        rdsph_effect *e = &p->e[i];
        if (!e->multirate)
            continue;
        e->every = m;
        if (m > 1 && e->state && e->type->stages)
            e->type->stages(e->state, stages);
    }
}

int rdsph_plan_alloc(rdsph_plan *p, rdsph_scene *sc, rdsph_err *err)
{
    for (int i = 0; i < p->n; i++) {
        rdsph_effect *e = &p->e[i];
        const double t0 = rdsph_wtime();
        e->state = e->type->alloc(sc, e->target, err);
        e->setup_seconds = rdsph_wtime() - t0;
        rdsph_memtrace(e->type->name);
        if (!e->state) /* its error says why: out of memory, or an input */
            return err->code ? err->code : RDSPH_EFAIL;
        if (e->type->publishes) {
            sc->band[e->target] = e->state;
            e->runs = 1;
        }
        if (e->type->publish)
            e->type->publish(e->state, sc, e->target);
    }
    return 0;
}

void rdsph_plan_free(rdsph_plan *p)
{
    for (int i = p->n; i-- > 0;)
        if (p->e[i].state)
            p->e[i].type->free(p->e[i].state);
    memset(p, 0, sizeof *p);
}

void rdsph_plan_label(const rdsph_plan *p, int i, const rdsph_scene *sc, char *buf, size_t len)
{
    const rdsph_case *c = sc->c;
    const rdsph_effect *e = &p->e[i];
    const rdsph_effect_type *t = e->type;
    if (t->target == RDSPH_TARGET_SPECIES)
        snprintf(buf, len, "%s[%s]", t->name, c->sp[e->target].name);
    else if (t->target == RDSPH_TARGET_INTERFACE)
        snprintf(buf, len, "%s[%s]", t->name, c->ifc[e->target].name);
    else if (t->target == RDSPH_TARGET_REACTION)
        snprintf(buf, len, "%s[%s]", t->name, c->rx[e->target].name);
    else
        snprintf(buf, len, "%s", t->name);
}

void rdsph_plan_key(const rdsph_plan *p, int i, const rdsph_scene *sc, char *buf, size_t len)
{
    const rdsph_effect *e = &p->e[i];
    char name[140];
    rdsph_plan_label(p, i, sc, name, sizeof name);
    snprintf(buf, len, "%s %s", name,
             e->strang         ? "strang"
             : e->every == 0   ? "outputs"
             : e->multirate    ? "multirate"
             : !e->type->apply ? "set-up"
                               : "step");
}

/* "C,C (ghosts),m" of a field mask (RDSPH_F_*) */
static void fields_text(unsigned fields, char *buf, size_t len)
{
    static const char *const names[] = {"phases", "A", "C", "C (ghosts)", "C (held particles)",
                                        "m",      "G"};
    size_t l = 0;
    buf[0] = 0;
    for (int b = 0; b < (int)(sizeof names / sizeof names[0]) && l < len; b++)
        if (fields >> b & 1)
            l += (size_t)snprintf(buf + l, len - l, "%s%s", l ? "," : "", names[b]);
    if (!fields)
        snprintf(buf, len, "nothing");
}

/* Walking back from step effect i over the step (cyclically, i itself the
 * last: its previous application), the first effect that writes derived
 * or its source: -1 if it writes derived (or none writes either: the
 * initial value stands), else its index (derived is stale when i reads
 * it).  Instances of one type act on their own targets; fields of an
 * interface (per_ifc) are its instances' only. */
static int stale_by(const rdsph_plan *p, const rdsph_scene *sc, int i, unsigned derived,
                    unsigned source, int per_ifc)
{
    const rdsph_effect *e = &p->e[i];
    for (int k = 1; k <= p->n; k++) {
        const int j = (i - k + p->n) % p->n;
        const rdsph_effect *w = &p->e[j];
        if (!w->type->apply || w->every == 0 || (w->type == e->type && w->target != e->target))
            continue;
        /* (an interface's fields: its instances', and a species' effect
         * that writes them for all its interfaces) */
        if (per_ifc && w->type->target == RDSPH_TARGET_INTERFACE && w->target != e->target)
            continue;
        if (writes_of(w, sc) & derived)
            return -1;
        if (writes_of(w, sc) & source)
            return j;
    }
    return -1;
}

int rdsph_plan_check(const rdsph_plan *p, const rdsph_scene *sc, rdsph_err *err)
{
    /* the initial state: C, m and G (rdsph_sim_init_surface), the held
     * values, the phases; the frame applied to it at set-up */
    unsigned have = RDSPH_F_PHASES | RDSPH_F_C | RDSPH_F_CHELD | RDSPH_F_M | RDSPH_F_G;
    unsigned char band[RDSPH_MAXIF] = {0};
    char name[160], what[96], by[160];
    if (p->overflow)
        return rdsph_err_set(err, RDSPH_EFAIL,
                             "internal: the scene wants more than %d effects in its plan",
                             RDSPH_PLAN_MAX);
    for (int i = 0; i < p->n; i++)
        if (p->e[i].type->frame)
            have |= writes_of(&p->e[i], sc);
    for (int i = 0; i < p->n; i++) { /* read only what is there */
        const rdsph_effect *e = &p->e[i];
        const int ifc = e->type->target == RDSPH_TARGET_INTERFACE ? e->target : -1;
        unsigned miss = reads_of(e, sc) & ~have & ~RDSPH_F_A;
        if ((reads_of(e, sc) & RDSPH_F_A) && (ifc < 0 || !band[ifc]))
            miss |= RDSPH_F_A;
        if (miss) {
            rdsph_plan_label(p, i, sc, name, sizeof name);
            fields_text(miss, what, sizeof what);
            return rdsph_err_set(err, RDSPH_EFAIL,
                                 "internal: the plan's effect %d, %s, reads %s, which no "
                                 "earlier effect writes",
                                 i + 1, name, what);
        }
        if (!e->type->apply && (writes_of(e, sc) & RDSPH_F_A) && ifc >= 0)
            band[ifc] = 1;
        if (!e->type->apply)
            have |= writes_of(e, sc) & ~RDSPH_F_A;
    }
    for (int i = 0; i < p->n; i++) { /* and read it after what it derives from changed */
        const rdsph_effect *e = &p->e[i];
        const unsigned r = reads_of(e, sc);
        if (!e->type->apply || e->every == 0)
            continue;
        int j = r & RDSPH_F_G ? stale_by(p, sc, i, RDSPH_F_G, RDSPH_F_M, 1) : -1;
        const char *f = "G", *src = "m";
        if (j < 0 && (r & RDSPH_F_CFRAME))
            j = stale_by(p, sc, i, RDSPH_F_CFRAME, RDSPH_F_C, 0), f = "C (ghosts)", src = "C";
        if (j >= 0) {
            rdsph_plan_label(p, i, sc, name, sizeof name);
            rdsph_plan_label(p, j, sc, by, sizeof by);
            return rdsph_err_set(err, RDSPH_EFAIL,
                                 "internal: the plan's effect %d, %s, reads %s, stale: effect %d, "
                                 "%s, changes %s after it was last derived",
                                 i + 1, name, f, j + 1, by, src);
        }
    }
    return 0;
}

void rdsph_plan_print(const rdsph_plan *p, const rdsph_scene *sc, FILE *f)
{
    for (int i = 0; i < p->n; i++) {
        const rdsph_effect *e = &p->e[i];
        const rdsph_effect_type *t = e->type;
        char name[160], detail[512] = "";
        rdsph_plan_label(p, i, sc, name, sizeof name);
        if (t->describe && e->state)
            t->describe(e->state, sc, detail, sizeof detail);
        char when[48];
        if (!t->apply)
            snprintf(when, sizeof when, "set-up:");
        else if (e->strang)
            snprintf(when, sizeof when, "step (Strang):");
        else if (e->every == 1)
            snprintf(when, sizeof when, "step:  ");
        else if (e->every == 0)
            snprintf(when, sizeof when, "at outputs:");
        else
            snprintf(when, sizeof when, "every %d steps:", e->every);
        char rd[96], wr[96], ord[24] = "";
        fields_text(reads_of(e, sc), rd, sizeof rd);
        fields_text(writes_of(e, sc), wr, sizeof wr);
        if (t->order && e->state)
            snprintf(ord, sizeof ord, ", order %d", t->order(e->state));
        fprintf(f, "  %2d. %-34s %s reads %s, writes %s%s%s%s%s\n", i + 1, name, when, rd, wr, ord,
                detail[0] ? " (" : "", detail, detail[0] ? ")" : "");
    }
    /* the step's order in dt: the splitting's and its effects' lowest (a
     * step with one integrator in it is not split; multirate windows open
     * and close with half their time about the steps between, a symmetric
     * splitting, where no other integrator is split off every step) */
    int strang = 0, order = 2, integrators = 0, every_step = 0, windows = 0, m = 0;
    for (int i = 0; i < p->n; i++) {
        const rdsph_effect *e = &p->e[i];
        strang |= e->strang;
        if (e->type->apply && e->type->order && e->state && e->every != 0) {
            const int o = e->type->order(e->state);
            order = o > 0 && o < order ? o : order;
            integrators += o > 0;
            if (o > 0 && e->multirate && e->every > 1)
                windows++, m = e->every;
            else if (o > 0 && !e->strang)
                every_step++;
        }
    }
    const int symmetric = !strang && integrators > 1 && windows > 0 && every_step <= 1;
    order = strang || integrators <= 1 || symmetric ? order : 1;
    char how[96];
    snprintf(how, sizeof how, "symmetric windows (surface diffusion every %d steps about the rest)",
             m);
    fprintf(f, "  the step: %s, order %d in dt (the lowest of the splitting's and the effects')\n",
            strang             ? "Strang splitting (the exchange and bulk reactions about the rest)"
            : integrators <= 1 ? "one integrator (nothing split)"
            : symmetric        ? how
                               : "Lie splitting",
            order);
}
