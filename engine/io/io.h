/*
 * Internal interface between the diagram readers and writers (engine/io only).
 *
 * load.c owns the files: it reads them, tells the format, resolves src= includes and guards
 * against include cycles; xml_read.c and json_read.c turn one text into the tree; json_pos.c
 * recovers the line:col of JSON values that cJSON does not keep; xml_write.c and json_write.c
 * print a tree. libxml2 and cJSON types never leave this folder.
 */
#ifndef LIMBER_IO_IO_H
#define LIMBER_IO_IO_H

#include <stddef.h>
#include <stdio.h>

#include "engine/core/model.h"

#define LB_IO_MAX_BYTES ((size_t)64 << 20) /* largest diagram file read */
#define LB_IO_MAX_DEPTH 64                 /* subsystem nesting, inline and through files */
#define LB_IO_MAX_INCLUDE 64               /* files open at once along one src= chain */

/* ---- memory ---------------------------------------------------------------------------- */

/* limber's own buffers in this folder (file texts, paths, JSON pointers and position tables,
 * writer scratch) come from the context's allocator, as the diagram tree does (model.h's
 * lb__mem_*, which these are); a NULL ctx (a model loaded without a context, a lin.json set made
 * without one) means the C library's. libxml2 and cJSON allocate with their own allocators
 * inside (cJSON_InitHooks and xmlMemSetup are process-global, so they are left alone).
 * (load.c) */
void *lb__io_alloc(lb_context *ctx, size_t size); /* zeroed */
void *lb__io_realloc(lb_context *ctx, void *p, size_t size);
void lb__io_free(lb_context *ctx, void *p);

/* State of one load, shared by every file it reads. */
typedef struct lb_io_load {
    lb_model *m;
    lb_diag *diag;
    /* The chain of files being read, the root first: names as shown in messages and their
     * identity on disk (device and inode; known == 0 for a string's made-up name), which
     * catches a cycle however the paths are spelled. */
    const char *chain[LB_IO_MAX_INCLUDE + 1];
    struct lb_io_file_id {
        unsigned long long dev, ino;
        int known;
    } id[LB_IO_MAX_INCLUDE + 1];
    int n_chain;
    int depth; /* current subsystem nesting */
} lb_io_load;

/* Read one diagram text. file is the stored file name used in locations (may be NULL for a
 * nameless string). With is_root the whole model is filled (name, schema, settings, logs and
 * m->root, which sys must be); otherwise the text is a file used through src= and only its
 * parameters, ports, blocks and connections go into sys. */
lb_status lb__xml_read(lb_io_load *L, const char *text, size_t len, const char *file, lb_msys *sys,
                       int is_root);
lb_status lb__json_read(lb_io_load *L, const char *text, size_t len, const char *file, lb_msys *sys,
                        int is_root);

/* Load the file a subsystem names with src (relative to the folder of from_file) into sys.
 * at is the location errors about the file itself point at. */
lb_status lb__io_include(lb_io_load *L, const char *from_file, const char *src, const lb_loc *at,
                         lb_msys *sys);

/* Print a model; errors other than I/O ones (a value XML cannot hold) go to diag. */
lb_status lb__xml_write(const lb_model *m, FILE *f, lb_diag *diag);
lb_status lb__json_write(const lb_model *m, FILE *f, lb_diag *diag);

/* ---- JSON positions (json_pos.c) ------------------------------------------------------- */

/* A growable JSON pointer ("/blocks/ctrl/params/num"), in ctx's memory. */
typedef struct lb_jptr {
    lb_context *ctx;
    char *s;
    size_t len, cap;
} lb_jptr;

/* Start as the empty pointer (the root); return 0 when out of memory. */
int lb__jptr_init(lb_jptr *p, lb_context *ctx);

/* Append one reference token (escaped as RFC 6901 says); return 0 when out of memory. */
int lb__jptr_push_key(lb_jptr *p, const char *key);
int lb__jptr_push_index(lb_jptr *p, int index);
/* Cut the pointer back to len characters (a length saved before a push). */
void lb__jptr_pop(lb_jptr *p, size_t len);
void lb__jptr_free(lb_jptr *p);

/* Where one value is written: its key (for object members; else the value) and the value. */
typedef struct lb_jpos {
    char *ptr;
    int line, col;
    int vline, vcol;
} lb_jpos;

typedef struct lb_jtable {
    lb_context *ctx; /* whose memory v and its pointers are */
    lb_jpos *v;
    int n;
} lb_jtable;

/* Check the syntax of a JSON text and record the position of every value. Syntax errors and
 * duplicate keys are reported with line:col and pointer (LB_ERR_PARSE). */
lb_status lb__json_scan(lb_context *ctx, const char *text, size_t len, const char *file,
                        lb_jtable *t, lb_diag *diag);
/* Position of ptr, or of its nearest recorded ancestor; NULL only for an empty table. */
const lb_jpos *lb__json_find(const lb_jtable *t, const char *ptr);
void lb__json_table_free(lb_jtable *t);
/* Line and column (1-based) of byte offset off in text. */
void lb__text_linecol(const char *text, size_t off, int *line, int *col);

#endif /* LIMBER_IO_IO_H */
