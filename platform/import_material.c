/* alvis platform: the scene's materials from assimp's (base colour, emission scaled by the
 * glTF's KHR_materials_emissive_strength, two-sidedness) and their textures: embedded
 * (compressed or BGRA8 texels) or files next to the scene, each loaded once. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <assimp/material.h>
#include <assimp/scene.h>

#include "import_internal.h"

/* ---- textures ---- */

static float alvis__srgb8(unsigned v) {
    double c = v / 255.0;
    return (float)(c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4));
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
            return alvis__import_err(im, ALVIS_E_PARSE, "texture reference '%s' out of range", ref);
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
                return alvis__import_err(im, ALVIS_E_PARSE, "embedded texture %s is empty", ref);
            st = alvis_image_decode_memory(tex->pcData, tex->mWidth, local, 1, dest, im->err,
                                           im->errlen);
            return st;
        }
        /* uncompressed BGRA8 texels */
        if (tex->mWidth > 16384 || tex->mHeight > 16384)
            return alvis__import_err(im, ALVIS_E_LIMIT, "embedded texture %s too large", ref);
        dest->rgb = (float *)malloc((size_t)tex->mWidth * tex->mHeight * 3 * sizeof(float));
        if (!dest->rgb) return alvis__import_err(im, ALVIS_E_NO_MEMORY, "out of memory");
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
            return alvis__import_err(im, ALVIS_E_UNSUPPORTED, "texture data URI not decoded by assimp");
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
        return alvis__import_err(im, ALVIS_E_CAPACITY, "too many textures");
    st = alvis__load_texture(im, p.data, &sc->images[sc->image_count]);
    if (st != ALVIS_OK) return st;
    im->image_keys[sc->image_count] = strdup(p.data);
    if (!im->image_keys[sc->image_count]) {
        alvis_image_free(&sc->images[sc->image_count]);
        return alvis__import_err(im, ALVIS_E_NO_MEMORY, "out of memory");
    }
    *index = (int)sc->image_count++;
    return ALVIS_OK;
}

alvis_status alvis__materials(alvis__import *im) {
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
