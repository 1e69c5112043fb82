/* interfaces.c — the interfaces section: the two phases, the reaction
 * plugin (loaded by name or path), the mapping of the model's slots to
 * species, its parameters checked against the bounds the model declares,
 * and which sides carry the band. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mech.h"
#include "parse.h"

static int model_params(rdsph_err *e, rdsph_node *f, const char *kind, const char *name,
                        const rdsph_model *m, double *params);

/* "model 'M' has no KIND 'K' (did you mean ..?); its KINDs: a, b" at key j */
static int no_such(rdsph_err *e, const rdsph_node *map, int j, const char *model, const char *kind,
                   const char *const *names, int n)
{
    char list[1024], hint[128];
    rdsph_join(list, sizeof list, names, n);
    return rdsph_at_key(e, map, j, "model '%s' has no %s '%s'%s; its %ss: %s", model, kind,
                        map->keys[j], rdsph_did_you_mean(hint, sizeof hint, map->keys[j], names, n),
                        kind, n ? list : "none");
}

/* The model an interface or a reaction (kind) named name uses: the plugin
 * of f's 'model' (a path relative to the case file), its slots mapped to
 * species, its parameters checked against the bounds it declares. */
int rdsph_case_model_use(rdsph_case *c, rdsph_err *e, rdsph_node *f, const char *kind,
                         const char *name, rdsph_plugin **pl, int *slot_species, double *params)
{
    rdsph_node *v = rdsph_node_get(f, "model"), *mech = rdsph_node_get(f, "mechanism");
    if (mech) {
        if (v)
            return rdsph_at(e, v,
                            "%s '%s' has both 'model' and 'mechanism': give one (a variant that "
                            "swaps them sets the other to null)",
                            kind, name);
        rdsph_node *sl = rdsph_node_get(f, "slots");
        if (sl)
            return rdsph_at(e, sl,
                            "a mechanism's species are the case's, by name: remove 'slots' from "
                            "%s '%s'",
                            kind, name);
        TRY(rdsph_mech_build(c, e, mech, kind, name, pl, slot_species, params));
        return model_params(e, f, kind, name, &(*pl)->model, params);
    }
    if (!v)
        return rdsph_at(e, f,
                        "%s '%s' needs 'model' (a plugin name or a path to a .so) or "
                        "'mechanism' (reactions as equations)",
                        kind, name);
    TRY(rdsph_want(e, v, RDSPH_NODE_SCALAR, "'model'"));
    char path[1200];
    const char *mname = v->value;
    if (strchr(mname, '/') && mname[0] != '/') {
        /* relative paths are relative to the case file */
        const char *slash = strrchr(c->file, '/');
        if (slash)
            snprintf(path, sizeof path, "%.*s/%s", (int)(slash - c->file), c->file, mname);
        else
            snprintf(path, sizeof path, "%s", mname);
        mname = path;
    }
    rdsph_err pe;
    if (rdsph_plugin_open(mname, pl, &pe)) {
        char quoted[RDSPH_ERRLEN + 600];
        return rdsph_at(e, v, "%s '%s': %s", kind, name,
                        rdsph_err_format(&pe, NULL, quoted, sizeof quoted));
    }
    const rdsph_model *m = &(*pl)->model;
    const int want_bulk = strcmp(kind, "reaction") == 0;
    if (want_bulk != (m->kind == RDSPH_MODEL_BULK))
        return rdsph_at(e, v,
                        want_bulk ? "model '%s' is a wall model (interface chemistry): name it "
                                    "under 'interfaces:'; 'reactions:' takes bulk models "
                                    "(RDSPH_MODEL_BULK, e.g. first_order, bimolecular)"
                                  : "model '%s' is a bulk model (reactions inside a phase): name "
                                    "it under 'reactions:', not 'interfaces:'",
                        m->name);
    /* slots */
    for (int a = 0; a < RDSPH_MODEL_MAX_SLOTS; a++)
        slot_species[a] = -1;
    rdsph_node *sl = rdsph_node_get(f, "slots");
    if (sl) {
        TRY(rdsph_want(e, sl, RDSPH_NODE_MAP, "'slots' ({SLOT: SPECIES})"));
        for (int j = 0; j < sl->n; j++) {
            int a = rdsph_plugin_slot_index(m, sl->keys[j]);
            if (a < 0) {
                const char *names[RDSPH_MODEL_MAX_SLOTS];
                for (int b = 0; b < m->nslots; b++)
                    names[b] = m->slots[b].name;
                return no_such(e, sl, j, m->name, "slot", names, m->nslots);
            }
            TRY(rdsph_case_species_of(c, e, sl->kids[j], &slot_species[a]));
            for (int b = 0; b < m->nslots; b++)
                if (b != a && slot_species[b] == slot_species[a])
                    return rdsph_at(e, sl->kids[j],
                                    "species '%s' is mapped to two slots of %s '%s'",
                                    sl->kids[j]->value, kind, name);
        }
    }
    for (int a = 0; a < m->nslots; a++)
        if (slot_species[a] < 0)
            return rdsph_at(e, sl ? sl : f,
                            "slot '%s' of model '%s' is not mapped to a species: add "
                            "'slots: {%s: SPECIES}' to %s '%s'",
                            m->slots[a].name, m->name, m->slots[a].name, kind, name);
    for (int k = 0; k < m->nparams; k++)
        params[k] = m->params[k].def;
    return model_params(e, f, kind, name, m, params);
}

/* The model's parameters from f's 'parameters' over the values in params
 * (the defaults), checked against the bounds the model declares. */
static int model_params(rdsph_err *e, rdsph_node *f, const char *kind, const char *name,
                        const rdsph_model *m, double *params)
{
    int given[RDSPH_MODEL_MAX_PARAMS] = {0};
    rdsph_node *pr = rdsph_node_get(f, "parameters");
    if (pr) {
        TRY(rdsph_want(e, pr, RDSPH_NODE_MAP, "'parameters' ({NAME: value})"));
        for (int j = 0; j < pr->n; j++) {
            int k = rdsph_plugin_param_index(m, pr->keys[j]);
            if (k < 0) {
                const char *names[RDSPH_MODEL_MAX_PARAMS];
                for (int q = 0; q < m->nparams; q++)
                    names[q] = m->params[q].name;
                return no_such(e, pr, j, m->name, "parameter", names, m->nparams);
            }
            const rdsph_model_param *q = &m->params[k];
            double val;
            char what[160];
            snprintf(what, sizeof what, "parameter '%s' of model '%s'", q->name, m->name);
            TRY(rdsph_num(e, pr->kids[j], what, -HUGE_VAL, HUGE_VAL, 0, &val));
            if (val < q->min || val > q->max)
                return rdsph_at(e, pr->kids[j],
                                "parameter '%s' = %s is outside [%g, %g] declared by model "
                                "'%s' (%s)",
                                q->name, pr->kids[j]->value, q->min, q->max, m->name,
                                q->doc ? q->doc : "");
            params[k] = val;
            given[k] = 1;
        }
    }
    for (int k = 0; k < m->nparams; k++)
        if (!given[k]) {
            if (m->params[k].required)
                return rdsph_at(e, pr ? pr : f,
                                "model '%s' requires parameter '%s' (%s, unit %s): add it "
                                "under 'parameters' of %s '%s'",
                                m->name, m->params[k].name,
                                m->params[k].doc ? m->params[k].doc : "",
                                m->params[k].unit ? m->params[k].unit : "-", kind, name);
        }
    if (m->validate) {
        char msg[256] = "";
        if (rdsph_plugin_validate(m, params, msg, sizeof msg))
            return rdsph_at(e, pr ? pr : f, "model '%s' rejects its parameters: %s", m->name,
                            msg[0] ? msg : "(no reason given)");
    }
    return 0;
}

int rdsph_case_parse_interfaces(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    static const char *const keys[] = {"name",  "phases",     "model",
                                       "slots", "parameters", "mechanism"};
    TRY(rdsph_want(e, n, RDSPH_NODE_SEQ, "'interfaces'"));
    if (n->n > RDSPH_MAXIF)
        return rdsph_at(e, n, "at most %d interfaces are allowed, got %d", RDSPH_MAXIF, n->n);
    for (int i = 0; i < n->n; i++) {
        rdsph_node *f = n->kids[i];
        rdsph_interface *ifc = &c->ifc[i];
        TRY(rdsph_want(e, f, RDSPH_NODE_MAP, "an interface entry"));
        TRY(rdsph_keys_allowed(e, f, "an interface entry", keys, N_(keys)));
        c->nif = i + 1;
        ifc->line = f->line, ifc->col = f->col;
        rdsph_node *v = rdsph_node_get(f, "phases");
        if (!v || v->kind != RDSPH_NODE_SEQ || v->n != 2)
            return rdsph_at(e, v ? v : f, "an interface needs 'phases: [A, B]' (two phases)");
        TRY(rdsph_case_phase_of(c, e, v->kids[0], &ifc->ph[0]));
        TRY(rdsph_case_phase_of(c, e, v->kids[1], &ifc->ph[1]));
        if (ifc->ph[0] == ifc->ph[1])
            return rdsph_at(e, v, "an interface needs two different phases, got '%s' twice",
                            c->phase[ifc->ph[0]]);
        if ((v = rdsph_node_get(f, "name")))
            TRY(rdsph_name(e, v, "interface name", ifc->name));
        else
            snprintf(ifc->name, sizeof ifc->name, "%s/%s", c->phase[ifc->ph[0]],
                     c->phase[ifc->ph[1]]);
        for (int j = 0; j < i; j++)
            if (!strcmp(c->ifc[j].name, ifc->name))
                return rdsph_at(e, f, "interface '%s' defined twice", ifc->name);
        TRY(rdsph_case_model_use(c, e, f, "interface", ifc->name, &ifc->plugin, ifc->slot_species,
                                 ifc->params));
        const rdsph_model *m = &ifc->plugin->model;
        /* one species on one wall has one model */
        for (int j = 0; j < i; j++) {
            const rdsph_interface *o = &c->ifc[j];
            if (!((o->ph[0] == ifc->ph[0] && o->ph[1] == ifc->ph[1]) ||
                  (o->ph[0] == ifc->ph[1] && o->ph[1] == ifc->ph[0])))
                continue;
            for (int a = 0; a < m->nslots; a++)
                for (int q = 0; q < o->plugin->model.nslots; q++)
                    if (o->slot_species[q] == ifc->slot_species[a])
                        return rdsph_at(e, f,
                                        "interfaces '%s' and '%s' are both on the walls between "
                                        "'%s' and '%s' and both act on species '%s': a species "
                                        "has one model on one wall (put the chemistry in one "
                                        "model, or make the walls different phases)",
                                        o->name, ifc->name, c->phase[ifc->ph[0]],
                                        c->phase[ifc->ph[1]], c->sp[ifc->slot_species[a]].name);
        }
        rdsph_node *sl = rdsph_node_get(f, "slots");
        /* roles: a bulk slot needs a species with a bulk, a surface-only
         * species fills a surface-only slot */
        int bulk0 = -1;
        for (int a = 0; a < m->nslots; a++) {
            const int role = rdsph_model_role(m, a);
            const rdsph_species *spa = &c->sp[ifc->slot_species[a]];
            rdsph_node *at = sl ? sl : f; /* the slot's entry, where the case names it */
            for (int j = 0; sl && j < sl->n; j++)
                if (!strcmp(sl->keys[j], m->slots[a].name))
                    at = sl->kids[j];
            if (role != RDSPH_ROLE_SURFACE && spa->surface_only)
                return rdsph_at(e, at,
                                "slot '%s' of model '%s' is %s, but species '%s' is "
                                "surface_only: map a species with a bulk to it",
                                m->slots[a].name, m->name,
                                role == RDSPH_ROLE_BULK ? "bulk-only" : "bulk-and-surface",
                                spa->name);
            if (role != RDSPH_ROLE_SURFACE && bulk0 < 0)
                bulk0 = a;
        }
        if (bulk0 < 0)
            return rdsph_at(e, f,
                            "interface '%s': every slot of model '%s' is surface-only, so it "
                            "exchanges nothing with a bulk: a wall model needs at least one "
                            "slot with a bulk role",
                            ifc->name, m->name);
        /* sides: a side carries the band if every mapped species with a
         * bulk is soluble there */
        ifc->sides = 0;
        for (int side = 0; side < 2; side++) {
            int all = 1, any = 0;
            for (int a = 0; a < m->nslots; a++) {
                if (rdsph_model_role(m, a) == RDSPH_ROLE_SURFACE)
                    continue;
                int sol = c->sp[ifc->slot_species[a]].soluble[ifc->ph[side]];
                all &= sol;
                any |= sol;
            }
            if (all)
                ifc->sides |= 1 << side;
            else if (any)
                return rdsph_at(e, f,
                                "interface '%s': the species mapped to model '%s' differ in "
                                "solubility in phase '%s'; rdsph needs them all soluble or all "
                                "insoluble on each side (split the interface)",
                                ifc->name, m->name, c->phase[ifc->ph[side]]);
        }
        if (!ifc->sides)
            return rdsph_at(e, f,
                            "interface '%s': species '%s' is insoluble in both phases '%s' and "
                            "'%s'; give it a diffusivity (0 is allowed) in at least one",
                            ifc->name, c->sp[ifc->slot_species[bulk0]].name, c->phase[ifc->ph[0]],
                            c->phase[ifc->ph[1]]);
    }
    return 0;
}

int rdsph_case_parse_reactions(rdsph_case *c, rdsph_err *e, rdsph_node *n)
{
    static const char *const keys[] = {"name",  "phase",      "model",
                                       "slots", "parameters", "mechanism"};
    TRY(rdsph_want(e, n, RDSPH_NODE_SEQ, "'reactions'"));
    if (n->n > RDSPH_MAXRXN)
        return rdsph_at(e, n, "at most %d reactions are allowed, got %d", RDSPH_MAXRXN, n->n);
    for (int i = 0; i < n->n; i++) {
        rdsph_node *f = n->kids[i];
        rdsph_reaction *rx = &c->rx[i];
        TRY(rdsph_want(e, f, RDSPH_NODE_MAP, "a reaction entry"));
        TRY(rdsph_keys_allowed(e, f, "a reaction entry", keys, N_(keys)));
        c->nrx = i + 1;
        rdsph_node *v = rdsph_node_get(f, "phase");
        if (!v)
            return rdsph_at(e, f, "a reaction needs 'phase: PHASE' (the phase it runs in)");
        TRY(rdsph_case_phase_of(c, e, v, &rx->ph));
        if ((v = rdsph_node_get(f, "name")))
            TRY(rdsph_name(e, v, "reaction name", rx->name));
        else
            snprintf(rx->name, sizeof rx->name, "reaction%d", i + 1);
        for (int j = 0; j < i; j++)
            if (!strcmp(c->rx[j].name, rx->name))
                return rdsph_at(e, f, "reaction '%s' defined twice", rx->name);
        TRY(rdsph_case_model_use(c, e, f, "reaction", rx->name, &rx->plugin, rx->slot_species,
                                 rx->params));
        const rdsph_model *m = &rx->plugin->model;
        for (int a = 0; a < m->nslots; a++) {
            const rdsph_species *sp = &c->sp[rx->slot_species[a]];
            if (sp->surface_only)
                return rdsph_at(e, rdsph_node_get(f, "slots") ? rdsph_node_get(f, "slots") : f,
                                "reaction '%s': species '%s' (slot '%s') is surface_only: a bulk "
                                "reaction needs species with a bulk",
                                rx->name, sp->name, m->slots[a].name);
            if (!sp->soluble[rx->ph])
                return rdsph_at(e, rdsph_node_get(f, "slots") ? rdsph_node_get(f, "slots") : f,
                                "reaction '%s' runs in phase '%s', where species '%s' (slot "
                                "'%s') is insoluble: give it a diffusivity there (0 is allowed)",
                                rx->name, c->phase[rx->ph], sp->name, m->slots[a].name);
        }
    }
    return 0;
}

rdsph_plugin *rdsph_case_entry_model(const rdsph_case *c, const char *name, const double **params)
{
    for (int k = 0; k < c->nif; k++)
        if (!strcmp(c->ifc[k].name, name))
            return *params = c->ifc[k].params, c->ifc[k].plugin;
    for (int r = 0; r < c->nrx; r++)
        if (!strcmp(c->rx[r].name, name))
            return *params = c->rx[r].params, c->rx[r].plugin;
    return NULL;
}
