/* alvis platform: video and PNG-sequence output through libavcodec/libavformat/libswscale
 * (see alvis_video.h). Linear float RGB -> sRGB 8-bit -> yuv420p BT.709 limited range.
 * Whole-or-nothing output: a video goes to a temporary file in the destination folder (same
 * extension, so the muxer is guessed the same way) and is renamed by close; the frames of a
 * PNG or PFM sequence are written to a hidden staging folder next to the first frame and
 * renamed into place by close. Abort (and the signal-safe abort) delete only what the writer
 * created: the frames of an earlier run at the same paths stay as they were. */
#define _DEFAULT_SOURCE /* mkstemps */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>

#include "alvis_av.h"
#include "alvis_io.h"
#include "alvis_video.h"

#define ALVIS__PATH_MAX 4096

struct alvis_video_writer {
    char path[ALVIS__PATH_MAX];
    char tmp[ALVIS__PATH_MAX]; /* video: the temporary file, "" once renamed or removed */
    int seq;                   /* 1: image sequence, path is the pattern */
    int pfm;                   /* sequence of PFM (linear float) rather than PNG frames */
    char stage[ALVIS__PATH_MAX]; /* sequence: the staging folder, "" once removed */
    int width, height;
    double fps;
    int64_t frames;
    int first_index;
    int matrix; /* SWS_CS_* of the RGB -> YUV conversion */

    AVFormatContext *oc;
    AVCodecContext *enc;
    AVStream *st;
    AVFrame *frame; /* yuv420p (video) or rgb24 (sequence) */
    AVPacket *pkt;
    struct SwsContext *sws;
    uint8_t *rgb8;
    uint8_t lut[65537]; /* linear in 1/65536 steps -> sRGB code */
};

static void alvis__werr(char *err, size_t errlen, const char *path, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    alvis__av_errf(err, errlen, path, fmt, ap);
    va_end(ap);
}

static const char *alvis__weav(int e, char *buf, size_t n) { return alvis__av_strerror(e, buf, n); }

/* ---- image-sequence patterns ---- */

/* Parses pattern: returns 1 and the conversion's zero-pad width (0 for %d) and the byte span
 * [*at, *end) of the conversion if there is exactly one, else 0. */
static int alvis__pattern(const char *p, int *width, size_t *at, size_t *end) {
    int n = 0;
    for (size_t i = 0; p[i]; i++) {
        if (p[i] != '%') continue;
        if (p[i + 1] == '%') {
            i++;
            continue;
        }
        size_t j = i + 1;
        int wdt = 0;
        if (p[j] == '0') {
            j++;
            if (p[j] < '1' || p[j] > '9') return 0;
            while (p[j] >= '0' && p[j] <= '9') {
                wdt = wdt * 10 + (p[j] - '0');
                if (wdt > 16) return 0;
                j++;
            }
        }
        if (p[j] != 'd') return 0; /* %Nd, %x, %s, a trailing %: not accepted */
        if (++n > 1) return 0;
        *width = wdt;
        *at = i;
        *end = j + 1;
        i = j;
    }
    return n == 1;
}

int alvis_frame_pattern_valid(const char *path) {
    int w;
    size_t a, e;
    return path && alvis__pattern(path, &w, &a, &e);
}

alvis_status alvis_frame_path(const char *pattern, int64_t index, char *dest, size_t cap) {
    int width;
    size_t at, end;
    if (dest && cap) dest[0] = 0;
    if (!pattern || !dest || index < 0 || !alvis__pattern(pattern, &width, &at, &end))
        return ALVIS_E_ARGUMENT;
    char num[40];
    snprintf(num, sizeof num, "%0*lld", width, (long long)index);
    size_t o = 0;
    for (size_t i = 0; pattern[i]; i++) {
        const char *piece;
        size_t len;
        if (i == at) {
            piece = num;
            len = strlen(num);
            i = end - 1;
        } else if (pattern[i] == '%') { /* "%%" */
            piece = "%";
            len = 1;
            i++;
        } else {
            piece = pattern + i;
            len = 1;
        }
        if (o + len + 1 > cap) {
            dest[0] = 0;
            return ALVIS_E_CAPACITY;
        }
        memcpy(dest + o, piece, len);
        o += len;
    }
    dest[o] = 0;
    return ALVIS_OK;
}

/* ---- helpers ---- */

/* Splits path into folder ("." if none) and file name. */
static void alvis__split(const char *path, char *dir, size_t dcap, const char **base) {
    const char *slash = strrchr(path, '/');
    if (!slash) {
        snprintf(dir, dcap, ".");
        *base = path;
    } else {
        size_t n = (size_t)(slash - path);
        if (n == 0) n = 1; /* "/file" */
        if (n >= dcap) n = dcap - 1;
        memcpy(dir, path, n);
        dir[n] = 0;
        *base = slash + 1;
    }
}

/* Creates an empty unique temporary file "DIR/.BASE.partXXXXXX.EXT" next to path. */
static alvis_status alvis__make_tmp(const char *path, char *tmp, size_t cap, char *err,
                                    size_t errlen) {
    char dir[ALVIS__PATH_MAX];
    const char *base;
    alvis__split(path, dir, sizeof dir, &base);
    const char *dot = strrchr(base, '.');
    const char *ext = dot ? dot : "";
    int stem = (int)(dot ? (size_t)(dot - base) : strlen(base));
    int n = snprintf(tmp, cap, "%s/.%.*s.partXXXXXX%s", dir, stem, base, ext);
    if (n < 0 || (size_t)n >= cap) {
        alvis__werr(err, errlen, path, "path too long");
        return ALVIS_E_ARGUMENT;
    }
    int fd = mkstemps(tmp, (int)strlen(ext));
    if (fd < 0) {
        alvis__werr(err, errlen, path, "cannot create a file in %s: %s", dir, strerror(errno));
        tmp[0] = 0;
        return ALVIS_E_IO;
    }
    /* mkstemps makes it 0600; give the final file the permissions a plain create would */
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
    close(fd);
    return ALVIS_OK;
}

/* Appends the decimal v to dest at *o (async-signal-safe: no stdio). */
static void alvis__put_num(char *dest, size_t cap, size_t *o, long long v) {
    char d[24];
    int n = 0;
    if (v < 0) v = 0;
    do {
        d[n++] = (char)('0' + v % 10);
        v /= 10;
    } while (v && n < (int)sizeof d);
    while (n && *o + 1 < cap) dest[(*o)++] = d[--n];
    dest[*o] = 0;
}

static void alvis__put_str(char *dest, size_t cap, size_t *o, const char *s) {
    while (*s && *o + 1 < cap) dest[(*o)++] = *s++;
    dest[*o] = 0;
}

/* The staged file of sequence frame i: "STAGE/i.png" (tmp_pid > 0: the PFM writer's
 * "STAGE/i.pfm.tmpPID"). Async-signal-safe. */
static void alvis__staged(const alvis_video_writer *w, int64_t i, long tmp_pid, char *dest, size_t cap) {
    size_t o = 0;
    dest[0] = 0;
    alvis__put_str(dest, cap, &o, w->stage);
    alvis__put_str(dest, cap, &o, "/");
    alvis__put_num(dest, cap, &o, (long long)i);
    alvis__put_str(dest, cap, &o, w->pfm ? ".pfm" : ".png");
    if (tmp_pid > 0) {
        alvis__put_str(dest, cap, &o, ".tmp");
        alvis__put_num(dest, cap, &o, tmp_pid);
    }
}

/* Removes the staged frames 0..frames (the last one may be partial) and the staging folder.
 * Async-signal-safe (unlink, rmdir, getpid). */
static void alvis__unstage(alvis_video_writer *w) {
    char name[ALVIS__PATH_MAX];
    if (!w->stage[0]) return;
    for (int64_t i = 0; i <= w->frames; i++) {
        alvis__staged(w, i, 0, name, sizeof name);
        unlink(name);
    }
    alvis__staged(w, w->frames, (long)getpid(), name, sizeof name);
    unlink(name);
    rmdir(w->stage);
}

static void alvis__rgb8(alvis_video_writer *w, const float *rgb) {
    size_t n = (size_t)w->width * (size_t)w->height * 3;
    for (size_t i = 0; i < n; i++) {
        float c = rgb[i];
        int q = c > 0 ? (c < 1 ? (int)(c * 65536.0f + 0.5f) : 65536) : 0; /* NaN -> 0 */
        w->rgb8[i] = w->lut[q];
    }
}

static void alvis__free(alvis_video_writer *w) {
    if (w->enc) avcodec_free_context(&w->enc);
    if (w->oc) {
        if (w->oc->pb && !(w->oc->oformat->flags & AVFMT_NOFILE)) avio_closep(&w->oc->pb);
        avformat_free_context(w->oc);
        w->oc = NULL;
    }
    av_frame_free(&w->frame);
    av_packet_free(&w->pkt);
    sws_freeContext(w->sws);
    free(w->rgb8);
    free(w);
}

static const AVCodec *alvis__pick_codec(const AVOutputFormat *of, const char *name) {
    if (name) return avcodec_find_encoder_by_name(name);
    const char *fmt = of->name;
    static const char *const h264[] = {"libx264", "libopenh264", "mpeg4", NULL};
    static const char *const webm[] = {"libvpx-vp9", "libvpx", NULL};
    static const char *const y4m[] = {"wrapped_avframe", "rawvideo", NULL};
    const char *const *list = NULL;
    if (strstr(fmt, "mp4") || strstr(fmt, "mov") || !strcmp(fmt, "matroska")) list = h264;
    else if (!strcmp(fmt, "webm")) list = webm;
    else if (!strcmp(fmt, "yuv4mpegpipe")) list = y4m;
    if (list) {
        for (int i = 0; list[i]; i++) {
            const AVCodec *c = avcodec_find_encoder_by_name(list[i]);
            if (c) return c;
        }
        return NULL;
    }
    return of->video_codec != AV_CODEC_ID_NONE ? avcodec_find_encoder(of->video_codec) : NULL;
}

/* Sends frame (NULL: flush) and writes every packet the encoder returns. */
static int alvis__encode(alvis_video_writer *w, AVFrame *frame) {
    int r = avcodec_send_frame(w->enc, frame);
    if (r < 0) return r;
    for (;;) {
        r = avcodec_receive_packet(w->enc, w->pkt);
        if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return 0;
        if (r < 0) return r;
        av_packet_rescale_ts(w->pkt, w->enc->time_base, w->st->time_base);
        w->pkt->stream_index = w->st->index;
        r = av_interleaved_write_frame(w->oc, w->pkt);
        if (r < 0) return r;
    }
}

/* ---- open / write / close ---- */

static alvis_status alvis__open_seq(alvis_video_writer *w, char *err, size_t errlen) {
    const char *dot = strrchr(w->path, '.');
    if (!dot || (strcmp(dot, ".png") && strcmp(dot, ".pfm"))) {
        alvis__werr(err, errlen, w->path, "image sequences are written as .png or .pfm");
        return ALVIS_E_UNSUPPORTED;
    }
    w->pfm = !strcmp(dot, ".pfm");
    char dir[ALVIS__PATH_MAX], first[ALVIS__PATH_MAX];
    const char *base;
    if (alvis_frame_path(w->path, w->first_index, first, sizeof first) != ALVIS_OK) {
        alvis__werr(err, errlen, w->path, "frame path too long");
        return ALVIS_E_ARGUMENT;
    }
    alvis__split(first, dir, sizeof dir, &base);
    if (access(dir, W_OK) != 0) {
        alvis__werr(err, errlen, w->path, "cannot write to folder %s: %s", dir, strerror(errno));
        return ALVIS_E_IO;
    }
    int n = snprintf(w->stage, sizeof w->stage, "%s/.alvis-seq.partXXXXXX", dir);
    if (n < 0 || (size_t)n >= sizeof w->stage - 64 || !mkdtemp(w->stage)) {
        alvis__werr(err, errlen, w->path, "cannot create a staging folder in %s: %s", dir,
                    n < 0 || (size_t)n >= sizeof w->stage - 64 ? "path too long" : strerror(errno));
        w->stage[0] = 0;
        return ALVIS_E_IO;
    }
    if (w->pfm) return ALVIS_OK;
    const AVCodec *c = avcodec_find_encoder(AV_CODEC_ID_PNG);
    if (!c || !(w->enc = avcodec_alloc_context3(c))) {
        alvis__werr(err, errlen, w->path, "no PNG encoder in libavcodec");
        return ALVIS_E_UNSUPPORTED;
    }
    w->enc->width = w->width;
    w->enc->height = w->height;
    w->enc->pix_fmt = AV_PIX_FMT_RGB24;
    w->enc->time_base = av_inv_q(av_d2q(w->fps, 1 << 20));
    w->enc->color_trc = AVCOL_TRC_IEC61966_2_1; /* writes the sRGB chunk */
    w->enc->color_primaries = AVCOL_PRI_BT709;
    int r = avcodec_open2(w->enc, c, NULL);
    if (r < 0) {
        char eb[128];
        alvis__werr(err, errlen, w->path, "cannot open the PNG encoder: %s", alvis__weav(r, eb, sizeof eb));
        return ALVIS_E_UNSUPPORTED;
    }
    return ALVIS_OK;
}

static alvis_status alvis__open_video(alvis_video_writer *w, const alvis_video_writer_desc *d,
                                      char *err, size_t errlen) {
    char eb[128];
    const AVOutputFormat *of = av_guess_format(NULL, w->path, NULL);
    if (!of || (of->flags & AVFMT_NOFILE) || of->video_codec == AV_CODEC_ID_NONE) {
        alvis__werr(err, errlen, w->path, "unknown video extension (use .mp4, .mkv, .webm, .y4m, "
                                           "or a %%04d.png pattern for images)");
        return ALVIS_E_UNSUPPORTED;
    }
    if (!strcmp(of->name, "image2")) {
        alvis__werr(err, errlen, w->path, "an image file is not a video: use a pattern like frames/%%04d.png");
        return ALVIS_E_UNSUPPORTED;
    }
    const AVCodec *c = alvis__pick_codec(of, d->codec);
    if (!c) {
        alvis__werr(err, errlen, w->path, "no video encoder %s%sfor this container",
                    d->codec ? d->codec : "", d->codec ? " " : "");
        return ALVIS_E_UNSUPPORTED;
    }
    if ((w->width & 1) || (w->height & 1)) {
        alvis__werr(err, errlen, w->path, "%dx%d: 4:2:0 video needs an even width and height",
                    w->width, w->height);
        return ALVIS_E_ARGUMENT;
    }
    alvis_status st = alvis__make_tmp(w->path, w->tmp, sizeof w->tmp, err, errlen);
    if (st != ALVIS_OK) return st;
    int r = avformat_alloc_output_context2(&w->oc, of, NULL, w->tmp);
    if (r < 0 || !w->oc || !(w->st = avformat_new_stream(w->oc, NULL)) ||
        !(w->enc = avcodec_alloc_context3(c))) {
        alvis__werr(err, errlen, w->path, "out of memory");
        return ALVIS_E_NO_MEMORY;
    }
    AVCodecContext *e = w->enc;
    e->width = w->width;
    e->height = w->height;
    e->pix_fmt = AV_PIX_FMT_YUV420P;
    e->framerate = av_d2q(w->fps, 1 << 20);
    e->time_base = av_inv_q(e->framerate);
    e->gop_size = d->gop > 0 ? d->gop : (int)ceil(2.0 * w->fps);
    /* y4m has no field for the matrix: there, use the one readers (alvis, mpv, VLC) assume for
     * untagged video of this height, so the round trip stays exact */
    w->matrix = SWS_CS_ITU709;
    if (!strcmp(of->name, "yuv4mpegpipe") && w->height < 720) w->matrix = SWS_CS_ITU601;
    e->colorspace = w->matrix == SWS_CS_ITU709 ? AVCOL_SPC_BT709 : AVCOL_SPC_SMPTE170M;
    e->color_primaries = AVCOL_PRI_BT709;
    e->color_trc = AVCOL_TRC_IEC61966_2_1;
    e->color_range = AVCOL_RANGE_MPEG;
    e->sample_aspect_ratio = (AVRational){1, 1};
    e->thread_count = 2;
    if (w->oc->oformat->flags & AVFMT_GLOBALHEADER) e->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    if (!strcmp(c->name, "libx264")) {
        av_opt_set(e->priv_data, "preset", "fast", 0);
        av_opt_set_int(e->priv_data, "crf", d->crf > 0 ? d->crf : 18, 0);
    } else if (!strncmp(c->name, "libvpx", 6)) {
        e->bit_rate = 0;
        av_opt_set_int(e->priv_data, "crf", d->crf > 0 ? d->crf : 24, 0);
        av_opt_set(e->priv_data, "deadline", "realtime", 0);
        av_opt_set_int(e->priv_data, "cpu-used", 8, 0);
    } else if (c->id != AV_CODEC_ID_RAWVIDEO && c->id != AV_CODEC_ID_WRAPPED_AVFRAME) {
        e->bit_rate = d->bit_rate > 0 ? d->bit_rate
                                      : (int64_t)(0.15 * w->width * w->height * w->fps) + 100000;
    }
    r = avcodec_open2(e, c, NULL);
    if (r < 0) {
        alvis__werr(err, errlen, w->path, "cannot open the %s encoder: %s", c->name, alvis__weav(r, eb, sizeof eb));
        return ALVIS_E_UNSUPPORTED;
    }
    avcodec_parameters_from_context(w->st->codecpar, e);
    w->st->time_base = e->time_base;
    w->st->avg_frame_rate = e->framerate;
    w->st->sample_aspect_ratio = e->sample_aspect_ratio;
    r = avio_open(&w->oc->pb, w->tmp, AVIO_FLAG_WRITE);
    if (r >= 0) r = avformat_write_header(w->oc, NULL);
    if (r < 0) {
        alvis__werr(err, errlen, w->path, "cannot start the %s file: %s", of->name, alvis__weav(r, eb, sizeof eb));
        return ALVIS_E_IO;
    }
    w->sws = sws_getContext(w->width, w->height, AV_PIX_FMT_RGB24, w->width, w->height,
                            AV_PIX_FMT_YUV420P, SWS_BICUBIC | SWS_ACCURATE_RND, NULL, NULL, NULL);
    if (!w->sws) {
        alvis__werr(err, errlen, w->path, "cannot set up the RGB to YUV conversion");
        return ALVIS_E_UNSUPPORTED;
    }
    /* full-range RGB in, BT.709 limited-range YUV out */
    sws_setColorspaceDetails(w->sws, sws_getCoefficients(w->matrix), 1,
                             sws_getCoefficients(w->matrix), 0, 0, 1 << 16, 1 << 16);
    return ALVIS_OK;
}

alvis_status alvis_video_writer_open(const char *path, int width, int height, double fps,
                                     const alvis_video_writer_desc *desc,
                                     alvis_video_writer **dest, char *err, size_t errlen) {
    static const alvis_video_writer_desc zero;
    const alvis_video_writer_desc *d = desc ? desc : &zero;
    if (err && errlen) err[0] = 0;
    if (!dest || !path || !*path) {
        alvis__werr(err, errlen, path, "invalid argument");
        return ALVIS_E_ARGUMENT;
    }
    *dest = NULL;
    if (width < 1 || height < 1 || width > 16384 || height > 16384 || !(fps > 0) || !isfinite(fps) ||
        fps > 1000) {
        alvis__werr(err, errlen, path, "invalid size %dx%d or frame rate %g", width, height, fps);
        return ALVIS_E_ARGUMENT;
    }
    if (strlen(path) >= ALVIS__PATH_MAX - 32) {
        alvis__werr(err, errlen, path, "path too long");
        return ALVIS_E_ARGUMENT;
    }
    if (strchr(path, '%') && !alvis_frame_pattern_valid(path)) {
        alvis__werr(err, errlen, path, "bad image-sequence pattern (exactly one %%d or %%0Nd; %%%% for a literal %%)");
        return ALVIS_E_ARGUMENT;
    }
    av_log_set_level(AV_LOG_FATAL);
    alvis_video_writer *w = calloc(1, sizeof *w);
    if (!w) {
        alvis__werr(err, errlen, path, "out of memory");
        return ALVIS_E_NO_MEMORY;
    }
    snprintf(w->path, sizeof w->path, "%s", path);
    w->width = width;
    w->height = height;
    w->fps = fps;
    w->first_index = d->first_index > 0 ? d->first_index : 0;
    w->seq = alvis_frame_pattern_valid(path);
    for (int i = 0; i <= 65536; i++) {
        double c = i / 65536.0;
        double s = c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
        w->lut[i] = (uint8_t)floor(s * 255.0 + 0.5);
    }
    w->rgb8 = malloc((size_t)width * (size_t)height * 3);
    w->frame = av_frame_alloc();
    w->pkt = av_packet_alloc();
    if (!w->rgb8 || !w->frame || !w->pkt) {
        alvis__free(w);
        alvis__werr(err, errlen, path, "out of memory");
        return ALVIS_E_NO_MEMORY;
    }
    alvis_status st = w->seq ? alvis__open_seq(w, err, errlen) : alvis__open_video(w, d, err, errlen);
    if (st == ALVIS_OK && !w->seq) {
        w->frame->format = AV_PIX_FMT_YUV420P;
        w->frame->width = width;
        w->frame->height = height;
        if (av_frame_get_buffer(w->frame, 0) < 0) {
            alvis__werr(err, errlen, path, "out of memory");
            st = ALVIS_E_NO_MEMORY;
        }
    }
    if (st != ALVIS_OK) {
        alvis_video_writer_abort(w);
        return st;
    }
    *dest = w;
    return ALVIS_OK;
}

static alvis_status alvis__write_png(alvis_video_writer *w, char *err, size_t errlen) {
    char eb[128], name[ALVIS__PATH_MAX], tmp[ALVIS__PATH_MAX];
    if (alvis_frame_path(w->path, w->first_index + w->frames, name, sizeof name) != ALVIS_OK) {
        alvis__werr(err, errlen, w->path, "frame path too long");
        return ALVIS_E_ARGUMENT;
    }
    alvis__staged(w, w->frames, 0, tmp, sizeof tmp);
    AVFrame *f = w->frame;
    av_frame_unref(f);
    f->format = AV_PIX_FMT_RGB24;
    f->width = w->width;
    f->height = w->height;
    f->data[0] = w->rgb8;
    f->linesize[0] = w->width * 3;
    f->pts = w->frames;
    int r = avcodec_send_frame(w->enc, f);
    if (r >= 0) r = avcodec_receive_packet(w->enc, w->pkt);
    memset(f->data, 0, sizeof f->data);
    if (r < 0) {
        alvis__werr(err, errlen, name, "PNG encode failed: %s", alvis__weav(r, eb, sizeof eb));
        return ALVIS_E_IO;
    }
    FILE *fp = fopen(tmp, "wb");
    int ok = fp && fwrite(w->pkt->data, 1, (size_t)w->pkt->size, fp) == (size_t)w->pkt->size;
    if (fp && fclose(fp) != 0) ok = 0;
    av_packet_unref(w->pkt);
    if (!ok) {
        alvis__werr(err, errlen, name, "cannot write: %s", strerror(errno));
        remove(tmp);
        return ALVIS_E_IO;
    }
    return ALVIS_OK;
}

alvis_status alvis_video_writer_write(alvis_video_writer *w, const float *rgb, char *err,
                                      size_t errlen) {
    if (err && errlen) err[0] = 0;
    if (!w || !rgb) {
        alvis__werr(err, errlen, w ? w->path : NULL, "invalid argument");
        return ALVIS_E_ARGUMENT;
    }
    if (w->seq && w->pfm) {
        char name[ALVIS__PATH_MAX];
        alvis__staged(w, w->frames, 0, name, sizeof name);
        alvis_status st = alvis_pfm_write(name, rgb, w->width, w->height, err, errlen);
        if (st == ALVIS_OK) w->frames++;
        return st;
    }
    alvis__rgb8(w, rgb);
    if (w->seq) {
        alvis_status st = alvis__write_png(w, err, errlen);
        if (st == ALVIS_OK) w->frames++;
        return st;
    }
    int r = av_frame_make_writable(w->frame);
    if (r >= 0) {
        const uint8_t *src[4] = {w->rgb8, NULL, NULL, NULL};
        int sstride[4] = {w->width * 3, 0, 0, 0};
        sws_scale(w->sws, src, sstride, 0, w->height, w->frame->data, w->frame->linesize);
        w->frame->pts = w->frames;
        w->frame->color_range = AVCOL_RANGE_MPEG;
        w->frame->colorspace = w->enc->colorspace;
        w->frame->color_primaries = AVCOL_PRI_BT709;
        w->frame->color_trc = AVCOL_TRC_IEC61966_2_1;
        r = alvis__encode(w, w->frame);
    }
    if (r < 0) {
        char eb[128];
        alvis__werr(err, errlen, w->path, "frame %lld: encode failed: %s", (long long)w->frames,
                    alvis__weav(r, eb, sizeof eb));
        return ALVIS_E_IO;
    }
    w->frames++;
    return ALVIS_OK;
}

int64_t alvis_video_writer_frames(const alvis_video_writer *w) { return w ? w->frames : 0; }

alvis_status alvis_video_writer_close(alvis_video_writer *w, char *err, size_t errlen) {
    if (err && errlen) err[0] = 0;
    if (!w) return ALVIS_E_ARGUMENT;
    if (w->seq) {
        alvis_status st = ALVIS_OK;
        if (w->frames == 0) {
            alvis__werr(err, errlen, w->path, "no frames written");
            st = ALVIS_E_ARGUMENT;
        }
        char from[ALVIS__PATH_MAX], to[ALVIS__PATH_MAX];
        int64_t i = 0;
        for (; st == ALVIS_OK && i < w->frames; i++) {
            alvis__staged(w, i, 0, from, sizeof from);
            if (alvis_frame_path(w->path, w->first_index + i, to, sizeof to) != ALVIS_OK ||
                rename(from, to) != 0) {
                alvis__werr(err, errlen, to, "cannot put the frame in place: %s", strerror(errno));
                st = ALVIS_E_IO;
            }
        }
        alvis__unstage(w); /* what was not put in place */
        alvis__free(w);
        return st;
    }
    if (w->frames == 0) {
        alvis__werr(err, errlen, w->path, "no frames written: no file created");
        alvis_video_writer_abort(w);
        return ALVIS_E_ARGUMENT;
    }
    char eb[128];
    int r = alvis__encode(w, NULL);
    if (r >= 0) r = av_write_trailer(w->oc);
    if (r >= 0 && w->oc->pb) {
        avio_flush(w->oc->pb);
        if (w->oc->pb->error < 0) r = w->oc->pb->error;
        int rc = avio_closep(&w->oc->pb);
        if (r >= 0 && rc < 0) r = rc;
    }
    if (r < 0) {
        alvis__werr(err, errlen, w->path, "cannot finish the video: %s", alvis__weav(r, eb, sizeof eb));
        alvis_video_writer_abort(w);
        return ALVIS_E_IO;
    }
    if (rename(w->tmp, w->path) != 0) {
        alvis__werr(err, errlen, w->path, "cannot rename %s: %s", w->tmp, strerror(errno));
        alvis_video_writer_abort(w);
        return ALVIS_E_IO;
    }
    w->tmp[0] = 0;
    alvis__free(w);
    return ALVIS_OK;
}

void alvis_video_writer_abort(alvis_video_writer *w) {
    if (!w) return;
    if (w->oc && w->oc->pb && !(w->oc->oformat->flags & AVFMT_NOFILE)) avio_closep(&w->oc->pb);
    if (w->tmp[0]) remove(w->tmp);
    alvis__unstage(w);
    alvis__free(w);
}

void alvis_video_writer_abort_signal_safe(alvis_video_writer *w) {
    if (!w) return;
    if (w->tmp[0]) unlink(w->tmp);
    alvis__unstage(w);
}

alvis_status alvis_video_encode(const char *path, int width, int height, double fps,
                                int64_t frame_count, const alvis_video_writer_desc *desc,
                                alvis_video_frame_fn gen, void *user, char *err, size_t errlen) {
    if (!gen || frame_count < 1 || width < 1 || height < 1) {
        alvis__werr(err, errlen, path, "invalid argument");
        return ALVIS_E_ARGUMENT;
    }
    float *rgb = malloc((size_t)width * (size_t)height * 3 * sizeof(float));
    if (!rgb) {
        alvis__werr(err, errlen, path, "out of memory");
        return ALVIS_E_NO_MEMORY;
    }
    alvis_video_writer *w;
    alvis_status st = alvis_video_writer_open(path, width, height, fps, desc, &w, err, errlen);
    for (int64_t k = 0; st == ALVIS_OK && k < frame_count; k++) {
        gen(k, width, height, rgb, user);
        st = alvis_video_writer_write(w, rgb, err, errlen);
        if (st != ALVIS_OK) alvis_video_writer_abort(w);
    }
    if (st == ALVIS_OK) st = alvis_video_writer_close(w, err, errlen);
    free(rgb);
    return st;
}

/* ---- demo content ---- */

static float alvis__frac(double x) { return (float)(x - floor(x)); }

void alvis_video_demo_frame(int64_t k, double fps, int width, int height, float *rgb_dest) {
    if (!rgb_dest || width < 1 || height < 1) return;
    double t = fps > 0 && isfinite(fps) ? (double)k / fps : 0.0;
    float dark = (t >= 3.0 && t < 3.5) ? 0.02f : 1.0f;
    double sweep = 3.0; /* seconds per pass of the band */
    double bw = 0.10;   /* band half width, fraction of the width */
    double cx = alvis__frac(t / sweep) * (1.0 + 4.0 * bw) - 2.0 * bw;
    for (int x = 0; x < width; x++) {
        double u = (x + 0.5) / width;
        /* hue gradient across the frame, turning slowly with time */
        float h = alvis__frac(0.6 * u + t * 0.07) * 6.0f;
        float c[3];
        int sector = (int)h;
        float f = h - (float)sector;
        float sat = 0.75f, val = 1.0f, p = val * (1 - sat), q = val * (1 - sat * f),
              r = val * (1 - sat * (1 - f));
        switch (sector % 6) {
        case 0: c[0] = val; c[1] = r; c[2] = p; break;
        case 1: c[0] = q; c[1] = val; c[2] = p; break;
        case 2: c[0] = p; c[1] = val; c[2] = r; break;
        case 3: c[0] = p; c[1] = q; c[2] = val; break;
        case 4: c[0] = r; c[1] = p; c[2] = val; break;
        default: c[0] = val; c[1] = p; c[2] = q; break;
        }
        double d = (u - cx) / bw;
        float band = d > -1 && d < 1 ? (float)(0.5 + 0.5 * cos(d * 3.14159265358979)) : 0.0f;
        for (int ch = 0; ch < 3; ch++) {
            float lin = 0.18f * c[ch] * c[ch] + band * (ch == 2 ? 0.85f : 1.0f); /* warm white */
            lin *= dark;
            c[ch] = lin > 1 ? 1 : lin;
        }
        for (int y = 0; y < height; y++) {
            /* a slight vertical falloff so the light is not uniform in t either */
            float fy = 1.0f - 0.3f * (float)((y + 0.5) / height);
            float *o = rgb_dest + ((size_t)y * width + x) * 3;
            o[0] = c[0] * fy;
            o[1] = c[1] * fy;
            o[2] = c[2] * fy;
        }
    }
}
