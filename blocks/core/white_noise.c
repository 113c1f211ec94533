/*
 * BandLimitedWhiteNoise: the discrete stand-in for continuous white noise of intensity q. Over
 * each sample period h it holds sqrt(q / h) * N(0, 1), so the held signal has sample variance
 * q / h and the same low-frequency spectral density q as the white noise it replaces (the
 * Simulink "Band-Limited White Noise" convention). The k-th sample of element i is the host's
 * counter-based randn(stream_i, k), with k derived from the time of the hit: the block has no
 * generator state, its output is a pure function of t, and a run resumed from a snapshot draws
 * exactly the numbers the uninterrupted run drew.
 */
#include "blocks/core/core.h"
#include "limber/extensions.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

enum { P_INTENSITY = 0, P_SAMPLE_TIME, P_STREAM, P_WIDTH, N_PARAMS };

/* Streams are 32-bit so element i can take the upper half of the host's 64-bit stream number:
 * element 0 uses the stream as given, and no two elements of one block ever share a stream. */
#define STREAM_MAX 4294967295.0

static lb_status check_intensity(const lb_setup *s, int width)
{
    const lb_param *q = &s->params[P_INTENSITY];
    if (lb__core_check_bcast(s, P_INTENSITY, width) != LB_OK) {
        return LB_ERROR;
    }
    for (int i = 0; i < lb__core_numel(q); i++) {
        if (!(q->v[i] >= 0.0) || !isfinite(q->v[i])) {
            return lb__core_fail(s->host,
                                 "parameter 'intensity' must be finite and >= 0 (element %d is %g)",
                                 i + 1, q->v[i]);
        }
    }
    return LB_OK;
}

static lb_status check_stream(const lb_setup *s)
{
    const lb_param *p = &s->params[P_STREAM];
    double v = lb__core_numel(p) == 1 ? p->v[0] : NAN;
    if (!(v >= 0.0 && v <= STREAM_MAX && v == floor(v))) {
        return lb__core_fail(s->host, "parameter 'stream' must be an integer from 0 to 2^32 - 1");
    }
    return LB_OK;
}

/* The output width: the 'width' parameter when given, else the number of intensities. */
static lb_status width_of(const lb_setup *s, int *width)
{
    if (lb__core_numel(&s->params[P_WIDTH]) == 0) {
        *width = lb__core_numel(&s->params[P_INTENSITY]);
        if (*width == 0) {
            return lb__core_fail(s->host, "parameter 'intensity' must not be empty");
        }
        return LB_OK;
    }
    return lb__core_int_param(s, P_WIDTH, 1, width);
}

static lb_status white_noise_setup(lb_setup *s)
{
    int width = 0;
    if (width_of(s, &width) != LB_OK || check_intensity(s, width) != LB_OK ||
        check_stream(s) != LB_OK || lb__core_sample_time(s, P_SAMPLE_TIME) != LB_OK) {
        return LB_ERROR;
    }
    if (s->sample_time.kind != LB_SAMPLE_DISCRETE) {
        /* A source has no input to inherit a rate from, and the variance q / h needs an h. */
        return lb__core_fail(s->host,
                             "parameter 'sample_time' must be a period > 0 or [period offset]: "
                             "a noise source cannot inherit its rate");
    }
    s->out_width[0] = width;
    return LB_OK;
}

/* The index of the latest sample hit at or before t. The engine calls output() at the hits
 * offset + k h, where (t - offset) / h is k up to rounding and this is round((t - offset) / h);
 * the slack of 1e-6 periods absorbs that rounding for any k below about 1e9 without ever taking
 * a later sample. A caller probing the pure callback between hits gets the held sample. */
static uint64_t sample_index(const lb_block *b, double h, double offset)
{
    double k = floor((b->t - offset) / h + 1e-6);
    /* Hits before the offset (a negative start time) wrap to the top of the index range, which
     * is as good a counter as any and well defined for unsigned conversion. */
    return (uint64_t)(int64_t)k;
}

static lb_status white_noise_output(lb_block *b)
{
    const lb_param *q = &b->params[P_INTENSITY];
    const lb_param *st = &b->params[P_SAMPLE_TIME];
    double h = st->v[0], offset = lb__core_numel(st) == 2 ? st->v[1] : 0.0;
    uint64_t stream = (uint64_t)b->params[P_STREAM].v[0];
    uint64_t k = sample_index(b, h, offset);
    for (int i = 0; i < b->out_width[0]; i++) {
        double scale = sqrt(lb__core_bcast(q, i) / h);
        b->y[0][i] = scale * b->host->randn(b->host->data, stream | ((uint64_t)i << 32), k);
    }
    return LB_OK;
}

static const char *const white_noise_example_params[] = {"intensity", "[1 0.5]"};
static const lb_ext_example white_noise_example = {sizeof white_noise_example,
                                                   white_noise_example_params, 1};

static const void *white_noise_extension(const char *name)
{
    return strcmp(name, LB_EXT_EXAMPLE) == 0 ? &white_noise_example : NULL;
}

static const lb_port_decl white_noise_out[] = {
    {"y", "sqrt(intensity / h) * N(0, 1), a new independent draw per element at each hit."},
};

static const lb_param_decl white_noise_params[] = {
    {"intensity", LB_PARAM_REAL, "1",
     "Noise intensity q (two-sided: autocorrelation q delta(tau), PSD q per Hz over -inf..inf): "
     "a scalar or one value per element, each >= 0."},
    {"sample_time", LB_PARAM_REAL, "0.01",
     "Sample period h (s), or [h offset] with 0 <= offset < h; keep h well below the smallest "
     "time constant the noise drives (h/T = 0.1 loses 0.08 % of a first-order lag's variance)."},
    {"stream", LB_PARAM_REAL, "0",
     "Integer from 0 to 2^32 - 1 selecting an independent realization of this block (the block "
     "path and the run seed select the others)."},
    {"width", LB_PARAM_REAL, "",
     "Number of independent elements; default numel(intensity). A scalar intensity is used for "
     "every element."},
};

const lb_block_type lb_block_BandLimitedWhiteNoise = {
    LB_BLOCK_TYPE_HEADER,
    .name = "BandLimitedWhiteNoise",
    .version = 1,
    .doc = "Band-limited white noise: a discrete source that holds sqrt(q/h) N(0,1) over each "
           "sample period h, so its sample variance is q/h and, for dynamics much slower than h, "
           "it acts as continuous white noise of two-sided intensity q (autocorrelation "
           "q delta(tau)). A first-order filter sigma sqrt(2/T) T/(T s + 1) driven with q = 1 thus "
           "has variance sigma^2 (with the held input, exactly sigma^2 (2T/h) tanh(h/(2T)) at the "
           "sample instants; between them the variance varies over each hold, since the filter "
           "state relaxes toward the held value). The "
           "k-th sample of element i is the host's counter-based randn(stream + i 2^32, k) with "
           "k = round((t - offset)/h): reproducible for a given seed (setting 'seed' or "
           "lb_sim_options.seed), independent between elements and blocks, and resumed runs draw "
           "the same numbers. The MIL-F-8785C Dryden filters are scaled for another spectrum "
           "convention: driven by this block at q = 1 they give sigma^2/pi (use q = pi).",
    .n_inputs = 0,
    .outputs = white_noise_out,
    .n_outputs = 1,
    .params = white_noise_params,
    .n_params = N_PARAMS,
    .setup = white_noise_setup,
    .output = white_noise_output,
    .extension = white_noise_extension,
};
