/*
 * Helpers shared by the commands: diagnostics, number options, loading (the CSV sink is csv.c).
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "limber/plugin.h"
#include "tools/cli.h"

void cli_print_diag(const lb_diag *d)
{
    char buf[2048];
    lb_diag_format(d, buf, sizeof buf);
    fprintf(stderr, "%s\n", buf);
}

int cli_number(const char *cmd, const char *opt, const char *text, double *out)
{
    char *end = NULL;
    double v;
    if (!text) {
        fprintf(stderr, "limber %s: %s needs a value\n", cmd, opt);
        return 0;
    }
    errno = 0;
    v = strtod(text, &end);
    if (end != text && *end == 0 && (errno == ERANGE || !isfinite(v))) {
        /* 1e400 overflows, 1e-310 is subnormal: neither is a value a setting can use. */
        fprintf(stderr, "limber %s: %s needs a finite number of normal size, got '%s'\n", cmd, opt,
                text);
        return 0;
    }
    if (end == text || *end != 0 || errno != 0) {
        fprintf(stderr, "limber %s: %s needs a number, got '%s'\n", cmd, opt, text);
        return 0;
    }
    *out = v;
    return 1;
}

lb_context *cli_context(void)
{
    lb_context *ctx = lb_context_create(NULL);
    if (!ctx) {
        fprintf(stderr, "limber: out of memory\n");
    }
    return ctx;
}

lb_context *cli_context_with(const cli_list *p)
{
    lb_context *ctx = cli_context();
    for (int k = 0; ctx && p && k < p->n; k++) {
        lb_diag d;
        lb_diag_clear(&d);
        if (p->opt[k] != NULL && strcmp(p->opt[k], "allow-path") == 0) {
            if (lb_context_allow_path(ctx, p->val[k]) != LB_OK) {
                fprintf(stderr, "limber: error: --allow-path '%s': not a folder\n", p->val[k]);
                lb_context_destroy(ctx);
                return NULL;
            }
            continue;
        }
        if (lb_context_load_plugin(ctx, p->val[k], NULL, &d) != LB_OK) {
            cli_print_diag(&d);
            lb_context_destroy(ctx);
            return NULL;
        }
    }
    return ctx;
}

lb_model *cli_load(lb_context *ctx, const char *path)
{
    lb_model *m = NULL;
    lb_diag d;
    lb_diag_clear(&d);
    if (lb_model_load(ctx, path, LB_FORMAT_AUTO, &m, &d) != LB_OK) {
        cli_print_diag(&d);
        return NULL;
    }
    return m;
}

void cli_json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\') {
            fprintf(f, "\\%c", *p);
        } else if (*p == '\n') {
            fputs("\\n", f);
        } else if (*p == '\t') {
            fputs("\\t", f);
        } else if (*p < 0x20 || *p == 0x7f) {
            fprintf(f, "\\u%04x", *p);
        } else {
            fputc(*p, f);
        }
    }
    fputc('"', f);
}

int cli_model_edit(const char *cmd, lb_model *m, const char *opt, const char *val)
{
    lb_diag d;
    lb_status st;
    char *copy = strdup(val);
    char *eq = copy ? strchr(copy, '=') : NULL;
    int set;
    lb_diag_clear(&d);
    opt += strspn(opt, "-"); /* "--set" or "set" */
    set = strcmp(opt, "set") == 0;
    if (!copy) {
        fprintf(stderr, "limber %s: out of memory\n", cmd);
        return CLI_BAD_INPUT;
    }
    if (set) {
        if (!eq || eq == copy) {
            fprintf(stderr, "limber %s: --set needs NAME=EXPR, got '%s'\n", cmd, val);
            free(copy);
            return CLI_BAD_INPUT;
        }
        *eq = 0;
        st = lb_model_override_param(m, copy, eq + 1, &d);
    } else {
        if (eq) {
            *eq = 0;
        }
        st = lb_model_add_log(m, copy, eq ? eq + 1 : NULL, &d);
    }
    free(copy);
    if (st != LB_OK && d.file[0] == 0) {
        /* Not about a file: say which option it was. */
        fprintf(stderr, "limber %s: --%s %s: %s\n", cmd, opt, val, d.message);
        return CLI_BAD_INPUT;
    }
    if (st != LB_OK) {
        cli_print_diag(&d);
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

int cli_model_edits(const char *cmd, lb_model *m, const cli_list *edits)
{
    for (int i = 0; i < edits->n; i++) {
        if (cli_model_edit(cmd, m, edits->opt[i], edits->val[i]) != CLI_OK) {
            return CLI_BAD_INPUT;
        }
    }
    return CLI_OK;
}

int cli_parse_times(const char *cmd, const char *opt, const char *text, double **v, int *n)
{
    const char *p = text;
    for (;;) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        char buf[64], *end = NULL;
        double x, *grown;
        if (len == 0 || len >= sizeof buf) {
            goto bad;
        }
        memcpy(buf, p, len);
        buf[len] = 0;
        errno = 0;
        x = strtod(buf, &end);
        if (*end != 0 || errno != 0 || !isfinite(x)) {
            goto bad;
        }
        grown = realloc(*v, (size_t)(*n + 1) * sizeof *grown);
        if (!grown) {
            fprintf(stderr, "limber %s: out of memory\n", cmd);
            return CLI_BAD_INPUT;
        }
        *v = grown;
        (*v)[(*n)++] = x;
        if (!comma) {
            return CLI_OK;
        }
        p = comma + 1;
    }
bad:
    fprintf(stderr, "limber %s: %s needs times separated by commas (T1,T2,...), got '%s'\n", cmd,
            opt, text);
    return CLI_BAD_INPUT;
}
