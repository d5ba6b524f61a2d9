/* alvis core: node keyframe animation (glTF 2.0 semantics), allocation-free.
 *
 * A channel animates one property (translation, rotation or scale) of one node from a sampler:
 * strictly increasing key times (seconds) and key values, interpolated LINEAR (rotations by
 * shortest-path slerp), STEP or CUBICSPLINE (Hermite; each key holds in-tangent, value,
 * out-tangent, tangents scaled by the key interval; rotations normalised after). Before the
 * first key the first value holds, after the last the last value.
 *
 * A pose is every node's global matrix at time t: rest TRS (or rest matrix) of each node with
 * its channels' values on top, times the parent's global matrix. Nodes are ordered so that a
 * parent comes before its children. Applying a pose to a scene moves each bound mesh's vertices
 * (from caller-kept rest copies), re-extracts moved lights, grows the bounds and moves the camera.
 *
 * The caller owns every array (the importer in platform/ fills them). */
#ifndef ALVIS_ANIM_H
#define ALVIS_ANIM_H

#include <stdint.h>

#include "alvis_base.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum alvis_anim_path {
    ALVIS_ANIM_TRANSLATION = 0, /* 3 components */
    ALVIS_ANIM_ROTATION = 1,    /* unit quaternion x, y, z, w */
    ALVIS_ANIM_SCALE = 2        /* 3 components */
} alvis_anim_path;

typedef enum alvis_anim_interpolation {
    ALVIS_ANIM_LINEAR = 0,
    ALVIS_ANIM_STEP = 1,
    ALVIS_ANIM_CUBICSPLINE = 2
} alvis_anim_interpolation;

typedef struct alvis_anim_channel {
    uint32_t node;         /* index into alvis_animation.nodes */
    int path;              /* alvis_anim_path */
    int interpolation;     /* alvis_anim_interpolation */
    uint32_t key_count;    /* >= 1 */
    const float *times;    /* key_count, strictly increasing, seconds */
    const float *values;   /* key_count * comps; CUBICSPLINE: key_count * 3 * comps, per key
                              in-tangent, value, out-tangent */
} alvis_anim_channel;

/* A node's local rest transform: translation, rotation (x, y, z, w), scale, or a matrix (a glTF
 * node given by `matrix`; then no channel may target it). */
typedef struct alvis_anim_node {
    int32_t parent; /* index < this node's, or -1 */
    float translation[3], rotation[4], scale[3];
    float matrix[16];
    int has_matrix;
} alvis_anim_node;

typedef struct alvis_animation {
    const alvis_anim_node *nodes;
    uint32_t node_count;
    const alvis_anim_channel *channels;
    uint32_t channel_count;
    float duration; /* the last key time over all channels (set by alvis_anim_validate) */
} alvis_animation;

/* Components of a path's value: 3 or 4 (0 for an unknown path). */
int alvis_anim_components(int path);

/* Checks an animation: node parents before children, channels with a valid node, path and
 * interpolation, at least one key (CUBICSPLINE: values hold 3 per key), finite and strictly
 * increasing times >= 0, finite values, no channel on a matrix node. Sets a->duration.
 * On failure *bad_channel (may be NULL) is the channel's index (or UINT32_MAX for a node
 * problem) and the status is ALVIS_E_ARGUMENT (structure) or ALVIS_E_NON_FINITE / ALVIS_E_PARSE
 * (NaN keys / times not increasing). */
alvis_status alvis_anim_validate(alvis_animation *a, uint32_t *bad_channel);

/* Value of a channel at time t (seconds) into dest (3 or 4 floats). A NaN t reads the first
 * key. Rotations come out unit length (a zero quaternion stays zero). */
void alvis_anim_sample(const alvis_anim_channel *c, float t, float dest[4]);

/* Quaternion helpers (x, y, z, w): shortest-path slerp, and the rotation matrix of
 * translation * rotation * scale (column-major) into dest. */
void alvis_quat_slerp(const float a[4], const float b[4], float s, float dest[4]);
void alvis_trs_matrix(const float t[3], const float r[4], const float s[3], float dest[16]);

/* Loops a clock: seconds modulo the duration (seconds itself when duration <= 0). */
double alvis_anim_loop_time(const alvis_animation *a, double seconds);
/* Column-major 4x4 product dest = a * b (dest may not alias a or b); the node poses use it,
 * and so does the importer's rest-pose check. */
void alvis_mat4_mul(const float *a, const float *b, float *dest);
/* The normal matrix of column-major 4x4 w: the cofactors of its upper 3x3 (= det times the
 * inverse transpose), column-major, into nm_dest[9]; returns the 3x3's determinant (its sign
 * says whether w mirrors, which flips the cofactor normals). */
float alvis_mat4_normal_cofactors(const float *w, float *nm_dest);

/* Local TRS scratch per node for alvis_anim_pose. */
typedef struct alvis_anim_trs {
    float t[3], r[4], s[3];
} alvis_anim_trs;

/* Global matrices (node_count * 16 floats, column-major) of every node at time t. scratch holds
 * node_count entries. The animation must have passed alvis_anim_validate. */
void alvis_anim_pose(const alvis_animation *a, float t, alvis_anim_trs *scratch,
                     float *world_dest);

/* Marks in dest (node_count bytes) the nodes a channel moves: targeted, or below one. */
void alvis_anim_moving_nodes(const alvis_animation *a, uint8_t *dest);

/* How a scene is bound to an animation's nodes (the importer fills it). */
typedef struct alvis_anim_binding {
    const int32_t *mesh_node;    /* per scene mesh: its node, or -1 (never moves) */
    const float *rest_world;     /* per scene mesh, 16 floats: the world transform of
                                    rest_positions (the import-time alvis_mesh.world) */
    const float *rest_positions; /* the scene's vertex positions as imported (vertex_count * 3) */
    const float *rest_normals;   /* the same for normals (may be NULL without normals) */
    float rest_bounds_min[3], rest_bounds_max[3];
    int32_t camera_node;         /* the camera's node, or -1 */
    const uint8_t *moving;       /* node_count bytes from alvis_anim_moving_nodes */
} alvis_anim_binding;

/* Moves the scene to a pose (global matrices from alvis_anim_pose): each moving mesh's vertices
 * become delta * rest (delta = world(node) * inverse(rest_world)), its normals the inverse
 * transpose's, alvis_mesh.world the node's matrix; moved lights are rebuilt from the moved
 * triangles (keeping their image); bounds are the rest bounds grown by the moved triangles; an
 * animated camera takes its node's matrix without scale. mesh_delta_dest (may be NULL;
 * mesh_count * 16) gets each mesh's delta (identity for meshes that do not move): what a GPU
 * renderer applies on top of the imported positions. On a light that no longer is a
 * parallelogram (say a scale of 0) returns its status and *bad_mesh; the scene then holds the
 * moved geometry with the light as it was. */
alvis_status alvis_scene_apply_pose(alvis_scene *sc, const alvis_animation *a,
                                    const alvis_anim_binding *b, const float *world,
                                    float *mesh_delta_dest, uint32_t *bad_mesh);

#ifdef __cplusplus
}
#endif
#endif
