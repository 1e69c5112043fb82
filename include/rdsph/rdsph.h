/* rdsph/rdsph.h — the public entry points of librdsph for programs that
 * drive runs (reaction plugins include only rdsph/model.h). */
#ifndef RDSPH_RDSPH_H
#define RDSPH_RDSPH_H

#ifdef __cplusplus
extern "C" {
#endif

/* Version string ("0.1.0") and the git revision the library was built
 * from ("v0.1.0-12-gabcdef" or "unknown"). */
const char *rdsph_version(void);
const char *rdsph_revision(void);

/* Run the rdsph command line with argv (as main would); returns the exit
 * code (0 ok, 2 bad input, 3 numerical failure). */
int rdsph_cli_main(int argc, char **argv);

#ifdef __cplusplus
}
#endif
#endif
