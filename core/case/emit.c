/* emit.c — the effective values of a validated case (defaults applied) as
 * YAML, for --dry-run and the output's provenance. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
/* The effective values of a validated case, defaults included. */
char *rdsph_case_effective_yaml(const rdsph_case *c)
{
    static const char *const kern[] = {"quintic", "wendland2", "wendland4", "cubic"};
    static const char *const faces[] = {"symmetry", "no-flux", "fixed", "flux", "periodic"};
    size_t cap = 8192 + 512 * (size_t)(c->nsp + c->nif + c->nout);
    char *b = malloc(cap);
    if (!b)
        return NULL;
    size_t u = 0;
#define P(...) u += (size_t)snprintf(b + u, u < cap ? cap - u : 0, __VA_ARGS__)
    P("dimension: %d\ndx: %.15g\nkernel: %s\nparticles: [%d, %d", c->dim, c->dx, kern[c->kernel],
      c->n[0], c->n[1]);
    if (c->dim == 3)
        P(", %d", c->n[2]);
    P("]\nboundaries: {");
    for (int f = 0; f < 2 * c->dim; f++) {
        P("%s%s: ", f ? ", " : "", rdsph_case_face_names[f]);
        if (c->face[f].kind != RDSPH_FACE_FIXED && c->face[f].kind != RDSPH_FACE_FLUX) {
            P("%s", faces[c->face[f].kind]);
            continue;
        }
        P("{%s: {", c->face[f].kind == RDSPH_FACE_FIXED ? "fixed" : "flux");
        int first = 1;
        for (int s = 0; s < c->nsp; s++)
            if (c->face[f].has[s]) {
                P("%s%s: %.15g", first ? "" : ", ", c->sp[s].name, c->face[f].value[s]);
                first = 0;
            }
        P("}}");
    }
    P("}\nwalls: %s\nspecies:\n", c->walls_cut == 2 ? "weighted"
                                  : c->walls_cut    ? "cut"
                                                    : "staircase");
    for (int s = 0; s < c->nsp; s++) {
        P("  - {name: %s, diffusivity: {", c->sp[s].name);
        int first = 1;
        for (int p = 0; p < c->nph; p++)
            if (c->sp[s].soluble[p]) {
                P("%s%s: %.15g", first ? "" : ", ", c->phase[p], c->sp[s].D[p]);
                first = 0;
            }
        if (isnan(c->sp[s].cmin))
            P("}, surface_diffusivity: {");
        else
            P("}, min_concentration: %.15g, surface_diffusivity: {", c->sp[s].cmin);
        for (int k = 0; k < c->nif; k++)
            P("%s%s: %.15g", k ? ", " : "", c->ifc[k].name, c->sp[s].Ds[k]);
        P("}}\n");
    }
    P("interfaces:%s\n", c->nif ? "" : " []");
    for (int k = 0; k < c->nif; k++) {
        const rdsph_model *m = &c->ifc[k].plugin->model;
        P("  - {name: %s, model: %s, version: \"%s\", file: \"%s\", band: %s, slots: {",
          c->ifc[k].name, m->name, m->version ? m->version : "", c->ifc[k].plugin->path,
          c->ifc[k].sides == 3 ? "two-sided" : "one-sided");
        for (int a = 0; a < m->nslots; a++)
            P("%s%s: %s", a ? ", " : "", m->slots[a].name, c->sp[c->ifc[k].slot_species[a]].name);
        P("}, parameters: {");
        for (int q = 0; q < m->nparams; q++)
            P("%s%s: %.15g", q ? ", " : "", m->params[q].name, c->ifc[k].params[q]);
        P("}}\n");
    }
    P("time: {end: %.15g, dt: ", c->t_end);
    if (c->dt_auto)
        P("auto");
    else
        P("%.15g", c->dt);
    P(", safety: %g, exchange: %s, allow_switch: %s, newton_max: %d, newton_tol: %g, "
      "surface_diffusion: %s, surface_positivity: %s, multirate: %s, multirate_window: %d, "
      "checkpoint_every: %g, "
      "tolerance: %g, exchange_reads: %s, bulk: %s}\n",
      c->safety,
      !c->implicit                                   ? "explicit"
      : c->exchange_scheme == RDSPH_EXCHANGE_SDIRK2  ? "sdirk2"
      : c->exchange_scheme == RDSPH_EXCHANGE_AUTO    ? "auto"
      : c->exchange_scheme == RDSPH_EXCHANGE_COUPLED ? "coupled"
                                                     : "implicit",
      c->allow_switch ? "true" : "false", c->newton_max, c->newton_tol,
      (const char *const[]){"diffuse", "tangential", "consistent"}[c->surfdiff_mode],
      c->surf_refill ? "refill" : "report", c->multirate ? "true" : "false", c->mr_window,
      c->checkpoint_every, c->tolerance, c->exchange_reads_wall ? "wall" : "particle",
      (const char *const[]){"explicit", "implicit", "rkl2"}[c->bulk_implicit]);
    P("output: {file: \"%s\", times: [", c->outfile);
    for (int i = 0; i < c->nout && u < cap; i++)
        P("%s%.15g", i ? ", " : "", c->tout[i]);
    P("], compression: %d, series_every: %.15g, reference: %s}\n", c->zlevel, c->series_every,
      c->reference == RDSPH_REF_CYLINDER   ? "hollow-cylinder"
      : c->reference == RDSPH_REF_KINETICS ? "langmuir-kinetics"
                                           : "none");
#undef P
    if (u >= cap)
        b[cap - 1] = 0;
    return b;
}
