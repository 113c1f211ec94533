/*
 * Loading and saving diagram files: reading a file into memory, telling XML from JSON,
 * resolving subsystem src= files relative to the file that names them, and refusing include
 * cycles (reported with the whole chain) and runaway include depth.
 */
#define _XOPEN_SOURCE 700 /* realpath */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "engine/core/engine.h"
#include "engine/io/io.h"
#include "engine/plugin/plugin.h"

/* ---- memory ---------------------------------------------------------------------------- */

void *lb__io_alloc(lb_context *ctx, size_t size)
{
    return lb__mem_alloc(ctx, size);
}

void *lb__io_realloc(lb_context *ctx, void *p, size_t size)
{
    return lb__mem_realloc(ctx, p, size);
}

void lb__io_free(lb_context *ctx, void *p)
{
    lb__mem_free(ctx, p);
}

char *lb__model_string(lb_context *ctx, char *text, size_t len)
{
    char *r = text != NULL ? lb__io_realloc(ctx, NULL, len + 1) : NULL;
    if (r != NULL) {
        memcpy(r, text, len);
        r[len] = '\0';
    }
    free(text); /* the stdio memory stream's, from the C library */
    return r;
}

/* ---- files and formats ----------------------------------------------------------------- */

/* ---- reading a file, confined ----------------------------------------------------------
 *
 * The root diagram is the file the user named; the files its src= attributes name are chosen by
 * the diagram, which may be a stranger's. Those are read only when they lie inside the folder
 * tree of the root diagram or a folder the user allowed (lb_context_allow_path, the CLI's
 * --allow-path), and every file read must be a regular file (a FIFO or /dev/stdin would block,
 * a directory has no text). docs/security.md states the model.
 *
 * No answer may tell a diagram whether a file outside exists: a path that lies outside by its
 * text alone is refused before anything is looked up, and a path that leaves the tree through a
 * symbolic link gets the answer of a missing file, the same whether or not the target exists.
 */

/* path made absolute against the working directory and normalised by its text alone, without
 * looking at the file system: empty and "." components dropped, ".." removes the one before.
 * A new string (ctx's allocator) or NULL when out of memory or the working directory is gone. */
static char *lexical_abs(lb_context *ctx, const char *path)
{
    char cwd[PATH_MAX];
    size_t n = strlen(path), base = 0, out = 0;
    char *buf;

    if (path[0] != '/') {
        if (getcwd(cwd, sizeof cwd) == NULL) {
            return NULL;
        }
        base = strlen(cwd);
    }
    buf = lb__io_realloc(ctx, NULL, base + n + 3);
    if (buf == NULL) {
        return NULL;
    }
    memcpy(buf, cwd, base);
    buf[base] = '/';
    memcpy(buf + base + 1, path, n + 1);
    /* Rewrite buf in place, component by component. */
    for (size_t i = 0; buf[i] != '\0';) {
        size_t j, len;
        while (buf[i] == '/') {
            i++;
        }
        for (j = i; buf[j] != '\0' && buf[j] != '/'; j++) {
        }
        len = j - i;
        if (len == 0 || (len == 1 && buf[i] == '.')) {
            /* nothing */
        } else if (len == 2 && buf[i] == '.' && buf[i + 1] == '.') {
            while (out > 0 && buf[out - 1] != '/') {
                out--;
            }
            if (out > 0) {
                out--; /* the slash before the removed component */
            }
        } else {
            buf[out++] = '/';
            memmove(buf + out, buf + i, len);
            out += len;
        }
        i = j;
    }
    if (out == 0) {
        buf[out++] = '/';
    }
    buf[out] = '\0';
    return buf;
}

/* Is path (absolute, normalised) dir itself or inside it? */
static int inside(const char *dir, const char *path)
{
    size_t n = strlen(dir);
    if (n == 1 && dir[0] == '/') {
        return path[0] == '/';
    }
    return strncmp(dir, path, n) == 0 && (path[n] == '/' || path[n] == '\0');
}

/* Does path lie in the folder dir, judged by text (real == 0) or by the file system (real == 1:
 * both sides with their symbolic links resolved; path already is)? 1 or 0; -1 out of memory. */
static int inside_dir(lb_context *ctx, const char *dir, size_t len, const char *path, int real)
{
    char *d = lb__io_realloc(ctx, NULL, len + 1), *norm = NULL, *resolved = NULL;
    int in = -1;
    if (d == NULL) {
        return -1;
    }
    memcpy(d, dir, len);
    d[len] = '\0';
    norm = lexical_abs(ctx, d);
    if (norm != NULL) {
        resolved = real ? realpath(norm, NULL) : NULL;
        in = inside(resolved != NULL ? resolved : norm, path);
    }
    free(resolved);
    lb__io_free(ctx, norm);
    lb__io_free(ctx, d);
    return in;
}

/* Is path inside the folder of the root diagram (the working directory when it has no name) or
 * one of the folders the user allowed? 1 or 0; -1 out of memory. */
static int allowed(lb_context *ctx, const char *root_file, const char *path, int real)
{
    const char *slash = root_file != NULL ? strrchr(root_file, '/') : NULL;
    const char *dirs = lb__trusted_dirs(ctx);
    int in;

    if (slash == NULL) {
        in = inside_dir(ctx, ".", 1, path, real);
    } else {
        in = inside_dir(ctx, root_file, slash == root_file ? 1 : (size_t)(slash - root_file), path,
                        real);
    }
    while (in == 0 && dirs != NULL && *dirs != '\0') {
        const char *end = strchr(dirs, ':');
        size_t n = end != NULL ? (size_t)(end - dirs) : strlen(dirs);
        if (n > 0 && dirs[0] == '/') {
            in = inside_dir(ctx, dirs, n, path, real);
        }
        dirs = end != NULL ? end + 1 : NULL;
    }
    return in;
}

/* Open path for reading, refusing anything but a regular file. O_NONBLOCK: opening a FIFO for
 * reading must not wait for a writer (the file type is checked right after). */
static FILE *open_regular(const char *path, const char *shown, lb_diag *diag, const lb_loc *at)
{
    struct stat st;
    FILE *f;
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);

    if (fd < 0) {
        lb__diag_at(diag, LB_ERR_IO, at, NULL, "cannot open '%s': %s", shown, strerror(errno));
        return NULL;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        lb__diag_at(diag, LB_ERR_IO, at, NULL,
                    "cannot read '%s': not a regular file (a diagram is read from a file)", shown);
        close(fd);
        return NULL;
    }
    f = fdopen(fd, "rb");
    if (f == NULL) {
        lb__diag_at(diag, LB_ERR_IO, at, NULL, "cannot open '%s': %s", shown, strerror(errno));
        close(fd);
    }
    return f;
}

/* Open a file a diagram named (src=): refused when outside the allowed folders, see above. */
static FILE *open_confined(lb_context *ctx, const char *path, const char *root_file, lb_diag *diag,
                           const lb_loc *at)
{
    char *lex = lexical_abs(ctx, path), *real;
    FILE *f = NULL;
    int in = lex != NULL ? allowed(ctx, root_file, lex, 0) : -1;

    if (in < 0) {
        lb__diag_at(diag, LB_ERR_NOMEM, at, NULL, "out of memory");
        lb__io_free(ctx, lex);
        return NULL;
    }
    if (in == 0) {
        lb__diag_at(diag, LB_ERR_IO, at, NULL,
                    "'%s' is outside the diagram's folder: limber reads subsystem files only "
                    "inside the folder of the diagram it was given (--allow-path DIR adds one)",
                    path);
        lb__io_free(ctx, lex);
        return NULL;
    }
    lb__io_free(ctx, lex);
    real = realpath(path, NULL);
    in = real != NULL ? allowed(ctx, root_file, real, 1) : 0;
    if (in < 0) {
        lb__diag_at(diag, LB_ERR_NOMEM, at, NULL, "out of memory");
    } else if (in == 0) {
        /* Missing, or a symbolic link out of the tree: one answer for both. */
        lb__diag_at(diag, LB_ERR_IO, at, NULL, "cannot open '%s': %s", path, strerror(ENOENT));
    } else {
        f = open_regular(real, path, diag, at);
    }
    free(real);
    return f;
}

/* Read a whole file into a new NUL-terminated buffer. root_file NULL: the file the user named
 * (only the regular-file rule); otherwise a src= of the diagram whose root file that is (its
 * name as given, NULL inside when the root text had no name: then the working directory). */
static lb_status read_file(lb_context *ctx, const char *path, int confined, const char *root_file,
                           char **text, size_t *len, lb_diag *diag, const lb_loc *at)
{
    size_t cap = 4096, n = 0;
    char *buf = NULL, *grown;
    FILE *f;

    *text = NULL;
    *len = 0;
    errno = 0;
    f = confined ? open_confined(ctx, path, root_file, diag, at)
                 : open_regular(path, path, diag, at);
    if (f == NULL) {
        return diag != NULL && diag->status != LB_OK ? diag->status : LB_ERR_IO;
    }
    for (;;) {
        size_t got;
        if (n + 1 >= cap || buf == NULL) {
            cap = buf == NULL ? cap : 2 * cap;
            grown = lb__io_realloc(ctx, buf, cap);
            if (grown == NULL) {
                lb__diag_at(diag, LB_ERR_NOMEM, at, NULL, "out of memory reading '%s'", path);
                goto fail;
            }
            buf = grown;
        }
        got = fread(buf + n, 1, cap - n - 1, f);
        n += got;
        if (n > LB_IO_MAX_BYTES) {
            lb__diag_at(diag, LB_ERR_IO, at, NULL, "'%s' is larger than %zu MiB", path,
                        LB_IO_MAX_BYTES >> 20);
            goto fail;
        }
        if (got == 0) {
            break;
        }
    }
    if (ferror(f)) {
        lb__diag_at(diag, LB_ERR_IO, at, NULL, "cannot read '%s': %s", path, strerror(errno));
        goto fail;
    }
    fclose(f);
    buf[n] = '\0';
    *text = buf;
    *len = n;
    return LB_OK;
fail:
    fclose(f);
    lb__io_free(ctx, buf);
    return diag != NULL && diag->status != LB_OK ? diag->status : LB_ERR_IO;
}

static int has_ext(const char *path, const char *ext)
{
    size_t n = path != NULL ? strlen(path) : 0, e = strlen(ext);
    return n > e && strcasecmp(path + n - e, ext) == 0;
}

static lb_format format_of_name(const char *path)
{
    if (has_ext(path, ".xml")) {
        return LB_FORMAT_XML;
    }
    if (has_ext(path, ".json")) {
        return LB_FORMAT_JSON;
    }
    return LB_FORMAT_AUTO;
}

/* The extension decides; a file without one is told by its first character. */
static lb_format detect(const char *path, const char *text, size_t len)
{
    lb_format fmt = format_of_name(path);
    size_t i = 0;
    if (fmt != LB_FORMAT_AUTO) {
        return fmt;
    }
    if (len >= 3 && memcmp(text, "\xef\xbb\xbf", 3) == 0) {
        i = 3;
    }
    while (i < len && (text[i] == ' ' || text[i] == '\t' || text[i] == '\n' || text[i] == '\r')) {
        i++;
    }
    if (i < len && text[i] == '<') {
        return LB_FORMAT_XML;
    }
    if (i < len && (text[i] == '{' || text[i] == '[')) {
        return LB_FORMAT_JSON;
    }
    return LB_FORMAT_AUTO;
}

static lb_status read_text(lb_io_load *L, const char *text, size_t len, lb_format fmt,
                           const char *file, const lb_loc *at, lb_msys *sys, int is_root)
{
    if (fmt == LB_FORMAT_XML) {
        return lb__xml_read(L, text, len, file, sys, is_root);
    }
    if (fmt == LB_FORMAT_JSON) {
        return lb__json_read(L, text, len, file, sys, is_root);
    }
    lb__diag_at(L->diag, LB_ERR_PARSE, at, NULL,
                "cannot tell whether '%s' is XML or JSON (name it .xml or .json)",
                file != NULL ? file : "the text");
    return LB_ERR_PARSE;
}

/* ---- includes -------------------------------------------------------------------------- */

/* src relative to the folder of from (absolute src and a NULL from leave it as written). */
static char *resolve(lb_context *ctx, const char *from, const char *src)
{
    const char *slash = from != NULL ? strrchr(from, '/') : NULL;
    size_t dir, n;
    char *path;

    if (src[0] == '/' || slash == NULL) {
        return lb__strdup(ctx, src);
    }
    dir = (size_t)(slash - from) + 1;
    n = strlen(src);
    path = lb__io_realloc(ctx, NULL, dir + n + 1);
    if (path != NULL) {
        memcpy(path, from, dir);
        memcpy(path + dir, src, n + 1);
    }
    return path;
}

static struct lb_io_file_id file_id(const char *path)
{
    struct lb_io_file_id id = {0, 0, 0};
    struct stat st;
    if (path != NULL && stat(path, &st) == 0) {
        id.dev = (unsigned long long)st.st_dev;
        id.ino = (unsigned long long)st.st_ino;
        id.known = 1;
    }
    return id;
}

static int same_file(struct lb_io_file_id a, const char *name_a, struct lb_io_file_id b,
                     const char *name_b)
{
    if (a.known && b.known) {
        return a.dev == b.dev && a.ino == b.ino;
    }
    return name_a != NULL && name_b != NULL && strcmp(name_a, name_b) == 0;
}

static lb_status report_cycle(lb_io_load *L, int first, const char *path, const lb_loc *at)
{
    char chain[900];
    size_t used = 0;
    int i, n;

    chain[0] = '\0';
    for (i = first; i < L->n_chain; i++) {
        n = snprintf(chain + used, sizeof chain - used, "%s -> ",
                     L->chain[i] != NULL ? L->chain[i] : "?");
        if (n < 0 || (size_t)n >= sizeof chain - used) {
            break;
        }
        used += (size_t)n;
    }
    lb__diag_at(L->diag, LB_ERR_MODEL, at, NULL, "include cycle: %s%s", chain, path);
    return LB_ERR_MODEL;
}

static void chain_push(lb_io_load *L, const char *name, struct lb_io_file_id id)
{
    L->chain[L->n_chain] = name;
    L->id[L->n_chain] = id;
    L->n_chain++;
}

static void chain_pop(lb_io_load *L)
{
    L->n_chain--;
}

lb_status lb__io_include(lb_io_load *L, const char *from_file, const char *src, const lb_loc *at,
                         lb_msys *sys)
{
    lb_context *ctx = L->m->ctx;
    char *path = resolve(ctx, from_file, src), *text = NULL;
    struct lb_io_file_id id;
    const char *stored;
    size_t len = 0;
    lb_status rc;
    int i;

    if (path == NULL) {
        lb__diag_at(L->diag, LB_ERR_NOMEM, at, NULL, "out of memory");
        return LB_ERR_NOMEM;
    }
    if (L->n_chain >= LB_IO_MAX_INCLUDE) {
        lb__diag_at(L->diag, LB_ERR_MODEL, at, NULL, "subsystem files nested deeper than %d",
                    LB_IO_MAX_INCLUDE);
        rc = LB_ERR_MODEL;
        goto done;
    }
    id = file_id(path);
    for (i = 0; i < L->n_chain; i++) {
        if (same_file(id, path, L->id[i], L->chain[i])) {
            rc = report_cycle(L, i, path, at);
            goto done;
        }
    }
    rc = read_file(ctx, path, 1, L->chain[0], &text, &len, L->diag, at);
    if (rc != LB_OK) {
        goto done;
    }
    stored = lb__model_add_file(L->m, path);
    if (stored == NULL) {
        lb__diag_at(L->diag, LB_ERR_NOMEM, at, NULL, "out of memory");
        rc = LB_ERR_NOMEM;
        goto done;
    }
    chain_push(L, stored, id);
    rc = read_text(L, text, len, detect(path, text, len), stored, at, sys, 0);
    chain_pop(L);
done:
    lb__io_free(ctx, text);
    lb__io_free(ctx, path);
    return rc;
}

/* ---- public entry points --------------------------------------------------------------- */

/* The libraries a diagram uses come from the plugin search path only (engine/plugin), so the
 * block types are known when the model is compiled. Without a context there is nothing to
 * load into (the readers' own tests). */
static lb_status resolve_uses(lb_context *ctx, const lb_model *m, lb_diag *diag)
{
    for (int i = 0; ctx != NULL && i < m->n_uses; i++) {
        lb_status rc = lb__plugins_use(ctx, m->uses[i].library, &m->uses[i].loc, diag);
        if (rc != LB_OK) {
            return rc;
        }
    }
    return LB_OK;
}

static lb_status load_text(lb_context *ctx, const char *text, size_t len, lb_format fmt,
                           const char *name, lb_model **out, lb_diag *diag)
{
    lb_io_load L;
    lb_model *m = lb__mem_alloc(ctx, sizeof *m);
    const char *stored = NULL;
    lb_status rc;

    if (m == NULL) {
        lb__diag_at(diag, LB_ERR_NOMEM, NULL, NULL, "out of memory");
        return LB_ERR_NOMEM;
    }
    m->ctx = ctx;
    lb__msys_init(&m->root, ctx);
    memset(&L, 0, sizeof L);
    L.m = m;
    L.diag = diag;
    if (name != NULL) {
        stored = lb__model_add_file(m, name);
        if (stored == NULL) {
            lb__diag_at(diag, LB_ERR_NOMEM, NULL, NULL, "out of memory");
            lb__model_free(m);
            return LB_ERR_NOMEM;
        }
    }
    chain_push(&L, stored, file_id(name));
    if (fmt == LB_FORMAT_AUTO) {
        fmt = detect(name, text, len);
    }
    rc = read_text(&L, text, len, fmt, stored, NULL, &m->root, 1);
    chain_pop(&L);
    if (rc == LB_OK) {
        rc = resolve_uses(ctx, m, diag);
    }
    if (rc != LB_OK) {
        lb__model_free(m);
        return rc;
    }
    *out = m;
    return LB_OK;
}

lb_status lb_model_load(lb_context *ctx, const char *path, lb_format fmt, lb_model **out,
                        lb_diag *diag)
{
    char *text = NULL;
    size_t len = 0;
    lb_status rc;

    lb_diag_clear(diag);
    if (out != NULL) {
        *out = NULL;
    }
    if (path == NULL || out == NULL) {
        lb__diag_at(diag, LB_ERR_USAGE, NULL, NULL, "lb_model_load: NULL argument");
        return LB_ERR_USAGE;
    }
    rc = read_file(ctx, path, 0, NULL, &text, &len, diag, NULL);
    if (rc != LB_OK) {
        return rc;
    }
    rc = load_text(ctx, text, len, fmt, path, out, diag);
    lb__io_free(ctx, text);
    return rc;
}

lb_status lb_model_load_string(lb_context *ctx, const char *text, size_t len, lb_format fmt,
                               const char *name, lb_model **out, lb_diag *diag)
{
    lb_diag_clear(diag);
    if (out != NULL) {
        *out = NULL;
    }
    if (text == NULL || out == NULL) {
        lb__diag_at(diag, LB_ERR_USAGE, NULL, NULL, "lb_model_load_string: NULL argument");
        return LB_ERR_USAGE;
    }
    return load_text(ctx, text, len, fmt, name, out, diag);
}

static lb_status write_to(const lb_model *m, lb_format fmt, FILE *f, lb_diag *diag)
{
    return fmt == LB_FORMAT_JSON ? lb__json_write(m, f, diag) : lb__xml_write(m, f, diag);
}

lb_status lb_model_save(const lb_model *m, const char *path, lb_format fmt, lb_diag *diag)
{
    lb_status rc;
    FILE *f;

    lb_diag_clear(diag);
    if (m == NULL || path == NULL) {
        lb__diag_at(diag, LB_ERR_USAGE, NULL, NULL, "lb_model_save: NULL argument");
        return LB_ERR_USAGE;
    }
    if (fmt == LB_FORMAT_AUTO) {
        fmt = format_of_name(path);
    }
    if (fmt != LB_FORMAT_XML && fmt != LB_FORMAT_JSON) {
        lb__diag_at(diag, LB_ERR_USAGE, NULL, NULL,
                    "cannot tell the format of '%s' from its name (use .xml or .json)", path);
        return LB_ERR_USAGE;
    }
    f = fopen(path, "wb");
    if (f == NULL) {
        lb__diag_at(diag, LB_ERR_IO, NULL, NULL, "cannot write '%s': %s", path, strerror(errno));
        return LB_ERR_IO;
    }
    rc = write_to(m, fmt, f, diag);
    if (fclose(f) != 0 && rc == LB_OK) {
        lb__diag_at(diag, LB_ERR_IO, NULL, NULL, "cannot write '%s': %s", path, strerror(errno));
        rc = LB_ERR_IO;
    }
    if (rc == LB_ERR_IO) {
        lb__diag_at(diag, LB_ERR_IO, NULL, NULL, "cannot write '%s'", path);
    }
    return rc;
}

lb_status lb_model_write_string(const lb_model *m, lb_format fmt, char **out, lb_diag *diag)
{
    char *text = NULL;
    size_t len = 0;
    lb_status rc;
    FILE *f;

    lb_diag_clear(diag);
    if (out != NULL) {
        *out = NULL;
    }
    if (m == NULL || out == NULL) {
        lb__diag_at(diag, LB_ERR_USAGE, NULL, NULL, "lb_model_write_string: NULL argument");
        return LB_ERR_USAGE;
    }
    /* stdio's memory stream grows with the C library's allocator; the caller gets a copy in the
     * model's context memory (lb_free). */
    f = open_memstream(&text, &len);
    if (f == NULL) {
        lb__diag_at(diag, LB_ERR_NOMEM, NULL, NULL, "out of memory");
        return LB_ERR_NOMEM;
    }
    /* AUTO has no file name to go by here; XML is the format of the examples. */
    rc = write_to(m, fmt == LB_FORMAT_JSON ? LB_FORMAT_JSON : LB_FORMAT_XML, f, diag);
    if (fclose(f) != 0 && rc == LB_OK) {
        lb__diag_at(diag, LB_ERR_NOMEM, NULL, NULL, "out of memory");
        rc = LB_ERR_NOMEM;
    }
    if (rc != LB_OK) {
        free(text); /* the stream's */
        return rc;
    }
    *out = lb__model_string(m->ctx, text, len);
    if (*out == NULL) {
        lb__diag_at(diag, LB_ERR_NOMEM, NULL, NULL, "out of memory");
        return LB_ERR_NOMEM;
    }
    return LB_OK;
}
