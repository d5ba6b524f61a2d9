/* alvis data: the glTF 2.0 writer for mkscene.c (see gltf_doc.h). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gltf_doc.h"

/* ---- growable buffers ---- */

static void sb_printf(strbuf *s, const char *fmt, ...) {
    va_list ap;
    int need;
    va_start(ap, fmt);
    need = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (need < 0) exit(1);
    if (s->n + (size_t)need + 1 > s->cap) {
        s->cap = (s->n + (size_t)need + 1) * 2;
        s->p = (char *)realloc(s->p, s->cap);
        if (!s->p) exit(1);
    }
    va_start(ap, fmt);
    vsnprintf(s->p + s->n, (size_t)need + 1, fmt, ap);
    va_end(ap);
    s->n += (size_t)need;
}

static void sb_bytes(strbuf *s, const void *p, size_t n) {
    if (s->n + n + 1 > s->cap) {
        s->cap = (s->n + n + 1) * 2;
        s->p = (char *)realloc(s->p, s->cap);
        if (!s->p) exit(1);
    }
    memcpy(s->p + s->n, p, n);
    s->n += n;
}

/* ---- mesh under construction (local space) ---- */

void mesh_reset(mesh *m) {
    m->nv = m->ni = 0;
}

static uint32_t mesh_vertex(mesh *m, const float p[3], const float n[3], float u, float v) {
    if (m->nv == m->capv) {
        m->capv = m->capv ? m->capv * 2 : 256;
        m->pos = (float *)realloc(m->pos, m->capv * 3 * sizeof(float));
        m->nrm = (float *)realloc(m->nrm, m->capv * 3 * sizeof(float));
        m->uv = (float *)realloc(m->uv, m->capv * 2 * sizeof(float));
        if (!m->pos || !m->nrm || !m->uv) exit(1);
    }
    memcpy(m->pos + m->nv * 3, p, 3 * sizeof(float));
    memcpy(m->nrm + m->nv * 3, n, 3 * sizeof(float));
    m->uv[m->nv * 2] = u;
    m->uv[m->nv * 2 + 1] = v;
    return m->nv++;
}

static void mesh_tri(mesh *m, uint32_t a, uint32_t b, uint32_t c) {
    if (m->ni + 3 > m->capi) {
        m->capi = m->capi ? m->capi * 2 : 768;
        m->idx = (uint32_t *)realloc(m->idx, m->capi * sizeof(uint32_t));
        if (!m->idx) exit(1);
    }
    m->idx[m->ni++] = a;
    m->idx[m->ni++] = b;
    m->idx[m->ni++] = c;
}

static void cross(const float a[3], const float b[3], float d[3]) {
    d[0] = a[1] * b[2] - a[2] * b[1];
    d[1] = a[2] * b[0] - a[0] * b[2];
    d[2] = a[0] * b[1] - a[1] * b[0];
}

static void normalize(float v[3]) {
    float l = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0) { v[0] /= l; v[1] /= l; v[2] /= l; }
}

/* Parallelogram p0, p1, p1 + p3 - p0, p3, counter-clockwise seen from its front; uv (0,0) at
 * p3 (top-left of the image) and (1,1) at p1, repeated `rep` times. */
void mesh_quad(mesh *m, const float p0[3], const float p1[3], const float p3[3], float rep) {
    float p2[3], e1[3], e2[3], n[3];
    uint32_t a, b, c, d;
    int k;
    for (k = 0; k < 3; k++) {
        p2[k] = p1[k] + p3[k] - p0[k];
        e1[k] = p1[k] - p0[k];
        e2[k] = p3[k] - p0[k];
    }
    cross(e1, e2, n);
    normalize(n);
    a = mesh_vertex(m, p0, n, 0, rep);
    b = mesh_vertex(m, p1, n, rep, rep);
    c = mesh_vertex(m, p2, n, rep, 0);
    d = mesh_vertex(m, p3, n, 0, 0);
    mesh_tri(m, a, b, c);
    mesh_tri(m, a, c, d);
}

/* As mesh_quad, with the uv rectangle [u0, u1] x [v0, v1] of the image (v0 at p3's edge):
 * one panel's crop of a texture shared by a wall. */
void mesh_quad_uv(mesh *m, const float p0[3], const float p1[3], const float p3[3],
                  float u0, float v0, float u1, float v1) {
    uint32_t first = m->nv, k;
    mesh_quad(m, p0, p1, p3, 1.0f);
    for (k = first; k < m->nv; k++) {
        m->uv[k * 2] = u0 + m->uv[k * 2] * (u1 - u0);
        m->uv[k * 2 + 1] = v0 + m->uv[k * 2 + 1] * (v1 - v0);
    }
}

/* Axis-aligned box [lo, hi], six outward faces, each with uv 0..1 upright. */
void mesh_box(mesh *m, const float lo[3], const float hi[3]) {
    /* each face: p0 (bottom-left), p1 (bottom-right), p3 (top-left) seen from outside */
    static const int f[6][3][3] = {
        {{1, 0, 1}, {1, 0, 0}, {1, 1, 1}}, /* +X */
        {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}}, /* -X */
        {{0, 1, 1}, {1, 1, 1}, {0, 1, 0}}, /* +Y */
        {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}}, /* -Y */
        {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, /* +Z */
        {{1, 0, 0}, {0, 0, 0}, {1, 1, 0}}, /* -Z */
    };
    int i, j, k;
    for (i = 0; i < 6; i++) {
        float p[3][3];
        for (j = 0; j < 3; j++)
            for (k = 0; k < 3; k++) p[j][k] = f[i][j][k] ? hi[k] : lo[k];
        mesh_quad(m, p[0], p[1], p[2], 1.0f);
    }
}

/* UV sphere, smooth normals; the pole rows are fans (no zero-area triangles). */
void mesh_sphere(mesh *m, const float c[3], float r, int slices, int stacks) {
    uint32_t base = m->nv;
    int i, j;
    for (j = 0; j <= stacks; j++)
        for (i = 0; i <= slices; i++) {
            double th = PI * j / stacks, ph = 2.0 * PI * i / slices;
            float n[3], p[3];
            n[0] = (float)(sin(th) * cos(ph));
            n[1] = (float)cos(th);
            n[2] = (float)(-sin(th) * sin(ph));
            p[0] = c[0] + r * n[0];
            p[1] = c[1] + r * n[1];
            p[2] = c[2] + r * n[2];
            mesh_vertex(m, p, n, (float)i / slices, (float)j / stacks);
        }
    for (j = 0; j < stacks; j++)
        for (i = 0; i < slices; i++) {
            uint32_t a = base + (uint32_t)(j * (slices + 1) + i), b = a + 1;
            uint32_t d = a + (uint32_t)(slices + 1), e = d + 1;
            if (j > 0) mesh_tri(m, a, d, b);
            if (j < stacks - 1) mesh_tri(m, b, d, e);
        }
}

/* ---- glTF document under construction ---- */

void doc_reset(doc *d) {
    strbuf *all[10];
    strbuf keep[10];
    int i;
    all[0] = &d->bin; all[1] = &d->accessors; all[2] = &d->views; all[3] = &d->meshes;
    all[4] = &d->nodes; all[5] = &d->materials; all[6] = &d->images; all[7] = &d->textures;
    all[8] = &d->samplers; all[9] = &d->channels;
    for (i = 0; i < 10; i++) keep[i] = *all[i];
    memset(d, 0, sizeof *d);
    all[0] = &d->bin; all[1] = &d->accessors; all[2] = &d->views; all[3] = &d->meshes;
    all[4] = &d->nodes; all[5] = &d->materials; all[6] = &d->images; all[7] = &d->textures;
    all[8] = &d->samplers; all[9] = &d->channels;
    for (i = 0; i < 10; i++) {
        *all[i] = keep[i];
        all[i]->n = 0;
        sb_printf(all[i], "%s", ""); /* never a NULL string */
    }
}

static int doc_view(doc *d, const void *p, size_t n, int target) {
    size_t off = d->bin.n;
    static const char zero[4] = {0, 0, 0, 0};
    sb_bytes(&d->bin, p, n);
    if (d->bin.n % 4) sb_bytes(&d->bin, zero, 4 - d->bin.n % 4);
    if (target)
        sb_printf(&d->views, "%s\n    {\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu,\"target\":%d}",
                  d->n_view ? "," : "", off, n, target);
    else /* animation data: no buffer target */
        sb_printf(&d->views, "%s\n    {\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu}",
                  d->n_view ? "," : "", off, n);
    return d->n_view++;
}

static int doc_accessor(doc *d, int view, int ctype, uint32_t count, const char *type,
                        const char *minmax) {
    sb_printf(&d->accessors,
              "%s\n    {\"bufferView\":%d,\"componentType\":%d,\"count\":%u,\"type\":\"%s\"%s}",
              d->n_acc ? "," : "", view, ctype, count, type, minmax ? minmax : "");
    return d->n_acc++;
}

int doc_mesh(doc *d, const char *name, const mesh *m, int material) {
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    char mm[256];
    uint32_t i;
    int k, ap, an, at, ai;
    for (i = 0; i < m->nv; i++)
        for (k = 0; k < 3; k++) {
            if (m->pos[i * 3 + k] < lo[k]) lo[k] = m->pos[i * 3 + k];
            if (m->pos[i * 3 + k] > hi[k]) hi[k] = m->pos[i * 3 + k];
        }
    snprintf(mm, sizeof mm, ",\"min\":[%.9g,%.9g,%.9g],\"max\":[%.9g,%.9g,%.9g]", lo[0], lo[1], lo[2],
             hi[0], hi[1], hi[2]);
    ap = doc_accessor(d, doc_view(d, m->pos, m->nv * 12, 34962), 5126, m->nv, "VEC3", mm);
    an = doc_accessor(d, doc_view(d, m->nrm, m->nv * 12, 34962), 5126, m->nv, "VEC3", NULL);
    at = doc_accessor(d, doc_view(d, m->uv, m->nv * 8, 34962), 5126, m->nv, "VEC2", NULL);
    ai = doc_accessor(d, doc_view(d, m->idx, m->ni * 4, 34963), 5125, m->ni, "SCALAR", NULL);
    sb_printf(&d->meshes,
              "%s\n    {\"name\":\"%s\",\"primitives\":[{\"attributes\":{\"POSITION\":%d,"
              "\"NORMAL\":%d,\"TEXCOORD_0\":%d},\"indices\":%d,\"material\":%d}]}",
              d->n_mesh ? "," : "", name, ap, an, at, ai, material);
    d->total_tris += (int)(m->ni / 3);
    return d->n_mesh++;
}

/* A node; mesh/camera -1 for none; rot_y_deg and pitch_deg (about +X, applied first) give its
 * rotation; children: count and list. root != 0 puts it in the scene's node list. */
int doc_node(doc *d, const char *name, int mesh_i, int camera, const float t[3],
             double rot_y_deg, double pitch_deg, const int *children, int nchildren,
             int root) {
    int i;
    sb_printf(&d->nodes, "%s\n    {\"name\":\"%s\"", d->n_node ? "," : "", name);
    if (mesh_i >= 0) sb_printf(&d->nodes, ",\"mesh\":%d", mesh_i);
    if (camera >= 0) sb_printf(&d->nodes, ",\"camera\":%d", camera);
    if (t) sb_printf(&d->nodes, ",\"translation\":[%.9g,%.9g,%.9g]", t[0], t[1], t[2]);
    if (rot_y_deg != 0.0 || pitch_deg != 0.0) {
        /* q = q_y(yaw) * q_x(pitch) */
        double hy = rot_y_deg * PI / 360.0, hx = pitch_deg * PI / 360.0;
        double qx = cos(hy) * sin(hx), qy = sin(hy) * cos(hx), qz = -sin(hy) * sin(hx),
               qw = cos(hy) * cos(hx);
        sb_printf(&d->nodes, ",\"rotation\":[%.9g,%.9g,%.9g,%.9g]", qx, qy, qz, qw);
    }
    if (nchildren > 0) {
        sb_printf(&d->nodes, ",\"children\":[");
        for (i = 0; i < nchildren; i++) sb_printf(&d->nodes, "%s%d", i ? "," : "", children[i]);
        sb_printf(&d->nodes, "]");
    }
    sb_printf(&d->nodes, "}");
    if (root) d->roots[d->n_roots++] = d->n_node;
    return d->n_node++;
}

/* An animation channel on node `node`: path "translation" / "rotation" / "scale", interpolation
 * "LINEAR" / "STEP" / "CUBICSPLINE", n key times and their values (CUBICSPLINE: in-tangent,
 * value, out-tangent per key). Goes into the file's animations[0]. */
void doc_anim(doc *d, int node, const char *path, const char *interp, int n,
              const float *times, const float *values) {
    int comps = !strcmp(path, "rotation") ? 4 : 3, per = !strcmp(interp, "CUBICSPLINE") ? 3 : 1;
    char mm[128];
    int in, out;
    snprintf(mm, sizeof mm, ",\"min\":[%.9g],\"max\":[%.9g]", times[0], times[n - 1]);
    in = doc_accessor(d, doc_view(d, times, (size_t)n * 4, 0), 5126, (uint32_t)n, "SCALAR", mm);
    out = doc_accessor(d, doc_view(d, values, (size_t)n * (size_t)(per * comps) * 4, 0), 5126,
                       (uint32_t)(n * per), comps == 4 ? "VEC4" : "VEC3", NULL);
    sb_printf(&d->samplers, "%s\n      {\"input\":%d,\"output\":%d,\"interpolation\":\"%s\"}",
              d->n_chan ? "," : "", in, out, interp);
    sb_printf(&d->channels, "%s\n      {\"sampler\":%d,\"target\":{\"node\":%d,\"path\":\"%s\"}}",
              d->n_chan ? "," : "", d->n_chan, node, path);
    d->n_chan++;
}

/* Material: base colour, optional base colour texture (image index), emissive factor, emissive
 * texture, emissive strength (1: no extension). */
int doc_material(doc *d, const char *name, const float base[3], int base_tex,
                 const float *emissive, int emissive_tex, double strength) {
    sb_printf(&d->materials,
              "%s\n    {\"name\":\"%s\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[%.9g,%.9g,%.9g,1],"
              "\"metallicFactor\":0,\"roughnessFactor\":1",
              d->n_mat ? "," : "", name, base[0], base[1], base[2]);
    if (base_tex >= 0) sb_printf(&d->materials, ",\"baseColorTexture\":{\"index\":%d}", base_tex);
    sb_printf(&d->materials, "}");
    if (emissive) sb_printf(&d->materials, ",\"emissiveFactor\":[%.9g,%.9g,%.9g]", emissive[0], emissive[1], emissive[2]);
    if (emissive_tex >= 0) sb_printf(&d->materials, ",\"emissiveTexture\":{\"index\":%d}", emissive_tex);
    if (strength != 1.0)
        sb_printf(&d->materials,
                  ",\"extensions\":{\"KHR_materials_emissive_strength\":{\"emissiveStrength\":%.9g}}",
                  strength);
    sb_printf(&d->materials, "}");
    return d->n_mat++;
}

/* An image file next to the .gltf and a texture using it (nearest filtering, clamp). */
int doc_texture(doc *d, const char *uri) {
    sb_printf(&d->images, "%s\n    {\"uri\":\"%s\"}", d->n_img ? "," : "", uri);
    sb_printf(&d->textures, "%s\n    {\"source\":%d,\"sampler\":0}", d->n_img ? "," : "", d->n_img);
    return d->n_img++;
}

static int write_whole(const char *path, const void *p, size_t n) {
    char tmp[4200];
    FILE *f;
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    f = fopen(tmp, "wb");
    if (!f || fwrite(p, 1, n, f) != n || fclose(f) != 0) {
        fprintf(stderr, "%s: cannot write\n", tmp);
        return 0;
    }
    if (rename(tmp, path) != 0) {
        fprintf(stderr, "%s: cannot rename\n", path);
        return 0;
    }
    return 1;
}

/* Writes DIR/NAME.gltf and DIR/NAME.bin. camera: yfov (rad), 0 for none. */
int doc_write(doc *d, const char *dir, const char *name, double yfov, double aspect) {
    strbuf j = {NULL, 0, 0};
    char path[4096];
    int i, ok;
    sb_printf(&j, "{\n  \"asset\":{\"version\":\"2.0\",\"generator\":\"alvis data/mkscene.c\"},\n");
    sb_printf(&j, "  \"extensionsUsed\":[\"KHR_materials_emissive_strength\"],\n");
    sb_printf(&j, "  \"scene\":0,\n  \"scenes\":[{\"name\":\"%s\",\"nodes\":[", name);
    for (i = 0; i < d->n_roots; i++) sb_printf(&j, "%s%d", i ? "," : "", d->roots[i]);
    sb_printf(&j, "]}],\n  \"nodes\":[%s\n  ],\n", d->nodes.p);
    if (yfov > 0)
        sb_printf(&j,
                  "  \"cameras\":[{\"name\":\"camera\",\"type\":\"perspective\",\"perspective\":"
                  "{\"yfov\":%.9g,\"aspectRatio\":%.9g,\"znear\":0.05,\"zfar\":100}}],\n",
                  yfov, aspect);
    sb_printf(&j, "  \"meshes\":[%s\n  ],\n", d->meshes.p);
    sb_printf(&j, "  \"materials\":[%s\n  ],\n", d->materials.p);
    if (d->n_chan)
        sb_printf(&j, "  \"animations\":[{\"name\":\"%s\",\"samplers\":[%s\n    ],\"channels\":[%s\n    ]}],\n",
                  name, d->samplers.p, d->channels.p);
    if (d->n_img)
        sb_printf(&j,
                  "  \"samplers\":[{\"magFilter\":9728,\"minFilter\":9728,\"wrapS\":33071,\"wrapT\":33071}],\n"
                  "  \"images\":[%s\n  ],\n  \"textures\":[%s\n  ],\n",
                  d->images.p, d->textures.p);
    sb_printf(&j, "  \"buffers\":[{\"uri\":\"%s.bin\",\"byteLength\":%zu}],\n", name, d->bin.n);
    sb_printf(&j, "  \"bufferViews\":[%s\n  ],\n", d->views.p);
    sb_printf(&j, "  \"accessors\":[%s\n  ]\n}\n", d->accessors.p);
    snprintf(path, sizeof path, "%s/%s.bin", dir, name);
    ok = write_whole(path, d->bin.p, d->bin.n);
    snprintf(path, sizeof path, "%s/%s.gltf", dir, name);
    ok = ok && write_whole(path, j.p, j.n);
    free(j.p);
    if (ok) printf("%s: %d triangles\n", path, d->total_tris);
    return ok;
}
