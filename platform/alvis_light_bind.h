/* alvis platform: which lights a `--light [NAME=]FILE` drives (issue 19: a video wall). */
#ifndef ALVIS_LIGHT_BIND_H
#define ALVIS_LIGHT_BIND_H

#include "alvis.h"

/* The material `name` binds when it names no light and no mesh but a material some light
 * uses (every light of that material then shows the one image, each panel its crop through
 * its own UVs); -1 otherwise (NULL name, or a light's or mesh's name: that light alone). */
int alvis_light_bind_material(const alvis_scene *sc, const char *name);

/* Decoded image size for the binding: longest side `longest`, the aspect of the light's world
 * rectangle, or for a material the world size of its whole texture (a panel's world extent
 * over the part of the texture its UVs span). */
void alvis_light_bind_size(const alvis_scene *sc, const char *name, int light, int longest,
                           int *w, int *h);

/* Shows img on the binding's lights: the scene's lights (CPU path) point at img, and the
 * renderer (may be NULL) gets it once (alvis_renderer_set_material_light_pixels for a
 * material, set_light_pixels for light `light`). */
alvis_status alvis_light_bind_frame(alvis_renderer *ren, alvis_scene *sc, const char *name,
                                    int light, alvis_image *img);

#endif
