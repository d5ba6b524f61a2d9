/* alvis platform: the core CPU renderer of the method on N threads (pthreads). Owns the
 * workspace memory (heap) so callers need not size it. */
#ifndef ALVIS_CPU_H
#define ALVIS_CPU_H

#include <stddef.h>

#include "alvis_render.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Renders one frame into rgb_dest (width * height * 3 linear floats, row 0 the top) with
 * `threads` workers (< 1: 1; capped at 64 and at the row count): prepare on the calling
 * thread, then gather rows split in interleaved bands across the workers, a barrier, (with
 * params.multires > 0 the two alvis_cpu_multires_rows stages, a barrier after each,) then
 * filter + composite rows. The result is bit-identical to alvis_cpu_render for any thread
 * count. stats (may be NULL) is cleared and filled. On failure returns the status and writes
 * one line "alvis_cpu_render_mt: problem" to err (errlen bytes, may be 0). */
alvis_status alvis_cpu_render_mt(const alvis_scene *scene, const alvis_render_params *params,
                                 int threads, float *rgb_dest, alvis_render_stats *stats,
                                 char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
