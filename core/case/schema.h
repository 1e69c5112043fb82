/* schema.h — typed access to YAML nodes for the case validator: every
 * accessor marks the keys it reads, converts with range checks, and writes
 * FILE:LINE:COL: error: messages with the bad value and what is allowed. */
#ifndef RDSPH_SCHEMA_H
#define RDSPH_SCHEMA_H

#include "node.h"

int rdsph_at(rdsph_err *e, const rdsph_node *n, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
int rdsph_at_key(rdsph_err *e, const rdsph_node *map, int i, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* Require a kind; what names the thing ("'domain'"). */
int rdsph_want(rdsph_err *e, const rdsph_node *n, rdsph_node_kind k, const char *what);
/* Every key of map must be in allowed; otherwise an error with did-you-mean. */
int rdsph_keys_allowed(rdsph_err *e, const rdsph_node *map, const char *what,
                       const char *const *allowed, int nallowed);
int rdsph_num(rdsph_err *e, const rdsph_node *n, const char *what, double lo, double hi,
              int open_lo, double *out);
int rdsph_int(rdsph_err *e, const rdsph_node *n, const char *what, long lo, long hi, long *out);
int rdsph_bool(rdsph_err *e, const rdsph_node *n, const char *what, int *out);
/* Scalar string, or one of choices (returns its index in *idx if choices). */
int rdsph_choice(rdsph_err *e, const rdsph_node *n, const char *what, const char *const *choices,
                 int nchoices, int *idx);
int rdsph_vec(rdsph_err *e, const rdsph_node *n, const char *what, int dim, double *out);
int rdsph_name(rdsph_err *e, const rdsph_node *n, const char *what, char *out);

#endif
