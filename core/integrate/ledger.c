/* ledger.c — what chemistry converted, as named columns (effect.h's
 * ledger): per species the mass converted away; per interface and slot
 * the uptake from the bulk and the release into it, the surface's gain and
 * what was converted (uptake less release less gain: 0 for a version-1
 * model, whose surface gains what its bulk loses); per bulk reaction each slot's
 * mass produced; and for every conserved combination a model declares, its
 * drift through that model relative to the amounts it moved (round-off
 * where the model keeps its law).  Outputs, the run summary, `rdsph series`
 * and `rdsph compare` all read these columns. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"

/* the drift of law l of model m from the slots' uptake u and gain g (a
 * wall model) or production g (a bulk model), relative to what moved */
static double drift(const rdsph_model *m, int l, const double *u, const double *g, int bulk)
{
    const double *wc = m->laws[l].wc, *wg = m->laws[l].wg;
    double sum = 0, scale = 0;
    for (int a = 0; a < m->nslots; a++) {
        const double tc = wc ? (bulk ? wc[a] * g[a] : -wc[a] * u[a]) : 0;
        const double tg = wg && !bulk ? wg[a] * g[a] : 0;
        sum += tc + tg, scale += fabs(tc) + fabs(tg);
    }
    return scale > 0 ? sum / scale : 0;
}

int rdsph_sim_ledger(const rdsph_sim *s, char (*name)[RDSPH_LEDGER_NAME], double *val, int max)
{
    const rdsph_case *c = s->c;
    const double *L = s->ledger;
    int n = 0;
    if (c->nif == 0 && c->nrx == 0)
        return 0;
#define COL(V, ...)                                                                                \
    do {                                                                                           \
        if (n < max) {                                                                             \
            snprintf(name[n], RDSPH_LEDGER_NAME, __VA_ARGS__);                                     \
            val[n] = (V);                                                                          \
        }                                                                                          \
        n++;                                                                                       \
    } while (0)
    for (int sp = 0; sp < c->nsp; sp++)
        COL(L[RDSPH_LEDGER_CONV(sp)], "converted:%s", c->sp[sp].name);
    for (int k = 0; k < c->nif; k++) {
        const rdsph_interface *f = &c->ifc[k];
        const rdsph_model *m = &f->plugin->model;
        double u[RDSPH_MODEL_MAX_SLOTS], g[RDSPH_MODEL_MAX_SLOTS];
        for (int a = 0; a < m->nslots; a++) {
            const char *sp = c->sp[f->slot_species[a]].name;
            const double up = L[RDSPH_LEDGER_UP(k, a)], rel = L[RDSPH_LEDGER_UP(k, a) + 1];
            u[a] = up - rel, g[a] = L[RDSPH_LEDGER_UP(k, a) + 2];
            COL(up, "uptake:%s:%s", f->name, sp);
            COL(rel, "release:%s:%s", f->name, sp);
            COL(g[a], "surface_gain:%s:%s", f->name, sp);
            COL(f->plugin->v2 ? u[a] - g[a] : 0.0, "converted:%s:%s", f->name, sp);
        }
        for (int l = 0; l < m->nlaws; l++)
            COL(drift(m, l, u, g, 0), "drift:%s:%s", f->name, m->laws[l].name);
    }
    for (int r = 0; r < c->nrx; r++) {
        const rdsph_reaction *x = &c->rx[r];
        const rdsph_model *m = &x->plugin->model;
        double g[RDSPH_MODEL_MAX_SLOTS];
        for (int a = 0; a < m->nslots; a++) {
            g[a] = L[RDSPH_LEDGER_RX(r, a)];
            COL(g[a], "produced:%s:%s", x->name, c->sp[x->slot_species[a]].name);
        }
        for (int l = 0; l < m->nlaws; l++)
            COL(drift(m, l, NULL, g, 1), "drift:%s:%s", x->name, m->laws[l].name);
    }
    for (int sp = 0; sp < c->nsp; sp++)
        if (!c->sp[sp].surface_only)
            COL(L[RDSPH_LEDGER_CLIP(sp)], "clipped:%s", c->sp[sp].name);
#undef COL
    return n;
}

void rdsph_sim_print_ledger(const rdsph_sim *s, FILE *f)
{
    char(*name)[RDSPH_LEDGER_NAME] = malloc(sizeof *name * RDSPH_LEDGER_MAX);
    double *val = malloc(sizeof(double) * RDSPH_LEDGER_MAX);
    const int n = name && val ? rdsph_sim_ledger(s, name, val, RDSPH_LEDGER_MAX) : 0;
    if (n <= 0) {
        free(name), free(val);
        return;
    }
    fprintf(f, "  chemistry (mass; uptake from the bulk into the wall, release back into it):\n");
    for (int i = 0; i < n && i < RDSPH_LEDGER_MAX; i++) {
        if (!strncmp(name[i], "drift:", 6))
            fprintf(f, "    %-40s %.2e (relative: the model's conserved combination)\n", name[i],
                    val[i]);
        else
            fprintf(f, "    %-40s %.10g\n", name[i], val[i]);
    }
    free(name), free(val);
}
