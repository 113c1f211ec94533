/*
 * The campaign model of limber mc (tools/mc_campaign.h; docs/montecarlo.md, "Campaign files"):
 * what the two readers share. A campaign file is XML (tools/mc_campaign_xml.c, libxml2) or JSON
 * (tools/mc_campaign_json.c, cJSON); both fill one mc_campaign_file with the same values, the
 * same distribution texts and the same checks, so the two spellings of a campaign run the same
 * runs. This file reads the text, picks the reader, and makes the checks that need the whole
 * campaign (the correlation's names and matrix).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/cli.h"
#include "tools/mc.h"

#define MAX_BYTES (16u << 20)

void mc_campaign_init(mc_campaign_file *f)
{
    memset(f, 0, sizeof *f);
    f->seed = NAN;
    f->env_step = NAN;
    f->per_run = -1;
    lb_sim_options_init(&f->sim);
    f->sim.seed = -1;
}

int mc_campaign_is_name(const char *s)
{
    if (!((*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z') || *s == '_')) {
        return 0;
    }
    for (; *s; s++) {
        if (!((*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z') || (*s >= '0' && *s <= '9') ||
              *s == '_')) {
            return 0;
        }
    }
    return 1;
}

lb_mc_param *mc_campaign_new_vary(mc_campaign_file *f)
{
    lb_mc_param *grown = realloc(f->vary, (size_t)(f->n_vary + 1) * sizeof *grown);
    if (!grown) {
        return NULL;
    }
    f->vary = grown;
    memset(&f->vary[f->n_vary], 0, sizeof f->vary[0]);
    return &f->vary[f->n_vary++];
}

const char *mc_campaign_dispersed(const mc_campaign_file *f, const char *name)
{
    for (int k = 0; k < f->n_vary - 1; k++) {
        if (f->vary[k].name && strcmp(f->vary[k].name, name) == 0) {
            return f->vary[k].where;
        }
    }
    return NULL;
}

/* The distribution's text as --vary would take it, for run_<i>.json and the journal. */
static void dist_text(const lb_mc_dist *d, const char *kind, char *buf, size_t size)
{
    size_t len = (size_t)snprintf(buf, size, "%s(", kind);
    for (int k = 0; k < d->n && len < size; k++) {
        len += (size_t)snprintf(buf + len, size - len, "%s%.17g", k ? "," : "", d->v[k]);
    }
    if (d->w) {
        for (int k = 0; k < d->n && len < size; k++) {
            len +=
                (size_t)snprintf(buf + len, size - len, "%s%.17g", k ? "," : "; weights ", d->w[k]);
        }
    }
    if (len < size) {
        snprintf(buf + len, size - len, ")");
    }
}

int mc_campaign_vary_done(lb_mc_param *p, const char *kind, const char *loc)
{
    char text[4096];
    size_t ll = strlen(loc), tl;
    dist_text(&p->d, kind, text, sizeof text);
    tl = strlen(text);
    p->where = malloc(ll + tl + 2);
    if (!p->where) {
        return -1;
    }
    memcpy(p->where, loc, ll + 1);
    memcpy(p->where + ll + 1, text, tl + 1);
    p->text = p->where + ll + 1;
    return 0;
}

int mc_campaign_add_edit(mc_campaign_file *f, const char *opt, const char *a, const char *b)
{
    const char **go = realloc(f->edit_opt, (size_t)(f->n_edits + 1) * sizeof *go);
    char **gv;
    size_t len = strlen(a) + (b ? strlen(b) : 0) + 2;
    if (go) {
        f->edit_opt = go;
    }
    gv = go ? realloc(f->edit_val, (size_t)(f->n_edits + 1) * sizeof *gv) : NULL;
    if (!gv) {
        return -1;
    }
    f->edit_val = gv;
    f->edit_val[f->n_edits] = malloc(len);
    if (!f->edit_val[f->n_edits]) {
        return -1;
    }
    snprintf(f->edit_val[f->n_edits], len, "%s%s%s", a, b ? "=" : "", b ? b : "");
    f->edit_opt[f->n_edits++] = opt;
    return 0;
}

int mc_campaign_add_name(char ***names, int *n, const char *s)
{
    char **grown = realloc(*names, (size_t)(*n + 1) * sizeof *grown);
    if (!grown) {
        return -1;
    }
    *names = grown;
    grown[*n] = strdup(s);
    if (!grown[*n]) {
        return -1;
    }
    (*n)++;
    return 0;
}

/* Every correlated name must be dispersed, by a normal or a log-normal, and the matrix must be
 * a correlation matrix (lb_mc_corr_factor says which rule it breaks). */
int mc_campaign_check(const mc_campaign_file *f)
{
    int rc = CLI_OK;
    for (int k = 0; rc == CLI_OK && k < f->n_corr; k++) {
        int j;
        for (j = 0; j < f->n_vary && strcmp(f->vary[j].name, f->corr_names[k]) != 0; j++) {
        }
        if (j == f->n_vary) {
            fprintf(stderr, "%s: error: the correlation names '%s', which no %s disperses\n",
                    f->corr_where, f->corr_names[k], f->is_json ? "\"vary\" entry" : "<vary>");
            rc = CLI_BAD_INPUT;
        } else if (!lb_mc_dist_is_normal_family(f->vary[j].d.kind)) {
            fprintf(stderr,
                    "%s: error: '%s' is correlated but drawn from %s; a correlation mixes normal "
                    "and lognormal parameters only\n",
                    f->corr_where, f->corr_names[k], lb_mc_dist_form(f->vary[j].d.kind));
            rc = CLI_BAD_INPUT;
        }
    }
    if (rc == CLI_OK && f->n_corr > 0) {
        char err[512];
        double *L = malloc((size_t)f->n_corr * (size_t)f->n_corr * sizeof *L);
        if (!L || lb_mc_corr_factor(f->n_corr, f->corr, L, err, sizeof err) != 0) {
            fprintf(stderr, "%s: error: %s\n", f->corr_where, L ? err : "out of memory");
            rc = CLI_BAD_INPUT;
        }
        free(L);
    }
    return rc;
}

static int read_text(const char *path, char **text, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    size_t cap = 0;
    *text = NULL;
    *len = 0;
    if (!fp) {
        fprintf(stderr, "limber mc: cannot read the campaign file '%s': %s\n", path,
                strerror(errno));
        return CLI_BAD_INPUT;
    }
    for (;;) {
        char *grown;
        size_t got;
        if (*len + 4096 + 1 > cap) {
            cap = 2 * cap + 4096 + 1;
            grown = realloc(*text, cap);
            if (!grown || cap > MAX_BYTES + 8192) {
                free(grown ? grown : *text);
                *text = NULL;
                fclose(fp);
                fprintf(stderr, "limber mc: the campaign file '%s' is too large\n", path);
                return CLI_BAD_INPUT;
            }
            *text = grown;
        }
        got = fread(*text + *len, 1, cap - *len - 1, fp);
        *len += got;
        if (got == 0) {
            break;
        }
    }
    fclose(fp);
    (*text)[*len] = 0;
    return CLI_OK;
}

/* JSON by its extension, else (no extension, or another one) by its first character, as
 * diagrams are told apart (docs/format.md). */
static int is_json(const char *path, const char *text)
{
    const char *base = strrchr(path, '/'), *dot;
    base = base ? base + 1 : path;
    dot = strrchr(base, '.');
    if (dot && strcmp(dot, ".json") == 0) {
        return 1;
    }
    if (dot && strcmp(dot, ".xml") == 0) {
        return 0;
    }
    while (*text == ' ' || *text == '\t' || *text == '\n' || *text == '\r') {
        text++;
    }
    return *text == '{';
}

int mc_campaign_read(const char *path, mc_campaign_file *f)
{
    char *text;
    size_t len;
    int rc;
    mc_campaign_init(f);
    rc = read_text(path, &text, &len);
    if (rc == CLI_OK) {
        f->is_json = is_json(path, text);
        rc = f->is_json ? mc_campaign_read_json(path, text, len, f)
                        : mc_campaign_read_xml(path, text, len, f);
    }
    rc = rc == CLI_OK ? mc_campaign_check(f) : rc;
    free(text);
    return rc;
}

void mc_campaign_free(mc_campaign_file *f)
{
    for (int k = 0; k < f->n_vary; k++) {
        free(f->vary[k].name);
        free(f->vary[k].where);
        lb_mc_dist_free(&f->vary[k].d);
    }
    free(f->vary);
    mc_free_names(f->corr_names, f->n_corr);
    free(f->corr);
    free(f->corr_where);
    for (int k = 0; k < f->n_metrics; k++) {
        mc_metric_free(&f->metrics[k]);
    }
    free(f->metrics);
    mc_free_names(f->env, f->n_env);
    free(f->pct);
    for (int k = 0; k < f->n_edits; k++) {
        free(f->edit_val[k]);
    }
    free(f->edit_val);
    free(f->edit_opt);
    free(f->dir);
    free(f->at);
    free(f->solver);
    memset(f, 0, sizeof *f);
}
