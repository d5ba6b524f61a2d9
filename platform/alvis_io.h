/* alvis platform: files in and out. Scene import (assimp), image decode (libav), PFM and PNG
 * output. Every function returns an alvis_status and, on failure, writes one line
 * "FILE: problem" to err (errlen bytes, may be 0). Outputs are written to a temporary name and
 * renamed, so a file appears whole or not at all. */
#ifndef ALVIS_IO_H
#define ALVIS_IO_H

#include <stddef.h>

#include "alvis_base.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- scene import (platform/import.c) ----
 * glTF 2.0 (.gltf, .glb) and OBJ/MTL into a heap-owned alvis_scene (free with
 * alvis_scene_free). Runs alvis_scene_finalize; a non-planar or non-parallelogram emitter is an
 * error naming the file and the mesh. */
alvis_status alvis_scene_import(const char *path, alvis_scene *dest, char *err, size_t errlen);
void alvis_scene_free(alvis_scene *s);

/* ---- animation (platform/import.c reads it, platform/scene_anim.c plays it) ----
 * alvis_scene_import plus the glTF's first animation (node translation / rotation / scale
 * channels, LINEAR, STEP or CUBICSPLINE; read from the glTF's own accessors, see
 * core/alvis_anim.h). *anim is NULL when the file has none (or only morph weights). Meshes
 * the animation moves get alvis_mesh.dynamic set. Bad animation data (a sampler or accessor
 * index out of range, times not increasing, NaN keys, an output count that does not match the
 * key times) is ALVIS_E_PARSE with one line naming the file. Free with alvis_scene_anim_free
 * (the scene separately, with alvis_scene_free). */
typedef struct alvis_scene_anim alvis_scene_anim;
alvis_status alvis_scene_import_animated(const char *path, alvis_scene *dest,
                                         alvis_scene_anim **anim, char *err, size_t errlen);
void alvis_scene_anim_free(alvis_scene_anim *a);
/* Seconds until the last key (the loop period). */
double alvis_scene_anim_duration(const alvis_scene_anim *a);
/* Moves the scene to animation time `seconds` (looped over the duration): positions, normals,
 * mesh transforms, moved lights' rectangles, bounds and an animated camera. A light that the
 * pose makes degenerate is an error naming the file and the mesh. */
alvis_status alvis_scene_anim_apply(alvis_scene *s, alvis_scene_anim *a, double seconds,
                                    char *err, size_t errlen);
/* After alvis_scene_anim_apply: the transform that takes mesh's imported positions to the
 * current ones (column-major), or NULL when the animation never moves that mesh. */
const float *alvis_scene_anim_mesh_delta(const alvis_scene_anim *a, uint32_t mesh);

/* The per-frame hook of `alvis render` and `alvis-play`: alvis_scene_anim_apply, then, when
 * renderer is not NULL, the moved meshes' transforms (alvis_renderer_set_mesh_transform; only
 * the ones that changed) and the camera (alvis_renderer_set_camera) handed to it. a NULL: does
 * nothing. */
struct alvis_renderer;
alvis_status alvis_scene_animate(alvis_scene *s, alvis_scene_anim *a, double seconds,
                                 struct alvis_renderer *renderer, char *err, size_t errlen);

/* ---- image decode (platform/image_decode.c) ----
 * Any still image libav decodes (PNG, JPEG, ...), from a file or from memory (`what` names the
 * source in messages). srgb != 0 applies the sRGB-to-linear transfer (colour textures); the
 * result is linear float RGB, row 0 at the top. Free with alvis_image_free. */
alvis_status alvis_image_load(const char *path, int srgb, alvis_image *dest, char *err,
                              size_t errlen);
alvis_status alvis_image_decode_memory(const void *data, size_t size, const char *what, int srgb,
                                       alvis_image *dest, char *err, size_t errlen);
void alvis_image_free(alvis_image *img);

/* ---- image output and PFM input (platform/image_io.c) ----
 * PFM: linear float32 RGB, little-endian (scale -1.0), rows bottom-to-top in the file; in
 * memory row 0 is the top. PNG: 8-bit sRGB, clamped. */
alvis_status alvis_pfm_write(const char *path, const float *rgb, int width, int height, char *err,
                             size_t errlen);
alvis_status alvis_pfm_read(const char *path, alvis_image *dest, char *err, size_t errlen);
alvis_status alvis_png_write(const char *path, const float *rgb, int width, int height, char *err,
                             size_t errlen);
/* Writes PFM or PNG by the path's extension (.pfm / .png); other extensions are an error. */
alvis_status alvis_image_write(const char *path, const float *rgb, int width, int height,
                               char *err, size_t errlen);
/* Reads a PFM (linear) or any other image alvis_image_load reads (sRGB-decoded). */
alvis_status alvis_image_read_linear(const char *path, alvis_image *dest, char *err,
                                     size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
