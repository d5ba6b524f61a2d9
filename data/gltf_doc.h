/* alvis data: the glTF 2.0 writer mkscene.c builds its scenes with (data/gltf_doc.c): growable
 * buffers, a mesh under construction (local space) and the document (JSON lists and one
 * binary buffer), written as DIR/NAME.gltf + DIR/NAME.bin. */
#ifndef ALVIS_DATA_GLTF_DOC_H
#define ALVIS_DATA_GLTF_DOC_H
#include <stddef.h>
#include <stdint.h>

#define PI 3.14159265358979323846

typedef struct strbuf {
    char *p;
    size_t n, cap;
} strbuf;

typedef struct mesh {
    float *pos, *nrm, *uv;
    uint32_t *idx;
    uint32_t nv, ni, capv, capi;
} mesh;

typedef struct doc {
    strbuf bin, accessors, views, meshes, nodes, materials, images, textures;
    strbuf samplers, channels; /* animations[0] */
    int n_acc, n_view, n_mesh, n_node, n_mat, n_img, n_chan;
    int roots[64], n_roots;
    int total_tris;
} doc;

/* meshes: cleared for the next object, then parallelograms, boxes and UV spheres added */
void mesh_reset(mesh *m);
void mesh_quad(mesh *m, const float p0[3], const float p1[3], const float p3[3], float rep);
void mesh_quad_uv(mesh *m, const float p0[3], const float p1[3], const float p3[3],
                  float u0, float v0, float u1, float v1);
void mesh_box(mesh *m, const float lo[3], const float hi[3]);
void mesh_sphere(mesh *m, const float c[3], float r, int slices, int stacks);
/* the document: cleared for the next file; meshes, nodes, animation channels, materials and
 * textures added (each returns its index); doc_write writes it, 1 on success */
void doc_reset(doc *d);
int doc_mesh(doc *d, const char *name, const mesh *m, int material);
int doc_node(doc *d, const char *name, int mesh_i, int camera, const float t[3],
             double rot_y_deg, double pitch_deg, const int *children, int nchildren,
             int root);
void doc_anim(doc *d, int node, const char *path, const char *interp, int n,
              const float *times, const float *values);
int doc_material(doc *d, const char *name, const float base[3], int base_tex,
                 const float *emissive, int emissive_tex, double strength);
int doc_texture(doc *d, const char *uri);
int doc_write(doc *d, const char *dir, const char *name, double yfov, double aspect);

#endif
