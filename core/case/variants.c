/* variants.c — the `variants:` section of a case file: a list of
 * {name: NAME, set: {KEY: VALUE, ...}}, each KEY a path that --set accepts
 * and VALUE any YAML value.  A variant is the case with its settings
 * applied as overrides; `rdsph compare` runs them side by side.  The
 * values keep their positions in the case file, so a bad one is reported
 * at its own line. */
#include <stdio.h>
#include <string.h>

#include "parse.h"

/* The checked list node, or NULL (no section); errors for a bad one. */
static int section(rdsph_node *root, rdsph_err *e, rdsph_node **out)
{
    *out = NULL;
    rdsph_node *v = root->kind == RDSPH_NODE_MAP ? rdsph_node_get(root, "variants") : NULL;
    if (!v)
        return 0;
    TRY(rdsph_want(e, v, RDSPH_NODE_SEQ, "'variants' (a list of {name, set})"));
    static const char *const keys[] = {"name", "set"};
    for (int i = 0; i < v->n; i++) {
        rdsph_node *it = v->kids[i];
        TRY(rdsph_want(e, it, RDSPH_NODE_MAP, "a variant ({name: NAME, set: {KEY: VALUE}})"));
        TRY(rdsph_keys_allowed(e, it, "a variant", keys, N_(keys)));
        rdsph_node *nm = rdsph_node_get(it, "name");
        if (!nm)
            return rdsph_at(e, it, "a variant needs 'name'");
        char name[RDSPH_NAMELEN];
        TRY(rdsph_name(e, nm, "variant name", name));
        for (int j = 0; j < i; j++) {
            rdsph_node *other = rdsph_node_get(v->kids[j], "name");
            if (other && other->value && !strcmp(other->value, name))
                return rdsph_at(e, nm, "variant name '%s' is used twice (first at line %d)", name,
                                other->line);
        }
        rdsph_node *set = rdsph_node_get(it, "set");
        if (set)
            TRY(rdsph_want(e, set, RDSPH_NODE_MAP, "'set' ({KEY: VALUE, ...})"));
    }
    *out = v;
    return 0;
}

int rdsph_case_apply_variant(rdsph_doc *doc, const char *name, rdsph_err *e)
{
    rdsph_node *v;
    TRY(section(doc->root, e, &v));
    for (int i = 0; v && i < v->n; i++) {
        rdsph_node *nm = rdsph_node_get(v->kids[i], "name");
        if (!nm || strcmp(nm->value, name))
            continue;
        rdsph_node *set = rdsph_node_get(v->kids[i], "set");
        for (int k = 0; set && k < set->n; k++) {
            rdsph_node *val = rdsph_node_copy(set->kids[k]);
            if (!val)
                return rdsph_err_set(e, RDSPH_ENOMEM, "out of memory");
            TRY(rdsph_doc_set_path(doc, set->keys[k], val, set->file, set->kline[k], set->kcol[k],
                                   e));
        }
        return 0;
    }
    return 0; /* not in the file: a command-line variant */
}

int rdsph_case_variants(const char *file, const char *text, char (*names)[RDSPH_NAMELEN], int max,
                        int *n, rdsph_err *e)
{
    *n = 0;
    rdsph_doc doc;
    int rc = rdsph_doc_load(&doc, file, text, e);
    rdsph_node *v = NULL;
    if (!rc)
        rc = section(doc.root, e, &v);
    for (int i = 0; !rc && v && i < v->n; i++) {
        if (names && *n < max)
            snprintf(names[*n], RDSPH_NAMELEN, "%s", rdsph_node_get(v->kids[i], "name")->value);
        (*n)++;
    }
    rdsph_doc_fini(&doc);
    return rc;
}
