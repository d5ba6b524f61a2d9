/* alvis gles: scene, camera and light content uploads (gles/alvis.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <GLES3/gl31.h>
#include <cglm/cglm.h>

#include "gl_util.h"
#include "renderer_internal.h"

static GLuint upload_rgba(const float *rgb, int w, int h) {
    float *rgba = malloc((size_t)w * (size_t)h * 4 * sizeof(float));
    if (!rgba) return 0;
    for (size_t i = 0; i < (size_t)w * (size_t)h; i++) {
        for (int c = 0; c < 3; c++) {
            float v = rgb[i * 3 + (size_t)c];
            rgba[i * 4 + (size_t)c] = isfinite(v) ? v : 0.0f;
        }
        rgba[i * 4 + 3] = 1.0f;
    }
    GLuint t;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_2D, t);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32F, w, h);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, GL_FLOAT, rgba);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    free(rgba);
    return t;
}

/* (p - origin) . dual_s = s for points of the light's plane (dual basis of edge_s, edge_t). */
static void light_dual(alvis_gles_light *gl) {
    const alvis_light *l = &gl->light;
    float ss = glm_vec3_dot((float *)l->edge_s, (float *)l->edge_s);
    float tt = glm_vec3_dot((float *)l->edge_t, (float *)l->edge_t);
    float st = glm_vec3_dot((float *)l->edge_s, (float *)l->edge_t);
    float det = ss * tt - st * st;
    if (!(fabsf(det) > 0.0f)) det = 1.0f;
    for (int i = 0; i < 3; i++) {
        gl->dual_s[i] = (tt * l->edge_s[i] - st * l->edge_t[i]) / det;
        gl->dual_t[i] = (ss * l->edge_t[i] - st * l->edge_s[i]) / det;
    }
}

static alvis_status set_light_image(alvis_renderer *r, alvis_gles_light *gl, const float *rgb,
                                    int w, int h) {
    size_t n = (size_t)w * (size_t)h * 3;
    if (gl->tex && (gl->tex_w != w || gl->tex_h != h)) {
        glDeleteTextures(1, &gl->tex);
        glDeleteTextures(1, &gl->tex_back);
        gl->tex = gl->tex_back = 0;
    }
    float *px = gl->pixels;
    if (!px || gl->image.width != w || gl->image.height != h) {
        px = realloc(gl->pixels, n * sizeof(float));
        if (!px) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: light image: out of memory");
    }
    memcpy(px, rgb, n * sizeof(float));
    gl->pixels = px;
    gl->image.width = w;
    gl->image.height = h;
    gl->image.rgb = px;
    gl->light.image = &gl->image;
    if (!gl->tex) {
        gl->tex = upload_rgba(px, w, h);
        gl->tex_w = w;
        gl->tex_h = h;
    } else {
        float *rgba = malloc((size_t)w * (size_t)h * 4 * sizeof(float));
        if (!rgba) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: light image: out of memory");
        for (size_t i = 0; i < (size_t)w * (size_t)h; i++) {
            for (int c = 0; c < 3; c++) {
                float v = px[i * 3 + (size_t)c];
                rgba[i * 4 + (size_t)c] = isfinite(v) ? v : 0.0f;
            }
            rgba[i * 4 + 3] = 1.0f;
        }
        /* double-buffered: write the texture the previous frame did not read, so the
         * upload never waits for draws still in flight that sample the other one */
        if (!gl->tex_back) {
            gl->tex_back = upload_rgba(px, w, h);
        } else {
            glBindTexture(GL_TEXTURE_2D, gl->tex_back);
            glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, GL_FLOAT, rgba);
        }
        GLuint t = gl->tex;
        gl->tex = gl->tex_back;
        gl->tex_back = t;
        free(rgba);
    }
    gl->app_tex = 0;
    gl->content_serial++;
    r->light_serial++;
    return ALVIS_OK;
}

/* The vertex buffer (position, normal, uv interleaved), the index buffer and their VAO. */
static alvis_status upload_vertices(alvis_renderer *r, const alvis_scene *s) {
    size_t nv = s->vertex_count;
    float *vb = malloc((nv ? nv : 1) * 8 * sizeof(float));
    if (!vb) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: scene: out of memory");
    for (size_t v = 0; v < nv; v++) {
        float *o = vb + v * 8;
        for (int c = 0; c < 3; c++) {
            float p = s->positions[v * 3 + (size_t)c], n = s->normals[v * 3 + (size_t)c];
            o[c] = isfinite(p) ? p : 0.0f;
            o[3 + c] = isfinite(n) ? n : 0.0f;
        }
        o[6] = s->uvs ? s->uvs[v * 2] : 0.0f;
        o[7] = s->uvs ? s->uvs[v * 2 + 1] : 0.0f;
    }
    glGenVertexArrays(1, &r->sc.vao);
    glBindVertexArray(r->sc.vao);
    glGenBuffers(1, &r->sc.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, r->sc.vbo);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)((nv ? nv : 1) * 8 * sizeof(float)), vb,
                 GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glEnableVertexAttribArray(1);
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 32, (const void *)0);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 32, (const void *)12);
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 32, (const void *)24);
    glGenBuffers(1, &r->sc.ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, r->sc.ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                 (GLsizeiptr)((s->triangle_count ? s->triangle_count : 1) * 3 * sizeof(uint32_t)),
                 s->indices, GL_STATIC_DRAW);
    glBindVertexArray(0);
    r->sc.geometry_bytes = nv * 32 + (uint64_t)s->triangle_count * 12;
    free(vb);
    return ALVIS_OK;
}

/* The occluder triangles for the voxelizers: exactly those core's voxelizer would consider
 * (non-emissive meshes, finite vertices; core skips zero-area ones itself, so do we in the
 * shader with the same test), and each mesh's box of them. */
static alvis_status upload_occluders(alvis_renderer *r, const alvis_scene *s) {
    size_t nt = s->triangle_count;
    float *tb = malloc((nt ? nt : 1) * 12 * sizeof(float)), *dirs = NULL, *db = NULL;
    if (!tb) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: scene: out of memory");
    alvis_status ist = alvis_gles__inset_dirs(r, s, &dirs);
    if (ist != ALVIS_OK) {
        free(tb);
        return ist;
    }
    if (dirs && !(db = calloc((nt ? nt : 1) * 12, sizeof(float)))) {
        free(tb);
        free(dirs);
        return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: scene: out of memory");
    }
    r->sc.occluder_static = 0;
    /* static meshes' triangles first, then the dynamic ones': a moved dynamic mesh then
     * re-voxelizes only its range on top of a copy of the static grid */
    uint32_t kept = 0;
    for (int pass = 0; pass < 2; pass++) {
        for (size_t t = 0; t < nt; t++) {
            uint32_t m = s->tri_mesh[t];
            if (m >= s->mesh_count || (s->meshes[m].dynamic != 0) != pass) continue;
            int mat = s->meshes[m].material;
            if (mat >= 0 && (uint32_t)mat < s->material_count &&
                alvis_material_is_emissive(&s->materials[mat]))
                continue;
            int finite = 1;
            float *o = tb + (size_t)kept * 12;
            for (int k = 0; k < 3; k++) {
                uint32_t vi = s->indices[t * 3 + (size_t)k];
                if (vi >= s->vertex_count) { finite = 0; break; }
                for (int c = 0; c < 3; c++) {
                    float p = s->positions[(size_t)vi * 3 + (size_t)c];
                    if (!isfinite(p)) finite = 0;
                    o[k * 4 + c] = p;
                    if (db) db[(size_t)kept * 12 + (size_t)k * 4 + (size_t)c] = dirs[(size_t)vi * 3 + (size_t)c];
                }
                o[k * 4 + 3] = (float)m;
            }
            if (!finite) continue;
            kept++;
            if (!pass) r->sc.occluder_static = kept;
            alvis_gles_mesh *gm = &r->sc.meshes[m];
            for (int k = 0; k < 3; k++) {
                for (int c = 0; c < 3; c++) {
                    float p = o[k * 4 + c];
                    if (!gm->has_box || p < gm->box_min[c]) gm->box_min[c] = p;
                    if (!gm->has_box || p > gm->box_max[c]) gm->box_max[c] = p;
                }
                gm->has_box = 1;
            }
        }
    }
    r->sc.occluder_count = kept;
    /* each mesh's bounding sphere about its box centre (h-incr: tighter bounds when it turns) */
    for (uint32_t t = 0; t < kept; t++) {
        alvis_gles_mesh *gm = &r->sc.meshes[(uint32_t)tb[t * 12 + 3]];
        for (int k = 0; k < 3; k++) {
            float d2 = 0.0f;
            for (int c = 0; c < 3; c++) {
                float d = tb[t * 12 + (size_t)k * 4 + (size_t)c] - 0.5f * (gm->box_min[c] + gm->box_max[c]);
                d2 += d * d;
            }
            if (sqrtf(d2) > gm->sphere_r) gm->sphere_r = sqrtf(d2);
        }
    }
    glGenBuffers(1, &r->sc.ssbo_tris);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->sc.ssbo_tris);
    glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)((kept ? kept : 1) * 12 * sizeof(float)),
                 tb, GL_STATIC_DRAW);
    r->sc.geometry_bytes += (uint64_t)kept * 48;
    free(dirs);
    if (db) { /* kept for the inset at each cell size (pass_voxels.c) */
        r->sc.occ_rest = tb;
        r->sc.occ_dirs = db;
    } else {
        free(tb);
    }
    r->sc.occ_cell = 0.0f;
    return ALVIS_OK;
}

/* The scene's objects, and every pass's buffers that depend on it. */
void alvis_gles__free_scene(alvis_renderer *r) {
    alvis_gles__vpls_free(r);
    alvis_gles__voxels_free(r);
    alvis_gles__gather_free(r);
    glDeleteBuffers(1, &r->sc.vbo);
    glDeleteBuffers(1, &r->sc.ibo);
    glDeleteVertexArrays(1, &r->sc.vao);
    glDeleteBuffers(1, &r->sc.ssbo_tris);
    glDeleteBuffers(1, &r->sc.ssbo_mesh_xf);
    r->sc.vbo = r->sc.ibo = r->sc.vao = r->sc.ssbo_tris = r->sc.ssbo_mesh_xf = 0;
    free(r->sc.occ_rest);
    free(r->sc.occ_dirs);
    free(r->sc.occ_thick);
    r->sc.occ_rest = r->sc.occ_dirs = r->sc.occ_thick = NULL;
    for (uint32_t i = 0; i < r->sc.image_count; i++) glDeleteTextures(1, &r->sc.image_tex[i]);
    for (uint32_t i = 0; i < r->sc.light_count; i++) {
        alvis_gles_light *l = &r->sc.lights[i];
        glDeleteTextures(1, &l->tex);
        glDeleteTextures(1, &l->tex_back);
        free(l->pixels);
    }
    free(r->sc.image_tex);
    free(r->sc.image_bytes);
    free(r->sc.lights);
    free(r->sc.meshes);
    free(r->sc.materials);
    free(r->sc.tri_mesh);
    r->sc.image_tex = NULL;
    r->sc.image_bytes = NULL;
    r->sc.lights = NULL;
    r->sc.meshes = NULL;
    r->sc.materials = NULL;
    r->sc.tri_mesh = NULL;
    r->sc.image_count = r->sc.light_count = r->sc.mesh_count = r->sc.material_count = 0;
    r->sc.triangle_count = 0;
    r->has_scene = 0;
}

/* API hook: wrapped by alvis_renderer_set_scene (gles/api.c) */
alvis_status alvis_gles__set_scene(alvis_renderer *r, const alvis_scene *s) {
    if (!r || !s) return ALVIS_E_ARGUMENT;
    r->err[0] = '\0';
    /* free the old scene (GL objects and copies) */
    alvis_gles__free_scene(r);
    if (s->light_count > ALVIS_GLES_MAX_LIGHTS)
        return alvis_gles__fail(r, ALVIS_E_LIMIT, "gles: scene has %u lights (at most %d, ALVIS_LIGHTS_MAX)",
                                (unsigned)s->light_count, ALVIS_GLES_MAX_LIGHTS);
    r->sc.mesh_count = s->mesh_count;
    r->sc.material_count = s->material_count;
    r->sc.image_count = s->image_count;
    r->sc.light_count = s->light_count;
    r->sc.triangle_count = s->triangle_count;
    r->sc.vertex_count = s->vertex_count;
    r->sc.meshes = calloc(s->mesh_count ? s->mesh_count : 1, sizeof *r->sc.meshes);
    r->sc.materials = calloc(s->material_count ? s->material_count : 1, sizeof *r->sc.materials);
    r->sc.image_tex = calloc(s->image_count ? s->image_count : 1, sizeof *r->sc.image_tex);
    r->sc.image_bytes = calloc(s->image_count ? s->image_count : 1, sizeof *r->sc.image_bytes);
    r->sc.lights = calloc(s->light_count ? s->light_count : 1, sizeof *r->sc.lights);
    r->sc.tri_mesh = calloc(s->triangle_count ? s->triangle_count : 1, sizeof *r->sc.tri_mesh);
    if (!r->sc.meshes || !r->sc.materials || !r->sc.image_tex || !r->sc.image_bytes || !r->sc.lights ||
        !r->sc.tri_mesh)
        return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: scene: out of memory");
    memcpy(r->sc.materials, s->materials, s->material_count * sizeof *r->sc.materials);
    if (s->triangle_count) memcpy(r->sc.tri_mesh, s->tri_mesh, s->triangle_count * sizeof(uint32_t));
    for (uint32_t m = 0; m < s->mesh_count; m++) {
        alvis_gles_mesh *gm = &r->sc.meshes[m];
        gm->first_triangle = s->meshes[m].first_triangle;
        gm->triangle_count = s->meshes[m].triangle_count;
        gm->material = s->meshes[m].material;
        gm->dynamic = s->meshes[m].dynamic;
        gm->light = -1;
        memset(gm->transform, 0, sizeof gm->transform);
        gm->transform[0] = gm->transform[5] = gm->transform[10] = gm->transform[15] = 1.0f;
    }
    for (uint32_t l = 0; l < s->light_count; l++) {
        alvis_gles_light *gl = &r->sc.lights[l];
        gl->light = s->lights[l];
        gl->light.image = NULL;
        gl->rest_light = gl->light; /* h-anim: moving lights */
        if (s->lights[l].mesh < s->mesh_count) r->sc.meshes[s->lights[l].mesh].light = (int)l;
        light_dual(gl);
        const alvis_image *img = s->lights[l].image;
        uint32_t owner = l; /* issue 19: panels of one material and image upload it once */
        for (uint32_t k = 0; k < l && owner == l; k++)
            if (s->lights[k].image == img && img && r->sc.lights[k].tex &&
                s->meshes[s->lights[k].mesh].material == s->meshes[s->lights[l].mesh].material)
                owner = k;
        if (owner != l) {
            alvis_gles__light_share(r, l, owner);
        } else if (img && img->rgb && img->width > 0 && img->height > 0) {
            alvis_status st = set_light_image(r, gl, img->rgb, img->width, img->height);
            if (st != ALVIS_OK) return st;
        }
        gl->content_serial = 1;
    }
    for (uint32_t i = 0; i < s->image_count; i++) {
        const alvis_image *img = &s->images[i];
        if (img->rgb && img->width > 0 && img->height > 0) {
            r->sc.image_tex[i] = upload_rgba(img->rgb, img->width, img->height);
            r->sc.image_bytes[i] = (uint64_t)img->width * (uint64_t)img->height * 16;
        }
    }
    alvis_status ust = upload_vertices(r, s);
    if (ust == ALVIS_OK) ust = upload_occluders(r, s);
    if (ust != ALVIS_OK) return ust;
    glGenBuffers(1, &r->sc.ssbo_mesh_xf);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->sc.ssbo_mesh_xf);
    float *xf = malloc((s->mesh_count ? s->mesh_count : 1) * 16 * sizeof(float));
    if (!xf) return alvis_gles__fail(r, ALVIS_E_NO_MEMORY, "gles: scene: out of memory");
    for (uint32_t m = 0; m < s->mesh_count; m++) memcpy(xf + m * 16, r->sc.meshes[m].transform, 64);
    glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)((s->mesh_count ? s->mesh_count : 1) * 64),
                 xf, GL_DYNAMIC_DRAW);
    free(xf);
    memcpy(r->sc.bounds_min, s->bounds_min, sizeof r->sc.bounds_min);
    memcpy(r->sc.bounds_max, s->bounds_max, sizeof r->sc.bounds_max);
    if (s->has_camera) r->camera = s->camera;
    else alvis_camera_fit(s->bounds_min, s->bounds_max, &r->camera);
    r->has_camera = 1;
    r->has_scene = 1;
    r->ga.vis_snap = 0; /* h-incr: no transforms recorded with the visibility cache yet */
    r->st.geometry_dirty = 1;
    r->st.classes_dirty = 1;
    r->st.frame_valid = 0;
    r->geometry_serial++;
    r->camera_serial++;
    r->light_serial++;
    return alvis_gles__check("gles: set_scene", r->err, sizeof r->err);
}

/* BEGIN h-anim: moving lights. The light of a moved emissive mesh is its imported rectangle
 * under the transform (as the G-buffer and the voxelizer place its triangles; a mirroring
 * transform flips the front as it flips the winding). Its VPLs are reselected at the next frame
 * (content_serial), and the new VPL positions change the VPL hash, so the visibility cache is
 * invalidated; geometry_serial (set by the caller) invalidates the rest. */
static alvis_status move_light(alvis_renderer *r, alvis_gles_light *gl, const float *m) {
    const alvis_light *R = &gl->rest_light;
    alvis_light *L = &gl->light;
    float c[3], rc[3], len, side;
    for (int k = 0; k < 3; k++) {
        L->origin[k] = m[k] * R->origin[0] + m[4 + k] * R->origin[1] + m[8 + k] * R->origin[2] + m[12 + k];
        L->edge_s[k] = m[k] * R->edge_s[0] + m[4 + k] * R->edge_s[1] + m[8 + k] * R->edge_s[2];
        L->edge_t[k] = m[k] * R->edge_t[0] + m[4 + k] * R->edge_t[1] + m[8 + k] * R->edge_t[2];
    }
    c[0] = L->edge_s[1] * L->edge_t[2] - L->edge_s[2] * L->edge_t[1];
    c[1] = L->edge_s[2] * L->edge_t[0] - L->edge_s[0] * L->edge_t[2];
    c[2] = L->edge_s[0] * L->edge_t[1] - L->edge_s[1] * L->edge_t[0];
    rc[0] = R->edge_s[1] * R->edge_t[2] - R->edge_s[2] * R->edge_t[1];
    rc[1] = R->edge_s[2] * R->edge_t[0] - R->edge_s[0] * R->edge_t[2];
    rc[2] = R->edge_s[0] * R->edge_t[1] - R->edge_s[1] * R->edge_t[0];
    side = rc[0] * R->normal[0] + rc[1] * R->normal[1] + rc[2] * R->normal[2] < 0.0f ? -1.0f : 1.0f;
    len = sqrtf(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    if (!(len > 0.0f) || !isfinite(len)) {
        *L = *R;
        return alvis_gles__fail(r, ALVIS_E_DEGENERATE, "gles: light '%s': the transform collapses it", R->name);
    }
    for (int k = 0; k < 3; k++) L->normal[k] = side * c[k] / len;
    L->area = len;
    light_dual(gl);
    gl->content_serial++;
    r->light_serial++;
    return ALVIS_OK;
}
/* END h-anim */

/* API hook: wrapped by alvis_renderer_set_mesh_transform (gles/api.c) */
alvis_status alvis_gles__set_mesh_transform(alvis_renderer *r, uint32_t mesh,
                                               const float transform[16]) {
    if (!r || !transform) return ALVIS_E_ARGUMENT;
    if (!r->has_scene || mesh >= r->sc.mesh_count)
        return alvis_gles__fail(r, ALVIS_E_ARGUMENT, "gles: no mesh %u", (unsigned)mesh);
    for (int i = 0; i < 16; i++)
        if (!isfinite(transform[i]))
            return alvis_gles__fail(r, ALVIS_E_NON_FINITE, "gles: mesh %u: non-finite transform",
                                    (unsigned)mesh);
    if (!memcmp(r->sc.meshes[mesh].transform, transform, 64)) return ALVIS_OK;
    /* BEGIN h-anim: moving lights */
    if (r->sc.meshes[mesh].light >= 0) {
        alvis_status st = move_light(r, &r->sc.lights[r->sc.meshes[mesh].light], transform);
        if (st != ALVIS_OK) return st;
    }
    /* END h-anim */
    memcpy(r->sc.meshes[mesh].transform, transform, 64);
    if (!r->sc.meshes[mesh].dynamic) r->sc.static_serial++; /* the static voxels change too */
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->sc.ssbo_mesh_xf);
    glBufferSubData(GL_SHADER_STORAGE_BUFFER, (GLintptr)mesh * 64, 64, transform);
    r->st.geometry_dirty = 1;
    r->st.classes_dirty = 1;
    r->geometry_serial++;
    return ALVIS_OK;
}

/* API hook: wrapped by alvis_renderer_set_camera (gles/api.c) */
alvis_status alvis_gles__set_camera(alvis_renderer *r, const alvis_camera *c) {
    if (!r || !c) return ALVIS_E_ARGUMENT;
    for (int i = 0; i < 16; i++)
        if (!isfinite(c->world[i]))
            return alvis_gles__fail(r, ALVIS_E_NON_FINITE, "gles: camera: non-finite transform");
    if (!(c->yfov > 0.0f && c->yfov < 3.14f))
        return alvis_gles__fail(r, ALVIS_E_ARGUMENT, "gles: camera: yfov out of (0, pi)");
    if (r->has_camera && !memcmp(&r->camera, c, sizeof *c)) return ALVIS_OK;
    r->camera = *c;
    r->has_camera = 1;
    r->camera_serial++;
    return ALVIS_OK;
}

/* API hook: wrapped by alvis_renderer_set_light_pixels (gles/api.c) */
alvis_status alvis_gles__set_light_pixels(alvis_renderer *r, uint32_t light, const float *rgb,
                                             int width, int height) {
    if (!r || !rgb || width <= 0 || height <= 0 || width > 16384 || height > 16384)
        return ALVIS_E_ARGUMENT;
    if (light >= r->sc.light_count)
        return alvis_gles__fail(r, ALVIS_E_NOT_FOUND, "gles: no light %u", (unsigned)light);
    alvis_gles_light *gl = &r->sc.lights[light];
    alvis_status ust = alvis_gles__light_unshare(r, light); /* issue 19: its own content now */
    if (ust != ALVIS_OK) return ust;
    /* unchanged content: nothing to redo (a still image, a paused video) */
    if (!gl->app_tex && gl->pixels && gl->image.width == width && gl->image.height == height &&
        !memcmp(gl->pixels, rgb, (size_t)width * (size_t)height * 3 * sizeof(float)))
        return ALVIS_OK;
    return set_light_image(r, gl, rgb, width, height);
}

/* API hook: wrapped by alvis_renderer_set_light_texture (gles/api.c) */
alvis_status alvis_gles__set_light_texture(alvis_renderer *r, uint32_t light,
                                              unsigned int texture, int width, int height,
                                              alvis_texture_encoding encoding) {
    if (!r) return ALVIS_E_ARGUMENT;
    if (light >= r->sc.light_count)
        return alvis_gles__fail(r, ALVIS_E_NOT_FOUND, "gles: no light %u", (unsigned)light);
    alvis_gles_light *gl = &r->sc.lights[light];
    alvis_status ust = alvis_gles__light_unshare(r, light); /* issue 19: its own content now */
    if (ust != ALVIS_OK) return ust;
    if (texture && (width <= 0 || height <= 0 || !glIsTexture(texture)))
        return alvis_gles__fail(r, ALVIS_E_ARGUMENT, "gles: light %u: texture %u is not a %s",
                                (unsigned)light, texture, "valid GL texture of that size");
    gl->app_tex = texture;
    gl->app_w = width;
    gl->app_h = height;
    gl->app_srgb = encoding == ALVIS_TEXTURE_SRGB;
    gl->content_serial++;
    r->light_serial++;
    return ALVIS_OK;
}

/* BEGIN h-incr: what moved since the visibility cache was written. */
void alvis_gles__vis_snapshot(alvis_renderer *r) {
    for (uint32_t m = 0; m < r->sc.mesh_count; m++)
        memcpy(r->sc.meshes[m].vis_transform, r->sc.meshes[m].transform, 64);
    r->ga.vis_grid = r->vox.grid;
    r->ga.vis_snap = 1;
}

void alvis_gles__mesh_bounds(const alvis_gles_mesh *gm, const float *xf, float lo[3], float hi[3]) {
    mat4 x;
    memcpy(x, xf, sizeof x);
    for (int c = 0; c < 8; c++) {
        vec4 p = {(c & 1) ? gm->box_max[0] : gm->box_min[0], (c & 2) ? gm->box_max[1] : gm->box_min[1],
                  (c & 4) ? gm->box_max[2] : gm->box_min[2], 1.0f};
        vec4 q;
        glm_mat4_mulv(x, p, q);
        for (int k = 0; k < 3; k++) {
            if (!c || q[k] < lo[k]) lo[k] = q[k];
            if (!c || q[k] > hi[k]) hi[k] = q[k];
        }
    }
    /* the sphere's image is an ellipsoid whose extent along axis k is r times the norm of
     * row k (the radius grown a little for its float evaluation) */
    vec4 c = {0.5f * (gm->box_min[0] + gm->box_max[0]), 0.5f * (gm->box_min[1] + gm->box_max[1]),
              0.5f * (gm->box_min[2] + gm->box_max[2]), 1.0f}, tc;
    glm_mat4_mulv(x, c, tc);
    float rad = gm->sphere_r * (1.0f + 1e-5f) + 1e-6f;
    for (int k = 0; k < 3; k++) {
        float e = rad * sqrtf(xf[k] * xf[k] + xf[4 + k] * xf[4 + k] + xf[8 + k] * xf[8 + k]);
        if (tc[k] - e > lo[k]) lo[k] = tc[k] - e;
        if (tc[k] + e < hi[k]) hi[k] = tc[k] + e;
    }
}

/* The cells mesh gm's voxels can occupy under transform xf, as a world box: a triangle sets
 * the cells from floor(lo - slack) to floor(hi + slack) of its box in cell units (core's
 * voxelizer), so their union's faces lie on those cells' outer faces; allowing for rounding. */
static void swept_box(const alvis_gles_mesh *gm, const float *xf, const alvis_voxel_grid *g,
                      float lo[3], float hi[3]) {
    alvis_gles__mesh_bounds(gm, xf, lo, hi);
    const float e = ALVIS_VOXEL_SLACK + ALVIS_GLES_SWEPT_ROUND_CELLS;
    for (int k = 0; k < 3; k++) {
        float a = floorf((lo[k] - g->origin[k]) * g->inv_cell - e);
        float b = floorf((hi[k] - g->origin[k]) * g->inv_cell + e) + 1.0f;
        lo[k] = g->origin[k] + (a - ALVIS_GLES_SWEPT_ROUND_CELLS) * g->cell;
        hi[k] = g->origin[k] + (b + ALVIS_GLES_SWEPT_ROUND_CELLS) * g->cell;
    }
}

static float box_volume(const float lo[3], const float hi[3]) {
    return (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
}

/* Merges the pair of boxes whose union grows the volume least (the merged box holds both). */
static void merge_closest(alvis_gles_gather *ga) {
    int bi = 0, bj = 1;
    float best = INFINITY;
    for (int i = 0; i < ga->box_count; i++)
        for (int j = i + 1; j < ga->box_count; j++) {
            float lo[3], hi[3];
            for (int k = 0; k < 3; k++) {
                lo[k] = fminf(ga->box_lo[i][k], ga->box_lo[j][k]);
                hi[k] = fmaxf(ga->box_hi[i][k], ga->box_hi[j][k]);
            }
            float grow = box_volume(lo, hi) - box_volume(ga->box_lo[i], ga->box_hi[i]) -
                         box_volume(ga->box_lo[j], ga->box_hi[j]);
            if (grow < best) best = grow, bi = i, bj = j;
        }
    for (int k = 0; k < 3; k++) {
        ga->box_lo[bi][k] = fminf(ga->box_lo[bi][k], ga->box_lo[bj][k]);
        ga->box_hi[bi][k] = fmaxf(ga->box_hi[bi][k], ga->box_hi[bj][k]);
    }
    ga->box_count--;
    memcpy(ga->box_lo[bj], ga->box_lo[ga->box_count], 12);
    memcpy(ga->box_hi[bj], ga->box_hi[ga->box_count], 12);
}

/* The voxels that can differ from the cache's grid are those the moved meshes' triangles set
 * then or now: each lies in the cells of the mesh's box under the old or the new transform.
 * Two boxes a moved mesh (merged when over the shader's array), in world units. */
int alvis_gles__swept_boxes(alvis_renderer *r) {
    alvis_gles_gather *ga = &r->ga;
    const alvis_voxel_grid *g = &r->vox.grid, *o = &ga->vis_grid;
    ga->box_count = 0;
    if (!ga->vis_snap || memcmp(g->res, o->res, sizeof g->res) || memcmp(g->origin, o->origin, 12) ||
        g->cell != o->cell)
        return -1;
    for (uint32_t m = 0; m < r->sc.mesh_count; m++) {
        const alvis_gles_mesh *gm = &r->sc.meshes[m];
        if (!memcmp(gm->transform, gm->vis_transform, 64)) continue;
        /* a light's mesh moves its VPLs (the hash catches that) and its G-buffer pixels; a
         * mesh without occluder triangles is not in the grid but may be in the G-buffer */
        if (gm->light >= 0 || !gm->has_box) return -1;
        for (int t = 0; t < 2; t++) {
            if (ga->box_count == ALVIS_GLES_SWEPT_MAX) merge_closest(ga);
            swept_box(gm, t ? gm->transform : gm->vis_transform, g, ga->box_lo[ga->box_count],
                      ga->box_hi[ga->box_count]);
            ga->box_count++;
        }
    }
    return ga->box_count;
}
/* END h-incr */
