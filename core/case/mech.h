/* mech.h — reaction mechanisms written in the case file (docs/mechanisms.md):
 * reactions as equations ("A + (s) <=> A(s)", "A(s) + B(s) => P + 2 (s)")
 * with mass-action, Arrhenius or expression rates, turned into a reaction
 * model that the core evaluates like a plugin.  The rates and their exact
 * Jacobian come from symbolic differentiation (sym.h) and run as a tape
 * over blocks of particles; the conservation laws (elements and sites) and
 * the sparsity follow from the stoichiometry.
 *
 * The mechanism's species are the case's species by name: "X" is species
 * X in the bulk next to the wall (its C), "X(s)" the same species adsorbed
 * (its Gamma on the interface), "(s)" an empty site. */
#ifndef RDSPH_MECH_H
#define RDSPH_MECH_H

#include <stdio.h>

#include "case.h"

typedef struct rdsph_mech rdsph_mech;

/* Build the model of the mechanism node m (the value of 'mechanism:') of
 * the interface or bulk reaction (kind "interface" or "reaction") named
 * name: a plugin whose ops evaluate it, its slots mapped to species
 * (slot_species) and its parameters' values (params, the defaults the
 * mechanism gives).  Errors at the mechanism's own lines. */
int rdsph_mech_build(const rdsph_case *c, rdsph_err *e, const rdsph_node *m, const char *kind,
                     const char *name, rdsph_plugin **pl, int *slot_species, double *params);

/* The mechanism behind a plugin, or NULL (a shared object's model). */
const rdsph_mech *rdsph_mech_of(const rdsph_plugin *pl);

/* Print its species, roles, reactions, rate laws and conservation laws. */
void rdsph_mech_describe(const rdsph_mech *m, const double *params, FILE *f);

/* Write an equivalent C plugin (rdsph/model.h) named model_name: the same
 * slots, parameters, laws and sparsity, rates and Jacobian computing
 * bitwise what the mechanism computes. */
int rdsph_mech_emit_c(const rdsph_mech *m, const char *model_name, FILE *f);

/* The case species of slot a. */
int rdsph_mech_slot_species(const rdsph_mech *m, int a);

/* The operation counts of its rates and Jacobian tapes (per particle). */
void rdsph_mech_size(const rdsph_mech *m, int *rates_ops, int *jacobian_ops);

#endif
