/*
 * Writing the self-contained pages of limber animate: HTML text escaped, the data as JSON
 * (numbers in their shortest round-trip text, tools/numfmt.h; strings escaped by cJSON), the
 * page's own script and style (tools/anim/) and files inlined as scripts (three.js). Every
 * writer records a failed write in w->err rather than returning it, so a page is written
 * straight through and checked once at the end.
 */
#ifndef LIMBER_TOOLS_ANIM_HTML_H
#define LIMBER_TOOLS_ANIM_HTML_H

#include <stddef.h>
#include <stdio.h>

typedef struct anim_writer {
    FILE *f;   /* borrowed */
    int err;   /* set when a write failed or memory ran out */
    int first; /* inside a JSON array or object: no comma before the next element */
} anim_writer;

/* The page's style and scripts: tools/anim/style.css, player.js, bending.js and flight.js,
 * built in by cmake/embed.c (the generated anim_pages.c in the build folder). */
extern const char anim_css[], anim_js_player[], anim_js_bending[], anim_js_flight[];

void anim_put(anim_writer *w, const char *s);
/* s as HTML text (& < > " escaped). */
void anim_put_html(anim_writer *w, const char *s);

/* JSON: a key (inside an object) with its value to follow, arrays, numbers (a value that is not
 * finite is null: JSON has no NaN), strings (NULL is null). Commas are placed by the writer. */
void anim_json_open(anim_writer *w, char bracket);
void anim_json_close(anim_writer *w, char bracket);
void anim_json_key(anim_writer *w, const char *key);
void anim_json_num(anim_writer *w, double v);
void anim_json_str(anim_writer *w, const char *s);
/* An array of n numbers, every stride-th from v. */
void anim_json_nums(anim_writer *w, const double *v, size_t n, size_t stride);

/* The contents of the file at path as a <script> element. Returns 0, or -1 with the message
 * printed ("limber animate: ...") when it cannot be read or holds "</script", which would end
 * the element early. */
int anim_put_script_file(anim_writer *w, const char *path);

#endif
