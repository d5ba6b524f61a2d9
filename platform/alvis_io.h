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
