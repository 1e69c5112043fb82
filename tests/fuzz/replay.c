/* replay.c — run a fuzz target over saved inputs without libFuzzer (gcc
 * builds): every file named on the command line, or in the directories
 * named, is passed once to LLVMFuzzerTestOneInput.  A crash fails the
 * test; TAP output, one line per file. */
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int n;

static void run_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        printf("not ok %d - cannot open %s\n", ++n, path);
        return;
    }
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *buf = malloc(len > 0 ? (size_t)len : 1);
    size_t got = buf ? fread(buf, 1, (size_t)(len > 0 ? len : 0), f) : 0;
    fclose(f);
    LLVMFuzzerTestOneInput(buf, got);
    free(buf);
    printf("ok %d - %s (%zu bytes) runs to its end\n", ++n, path, got);
    fflush(stdout);
}

int main(int argc, char **argv)
{
    for (int a = 1; a < argc; a++) {
        struct stat sb;
        if (stat(argv[a], &sb) == 0 && S_ISDIR(sb.st_mode)) {
            DIR *d = opendir(argv[a]);
            struct dirent *e;
            while (d && (e = readdir(d)))
                if (e->d_name[0] != '.') {
                    char p[4096];
                    snprintf(p, sizeof p, "%s/%s", argv[a], e->d_name);
                    run_file(p);
                }
            if (d)
                closedir(d);
        } else
            run_file(argv[a]);
    }
    printf("1..%d\n", n);
    return 0;
}
