/* alvis core: status codes, the scene model and the light model.
 *
 * Everything here is plain data in caller-owned memory. core/ never allocates, never
 * prints, never touches GL or files: the importer (platform/) fills these structs, and the
 * renderers (core CPU path, gles/) read them. C99, compiles as C++ too. */
#ifndef ALVIS_BASE_H
#define ALVIS_BASE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- status codes: one X-macro table gives the enum and the messages ---- */
#define ALVIS_STATUS_LIST(X)                                                     \
    X(ALVIS_OK, "ok")                                                            \
    X(ALVIS_E_ARGUMENT, "invalid argument")                                      \
    X(ALVIS_E_CAPACITY, "capacity exceeded")                                     \
    X(ALVIS_E_DEGENERATE, "degenerate geometry")                                 \
    X(ALVIS_E_NON_FINITE, "non-finite value")                                    \
    X(ALVIS_E_NOT_PLANAR, "emissive primitive is not planar")                    \
    X(ALVIS_E_NOT_PARALLELOGRAM, "emissive primitive is not a parallelogram")     \
    X(ALVIS_E_UV_NOT_AFFINE, "emissive primitive's uv mapping is not affine")    \
    X(ALVIS_E_NO_LIGHT, "scene has no emissive primitive")                       \
    X(ALVIS_E_NO_CAMERA, "scene has no camera")                                  \
    X(ALVIS_E_IO, "input/output error")                                          \
    X(ALVIS_E_PARSE, "malformed input")                                          \
    X(ALVIS_E_UNSUPPORTED, "unsupported feature")                                \
    X(ALVIS_E_NOT_FOUND, "not found")                                            \
    X(ALVIS_E_LIMIT, "exceeds a device or implementation limit")                 \
    X(ALVIS_E_GL, "OpenGL ES error")                                             \
    X(ALVIS_E_SHADER, "shader compile or link failed")                           \
    X(ALVIS_E_NO_MEMORY, "out of memory")

typedef enum alvis_status {
#define ALVIS__ENUM(id, msg) id,
    ALVIS_STATUS_LIST(ALVIS__ENUM)
#undef ALVIS__ENUM
    ALVIS_STATUS_COUNT
} alvis_status;

/* Message for a status; never NULL (unknown codes give "unknown status"). */
const char *alvis_status_message(alvis_status s);

#define ALVIS_NAME_MAX 64

/* A linear-RGB float image. Row 0 is the top row, which is uv v = 0 (glTF). */
typedef struct alvis_image {
    int width, height;
    float *rgb; /* width * height * 3 floats, row-major */
} alvis_image;

/* Nearest-texel lookup with clamp-to-edge: texel (floor(u*W), floor(v*H)). A NULL or
 * empty image reads as (1,1,1); non-finite uv reads texel 0. */
void alvis_image_fetch(const alvis_image *img, float u, float v, float dest[3]);

typedef struct alvis_material {
    char name[ALVIS_NAME_MAX];
    float base_color[3];  /* linear RGB factor (glTF baseColorFactor.rgb) */
    int base_color_image; /* index into scene->images, -1 none */
    float emissive[3];    /* emissiveFactor * KHR_materials_emissive_strength, linear */
    int emissive_image;   /* index into scene->images, -1 none */
    int double_sided;
} alvis_material;

/* A range of the scene's triangles and vertices that came from one glTF primitive. */
typedef struct alvis_mesh {
    char name[ALVIS_NAME_MAX]; /* node name (or mesh name if the node has none) */
    uint32_t first_triangle, triangle_count;
    uint32_t first_vertex, vertex_count;
    int material;       /* index into scene->materials */
    float world[16];    /* column-major node global transform, already applied to positions */
    int dynamic;        /* set by callers that move it every frame */
} alvis_mesh;

/* Perspective camera. world is the camera-to-world transform (column-major): the camera looks
 * down its local -Z with +Y up (glTF). yfov is the vertical field of view in radians. */
typedef struct alvis_camera {
    float world[16];
    float yfov;
    float znear, zfar;
} alvis_camera;

/* A planar parallelogram area light. A point on it is
 *   P(s,t) = origin + s * edge_s + t * edge_t,  s,t in [0,1],
 * its texture coordinate is uv(s,t) = uv_origin + s * uv_s + t * uv_t, and its radiance is
 *   L(s,t) = radiance * image(uv(s,t))   (image NULL: constant radiance).
 * It emits on the side `normal` points to, or both sides if two_sided. */
typedef struct alvis_light {
    char name[ALVIS_NAME_MAX];
    uint32_t mesh; /* index of the emissive mesh it came from */
    float origin[3], edge_s[3], edge_t[3];
    float normal[3]; /* unit front normal (counter-clockwise winding) */
    float area;      /* |edge_s x edge_t|, m^2 */
    float uv_origin[2], uv_s[2], uv_t[2];
    float radiance[3];
    const alvis_image *image;
    int two_sided;
} alvis_light;

/* Radiance the light emits at (s,t) towards its front (linear RGB). */
void alvis_light_radiance(const alvis_light *l, float s, float t, float dest[3]);

/* The scene: flat world-space triangle arrays plus meshes, materials, images and lights.
 * The importer owns and fills the arrays; *_count <= *_capacity always. */
typedef struct alvis_scene {
    float *positions; /* vertex_count * 3, world space */
    float *normals;   /* vertex_count * 3, unit, world space */
    float *uvs;       /* vertex_count * 2, TEXCOORD_0 (0 where absent) */
    uint32_t vertex_count, vertex_capacity;

    uint32_t *indices;  /* triangle_count * 3, into the vertex arrays */
    uint32_t *tri_mesh; /* triangle_count, mesh index of each triangle (alvis_scene_finalize) */
    uint32_t triangle_count, triangle_capacity;

    alvis_mesh *meshes;
    uint32_t mesh_count, mesh_capacity;
    alvis_material *materials;
    uint32_t material_count, material_capacity;
    alvis_image *images;
    uint32_t image_count, image_capacity;
    alvis_light *lights;
    uint32_t light_count, light_capacity;

    alvis_camera camera;
    int has_camera;

    /* filled by alvis_scene_finalize */
    float bounds_min[3], bounds_max[3]; /* over finite vertices; all zero if none */
    uint32_t degenerate_triangles;      /* zero-area or non-finite, collapsed */
} alvis_scene;

/* Validates and completes a filled scene: fills tri_mesh, collapses triangles with
 * out-of-range indices or non-finite vertices to degenerate ones (all three indices equal
 * the first valid vertex... or 0), replaces non-finite or zero normals by the face normal,
 * computes bounds, and extracts one light per emissive mesh (alvis_light_from_mesh) into
 * scene->lights. On a light error, *bad_mesh is set to the mesh index (if bad_mesh is not
 * NULL) and that status is returned. */
alvis_status alvis_scene_finalize(alvis_scene *scene, uint32_t *bad_mesh);

/* Builds the parallelogram light of an emissive mesh. ALVIS_E_NOT_PLANAR if a vertex lies off
 * the plane (relative tolerance 1e-4 of the mesh extent) or triangles face both ways;
 * ALVIS_E_UV_NOT_AFFINE if its TEXCOORD_0 is not one affine map; ALVIS_E_NOT_PARALLELOGRAM if
 * its triangles do not fill the parallelogram their uv (or, without uv, their oriented
 * bounding rectangle) spans; ALVIS_E_DEGENERATE for zero area. */
alvis_status alvis_light_from_mesh(const alvis_scene *scene, uint32_t mesh, alvis_light *dest);

/* True when the material emits (any emissive component > 0). */
int alvis_material_is_emissive(const alvis_material *m);

/* Primary ray through image position (px, py) in pixels (pixel (i,j) centre is
 * (i + 0.5, j + 0.5), j = 0 the top row) of a width x height image. dir is unit length. */
void alvis_camera_ray(const alvis_camera *cam, int width, int height, float px, float py,
                      float org[3], float dir[3]);

/* A camera that frames the bounds from +Z, used when a scene has none. */
void alvis_camera_fit(const float bmin[3], const float bmax[3], alvis_camera *dest);

#ifdef __cplusplus
}
#endif
#endif
