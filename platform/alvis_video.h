/* alvis platform: video and image-sequence input and output through libav (FFmpeg).
 *
 * Decoder (platform/video.c): any video or still image libavformat/libavcodec can decode
 * (mp4/h264, mkv, webm/vp8/vp9, y4m, png, jpeg, "frames/%04d.png" sequences); a still image is
 * a one-frame video. Frames come out as linear float RGB (exact sRGB EOTF after a colour
 * conversion that honours the frame's matrix and range), row 0 at the top, resampled to the
 * size the caller asks for.
 *
 * Live sources: a FIFO, "-" (standard input), a character device (a capture device) or a URL
 * ("proto://...") is opened once and decoded in order, without counting its frames first
 * (info.live = 1, info.frame_count = 0). Only regular files are counted, seek and loop.
 *
 * Encoder (platform/video_encode.c): linear float RGB frames to h264 (libx264; mpeg4 where
 * x264 is missing) in .mp4/.mkv/.mov, vp9/vp8 in .webm, rawvideo in .y4m, or to an image
 * sequence ("frames/%04d.png" or "frames/%04d.pfm", one image per frame). Output appears whole
 * or not at all: a failed or aborted writer leaves the destination as it found it.
 *
 * Every function that can fail returns an alvis_status and writes one line "FILE: problem" to
 * err (errlen bytes; err may be NULL when errlen is 0). Handles are not thread-safe: use one
 * per thread. */
#ifndef ALVIS_VIDEO_H
#define ALVIS_VIDEO_H

#include <stddef.h>
#include <stdint.h>

#include "alvis_base.h"

#ifdef __cplusplus
extern "C" {
#endif

/* How a frame is fitted into an out_w x out_h destination. */
typedef enum alvis_fit {
    ALVIS_FIT_CONTAIN = 0, /* whole frame visible, aspect kept, centred, black bars (default) */
    ALVIS_FIT_COVER,       /* destination filled, aspect kept, centred, the excess cropped */
    ALVIS_FIT_STRETCH      /* frame scaled to exactly out_w x out_h, aspect ignored */
} alvis_fit;

typedef struct alvis_video_info {
    int width, height;      /* coded frame size in pixels */
    double fps;             /* avg_frame_rate (r_frame_rate if unset); 1 for a one-frame input */
    int64_t frame_count;    /* exact, >= 1 (see alvis_video_open); 0 for a live source */
    int live;               /* 1: a live source (FIFO, stdin, device, URL): decoded in order */
    double duration;        /* frame_count / fps, seconds */
    int colorspace;         /* AVCOL_SPC_* of the stream as tagged (2 = unspecified) */
    int full_range;         /* 1 if the stream is tagged full (JPEG) range, 0 limited/unknown */
    double pixel_aspect;    /* sample aspect ratio (1 when unknown); fitting honours it */
    char codec[32];         /* decoder name, e.g. "h264" */
} alvis_video_info;

typedef struct alvis_video alvis_video; /* opaque decoder handle */

/* Opens path for decoding. For a regular file the frame count is exact: the packets of the
 * video stream are counted once at open (a few ms for the short clips this project uses; past
 * 2 s or 2^20 frames it stops counting and estimates the rest from the container's duration).
 * A live source (see the top of this file; "-" is standard input) is not counted. Errors:
 * ALVIS_E_NOT_FOUND (no such file), ALVIS_E_PARSE (not a media file, no video stream, no
 * frames, a truncated file: an mp4 whose index is missing, or an mkv/webm holding fewer frames
 * than its header's duration announces), ALVIS_E_UNSUPPORTED (no decoder, a folder),
 * ALVIS_E_NO_MEMORY. (A y4m carries no duration: a truncated one opens with its whole frames.) */
alvis_status alvis_video_open(const char *path, alvis_video **dest, char *err, size_t errlen);
void alvis_video_close(alvis_video *v); /* NULL is a no-op */

void alvis_video_get_info(const alvis_video *v, alvis_video_info *dest);

/* Decodes frame frame_index (0-based, in presentation order) and writes it, fitted to
 * out_w x out_h by `fit`, as linear float RGB (out_w * out_h * 3 floats, row 0 top) to
 * rgb_dest. Reading frame_index + 1 after frame_index decodes forward (fast path); a backward
 * or far jump seeks to the preceding keyframe and decodes forward to the exact frame (pts to
 * index through the table built at open). Resampling is an exact area average in linear
 * light; pixels outside the fitted frame are 0. Errors: ALVIS_E_ARGUMENT (index outside
 * [0, frame_count), out_w or out_h < 1, NULL buffer), ALVIS_E_PARSE (the stream is damaged
 * at that frame), ALVIS_E_NO_MEMORY. A live source only goes forward: an index below the
 * current frame is ALVIS_E_ARGUMENT, frames in between are decoded and dropped, and an index
 * past the source's end is ALVIS_E_NOT_FOUND ("ended after N frames"). */
alvis_status alvis_video_read(alvis_video *v, int64_t frame_index, int out_w, int out_h,
                              alvis_fit fit, float *rgb_dest, char *err, size_t errlen);

/* Source frame index of the last successful alvis_video_read, -1 before the first. A caller
 * that would read the same index again (a 24 fps clip on a 60 fps display) can skip the read
 * and everything that depends on the light's content: the content is identical. */
int64_t alvis_video_last_index(const alvis_video *v);

/* Source frame shown at output frame k of an output running at out_fps: the frame at time
 * t = k / out_fps, floor(t * src_fps + 1e-6) (the epsilon absorbs rounding when the rates
 * are multiples). With loop != 0 the result is taken modulo frame_count (short clips
 * repeat); otherwise it is clamped to frame_count - 1. Returns -1 for k < 0, frame_count < 1,
 * or a rate that is not finite and positive. */
int64_t alvis_video_source_frame(int64_t k, double out_fps, double src_fps, int64_t frame_count,
                                 int loop);

/* ---- encoder ---- */

/* Writer options; zero means default for every field. */
typedef struct alvis_video_writer_desc {
    const char *codec; /* libav encoder name; NULL: by extension (see top of file) */
    int crf;           /* x264/vpx constant quality, 0: 18 (x264) / 24 (vpx) */
    int bit_rate;      /* bits/s for encoders without crf (mpeg4), 0: 0.15 bit per pixel per frame */
    int gop;           /* keyframe interval in frames, 0: about 2 s */
    int first_index;   /* image sequences: index of the first frame's file (default 0) */
} alvis_video_writer_desc;

typedef struct alvis_video_writer alvis_video_writer; /* opaque encoder handle */

/* Opens a writer for width x height frames at fps (finite, > 0). desc may be NULL.
 * A video path is written to a temporary ".NAME.partXXXXXX.EXT" in the same folder (the
 * extension kept so libav picks the muxer) and renamed to path by close. A path with one %d
 * conversion (alvis_frame_path) ending in .png or .pfm is an image sequence: its frames are
 * written to a hidden staging folder ".alvis-seq.partXXXXXX" next to the first frame and
 * renamed into place by close, so a failed run neither leaves new frames behind nor touches
 * (or removes) the frames of an earlier run. Video: sRGB 8-bit converted to yuv420p BT.709 limited range, tagged as such (matrix
 * BT.709, primaries BT.709, transfer sRGB, range limited); width and height must be even.
 * (.y4m cannot carry a matrix: there frames under 720 lines use BT.601, the matrix readers
 * assume for untagged SD video, and are tagged SMPTE170M.)
 * Errors: ALVIS_E_ARGUMENT (sizes, fps, pattern), ALVIS_E_UNSUPPORTED (unknown extension or
 * no encoder), ALVIS_E_IO (folder missing or not writable: nothing is created). */
alvis_status alvis_video_writer_open(const char *path, int width, int height, double fps,
                                     const alvis_video_writer_desc *desc,
                                     alvis_video_writer **dest, char *err, size_t errlen);

/* Appends one frame: width * height * 3 linear floats, row 0 top (clamped to [0,1] after the
 * sRGB OETF; NaN reads as 0; a PFM sequence keeps the floats as they are). */
alvis_status alvis_video_writer_write(alvis_video_writer *w, const float *rgb, char *err,
                                      size_t errlen);

/* Flushes the encoder, writes the trailer and renames the temporary file to the path; frees w
 * in every case. A video with no frame written is an error (ALVIS_E_ARGUMENT) and leaves no
 * file. */
alvis_status alvis_video_writer_close(alvis_video_writer *w, char *err, size_t errlen);

/* Stops writing and deletes what this writer created (the temporary video, or the sequence's
 * staged frames); frees w. Files that were there before the writer opened are untouched.
 * NULL is a no-op. */
void alvis_video_writer_abort(alvis_video_writer *w);

/* For a signal handler that then calls _exit: deletes what the writer created with
 * async-signal-safe calls only (unlink, rmdir) and frees nothing. NULL is a no-op. */
void alvis_video_writer_abort_signal_safe(alvis_video_writer *w);

/* Frames written so far. */
int64_t alvis_video_writer_frames(const alvis_video_writer *w);

/* Expands an image-sequence pattern: exactly one conversion %d, %Nd or %0Nd (N <= 16) and any
 * number of "%%" (a literal %). Errors: ALVIS_E_ARGUMENT (no conversion, two conversions, any
 * other % sequence, index < 0, NULL), ALVIS_E_CAPACITY (the result plus its NUL does not fit
 * in cap; dest then holds ""). */
alvis_status alvis_frame_path(const char *pattern, int64_t index, char *dest, size_t cap);

/* 1 if path is an image-sequence pattern alvis_frame_path accepts, else 0. */
int alvis_frame_pattern_valid(const char *path);

/* Reusable test/demo content: frame k of the demo light video (a bright band sweeping left to
 * right over a slowly turning hue gradient, with a near-black interval from 3.0 s to 3.5 s),
 * width * height * 3 linear floats, row 0 top. Deterministic. */
void alvis_video_demo_frame(int64_t k, double fps, int width, int height, float *rgb_dest);

/* Frame generator for alvis_video_encode: fills width * height * 3 linear floats of frame k. */
typedef void (*alvis_video_frame_fn)(int64_t k, int width, int height, float *rgb_dest,
                                     void *user);

/* Writes frame_count frames from gen to path in one go (open, write, close; abort on error). */
alvis_status alvis_video_encode(const char *path, int width, int height, double fps,
                                int64_t frame_count, const alvis_video_writer_desc *desc,
                                alvis_video_frame_fn gen, void *user, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
