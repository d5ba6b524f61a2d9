/* alvis platform: the animation an imported scene carries (private to platform/import_anim.c, which
 * fills it from the glTF, and platform/scene_anim.c, which plays it). */
#ifndef ALVIS_SCENE_ANIM_INTERNAL_H
#define ALVIS_SCENE_ANIM_INTERNAL_H

#include "alvis_anim.h"

struct alvis_scene_anim {
    char path[1024];            /* the scene file, for messages */
    alvis_animation anim;       /* nodes in depth-first order, channels of animations[0] */
    alvis_anim_node *nodes;
    alvis_anim_channel *channels;
    float **keys;               /* per channel: times then values, one block each */
    alvis_anim_binding bind;
    int32_t *mesh_node;
    float *rest_world, *rest_positions, *rest_normals;
    uint8_t *moving;
    uint32_t mesh_count, vertex_count;
    alvis_anim_trs *trs;        /* scratch for the pose */
    float *world;               /* node_count * 16 */
    float *delta;               /* mesh_count * 16: what a GPU renderer applies */
    float *last_delta;          /* the delta last handed to a renderer */
    int renderer_synced;        /* last_delta holds what the renderer has */
};

#endif
