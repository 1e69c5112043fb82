/* rdsph.c — the command's main(): everything lives in librdsph.
 *
 * One thing must happen before librdsph's OpenMP runtime starts: its wait
 * policy.  By default GNU OpenMP spins for a long while at every barrier
 * and LLVM's for 200 ms, which is fastest on an idle machine and collapses
 * when another process shares the cores (a thread that spins holds a core
 * its partner needs: a run measured 60x slower with one core busy).  Both
 * runtimes read their settings once, when they load, so when the user has
 * set none of OMP_WAIT_POLICY, GOMP_SPINCOUNT and KMP_BLOCKTIME, rdsph sets
 * a short spin (GOMP_SPINCOUNT=1000, KMP_BLOCKTIME=1 ms) and re-executes
 * itself once; measured in docs/performance.md.  Setting any of the three
 * keeps the user's choice.
 *
 * And one for memory (rdsph_malloc_setup, core/util.c): large blocks
 * come from glibc's heap and freed ones stay there for reuse.  The heap is
 * mapped in 2 MiB pages where the kernel offers them on request
 * (transparent huge pages in `madvise` mode, Debian's default): rdsph sets
 * GLIBC_TUNABLES=glibc.malloc.hugetlb=1 in the same re-execution unless
 * GLIBC_TUNABLES is set.  A first touch of 4 KiB pages cost porous Case 3
 * about 0.9 s of its set-up on a virtual machine whose page faults are
 * slow, and the step runs 5-10 % faster with fewer TLB misses. */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>
#include <unistd.h>

#include <rdsph/rdsph.h>

int main(int argc, char **argv)
{
    rdsph_malloc_setup();
    const int omp =
        !getenv("OMP_WAIT_POLICY") && !getenv("GOMP_SPINCOUNT") && !getenv("KMP_BLOCKTIME");
    const int thp = !getenv("GLIBC_TUNABLES");
    if ((omp || thp) && !getenv("RDSPH_OMP_WAIT_SET")) {
        if (omp) {
            setenv("GOMP_SPINCOUNT", "1000", 1);
            setenv("KMP_BLOCKTIME", "1", 1);
        }
        if (thp)
            setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", 1);
        setenv("RDSPH_OMP_WAIT_SET", "1", 1);
        execv("/proc/self/exe", argv); /* returns only on failure: carry on as we are */
    }
    rdsph_install_crash_reports();
    return rdsph_cli_main(argc, argv);
}
