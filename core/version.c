/* version.c — version and git revision, stamped at build time. */
#include <rdsph/rdsph.h>

#include "version.h"

const char *rdsph_version(void)
{
    return RDSPH_VERSION_STRING;
}
const char *rdsph_revision(void)
{
    return RDSPH_REVISION_STRING;
}
