/* Output files that survive faults (sidecar.h). */
/* realpath is X/Open (POSIX.1-2008 with the XSI option), not in plain _POSIX_C_SOURCE. */
#define _XOPEN_SOURCE 700
#include "tools/sidecar.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tools/cli.h"

FILE *cli_atomic_open(const char *path, char **tmp)
{
    size_t len = strlen(path);
    char *name = malloc(len + sizeof ".tmp-XXXXXX");
    FILE *f;
    int fd;
    *tmp = NULL;
    if (!name) {
        errno = ENOMEM;
        return NULL;
    }
    memcpy(name, path, len);
    memcpy(name + len, ".tmp-XXXXXX", sizeof ".tmp-XXXXXX");
    fd = mkstemp(name);
    if (fd < 0) {
        int err = errno;
        free(name);
        errno = err;
        return NULL;
    }
    /* mkstemp makes it 0600; a sidecar is read like the CSV beside it. */
    (void)fchmod(fd, 0644);
    f = fdopen(fd, "w");
    if (!f) {
        int err = errno;
        close(fd);
        unlink(name);
        free(name);
        errno = err;
        return NULL;
    }
    *tmp = name;
    return f;
}

int cli_atomic_commit(FILE *f, char *tmp, const char *path)
{
    int err = 0;
    errno = 0;
    if (fflush(f) != 0 || ferror(f)) {
        err = errno != 0 ? errno : EIO;
    }
    if (fclose(f) != 0 && err == 0) {
        err = errno != 0 ? errno : EIO;
    }
    if (err == 0 && rename(tmp, path) != 0) {
        err = errno;
    }
    if (err != 0) {
        unlink(tmp);
    }
    free(tmp);
    return err;
}

/* The absolute path of a file that may not exist yet: its folder resolved (realpath), then its
 * name. NULL when the folder does not resolve either. */
static char *absolute(const char *path)
{
    const char *slash = strrchr(path, '/');
    char dir[PATH_MAX], *res, *out;
    const char *base = slash ? slash + 1 : path;
    size_t dlen = slash ? (size_t)(slash - path) : 0;
    if (dlen >= sizeof dir) {
        return NULL;
    }
    if (slash) {
        memcpy(dir, path, dlen);
        dir[dlen] = 0;
        if (dlen == 0) {
            strcpy(dir, "/");
        }
    } else {
        strcpy(dir, ".");
    }
    if (strcmp(base, ".") == 0 || strcmp(base, "..") == 0 || base[0] == 0) {
        return realpath(path, NULL);
    }
    res = realpath(dir, NULL);
    if (!res) {
        return NULL;
    }
    out = malloc(strlen(res) + strlen(base) + 2);
    if (out) {
        sprintf(out, "%s/%s", strcmp(res, "/") == 0 ? "" : res, base);
    }
    free(res);
    return out;
}

static int same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    char *pa, *pb;
    int same;
    if (stat(a, &sa) == 0 && stat(b, &sb) == 0) {
        /* One device (/dev/null) may well take two outputs. */
        return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino && !S_ISCHR(sa.st_mode);
    }
    pa = absolute(a);
    pb = absolute(b);
    same = pa && pb ? strcmp(pa, pb) == 0 : strcmp(a, b) == 0;
    free(pa);
    free(pb);
    return same;
}

int cli_check_paths(const char *cmd, const cli_path *paths, int n)
{
    for (int i = 0; i < n; i++) {
        if (!paths[i].path || !paths[i].output) {
            continue;
        }
        for (int j = 0; j < n; j++) {
            if (j == i || !paths[j].path || (paths[j].output && j < i)) {
                continue; /* a pair of outputs is reported once */
            }
            if (same_file(paths[i].path, paths[j].path)) {
                fprintf(stderr, "limber %s: %s '", cmd, paths[i].what);
                cli_put_escaped(stderr, paths[i].path);
                fprintf(stderr, "' is the same file as %s%s; refusing to overwrite it\n",
                        paths[j].what, paths[j].output ? " (also written)" : "");
                return CLI_BAD_INPUT;
            }
        }
    }
    return CLI_OK;
}

void cli_put_escaped(FILE *f, const char *s)
{
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p < 0x20 || *p == 0x7f) {
            fprintf(f, "\\x%02x", *p);
        } else if (*p == '\\') {
            fputs("\\\\", f);
        } else {
            fputc(*p, f);
        }
    }
}
