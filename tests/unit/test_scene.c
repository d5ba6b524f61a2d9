/* Unit tests of core/scene.c: light extraction from emissive meshes, finalisation, camera. */
#include "alvis_base.h"
#include "harness.h"

static float pos[64 * 3], nrm[64 * 3], uvs[64 * 2];
static uint32_t idx[64 * 3], trim[64];
static alvis_mesh meshes[4];
static alvis_material mats[2];
static alvis_light lights[4];
static alvis_scene sc;

/* one quad light: corners a,b,c,d counter-clockwise seen from +Y... with uv per corner */
static void setup_quad(float q[4][3], float quv[4][2], int with_uv) {
    int i;
    memset(&sc, 0, sizeof sc);
    memset(meshes, 0, sizeof meshes);
    memset(mats, 0, sizeof mats);
    for (i = 0; i < 4; i++) {
        pos[i * 3 + 0] = q[i][0]; pos[i * 3 + 1] = q[i][1]; pos[i * 3 + 2] = q[i][2];
        uvs[i * 2 + 0] = quv[i][0]; uvs[i * 2 + 1] = quv[i][1];
        nrm[i * 3 + 0] = 0; nrm[i * 3 + 1] = 0; nrm[i * 3 + 2] = 0;
    }
    idx[0] = 0; idx[1] = 1; idx[2] = 2; idx[3] = 0; idx[4] = 2; idx[5] = 3;
    sc.positions = pos; sc.normals = nrm; sc.uvs = with_uv ? uvs : NULL;
    sc.vertex_count = 4; sc.vertex_capacity = 64;
    sc.indices = idx; sc.tri_mesh = trim; sc.triangle_count = 2; sc.triangle_capacity = 64;
    sc.meshes = meshes; sc.mesh_count = 1; sc.mesh_capacity = 4;
    sc.materials = mats; sc.material_count = 1; sc.material_capacity = 2;
    sc.lights = lights; sc.light_capacity = 4;
    meshes[0].triangle_count = 2; meshes[0].vertex_count = 4;
    mats[0].emissive[0] = 2.0f; mats[0].emissive[1] = 3.0f; mats[0].emissive[2] = 4.0f;
    mats[0].emissive_image = -1; mats[0].base_color_image = -1;
}

/* A 2 x 1 screen in the plane z = -1 facing +z; uv (0,0) at the top-left corner (-1, 1). */
static float screen[4][3] = {{-1, 0, -1}, {1, 0, -1}, {1, 1, -1}, {-1, 1, -1}};
static float screen_uv[4][2] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};

static void test_quad_light_with_uv(void) {
    uint32_t bad = 99;
    alvis_light *L = &lights[0];
    setup_quad(screen, screen_uv, 1);
    CHECK(alvis_scene_finalize(&sc, &bad) == ALVIS_OK);
    CHECK(sc.light_count == 1);
    CHECK_NEAR(L->area, 2.0, 1e-6);
    CHECK_NEAR(L->normal[2], 1.0, 1e-6);
    /* (s,t) = (0,0) is uv (0,0): the top-left corner */
    CHECK_NEAR(L->origin[0], -1.0, 1e-6);
    CHECK_NEAR(L->origin[1], 1.0, 1e-6);
    CHECK_NEAR(L->edge_s[0], 2.0, 1e-6);
    CHECK_NEAR(L->edge_t[1], -1.0, 1e-6);
    CHECK_NEAR(L->radiance[1], 3.0, 0);
    CHECK(L->image == NULL);
    CHECK_NEAR(sc.bounds_min[0], -1.0, 0);
    CHECK_NEAR(sc.bounds_max[1], 1.0, 0);
    /* zero normals were replaced by the face normal */
    CHECK_NEAR(nrm[2], 1.0, 1e-6);
}

static void test_quad_light_without_uv(void) {
    setup_quad(screen, screen_uv, 0);
    CHECK(alvis_scene_finalize(&sc, NULL) == ALVIS_OK);
    CHECK(sc.light_count == 1);
    CHECK_NEAR(lights[0].area, 2.0, 1e-6);
    CHECK_NEAR(lights[0].normal[2], 1.0, 1e-6);
}

static void test_non_planar_light(void) {
    float q[4][3];
    uint32_t bad = 99;
    memcpy(q, screen, sizeof q);
    q[2][2] = -0.5f;
    setup_quad(q, screen_uv, 1);
    CHECK(alvis_scene_finalize(&sc, &bad) == ALVIS_E_NOT_PLANAR);
    CHECK(bad == 0);
}

static void test_triangle_light_is_not_parallelogram(void) {
    setup_quad(screen, screen_uv, 1);
    sc.triangle_count = 1;
    meshes[0].triangle_count = 1;
    CHECK(alvis_scene_finalize(&sc, NULL) == ALVIS_E_NOT_PARALLELOGRAM);
}

static void test_non_affine_uv(void) {
    float quv[4][2];
    memcpy(quv, screen_uv, sizeof quv);
    quv[2][0] = 0.5f; /* corner (1,1,-1) gets a uv off the affine map of the first triangle */
    setup_quad(screen, quv, 1);
    CHECK(alvis_scene_finalize(&sc, NULL) == ALVIS_E_UV_NOT_AFFINE);
}

static void test_non_finite_vertex_collapses(void) {
    setup_quad(screen, screen_uv, 1);
    mats[0].emissive[0] = mats[0].emissive[1] = mats[0].emissive[2] = 0.0f; /* not a light */
    pos[2 * 3 + 1] = NAN;
    CHECK(alvis_scene_finalize(&sc, NULL) == ALVIS_OK);
    CHECK(sc.degenerate_triangles == 2);
    CHECK(sc.light_count == 0);
    CHECK(idx[0] == idx[1] && idx[1] == idx[2]);
}

static void test_bad_index_collapses(void) {
    setup_quad(screen, screen_uv, 1);
    mats[0].emissive[0] = mats[0].emissive[1] = mats[0].emissive[2] = 0.0f;
    idx[4] = 1000;
    CHECK(alvis_scene_finalize(&sc, NULL) == ALVIS_OK);
    CHECK(sc.degenerate_triangles == 1);
}

static void test_textured_radiance_orientation(void) {
    /* 2x2 image: top-left red, top-right green, bottom-left blue, bottom-right white */
    static float px[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
    static alvis_image img;
    float c[3];
    img.width = 2; img.height = 2; img.rgb = px;
    setup_quad(screen, screen_uv, 1);
    sc.images = &img; sc.image_count = 1; sc.image_capacity = 1;
    mats[0].emissive_image = 0;
    mats[0].emissive[0] = mats[0].emissive[1] = mats[0].emissive[2] = 1.0f;
    CHECK(alvis_scene_finalize(&sc, NULL) == ALVIS_OK);
    alvis_light_radiance(&lights[0], 0.25f, 0.25f, c); /* near world (-0.5, 0.75): top-left */
    CHECK(c[0] == 1 && c[1] == 0 && c[2] == 0);
    alvis_light_radiance(&lights[0], 0.75f, 0.75f, c);
    CHECK(c[0] == 1 && c[1] == 1 && c[2] == 1);
    alvis_light_radiance(&lights[0], 0.25f, 0.75f, c);
    CHECK(c[0] == 0 && c[1] == 0 && c[2] == 1);
    alvis_image_fetch(&img, NAN, 2.0f, c); /* non-finite u -> 0, v clamps to the bottom row */
    CHECK(c[2] == 1 && c[0] == 0);
}

static void test_camera_ray(void) {
    alvis_camera cam;
    float o[3], d[3];
    memset(&cam, 0, sizeof cam);
    cam.world[0] = cam.world[5] = cam.world[10] = cam.world[15] = 1.0f;
    cam.world[14] = 5.0f;
    cam.yfov = 1.5707963f;
    alvis_camera_ray(&cam, 200, 100, 100.0f, 50.0f, o, d);
    CHECK_NEAR(o[2], 5.0, 0);
    CHECK_NEAR(d[2], -1.0, 1e-6);
    /* top row centre, yfov 90 degrees: y = tan(45) * (1 - 1/100) */
    alvis_camera_ray(&cam, 200, 100, 100.0f, 0.5f, o, d);
    CHECK_NEAR(d[1] / -d[2], 0.99, 1e-5);
    /* right edge: x = aspect * tan(45) = 2 */
    alvis_camera_ray(&cam, 200, 100, 200.0f, 50.0f, o, d);
    CHECK_NEAR(d[0] / -d[2], 2.0, 1e-5);
}

static void test_status_messages(void) {
    CHECK(strcmp(alvis_status_message(ALVIS_OK), "ok") == 0);
    CHECK(strcmp(alvis_status_message(ALVIS_E_NOT_PLANAR), "emissive primitive is not planar") == 0);
    CHECK(strcmp(alvis_status_message((alvis_status)9999), "unknown status") == 0);
}

int main(void) {
    RUN(test_quad_light_with_uv);
    RUN(test_quad_light_without_uv);
    RUN(test_non_planar_light);
    RUN(test_triangle_light_is_not_parallelogram);
    RUN(test_non_affine_uv);
    RUN(test_non_finite_vertex_collapses);
    RUN(test_bad_index_collapses);
    RUN(test_textured_radiance_orientation);
    RUN(test_camera_ray);
    RUN(test_status_messages);
    TEST_MAIN_END();
}
