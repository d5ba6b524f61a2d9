/* alvis core: a bounding volume hierarchy over the scene's triangles for the CPU renderer's
 * primary rays (and exact shadow rays in tests). Built once into caller memory; read-only
 * afterwards, so any number of threads may trace it at once. */
#ifndef ALVIS_BVH_H
#define ALVIS_BVH_H

#include <stddef.h>
#include <stdint.h>

#include "alvis_base.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ALVIS_BVH_LEAF_MAX 4
#define ALVIS_BVH_STACK 64

typedef struct alvis_bvh_node {
    float lo[3], hi[3];
    uint32_t first; /* leaf: first index into tris; inner: index of the left child (right = +1) */
    uint32_t count; /* leaf: triangle count (> 0); inner: 0 */
} alvis_bvh_node;

typedef struct alvis_bvh {
    const alvis_scene *scene;
    alvis_bvh_node *nodes;
    uint32_t node_count;
    uint32_t *tris; /* triangle indices, leaves point into it */
    uint32_t tri_count;
} alvis_bvh;

typedef struct alvis_hit {
    float t;       /* ray parameter (dir unit: distance) */
    float b1, b2;  /* barycentrics of vertices 1 and 2 */
    uint32_t tri;
} alvis_hit;

/* Bytes alvis_bvh_build needs for tri_count triangles. */
size_t alvis_bvh_size(uint32_t tri_count);

/* Builds over every triangle of the scene (median split on the longest centroid axis, leaves
 * of at most ALVIS_BVH_LEAF_MAX). ALVIS_E_CAPACITY if size is short, ALVIS_E_ARGUMENT on NULL.
 * Degenerate triangles are kept but never hit. An empty scene builds an empty tree. */
alvis_status alvis_bvh_build(const alvis_scene *scene, void *mem, size_t size, alvis_bvh *dest);

/* Closest hit with t in (tmin, tmax); 1 and *dest filled, or 0. Non-finite rays miss. */
int alvis_bvh_intersect(const alvis_bvh *bvh, const float org[3], const float dir[3],
                        float tmin, float tmax, alvis_hit *dest);

/* Any hit with t in (tmin, tmax) on a triangle whose material does not emit (emissive meshes
 * do not occlude, per the shading conventions). */
int alvis_bvh_occluded(const alvis_bvh *bvh, const float org[3], const float dir[3], float tmin,
                       float tmax);

#ifdef __cplusplus
}
#endif
#endif
