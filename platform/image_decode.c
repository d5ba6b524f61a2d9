/* alvis platform: still-image decode through libav (libavcodec + libswscale) into linear float
 * RGB. The codec is guessed from the magic bytes (the file extension as a fallback), the whole
 * file is one packet, and the decoded frame is unpacked exactly (8/16-bit RGB, gray, palette)
 * or converted by libswscale to RGB48 for anything else (YUV JPEG, ...). Alpha is ignored. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libavcodec/avcodec.h>
#include <libavutil/imgutils.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>

#include "alvis_io.h"

#define ALVIS__IMAGE_MAX_DIM 16384
#define ALVIS__IMAGE_MAX_BYTES ((size_t)1 << 30) /* a compressed still image over 1 GiB: no */

static alvis_status alvis__ierr(char *err, size_t errlen, alvis_status st, const char *what,
                                const char *fmt, ...) {
    if (err && errlen) {
        va_list ap;
        int n = snprintf(err, errlen, "%s: ", what ? what : "(image)");
        if (n >= 0 && (size_t)n < errlen) {
            va_start(ap, fmt);
            vsnprintf(err + n, errlen - (size_t)n, fmt, ap);
            va_end(ap);
        }
    }
    return st;
}

/* Codec from the first bytes; AV_CODEC_ID_NONE when nothing matches. */
static enum AVCodecID alvis__guess_codec(const unsigned char *p, size_t n, const char *name) {
    if (n >= 8 && !memcmp(p, "\x89PNG\r\n\x1a\n", 8)) return AV_CODEC_ID_PNG;
    if (n >= 3 && p[0] == 0xFF && p[1] == 0xD8 && p[2] == 0xFF) return AV_CODEC_ID_MJPEG;
    if (n >= 2 && p[0] == 'B' && p[1] == 'M') return AV_CODEC_ID_BMP;
    if (n >= 6 && (!memcmp(p, "GIF87a", 6) || !memcmp(p, "GIF89a", 6))) return AV_CODEC_ID_GIF;
    if (n >= 4 && (!memcmp(p, "II*\0", 4) || !memcmp(p, "MM\0*", 4))) return AV_CODEC_ID_TIFF;
    if (n >= 12 && !memcmp(p, "RIFF", 4) && !memcmp(p + 8, "WEBP", 4)) return AV_CODEC_ID_WEBP;
    if (n >= 4 && !memcmp(p, "qoif", 4)) return AV_CODEC_ID_QOI;
    if (n >= 2 && p[0] == 'P' && (p[1] == '5' || p[1] == '6')) return AV_CODEC_ID_PPM;
    if (n >= 2 && p[0] == 'P' && (p[1] == 'F' || p[1] == 'f')) return AV_CODEC_ID_PFM;
    if (name) {
        const char *dot = strrchr(name, '.');
        if (dot && (!strcmp(dot, ".tga") || !strcmp(dot, ".TGA"))) return AV_CODEC_ID_TARGA;
    }
    return AV_CODEC_ID_NONE;
}

/* The exact sRGB EOTF (IEC 61966-2-1) on a value in [0,1]. */
static float alvis__srgb_to_linear(double c) {
    return (float)(c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4));
}

/* Lookup tables so each texel is one read: 256 entries for 8-bit, 65536 for 16-bit. */
static void alvis__make_lut(float *lut, int n, int srgb) {
    int i;
    for (i = 0; i < n; i++) {
        double c = (double)i / (double)(n - 1);
        lut[i] = srgb ? alvis__srgb_to_linear(c) : (float)c;
    }
}

static unsigned alvis__be16(const uint8_t *p) { return ((unsigned)p[0] << 8) | p[1]; }

/* Unpacks the frame into dest (w*h*3 floats). Returns 0 when the format needs libswscale. */
static int alvis__unpack_direct(const AVFrame *f, const float *lut8, const float *lut16,
                                float *dest) {
    int w = f->width, h = f->height, x, y;
    enum AVPixelFormat fmt = (enum AVPixelFormat)f->format;
    for (y = 0; y < h; y++) {
        const uint8_t *row = f->data[0] + (ptrdiff_t)y * f->linesize[0];
        float *o = dest + (size_t)y * (size_t)w * 3;
        for (x = 0; x < w; x++, o += 3) {
            switch (fmt) {
            case AV_PIX_FMT_RGB24:
                o[0] = lut8[row[3 * x]]; o[1] = lut8[row[3 * x + 1]]; o[2] = lut8[row[3 * x + 2]];
                break;
            case AV_PIX_FMT_RGBA:
                o[0] = lut8[row[4 * x]]; o[1] = lut8[row[4 * x + 1]]; o[2] = lut8[row[4 * x + 2]];
                break;
            case AV_PIX_FMT_BGR24:
                o[0] = lut8[row[3 * x + 2]]; o[1] = lut8[row[3 * x + 1]]; o[2] = lut8[row[3 * x]];
                break;
            case AV_PIX_FMT_BGRA:
                o[0] = lut8[row[4 * x + 2]]; o[1] = lut8[row[4 * x + 1]]; o[2] = lut8[row[4 * x]];
                break;
            case AV_PIX_FMT_GRAY8:
                o[0] = o[1] = o[2] = lut8[row[x]];
                break;
            case AV_PIX_FMT_YA8:
                o[0] = o[1] = o[2] = lut8[row[2 * x]];
                break;
            case AV_PIX_FMT_PAL8: {
                /* palette entries are native-endian uint32 0xAARRGGBB */
                uint32_t c = ((const uint32_t *)(const void *)f->data[1])[row[x]];
                o[0] = lut8[(c >> 16) & 255]; o[1] = lut8[(c >> 8) & 255]; o[2] = lut8[c & 255];
                break;
            }
            case AV_PIX_FMT_RGB48BE:
                o[0] = lut16[alvis__be16(row + 6 * x)];
                o[1] = lut16[alvis__be16(row + 6 * x + 2)];
                o[2] = lut16[alvis__be16(row + 6 * x + 4)];
                break;
            case AV_PIX_FMT_RGBA64BE:
                o[0] = lut16[alvis__be16(row + 8 * x)];
                o[1] = lut16[alvis__be16(row + 8 * x + 2)];
                o[2] = lut16[alvis__be16(row + 8 * x + 4)];
                break;
            case AV_PIX_FMT_GRAY16BE:
                o[0] = o[1] = o[2] = lut16[alvis__be16(row + 2 * x)];
                break;
            case AV_PIX_FMT_YA16BE:
                o[0] = o[1] = o[2] = lut16[alvis__be16(row + 4 * x)];
                break;
            default:
                return 0;
            }
        }
    }
    return 1;
}

static int alvis__unpack_sws(const AVFrame *f, const float *lut16, float *dest) {
    int w = f->width, h = f->height, x, y, ok = 0;
    uint8_t *buf = NULL;
    uint8_t *dst_data[4] = {NULL, NULL, NULL, NULL};
    int dst_lines[4] = {0, 0, 0, 0};
    struct SwsContext *sws =
        sws_getContext(w, h, (enum AVPixelFormat)f->format, w, h, AV_PIX_FMT_RGB48BE,
                       SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT, NULL, NULL, NULL);
    if (!sws) return 0;
    buf = (uint8_t *)malloc((size_t)w * (size_t)h * 6);
    if (buf) {
        dst_data[0] = buf;
        dst_lines[0] = w * 6;
        if (sws_scale(sws, (const uint8_t *const *)f->data, f->linesize, 0, h, dst_data,
                      dst_lines) == h) {
            for (y = 0; y < h; y++) {
                const uint8_t *row = buf + (size_t)y * (size_t)w * 6;
                float *o = dest + (size_t)y * (size_t)w * 3;
                for (x = 0; x < w * 3; x++) o[x] = lut16[alvis__be16(row + 2 * x)];
            }
            ok = 1;
        }
    }
    free(buf);
    sws_freeContext(sws);
    return ok;
}

alvis_status alvis_image_decode_memory(const void *data, size_t size, const char *what, int srgb,
                                       alvis_image *dest, char *err, size_t errlen) {
    enum AVCodecID id;
    const AVCodec *codec;
    AVCodecContext *ctx = NULL;
    AVPacket *pkt = NULL;
    AVFrame *frame = NULL;
    float *rgb = NULL, *lut8 = NULL, *lut16 = NULL;
    alvis_status st = ALVIS_OK;
    int r;

    if (err && errlen) err[0] = 0;
    if (!dest) return alvis__ierr(err, errlen, ALVIS_E_ARGUMENT, what, "no destination image");
    memset(dest, 0, sizeof *dest);
    if (!data || size == 0) return alvis__ierr(err, errlen, ALVIS_E_PARSE, what, "empty image");
    if (size > ALVIS__IMAGE_MAX_BYTES || size > (size_t)INT32_MAX - AV_INPUT_BUFFER_PADDING_SIZE)
        return alvis__ierr(err, errlen, ALVIS_E_LIMIT, what, "image file too large");
    id = alvis__guess_codec((const unsigned char *)data, size, what);
    if (id == AV_CODEC_ID_NONE)
        return alvis__ierr(err, errlen, ALVIS_E_UNSUPPORTED, what, "not a recognised image format");
    codec = avcodec_find_decoder(id);
    if (!codec)
        return alvis__ierr(err, errlen, ALVIS_E_UNSUPPORTED, what, "libav has no decoder for %s",
                           avcodec_get_name(id));

    ctx = avcodec_alloc_context3(codec);
    pkt = av_packet_alloc();
    frame = av_frame_alloc();
    if (!ctx || !pkt || !frame) {
        st = alvis__ierr(err, errlen, ALVIS_E_NO_MEMORY, what, "out of memory");
        goto done;
    }
    ctx->max_pixels = (int64_t)ALVIS__IMAGE_MAX_DIM * ALVIS__IMAGE_MAX_DIM;
    ctx->err_recognition = AV_EF_CRCCHECK | AV_EF_BITSTREAM | AV_EF_EXPLODE;
    ctx->thread_count = 1;
    if (avcodec_open2(ctx, codec, NULL) < 0) {
        st = alvis__ierr(err, errlen, ALVIS_E_UNSUPPORTED, what, "cannot open the %s decoder",
                         codec->name);
        goto done;
    }
    if (av_new_packet(pkt, (int)size) < 0) {
        st = alvis__ierr(err, errlen, ALVIS_E_NO_MEMORY, what, "out of memory");
        goto done;
    }
    memcpy(pkt->data, data, size);
    pkt->flags |= AV_PKT_FLAG_KEY;
    r = avcodec_send_packet(ctx, pkt);
    if (r >= 0) r = avcodec_send_packet(ctx, NULL);
    if (r >= 0 || r == AVERROR_EOF) r = avcodec_receive_frame(ctx, frame);
    if (r < 0) {
        char msg[AV_ERROR_MAX_STRING_SIZE];
        av_strerror(r, msg, sizeof msg);
        st = alvis__ierr(err, errlen, ALVIS_E_PARSE, what, "cannot decode %s image (%s)",
                         codec->name, msg);
        goto done;
    }
    if (frame->decode_error_flags || (frame->flags & AV_FRAME_FLAG_CORRUPT)) {
        st = alvis__ierr(err, errlen, ALVIS_E_PARSE, what, "corrupt %s image data", codec->name);
        goto done;
    }
    if (frame->width <= 0 || frame->height <= 0 || frame->width > ALVIS__IMAGE_MAX_DIM ||
        frame->height > ALVIS__IMAGE_MAX_DIM) {
        st = alvis__ierr(err, errlen, ALVIS_E_LIMIT, what, "image size %dx%d outside 1..%d",
                         frame->width, frame->height, ALVIS__IMAGE_MAX_DIM);
        goto done;
    }
    rgb = (float *)malloc((size_t)frame->width * (size_t)frame->height * 3 * sizeof(float));
    lut8 = (float *)malloc(256 * sizeof(float));
    lut16 = (float *)malloc(65536 * sizeof(float));
    if (!rgb || !lut8 || !lut16) {
        st = alvis__ierr(err, errlen, ALVIS_E_NO_MEMORY, what, "out of memory for %dx%d image",
                         frame->width, frame->height);
        goto done;
    }
    alvis__make_lut(lut8, 256, srgb);
    alvis__make_lut(lut16, 65536, srgb);
    if (!alvis__unpack_direct(frame, lut8, lut16, rgb) && !alvis__unpack_sws(frame, lut16, rgb)) {
        const char *pn = av_get_pix_fmt_name((enum AVPixelFormat)frame->format);
        st = alvis__ierr(err, errlen, ALVIS_E_UNSUPPORTED, what, "cannot convert pixel format %s",
                         pn ? pn : "?");
        goto done;
    }
    dest->width = frame->width;
    dest->height = frame->height;
    dest->rgb = rgb;
    rgb = NULL;
done:
    free(rgb);
    free(lut8);
    free(lut16);
    av_frame_free(&frame);
    av_packet_free(&pkt);
    avcodec_free_context(&ctx);
    return st;
}

alvis_status alvis_image_load(const char *path, int srgb, alvis_image *dest, char *err,
                              size_t errlen) {
    FILE *f;
    long n;
    unsigned char *buf;
    alvis_status st;
    if (err && errlen) err[0] = 0;
    if (!dest) return alvis__ierr(err, errlen, ALVIS_E_ARGUMENT, path, "no destination image");
    memset(dest, 0, sizeof *dest);
    if (!path) return alvis__ierr(err, errlen, ALVIS_E_ARGUMENT, "(null)", "no path");
    f = fopen(path, "rb");
    if (!f) return alvis__ierr(err, errlen, ALVIS_E_IO, path, "cannot open (%s)", strerror(errno));
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return alvis__ierr(err, errlen, ALVIS_E_IO, path, "cannot read (not a regular file?)");
    }
    if ((size_t)n > ALVIS__IMAGE_MAX_BYTES) {
        fclose(f);
        return alvis__ierr(err, errlen, ALVIS_E_LIMIT, path, "image file too large");
    }
    buf = (unsigned char *)malloc(n > 0 ? (size_t)n : 1);
    if (!buf) {
        fclose(f);
        return alvis__ierr(err, errlen, ALVIS_E_NO_MEMORY, path, "out of memory");
    }
    if (n > 0 && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        fclose(f);
        return alvis__ierr(err, errlen, ALVIS_E_IO, path, "read error");
    }
    fclose(f);
    st = alvis_image_decode_memory(buf, (size_t)n, path, srgb, dest, err, errlen);
    free(buf);
    return st;
}

void alvis_image_free(alvis_image *img) {
    if (!img) return;
    free(img->rgb);
    memset(img, 0, sizeof *img);
}
