/* parse.h — what the case parser's files share (case.c, shapes.c,
 * species.c, interfaces.c, emit.c).  Private to core/case. */
#ifndef RDSPH_CASE_PARSE_H
#define RDSPH_CASE_PARSE_H

#include "case.h"
#include "schema.h"

#define N_(a) ((int)(sizeof(a) / sizeof((a)[0])))
#define TRY(x)                                                                                     \
    do {                                                                                           \
        int rc_ = (x);                                                                             \
        if (rc_)                                                                                   \
            return rc_;                                                                            \
    } while (0)

extern const char *const rdsph_case_face_names[6];

/* A name that must be one of a list (phases, species...): the index, or
 * an error at n naming the alternatives. */
int rdsph_case_lookup(rdsph_err *e, const rdsph_node *n, const char *what, const char *name,
                      char (*names)[RDSPH_NAMELEN], int count, int *out);
int rdsph_case_phase_of(rdsph_case *c, rdsph_err *e, const rdsph_node *n, int *out);
int rdsph_case_species_of(rdsph_case *c, rdsph_err *e, const rdsph_node *n, int *out);

/* A shape; extra_key is one more key the caller allows (or NULL). */
int rdsph_case_parse_shape(rdsph_case *c, rdsph_err *e, rdsph_node *n, rdsph_shape *s,
                           const char *extra_key);
int rdsph_case_parse_species(rdsph_case *c, rdsph_err *e, rdsph_node *n);
/* The per-interface species keys, once the interfaces are known. */
int rdsph_case_parse_species_surface(rdsph_case *c, rdsph_err *e, rdsph_node *n);
int rdsph_case_parse_interfaces(rdsph_case *c, rdsph_err *e, rdsph_node *n);
int rdsph_case_parse_reactions(rdsph_case *c, rdsph_err *e, rdsph_node *n);
int rdsph_case_parse_time(rdsph_case *c, rdsph_err *e, rdsph_node *n); /* time.c */
/* Where node n is (file, line, column), or nothing for NULL. */
void rdsph_case_pos_of(rdsph_pos *p, const rdsph_node *n);
int rdsph_case_model_use(rdsph_case *c, rdsph_err *e, rdsph_node *f, const char *kind,
                         const char *name, rdsph_plugin **pl, int *slot_species, double *params);
char *rdsph_case_effective_yaml(const rdsph_case *c);
/* Apply the settings of the file's variant `name` to doc (nothing if the
 * file has no such variant). */
int rdsph_case_apply_variant(rdsph_doc *doc, const char *name, rdsph_err *e);

#endif
