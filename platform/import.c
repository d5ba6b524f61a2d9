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
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <cJSON.h>

#include "alvis_anim.h"
#include "alvis_io.h"
#include "alvis_vpl.h"
#include "import_internal.h"

alvis_status alvis__import_err(alvis__import *im, alvis_status st, const char *fmt, ...) {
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

void alvis__copy_name(char *dest, const struct aiString *s) {
    size_t n = s ? s->length : 0;
    if (n >= ALVIS_NAME_MAX) n = ALVIS_NAME_MAX - 1;
    if (n) memcpy(dest, s->data, n);
    dest[n] = 0;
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
    det = alvis_mat4_normal_cofactors(w, nm); /* the normal matrix, as animation uses */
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

/* The scene's arrays at the sizes the counting pass found (and the per-mesh node and texture
 * key tables). */
static alvis_status alvis__allocate(alvis__import *im, alvis_scene *sc) {
    sc->positions = (float *)alvis__calloc(im->nverts * 3, sizeof(float));
    sc->normals = (float *)alvis__calloc(im->nverts * 3, sizeof(float));
    sc->uvs = (float *)alvis__calloc(im->nverts * 2, sizeof(float));
    sc->indices = (uint32_t *)alvis__calloc(im->ntris * 3, sizeof(uint32_t));
    sc->tri_mesh = (uint32_t *)alvis__calloc(im->ntris, sizeof(uint32_t));
    sc->meshes = (alvis_mesh *)alvis__calloc(im->nmeshes, sizeof(alvis_mesh));
    sc->materials = (alvis_material *)alvis__calloc(im->ai->mNumMaterials, sizeof(alvis_material));
    sc->images = (alvis_image *)alvis__calloc(2u * im->ai->mNumMaterials, sizeof(alvis_image));
    im->mesh_node = (int32_t *)alvis__calloc(im->nmeshes, sizeof(int32_t));
    im->image_keys = (char **)alvis__calloc(2u * im->ai->mNumMaterials, sizeof(char *));
    if (!sc->positions || !sc->normals || !sc->uvs || !sc->indices || !sc->tri_mesh || !sc->meshes ||
        !sc->materials || !sc->images || !im->image_keys || !im->mesh_node)
        return alvis__import_err(im, ALVIS_E_NO_MEMORY, "out of memory for %llu triangles",
                                 (unsigned long long)im->ntris);
    sc->vertex_capacity = (uint32_t)im->nverts;
    sc->triangle_capacity = (uint32_t)im->ntris;
    sc->mesh_capacity = (uint32_t)im->nmeshes;
    sc->material_capacity = im->ai->mNumMaterials;
    sc->image_capacity = 2u * im->ai->mNumMaterials;
    return ALVIS_OK;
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
    if (!dest) return alvis__import_err(&im, ALVIS_E_ARGUMENT, "no destination scene");
    memset(dest, 0, sizeof *dest);
    if (!path) return alvis__import_err(&im, ALVIS_E_ARGUMENT, "no path");
    f = fopen(path, "rb");
    if (!f) return alvis__import_err(&im, ALVIS_E_IO, "cannot open (%s)", strerror(errno));
    fclose(f);
    slash = strrchr(path, '/');
    if (slash && (size_t)(slash - path + 1) < sizeof im.dir) {
        memcpy(im.dir, path, (size_t)(slash - path + 1));
        im.dir[slash - path + 1] = 0;
    }

    if (alvis__is_gltf(path)) {
        im.json = alvis__gltf_json(path);
        if (!im.json) return alvis__import_err(&im, ALVIS_E_PARSE, "not a glTF 2.0 file (bad JSON or GLB header)");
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
        return alvis__import_err(&im, ALVIS_E_PARSE, "cannot import (%s)", why && why[0] ? why : "unknown error");
    }
    if (im.ai->mRootNode && im.ai->mNumMeshes == 0) {
        st = alvis__import_err(&im, ALVIS_E_PARSE, "scene has no triangles");
        goto fail;
    }
    if (!im.ai->mRootNode || (im.ai->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
        st = alvis__import_err(&im, ALVIS_E_PARSE, "incomplete scene");
        goto fail;
    }
    alvis__count(&im, im.ai->mRootNode, 0);
    if (im.too_deep) {
        st = alvis__import_err(&im, ALVIS_E_LIMIT, "node hierarchy deeper than %d", ALVIS__MAX_NODE_DEPTH);
        goto fail;
    }
    if (im.ntris > ALVIS__MAX_TRIANGLES || im.nverts > ALVIS__MAX_VERTICES ||
        im.nmeshes > ALVIS__MAX_MESHES) {
        st = alvis__import_err(&im, ALVIS_E_LIMIT, "%llu triangles, %llu vertices exceed the limit (%u triangles)",
                               (unsigned long long)im.ntris, (unsigned long long)im.nverts,
                               ALVIS__MAX_TRIANGLES);
        goto fail;
    }
    if (im.ntris == 0) {
        st = alvis__import_err(&im, ALVIS_E_PARSE, "scene has no triangles");
        goto fail;
    }
    if (im.ai->mNumMaterials == 0) {
        st = alvis__import_err(&im, ALVIS_E_PARSE, "scene has no materials");
        goto fail;
    }
    st = alvis__allocate(&im, &sc);
    if (st != ALVIS_OK) goto fail;

    st = alvis__materials(&im);
    if (st != ALVIS_OK) goto fail;
    alvis__walk(&im, im.ai->mRootNode, identity);
    for (i = 0; i < sc.mesh_count; i++) {
        if (sc.meshes[i].material < 0 || (uint32_t)sc.meshes[i].material >= sc.material_count) {
            st = alvis__import_err(&im, ALVIS_E_PARSE, "mesh '%s' has no valid material", sc.meshes[i].name);
            goto fail;
        }
        if (alvis_material_is_emissive(&sc.materials[sc.meshes[i].material])) nlights++;
    }
    if (nlights > ALVIS_LIGHTS_MAX) { /* issue 19: the documented maximum, named */
        st = alvis__import_err(&im, ALVIS_E_LIMIT, "scene has %u lights (at most %d, ALVIS_LIGHTS_MAX)",
                               (unsigned)nlights, ALVIS_LIGHTS_MAX);
        goto fail;
    }
    sc.lights = (alvis_light *)alvis__calloc(nlights, sizeof(alvis_light));
    if (!sc.lights) {
        st = alvis__import_err(&im, ALVIS_E_NO_MEMORY, "out of memory");
        goto fail;
    }
    sc.light_capacity = nlights;
    alvis__camera(&im);
    st = alvis_scene_finalize(&sc, &bad);
    if (st != ALVIS_OK) {
        if (bad < sc.mesh_count)
            alvis__import_err(&im, st, "emissive mesh '%s' %s", sc.meshes[bad].name, alvis__light_problem(st));
        else
            alvis__import_err(&im, st, "%s", alvis_status_message(st));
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
