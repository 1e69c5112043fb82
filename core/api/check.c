/* check.c — the conformance battery on a model registered in a context
 * (rdsph_context_check_model): the battery of `rdsph check-plugin`, in a
 * child process as there, its JSON report captured for the caller. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "api.h"

static int open_registered(void *u, const char *spec, rdsph_plugin **pl, rdsph_err *err)
{
    rdsph_plugin_registry = &((rdsph_context *)u)->reg;
    const int rc = rdsph_plugin_open(spec, pl, err);
    rdsph_plugin_registry = NULL;
    return rc;
}

static void close_registered(void *u, rdsph_plugin *pl)
{
    (void)u;
    rdsph_plugin_close(pl);
}

/* the whole of f (malloc'd), or NULL */
static char *slurp(FILE *f)
{
    if (fseek(f, 0, SEEK_END) != 0)
        return NULL;
    const long len = ftell(f);
    char *buf = len >= 0 ? malloc((size_t)len + 1) : NULL;
    rewind(f);
    if (buf && fread(buf, 1, (size_t)len, f) != (size_t)len) {
        free(buf);
        return NULL;
    }
    if (buf)
        buf[len] = 0;
    return buf;
}

int rdsph_context_check_model(rdsph_context *ctx, const char *name, char **out_json)
{
    rdsph_api_clear(ctx);
    if (out_json)
        *out_json = NULL;
    int found = 0;
    for (int k = 0; name && k < ctx->reg.n; k++)
        found |= !strcmp(ctx->reg.m[k]->name, name);
    if (!found)
        return rdsph_api_failf(ctx, RDSPH_EINPUT, "no model '%s' is registered in this context",
                               name ? name : "(null)");
    /* the battery writes its report on standard output: into a file */
    FILE *tmp = tmpfile();
    fflush(stdout);
    const int keep = tmp ? dup(STDOUT_FILENO) : -1;
    if (keep < 0 || dup2(fileno(tmp), STDOUT_FILENO) < 0) {
        if (tmp)
            fclose(tmp);
        if (keep >= 0)
            close(keep);
        return rdsph_api_failf(ctx, RDSPH_EFAIL, "cannot capture the battery's report");
    }
    const rdsph_model_opener op = {open_registered, close_registered, ctx};
    const int rc = rdsph_conformance_run_with(name, 1, &op);
    fflush(stdout);
    dup2(keep, STDOUT_FILENO);
    close(keep);
    char *json = slurp(tmp);
    fclose(tmp);
    if (out_json)
        *out_json = json;
    else
        free(json);
    if (rc)
        return rdsph_api_failf(ctx, RDSPH_EINPUT, "model '%s' failed the conformance battery",
                               name);
    return RDSPH_OK;
}
