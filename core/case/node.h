/* node.h — a YAML document as a tree whose every node keeps the file, line
 * and column it came from, so that every error can lead with FILE:LINE:COL
 * (Lua's luaL_where).  Built from libyaml's event stream. */
#ifndef RDSPH_NODE_H
#define RDSPH_NODE_H

#include "../util.h"

typedef enum { RDSPH_NODE_SCALAR, RDSPH_NODE_MAP, RDSPH_NODE_SEQ } rdsph_node_kind;

typedef struct rdsph_node {
    rdsph_node_kind kind;
    const char *file;  /* not owned: points into the document */
    int line, col;     /* 1-based */
    char *value;       /* scalar text */
    int quoted;        /* scalar was quoted: never a number */
    int n;             /* children (seq items, or map pairs) */
    int cap;           /* room in kids (and keys, kline, kcol) */
    char **keys;       /* map keys (n) */
    int *kline, *kcol; /* key positions */
    struct rdsph_node **kids;
    int used; /* set by the schema walker: unknown keys are errors */
} rdsph_node;

#define RDSPH_DOC_MAXNAMES 64

typedef struct rdsph_doc {
    char *file;
    rdsph_node *root;
    char *names[RDSPH_DOC_MAXNAMES]; /* override names nodes refer to */
    int nnames;
} rdsph_doc;

/* Parse a YAML file (or, with text != NULL, the string text under the name
 * file).  On a syntax error returns RDSPH_EINPUT with FILE:LINE:COL. */
int rdsph_doc_load(rdsph_doc *doc, const char *file, const char *text, rdsph_err *err);
void rdsph_doc_fini(rdsph_doc *doc);
void rdsph_node_free(rdsph_node *n);

/* Child of a map by key, or NULL. */
rdsph_node *rdsph_node_get(rdsph_node *map, const char *key);
/* Replace (or add) map[key] with val; takes ownership of val. */
void rdsph_node_set(rdsph_node *map, const char *key, rdsph_node *val);
rdsph_node *rdsph_node_new_scalar(const char *file, int line, int col, const char *value);

/* Apply an override "KEY=VALUE": KEY is a dotted path; a path component
 * that names a sequence entry matches the entry whose `name` is that
 * component (or a numeric index).  VALUE is parsed as YAML.  Errors name
 * the override as "--set KEY=VALUE". */
int rdsph_doc_override(rdsph_doc *doc, const char *assign, rdsph_err *err);

/* Put val (owned) at the dotted path, as an override does (an unquoted
 * null removes the key instead, so its default applies); errors are
 * reported at file:line:col (line 0: the file alone). */
int rdsph_doc_set_path(rdsph_doc *doc, const char *path, rdsph_node *val, const char *file,
                       int line, int col, rdsph_err *err);
/* Deep copy (positions kept), or NULL. */
rdsph_node *rdsph_node_copy(const rdsph_node *n);

/* Write the tree back as YAML (the resolved case). Returns a malloc'd
 * string. */
char *rdsph_node_to_yaml(const rdsph_node *n);

#endif
