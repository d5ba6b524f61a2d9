/* alvis platform: a glTF's animations[0], read from the accessors with cJSON (see below why
 * not from assimp) into the alvis_scene_anim that platform/scene_anim.c plays. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <assimp/scene.h>
#include <cJSON.h>
#include <libavutil/base64.h>

#include "alvis_anim.h"
#include "import_internal.h"
#include "scene_anim_internal.h"

/* ---- animations (animations[0]) from the glTF JSON ----
 * assimp 5.2's aiNodeAnim has no interpolation mode (STEP, LINEAR and CUBICSPLINE all come out
 * as plain keys, CUBICSPLINE's tangents dropped) and reports times in its own ticks, so the
 * samplers are read here from the accessors; only the node tree is shared with assimp (matched
 * node for node, below). */

typedef struct alvis__gltf_bufs {
    unsigned char **data;
    size_t *size;
    int count;
    unsigned char *glb; /* the whole .glb file, for its BIN chunk */
    long glb_size;
} alvis__gltf_bufs;

static void alvis__bufs_free(alvis__gltf_bufs *b) {
    int i;
    for (i = 0; i < b->count; i++) free(b->data[i]);
    free(b->data);
    free(b->size);
    free(b->glb);
    memset(b, 0, sizeof *b);
}

static const cJSON *alvis__item(const cJSON *o, const char *key) {
    return cJSON_GetObjectItemCaseSensitive(o, key);
}

/* An integer JSON member >= 0, or def when absent; -2 when present but not one. */
static long alvis__index(const cJSON *o, const char *key, long def) {
    const cJSON *v = alvis__item(o, key);
    if (!v) return def;
    if (!cJSON_IsNumber(v) || v->valuedouble < 0 || v->valuedouble > 2147483647.0 ||
        v->valuedouble != floor(v->valuedouble))
        return -2;
    return (long)v->valuedouble;
}

/* Bytes of buffer i (loaded once): a data: URI, a file next to the scene, or the GLB BIN chunk. */
static alvis_status alvis__buffer(alvis__import *im, alvis__gltf_bufs *b, long i,
                                  const unsigned char **data, size_t *size) {
    const cJSON *bufs = alvis__item(im->json, "buffers"), *jb, *uri;
    if (!b->data) {
        b->count = cJSON_IsArray(bufs) ? cJSON_GetArraySize(bufs) : 0;
        b->data = (unsigned char **)calloc((size_t)b->count + 1, sizeof *b->data);
        b->size = (size_t *)calloc((size_t)b->count + 1, sizeof *b->size);
        if (!b->data || !b->size) return alvis__import_err(im, ALVIS_E_NO_MEMORY, "out of memory");
    }
    if (i < 0 || i >= b->count) return alvis__import_err(im, ALVIS_E_PARSE, "animation: buffer %ld out of range", i);
    if (!b->data[i]) {
        jb = cJSON_GetArrayItem(bufs, (int)i);
        uri = alvis__item(jb, "uri");
        if (cJSON_IsString(uri) && !strncmp(uri->valuestring, "data:", 5)) {
            const char *comma = strchr(uri->valuestring, ',');
            size_t n = comma ? strlen(comma + 1) : 0;
            int got;
            if (!comma || n > (size_t)INT32_MAX) return alvis__import_err(im, ALVIS_E_PARSE, "buffer %ld: bad data URI", i);
            b->data[i] = (unsigned char *)malloc(n / 4 * 3 + 4);
            if (!b->data[i]) return alvis__import_err(im, ALVIS_E_NO_MEMORY, "out of memory");
            got = av_base64_decode(b->data[i], comma + 1, (int)(n / 4 * 3 + 4));
            if (got < 0) return alvis__import_err(im, ALVIS_E_PARSE, "buffer %ld: bad base64 data", i);
            b->size[i] = (size_t)got;
        } else if (cJSON_IsString(uri)) {
            char dec[4096], full[8192];
            long n = 0;
            alvis__uri_decode(uri->valuestring, dec, sizeof dec);
            if (dec[0] == '/' || !im->dir[0]) snprintf(full, sizeof full, "%s", dec);
            else snprintf(full, sizeof full, "%s%s", im->dir, dec);
            b->data[i] = alvis__import_read_file(full, &n);
            if (!b->data[i]) return alvis__import_err(im, ALVIS_E_IO, "buffer '%s' cannot be read", dec);
            b->size[i] = (size_t)n;
        } else {
            /* GLB: chunk 0 JSON, chunk 1 BIN */
            uint32_t len0, len1;
            if (!b->glb) b->glb = alvis__import_read_file(im->path, &b->glb_size);
            if (!b->glb || b->glb_size < 20 || memcmp(b->glb, "glTF", 4))
                return alvis__import_err(im, ALVIS_E_PARSE, "buffer %ld has no uri and no GLB BIN chunk", i);
            len0 = alvis__le32(b->glb + 12);
            if ((uint64_t)len0 + 28 > (uint64_t)b->glb_size)
                return alvis__import_err(im, ALVIS_E_PARSE, "buffer %ld: no GLB BIN chunk", i);
            len1 = alvis__le32(b->glb + 20 + len0);
            if ((uint64_t)len0 + 28 + len1 > (uint64_t)b->glb_size || alvis__le32(b->glb + 24 + len0) != 0x004E4942u)
                return alvis__import_err(im, ALVIS_E_PARSE, "buffer %ld: bad GLB BIN chunk", i);
            b->data[i] = (unsigned char *)malloc(len1 ? len1 : 1);
            if (!b->data[i]) return alvis__import_err(im, ALVIS_E_NO_MEMORY, "out of memory");
            memcpy(b->data[i], b->glb + 28 + len0, len1);
            b->size[i] = len1;
        }
    }
    *data = b->data[i];
    *size = b->size[i];
    return ALVIS_OK;
}

/* Accessor acc as floats (normalized integer components allowed): *count elements of *comps. */
static alvis_status alvis__accessor(alvis__import *im, alvis__gltf_bufs *b, long acc, const char *what,
                                    float **dest, uint32_t *count, int *comps) {
    const cJSON *accs = alvis__item(im->json, "accessors"), *a, *bv, *type, *ct;
    long count_l, view, ctype, offset, csize;
    uint64_t stride, vlen, voff, need;
    const unsigned char *data;
    size_t size;
    uint32_t e;
    int k, nc;
    alvis_status st;
    *dest = NULL;
    a = (acc >= 0 && cJSON_IsArray(accs) && acc < cJSON_GetArraySize(accs)) ? cJSON_GetArrayItem(accs, (int)acc) : NULL;
    if (!a) return alvis__import_err(im, ALVIS_E_PARSE, "%s: accessor %ld out of range", what, acc);
    type = alvis__item(a, "type");
    ct = alvis__item(a, "componentType");
    nc = !cJSON_IsString(type) ? 0 : !strcmp(type->valuestring, "SCALAR") ? 1 : !strcmp(type->valuestring, "VEC3") ? 3 : !strcmp(type->valuestring, "VEC4") ? 4 : 0;
    ctype = cJSON_IsNumber(ct) ? (long)ct->valuedouble : 0;
    csize = ctype == 5126 ? 4 : (ctype == 5120 || ctype == 5121) ? 1 : (ctype == 5122 || ctype == 5123) ? 2 : 0;
    count_l = alvis__index(a, "count", -2);
    if (!nc || !csize || count_l < 1 || count_l > 100000000L)
        return alvis__import_err(im, ALVIS_E_PARSE, "%s: accessor %ld has an unusable type, component type or count", what, acc);
    if (alvis__item(a, "sparse")) return alvis__import_err(im, ALVIS_E_UNSUPPORTED, "%s: sparse accessor %ld is not supported", what, acc);
    *dest = (float *)calloc((size_t)count_l * (size_t)nc, sizeof(float));
    if (!*dest) return alvis__import_err(im, ALVIS_E_NO_MEMORY, "out of memory");
    *count = (uint32_t)count_l;
    *comps = nc;
    view = alvis__index(a, "bufferView", -1);
    if (view == -1) return ALVIS_OK; /* no buffer view: all zeros (glTF) */
    bv = (view >= 0 && cJSON_IsArray(alvis__item(im->json, "bufferViews"))) ? cJSON_GetArrayItem(alvis__item(im->json, "bufferViews"), (int)view) : NULL;
    if (!bv) return alvis__import_err(im, ALVIS_E_PARSE, "%s: buffer view %ld out of range", what, view);
    st = alvis__buffer(im, b, alvis__index(bv, "buffer", -2), &data, &size);
    if (st != ALVIS_OK) return st;
    offset = alvis__index(a, "byteOffset", 0);
    voff = (uint64_t)alvis__index(bv, "byteOffset", 0);
    vlen = (uint64_t)alvis__index(bv, "byteLength", -2);
    stride = (uint64_t)alvis__index(bv, "byteStride", 0);
    if (stride == 0) stride = (uint64_t)(csize * nc);
    need = (uint64_t)offset + stride * (uint64_t)(count_l - 1) + (uint64_t)(csize * nc);
    if (offset < 0 || alvis__index(bv, "byteOffset", 0) < 0 || alvis__index(bv, "byteLength", -2) < 0 ||
        alvis__index(bv, "byteStride", 0) < 0 || voff + vlen > size || need > vlen)
        return alvis__import_err(im, ALVIS_E_PARSE, "%s: accessor %ld reaches past its buffer", what, acc);
    for (e = 0; e < *count; e++) {
        const unsigned char *p = data + voff + (uint64_t)offset + stride * e;
        for (k = 0; k < nc; k++) {
            const unsigned char *q = p + k * csize;
            float v;
            switch (ctype) {
            case 5126: memcpy(&v, q, 4); break;
            case 5120: v = (float)(signed char)q[0] / 127.0f; v = v < -1.0f ? -1.0f : v; break;
            case 5121: v = (float)q[0] / 255.0f; break;
            case 5122: { int16_t x; memcpy(&x, q, 2); v = (float)x / 32767.0f; v = v < -1.0f ? -1.0f : v; } break;
            default: { uint16_t x; memcpy(&x, q, 2); v = (float)x / 65535.0f; } break;
            }
            (*dest)[(size_t)e * (size_t)nc + (size_t)k] = v;
        }
    }
    return ALVIS_OK;
}

/* Rest TRS (or matrix) of glTF node j into dest. */
static void alvis__rest_node(const cJSON *jn, alvis_anim_node *dest) {
    const cJSON *m = alvis__item(jn, "matrix"), *t = alvis__item(jn, "translation"),
                *r = alvis__item(jn, "rotation"), *s = alvis__item(jn, "scale");
    int k;
    dest->rotation[3] = 1.0f;
    dest->scale[0] = dest->scale[1] = dest->scale[2] = 1.0f;
    if (cJSON_IsArray(m) && cJSON_GetArraySize(m) == 16) {
        dest->has_matrix = 1;
        for (k = 0; k < 16; k++) dest->matrix[k] = (float)cJSON_GetArrayItem(m, k)->valuedouble;
        return;
    }
    if (cJSON_IsArray(t) && cJSON_GetArraySize(t) == 3)
        for (k = 0; k < 3; k++) dest->translation[k] = (float)cJSON_GetArrayItem(t, k)->valuedouble;
    if (cJSON_IsArray(r) && cJSON_GetArraySize(r) == 4)
        for (k = 0; k < 4; k++) dest->rotation[k] = (float)cJSON_GetArrayItem(r, k)->valuedouble;
    if (cJSON_IsArray(s) && cJSON_GetArraySize(s) == 3)
        for (k = 0; k < 3; k++) dest->scale[k] = (float)cJSON_GetArrayItem(s, k)->valuedouble;
}

typedef struct alvis__node_map {
    alvis_anim_node *nodes;   /* depth-first, as alvis__walk numbers the aiNodes */
    int32_t *dfs_of_gltf;     /* per glTF node: its depth-first index, or -1 */
    uint32_t count, capacity;
    int gltf_count, mismatch;
    int32_t camera_node;
} alvis__node_map;

/* Walks assimp's tree and the glTF nodes together (assimp 5.2 keeps glTF's child order and
 * makes the single root node the tree's root, or adds a "ROOT" above several); any difference
 * in child counts or names is a mismatch. j = -1 is assimp's added root. */
static void alvis__map_nodes(alvis__import *im, alvis__node_map *mp, const struct aiNode *a, int j,
                             int32_t parent, const cJSON *kids) {
    const cJSON *jn = j >= 0 ? cJSON_GetArrayItem(alvis__item(im->json, "nodes"), j) : NULL, *name, *ch;
    uint32_t me = mp->count++, i = 0;
    if (me >= mp->capacity) {
        mp->mismatch = 1;
        return;
    }
    memset(&mp->nodes[me], 0, sizeof mp->nodes[me]);
    mp->nodes[me].parent = parent;
    mp->nodes[me].rotation[3] = 1.0f;
    mp->nodes[me].scale[0] = mp->nodes[me].scale[1] = mp->nodes[me].scale[2] = 1.0f;
    if (jn) {
        alvis__rest_node(jn, &mp->nodes[me]);
        mp->dfs_of_gltf[j] = (int32_t)me;
        kids = alvis__item(jn, "children");
        name = alvis__item(jn, "name");
        if (cJSON_IsString(name) && name->valuestring[0] &&
            strncmp(name->valuestring, a->mName.data, sizeof a->mName.data))
            mp->mismatch = 1;
        if (mp->camera_node < 0 && im->ai->mNumCameras && im->ai->mCameras[0] &&
            a->mName.length == im->ai->mCameras[0]->mName.length &&
            !memcmp(a->mName.data, im->ai->mCameras[0]->mName.data, a->mName.length))
            mp->camera_node = (int32_t)me;
    }
    if ((int)a->mNumChildren != (cJSON_IsArray(kids) ? cJSON_GetArraySize(kids) : 0)) {
        mp->mismatch = 1;
        return;
    }
    cJSON_ArrayForEach(ch, kids) {
        int c = (int)ch->valuedouble;
        if (c < 0 || c >= mp->gltf_count) {
            mp->mismatch = 1;
            return;
        }
        alvis__map_nodes(im, mp, a->mChildren[i++], c, (int32_t)me, NULL);
        if (mp->mismatch) return;
    }
}

static alvis_status alvis__channel_problem(alvis__import *im, alvis_status st, uint32_t c) {
    switch (st) {
    case ALVIS_E_PARSE: return alvis__import_err(im, ALVIS_E_PARSE, "animation 0 channel %u: key times are not increasing", c);
    case ALVIS_E_NON_FINITE: return alvis__import_err(im, ALVIS_E_PARSE, "animation 0 channel %u: non-finite key (NaN or infinity)", c);
    default:
        if (c == UINT32_MAX) return alvis__import_err(im, ALVIS_E_PARSE, "animation 0: bad node tree");
        return alvis__import_err(im, ALVIS_E_PARSE, "animation 0 channel %u: targets a node given by a matrix, or has no keys", c);
    }
}

/* One channel of animations[0] into sa->channels[sa->anim.channel_count] (skipped: morph target
 * weights, a channel without a node, a node outside the scene's tree). */
static alvis_status alvis__read_channel(alvis__import *im, alvis__gltf_bufs *b, alvis__node_map *mp,
                                        const cJSON *jan, int ci, alvis_scene_anim *sa) {
    const cJSON *ch = cJSON_GetArrayItem(alvis__item(jan, "channels"), ci);
    const cJSON *samplers = alvis__item(jan, "samplers"), *target = alvis__item(ch, "target"), *js, *path, *interp;
    long si = alvis__index(ch, "sampler", -2), node = alvis__index(target, "node", -1);
    int nsamp = cJSON_IsArray(samplers) ? cJSON_GetArraySize(samplers) : 0, pth, mode, ic, oc;
    float *in = NULL, *out = NULL;
    uint32_t nin = 0, nout = 0, per;
    alvis_anim_channel *c = &sa->channels[sa->anim.channel_count];
    alvis_status st;
    char what[64];
    snprintf(what, sizeof what, "animation 0 channel %d", ci);
    if (si < 0 || si >= nsamp) return alvis__import_err(im, ALVIS_E_PARSE, "%s: sampler %ld out of range (%d samplers)", what, si, nsamp);
    if (node == -2 || node >= mp->gltf_count) return alvis__import_err(im, ALVIS_E_PARSE, "%s: target node out of range", what);
    path = alvis__item(target, "path");
    if (!cJSON_IsString(path)) return alvis__import_err(im, ALVIS_E_PARSE, "%s: no target path", what);
    pth = !strcmp(path->valuestring, "translation") ? ALVIS_ANIM_TRANSLATION : !strcmp(path->valuestring, "rotation") ? ALVIS_ANIM_ROTATION : !strcmp(path->valuestring, "scale") ? ALVIS_ANIM_SCALE : -1;
    if (pth < 0 && strcmp(path->valuestring, "weights")) return alvis__import_err(im, ALVIS_E_PARSE, "%s: unknown target path '%s'", what, path->valuestring);
    if (pth < 0 || node < 0 || mp->dfs_of_gltf[node] < 0) return ALVIS_OK;
    js = cJSON_GetArrayItem(samplers, (int)si);
    interp = alvis__item(js, "interpolation");
    mode = !interp ? ALVIS_ANIM_LINEAR : !cJSON_IsString(interp) ? -1 : !strcmp(interp->valuestring, "LINEAR") ? ALVIS_ANIM_LINEAR : !strcmp(interp->valuestring, "STEP") ? ALVIS_ANIM_STEP : !strcmp(interp->valuestring, "CUBICSPLINE") ? ALVIS_ANIM_CUBICSPLINE : -1;
    if (mode < 0) return alvis__import_err(im, ALVIS_E_PARSE, "%s: unknown interpolation", what);
    st = alvis__accessor(im, b, alvis__index(js, "input", -2), what, &in, &nin, &ic);
    if (st == ALVIS_OK) st = alvis__accessor(im, b, alvis__index(js, "output", -2), what, &out, &nout, &oc);
    if (st == ALVIS_OK && ic != 1) st = alvis__import_err(im, ALVIS_E_PARSE, "%s: input times are not SCALAR", what);
    if (st == ALVIS_OK && oc != alvis_anim_components(pth))
        st = alvis__import_err(im, ALVIS_E_PARSE, "%s: output has %d components, %s needs %d", what, oc, path->valuestring, alvis_anim_components(pth));
    per = mode == ALVIS_ANIM_CUBICSPLINE ? 3u : 1u;
    if (st == ALVIS_OK && (uint64_t)nout != (uint64_t)nin * per)
        st = alvis__import_err(im, ALVIS_E_PARSE, "%s: output has %u values for %u key times%s", what, nout, nin, per == 3 ? " (CUBICSPLINE needs 3 each)" : "");
    if (st == ALVIS_OK) {
        float *block = (float *)malloc(((size_t)nin + (size_t)nout * (size_t)oc) * sizeof(float));
        if (!block) st = alvis__import_err(im, ALVIS_E_NO_MEMORY, "out of memory");
        else {
            memcpy(block, in, (size_t)nin * sizeof(float));
            memcpy(block + nin, out, (size_t)nout * (size_t)oc * sizeof(float));
            sa->keys[sa->anim.channel_count] = block;
            c->node = (uint32_t)mp->dfs_of_gltf[node];
            c->path = pth;
            c->interpolation = mode;
            c->key_count = nin;
            c->times = block;
            c->values = block + nin;
            sa->anim.channel_count++;
        }
    }
    free(in);
    free(out);
    return st;
}

/* Binds the scene's meshes and camera to the animation's nodes, keeps the rest geometry, marks
 * moving meshes dynamic, and checks that the node tree reproduces assimp's transforms. */
static alvis_status alvis__bind_anim(alvis__import *im, alvis__node_map *mp, alvis_scene_anim *sa) {
    alvis_scene *sc = im->sc;
    alvis_anim_trs *trs = (alvis_anim_trs *)calloc(mp->count, sizeof *trs);
    float *world = (float *)calloc((size_t)mp->count * 16, sizeof(float));
    alvis_animation rest = sa->anim;
    uint32_t m;
    int k;
    sa->mesh_count = sc->mesh_count;
    sa->vertex_count = sc->vertex_count;
    sa->mesh_node = (int32_t *)calloc(sc->mesh_count + 1u, sizeof(int32_t));
    sa->rest_world = (float *)calloc((size_t)sc->mesh_count * 16 + 1, sizeof(float));
    sa->delta = (float *)calloc((size_t)sc->mesh_count * 16 + 1, sizeof(float));
    sa->last_delta = (float *)calloc((size_t)sc->mesh_count * 16 + 1, sizeof(float));
    sa->rest_positions = (float *)malloc(((size_t)sc->vertex_count * 3 + 1) * sizeof(float));
    sa->rest_normals = (float *)malloc(((size_t)sc->vertex_count * 3 + 1) * sizeof(float));
    sa->moving = (uint8_t *)calloc(mp->count + 1u, 1);
    sa->trs = trs;
    sa->world = world;
    if (!trs || !world || !sa->mesh_node || !sa->rest_world || !sa->delta || !sa->last_delta ||
        !sa->rest_positions || !sa->rest_normals || !sa->moving)
        return alvis__import_err(im, ALVIS_E_NO_MEMORY, "out of memory");
    memcpy(sa->mesh_node, im->mesh_node, sc->mesh_count * sizeof(int32_t));
    for (m = 0; m < sc->mesh_count; m++) memcpy(sa->rest_world + (size_t)m * 16, sc->meshes[m].world, 64);
    memcpy(sa->rest_positions, sc->positions, (size_t)sc->vertex_count * 3 * sizeof(float));
    memcpy(sa->rest_normals, sc->normals, (size_t)sc->vertex_count * 3 * sizeof(float));
    alvis_anim_moving_nodes(&sa->anim, sa->moving);
    /* the rest pose (no channels) must give assimp's global transforms */
    rest.channel_count = 0;
    alvis_anim_pose(&rest, 0.0f, trs, world);
    for (m = 0; m < sc->mesh_count; m++) {
        const float *w, *r = sc->meshes[m].world;
        float scale = 1.0f;
        if (sa->mesh_node[m] < 0 || (uint32_t)sa->mesh_node[m] >= mp->count)
            return alvis__import_err(im, ALVIS_E_PARSE, "animation: mesh '%s' has no node", sc->meshes[m].name);
        w = world + (size_t)sa->mesh_node[m] * 16;
        for (k = 0; k < 16; k++) scale = fmaxf(scale, fabsf(r[k]));
        for (k = 0; k < 16; k++)
            if (!(fabsf(w[k] - r[k]) <= 1e-4f * scale))
                return alvis__import_err(im, ALVIS_E_PARSE, "animation: node transforms of mesh '%s' differ from assimp's (cannot match the node tree)", sc->meshes[m].name);
        if (sa->moving[sa->mesh_node[m]]) sc->meshes[m].dynamic = 1;
    }
    sa->bind.mesh_node = sa->mesh_node;
    sa->bind.rest_world = sa->rest_world;
    sa->bind.rest_positions = sa->rest_positions;
    sa->bind.rest_normals = sa->rest_normals;
    memcpy(sa->bind.rest_bounds_min, sc->bounds_min, sizeof sc->bounds_min);
    memcpy(sa->bind.rest_bounds_max, sc->bounds_max, sizeof sc->bounds_max);
    sa->bind.camera_node = mp->camera_node;
    sa->bind.moving = sa->moving;
    return ALVIS_OK;
}

/* Channels of animations[0] into sa (nodes mapped by mp), validated. */
static alvis_status alvis__read_channels(alvis__import *im, alvis__gltf_bufs *b, alvis__node_map *mp,
                                         alvis_scene_anim *sa) {
    const cJSON *jan = cJSON_GetArrayItem(alvis__item(im->json, "animations"), 0);
    int nch = cJSON_GetArraySize(alvis__item(jan, "channels")), i;
    alvis_status st = ALVIS_OK;
    uint32_t bad;
    sa->anim.channels = sa->channels;
    for (i = 0; i < nch && st == ALVIS_OK; i++) st = alvis__read_channel(im, b, mp, jan, i, sa);
    if (st != ALVIS_OK) return st;
    st = alvis_anim_validate(&sa->anim, &bad);
    return st == ALVIS_OK ? st : alvis__channel_problem(im, st, bad);
}

static int alvis__channel_count(const cJSON *json) {
    const cJSON *anims = alvis__item(json, "animations"), *ch;
    if (!cJSON_IsArray(anims) || cJSON_GetArraySize(anims) == 0) return 0;
    ch = alvis__item(cJSON_GetArrayItem(anims, 0), "channels");
    return cJSON_IsArray(ch) ? cJSON_GetArraySize(ch) : 0;
}

/* Bad animation data is refused before assimp sees it (its validation would reject some of it
 * with messages about its own structures, and accept the rest): animations[0] read against the
 * glTF's own nodes, each a root. */
alvis_status alvis__check_animation(alvis__import *im) {
    const cJSON *nodes = alvis__item(im->json, "nodes"), *jn;
    int nch = alvis__channel_count(im->json), i = 0;
    alvis__node_map mp;
    alvis__gltf_bufs bufs;
    alvis_scene_anim sa;
    alvis_status st;
    if (nch == 0) return ALVIS_OK;
    memset(&mp, 0, sizeof mp);
    memset(&bufs, 0, sizeof bufs);
    memset(&sa, 0, sizeof sa);
    mp.gltf_count = cJSON_IsArray(nodes) ? cJSON_GetArraySize(nodes) : 0;
    mp.nodes = (alvis_anim_node *)calloc((size_t)mp.gltf_count + 1, sizeof *mp.nodes);
    mp.dfs_of_gltf = (int32_t *)malloc(((size_t)mp.gltf_count + 1) * sizeof(int32_t));
    sa.channels = (alvis_anim_channel *)calloc((size_t)nch, sizeof *sa.channels);
    sa.keys = (float **)calloc((size_t)nch, sizeof *sa.keys);
    if (!mp.nodes || !mp.dfs_of_gltf || !sa.channels || !sa.keys) {
        st = alvis__import_err(im, ALVIS_E_NO_MEMORY, "out of memory");
    } else {
        cJSON_ArrayForEach(jn, nodes) {
            mp.nodes[i].parent = -1;
            alvis__rest_node(jn, &mp.nodes[i]);
            mp.dfs_of_gltf[i] = i;
            i++;
        }
        sa.anim.nodes = mp.nodes;
        sa.anim.node_count = (uint32_t)mp.gltf_count;
        st = alvis__read_channels(im, &bufs, &mp, &sa);
    }
    if (sa.keys)
        for (i = 0; i < (int)sa.anim.channel_count; i++) free(sa.keys[i]);
    free(sa.keys);
    free(sa.channels);
    free(mp.nodes);
    free(mp.dfs_of_gltf);
    alvis__bufs_free(&bufs);
    return st;
}

/* animations[0] of the glTF, bound to the imported scene; *dest NULL when there is none. */
alvis_status alvis__animation(alvis__import *im, alvis_scene_anim **dest) {
    const cJSON *scenes, *jscene, *roots;
    const cJSON *nodes = alvis__item(im->json, "nodes");
    alvis__node_map mp;
    alvis__gltf_bufs bufs;
    alvis_scene_anim *sa = NULL;
    alvis_status st = ALVIS_OK;
    int nch = alvis__channel_count(im->json), i;
    *dest = NULL;
    if (nch == 0) return ALVIS_OK;
    memset(&mp, 0, sizeof mp);
    memset(&bufs, 0, sizeof bufs);
    mp.gltf_count = cJSON_IsArray(nodes) ? cJSON_GetArraySize(nodes) : 0;
    mp.capacity = (uint32_t)im->nnodes;
    mp.camera_node = -1;
    mp.nodes = (alvis_anim_node *)calloc(mp.capacity + 1u, sizeof *mp.nodes);
    mp.dfs_of_gltf = (int32_t *)malloc(((size_t)mp.gltf_count + 1) * sizeof(int32_t));
    sa = (alvis_scene_anim *)calloc(1, sizeof *sa);
    if (sa) {
        sa->channels = (alvis_anim_channel *)calloc((size_t)nch, sizeof *sa->channels);
        sa->keys = (float **)calloc((size_t)nch, sizeof *sa->keys);
    }
    if (!mp.nodes || !mp.dfs_of_gltf || !sa || !sa->channels || !sa->keys) {
        st = alvis__import_err(im, ALVIS_E_NO_MEMORY, "out of memory");
        goto out;
    }
    snprintf(sa->path, sizeof sa->path, "%s", im->path);
    for (i = 0; i < mp.gltf_count; i++) mp.dfs_of_gltf[i] = -1;
    scenes = alvis__item(im->json, "scenes");
    jscene = cJSON_GetArrayItem(scenes, (int)(alvis__index(im->json, "scene", 0) < 0 ? 0 : alvis__index(im->json, "scene", 0)));
    roots = alvis__item(jscene, "nodes");
    if (cJSON_IsArray(roots) && cJSON_GetArraySize(roots) == 1 && cJSON_IsNumber(cJSON_GetArrayItem(roots, 0)) &&
        (int)cJSON_GetArrayItem(roots, 0)->valuedouble >= 0 && (int)cJSON_GetArrayItem(roots, 0)->valuedouble < mp.gltf_count)
        alvis__map_nodes(im, &mp, im->ai->mRootNode, (int)cJSON_GetArrayItem(roots, 0)->valuedouble, -1, NULL);
    else
        alvis__map_nodes(im, &mp, im->ai->mRootNode, -1, -1, roots);
    if (mp.mismatch || mp.count != mp.capacity) {
        st = alvis__import_err(im, ALVIS_E_PARSE, "animation: assimp's node tree does not match the glTF nodes");
        goto out;
    }
    sa->nodes = mp.nodes;
    mp.nodes = NULL;
    sa->anim.nodes = sa->nodes;
    sa->anim.node_count = mp.count;
    st = alvis__read_channels(im, &bufs, &mp, sa);
    if (st != ALVIS_OK) goto out;
    if (sa->anim.channel_count == 0) goto out; /* only morph weights: nothing moves */
    st = alvis__bind_anim(im, &mp, sa);
    if (st != ALVIS_OK) goto out;
    *dest = sa;
    sa = NULL;
out:
    alvis_scene_anim_free(sa);
    free(mp.nodes);
    free(mp.dfs_of_gltf);
    alvis__bufs_free(&bufs);
    return st;
}
