/* alvis platform: plays an imported scene's animation (filled by platform/import.c): moves the
 * core scene to a time with core/anim.c and hands the moved meshes and camera to a GLES
 * renderer. The one call `alvis render` and `alvis-play` make per frame is alvis_scene_animate. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alvis.h"
#include "alvis_io.h"
#include "scene_anim_internal.h"

void alvis_scene_anim_free(alvis_scene_anim *a) {
    uint32_t i;
    if (!a) return;
    if (a->keys)
        for (i = 0; i < a->anim.channel_count; i++) free(a->keys[i]);
    free(a->keys);
    free(a->nodes);
    free(a->channels);
    free(a->mesh_node);
    free(a->rest_world);
    free(a->rest_positions);
    free(a->rest_normals);
    free(a->moving);
    free(a->trs);
    free(a->world);
    free(a->delta);
    free(a->last_delta);
    free(a);
}

double alvis_scene_anim_duration(const alvis_scene_anim *a) {
    return a ? (double)a->anim.duration : 0.0;
}

alvis_status alvis_scene_anim_apply(alvis_scene *s, alvis_scene_anim *a, double seconds,
                                    char *err, size_t errlen) {
    uint32_t bad = UINT32_MAX;
    alvis_status st;
    if (err && errlen) err[0] = 0;
    if (!s || !a) return ALVIS_E_ARGUMENT;
    if (s->mesh_count != a->mesh_count || s->vertex_count != a->vertex_count) {
        if (err && errlen) snprintf(err, errlen, "%s: animation: not this scene's", a->path);
        return ALVIS_E_ARGUMENT;
    }
    alvis_anim_pose(&a->anim, (float)alvis_anim_loop_time(&a->anim, seconds), a->trs, a->world);
    st = alvis_scene_apply_pose(s, &a->anim, &a->bind, a->world, a->delta, &bad);
    if (st != ALVIS_OK && err && errlen)
        snprintf(err, errlen, "%s: animation at %.3f s: emissive mesh '%s' is no longer a parallelogram light (%s)",
                 a->path, seconds, bad < s->mesh_count ? s->meshes[bad].name : "?", alvis_status_message(st));
    return st;
}

const float *alvis_scene_anim_mesh_delta(const alvis_scene_anim *a, uint32_t mesh) {
    if (!a || mesh >= a->mesh_count || a->mesh_node[mesh] < 0 || !a->moving[a->mesh_node[mesh]])
        return NULL;
    return a->delta + (size_t)mesh * 16;
}

alvis_status alvis_scene_animate(alvis_scene *s, alvis_scene_anim *a, double seconds,
                                 struct alvis_renderer *r, char *err, size_t errlen) {
    alvis_status st;
    uint32_t m;
    if (!a) return ALVIS_OK;
    st = alvis_scene_anim_apply(s, a, seconds, err, errlen);
    if (st != ALVIS_OK || !r) return st;
    for (m = 0; m < s->mesh_count; m++) {
        const float *d = alvis_scene_anim_mesh_delta(a, m);
        float *last = a->last_delta + (size_t)m * 16;
        if (!d || (a->renderer_synced && !memcmp(d, last, 64))) continue;
        st = alvis_renderer_set_mesh_transform(r, m, d);
        if (st != ALVIS_OK) {
            if (err && errlen) snprintf(err, errlen, "%s: %s", a->path, alvis_renderer_last_error(r));
            return st;
        }
        memcpy(last, d, 64);
    }
    a->renderer_synced = 1;
    if (a->bind.camera_node >= 0 && a->moving[a->bind.camera_node]) {
        st = alvis_renderer_set_camera(r, &s->camera);
        if (st != ALVIS_OK && err && errlen) snprintf(err, errlen, "%s: %s", a->path, alvis_renderer_last_error(r));
    }
    return st;
}
