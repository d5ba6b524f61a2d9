/* alvis platform: `--light [NAME=]FILE` bindings that name a material (issue 19): one video
 * drives every panel of a wall; a light's or mesh's name (or none) keeps driving one light. */
#include <math.h>
#include <string.h>

#include "alvis_light_bind.h"

static double len3(const float v[3]) {
    return sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
}

int alvis_light_bind_material(const alvis_scene *sc, const char *name) {
    if (!sc || !name) return -1;
    for (uint32_t l = 0; l < sc->light_count; l++) {
        const alvis_light *li = &sc->lights[l];
        if (!strcmp(li->name, name)) return -1;
        if (li->mesh < sc->mesh_count && !strcmp(sc->meshes[li->mesh].name, name)) return -1;
    }
    for (uint32_t l = 0; l < sc->light_count; l++) {
        const alvis_light *li = &sc->lights[l];
        int m = li->mesh < sc->mesh_count ? sc->meshes[li->mesh].material : -1;
        if (m >= 0 && (uint32_t)m < sc->material_count && !strcmp(sc->materials[m].name, name))
            return m;
    }
    return -1;
}

void alvis_light_bind_size(const alvis_scene *sc, const char *name, int light, int longest,
                           int *w, int *h) {
    const alvis_light *l = &sc->lights[light];
    double ls = len3(l->edge_s), lt = len3(l->edge_t);
    /* the image's horizontal axis is the uv u direction: s if uv_s is mostly along u */
    int us = fabs(l->uv_s[0]) + fabs(l->uv_t[0]) > 0 ? fabs(l->uv_s[0]) >= fabs(l->uv_t[0]) : 1;
    double wu = us ? ls : lt, hv = us ? lt : ls;
    if (alvis_light_bind_material(sc, name) >= 0) {
        /* the whole texture: this panel's world extent over the uv span it covers */
        double du = us ? fabs(l->uv_s[0]) : fabs(l->uv_t[0]);
        double dv = us ? fabs(l->uv_t[1]) : fabs(l->uv_s[1]);
        if (du > 0 && dv > 0) {
            wu /= du;
            hv /= dv;
        }
    }
    if (!(wu > 0) || !(hv > 0) || !isfinite(wu) || !isfinite(hv)) wu = hv = 1;
    if (wu >= hv) {
        *w = longest;
        *h = (int)fmax(1.0, floor(longest * hv / wu + 0.5));
    } else {
        *h = longest;
        *w = (int)fmax(1.0, floor(longest * wu / hv + 0.5));
    }
}

alvis_status alvis_light_bind_frame(alvis_renderer *ren, alvis_scene *sc, const char *name,
                                    int light, alvis_image *img) {
    int m = alvis_light_bind_material(sc, name);
    if (m < 0) {
        sc->lights[light].image = img;
        return ren ? alvis_renderer_set_light_pixels(ren, (uint32_t)light, img->rgb, img->width,
                                                     img->height)
                   : ALVIS_OK;
    }
    for (uint32_t l = 0; l < sc->light_count; l++)
        if (sc->lights[l].mesh < sc->mesh_count && sc->meshes[sc->lights[l].mesh].material == m)
            sc->lights[l].image = img;
    return ren ? alvis_renderer_set_material_light_pixels(ren, (uint32_t)m, img->rgb, img->width,
                                                          img->height)
               : ALVIS_OK;
}
