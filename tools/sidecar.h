/*
 * What the output files of limber run and limber mc need to survive faults (tools/sidecar.c):
 * a file written whole or not at all (a temporary file renamed over the target), the check
 * that no output overwrites an input or another output, and text from a diagram or the
 * command line made safe for a terminal.
 */
#ifndef LIMBER_TOOLS_SIDECAR_H
#define LIMBER_TOOLS_SIDECAR_H

#include <stdio.h>

/* A temporary file next to path (path.tmp-XXXXXX, mode 0644), to be written and handed to
 * cli_atomic_commit. NULL with errno set when it cannot be created; *tmp (malloc'd) is its
 * name. */
FILE *cli_atomic_open(const char *path, char **tmp);
/* Close f and rename tmp over path: readers see the old file or the whole new one, never a
 * part. 0, or the errno of the failure (then tmp is removed and path left as it was). Frees
 * tmp. */
int cli_atomic_commit(FILE *f, char *tmp, const char *path);

/* One file a command reads or writes, for cli_check_paths. */
typedef struct cli_path {
    const char *what; /* "-o", "--trajectory", "the diagram", ... */
    const char *path; /* NULL: not given */
    int output;       /* written by the command */
} cli_path;
/* Refuse (message "limber CMD: ..." and CLI_BAD_INPUT) when an output is the same file as
 * another path of the list, found by device and inode when both exist, else by the absolute
 * path with "." and ".." resolved in its folder. CLI_OK otherwise. */
int cli_check_paths(const char *cmd, const cli_path *paths, int n);

/* Write s to f with control characters (and DEL) as \xHH and backslashes doubled, so that a
 * name or a path cannot move the cursor or rewrite the terminal. */
void cli_put_escaped(FILE *f, const char *s);

#endif
