/* rdsph.c — the command's main(): everything lives in librdsph. */
#include <rdsph/rdsph.h>

int main(int argc, char **argv)
{
    return rdsph_cli_main(argc, argv);
}
