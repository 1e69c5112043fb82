/* util.h — small shared helpers of the rdsph core: error messages that carry
 * their context, did-you-mean suggestions, checked allocation. */
#ifndef RDSPH_UTIL_H
#define RDSPH_UTIL_H

#include <stddef.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define RDSPH_ERRLEN 2048

/* Exit codes of the rdsph command (DESIGN: interfaces everyone relies on). */
enum {
    RDSPH_OK = 0,
    RDSPH_EFAIL = 1,    /* internal or I/O failure */
    RDSPH_EINPUT = 2,   /* bad input: case file, option, plugin */
    RDSPH_ENUMERIC = 3, /* numerical failure during a run */
};

typedef struct rdsph_err {
    char msg[RDSPH_ERRLEN];
} rdsph_err;

/* Set the message (printf-style).  Returns code, so `return
 * rdsph_err_set(e, RDSPH_EINPUT, ...)` reads naturally.  e may be NULL. */
int rdsph_err_set(rdsph_err *e, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* Prepend context to an existing message ("while loading X: ..."). */
void rdsph_err_prefix(rdsph_err *e, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Closest candidate to word by edit distance, or NULL if none is close. */
const char *rdsph_suggest(const char *word, const char *const *cand, int n);
/* Write "a, b, c" of n names into buf. */
void rdsph_join(char *buf, size_t len, const char *const *names, int n);

void *rdsph_xcalloc(size_t n, size_t size); /* NULL on overflow/failure */
char *rdsph_strdup(const char *s);

/* Monotonic wall clock in seconds. */
double rdsph_wtime(void);

#endif
