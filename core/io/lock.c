/* lock.c — one writer per output: OUT.h5.lock beside the output holds a
 * flock(2) lock for as long as a run writes OUT.h5 (created, or continued
 * by --restart), and the writer's pid and host.  A second run on the same
 * output is refused before it truncates anything, naming the first.  The
 * kernel drops the lock when the writer dies however it dies (kill -9
 * included), so a stale lock file never blocks a run; it is removed when
 * the output is closed. */
#include "output.h"
#include "../util.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

static void lock_name(const char *path, char *buf, size_t len)
{
    snprintf(buf, len, "%s.lock", path);
}

/* who holds the lock, as its file says ("pid 123 on host"), or "" */
static void holder(int fd, char *who, size_t len)
{
    char b[256] = "";
    const ssize_t r = pread(fd, b, sizeof b - 1, 0);
    b[r > 0 ? r : 0] = 0;
    long pid = 0;
    char host[128] = "";
    if (sscanf(b, "%ld %127s", &pid, host) >= 1 && pid > 0)
        snprintf(who, len, "pid %ld%s%s", pid, host[0] ? " on " : "", host);
    else
        snprintf(who, len, "a process that has not yet written its pid");
}

/* name is absent, or a regular file (not a link) holding nothing or
 * "PID HOST\n" as a lock file of rdsph does: what a run may replace */
static int lock_file_ok(const char *name)
{
    struct stat st;
    if (lstat(name, &st) != 0)
        return errno == ENOENT;
    if (!S_ISREG(st.st_mode))
        return 0;
    if (st.st_size == 0)
        return 1;
    if (st.st_size > 200)
        return 0;
    const int fd = open(name, O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    char b[256] = "";
    const ssize_t r = fd >= 0 ? read(fd, b, sizeof b - 1) : -1;
    if (fd >= 0)
        close(fd);
    if (r <= 0)
        return 0;
    b[r] = 0;
    long pid = 0;
    char host[128], tail = 0;
    return sscanf(b, "%ld %127s%c", &pid, host, &tail) >= 2 && pid > 0 &&
           (tail == '\n' || tail == 0) && strchr(b, '\n') == b + r - 1;
}

int rdsph_output_lock(rdsph_output *o, const char *path, rdsph_err *err)
{
    char name[1200];
    lock_name(path, name, sizeof name);
    if (!lock_file_ok(name))
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "%s exists and is not a lock file rdsph wrote (a link, a special "
                            "file, or a file with other content): remove it, or choose another "
                            "output (-o)",
                            name);
    for (int attempt = 0; attempt < 8; attempt++) {
        const int fd = open(name, O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
        if (fd < 0)
            return 0; /* no lock where none can be made: the output's creation says why */
        if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
            const int e = errno;
            char who[200];
            holder(fd, who, sizeof who);
            close(fd);
            if (e != EWOULDBLOCK)
                return 0; /* a file system without locks */
            return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                                "another rdsph run is writing this output (%s; its lock is "
                                "%s): wait for it to finish, or choose another output (-o)",
                                who, name);
        }
        /* the lock file may have been removed by a writer finishing between
         * our open and our lock: then lock the new one */
        struct stat a, b;
        if (fstat(fd, &a) == 0 && stat(name, &b) == 0 && a.st_ino == b.st_ino &&
            a.st_dev == b.st_dev) {
            char host[128] = "";
            gethostname(host, sizeof host - 1);
            char line[200];
            const int l = snprintf(line, sizeof line, "%ld %s\n", (long)getpid(), host);
            if (ftruncate(fd, 0) == 0 && pwrite(fd, line, (size_t)l, 0) == l)
                (void)fsync(fd);
            o->lock = fd + 1;
            o->lockname = rdsph_strdup(name);
            return 0;
        }
        close(fd);
    }
    return 0;
}

void rdsph_output_unlock(rdsph_output *o)
{
    if (o->lock <= 0)
        return;
    if (o->lockname)
        unlink(o->lockname); /* while holding it: a waiting run then locks a new file */
    close(o->lock - 1);
    free(o->lockname);
    o->lock = 0, o->lockname = NULL;
}
