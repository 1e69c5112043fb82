/* elf.c — a shared object checked before dlopen maps it: a regular file,
 * a complete ELF image of this machine's class, byte order and
 * architecture (a partly copied .so made dlopen's mapping fault with
 * SIGBUS), and, where the dynamic symbol table can be read, the entry
 * symbol a data object of a pointer's size (a function of that name was
 * read as a pointer).  Nothing of the file runs here. */
#include "plugin.h"

#include <errno.h>
#include <fcntl.h>
#include <link.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define SYM_TYPE(info) ((info)&0xf)         /* ELF32_ST_TYPE and ELF64_ST_TYPE alike */
#define SECTION_MAX    ((uint64_t)64 << 20) /* symbol tables read at most */

static int read_at(int fd, void *buf, uint64_t len, uint64_t off)
{
    return pread(fd, buf, (size_t)len, (off_t)off) == (ssize_t)len ? 0 : -1;
}

/* this program's ELF header (the class, byte order and machine plugins
 * must share), or -1 */
static int self_header(ElfW(Ehdr) * h)
{
    static ElfW(Ehdr) self;
    static int state; /* 0 unread, 1 read, -1 unreadable */
    if (!state) {
        int fd = open("/proc/self/exe", O_RDONLY | O_CLOEXEC);
        state = fd >= 0 && read_at(fd, &self, sizeof self, 0) == 0 ? 1 : -1;
        if (fd >= 0)
            close(fd);
    }
    *h = self;
    return state > 0 ? 0 : -1;
}

/* a range [off, off + len) inside a file of size bytes */
static int inside(uint64_t off, uint64_t len, uint64_t size)
{
    return off <= size && len <= size - off;
}

static int incomplete(rdsph_err *err, const char *path, uint64_t size, uint64_t need)
{
    return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                        "not a complete shared object: the file has %llu bytes but its "
                        "headers describe %llu (a partly copied or truncated file?): "
                        "copy or build it again",
                        (unsigned long long)size, (unsigned long long)need);
}

static int check_header(const char *path, const ElfW(Ehdr) * h, uint64_t size, rdsph_err *err)
{
    if (memcmp(h->e_ident, ELFMAG, SELFMAG) != 0)
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "not a shared object (no ELF header): give the .so a plugin "
                            "build produced");
    ElfW(Ehdr) me;
    if (self_header(&me) == 0 &&
        (h->e_ident[EI_CLASS] != me.e_ident[EI_CLASS] ||
         h->e_ident[EI_DATA] != me.e_ident[EI_DATA] || h->e_machine != me.e_machine))
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "a shared object for another machine (ELF class %d, byte order "
                            "%d, machine %d; this rdsph is class %d, byte order %d, machine "
                            "%d): rebuild the plugin here",
                            h->e_ident[EI_CLASS], h->e_ident[EI_DATA], h->e_machine,
                            me.e_ident[EI_CLASS], me.e_ident[EI_DATA], me.e_machine);
    if (h->e_type != ET_DYN)
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "an ELF file of type %d, not a shared object (type %d): build "
                            "it with -shared",
                            h->e_type, ET_DYN);
    if ((h->e_phnum && h->e_phentsize != sizeof(ElfW(Phdr))) ||
        (h->e_shnum && h->e_shentsize != sizeof(ElfW(Shdr))))
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "a malformed ELF file (header entry sizes %d and %d)", h->e_phentsize,
                            h->e_shentsize);
    const uint64_t ph = (uint64_t)h->e_phnum * sizeof(ElfW(Phdr));
    const uint64_t sh = (uint64_t)h->e_shnum * sizeof(ElfW(Shdr));
    if (!inside(h->e_phoff, ph, size))
        return incomplete(err, path, size, h->e_phoff + ph);
    if (h->e_shnum && !inside(h->e_shoff, sh, size))
        return incomplete(err, path, size, h->e_shoff + sh);
    return RDSPH_OK;
}

/* every loadable segment within the file */
static int check_segments(const char *path, int fd, const ElfW(Ehdr) * h, uint64_t size,
                          rdsph_err *err)
{
    for (unsigned k = 0; k < h->e_phnum; k++) {
        ElfW(Phdr) p;
        if (read_at(fd, &p, sizeof p, h->e_phoff + (uint64_t)k * sizeof p))
            return incomplete(err, path, size, h->e_phoff + (uint64_t)(k + 1) * sizeof p);
        if (p.p_type == PT_LOAD && !inside(p.p_offset, p.p_filesz, size))
            return incomplete(err, path, size, (uint64_t)p.p_offset + p.p_filesz);
    }
    return RDSPH_OK;
}

/* a section's bytes (malloc'd; NULL when it cannot be read) */
static void *section(int fd, const ElfW(Shdr) * s, uint64_t size)
{
    if (!inside(s->sh_offset, s->sh_size, size) || s->sh_size > SECTION_MAX || !s->sh_size)
        return NULL;
    void *b = malloc((size_t)s->sh_size);
    if (b && read_at(fd, b, s->sh_size, s->sh_offset)) {
        free(b);
        return NULL;
    }
    return b;
}

/* the sections within the file; the entry symbol in .dynsym, if any, a
 * defined data object of a pointer's size */
static int check_sections(const char *path, int fd, const ElfW(Ehdr) * h, uint64_t size,
                          rdsph_err *err)
{
    ElfW(Shdr) *sh = malloc(sizeof *sh * (h->e_shnum ? h->e_shnum : 1));
    if (!sh || (h->e_shnum && read_at(fd, sh, sizeof *sh * h->e_shnum, h->e_shoff))) {
        free(sh);
        return rdsph_err_set(err, RDSPH_EFAIL, "%s: cannot read its section headers", path);
    }
    int rc = RDSPH_OK, dyn = -1;
    for (unsigned k = 0; k < h->e_shnum && !rc; k++) {
        if (sh[k].sh_type != SHT_NOBITS && !inside(sh[k].sh_offset, sh[k].sh_size, size))
            rc = incomplete(err, path, size, (uint64_t)sh[k].sh_offset + sh[k].sh_size);
        if (sh[k].sh_type == SHT_DYNSYM && sh[k].sh_link < h->e_shnum)
            dyn = (int)k;
    }
    ElfW(Sym) *sym = NULL;
    char *str = NULL;
    if (!rc && dyn >= 0 && sh[dyn].sh_entsize == sizeof(ElfW(Sym)) &&
        (sym = section(fd, &sh[dyn], size)) && (str = section(fd, &sh[sh[dyn].sh_link], size))) {
        const uint64_t ns = sh[dyn].sh_size / sizeof *sym, nstr = sh[sh[dyn].sh_link].sh_size;
        const char *want = RDSPH_MODEL_ENTRY_SYMBOL;
        for (uint64_t k = 0; k < ns && !rc; k++) {
            const ElfW(Sym) *y = &sym[k];
            if (y->st_name >= nstr || y->st_shndx == SHN_UNDEF ||
                strncmp(str + y->st_name, want, nstr - y->st_name) != 0)
                continue;
            if (SYM_TYPE(y->st_info) != STT_OBJECT)
                rc = rdsph_err_at(
                    err, RDSPH_EINPUT, path, 0, 0,
                    "the entry symbol '%s' is %s, not the data object "
                    "RDSPH_MODEL_EXPORT(descriptor) defines: define it with "
                    "RDSPH_MODEL_EXPORT",
                    want, SYM_TYPE(y->st_info) == STT_FUNC ? "a function" : "not a data object");
            /* a pointer; AddressSanitizer pads globals with a redzone to a
             * multiple of 32 bytes (still well below a descriptor's size) */
            else if (y->st_size != sizeof(void *) && (y->st_size > 64 || y->st_size % 32))
                rc = rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                                  "the entry symbol '%s' is %llu bytes, not a pointer (%zu): "
                                  "define it with RDSPH_MODEL_EXPORT",
                                  want, (unsigned long long)y->st_size, sizeof(void *));
        }
    }
    free(sym), free(str), free(sh);
    return rc;
}

int rdsph_plugin_check_elf(const char *path, rdsph_err *err)
{
    int fd = open(path, O_RDONLY | O_CLOEXEC | O_NONBLOCK); /* a FIFO must not block */
    if (fd < 0)
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0, "cannot open plugin: %s",
                            strerror(errno));
    struct stat st;
    int rc = RDSPH_OK;
    ElfW(Ehdr) h;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
        rc = rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                          "not a regular file: a plugin is a shared object (.so)");
    else if (read_at(fd, &h, sizeof h, 0))
        rc = rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                          "not a shared object: %lld bytes, shorter than an ELF header",
                          (long long)st.st_size);
    else {
        const uint64_t size = (uint64_t)st.st_size;
        rc = check_header(path, &h, size, err);
        if (!rc)
            rc = check_segments(path, fd, &h, size, err);
        if (!rc)
            rc = check_sections(path, fd, &h, size, err);
    }
    close(fd);
    return rc;
}
