/* alvis platform: the glTF JSON of a scene, read with cJSON beside assimp: the document
 * itself (.gltf or the .glb JSON chunk), KHR_materials_emissive_strength (assimp 5.2 drops
 * it), and the checks made before assimp sees the file (buffers present and long enough; a
 * node tree without cycles, shared children or absurd depth). */
#define _POSIX_C_SOURCE 200809L
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cJSON.h>

#include "import_internal.h"

/* ---- glTF JSON: KHR_materials_emissive_strength ---- */

unsigned char *alvis__import_read_file(const char *path, long *n_out) {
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

uint32_t alvis__le32(const unsigned char *p) {
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* The glTF JSON document of a .gltf or .glb file, or NULL if the file is neither. */
cJSON *alvis__gltf_json(const char *path) {
    long n = 0;
    unsigned char *buf = alvis__import_read_file(path, &n);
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

int alvis__is_gltf(const char *path) {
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
double alvis__emissive_strength(const cJSON *root, unsigned ai_index, const char *name) {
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

void alvis__uri_decode(const char *s, char *dest, size_t cap) {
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

/* glTF external buffers must exist and hold their byteLength: checked here, before assimp,
 * because assimp 5.2 leaks its file stream when it rejects a short buffer. */
alvis_status alvis__check_buffers(alvis__import *im) {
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
        if (!f) return alvis__import_err(im, ALVIS_E_IO, "buffer '%s' cannot be opened (%s)", dec, strerror(errno));
        n = (fseek(f, 0, SEEK_END) == 0) ? ftell(f) : -1;
        fclose(f);
        if (n < 0) return alvis__import_err(im, ALVIS_E_IO, "buffer '%s' cannot be read", dec);
        if (cJSON_IsNumber(len) && (double)n < len->valuedouble)
            return alvis__import_err(im, ALVIS_E_PARSE, "buffer '%s' has %ld bytes, byteLength says %.0f", dec,
                                     n, len->valuedouble);
    }
    return ALVIS_OK;
}

/* ---- the glTF node tree, checked before assimp walks it (issue: assimp recurses per level and
 * overflows the stack near 20,000 levels) ---- */

/* Every node reachable from the scene's roots (or from the parentless nodes) at most once, and
 * no deeper than ALVIS__MAX_NODE_DEPTH: breadth-first with an explicit queue, no recursion. */
alvis_status alvis__check_node_tree(alvis__import *im) {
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
        st = alvis__import_err(im, ALVIS_E_NO_MEMORY, "out of memory for %d nodes", n);
        goto out;
    }
    i = 0;
    cJSON_ArrayForEach(nd, nodes) byindex[i++] = nd;
    for (i = 0; i < n && st == ALVIS_OK; i++) {
        const cJSON *ch, *kids = cJSON_GetObjectItemCaseSensitive(byindex[i], "children");
        cJSON_ArrayForEach(ch, kids) {
            int c = cJSON_IsNumber(ch) ? (int)ch->valuedouble : -1;
            if (!cJSON_IsNumber(ch) || ch->valuedouble != (double)c || c < 0 || c >= n) {
                st = alvis__import_err(im, ALVIS_E_PARSE, "node %d has a child index out of range", i);
                break;
            }
            if (has_parent[c]++ || c == i) {
                st = alvis__import_err(im, ALVIS_E_PARSE, "node %d has two parents or is its own ancestor", c);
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
            st = alvis__import_err(im, ALVIS_E_LIMIT, "node hierarchy deeper than %d", ALVIS__MAX_NODE_DEPTH);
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
        st = alvis__import_err(im, ALVIS_E_PARSE, "node hierarchy has a cycle");
out:
    free(depth);
    free(queue);
    free(has_parent);
    free(byindex);
    return st;
}
