/* run.c — `rdsph run`, `rdsph profile`, `rdsph series` (placeholder until
 * the transport core lands). */
#include <stdio.h>

#include "../util.h"
#include "cli.h"

int rdsph_cli_run(int argc, char **argv)
{
    (void)argc, (void)argv;
    fprintf(stderr, "rdsph run: error: not available in this build\n");
    return RDSPH_EFAIL;
}
int rdsph_cli_profile(int argc, char **argv)
{
    (void)argc, (void)argv;
    fprintf(stderr, "rdsph profile: error: not available in this build\n");
    return RDSPH_EFAIL;
}
int rdsph_cli_series(int argc, char **argv)
{
    (void)argc, (void)argv;
    fprintf(stderr, "rdsph series: error: not available in this build\n");
    return RDSPH_EFAIL;
}
