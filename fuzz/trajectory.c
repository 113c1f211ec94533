/*
 * Fuzz target: the trajectory (.lbt) reader (engine/core/snapshot.c), what `limber run --resume
 * FILE` trusts. The fuzzer compiles one diagram with delay lines, a discrete state and a
 * saturation (diagrams/deadtime_pi.xml; LIMBER_FUZZ_DIAGRAM overrides it), writes each input to
 * a private file and loads it as a trajectory of that system; a file that loads is resumed from
 * its last snapshot for a short run.
 *
 * Oracles: no crash, leak or undefined behaviour, in the reader and in the run that trusts what
 * it read (a block's work memory comes from the file: a resumed run must not index out of it).
 * The seeds (fuzz/corpus.sh) are real trajectories of that diagram: without the right hash
 * and sizes in the header the reader refuses everything.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fuzz/fuzz.h"

static lb_context *ctx;
static lb_model *model;
static lb_system *sys;
static char path[64];

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    const char *diagram = getenv("LIMBER_FUZZ_DIAGRAM");
    char dir[] = "/tmp/limber-fuzz-XXXXXX";
    lb_diag d;
    (void)argc;
    (void)argv;
    if (diagram == NULL) {
        diagram = LIMBER_SOURCE_DIR "/diagrams/deadtime_pi.xml";
    }
    if (mkdtemp(dir) == NULL) {
        perror("mkdtemp");
        abort();
    }
    snprintf(path, sizeof path, "%s/in.lbt", dir);
    ctx = lb_context_create(NULL);
    if (ctx == NULL || lb_model_load(ctx, diagram, LB_FORMAT_AUTO, &model, &d) != LB_OK ||
        lb_system_compile(ctx, model, &sys, &d) != LB_OK) {
        fprintf(stderr, "fuzz_trajectory: cannot compile %s: %s\n", diagram, d.message);
        abort();
    }
    lb_context_set_logger(ctx, fuzz_quiet, NULL);
    return 0;
}

static void resume_briefly(const lb_snapshot *snap)
{
    lb_sim_options o;
    lb_diag d;
    double t = lb_snapshot_time(snap);
    if (!isfinite(t) || fabs(t) > 1e6) {
        return;
    }
    lb_sim_options_init(&o);
    o.resume = snap;
    o.stop_time = t + 0.05;
    (void)lb_system_simulate(sys, &o, NULL, NULL, &d);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    lb_snapshot **snaps = NULL;
    lb_diag d;
    int n = 0;
    FILE *f = fopen(path, "wb");

    if (f == NULL || fwrite(data, 1, size, f) != size || fclose(f) != 0) {
        perror(path);
        abort();
    }
    if (lb_trajectory_load(sys, path, &snaps, &n, &d) != LB_OK) {
        return 0;
    }
    if (n > 0) {
        resume_briefly(snaps[n - 1]);
    }
    for (int i = 0; i < n; i++) {
        lb_snapshot_destroy(snaps[i]);
    }
    lb_free(ctx, snaps);
    return 0;
}
