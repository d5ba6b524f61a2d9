/* alvis platform: video and still-image decoding through libavformat/libavcodec/libswscale,
 * to linear float RGB fitted to the caller's size (see alvis_video.h).
 *
 * Frame indices are presentation order. At open a second demuxer counts the stream's packets
 * and records their timestamps; sorted, the table maps index -> pts exactly (B-frames and
 * timestamp gaps included), so a seek can land on the preceding keyframe and decode forward to
 * the exact frame. Inputs without timestamps fall back to counting decoded frames from the
 * start. A live source (FIFO, stdin, device, URL) is opened once and never counted or seeked:
 * frames are numbered as they come out of the decoder. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>

#include "alvis_av.h"
#include "alvis_video.h"

#define ALVIS__COUNT_SECONDS 2.0
#define ALVIS__COUNT_MAX (1 << 20)
#define ALVIS__FORWARD_MAX 48 /* decode forward rather than seek for jumps up to this */

struct alvis_video {
    char *path;
    AVFormatContext *fmt;
    AVCodecContext *dec;
    AVStream *st;
    int si;
    AVPacket *pkt;
    AVFrame *frame; /* the decoded frame whose index is cur_index */
    int draining;   /* the decoder was sent the end-of-stream packet */
    int ended;      /* live: the source ended (v->frame is gone) */

    int64_t *pts; /* sorted presentation timestamps of the counted frames */
    int64_t pts_count;
    int have_pts; /* every counted packet had a timestamp and none repeated */
    int64_t dec_next; /* without timestamps: index of the next decoded frame */

    int64_t cur_index;  /* index of v->frame, -1 none */
    int64_t last_index; /* last index returned by alvis_video_read */
    alvis_video_info info;

    struct SwsContext *sws;
    int sws_w, sws_h, sws_fmt, sws_cs, sws_full;
    int deep; /* 1: source components > 8 bits, converted to RGB48; 0: RGB24 */
    uint16_t *rgb48;
    size_t rgb48_cap;
    int rgb48_stride; /* bytes */
    float *lin, *tmp;
    size_t lin_cap, tmp_cap;
    float lut[65536]; /* 16-bit sRGB code -> linear */
};

static void alvis__err(char *err, size_t errlen, const char *path, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    alvis__av_errf(err, errlen, path, fmt, ap);
    va_end(ap);
}

static const char *alvis__averr(int e, char *buf, size_t n) { return alvis__av_strerror(e, buf, n); }

static double alvis__now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int alvis__cmp_i64(const void *a, const void *b) {
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* Counts the video stream's packets with a separate demuxer and records their timestamps. */
static alvis_status alvis__count(alvis_video *v, char *err, size_t errlen) {
    AVFormatContext *f = NULL;
    char eb[128];
    int r = avformat_open_input(&f, v->path, NULL, NULL);
    if (r < 0) {
        alvis__err(err, errlen, v->path, "cannot reopen for counting: %s", alvis__averr(r, eb, sizeof eb));
        return ALVIS_E_IO;
    }
    AVPacket *pkt = av_packet_alloc();
    int64_t cap = 256;
    v->pts = malloc((size_t)cap * sizeof *v->pts);
    if (!pkt || !v->pts) {
        av_packet_free(&pkt);
        avformat_close_input(&f);
        alvis__err(err, errlen, v->path, "out of memory");
        return ALVIS_E_NO_MEMORY;
    }
    v->have_pts = 1;
    int complete = 1;
    double t0 = alvis__now();
    for (;;) {
        r = av_read_frame(f, pkt);
        if (r < 0) break; /* end of file or damage: what was read is what there is */
        if (pkt->stream_index == v->si && !(pkt->flags & AV_PKT_FLAG_DISCARD)) {
            if (v->pts_count == cap) {
                int64_t *n = realloc(v->pts, (size_t)cap * 2 * sizeof *n);
                if (!n) {
                    av_packet_unref(pkt);
                    av_packet_free(&pkt);
                    avformat_close_input(&f);
                    alvis__err(err, errlen, v->path, "out of memory");
                    return ALVIS_E_NO_MEMORY;
                }
                v->pts = n;
                cap *= 2;
            }
            int64_t t = pkt->pts != AV_NOPTS_VALUE ? pkt->pts : pkt->dts;
            if (t == AV_NOPTS_VALUE) v->have_pts = 0;
            v->pts[v->pts_count++] = t;
        }
        av_packet_unref(pkt);
        if (v->pts_count >= ALVIS__COUNT_MAX ||
            ((v->pts_count & 63) == 0 && alvis__now() - t0 > ALVIS__COUNT_SECONDS)) {
            complete = 0;
            break;
        }
    }
    av_packet_free(&pkt);
    avformat_close_input(&f);
    if (v->have_pts) {
        qsort(v->pts, (size_t)v->pts_count, sizeof *v->pts, alvis__cmp_i64);
        for (int64_t i = 1; i < v->pts_count; i++)
            if (v->pts[i] == v->pts[i - 1]) v->have_pts = 0;
    }
    v->info.frame_count = v->pts_count;
    /* a file cut short: the header's duration (matroska and webm write it at the end of a
     * run) announces more frames than the file holds. Durations estimated from the bit rate
     * are not a header's word; one frame and 2% of slack cover rounding. */
    if (complete && v->fmt->duration > 0 && v->info.fps > 0 && v->pts_count > 1 &&
        v->fmt->duration_estimation_method != AVFMT_DURATION_FROM_BITRATE) {
        double want = (double)v->fmt->duration / AV_TIME_BASE * v->info.fps;
        if ((double)v->pts_count + 1.0 < 0.98 * want) {
            alvis__err(err, errlen, v->path, "truncated: holds %lld of the %.0f frames its header announces",
                       (long long)v->pts_count, want);
            return ALVIS_E_PARSE;
        }
    }
    if (!complete && v->fmt->duration > 0 && v->info.fps > 0) {
        int64_t est = (int64_t)floor((double)v->fmt->duration / AV_TIME_BASE * v->info.fps + 0.5);
        if (est > v->info.frame_count) v->info.frame_count = est;
    }
    return ALVIS_OK;
}

alvis_status alvis_video_open(const char *path, alvis_video **dest, char *err, size_t errlen) {
    char eb[128];
    if (err && errlen) err[0] = 0;
    if (!dest || !path) {
        alvis__err(err, errlen, path, "invalid argument");
        return ALVIS_E_ARGUMENT;
    }
    *dest = NULL;
    av_log_set_level(AV_LOG_FATAL); /* errors come back as statuses, not on stderr */
    alvis_video *v = calloc(1, sizeof *v);
    if (!v || !(v->path = malloc(strlen(path) + 1))) {
        free(v);
        alvis__err(err, errlen, path, "out of memory");
        return ALVIS_E_NO_MEMORY;
    }
    strcpy(v->path, path);
    v->cur_index = v->last_index = -1;
    alvis_status st = ALVIS_OK;

    /* regular files are counted and seek; anything else is a live source, read once */
    struct stat sb;
    const char *url = path;
    if (!strcmp(path, "-")) {
        url = "pipe:0";
        v->info.live = 1;
    } else if (stat(path, &sb) == 0) {
        if (S_ISDIR(sb.st_mode)) {
            alvis__err(err, errlen, path, "is a folder, not a video or image");
            st = ALVIS_E_UNSUPPORTED;
            goto fail;
        }
        v->info.live = !S_ISREG(sb.st_mode);
    } else {
        v->info.live = strstr(path, "://") != NULL;
    }
    int r = avformat_open_input(&v->fmt, url, NULL, NULL);
    if (r < 0) {
        if (r == AVERROR(ENOENT)) {
            alvis__err(err, errlen, path, "no such file");
            st = ALVIS_E_NOT_FOUND;
        } else if (r == AVERROR(EACCES) || r == AVERROR(EISDIR)) {
            alvis__err(err, errlen, path, "cannot read: %s", alvis__averr(r, eb, sizeof eb));
            st = ALVIS_E_IO;
        } else {
            alvis__err(err, errlen, path, "not a video or image libav can read: %s",
                       alvis__averr(r, eb, sizeof eb));
            st = ALVIS_E_PARSE;
        }
        goto fail;
    }
    r = avformat_find_stream_info(v->fmt, NULL);
    if (r < 0) {
        alvis__err(err, errlen, path, "cannot read stream info: %s", alvis__averr(r, eb, sizeof eb));
        st = ALVIS_E_PARSE;
        goto fail;
    }
    const AVCodec *codec = NULL;
    r = av_find_best_stream(v->fmt, AVMEDIA_TYPE_VIDEO, -1, -1, &codec, 0);
    if (r == AVERROR_STREAM_NOT_FOUND) {
        alvis__err(err, errlen, path, "no video stream");
        st = ALVIS_E_PARSE;
        goto fail;
    }
    if (r < 0 || !codec) {
        alvis__err(err, errlen, path, "no decoder for its video stream");
        st = ALVIS_E_UNSUPPORTED;
        goto fail;
    }
    v->si = r;
    v->st = v->fmt->streams[r];
    /* cover art attached to an audio file is not a video */
    if (v->st->disposition & AV_DISPOSITION_ATTACHED_PIC) {
        alvis__err(err, errlen, path, "no video stream (only attached cover art)");
        st = ALVIS_E_PARSE;
        goto fail;
    }
    v->dec = avcodec_alloc_context3(codec);
    v->pkt = av_packet_alloc();
    v->frame = av_frame_alloc();
    if (!v->dec || !v->pkt || !v->frame) {
        alvis__err(err, errlen, path, "out of memory");
        st = ALVIS_E_NO_MEMORY;
        goto fail;
    }
    avcodec_parameters_to_context(v->dec, v->st->codecpar);
    v->dec->pkt_timebase = v->st->time_base;
    v->dec->thread_count = 2;
    r = avcodec_open2(v->dec, codec, NULL);
    if (r < 0) {
        alvis__err(err, errlen, path, "cannot open the %s decoder: %s", codec->name,
                   alvis__averr(r, eb, sizeof eb));
        st = ALVIS_E_UNSUPPORTED;
        goto fail;
    }
    const AVCodecParameters *cp = v->st->codecpar;
    v->info.width = cp->width;
    v->info.height = cp->height;
    if (v->info.width < 1 || v->info.height < 1) {
        alvis__err(err, errlen, path, "video stream has no frame size");
        st = ALVIS_E_PARSE;
        goto fail;
    }
    AVRational fr = v->st->avg_frame_rate;
    if (fr.num <= 0 || fr.den <= 0) fr = v->st->r_frame_rate;
    v->info.fps = (fr.num > 0 && fr.den > 0) ? av_q2d(fr) : 1.0;
    AVRational sar = v->st->sample_aspect_ratio.num > 0 ? v->st->sample_aspect_ratio
                                                        : cp->sample_aspect_ratio;
    v->info.pixel_aspect = (sar.num > 0 && sar.den > 0) ? av_q2d(sar) : 1.0;
    v->info.colorspace = (int)cp->color_space;
    v->info.full_range = cp->color_range == AVCOL_RANGE_JPEG ||
                         cp->format == AV_PIX_FMT_YUVJ420P || cp->format == AV_PIX_FMT_YUVJ422P ||
                         cp->format == AV_PIX_FMT_YUVJ444P;
    snprintf(v->info.codec, sizeof v->info.codec, "%s", codec->name);

    if (v->info.live) {
        v->info.frame_count = 0;
        v->info.duration = 0.0;
    } else {
        st = alvis__count(v, err, errlen);
        if (st != ALVIS_OK) goto fail;
        if (v->info.frame_count < 1) {
            alvis__err(err, errlen, path, "video stream has no frames");
            st = ALVIS_E_PARSE;
            goto fail;
        }
        if (v->info.frame_count == 1) v->info.fps = 1.0; /* a still image */
        v->info.duration = (double)v->info.frame_count / v->info.fps;
    }

    for (int i = 0; i < 65536; i++) {
        double c = i / 65535.0;
        v->lut[i] = (float)(c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4));
    }
    *dest = v;
    return ALVIS_OK;
fail:
    alvis_video_close(v);
    return st;
}

void alvis_video_close(alvis_video *v) {
    if (!v) return;
    sws_freeContext(v->sws);
    av_frame_free(&v->frame);
    av_packet_free(&v->pkt);
    avcodec_free_context(&v->dec);
    avformat_close_input(&v->fmt);
    free(v->pts);
    av_free(v->rgb48);
    free(v->lin);
    free(v->tmp);
    free(v->path);
    free(v);
}

void alvis_video_get_info(const alvis_video *v, alvis_video_info *dest) {
    if (!dest) return;
    if (!v) {
        memset(dest, 0, sizeof *dest);
        return;
    }
    *dest = v->info;
}

int64_t alvis_video_last_index(const alvis_video *v) { return v ? v->last_index : -1; }

int64_t alvis_video_source_frame(int64_t k, double out_fps, double src_fps, int64_t frame_count,
                                 int loop) {
    if (k < 0 || frame_count < 1 || !(out_fps > 0) || !(src_fps > 0) || !isfinite(out_fps) ||
        !isfinite(src_fps))
        return -1;
    double f = floor((double)k / out_fps * src_fps + 1e-6);
    if (!(f < 9.0e18)) f = 9.0e18; /* keeps the conversion defined */
    int64_t i = (int64_t)f;
    return loop ? i % frame_count : (i < frame_count ? i : frame_count - 1);
}

/* ---- index <-> timestamp ---- */

static double alvis__frame_ticks(const alvis_video *v) { /* stream ticks per frame */
    double tb = av_q2d(v->st->time_base);
    return tb > 0 ? 1.0 / (v->info.fps * tb) : 1.0;
}

static int64_t alvis__pts_of(const alvis_video *v, int64_t index) {
    if (index < v->pts_count) return v->pts[index];
    return v->pts[v->pts_count - 1] +
           (int64_t)llround((double)(index - v->pts_count + 1) * alvis__frame_ticks(v));
}

static int64_t alvis__index_of(alvis_video *v, const AVFrame *f) {
    if (!v->have_pts) return v->dec_next++;
    int64_t t = f->best_effort_timestamp != AV_NOPTS_VALUE ? f->best_effort_timestamp : f->pts;
    if (t == AV_NOPTS_VALUE) return v->cur_index + 1;
    int64_t last = v->pts[v->pts_count - 1];
    if (t > last) return v->pts_count - 1 + (int64_t)llround((double)(t - last) / alvis__frame_ticks(v));
    /* largest i with pts[i] <= t */
    int64_t lo = 0, hi = v->pts_count - 1;
    if (t < v->pts[0]) return 0;
    while (lo < hi) {
        int64_t mid = lo + (hi - lo + 1) / 2;
        if (v->pts[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
}

/* ---- decoding ---- */

/* Decodes the next frame in presentation order into v->frame: 0, AVERROR_EOF, or an error. */
static int alvis__decode_next(alvis_video *v) {
    for (;;) {
        int r = avcodec_receive_frame(v->dec, v->frame);
        if (r == 0) {
            v->cur_index = alvis__index_of(v, v->frame);
            return 0;
        }
        if (r == AVERROR_EOF) return r;
        if (r != AVERROR(EAGAIN)) return r;
        if (v->draining) return AVERROR_EOF;
        r = av_read_frame(v->fmt, v->pkt);
        if (r < 0) {
            avcodec_send_packet(v->dec, NULL);
            v->draining = 1;
            continue;
        }
        if (v->pkt->stream_index != v->si) {
            av_packet_unref(v->pkt);
            continue;
        }
        r = avcodec_send_packet(v->dec, v->pkt);
        av_packet_unref(v->pkt);
        if (r < 0 && r != AVERROR(EAGAIN) && r != AVERROR_INVALIDDATA) return r;
    }
}

/* Positions the demuxer so the next decoded frames lead up to `index` (from_start: rewind). */
static void alvis__seek(alvis_video *v, int64_t index, int from_start) {
    int r = -1;
    if (!from_start && v->have_pts) {
        int64_t ts = alvis__pts_of(v, index);
        r = av_seek_frame(v->fmt, v->si, ts, AVSEEK_FLAG_BACKWARD);
        if (r < 0) r = avformat_seek_file(v->fmt, v->si, INT64_MIN, ts, ts, 0);
    }
    if (r < 0) {
        int64_t ts0 = v->have_pts ? v->pts[0] : (v->st->start_time != AV_NOPTS_VALUE ? v->st->start_time : 0);
        r = av_seek_frame(v->fmt, v->si, ts0, AVSEEK_FLAG_BACKWARD);
        if (r < 0) r = avformat_seek_file(v->fmt, v->si, INT64_MIN, ts0, ts0, 0);
        if (r < 0) av_seek_frame(v->fmt, -1, 0, AVSEEK_FLAG_BYTE);
        v->dec_next = 0;
    }
    avcodec_flush_buffers(v->dec);
    v->draining = 0;
    v->cur_index = -1;
}

static alvis_status alvis__decode_to(alvis_video *v, int64_t index, char *err, size_t errlen) {
    if (index == v->cur_index) return ALVIS_OK;
    int seek = !(v->cur_index >= 0 && index > v->cur_index &&
                 index - v->cur_index <= ALVIS__FORWARD_MAX);
    if (!v->have_pts && index < v->cur_index) seek = 1;
    if (!v->have_pts && index > v->cur_index && v->cur_index >= 0) seek = 0; /* only forward */
    for (int attempt = 0; attempt < 2; attempt++) {
        if (seek || attempt > 0) alvis__seek(v, index, attempt > 0 || !v->have_pts);
        int r = 0;
        while ((v->cur_index < index || v->cur_index < 0) && (r = alvis__decode_next(v)) == 0) {
        }
        if (v->cur_index == index) return ALVIS_OK;
        if (r < 0 && r != AVERROR_EOF) {
            char eb[128];
            alvis__err(err, errlen, v->path, "frame %lld: decode error: %s", (long long)index,
                       alvis__averr(r, eb, sizeof eb));
            return ALVIS_E_PARSE;
        }
        /* overshot (the seek landed past the frame) or ran out: retry once from the start */
    }
    alvis__err(err, errlen, v->path, "frame %lld of %lld could not be decoded (damaged stream)",
               (long long)index, (long long)v->info.frame_count);
    v->cur_index = -1;
    return ALVIS_E_PARSE;
}

/* A live source: decode forward to `index`, dropping the frames in between. */
static alvis_status alvis__decode_live(alvis_video *v, int64_t index, char *err, size_t errlen) {
    if (v->ended) {
        alvis__err(err, errlen, v->path, "ended after %lld frames", (long long)v->dec_next);
        return ALVIS_E_NOT_FOUND;
    }
    if (index < v->cur_index) {
        alvis__err(err, errlen, v->path, "a live source cannot go back (frame %lld after %lld)",
                   (long long)index, (long long)v->cur_index);
        return ALVIS_E_ARGUMENT;
    }
    while (v->cur_index < index) {
        int r = alvis__decode_next(v);
        if (r == AVERROR_EOF) {
            v->ended = 1;
            v->cur_index = -1;
            alvis__err(err, errlen, v->path, "ended after %lld frames", (long long)v->dec_next);
            return ALVIS_E_NOT_FOUND;
        }
        if (r < 0) {
            char eb[128];
            alvis__err(err, errlen, v->path, "frame %lld: decode error: %s", (long long)v->dec_next,
                       alvis__averr(r, eb, sizeof eb));
            return ALVIS_E_PARSE;
        }
    }
    return ALVIS_OK;
}

/* ---- conversion ---- */

static int alvis__sws_colorspace(int spc, int height) {
    switch (spc) {
    case AVCOL_SPC_BT709: return SWS_CS_ITU709;
    case AVCOL_SPC_FCC: return SWS_CS_FCC;
    case AVCOL_SPC_BT470BG:
    case AVCOL_SPC_SMPTE170M: return SWS_CS_ITU601;
    case AVCOL_SPC_SMPTE240M: return SWS_CS_SMPTE240M;
    case AVCOL_SPC_BT2020_NCL:
    case AVCOL_SPC_BT2020_CL: return SWS_CS_BT2020;
    default: return height >= 720 ? SWS_CS_ITU709 : SWS_CS_ITU601; /* the usual guess */
    }
}

static void *alvis__grow(void *p, size_t *cap, size_t need) {
    if (need <= *cap) return p;
    void *n = realloc(p, need);
    if (n) *cap = need;
    return n;
}

/* The frame as linear float RGB at its own size, into v->lin. */
static alvis_status alvis__to_linear(alvis_video *v, char *err, size_t errlen) {
    const AVFrame *f = v->frame;
    int w = f->width, h = f->height;
    int fmt = f->format;
    int full = f->color_range == AVCOL_RANGE_JPEG;
    switch (fmt) { /* the deprecated J formats mean full range */
    case AV_PIX_FMT_YUVJ420P: fmt = AV_PIX_FMT_YUV420P; full = 1; break;
    case AV_PIX_FMT_YUVJ422P: fmt = AV_PIX_FMT_YUV422P; full = 1; break;
    case AV_PIX_FMT_YUVJ444P: fmt = AV_PIX_FMT_YUV444P; full = 1; break;
    case AV_PIX_FMT_YUVJ440P: fmt = AV_PIX_FMT_YUV440P; full = 1; break;
    default: break;
    }
    int cs = alvis__sws_colorspace(f->colorspace, h);
    if (!v->sws || v->sws_w != w || v->sws_h != h || v->sws_fmt != fmt || v->sws_cs != cs ||
        v->sws_full != full) {
        sws_freeContext(v->sws);
        /* swscale's 16-bit RGB output is the 8-bit scale times 256, not 257 (white comes out
         * as 65280), and RGB24 -> RGB48 goes through YUV; its RGB24 output is exact for 8-bit
         * RGB, gray and palette sources and correctly rounded for 8-bit YUV. So 8-bit sources
         * go to RGB24, deeper ones to RGB48. */
        const AVPixFmtDescriptor *sd = av_pix_fmt_desc_get((enum AVPixelFormat)fmt);
        v->deep = sd && sd->comp[0].depth > 8;
        v->sws = sws_getContext(w, h, (enum AVPixelFormat)fmt, w, h,
                                v->deep ? AV_PIX_FMT_RGB48 : AV_PIX_FMT_RGB24,
                                SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT |
                                    SWS_FULL_CHR_H_INP,
                                NULL, NULL, NULL);
        if (!v->sws) {
            const char *name = av_get_pix_fmt_name((enum AVPixelFormat)fmt);
            alvis__err(err, errlen, v->path, "cannot convert pixel format %s", name ? name : "?");
            return ALVIS_E_UNSUPPORTED;
        }
        /* YUV sources: the tagged matrix and range. RGB sources are left alone: setting
         * details on them routes RGB -> RGB48 through a limited-range YUV step. */
        const AVPixFmtDescriptor *pd = av_pix_fmt_desc_get((enum AVPixelFormat)fmt);
        if (pd && !(pd->flags & AV_PIX_FMT_FLAG_RGB) && pd->nb_components >= 3)
            sws_setColorspaceDetails(v->sws, sws_getCoefficients(cs), full,
                                     sws_getCoefficients(SWS_CS_DEFAULT), 1, 0, 1 << 16, 1 << 16);
        v->sws_w = w; v->sws_h = h; v->sws_fmt = fmt; v->sws_cs = cs; v->sws_full = full;
    }
    int stride = (w * (v->deep ? 6 : 3) + 63) & ~63;
    size_t need = (size_t)stride * (size_t)h + 64;
    if (need > v->rgb48_cap) {
        av_free(v->rgb48);
        v->rgb48 = av_malloc(need);
        v->rgb48_cap = v->rgb48 ? need : 0;
    }
    size_t lneed = (size_t)w * (size_t)h * 3 * sizeof(float);
    float *nl = alvis__grow(v->lin, &v->lin_cap, lneed);
    if (nl) v->lin = nl;
    if (!v->rgb48 || !nl) {
        alvis__err(err, errlen, v->path, "out of memory");
        return ALVIS_E_NO_MEMORY;
    }
    uint8_t *dst[4] = {(uint8_t *)v->rgb48, NULL, NULL, NULL};
    int dstride[4] = {stride, 0, 0, 0};
    sws_scale(v->sws, (const uint8_t *const *)f->data, f->linesize, 0, h, dst, dstride);
    for (int y = 0; y < h; y++) {
        const uint8_t *row = (const uint8_t *)v->rgb48 + (size_t)y * stride;
        float *d = v->lin + (size_t)y * w * 3;
        if (v->deep) {
            const uint16_t *src = (const uint16_t *)row;
            for (int i = 0; i < w * 3; i++) d[i] = v->lut[src[i]];
        } else {
            for (int i = 0; i < w * 3; i++) d[i] = v->lut[row[i] * 257];
        }
    }
    return ALVIS_OK;
}

/* Area weights of one axis: destination pixel i covers source [(i - o) / s, (i + 1 - o) / s)
 * clipped to [0, n); each source pixel weighs its overlap * s (a fully covered destination
 * pixel's weights sum to 1; a partly covered one is darkened by the uncovered fraction). */
typedef struct alvis__axis {
    int *first, *count;
    float *w;
    int stride;
} alvis__axis;

static int alvis__axis_build(int n, int out, double s, double o, alvis__axis *a) {
    a->stride = (int)ceil(1.0 / s) + 2;
    a->first = malloc((size_t)out * sizeof(int));
    a->count = malloc((size_t)out * sizeof(int));
    a->w = malloc((size_t)out * (size_t)a->stride * sizeof(float));
    if (!a->first || !a->count || !a->w) return 0;
    for (int i = 0; i < out; i++) {
        double x0 = (i - o) / s, x1 = (i + 1 - o) / s;
        if (x0 < 0) x0 = 0;
        if (x1 > n) x1 = n;
        int k0 = (int)floor(x0), c = 0;
        a->first[i] = k0 < 0 ? 0 : k0;
        if (x1 > x0) {
            for (int k = a->first[i]; k < n && k < x1 && c < a->stride; k++) {
                double lo = k > x0 ? k : x0, hi = k + 1 < x1 ? k + 1 : x1;
                a->w[(size_t)i * a->stride + c++] = (float)((hi - lo) * s);
            }
        }
        a->count[i] = c;
    }
    return 1;
}

static void alvis__axis_free(alvis__axis *a) {
    free(a->first);
    free(a->count);
    free(a->w);
}

static alvis_status alvis__fit(alvis_video *v, int ow, int oh, alvis_fit fit, float *dest,
                               char *err, size_t errlen) {
    int sw = v->frame->width, sh = v->frame->height;
    double par = v->info.pixel_aspect > 0 && isfinite(v->info.pixel_aspect) ? v->info.pixel_aspect : 1.0;
    double dw = sw * par, sx, sy, ox = 0, oy = 0;
    if (fit == ALVIS_FIT_STRETCH) {
        sx = (double)ow / sw;
        sy = (double)oh / sh;
    } else {
        double a = ow / dw, b = (double)oh / sh;
        double s = fit == ALVIS_FIT_COVER ? (a > b ? a : b) : (a < b ? a : b);
        sx = s * par;
        sy = s;
        ox = (ow - dw * s) * 0.5;
        oy = (oh - sh * s) * 0.5;
    }
    if (sx == 1.0 && sy == 1.0 && ox == 0.0 && oy == 0.0 && ow == sw && oh == sh) {
        memcpy(dest, v->lin, (size_t)sw * (size_t)sh * 3 * sizeof(float)); /* native size */
        return ALVIS_OK;
    }
    alvis__axis ax = {0}, ay = {0};
    size_t tneed = (size_t)ow * (size_t)sh * 3 * sizeof(float);
    float *nt = alvis__grow(v->tmp, &v->tmp_cap, tneed);
    if (nt) v->tmp = nt;
    if (!nt || !alvis__axis_build(sw, ow, sx, ox, &ax) || !alvis__axis_build(sh, oh, sy, oy, &ay)) {
        alvis__axis_free(&ax);
        alvis__axis_free(&ay);
        alvis__err(err, errlen, v->path, "out of memory");
        return ALVIS_E_NO_MEMORY;
    }
    for (int y = 0; y < sh; y++) {
        const float *src = v->lin + (size_t)y * sw * 3;
        float *t = v->tmp + (size_t)y * ow * 3;
        for (int i = 0; i < ow; i++) {
            float r = 0, g = 0, b = 0;
            const float *wt = ax.w + (size_t)i * ax.stride;
            const float *p = src + (size_t)ax.first[i] * 3;
            for (int c = 0; c < ax.count[i]; c++, p += 3) {
                r += wt[c] * p[0];
                g += wt[c] * p[1];
                b += wt[c] * p[2];
            }
            t[i * 3] = r; t[i * 3 + 1] = g; t[i * 3 + 2] = b;
        }
    }
    for (int j = 0; j < oh; j++) {
        float *d = dest + (size_t)j * ow * 3;
        for (int i = 0; i < ow * 3; i++) d[i] = 0;
        const float *wt = ay.w + (size_t)j * ay.stride;
        for (int c = 0; c < ay.count[j]; c++) {
            const float *t = v->tmp + (size_t)(ay.first[j] + c) * ow * 3;
            float wc = wt[c];
            for (int i = 0; i < ow * 3; i++) d[i] += wc * t[i];
        }
    }
    alvis__axis_free(&ax);
    alvis__axis_free(&ay);
    return ALVIS_OK;
}

alvis_status alvis_video_read(alvis_video *v, int64_t frame_index, int out_w, int out_h,
                              alvis_fit fit, float *rgb_dest, char *err, size_t errlen) {
    if (err && errlen) err[0] = 0;
    if (!v) {
        alvis__err(err, errlen, "(video)", "invalid argument: no video");
        return ALVIS_E_ARGUMENT;
    }
    if (!rgb_dest || out_w < 1 || out_h < 1 || (fit != ALVIS_FIT_CONTAIN && fit != ALVIS_FIT_COVER &&
                                                 fit != ALVIS_FIT_STRETCH)) {
        alvis__err(err, errlen, v->path, "invalid read arguments (%dx%d)", out_w, out_h);
        return ALVIS_E_ARGUMENT;
    }
    if (frame_index < 0 || (!v->info.live && frame_index >= v->info.frame_count)) {
        alvis__err(err, errlen, v->path, "frame %lld is outside 0..%lld", (long long)frame_index,
                   (long long)v->info.frame_count - 1);
        return ALVIS_E_ARGUMENT;
    }
    alvis_status st = v->info.live ? alvis__decode_live(v, frame_index, err, errlen)
                                   : alvis__decode_to(v, frame_index, err, errlen);
    if (st == ALVIS_OK) st = alvis__to_linear(v, err, errlen);
    if (st == ALVIS_OK) st = alvis__fit(v, out_w, out_h, fit, rgb_dest, err, errlen);
    if (st == ALVIS_OK) v->last_index = frame_index;
    return st;
}
