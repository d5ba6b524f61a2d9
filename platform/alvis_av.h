/* alvis platform: small helpers shared by the libav users (video.c, video_encode.c). */
#ifndef ALVIS_AV_H
#define ALVIS_AV_H

#include <stdarg.h>
#include <stdio.h>

#include <libavutil/error.h>

/* "PATH: message" into err, on one line (libav messages may carry newlines). */
static inline void alvis__av_errf(char *err, size_t errlen, const char *path, const char *fmt,
                                  va_list ap) {
    if (!err || errlen == 0) return;
    int n = snprintf(err, errlen, "%s: ", path ? path : "(null)");
    if (n < 0) n = 0;
    if ((size_t)n < errlen) vsnprintf(err + n, errlen - (size_t)n, fmt, ap);
    for (char *p = err; *p; p++)
        if (*p == '\n' || *p == '\r') *p = ' ';
}

/* libav's text for an error code. */
static inline const char *alvis__av_strerror(int e, char *buf, size_t n) {
    if (av_strerror(e, buf, n) < 0) snprintf(buf, n, "libav error %d", e);
    return buf;
}

#endif
