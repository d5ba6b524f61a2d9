/* alvis platform: what the pieces of scene import share (private to platform/import*.c).
 *   import.c           assimp: the import itself, the node walk, geometry and camera
 *   import_gltf.c      the glTF JSON (cJSON): the document, emissive strength, the checks of
 *                      buffers and node tree made before assimp sees the file
 *   import_material.c  materials and their textures (embedded or files)
 *   import_anim.c      animations[0]: samplers from the accessors, bound to assimp's nodes */
#ifndef ALVIS_IMPORT_INTERNAL_H
#define ALVIS_IMPORT_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include <assimp/scene.h>
#include <cJSON.h>

#include "alvis_io.h"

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

/* import.c */
/* Sets im->err to "path: message" (one line) and returns st. */
alvis_status alvis__import_err(alvis__import *im, alvis_status st, const char *fmt, ...);
void alvis__copy_name(char *dest, const struct aiString *s);

/* import_gltf.c */
/* The whole file (NUL-terminated, at most ALVIS__SCENE_FILE_MAX bytes) or NULL. */
unsigned char *alvis__import_read_file(const char *path, long *n_out);
/* The glTF JSON document of a .gltf or .glb file, or NULL if the file is neither. */
cJSON *alvis__gltf_json(const char *path);
/* Little-endian 32-bit word at p (GLB headers). */
uint32_t alvis__le32(const unsigned char *p);
int alvis__is_gltf(const char *path);
/* KHR_materials_emissive_strength of assimp material ai_index named `name` (1 if none). */
double alvis__emissive_strength(const cJSON *root, unsigned ai_index, const char *name);
/* Percent-decodes a URI path into dest (glTF URIs may escape spaces and the like). */
void alvis__uri_decode(const char *s, char *dest, size_t cap);
alvis_status alvis__check_buffers(alvis__import *im);
alvis_status alvis__check_node_tree(alvis__import *im);

/* import_material.c: im->sc's materials and images from assimp's materials. */
alvis_status alvis__materials(alvis__import *im);

/* import_anim.c */
/* Refuses bad animation data before assimp sees the file. */
alvis_status alvis__check_animation(alvis__import *im);
/* animations[0] bound to the imported scene; *dest NULL when there is none. */
alvis_status alvis__animation(alvis__import *im, alvis_scene_anim **dest);

#endif
