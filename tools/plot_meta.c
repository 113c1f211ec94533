/*
 * Units and sample times of a run's signals, from its diagram (plot_meta.h). The tools see a
 * model only through the public API, so the log entries are read back from the model written
 * as JSON (lb_model_write_string, which keeps <log unit=...>), and the sample times from the
 * compiled system's block list.
 */
#include <cjson/cJSON.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/cli.h"
#include "tools/plot_meta.h"

static char *dup_or_null(const cJSON *s)
{
    return cJSON_IsString(s) ? strdup(s->valuestring) : NULL;
}

static int read_logs(lb_context *ctx, const lb_model *model, cli_plot_meta *m)
{
    char *text = NULL;
    lb_diag d;
    cJSON *root, *logs, *e;
    lb_diag_clear(&d);
    if (lb_model_write_string(model, LB_FORMAT_JSON, &text, &d) != LB_OK) {
        cli_print_diag(&d);
        return CLI_BAD_INPUT;
    }
    root = cJSON_Parse(text);
    lb_free(ctx, text);
    if (!root) {
        fprintf(stderr, "limber plot: out of memory\n");
        return CLI_BAD_INPUT;
    }
    logs = cJSON_GetObjectItemCaseSensitive(root, "log");
    m->logs = calloc((size_t)cJSON_GetArraySize(logs) + 1, sizeof *m->logs);
    if (!m->logs) {
        cJSON_Delete(root);
        fprintf(stderr, "limber plot: out of memory\n");
        return CLI_BAD_INPUT;
    }
    cJSON_ArrayForEach(e, logs)
    {
        cli_plot_log *l = &m->logs[m->n_logs++];
        const cJSON *name = cJSON_GetObjectItemCaseSensitive(e, "name");
        l->signal = dup_or_null(cJSON_GetObjectItemCaseSensitive(e, "signal"));
        l->name =
            name ? dup_or_null(name) : dup_or_null(cJSON_GetObjectItemCaseSensitive(e, "signal"));
        l->unit = dup_or_null(cJSON_GetObjectItemCaseSensitive(e, "unit"));
    }
    cJSON_Delete(root);
    return CLI_OK;
}

static int read_discrete(lb_context *ctx, const lb_model *model, cli_plot_meta *m)
{
    lb_system *sys = NULL;
    lb_diag d;
    int n;
    lb_diag_clear(&d);
    if (lb_system_compile(ctx, model, &sys, &d) != LB_OK) {
        cli_print_diag(&d);
        return CLI_BAD_INPUT;
    }
    n = lb_system_block_count(sys);
    m->discrete = calloc((size_t)n + 1, sizeof *m->discrete);
    for (int i = 0; m->discrete && i < n; i++) {
        lb_block_info info;
        if (lb_system_block_info(sys, i, &info) == LB_OK &&
            info.sample_time.kind == LB_SAMPLE_DISCRETE) {
            m->discrete[m->n_discrete++] = strdup(info.path);
        }
    }
    lb_system_destroy(sys);
    if (!m->discrete) {
        fprintf(stderr, "limber plot: out of memory\n");
        return CLI_BAD_INPUT;
    }
    return CLI_OK;
}

int cli_plot_meta_load(const char *path, cli_plot_meta *m)
{
    lb_context *ctx = cli_context();
    lb_model *model;
    int rc = CLI_BAD_INPUT;
    memset(m, 0, sizeof *m);
    if (!ctx) {
        return CLI_BAD_INPUT;
    }
    model = cli_load(ctx, path);
    if (model) {
        rc = read_logs(ctx, model, m);
        if (rc == CLI_OK) {
            rc = read_discrete(ctx, model, m);
        }
        lb_model_destroy(model);
    }
    lb_context_destroy(ctx);
    return rc;
}

char *cli_plot_meta_sidecar_diagram(const char *csv)
{
    size_t n = strlen(csv);
    char *path = malloc(n + sizeof ".stats.json"), *text = NULL, *out = NULL;
    FILE *f;
    long len;
    cJSON *root;
    if (!path) {
        return NULL;
    }
    memcpy(path, csv, n + 1);
    if (n > 4 && strcmp(path + n - 4, ".csv") == 0) {
        path[n - 4] = 0;
    }
    strcat(path, ".stats.json");
    f = fopen(path, "rb");
    free(path);
    if (!f) {
        return NULL;
    }
    if (fseek(f, 0, SEEK_END) == 0 && (len = ftell(f)) > 0 && fseek(f, 0, SEEK_SET) == 0 &&
        (text = malloc((size_t)len + 1)) != NULL && fread(text, 1, (size_t)len, f) == (size_t)len) {
        text[len] = 0;
        root = cJSON_Parse(text);
        out = dup_or_null(cJSON_GetObjectItemCaseSensitive(root, "diagram"));
        cJSON_Delete(root);
    }
    free(text);
    fclose(f);
    return out;
}

void cli_plot_meta_free(cli_plot_meta *m)
{
    for (int i = 0; i < m->n_logs; i++) {
        free(m->logs[i].name);
        free(m->logs[i].signal);
        free(m->logs[i].unit);
    }
    for (int i = 0; i < m->n_discrete; i++) {
        free(m->discrete[i]);
    }
    free(m->logs);
    free(m->discrete);
    memset(m, 0, sizeof *m);
}

/* The length of col's signal name: x[2] is element 2 of x. */
static size_t base_len(const char *col)
{
    const char *b = strchr(col, '[');
    return b ? (size_t)(b - col) : strlen(col);
}

static const cli_plot_log *find_log(const cli_plot_meta *m, const char *col)
{
    size_t len = base_len(col);
    for (int i = 0; i < m->n_logs; i++) {
        const char *name = m->logs[i].name;
        if (name && strlen(name) == len && strncmp(name, col, len) == 0) {
            return &m->logs[i];
        }
    }
    return NULL;
}

const char *cli_plot_meta_unit(const cli_plot_meta *m, const char *col)
{
    const cli_plot_log *l = find_log(m, col);
    return l ? l->unit : NULL;
}

int cli_plot_meta_discrete(const cli_plot_meta *m, const char *col)
{
    const cli_plot_log *l = find_log(m, col);
    const char *sig = l && l->signal ? l->signal : col;
    size_t len = l ? strlen(sig) : base_len(col);
    for (int i = 0; i < m->n_discrete; i++) {
        const char *p = m->discrete[i];
        size_t pl = strlen(p);
        /* the block itself, or one of its ports: block.port with no further dot */
        if (strncmp(sig, p, pl) == 0 && pl <= len &&
            (pl == len || (sig[pl] == '.' && !memchr(sig + pl + 1, '.', len - pl - 1)))) {
            return 1;
        }
    }
    return 0;
}

int cli_plot_meta_for_csv(const char *cmd, const char *diagram, const char *csv, int notes,
                          cli_plot_meta *m)
{
    char *named;
    FILE *f;
    if (diagram) {
        return cli_plot_meta_load(diagram, m);
    }
    named = cli_plot_meta_sidecar_diagram(csv);
    if (!named) {
        return CLI_OK;
    }
    f = fopen(named, "r");
    if (!f) {
        if (notes) {
            fprintf(stderr,
                    "limber %s: note: the run's diagram '%s' (from its sidecar) cannot be "
                    "read (%s): no units; give --diagram\n",
                    cmd, named, strerror(errno));
        }
    } else {
        fclose(f);
        if (cli_plot_meta_load(named, m) != CLI_OK) {
            if (notes) {
                fprintf(stderr,
                        "limber %s: note: drawn without units: the run's diagram '%s' "
                        "did not load\n",
                        cmd, named);
            }
            cli_plot_meta_free(m);
        }
    }
    free(named);
    return CLI_OK;
}
