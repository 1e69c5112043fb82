/* inputs.c — what a case reads besides its own text: voxel images and
 * reaction plugins.  Every output stores their sizes and content hashes
 * (provenance/inputs), and a restart recomputes them and refuses to
 * continue a run on inputs that changed (an edited image would have
 * continued the old state on a new geometry). */
#include "output_impl.h"

#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* A 64-bit content hash of the file (words mixed as in a multiply-rotate
 * hash; the length in the seed), or -1 when it cannot be read. */
static int file_hash(const char *path, unsigned long long *size, uint64_t *hash)
{
    const int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return -1;
    struct stat st;
    if (fstat(fd, &st) != 0) {
        close(fd);
        return -1;
    }
    enum { CHUNK = 1 << 20 };
    uint64_t *buf = malloc(CHUNK + 8);
    uint64_t h = 0x9e3779b97f4a7c15ull ^ (uint64_t)st.st_size;
    ssize_t r = buf ? 1 : -1;
    while (buf && (r = read(fd, buf, CHUNK)) > 0) {
        memset((char *)buf + r, 0, 8); /* the last word's tail */
        for (ssize_t w = 0; w < (r + 7) / 8; w++) {
            uint64_t k = buf[w] * 0x87c37b91114253d5ull;
            k = (k << 31) | (k >> 33);
            h ^= k * 0x4cf5ad432745937full;
            h = ((h << 27) | (h >> 37)) * 5 + 0x52dce729;
        }
    }
    free(buf);
    close(fd);
    if (r < 0)
        return -1;
    h ^= h >> 33, h *= 0xff51afd7ed558ccdull, h ^= h >> 33;
    *size = (unsigned long long)st.st_size, *hash = h;
    return 0;
}

typedef struct manifest {
    char *s;
    size_t len, cap;
} manifest;

static void add(manifest *m, const char *kind, const char *name, const char *path)
{
    unsigned long long size = 0;
    uint64_t h = 0;
    char line[1400];
    if (file_hash(path, &size, &h))
        snprintf(line, sizeof line, "%s %s unreadable %s\n", kind, name, path);
    else
        snprintf(line, sizeof line, "%s %s %llu %016llx %s\n", kind, name, size,
                 (unsigned long long)h, path);
    const size_t l = strlen(line);
    if (m->len + l + 1 > m->cap) {
        size_t cap = 2 * (m->len + l + 1);
        char *s = realloc(m->s, cap);
        if (!s)
            return;
        m->s = s, m->cap = cap;
    }
    memcpy(m->s + m->len, line, l + 1);
    m->len += l;
}

static void add_shape(manifest *m, const rdsph_shape *s, const char *name)
{
    if (s->file)
        add(m, "image", name, s->file);
    for (int i = 0; i < s->nkids; i++)
        add_shape(m, &s->kids[i], name);
}

char *rdsph_inputs_manifest(const rdsph_case *c)
{
    manifest m = {calloc(1, 1), 0, 1};
    if (!m.s)
        return NULL;
    char name[64];
    for (int g = 0; g < c->ngeo; g++)
        snprintf(name, sizeof name, "geometry[%d]", g), add_shape(&m, &c->geo[g], name);
    for (int r = 0; r < c->nres; r++)
        add_shape(&m, &c->res[r].shape, c->res[r].name);
    for (int sp = 0; sp < c->nsp; sp++)
        for (int r = 0; r < c->sp[sp].nreg; r++)
            add_shape(&m, &c->sp[sp].reg[r], c->sp[sp].name);
    for (int k = 0; k < c->nif; k++)
        if (c->ifc[k].plugin && c->ifc[k].plugin->path)
            add(&m, "plugin", c->ifc[k].name, c->ifc[k].plugin->path);
    for (int r = 0; r < c->nrx; r++)
        if (c->rx[r].plugin && c->rx[r].plugin->path)
            add(&m, "plugin", c->rx[r].name, c->rx[r].plugin->path);
    return m.s;
}

/* the length of the line at s */
static size_t line_len(const char *s)
{
    const char *e = strchr(s, '\n');
    return e ? (size_t)(e - s) : strlen(s);
}

/* the first four words of a manifest line (kind, name, bytes, hash): what
 * must agree; the path after them is for the message (the same file may be
 * reached by another path from another directory) */
static size_t key_len(const char *s, size_t l)
{
    size_t k = 0;
    for (int w = 0; w < 4 && k < l; w++) {
        while (k < l && s[k] != ' ')
            k++;
        if (w < 3)
            k++;
    }
    return k < l ? k : l;
}

int rdsph_inputs_differ(const char *stored, const char *now, char *msg, size_t len)
{
    const char *a = stored, *b = now;
    while (*a || *b) {
        const size_t la = line_len(a), lb = line_len(b);
        const size_t ka = key_len(a, la), kb = key_len(b, lb);
        if (ka != kb || memcmp(a, b, ka) != 0) {
            char kind[16] = "", nm[64] = "", sa[32] = "", ha[32] = "", sb[32] = "", hb[32] = "";
            char path[1100] = "";
            if (la && lb &&
                sscanf(a, "%15s %63s %31s %31s %1099[^\n]", kind, nm, sa, ha, path) >= 3 &&
                sscanf(b, "%*s %*s %31s %31s", sb, hb) >= 1)
                snprintf(msg, len,
                         "the %s '%s' of %s has changed since the output was written (%s bytes, "
                         "content hash %s then; %s bytes, hash %s now)",
                         kind, path, nm, sa, ha, sb, hb);
            else
                snprintf(msg, len,
                         "the inputs differ from those the output was written with: then "
                         "'%.*s', now '%.*s'",
                         (int)la, a, (int)lb, b);
            return 1;
        }
        a += la + (a[la] == '\n');
        b += lb + (b[lb] == '\n');
    }
    return 0;
}
