/*
 * The animated PNG container (APNG 1.0, the Mozilla specification, over PNG, ISO/IEC 15948):
 * signature, IHDR, acTL, then per frame fcTL before the frame's data (IDAT for the first frame,
 * fdAT, a sequence number then zlib data, for the others), and IEND. libpng has no APNG support
 * in Debian, so the chunks are laid out here; the compression and the CRC-32 are zlib's
 * (compress2, crc32).
 */
#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <zlib.h>

#include "tools/plot_apng.h"

static void put_be32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

/* One chunk: length, type, data, CRC-32 of type and data. */
static int write_chunk(FILE *f, const char *type, const unsigned char *data, size_t n)
{
    unsigned char head[8], tail[4];
    uLong crc = crc32(0L, Z_NULL, 0);
    put_be32(head, (uint32_t)n);
    memcpy(head + 4, type, 4);
    crc = crc32(crc, head + 4, 4);
    if (n > 0) {
        crc = crc32(crc, data, (uInt)n); /* (Z_NULL would restart the CRC) */
    }
    put_be32(tail, (uint32_t)crc);
    if (fwrite(head, 1, 8, f) != 8 || (n > 0 && fwrite(data, 1, n, f) != n) ||
        fwrite(tail, 1, 4, f) != 4) {
        return -1;
    }
    return 0;
}

/* The image as PNG scanlines: each row is a filter byte (0, none) and its RGB bytes. */
static void scanlines(unsigned char *out, const unsigned char *rgb, int w, int h)
{
    size_t row = (size_t)w * 3;
    for (int y = 0; y < h; y++) {
        out[(size_t)y * (row + 1)] = 0;
        memcpy(out + (size_t)y * (row + 1) + 1, rgb + (size_t)y * row, row);
    }
}

static void put_be16(unsigned char *p, unsigned v)
{
    p[0] = (unsigned char)(v >> 8);
    p[1] = (unsigned char)v;
}

static void fill_ihdr(unsigned char *ihdr, int w, int h)
{
    put_be32(ihdr, (uint32_t)w);
    put_be32(ihdr + 4, (uint32_t)h);
    ihdr[8] = 8;  /* bits per channel */
    ihdr[9] = 2;  /* colour type: RGB */
    ihdr[10] = 0; /* compression: deflate */
    ihdr[11] = 0; /* filter method 0 */
    ihdr[12] = 0; /* no interlace */
}

static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};

struct cli_apng {
    FILE *f;
    int w, h, frames, done;
    unsigned delay_num, delay_den;
    uint32_t seq;       /* the next sequence number, shared by fcTL and fdAT from 0 */
    unsigned char *raw; /* one frame's scanlines */
};

cli_apng *cli_apng_begin(FILE *f, int w, int h, int frames, unsigned delay_num, unsigned delay_den)
{
    unsigned char ihdr[13], actl[8];
    cli_apng *a = calloc(1, sizeof *a);
    if (!a || !(a->raw = malloc(((size_t)w * 3 + 1) * (size_t)h))) {
        free(a);
        errno = ENOMEM;
        return NULL;
    }
    a->f = f;
    a->w = w;
    a->h = h;
    a->frames = frames;
    a->delay_num = delay_num;
    a->delay_den = delay_den;
    fill_ihdr(ihdr, w, h);
    put_be32(actl, (uint32_t)frames);
    put_be32(actl + 4, 0); /* num_plays 0: loop forever */
    if (fwrite(signature, 1, 8, f) != 8 || write_chunk(f, "IHDR", ihdr, 13) != 0 ||
        write_chunk(f, "acTL", actl, 8) != 0) {
        free(a->raw);
        free(a);
        return NULL;
    }
    return a;
}

static int write_fctl(cli_apng *a)
{
    unsigned char fctl[26];
    put_be32(fctl, a->seq++);
    put_be32(fctl + 4, (uint32_t)a->w);
    put_be32(fctl + 8, (uint32_t)a->h);
    put_be32(fctl + 12, 0); /* x offset */
    put_be32(fctl + 16, 0); /* y offset */
    put_be16(fctl + 20, a->delay_num);
    put_be16(fctl + 22, a->delay_den);
    fctl[24] = 0; /* dispose op NONE: every frame is full size anyway */
    fctl[25] = 0; /* blend op SOURCE: the frame replaces the canvas */
    return write_chunk(a->f, "fcTL", fctl, 26);
}

int cli_apng_frame(cli_apng *a, const unsigned char *rgb)
{
    size_t stride = (size_t)a->w * 3 + 1, zn;
    uLongf bound;
    unsigned char *z;
    int rc;
    if (a->done == a->frames) {
        errno = EINVAL;
        return -1;
    }
    scanlines(a->raw, rgb, a->w, a->h);
    bound = compressBound((uLong)(stride * (size_t)a->h));
    z = malloc(bound);
    if (!z || compress2(z, &bound, a->raw, (uLong)(stride * (size_t)a->h), 9) != Z_OK) {
        free(z);
        errno = ENOMEM;
        return -1;
    }
    zn = bound;
    rc = write_fctl(a);
    if (rc == 0 && a->done == 0) {
        rc = write_chunk(a->f, "IDAT", z, zn);
    } else if (rc == 0) {
        unsigned char *fd = malloc(zn + 4); /* fdAT: sequence number, then the zlib stream */
        if (!fd) {
            errno = ENOMEM;
            rc = -1;
        } else {
            put_be32(fd, a->seq++);
            memcpy(fd + 4, z, zn);
            rc = write_chunk(a->f, "fdAT", fd, zn + 4);
            free(fd);
        }
    }
    free(z);
    a->done += rc == 0;
    return rc;
}

int cli_apng_end(cli_apng *a)
{
    int rc = 0;
    if (!a) {
        return 0;
    }
    if (a->done != a->frames) {
        errno = EINVAL;
        rc = -1;
    } else {
        rc = write_chunk(a->f, "IEND", NULL, 0);
    }
    free(a->raw);
    free(a);
    return rc;
}
