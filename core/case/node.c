/* node.c — YAML documents as position-carrying trees (libyaml events),
 * overrides by dotted path, and emission back to YAML text. */
#include "node.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <errno.h>
#include <yaml.h>

static rdsph_node *node_new(rdsph_node_kind k, const char *file, const yaml_mark_t *m)
{
    rdsph_node *n = calloc(1, sizeof *n);
    if (!n)
        return NULL;
    n->kind = k;
    n->file = file;
    n->line = (int)m->line + 1;
    n->col = (int)m->column + 1;
    return n;
}

rdsph_node *rdsph_node_new_scalar(const char *file, int line, int col, const char *value)
{
    rdsph_node *n = calloc(1, sizeof *n);
    if (!n)
        return NULL;
    n->kind = RDSPH_NODE_SCALAR;
    n->file = file;
    n->line = line;
    n->col = col;
    n->value = rdsph_strdup(value);
    return n;
}

void rdsph_node_free(rdsph_node *n)
{
    if (!n)
        return;
    for (int i = 0; i < n->n; i++) {
        rdsph_node_free(n->kids[i]);
        if (n->keys)
            free(n->keys[i]);
    }
    free(n->kids);
    free(n->keys);
    free(n->kline);
    free(n->kcol);
    free(n->value);
    free(n);
}

static int add_kid(rdsph_node *p, rdsph_node *k, char *key, int kl, int kc)
{
    if (p->n >= p->cap) { /* geometric growth: 65,536 entries in linear time */
        const size_t cap = p->n < 2 ? 4 : 2 * (size_t)p->n;
        rdsph_node **nk = realloc(p->kids, sizeof *nk * cap);
        if (!nk)
            return -1;
        p->kids = nk;
        if (p->kind == RDSPH_NODE_MAP) {
            char **keys = realloc(p->keys, sizeof *keys * cap);
            if (!keys)
                return -1;
            p->keys = keys;
            int *l = realloc(p->kline, sizeof *l * cap);
            if (!l)
                return -1;
            p->kline = l;
            int *c = realloc(p->kcol, sizeof *c * cap);
            if (!c)
                return -1;
            p->kcol = c;
        }
        p->cap = (int)cap;
    }
    if (p->kind == RDSPH_NODE_MAP) {
        p->keys[p->n] = key;
        p->kline[p->n] = kl;
        p->kcol[p->n] = kc;
    }
    p->kids[p->n++] = k;
    return 0;
}

/* Recursive descent over the event stream.  *ev holds the current event.
 * Nesting and sizes are capped: a case file needs neither deep trees nor
 * huge maps, and the caps keep the recursion here and in every tree walk
 * far from the stack's end, and the duplicate-key check from a hang. */
#define MAX_DEPTH 64
#define MAX_KEYS  1000  /* keys of one map */
#define MAX_ITEMS 65536 /* entries of one list */
static int parse_node(yaml_parser_t *ps, yaml_event_t *ev, const char *file, rdsph_node **out,
                      int depth, rdsph_err *err);

static int next(yaml_parser_t *ps, yaml_event_t *ev, const char *file, rdsph_err *err)
{
    if (!yaml_parser_parse(ps, ev))
        return rdsph_err_at(err, RDSPH_EINPUT, file, (int)ps->problem_mark.line + 1,
                            (int)ps->problem_mark.column + 1, "%s%s%s",
                            ps->problem ? ps->problem : "invalid YAML", ps->context ? " " : "",
                            ps->context ? ps->context : "");
    return 0;
}

static int parse_node(yaml_parser_t *ps, yaml_event_t *ev, const char *file, rdsph_node **out,
                      int depth, rdsph_err *err)
{
    *out = NULL;
    if (ev->type == YAML_ALIAS_EVENT)
        return rdsph_err_at(err, RDSPH_EINPUT, file, (int)ev->start_mark.line + 1,
                            (int)ev->start_mark.column + 1,
                            "YAML aliases are not supported "
                            "in case files; write the value out");
    const yaml_char_t *tag = ev->type == YAML_SCALAR_EVENT           ? ev->data.scalar.tag
                             : ev->type == YAML_MAPPING_START_EVENT  ? ev->data.mapping_start.tag
                             : ev->type == YAML_SEQUENCE_START_EVENT ? ev->data.sequence_start.tag
                                                                     : NULL;
    if (tag)
        return rdsph_err_at(err, RDSPH_EINPUT, file, (int)ev->start_mark.line + 1,
                            (int)ev->start_mark.column + 1,
                            "YAML tags ('%.60s') are not supported in case files: write the value "
                            "without it (quote it to make it text)",
                            (const char *)tag);
    if (ev->type == YAML_SCALAR_EVENT &&
        strlen((const char *)ev->data.scalar.value) != ev->data.scalar.length)
        return rdsph_err_at(err, RDSPH_EINPUT, file, (int)ev->start_mark.line + 1,
                            (int)ev->start_mark.column + 1,
                            "a NUL byte inside a value ('\\0' in a quoted string): remove it");
    if (ev->type == YAML_SCALAR_EVENT) {
        rdsph_node *n = node_new(RDSPH_NODE_SCALAR, file, &ev->start_mark);
        if (!n)
            return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory");
        n->value = rdsph_strdup((const char *)ev->data.scalar.value);
        n->quoted = ev->data.scalar.style == YAML_SINGLE_QUOTED_SCALAR_STYLE ||
                    ev->data.scalar.style == YAML_DOUBLE_QUOTED_SCALAR_STYLE;
        *out = n;
        return 0;
    }
    int is_map = ev->type == YAML_MAPPING_START_EVENT;
    if (!is_map && ev->type != YAML_SEQUENCE_START_EVENT)
        return rdsph_err_at(err, RDSPH_EINPUT, file, (int)ev->start_mark.line + 1,
                            (int)ev->start_mark.column + 1, "unexpected YAML event");
    if (depth >= MAX_DEPTH)
        return rdsph_err_at(
            err, RDSPH_EINPUT, file, (int)ev->start_mark.line + 1, (int)ev->start_mark.column + 1,
            "nested more than %d levels deep; a case file needs far fewer", MAX_DEPTH);
    rdsph_node *n = node_new(is_map ? RDSPH_NODE_MAP : RDSPH_NODE_SEQ, file, &ev->start_mark);
    if (!n)
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory");
    for (;;) {
        yaml_event_t e;
        int rc = next(ps, &e, file, err);
        if (rc) {
            rdsph_node_free(n);
            return rc;
        }
        if (e.type == YAML_MAPPING_END_EVENT || e.type == YAML_SEQUENCE_END_EVENT) {
            yaml_event_delete(&e);
            break;
        }
        if (n->n >= (is_map ? MAX_KEYS : MAX_ITEMS)) {
            rc = rdsph_err_at(err, RDSPH_EINPUT, file, (int)e.start_mark.line + 1,
                              (int)e.start_mark.column + 1, "more than %d %s in one %s",
                              is_map ? MAX_KEYS : MAX_ITEMS, is_map ? "keys" : "entries",
                              is_map ? "mapping" : "list");
            yaml_event_delete(&e);
            rdsph_node_free(n);
            return rc;
        }
        char *key = NULL;
        int kl = 0, kc = 0;
        if (is_map) {
            if (e.type != YAML_SCALAR_EVENT) {
                rc = rdsph_err_at(err, RDSPH_EINPUT, file, (int)e.start_mark.line + 1,
                                  (int)e.start_mark.column + 1, "map keys must be plain names");
                yaml_event_delete(&e);
                rdsph_node_free(n);
                return rc;
            }
            key = rdsph_strdup((const char *)e.data.scalar.value);
            kl = (int)e.start_mark.line + 1;
            kc = (int)e.start_mark.column + 1;
            for (int i = 0; i < n->n; i++)
                if (strcmp(n->keys[i], key) == 0) {
                    rc = rdsph_err_at(err, RDSPH_EINPUT, file, kl, kc,
                                      "key '%s' given twice "
                                      "(first at line %d)",
                                      key, n->kline[i]);
                    free(key);
                    yaml_event_delete(&e);
                    rdsph_node_free(n);
                    return rc;
                }
            yaml_event_delete(&e);
            rc = next(ps, &e, file, err);
            if (rc) {
                free(key);
                rdsph_node_free(n);
                return rc;
            }
        }
        rdsph_node *kid = NULL;
        rc = parse_node(ps, &e, file, &kid, depth + 1, err);
        yaml_event_delete(&e);
        if (rc || add_kid(n, kid, key, kl, kc)) {
            free(key);
            rdsph_node_free(kid);
            rdsph_node_free(n);
            return rc ? rc : RDSPH_EFAIL;
        }
    }
    *out = n;
    return 0;
}

int rdsph_doc_load(rdsph_doc *doc, const char *file, const char *text, rdsph_err *err)
{
    memset(doc, 0, sizeof *doc);
    doc->file = rdsph_strdup(file);
    FILE *f = NULL;
    yaml_parser_t ps;
    if (!yaml_parser_initialize(&ps))
        return rdsph_err_set(err, RDSPH_EFAIL, "cannot initialise the YAML parser");
    if (text) {
        yaml_parser_set_input_string(&ps, (const unsigned char *)text, strlen(text));
    } else {
        struct stat sb;
        if (stat(file, &sb) == 0 && !S_ISREG(sb.st_mode)) {
            yaml_parser_delete(&ps);
            return rdsph_err_at(err, RDSPH_EINPUT, file, 0, 0,
                                "cannot open case file: not a regular file");
        }
        f = fopen(file, "rb");
        if (!f) {
            const int en = errno;
            yaml_parser_delete(&ps);
            return rdsph_err_at(err, RDSPH_EINPUT, file, 0, 0, "cannot open case file: %s",
                                strerror(en));
        }
        yaml_parser_set_input_file(&ps, f);
    }
    int rc = 0;
    yaml_event_t e;
    rdsph_node *root = NULL;
    while (!rc) {
        rc = next(&ps, &e, doc->file, err);
        if (rc)
            break;
        yaml_event_type_t t = e.type;
        if (t == YAML_SCALAR_EVENT || t == YAML_MAPPING_START_EVENT ||
            t == YAML_SEQUENCE_START_EVENT || t == YAML_ALIAS_EVENT) {
            if (root) {
                rc =
                    rdsph_err_at(err, RDSPH_EINPUT, doc->file, (int)e.start_mark.line + 1,
                                 (int)e.start_mark.column + 1, "only one YAML document is allowed");
            } else {
                rc = parse_node(&ps, &e, doc->file, &root, 0, err);
            }
        }
        yaml_event_delete(&e);
        if (t == YAML_STREAM_END_EVENT)
            break;
    }
    yaml_parser_delete(&ps);
    if (f)
        fclose(f);
    if (rc) {
        rdsph_node_free(root);
        return rc;
    }
    if (!root) {
        if (text) {
            root = rdsph_node_new_scalar(doc->file, 1, 1, "");
        } else
            return rdsph_err_at(err, RDSPH_EINPUT, doc->file, 1, 1, "the case file is empty");
    }
    doc->root = root;
    return 0;
}

void rdsph_doc_fini(rdsph_doc *doc)
{
    rdsph_node_free(doc->root);
    free(doc->file);
    for (int i = 0; i < doc->nnames; i++)
        free(doc->names[i]);
    memset(doc, 0, sizeof *doc);
}

rdsph_node *rdsph_node_get(rdsph_node *map, const char *key)
{
    if (!map || map->kind != RDSPH_NODE_MAP)
        return NULL;
    for (int i = 0; i < map->n; i++)
        if (strcmp(map->keys[i], key) == 0)
            return map->kids[i];
    return NULL;
}

void rdsph_node_set(rdsph_node *map, const char *key, rdsph_node *val)
{
    for (int i = 0; i < map->n; i++)
        if (strcmp(map->keys[i], key) == 0) {
            rdsph_node_free(map->kids[i]);
            map->kids[i] = val;
            return;
        }
    if (add_kid(map, val, rdsph_strdup(key), val->line, val->col))
        rdsph_node_free(val);
}

/* Remove map[key] (nothing if absent). */
static void node_remove(rdsph_node *map, const char *key)
{
    for (int i = 0; i < map->n; i++)
        if (strcmp(map->keys[i], key) == 0) {
            rdsph_node_free(map->kids[i]);
            free(map->keys[i]);
            for (int j = i + 1; j < map->n; j++) {
                map->keys[j - 1] = map->keys[j], map->kids[j - 1] = map->kids[j];
                map->kline[j - 1] = map->kline[j], map->kcol[j - 1] = map->kcol[j];
            }
            map->n--;
            return;
        }
}

/* An unquoted null (~, null, Null, NULL): an override that removes a key. */
static int is_null(const rdsph_node *v)
{
    return v->kind == RDSPH_NODE_SCALAR && !v->quoted && v->value &&
           (!strcmp(v->value, "~") || !strcmp(v->value, "null") || !strcmp(v->value, "Null") ||
            !strcmp(v->value, "NULL"));
}

/* Re-point file names of an override's nodes at a persistent string. */
static void set_file(rdsph_node *n, const char *file)
{
    n->file = file;
    for (int i = 0; i < n->n; i++)
        set_file(n->kids[i], file);
}

rdsph_node *rdsph_node_copy(const rdsph_node *n)
{
    rdsph_node *c = calloc(1, sizeof *c);
    if (!c)
        return NULL;
    c->kind = n->kind;
    c->file = n->file;
    c->line = n->line;
    c->col = n->col;
    c->quoted = n->quoted;
    if (n->value && !(c->value = rdsph_strdup(n->value)))
        goto fail;
    for (int i = 0; i < n->n; i++) {
        rdsph_node *k = rdsph_node_copy(n->kids[i]);
        char *key = n->kind == RDSPH_NODE_MAP ? rdsph_strdup(n->keys[i]) : NULL;
        if (!k || (n->kind == RDSPH_NODE_MAP && !key) ||
            add_kid(c, k, key, n->kline ? n->kline[i] : k->line, n->kcol ? n->kcol[i] : k->col)) {
            rdsph_node_free(k);
            free(key);
            goto fail;
        }
    }
    return c;
fail:
    rdsph_node_free(c);
    return NULL;
}

int rdsph_doc_set_path(rdsph_doc *doc, const char *path, rdsph_node *val, const char *file,
                       int line, int col, rdsph_err *err)
{
    char key[512];
    if (strlen(path) >= sizeof key) {
        rdsph_node_free(val);
        return rdsph_err_at(err, RDSPH_EINPUT, file, line, col, "key too long");
    }
    snprintf(key, sizeof key, "%s", path);
    rdsph_node *cur = doc->root;
    char *save = NULL;
    char *part = strtok_r(key, ".", &save);
    while (part) {
        char *nextp = strtok_r(NULL, ".", &save);
        if (cur->kind == RDSPH_NODE_MAP) {
            rdsph_node *kid = rdsph_node_get(cur, part);
            if (!nextp) {
                if (is_null(val)) { /* KEY=null removes it: its default applies */
                    node_remove(cur, part);
                    rdsph_node_free(val);
                } else
                    rdsph_node_set(cur, part, val);
                return 0;
            }
            if (!kid) {
                /* create intermediate maps, validation checks the keys */
                yaml_mark_t m = {0, (size_t)(line > 0 ? line - 1 : 0),
                                 (size_t)(col > 0 ? col - 1 : 0)};
                kid = node_new(RDSPH_NODE_MAP, file, &m);
                if (!kid)
                    break;
                rdsph_node_set(cur, part, kid);
            }
            cur = kid;
        } else if (cur->kind == RDSPH_NODE_SEQ) {
            rdsph_node *found = NULL;
            int idx = -1;
            for (int i = 0; i < cur->n; i++) {
                rdsph_node *nm = rdsph_node_get(cur->kids[i], "name");
                if (nm && nm->kind == RDSPH_NODE_SCALAR && strcmp(nm->value, part) == 0) {
                    found = cur->kids[i];
                    idx = i;
                }
            }
            char *endp;
            long k = strtol(part, &endp, 10);
            if (!found && *endp == 0 && k >= 0 && k < cur->n) {
                found = cur->kids[k];
                idx = (int)k;
            }
            if (!found) {
                rdsph_node_free(val);
                return rdsph_err_at(err, RDSPH_EINPUT, file, line, col,
                                    "no entry named '%s' in the sequence at "
                                    "%s:%d:%d",
                                    part, cur->file, cur->line, cur->col);
            }
            if (!nextp) {
                rdsph_node_free(cur->kids[idx]);
                cur->kids[idx] = val;
                return 0;
            }
            cur = found;
        } else {
            rdsph_node_free(val);
            return rdsph_err_at(err, RDSPH_EINPUT, file, line, col,
                                "'%s' is a value at %s:%d:%d, not a map; "
                                "cannot descend into it",
                                part, cur->file, cur->line, cur->col);
        }
        part = nextp;
    }
    rdsph_node_free(val);
    return rdsph_err_at(err, RDSPH_EINPUT, file, line, col, "empty key");
}

int rdsph_doc_override(rdsph_doc *doc, const char *assign, rdsph_err *err)
{
    const char *eq = strchr(assign, '=');
    char here[600];
    snprintf(here, sizeof here, "--set %s", assign);
    if (!eq || eq == assign)
        return rdsph_err_at(err, RDSPH_EINPUT, here, 0, 0,
                            "expected KEY=VALUE with KEY a dotted "
                            "path such as time.end");
    if (doc->nnames == RDSPH_DOC_MAXNAMES)
        return rdsph_err_at(err, RDSPH_EINPUT, here, 0, 0, "more than %d overrides",
                            RDSPH_DOC_MAXNAMES);
    size_t l = strlen(assign) + 8;
    char *where = malloc(l);
    if (!where)
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory");
    snprintf(where, l, "--set %s", assign);
    doc->names[doc->nnames++] = where; /* nodes point at it: the doc owns it */

    char key[512];
    size_t kl = (size_t)(eq - assign);
    if (kl >= sizeof key)
        return rdsph_err_at(err, RDSPH_EINPUT, where, 0, 0, "key too long");
    memcpy(key, assign, kl);
    key[kl] = 0;
    rdsph_doc vdoc;
    int rc = rdsph_doc_load(&vdoc, where, eq + 1, err);
    if (rc) {
        rdsph_doc_fini(&vdoc); /* a failed load still owns its name */
        return rc;
    }
    rdsph_node *val = vdoc.root;
    vdoc.root = NULL;
    rdsph_doc_fini(&vdoc);
    set_file(val, where);
    val->line = 1;
    val->col = (int)kl + 2;
    return rdsph_doc_set_path(doc, key, val, where, 0, 0, err);
}

/* ---- emission, with libyaml's emitter ---- */

typedef struct sbuf {
    char *s;
    size_t n, cap;
    int failed;
} sbuf;

static int sb_write(void *data, unsigned char *buffer, size_t size)
{
    sbuf *b = data;
    if (b->n + size + 1 > b->cap) {
        size_t nc = (b->cap + size + 1) * 2;
        char *ns = realloc(b->s, nc);
        if (!ns) {
            b->failed = 1;
            return 0;
        }
        b->s = ns;
        b->cap = nc;
    }
    memcpy(b->s + b->n, buffer, size);
    b->n += size;
    b->s[b->n] = 0;
    return 1;
}

static int ev_scalar(yaml_emitter_t *e, const char *v, int quoted)
{
    yaml_event_t ev;
    /* plain unless the source quoted it (a string, never a number); the
     * emitter quotes a plain request itself where plain would not parse */
    yaml_scalar_event_initialize(&ev, NULL, NULL, (yaml_char_t *)v, (int)strlen(v), 1, 1,
                                 quoted ? YAML_DOUBLE_QUOTED_SCALAR_STYLE
                                        : YAML_PLAIN_SCALAR_STYLE);
    return yaml_emitter_emit(e, &ev);
}

/* Containers of at most four scalars in flow style ({a: 1, b: 2}, [0, 0]),
 * the rest in block style, as a person writes a case file. */
static int emit_node(yaml_emitter_t *e, const rdsph_node *n, int top)
{
    if (n->kind == RDSPH_NODE_SCALAR)
        return ev_scalar(e, n->value, n->quoted);
    int flat = !top && n->n <= 4;
    for (int j = 0; j < n->n && flat; j++)
        flat = n->kids[j]->kind == RDSPH_NODE_SCALAR;
    yaml_event_t ev;
    if (n->kind == RDSPH_NODE_MAP)
        yaml_mapping_start_event_initialize(
            &ev, NULL, NULL, 1, flat ? YAML_FLOW_MAPPING_STYLE : YAML_BLOCK_MAPPING_STYLE);
    else
        yaml_sequence_start_event_initialize(
            &ev, NULL, NULL, 1, flat ? YAML_FLOW_SEQUENCE_STYLE : YAML_BLOCK_SEQUENCE_STYLE);
    if (!yaml_emitter_emit(e, &ev))
        return 0;
    for (int j = 0; j < n->n; j++) {
        if (n->kind == RDSPH_NODE_MAP && !ev_scalar(e, n->keys[j], 0))
            return 0;
        if (!emit_node(e, n->kids[j], 0))
            return 0;
    }
    if (n->kind == RDSPH_NODE_MAP)
        yaml_mapping_end_event_initialize(&ev);
    else
        yaml_sequence_end_event_initialize(&ev);
    return yaml_emitter_emit(e, &ev);
}

char *rdsph_node_to_yaml(const rdsph_node *n)
{
    sbuf b = {0};
    yaml_emitter_t e;
    yaml_event_t ev;
    if (!yaml_emitter_initialize(&e))
        return NULL;
    yaml_emitter_set_output(&e, sb_write, &b);
    yaml_emitter_set_unicode(&e, 1);
    yaml_emitter_set_width(&e, -1); /* never fold long lines */
    yaml_emitter_set_indent(&e, 2);
    int ok = 1;
    yaml_stream_start_event_initialize(&ev, YAML_UTF8_ENCODING);
    ok = ok && yaml_emitter_emit(&e, &ev);
    yaml_document_start_event_initialize(&ev, NULL, NULL, NULL, 1);
    ok = ok && yaml_emitter_emit(&e, &ev);
    ok = ok && emit_node(&e, n, 1);
    yaml_document_end_event_initialize(&ev, 1);
    ok = ok && yaml_emitter_emit(&e, &ev);
    yaml_stream_end_event_initialize(&ev);
    ok = ok && yaml_emitter_emit(&e, &ev);
    yaml_emitter_delete(&e);
    if (!ok || b.failed) {
        free(b.s);
        return NULL;
    }
    return b.s ? b.s : rdsph_strdup("");
}
