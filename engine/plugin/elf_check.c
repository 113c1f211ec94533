/*
 * Does a file export the limber entry symbol? Answered from the file's bytes, before dlopen:
 * dlopen runs a library's constructors (and those of everything it needs) before the engine
 * can look a symbol up, so a file that is not a limber plugin must be refused without loading.
 *
 * Read with <elf.h> only (libelf would add a dependency for about 150 lines): the ELF header
 * must be a shared object of this machine's class, byte order and architecture; its .dynsym
 * section (the dynamic symbol table, what `nm -D` lists) with the string table it links must
 * hold a defined, global or weak data object named LB_LIBRARY_SYMBOL. Every offset and size is
 * checked against the file size; a malformed file is "not a plugin", never a crash.
 *
 * What this does not do: prove the file harmless. A library that does export the symbol still
 * runs its constructors at dlopen; what keeps a stranger's library out is the search path (only
 * absolute folders the user chose, engine/plugin/loader.c). The check stops the other files: a
 * system library, a stray .so beside a diagram, a file that merely has the right name.
 */
#include <elf.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "engine/plugin/plugin.h"

#if UINTPTR_MAX == 0xffffffffffffffffu
#define ELF_CLASS ELFCLASS64
typedef Elf64_Ehdr ehdr_t;
typedef Elf64_Shdr shdr_t;
typedef Elf64_Sym sym_t;
#define SYM_TYPE(i) ELF64_ST_TYPE(i)
#define SYM_BIND(i) ELF64_ST_BIND(i)
#else
#define ELF_CLASS ELFCLASS32
typedef Elf32_Ehdr ehdr_t;
typedef Elf32_Shdr shdr_t;
typedef Elf32_Sym sym_t;
#define SYM_TYPE(i) ELF32_ST_TYPE(i)
#define SYM_BIND(i) ELF32_ST_BIND(i)
#endif

#if defined(__x86_64__)
#define ELF_MACHINE EM_X86_64
#elif defined(__aarch64__)
#define ELF_MACHINE EM_AARCH64
#elif defined(__i386__)
#define ELF_MACHINE EM_386
#elif defined(__riscv)
#define ELF_MACHINE EM_RISCV
#elif defined(__powerpc64__)
#define ELF_MACHINE EM_PPC64
#endif

#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define ELF_DATA ELFDATA2LSB
#else
#define ELF_DATA ELFDATA2MSB
#endif

/* Read size bytes at offset, which must lie inside the file. */
static int read_at(FILE *f, unsigned long long file_size, unsigned long long offset, void *buf,
                   size_t size)
{
    if (offset > file_size || size > file_size - offset || offset > (unsigned long long)LONG_MAX) {
        return 0;
    }
    return fseek(f, (long)offset, SEEK_SET) == 0 && fread(buf, 1, size, f) == size;
}

/* Does the string at offset name of the table (offset, size) equal want? */
static int name_is(FILE *f, unsigned long long file_size, const shdr_t *strtab, unsigned name,
                   const char *want)
{
    char buf[sizeof LB_LIBRARY_SYMBOL + 1];
    size_t n = strlen(want) + 1; /* the name and its terminator */
    if (n > sizeof buf || name >= strtab->sh_size || strtab->sh_size - name < n) {
        return 0;
    }
    return read_at(f, file_size, (unsigned long long)strtab->sh_offset + name, buf, n) &&
           memcmp(buf, want, n) == 0;
}

static const char *check_header(const ehdr_t *h)
{
    if (memcmp(h->e_ident, ELFMAG, SELFMAG) != 0) {
        return "it is not an ELF file";
    }
    if (h->e_ident[EI_CLASS] != ELF_CLASS || h->e_ident[EI_DATA] != ELF_DATA) {
        return "it is an ELF file of another word size or byte order";
    }
#ifdef ELF_MACHINE
    if (h->e_machine != ELF_MACHINE) {
        return "it is an ELF file for another processor";
    }
#endif
    if (h->e_type != ET_DYN) {
        return "it is not a shared object";
    }
    if (h->e_shentsize != sizeof(shdr_t) || h->e_shnum == 0) {
        return "it has no section table";
    }
    return NULL;
}

/* Scan the dynamic symbol table for a defined data object called LB_LIBRARY_SYMBOL. */
static const char *find_symbol(FILE *f, unsigned long long file_size, const ehdr_t *h)
{
    for (unsigned i = 0; i < h->e_shnum; i++) {
        shdr_t sec, strtab;
        unsigned long long n;
        if (!read_at(f, file_size,
                     (unsigned long long)h->e_shoff + (unsigned long long)i * sizeof sec, &sec,
                     sizeof sec)) {
            return "its section table is truncated";
        }
        if (sec.sh_type != SHT_DYNSYM) {
            continue;
        }
        if (sec.sh_entsize != sizeof(sym_t) || sec.sh_link >= h->e_shnum ||
            !read_at(f, file_size,
                     (unsigned long long)h->e_shoff +
                         (unsigned long long)sec.sh_link * sizeof strtab,
                     &strtab, sizeof strtab) ||
            strtab.sh_type != SHT_STRTAB) {
            return "its dynamic symbol table is malformed";
        }
        n = sec.sh_size / sizeof(sym_t);
        for (unsigned long long k = 0; k < n; k++) {
            sym_t s;
            if (!read_at(f, file_size, (unsigned long long)sec.sh_offset + k * sizeof s, &s,
                         sizeof s)) {
                return "its dynamic symbol table is truncated";
            }
            if (s.st_shndx != SHN_UNDEF && SYM_TYPE(s.st_info) == STT_OBJECT &&
                (SYM_BIND(s.st_info) == STB_GLOBAL || SYM_BIND(s.st_info) == STB_WEAK) &&
                name_is(f, file_size, &strtab, s.st_name, LB_LIBRARY_SYMBOL)) {
                return NULL;
            }
        }
        return "it exports no '" LB_LIBRARY_SYMBOL "' symbol (a const lb_library)";
    }
    return "it has no dynamic symbol table";
}

lb_status lb__plugin_elf_check(const char *path, const char **why)
{
    struct stat st;
    ehdr_t h;
    FILE *f;
    /* O_NONBLOCK: opening a FIFO for reading must not wait for a writer. */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);

    if (fd < 0) {
        *why = strerror(errno);
        return LB_ERR_IO;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        close(fd);
        *why = "it is not a regular file";
        return LB_ERR_MODEL;
    }
    f = fdopen(fd, "rb");
    if (f == NULL) {
        *why = strerror(errno);
        close(fd);
        return LB_ERR_IO;
    }
    if (!read_at(f, (unsigned long long)st.st_size, 0, &h, sizeof h)) {
        *why = "it is not an ELF file";
    } else {
        *why = check_header(&h);
        if (*why == NULL) {
            *why = find_symbol(f, (unsigned long long)st.st_size, &h);
        }
    }
    fclose(f);
    return *why == NULL ? LB_OK : LB_ERR_MODEL;
}
