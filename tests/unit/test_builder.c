/* Checks the test scene builder itself: a quad light built by it comes out as the parallelogram
 * it describes, with uv (0,0) at its top-left corner. */
#include "harness.h"
#include "scene_builder.h"

static void test_builder_quad_light(void) {
    float p0[3] = {-1, 0, -2}, p1[3] = {1, 0, -2}, p3[3] = {-1, 1, -2};
    float eye[3] = {0, 0.5f, 2}, at[3] = {0, 0.5f, 0};
    alvis_scene *sc;
    int lm, fm;
    float lo[3] = {-0.2f, 0, -0.2f}, hi[3] = {0.2f, 0.4f, 0.2f}, c[3] = {0, 1, 0};
    tsb_reset();
    lm = tsb_material(0, 0, 0, 5, 5, 5, 0);
    fm = tsb_material(0.5f, 0.5f, 0.5f, 0, 0, 0, 0);
    tsb_quad(lm, p0, p1, p3);
    tsb_box(fm, lo, hi);
    tsb_sphere(fm, c, 0.3f, 16, 8);
    tsb_look_at(eye, at, 0.9f);
    sc = tsb_finish();
    CHECK(sc != NULL);
    if (!sc) return;
    CHECK(sc->light_count == 1);
    CHECK_NEAR(sc->lights[0].area, 2.0, 1e-6);
    CHECK_NEAR(sc->lights[0].normal[2], 1.0, 1e-6);
    CHECK_NEAR(sc->lights[0].origin[1], 1.0, 1e-6); /* uv (0,0) = top-left = p3 */
    CHECK_NEAR(sc->lights[0].origin[0], -1.0, 1e-6);
    CHECK(sc->degenerate_triangles == 0);
    CHECK(sc->mesh_count == 3);
}

int main(void) {
    RUN(test_builder_quad_light);
    TEST_MAIN_END();
}
