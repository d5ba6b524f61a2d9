/* alvis platform: scene import through assimp (glTF 2.0 .gltf/.glb, OBJ/MTL) into a heap-owned
 * alvis_scene.
 *
 * The node hierarchy is walked here (no aiProcess_PreTransformVertices, so mesh names and node
 * transforms survive): positions get the node's global transform, normals its inverse
 * transpose, and a mirroring transform flips the winding so front faces stay front faces.
 * What assimp 5.2 gets wrong or drops is fixed from the file itself: KHR_materials_emissive_
 * strength is read from the glTF JSON with cJSON, the camera comes from its node's global
 * transform alone and yfov = mHorizontalFOV / mAspect, and uv v is flipped back to glTF's
 * top-left origin (aiProcess_FlipUVs). */
#define _POSIX_C_SOURCE 200809L
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <assimp/cimport.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <cJSON.h>
#include <libavutil/base64.h>

#include "alvis_anim.h"
#include "alvis_io.h"
#include "alvis_vpl.h"
#include "scene_anim_internal.h"

/* Absurd sizes are refused before anything is allocated. */
#define ALVIS__MAX_TRIANGLES 50000000u
#define ALVIS__MAX_VERTICES 150000000u
#define ALVIS__MAX_MESHES 1000000u
#define ALVIS__MAX_NODE_DEPTH 256
#define ALVIS__SCENE_FILE_MAX ((long)1 << 30)

typedef struct alvis__import {
    const struct aiScene *ai;
    const char *path;
    char dir[4096];  /* the scene's folder, with a trailing '/', or "" */
    alvis_scene *sc; /* being filled */
    char *err;
    size_t errlen;
    /* image cache: one entry per distinct texture reference */
    char **image_keys;
    cJSON *json;                     /* the glTF document (NULL for other formats) */
    uint64_t nverts, ntris, nmeshes; /* counting pass */
    uint64_t nnodes;
    int too_deep;
    /* animation: the depth-first index of each aiNode as the walk meets it, per mesh */
    uint32_t dfs_next;
    int32_t *mesh_node;
} alvis__import;

static alvis_status alvis__err(alvis__import *im, alvis_status st, const char *fmt, ...) {
    if (im->err && im->errlen) {
        va_list ap;
        int n = snprintf(im->err, im->errlen, "%s: ", im->path);
        if (n >= 0 && (size_t)n < im->errlen) {
            char *p;
            va_start(ap, fmt);
            vsnprintf(im->err + n, im->errlen - (size_t)n, fmt, ap);
            va_end(ap);
            for (p = im->err; *p; p++)
                if (*p == '\n' || *p == '\r') *p = ' '; /* one line, whatever assimp says */
        }
    }
    return st;
}

static void alvis__copy_name(char *dest, const struct aiString *s) {
    size_t n = s ? s->length : 0;
    if (n >= ALVIS_NAME_MAX) n = ALVIS_NAME_MAX - 1;
    if (n) memcpy(dest, s->data, n);
    dest[n] = 0;
}

/* ---- glTF JSON: KHR_materials_emissive_strength ---- */

static unsigned char *alvis__read_file(const char *path, long *n_out) {
    FILE *f = fopen(path, "rb");
    long n;
    unsigned char *buf;
    if (!f) return NULL;
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || n > ALVIS__SCENE_FILE_MAX ||
        fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return NULL;
    }
    buf = (unsigned char *)malloc((size_t)n + 1);
    if (buf && n > 0 && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    if (buf) buf[n] = 0;
    fclose(f);
    *n_out = n;
    return buf;
}

static uint32_t alvis__le32(const unsigned char *p) {
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* The glTF JSON document of a .gltf or .glb file, or NULL if the file is neither. */
static cJSON *alvis__gltf_json(const char *path) {
    long n = 0;
    unsigned char *buf = alvis__read_file(path, &n);
    cJSON *root = NULL;
    if (!buf) return NULL;
    if (n >= 20 && !memcmp(buf, "glTF", 4)) {
        uint32_t len0 = alvis__le32(buf + 12), type0 = alvis__le32(buf + 16);
        if (type0 == 0x4E4F534Au && len0 <= (uint32_t)(n - 20))
            root = cJSON_ParseWithLength((const char *)buf + 20, len0);
    } else {
        long i = 0;
        while (i < n && isspace(buf[i])) i++;
        if (i < n && buf[i] == '{') root = cJSON_ParseWithLength((const char *)buf, (size_t)n);
    }
    free(buf);
    return root;
}

static int alvis__is_gltf(const char *path) {
    const char *dot = strrchr(path, '.');
    if (!dot) return 0;
    return !strcmp(dot, ".gltf") || !strcmp(dot, ".glb") || !strcmp(dot, ".GLTF") ||
           !strcmp(dot, ".GLB");
}

static double alvis__emissive_strength_of(const cJSON *jm) {
    const cJSON *ext = cJSON_GetObjectItemCaseSensitive(jm, "extensions");
    const cJSON *es = cJSON_GetObjectItemCaseSensitive(ext, "KHR_materials_emissive_strength");
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(es, "emissiveStrength");
    if (cJSON_IsNumber(v) && isfinite(v->valuedouble) && v->valuedouble >= 0.0)
        return v->valuedouble;
    return 1.0;
}

/* Strength for assimp material ai_index named `name`. assimp keeps glTF's material order and
 * appends its default material, so index i is glTF material i when the names agree; otherwise
 * the material is looked up by name (a material that matches nothing gets 1). */
static double alvis__emissive_strength(const cJSON *root, unsigned ai_index, const char *name) {
    const cJSON *mats = cJSON_GetObjectItemCaseSensitive(root, "materials");
    const cJSON *jm, *jn;
    int n = cJSON_IsArray(mats) ? cJSON_GetArraySize(mats) : 0;
    if ((int)ai_index < n) {
        jm = cJSON_GetArrayItem(mats, (int)ai_index);
        jn = cJSON_GetObjectItemCaseSensitive(jm, "name");
        if (!cJSON_IsString(jn) || !name[0] || !strncmp(jn->valuestring, name, ALVIS_NAME_MAX - 1))
            return alvis__emissive_strength_of(jm);
    }
    if (!name[0]) return 1.0;
    cJSON_ArrayForEach(jm, mats) {
        jn = cJSON_GetObjectItemCaseSensitive(jm, "name");
        if (cJSON_IsString(jn) && !strncmp(jn->valuestring, name, ALVIS_NAME_MAX - 1))
            return alvis__emissive_strength_of(jm);
    }
    return 1.0;
}

/* ---- textures ---- */

static float alvis__srgb8(unsigned v) {
    double c = v / 255.0;
    return (float)(c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4));
}

/* Percent-decodes a URI path into dest (glTF URIs may escape spaces and the like). */
static void alvis__uri_decode(const char *s, char *dest, size_t cap) {
    size_t o = 0;
    while (*s && o + 1 < cap) {
        if (s[0] == '%' && isxdigit((unsigned char)s[1]) && isxdigit((unsigned char)s[2])) {
            char hex[3] = {s[1], s[2], 0};
            dest[o++] = (char)strtol(hex, NULL, 16);
            s += 3;
        } else {
            dest[o++] = *s++;
        }
    }
    dest[o] = 0;
}

static alvis_status alvis__load_texture(alvis__import *im, const char *ref, alvis_image *dest) {
    const struct aiScene *ai = im->ai;
    const struct aiTexture *tex = NULL;
    unsigned i;
    char local[256];
    alvis_status st;
    if (ref[0] == '*') {
        char *end;
        long k = strtol(ref + 1, &end, 10);
        if (*end || k < 0 || (unsigned long)k >= ai->mNumTextures)
            return alvis__err(im, ALVIS_E_PARSE, "texture reference '%s' out of range", ref);
        tex = ai->mTextures[k];
    } else {
        const char *base = strrchr(ref, '/');
        base = base ? base + 1 : ref;
        for (i = 0; i < ai->mNumTextures && !tex; i++) {
            const char *fn = ai->mTextures[i]->mFilename.data;
            const char *fb = strrchr(fn, '/');
            fb = fb ? fb + 1 : fn;
            if (ai->mTextures[i]->mFilename.length && !strcmp(fb, base)) tex = ai->mTextures[i];
        }
    }
    if (tex) {
        snprintf(local, sizeof local, "%s (embedded texture %s)", im->path, ref);
        if (tex->mHeight == 0) {
            if (!tex->pcData || tex->mWidth == 0)
                return alvis__err(im, ALVIS_E_PARSE, "embedded texture %s is empty", ref);
            st = alvis_image_decode_memory(tex->pcData, tex->mWidth, local, 1, dest, im->err,
                                           im->errlen);
            return st;
        }
        /* uncompressed BGRA8 texels */
        if (tex->mWidth > 16384 || tex->mHeight > 16384)
            return alvis__err(im, ALVIS_E_LIMIT, "embedded texture %s too large", ref);
        dest->rgb = (float *)malloc((size_t)tex->mWidth * tex->mHeight * 3 * sizeof(float));
        if (!dest->rgb) return alvis__err(im, ALVIS_E_NO_MEMORY, "out of memory");
        dest->width = (int)tex->mWidth;
        dest->height = (int)tex->mHeight;
        for (i = 0; i < tex->mWidth * tex->mHeight; i++) {
            dest->rgb[i * 3 + 0] = alvis__srgb8(tex->pcData[i].r);
            dest->rgb[i * 3 + 1] = alvis__srgb8(tex->pcData[i].g);
            dest->rgb[i * 3 + 2] = alvis__srgb8(tex->pcData[i].b);
        }
        return ALVIS_OK;
    }
    {
        char dec[4096], full[8192];
        alvis__uri_decode(ref, dec, sizeof dec);
        if (dec[0] == '/' || !strncmp(dec, "file:", 5) || !im->dir[0])
            snprintf(full, sizeof full, "%s", dec);
        else
            snprintf(full, sizeof full, "%s%s", im->dir, dec);
        if (!strncmp(dec, "data:", 5))
            return alvis__err(im, ALVIS_E_UNSUPPORTED, "texture data URI not decoded by assimp");
        st = alvis_image_load(full, 1, dest, im->err, im->errlen);
        return st;
    }
}

/* Index of the scene image for a material texture slot, loading it once; -1 if none. */
static alvis_status alvis__texture(alvis__import *im, const struct aiMaterial *m,
                                   enum aiTextureType type, int *index) {
    struct aiString p;
    alvis_scene *sc = im->sc;
    uint32_t i;
    alvis_status st;
    *index = -1;
    if (aiGetMaterialTextureCount(m, type) == 0) return ALVIS_OK;
    if (aiGetMaterialTexture(m, type, 0, &p, NULL, NULL, NULL, NULL, NULL, NULL) != aiReturn_SUCCESS ||
        p.length == 0)
        return ALVIS_OK;
    for (i = 0; i < sc->image_count; i++)
        if (!strcmp(im->image_keys[i], p.data)) {
            *index = (int)i;
            return ALVIS_OK;
        }
    if (sc->image_count >= sc->image_capacity)
        return alvis__err(im, ALVIS_E_CAPACITY, "too many textures");
    st = alvis__load_texture(im, p.data, &sc->images[sc->image_count]);
    if (st != ALVIS_OK) return st;
    im->image_keys[sc->image_count] = strdup(p.data);
    if (!im->image_keys[sc->image_count]) {
        alvis_image_free(&sc->images[sc->image_count]);
        return alvis__err(im, ALVIS_E_NO_MEMORY, "out of memory");
    }
    *index = (int)sc->image_count++;
    return ALVIS_OK;
}

static alvis_status alvis__materials(alvis__import *im) {
    const struct aiScene *ai = im->ai;
    alvis_scene *sc = im->sc;
    const cJSON *json = im->json;
    alvis_status st = ALVIS_OK;
    unsigned i;
    for (i = 0; i < ai->mNumMaterials && st == ALVIS_OK; i++) {
        const struct aiMaterial *m = ai->mMaterials[i];
        alvis_material *d = &sc->materials[i];
        struct aiString name;
        struct aiColor4D c;
        int two = 0;
        double strength = 1.0;
        memset(d, 0, sizeof *d);
        if (aiGetMaterialString(m, AI_MATKEY_NAME, &name) == aiReturn_SUCCESS)
            alvis__copy_name(d->name, &name);
        d->base_color[0] = d->base_color[1] = d->base_color[2] = 1.0f;
        if (aiGetMaterialColor(m, AI_MATKEY_BASE_COLOR, &c) == aiReturn_SUCCESS ||
            aiGetMaterialColor(m, AI_MATKEY_COLOR_DIFFUSE, &c) == aiReturn_SUCCESS) {
            d->base_color[0] = c.r;
            d->base_color[1] = c.g;
            d->base_color[2] = c.b;
        }
        if (aiGetMaterialColor(m, AI_MATKEY_COLOR_EMISSIVE, &c) == aiReturn_SUCCESS) {
            d->emissive[0] = c.r;
            d->emissive[1] = c.g;
            d->emissive[2] = c.b;
        }
        if (json) strength = alvis__emissive_strength(json, i, d->name);
        d->emissive[0] = (float)(d->emissive[0] * strength);
        d->emissive[1] = (float)(d->emissive[1] * strength);
        d->emissive[2] = (float)(d->emissive[2] * strength);
        if (aiGetMaterialIntegerArray(m, AI_MATKEY_TWOSIDED, &two, NULL) == aiReturn_SUCCESS)
            d->double_sided = two != 0;
        st = alvis__texture(im, m, aiTextureType_BASE_COLOR, &d->base_color_image);
        if (st == ALVIS_OK && d->base_color_image < 0)
            st = alvis__texture(im, m, aiTextureType_DIFFUSE, &d->base_color_image);
        if (st == ALVIS_OK) st = alvis__texture(im, m, aiTextureType_EMISSIVE, &d->emissive_image);
        sc->material_count = i + 1;
    }
    return st;
}

/* glTF external buffers must exist and hold their byteLength: checked here, before assimp,
 * because assimp 5.2 leaks its file stream when it rejects a short buffer. */
static alvis_status alvis__check_buffers(alvis__import *im) {
    const cJSON *bufs = cJSON_GetObjectItemCaseSensitive(im->json, "buffers"), *b;
    cJSON_ArrayForEach(b, bufs) {
        const cJSON *uri = cJSON_GetObjectItemCaseSensitive(b, "uri");
        const cJSON *len = cJSON_GetObjectItemCaseSensitive(b, "byteLength");
        char dec[4096], full[8192];
        FILE *f;
        long n;
        if (!cJSON_IsString(uri) || !strncmp(uri->valuestring, "data:", 5)) continue;
        alvis__uri_decode(uri->valuestring, dec, sizeof dec);
        if (dec[0] == '/' || !im->dir[0]) snprintf(full, sizeof full, "%s", dec);
        else snprintf(full, sizeof full, "%s%s", im->dir, dec);
        f = fopen(full, "rb");
        if (!f) return alvis__err(im, ALVIS_E_IO, "buffer '%s' cannot be opened (%s)", dec, strerror(errno));
        n = (fseek(f, 0, SEEK_END) == 0) ? ftell(f) : -1;
        fclose(f);
        if (n < 0) return alvis__err(im, ALVIS_E_IO, "buffer '%s' cannot be read", dec);
        if (cJSON_IsNumber(len) && (double)n < len->valuedouble)
            return alvis__err(im, ALVIS_E_PARSE, "buffer '%s' has %ld bytes, byteLength says %.0f", dec,
                              n, len->valuedouble);
    }
    return ALVIS_OK;
}

/* ---- the glTF node tree, checked before assimp walks it (issue: assimp recurses per level and
 * overflows the stack near 20,000 levels) ---- */

/* Every node reachable from the scene's roots (or from the parentless nodes) at most once, and
 * no deeper than ALVIS__MAX_NODE_DEPTH: breadth-first with an explicit queue, no recursion. */
static alvis_status alvis__check_node_tree(alvis__import *im) {
    const cJSON *nodes = cJSON_GetObjectItemCaseSensitive(im->json, "nodes"), *nd;
    int n = cJSON_IsArray(nodes) ? cJSON_GetArraySize(nodes) : 0, i, head = 0, tail = 0;
    int *depth, *queue, *has_parent;
    const cJSON **byindex;
    alvis_status st = ALVIS_OK;
    if (n <= 0) return ALVIS_OK;
    depth = (int *)calloc((size_t)n, sizeof(int));
    queue = (int *)calloc((size_t)n, sizeof(int));
    has_parent = (int *)calloc((size_t)n, sizeof(int));
    byindex = (const cJSON **)calloc((size_t)n, sizeof(*byindex));
    if (!depth || !queue || !has_parent || !byindex) {
        st = alvis__err(im, ALVIS_E_NO_MEMORY, "out of memory for %d nodes", n);
        goto out;
    }
    i = 0;
    cJSON_ArrayForEach(nd, nodes) byindex[i++] = nd;
    for (i = 0; i < n && st == ALVIS_OK; i++) {
        const cJSON *ch, *kids = cJSON_GetObjectItemCaseSensitive(byindex[i], "children");
        cJSON_ArrayForEach(ch, kids) {
            int c = cJSON_IsNumber(ch) ? (int)ch->valuedouble : -1;
            if (!cJSON_IsNumber(ch) || ch->valuedouble != (double)c || c < 0 || c >= n) {
                st = alvis__err(im, ALVIS_E_PARSE, "node %d has a child index out of range", i);
                break;
            }
            if (has_parent[c]++ || c == i) {
                st = alvis__err(im, ALVIS_E_PARSE, "node %d has two parents or is its own ancestor", c);
                break;
            }
        }
    }
    for (i = 0; i < n && st == ALVIS_OK; i++)
        if (!has_parent[i]) {
            queue[tail++] = i;
            depth[i] = 1;
        }
    while (head < tail && st == ALVIS_OK) {
        int p = queue[head++];
        const cJSON *ch, *kids = cJSON_GetObjectItemCaseSensitive(byindex[p], "children");
        if (depth[p] > ALVIS__MAX_NODE_DEPTH) {
            st = alvis__err(im, ALVIS_E_LIMIT, "node hierarchy deeper than %d", ALVIS__MAX_NODE_DEPTH);
            break;
        }
        cJSON_ArrayForEach(ch, kids) {
            int c = (int)ch->valuedouble;
            depth[c] = depth[p] + 1;
            queue[tail++] = c;
        }
    }
    /* a node never reached sits on a cycle of parents (every node has at most one) */
    if (st == ALVIS_OK && tail < n)
        st = alvis__err(im, ALVIS_E_PARSE, "node hierarchy has a cycle");
out:
    free(depth);
    free(queue);
    free(has_parent);
    free(byindex);
    return st;
}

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
        if (!b->data || !b->size) return alvis__err(im, ALVIS_E_NO_MEMORY, "out of memory");
    }
    if (i < 0 || i >= b->count) return alvis__err(im, ALVIS_E_PARSE, "animation: buffer %ld out of range", i);
    if (!b->data[i]) {
        jb = cJSON_GetArrayItem(bufs, (int)i);
        uri = alvis__item(jb, "uri");
        if (cJSON_IsString(uri) && !strncmp(uri->valuestring, "data:", 5)) {
            const char *comma = strchr(uri->valuestring, ',');
            size_t n = comma ? strlen(comma + 1) : 0;
            int got;
            if (!comma || n > (size_t)INT32_MAX) return alvis__err(im, ALVIS_E_PARSE, "buffer %ld: bad data URI", i);
            b->data[i] = (unsigned char *)malloc(n / 4 * 3 + 4);
            if (!b->data[i]) return alvis__err(im, ALVIS_E_NO_MEMORY, "out of memory");
            got = av_base64_decode(b->data[i], comma + 1, (int)(n / 4 * 3 + 4));
            if (got < 0) return alvis__err(im, ALVIS_E_PARSE, "buffer %ld: bad base64 data", i);
            b->size[i] = (size_t)got;
        } else if (cJSON_IsString(uri)) {
            char dec[4096], full[8192];
            long n = 0;
            alvis__uri_decode(uri->valuestring, dec, sizeof dec);
            if (dec[0] == '/' || !im->dir[0]) snprintf(full, sizeof full, "%s", dec);
            else snprintf(full, sizeof full, "%s%s", im->dir, dec);
            b->data[i] = alvis__read_file(full, &n);
            if (!b->data[i]) return alvis__err(im, ALVIS_E_IO, "buffer '%s' cannot be read", dec);
            b->size[i] = (size_t)n;
        } else {
            /* GLB: chunk 0 JSON, chunk 1 BIN */
            uint32_t len0, len1;
            if (!b->glb) b->glb = alvis__read_file(im->path, &b->glb_size);
            if (!b->glb || b->glb_size < 20 || memcmp(b->glb, "glTF", 4))
                return alvis__err(im, ALVIS_E_PARSE, "buffer %ld has no uri and no GLB BIN chunk", i);
            len0 = alvis__le32(b->glb + 12);
            if ((uint64_t)len0 + 28 > (uint64_t)b->glb_size)
                return alvis__err(im, ALVIS_E_PARSE, "buffer %ld: no GLB BIN chunk", i);
            len1 = alvis__le32(b->glb + 20 + len0);
            if ((uint64_t)len0 + 28 + len1 > (uint64_t)b->glb_size || alvis__le32(b->glb + 24 + len0) != 0x004E4942u)
                return alvis__err(im, ALVIS_E_PARSE, "buffer %ld: bad GLB BIN chunk", i);
            b->data[i] = (unsigned char *)malloc(len1 ? len1 : 1);
            if (!b->data[i]) return alvis__err(im, ALVIS_E_NO_MEMORY, "out of memory");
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
    if (!a) return alvis__err(im, ALVIS_E_PARSE, "%s: accessor %ld out of range", what, acc);
    type = alvis__item(a, "type");
    ct = alvis__item(a, "componentType");
    nc = !cJSON_IsString(type) ? 0 : !strcmp(type->valuestring, "SCALAR") ? 1 : !strcmp(type->valuestring, "VEC3") ? 3 : !strcmp(type->valuestring, "VEC4") ? 4 : 0;
    ctype = cJSON_IsNumber(ct) ? (long)ct->valuedouble : 0;
    csize = ctype == 5126 ? 4 : (ctype == 5120 || ctype == 5121) ? 1 : (ctype == 5122 || ctype == 5123) ? 2 : 0;
    count_l = alvis__index(a, "count", -2);
    if (!nc || !csize || count_l < 1 || count_l > 100000000L)
        return alvis__err(im, ALVIS_E_PARSE, "%s: accessor %ld has an unusable type, component type or count", what, acc);
    if (alvis__item(a, "sparse")) return alvis__err(im, ALVIS_E_UNSUPPORTED, "%s: sparse accessor %ld is not supported", what, acc);
    *dest = (float *)calloc((size_t)count_l * (size_t)nc, sizeof(float));
    if (!*dest) return alvis__err(im, ALVIS_E_NO_MEMORY, "out of memory");
    *count = (uint32_t)count_l;
    *comps = nc;
    view = alvis__index(a, "bufferView", -1);
    if (view == -1) return ALVIS_OK; /* no buffer view: all zeros (glTF) */
    bv = (view >= 0 && cJSON_IsArray(alvis__item(im->json, "bufferViews"))) ? cJSON_GetArrayItem(alvis__item(im->json, "bufferViews"), (int)view) : NULL;
    if (!bv) return alvis__err(im, ALVIS_E_PARSE, "%s: buffer view %ld out of range", what, view);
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
        return alvis__err(im, ALVIS_E_PARSE, "%s: accessor %ld reaches past its buffer", what, acc);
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
    case ALVIS_E_PARSE: return alvis__err(im, ALVIS_E_PARSE, "animation 0 channel %u: key times are not increasing", c);
    case ALVIS_E_NON_FINITE: return alvis__err(im, ALVIS_E_PARSE, "animation 0 channel %u: non-finite key (NaN or infinity)", c);
    default:
        if (c == UINT32_MAX) return alvis__err(im, ALVIS_E_PARSE, "animation 0: bad node tree");
        return alvis__err(im, ALVIS_E_PARSE, "animation 0 channel %u: targets a node given by a matrix, or has no keys", c);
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
    if (si < 0 || si >= nsamp) return alvis__err(im, ALVIS_E_PARSE, "%s: sampler %ld out of range (%d samplers)", what, si, nsamp);
    if (node == -2 || node >= mp->gltf_count) return alvis__err(im, ALVIS_E_PARSE, "%s: target node out of range", what);
    path = alvis__item(target, "path");
    if (!cJSON_IsString(path)) return alvis__err(im, ALVIS_E_PARSE, "%s: no target path", what);
    pth = !strcmp(path->valuestring, "translation") ? ALVIS_ANIM_TRANSLATION : !strcmp(path->valuestring, "rotation") ? ALVIS_ANIM_ROTATION : !strcmp(path->valuestring, "scale") ? ALVIS_ANIM_SCALE : -1;
    if (pth < 0 && strcmp(path->valuestring, "weights")) return alvis__err(im, ALVIS_E_PARSE, "%s: unknown target path '%s'", what, path->valuestring);
    if (pth < 0 || node < 0 || mp->dfs_of_gltf[node] < 0) return ALVIS_OK;
    js = cJSON_GetArrayItem(samplers, (int)si);
    interp = alvis__item(js, "interpolation");
    mode = !interp ? ALVIS_ANIM_LINEAR : !cJSON_IsString(interp) ? -1 : !strcmp(interp->valuestring, "LINEAR") ? ALVIS_ANIM_LINEAR : !strcmp(interp->valuestring, "STEP") ? ALVIS_ANIM_STEP : !strcmp(interp->valuestring, "CUBICSPLINE") ? ALVIS_ANIM_CUBICSPLINE : -1;
    if (mode < 0) return alvis__err(im, ALVIS_E_PARSE, "%s: unknown interpolation", what);
    st = alvis__accessor(im, b, alvis__index(js, "input", -2), what, &in, &nin, &ic);
    if (st == ALVIS_OK) st = alvis__accessor(im, b, alvis__index(js, "output", -2), what, &out, &nout, &oc);
    if (st == ALVIS_OK && ic != 1) st = alvis__err(im, ALVIS_E_PARSE, "%s: input times are not SCALAR", what);
    if (st == ALVIS_OK && oc != alvis_anim_components(pth))
        st = alvis__err(im, ALVIS_E_PARSE, "%s: output has %d components, %s needs %d", what, oc, path->valuestring, alvis_anim_components(pth));
    per = mode == ALVIS_ANIM_CUBICSPLINE ? 3u : 1u;
    if (st == ALVIS_OK && (uint64_t)nout != (uint64_t)nin * per)
        st = alvis__err(im, ALVIS_E_PARSE, "%s: output has %u values for %u key times%s", what, nout, nin, per == 3 ? " (CUBICSPLINE needs 3 each)" : "");
    if (st == ALVIS_OK) {
        float *block = (float *)malloc(((size_t)nin + (size_t)nout * (size_t)oc) * sizeof(float));
        if (!block) st = alvis__err(im, ALVIS_E_NO_MEMORY, "out of memory");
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
        return alvis__err(im, ALVIS_E_NO_MEMORY, "out of memory");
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
            return alvis__err(im, ALVIS_E_PARSE, "animation: mesh '%s' has no node", sc->meshes[m].name);
        w = world + (size_t)sa->mesh_node[m] * 16;
        for (k = 0; k < 16; k++) scale = fmaxf(scale, fabsf(r[k]));
        for (k = 0; k < 16; k++)
            if (!(fabsf(w[k] - r[k]) <= 1e-4f * scale))
                return alvis__err(im, ALVIS_E_PARSE, "animation: node transforms of mesh '%s' differ from assimp's (cannot match the node tree)", sc->meshes[m].name);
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
static alvis_status alvis__check_animation(alvis__import *im) {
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
        st = alvis__err(im, ALVIS_E_NO_MEMORY, "out of memory");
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
static alvis_status alvis__animation(alvis__import *im, alvis_scene_anim **dest) {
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
        st = alvis__err(im, ALVIS_E_NO_MEMORY, "out of memory");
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
        st = alvis__err(im, ALVIS_E_PARSE, "animation: assimp's node tree does not match the glTF nodes");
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

/* ---- geometry ---- */

static void alvis__count(alvis__import *im, const struct aiNode *n, int depth) {
    unsigned i, f;
    if (depth > ALVIS__MAX_NODE_DEPTH) {
        im->too_deep = 1;
        return;
    }
    im->nnodes++;
    for (i = 0; i < n->mNumMeshes; i++) {
        const struct aiMesh *m;
        if (n->mMeshes[i] >= im->ai->mNumMeshes) continue;
        m = im->ai->mMeshes[n->mMeshes[i]];
        im->nmeshes++;
        im->nverts += m->mNumVertices;
        for (f = 0; f < m->mNumFaces; f++)
            if (m->mFaces[f].mNumIndices == 3) im->ntris++;
    }
    for (i = 0; i < n->mNumChildren; i++) alvis__count(im, n->mChildren[i], depth + 1);
}

static void alvis__from_ai(const struct aiMatrix4x4 *m, float *dest) {
    const float rows[4][4] = {{m->a1, m->a2, m->a3, m->a4},
                              {m->b1, m->b2, m->b3, m->b4},
                              {m->c1, m->c2, m->c3, m->c4},
                              {m->d1, m->d2, m->d3, m->d4}};
    int r, c;
    for (r = 0; r < 4; r++)
        for (c = 0; c < 4; c++) dest[c * 4 + r] = rows[r][c];
}

static void alvis__add_mesh(alvis__import *im, const struct aiNode *node, const struct aiMesh *m,
                            const float *w) {
    alvis_scene *sc = im->sc;
    alvis_mesh *d = &sc->meshes[sc->mesh_count];
    uint32_t base = sc->vertex_count, v, f;
    float nm[9], det;
    int mirror;
    memset(d, 0, sizeof *d);
    if (node->mName.length) alvis__copy_name(d->name, &node->mName);
    else alvis__copy_name(d->name, &m->mName);
    memcpy(d->world, w, sizeof d->world);
    d->material = (int)m->mMaterialIndex;
    d->first_vertex = base;
    d->first_triangle = sc->triangle_count;
    /* normal matrix: cofactors of the upper 3x3 (= det * inverse transpose), column-major */
    nm[0] = w[5] * w[10] - w[6] * w[9];
    nm[1] = w[6] * w[8] - w[4] * w[10];
    nm[2] = w[4] * w[9] - w[5] * w[8];
    nm[3] = w[9] * w[2] - w[10] * w[1];
    nm[4] = w[10] * w[0] - w[8] * w[2];
    nm[5] = w[8] * w[1] - w[9] * w[0];
    nm[6] = w[1] * w[6] - w[2] * w[5];
    nm[7] = w[2] * w[4] - w[0] * w[6];
    nm[8] = w[0] * w[5] - w[1] * w[4];
    det = w[0] * nm[0] + w[1] * nm[1] + w[2] * nm[2];
    mirror = det < 0.0f;
    for (v = 0; v < m->mNumVertices; v++) {
        const struct aiVector3D *p = &m->mVertices[v];
        float *op = sc->positions + (size_t)(base + v) * 3;
        float *on = sc->normals + (size_t)(base + v) * 3;
        float *ou = sc->uvs + (size_t)(base + v) * 2;
        int k;
        for (k = 0; k < 3; k++) op[k] = w[k] * p->x + w[4 + k] * p->y + w[8 + k] * p->z + w[12 + k];
        if (m->mNormals) {
            const struct aiVector3D *q = &m->mNormals[v];
            float len, s = mirror ? -1.0f : 1.0f;
            for (k = 0; k < 3; k++) on[k] = s * (nm[k] * q->x + nm[3 + k] * q->y + nm[6 + k] * q->z);
            len = sqrtf(on[0] * on[0] + on[1] * on[1] + on[2] * on[2]);
            if (len > 0.0f && isfinite(len))
                for (k = 0; k < 3; k++) on[k] /= len;
            else
                on[0] = on[1] = on[2] = 0.0f; /* finalize puts the face normal here */
        } else {
            on[0] = on[1] = on[2] = 0.0f;
        }
        if (m->mTextureCoords[0]) {
            ou[0] = m->mTextureCoords[0][v].x;
            ou[1] = m->mTextureCoords[0][v].y;
        } else {
            ou[0] = ou[1] = 0.0f;
        }
    }
    sc->vertex_count += m->mNumVertices;
    for (f = 0; f < m->mNumFaces; f++) {
        const struct aiFace *fc = &m->mFaces[f];
        uint32_t *ix;
        int k;
        if (fc->mNumIndices != 3) continue;
        ix = sc->indices + (size_t)sc->triangle_count * 3;
        for (k = 0; k < 3; k++) {
            unsigned src = fc->mIndices[mirror && k ? 3 - k : k];
            /* an out-of-range index becomes one finalize collapses */
            ix[k] = src < m->mNumVertices ? base + src : UINT32_MAX;
        }
        sc->triangle_count++;
    }
    d->vertex_count = sc->vertex_count - base;
    d->triangle_count = sc->triangle_count - d->first_triangle;
    sc->mesh_count++;
}

static void alvis__walk(alvis__import *im, const struct aiNode *n, const float *parent) {
    float local[16], global[16];
    unsigned i;
    uint32_t dfs = im->dfs_next++;
    alvis__from_ai(&n->mTransformation, local);
    alvis_mat4_mul(parent, local, global);
    for (i = 0; i < n->mNumMeshes; i++)
        if (n->mMeshes[i] < im->ai->mNumMeshes) {
            if (im->mesh_node) im->mesh_node[im->sc->mesh_count] = (int32_t)dfs;
            alvis__add_mesh(im, n, im->ai->mMeshes[n->mMeshes[i]], global);
        }
    for (i = 0; i < n->mNumChildren; i++) alvis__walk(im, n->mChildren[i], global);
}

/* Global transform of the node named `name`; 1 if found. */
static int alvis__find_node(const struct aiNode *n, const struct aiString *name, const float *parent,
                            float *dest, int depth) {
    float local[16], global[16];
    unsigned i;
    if (depth > ALVIS__MAX_NODE_DEPTH) return 0;
    alvis__from_ai(&n->mTransformation, local);
    alvis_mat4_mul(parent, local, global);
    if (n->mName.length == name->length && !memcmp(n->mName.data, name->data, name->length)) {
        memcpy(dest, global, sizeof global);
        return 1;
    }
    for (i = 0; i < n->mNumChildren; i++)
        if (alvis__find_node(n->mChildren[i], name, global, dest, depth + 1)) return 1;
    return 0;
}

static void alvis__camera(alvis__import *im) {
    static const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    const struct aiCamera *c;
    alvis_camera *cam = &im->sc->camera;
    float w[16];
    int k, col;
    if (im->ai->mNumCameras == 0 || !im->ai->mCameras[0]) return;
    c = im->ai->mCameras[0];
    if (!alvis__find_node(im->ai->mRootNode, &c->mName, identity, w, 0)) {
        /* a camera without a node (not glTF): its own position, default orientation */
        memcpy(w, identity, sizeof w);
        w[12] = c->mPosition.x;
        w[13] = c->mPosition.y;
        w[14] = c->mPosition.z;
    }
    /* looks down local -Z with +Y up: keep the node's rotation, drop any scale */
    for (col = 0; col < 3; col++) {
        float len = sqrtf(w[col * 4] * w[col * 4] + w[col * 4 + 1] * w[col * 4 + 1] +
                          w[col * 4 + 2] * w[col * 4 + 2]);
        if (len > 0.0f)
            for (k = 0; k < 3; k++) w[col * 4 + k] /= len;
        w[col * 4 + 3] = 0.0f;
    }
    w[15] = 1.0f;
    memcpy(cam->world, w, sizeof w);
    cam->yfov = c->mAspect > 0.0f ? c->mHorizontalFOV / c->mAspect : c->mHorizontalFOV;
    if (!(cam->yfov > 0.0f && cam->yfov < 3.14159f)) cam->yfov = 0.8f;
    cam->znear = c->mClipPlaneNear > 0.0f ? c->mClipPlaneNear : 0.01f;
    cam->zfar = c->mClipPlaneFar > cam->znear ? c->mClipPlaneFar : 1000.0f;
    im->sc->has_camera = 1;
}

static const char *alvis__light_problem(alvis_status st) {
    switch (st) {
    case ALVIS_E_NOT_PLANAR: return "is not planar";
    case ALVIS_E_NOT_PARALLELOGRAM: return "is not a parallelogram";
    case ALVIS_E_UV_NOT_AFFINE: return "has a uv mapping that is not affine";
    case ALVIS_E_DEGENERATE: return "has zero area";
    case ALVIS_E_NON_FINITE: return "has non-finite vertices";
    default: return alvis_status_message(st);
    }
}

void alvis_scene_free(alvis_scene *s) {
    uint32_t i;
    if (!s) return;
    free(s->positions);
    free(s->normals);
    free(s->uvs);
    free(s->indices);
    free(s->tri_mesh);
    free(s->meshes);
    free(s->materials);
    if (s->images)
        for (i = 0; i < s->image_count; i++) alvis_image_free(&s->images[i]);
    free(s->images);
    free(s->lights);
    memset(s, 0, sizeof *s);
}

static void *alvis__calloc(uint64_t n, size_t size) {
    return calloc(n ? (size_t)n : 1, size);
}

static alvis_status alvis__import_file(const char *path, alvis_scene *dest, alvis_scene_anim **anim,
                                       char *err, size_t errlen) {
    static const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    alvis__import im;
    alvis_scene sc;
    alvis_status st = ALVIS_OK;
    uint32_t i, nlights = 0, bad = UINT32_MAX;
    FILE *f;
    const char *slash;

    memset(&im, 0, sizeof im);
    memset(&sc, 0, sizeof sc);
    im.path = path ? path : "(null)";
    im.err = err;
    im.errlen = errlen;
    im.sc = &sc;
    if (err && errlen) err[0] = 0;
    if (!dest) return alvis__err(&im, ALVIS_E_ARGUMENT, "no destination scene");
    memset(dest, 0, sizeof *dest);
    if (!path) return alvis__err(&im, ALVIS_E_ARGUMENT, "no path");
    f = fopen(path, "rb");
    if (!f) return alvis__err(&im, ALVIS_E_IO, "cannot open (%s)", strerror(errno));
    fclose(f);
    slash = strrchr(path, '/');
    if (slash && (size_t)(slash - path + 1) < sizeof im.dir) {
        memcpy(im.dir, path, (size_t)(slash - path + 1));
        im.dir[slash - path + 1] = 0;
    }

    if (alvis__is_gltf(path)) {
        im.json = alvis__gltf_json(path);
        if (!im.json) return alvis__err(&im, ALVIS_E_PARSE, "not a glTF 2.0 file (bad JSON or GLB header)");
        st = alvis__check_buffers(&im);
        if (st == ALVIS_OK) st = alvis__check_node_tree(&im);
        if (st == ALVIS_OK) st = alvis__check_animation(&im);
        if (st != ALVIS_OK) {
            cJSON_Delete(im.json);
            return st;
        }
    }
    im.ai = aiImportFile(path, aiProcess_Triangulate | aiProcess_GenSmoothNormals |
                                   aiProcess_JoinIdenticalVertices | aiProcess_FlipUVs |
                                   aiProcess_ValidateDataStructure);
    if (!im.ai) {
        const char *why = aiGetErrorString();
        cJSON_Delete(im.json);
        return alvis__err(&im, ALVIS_E_PARSE, "cannot import (%s)", why && why[0] ? why : "unknown error");
    }
    if (im.ai->mRootNode && im.ai->mNumMeshes == 0) {
        st = alvis__err(&im, ALVIS_E_PARSE, "scene has no triangles");
        goto fail;
    }
    if (!im.ai->mRootNode || (im.ai->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
        st = alvis__err(&im, ALVIS_E_PARSE, "incomplete scene");
        goto fail;
    }
    alvis__count(&im, im.ai->mRootNode, 0);
    if (im.too_deep) {
        st = alvis__err(&im, ALVIS_E_LIMIT, "node hierarchy deeper than %d", ALVIS__MAX_NODE_DEPTH);
        goto fail;
    }
    if (im.ntris > ALVIS__MAX_TRIANGLES || im.nverts > ALVIS__MAX_VERTICES ||
        im.nmeshes > ALVIS__MAX_MESHES) {
        st = alvis__err(&im, ALVIS_E_LIMIT, "%llu triangles, %llu vertices exceed the limit (%u triangles)",
                        (unsigned long long)im.ntris, (unsigned long long)im.nverts,
                        ALVIS__MAX_TRIANGLES);
        goto fail;
    }
    if (im.ntris == 0) {
        st = alvis__err(&im, ALVIS_E_PARSE, "scene has no triangles");
        goto fail;
    }
    if (im.ai->mNumMaterials == 0) {
        st = alvis__err(&im, ALVIS_E_PARSE, "scene has no materials");
        goto fail;
    }
    sc.positions = (float *)alvis__calloc(im.nverts * 3, sizeof(float));
    sc.normals = (float *)alvis__calloc(im.nverts * 3, sizeof(float));
    sc.uvs = (float *)alvis__calloc(im.nverts * 2, sizeof(float));
    sc.indices = (uint32_t *)alvis__calloc(im.ntris * 3, sizeof(uint32_t));
    sc.tri_mesh = (uint32_t *)alvis__calloc(im.ntris, sizeof(uint32_t));
    sc.meshes = (alvis_mesh *)alvis__calloc(im.nmeshes, sizeof(alvis_mesh));
    sc.materials = (alvis_material *)alvis__calloc(im.ai->mNumMaterials, sizeof(alvis_material));
    sc.images = (alvis_image *)alvis__calloc(2u * im.ai->mNumMaterials, sizeof(alvis_image));
    im.mesh_node = (int32_t *)alvis__calloc(im.nmeshes, sizeof(int32_t));
    im.image_keys = (char **)alvis__calloc(2u * im.ai->mNumMaterials, sizeof(char *));
    if (!sc.positions || !sc.normals || !sc.uvs || !sc.indices || !sc.tri_mesh || !sc.meshes ||
        !sc.materials || !sc.images || !im.image_keys || !im.mesh_node) {
        st = alvis__err(&im, ALVIS_E_NO_MEMORY, "out of memory for %llu triangles",
                        (unsigned long long)im.ntris);
        goto fail;
    }
    sc.vertex_capacity = (uint32_t)im.nverts;
    sc.triangle_capacity = (uint32_t)im.ntris;
    sc.mesh_capacity = (uint32_t)im.nmeshes;
    sc.material_capacity = im.ai->mNumMaterials;
    sc.image_capacity = 2u * im.ai->mNumMaterials;

    st = alvis__materials(&im);
    if (st != ALVIS_OK) goto fail;
    alvis__walk(&im, im.ai->mRootNode, identity);
    for (i = 0; i < sc.mesh_count; i++) {
        if (sc.meshes[i].material < 0 || (uint32_t)sc.meshes[i].material >= sc.material_count) {
            st = alvis__err(&im, ALVIS_E_PARSE, "mesh '%s' has no valid material", sc.meshes[i].name);
            goto fail;
        }
        if (alvis_material_is_emissive(&sc.materials[sc.meshes[i].material])) nlights++;
    }
    if (nlights > ALVIS_LIGHTS_MAX) { /* issue 19: the documented maximum, named */
        st = alvis__err(&im, ALVIS_E_LIMIT, "scene has %u lights (at most %d, ALVIS_LIGHTS_MAX)",
                        (unsigned)nlights, ALVIS_LIGHTS_MAX);
        goto fail;
    }
    sc.lights = (alvis_light *)alvis__calloc(nlights, sizeof(alvis_light));
    if (!sc.lights) {
        st = alvis__err(&im, ALVIS_E_NO_MEMORY, "out of memory");
        goto fail;
    }
    sc.light_capacity = nlights;
    alvis__camera(&im);
    st = alvis_scene_finalize(&sc, &bad);
    if (st != ALVIS_OK) {
        if (bad < sc.mesh_count)
            alvis__err(&im, st, "emissive mesh '%s' %s", sc.meshes[bad].name, alvis__light_problem(st));
        else
            alvis__err(&im, st, "%s", alvis_status_message(st));
        goto fail;
    }
    if (anim && im.json) {
        st = alvis__animation(&im, anim);
        if (st != ALVIS_OK) goto fail;
    }
    for (i = 0; i < sc.image_count; i++) free(im.image_keys[i]);
    free(im.image_keys);
    free(im.mesh_node);
    aiReleaseImport(im.ai);
    cJSON_Delete(im.json);
    *dest = sc;
    return ALVIS_OK;
fail:
    if (im.image_keys)
        for (i = 0; i < sc.image_count; i++) free(im.image_keys[i]);
    free(im.image_keys);
    free(im.mesh_node);
    alvis_scene_free(&sc);
    aiReleaseImport(im.ai);
    cJSON_Delete(im.json);
    return st;
}

alvis_status alvis_scene_import(const char *path, alvis_scene *dest, char *err, size_t errlen) {
    return alvis__import_file(path, dest, NULL, err, errlen);
}

alvis_status alvis_scene_import_animated(const char *path, alvis_scene *dest, alvis_scene_anim **anim,
                                         char *err, size_t errlen) {
    if (anim) *anim = NULL;
    if (!anim) return alvis__import_file(path, dest, NULL, err, errlen);
    return alvis__import_file(path, dest, anim, err, errlen);
}
