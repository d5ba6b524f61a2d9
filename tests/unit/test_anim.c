/* Unit tests of core/anim.c: keyframe sampling against closed forms (a cubic Hermite spline
 * reproduces a cubic exactly; slerp gives the rotation of the interpolated angle), poses, and
 * a scene moved to a pose (its light follows). */
#include "alvis_anim.h"
#include "harness.h"
#include "scene_builder.h"

static const float PI_F = 3.14159265358979f;

static alvis_anim_node node_identity(int32_t parent) {
    alvis_anim_node n;
    memset(&n, 0, sizeof n);
    n.parent = parent;
    n.rotation[3] = 1.0f;
    n.scale[0] = n.scale[1] = n.scale[2] = 1.0f;
    return n;
}

static void test_linear_translation(void) {
    const float times[2] = {1.0f, 3.0f};
    const float values[6] = {0, 0, 0, 4, 2, -2};
    alvis_anim_channel c = {0, ALVIS_ANIM_TRANSLATION, ALVIS_ANIM_LINEAR, 2, times, values};
    float v[4];
    alvis_anim_sample(&c, 1.5f, v);
    CHECK_NEAR(v[0], 1.0, 1e-6);
    CHECK_NEAR(v[1], 0.5, 1e-6);
    CHECK_NEAR(v[2], -0.5, 1e-6);
    alvis_anim_sample(&c, 0.0f, v); /* before the first key: the first value */
    CHECK(v[0] == 0.0f && v[1] == 0.0f);
    alvis_anim_sample(&c, 10.0f, v); /* after the last: the last */
    CHECK(v[0] == 4.0f && v[2] == -2.0f);
    alvis_anim_sample(&c, NAN, v);
    CHECK(v[0] == 0.0f);
}

static void test_step(void) {
    const float times[3] = {0.0f, 1.0f, 2.0f};
    const float values[9] = {0, 0, 0, 5, 0, 0, 9, 0, 0};
    alvis_anim_channel c = {0, ALVIS_ANIM_SCALE, ALVIS_ANIM_STEP, 3, times, values};
    float v[4];
    alvis_anim_sample(&c, 0.999f, v);
    CHECK(v[0] == 0.0f);
    alvis_anim_sample(&c, 1.0f, v); /* a key's own time gives that key */
    CHECK(v[0] == 5.0f);
    alvis_anim_sample(&c, 1.9f, v);
    CHECK(v[0] == 5.0f);
    alvis_anim_sample(&c, 2.0f, v);
    CHECK(v[0] == 9.0f);
}

/* p(t) = t^3 on keys 0, 1, 3 (uneven: the tangents are scaled by the interval): Hermite with
 * the derivative 3 t^2 as tangents reproduces it exactly. y runs 2 t^2 - t for a second check. */
static void test_cubicspline_reproduces_cubic(void) {
    const float times[3] = {0.0f, 1.0f, 3.0f};
    float values[3 * 9];
    alvis_anim_channel c = {0, ALVIS_ANIM_TRANSLATION, ALVIS_ANIM_CUBICSPLINE, 3, times, values};
    int k;
    float v[4], ts[5] = {0.25f, 0.5f, 1.0f, 2.0f, 2.75f};
    for (k = 0; k < 3; k++) {
        float t = times[k];
        float *in = values + k * 9, *val = in + 3, *out = in + 6;
        val[0] = t * t * t; val[1] = 2 * t * t - t; val[2] = 1.0f;
        in[0] = out[0] = 3 * t * t;
        in[1] = out[1] = 4 * t - 1;
        in[2] = out[2] = 0.0f;
    }
    for (k = 0; k < 5; k++) {
        float t = ts[k];
        alvis_anim_sample(&c, t, v);
        CHECK_NEAR(v[0], t * t * t, 1e-5 * (1 + t * t * t));
        CHECK_NEAR(v[1], 2 * t * t - t, 1e-5 * (1 + t * t));
        CHECK_NEAR(v[2], 1.0, 1e-6);
    }
}

static void quat_y(float angle, float q[4]) {
    q[0] = 0.0f;
    q[1] = sinf(0.5f * angle);
    q[2] = 0.0f;
    q[3] = cosf(0.5f * angle);
}

static void test_rotation_slerp(void) {
    const float times[2] = {0.0f, 1.0f};
    float values[8], v[4], e[4];
    alvis_anim_channel c = {0, ALVIS_ANIM_ROTATION, ALVIS_ANIM_LINEAR, 2, times, values};
    quat_y(0.0f, values);
    quat_y(0.5f * PI_F, values + 4);
    alvis_anim_sample(&c, 0.25f, v);
    quat_y(0.125f * PI_F, e); /* constant angular speed: a quarter of 90 degrees */
    CHECK_NEAR(v[1], e[1], 1e-6);
    CHECK_NEAR(v[3], e[3], 1e-6);
    /* -q is the same rotation: the shortest path still turns 22.5 degrees */
    values[4] = -values[4]; values[5] = -values[5]; values[6] = -values[6]; values[7] = -values[7];
    alvis_anim_sample(&c, 0.25f, v);
    CHECK_NEAR(fabsf(v[1]), e[1], 1e-6);
    CHECK_NEAR(fabsf(v[3]), e[3], 1e-6);
    /* a wide angle (170 degrees) at the midpoint: 85 degrees, unit length */
    quat_y(0.0f, values);
    quat_y(170.0f / 180.0f * PI_F, values + 4);
    alvis_anim_sample(&c, 0.5f, v);
    quat_y(85.0f / 180.0f * PI_F, e);
    CHECK_NEAR(v[1], e[1], 1e-5);
    CHECK_NEAR(v[3], e[3], 1e-5);
    /* cubic rotations come out normalised */
    {
        float cv[24];
        alvis_anim_channel cc = {0, ALVIS_ANIM_ROTATION, ALVIS_ANIM_CUBICSPLINE, 2, times, cv};
        memset(cv, 0, sizeof cv);
        quat_y(0.0f, cv + 4);
        quat_y(1.0f, cv + 16);
        alvis_anim_sample(&cc, 0.5f, v);
        CHECK_NEAR(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3], 1.0, 1e-6);
        { /* zero tangents, midpoint: the normalised average of the two keys */
            double y = 0.5 * sin(0.5), w = 0.5 + 0.5 * cos(0.5);
            CHECK_NEAR(v[1], y / sqrt(y * y + w * w), 1e-6);
        }
    }
}

static void test_validate(void) {
    alvis_anim_node nodes[2];
    float times[3] = {0.0f, 1.0f, 2.0f}, values[9] = {0};
    alvis_anim_channel c = {1, ALVIS_ANIM_TRANSLATION, ALVIS_ANIM_LINEAR, 3, times, values};
    alvis_animation a;
    uint32_t bad = 0;
    nodes[0] = node_identity(-1);
    nodes[1] = node_identity(0);
    memset(&a, 0, sizeof a);
    a.nodes = nodes; a.node_count = 2; a.channels = &c; a.channel_count = 1;
    CHECK(alvis_anim_validate(&a, &bad) == ALVIS_OK);
    CHECK(bad == UINT32_MAX);
    CHECK_NEAR(a.duration, 2.0, 0);
    times[2] = 1.0f; /* not strictly increasing */
    CHECK(alvis_anim_validate(&a, &bad) == ALVIS_E_PARSE && bad == 0);
    times[2] = 2.0f;
    values[4] = NAN;
    CHECK(alvis_anim_validate(&a, &bad) == ALVIS_E_NON_FINITE && bad == 0);
    values[4] = 0.0f;
    times[0] = NAN;
    CHECK(alvis_anim_validate(&a, &bad) == ALVIS_E_NON_FINITE);
    times[0] = 0.0f;
    c.node = 2;
    CHECK(alvis_anim_validate(&a, &bad) == ALVIS_E_ARGUMENT && bad == 0);
    c.node = 1;
    nodes[1].has_matrix = 1; /* glTF: matrix nodes cannot be animated */
    CHECK(alvis_anim_validate(&a, &bad) == ALVIS_E_ARGUMENT);
    nodes[1].has_matrix = 0;
    nodes[1].parent = 1; /* parent not before the child */
    CHECK(alvis_anim_validate(&a, &bad) == ALVIS_E_ARGUMENT && bad == UINT32_MAX);
    nodes[1].parent = 0;
    CHECK(alvis_anim_validate(&a, &bad) == ALVIS_OK);
}

static void test_loop_time(void) {
    alvis_animation a;
    memset(&a, 0, sizeof a);
    a.duration = 2.0f;
    CHECK_NEAR(alvis_anim_loop_time(&a, 2.5), 0.5, 1e-12);
    CHECK_NEAR(alvis_anim_loop_time(&a, 4.0), 0.0, 1e-12);
    CHECK_NEAR(alvis_anim_loop_time(&a, -0.5), 1.5, 1e-12);
    a.duration = 0.0f;
    CHECK_NEAR(alvis_anim_loop_time(&a, 7.0), 7.0, 0);
}

/* Parent turns 90 degrees about Z and moves along x; the child sits at local (1, 0, 0). */
static void test_pose_hierarchy(void) {
    alvis_anim_node nodes[2];
    float times[2] = {0.0f, 1.0f}, tv[6] = {0, 0, 0, 2, 0, 0}, rv[8];
    alvis_anim_channel ch[2] = {{0, ALVIS_ANIM_TRANSLATION, ALVIS_ANIM_LINEAR, 2, times, tv},
                                {0, ALVIS_ANIM_ROTATION, ALVIS_ANIM_LINEAR, 2, times, rv}};
    alvis_animation a;
    alvis_anim_trs trs[2];
    float world[32];
    uint8_t moving[2];
    float q[4];
    rv[0] = rv[1] = rv[2] = 0.0f; rv[3] = 1.0f;
    rv[4] = rv[5] = 0.0f; rv[6] = sinf(0.25f * PI_F); rv[7] = cosf(0.25f * PI_F);
    nodes[0] = node_identity(-1);
    nodes[1] = node_identity(0);
    nodes[1].translation[0] = 1.0f;
    memset(&a, 0, sizeof a);
    a.nodes = nodes; a.node_count = 2; a.channels = ch; a.channel_count = 2;
    CHECK(alvis_anim_validate(&a, NULL) == ALVIS_OK);
    alvis_anim_pose(&a, 1.0f, trs, world);
    CHECK_NEAR(world[16 + 12], 2.0, 1e-6);
    CHECK_NEAR(world[16 + 13], 1.0, 1e-6);
    alvis_anim_pose(&a, 0.5f, trs, world); /* 45 degrees, parent at x = 1 */
    CHECK_NEAR(world[16 + 12], 1.0 + cos(0.25 * PI_F), 1e-6);
    CHECK_NEAR(world[16 + 13], sin(0.25 * PI_F), 1e-6);
    alvis_anim_moving_nodes(&a, moving);
    CHECK(moving[0] == 1 && moving[1] == 1);
    /* trs matrix of a known rotation: 90 degrees about Y takes +X to -Z */
    {
        float t[3] = {0, 0, 0}, s[3] = {2, 2, 2}, m[16];
        quat_y(0.5f * PI_F, q);
        alvis_trs_matrix(t, q, s, m);
        CHECK_NEAR(m[0], 0.0, 1e-6);
        CHECK_NEAR(m[2], -2.0, 1e-6);
    }
}

/* A light quad on node 0 slides 1 m along x and turns to face down-and-sideways; the light's
 * rectangle follows the moved triangles, the static floor stays, the bounds grow. */
static void test_apply_pose_moves_light(void) {
    float f0[3] = {-2, 0, 2}, f1[3] = {2, 0, 2}, f3[3] = {-2, 0, -2};
    float l0[3] = {-0.5f, 2, -0.5f}, l1[3] = {0.5f, 2, -0.5f}, l3[3] = {-0.5f, 2, 0.5f};
    alvis_scene *sc;
    float rest_pos[64 * 3], rest_nrm[64 * 3], rest_world[2 * 16];
    int32_t mesh_node[2] = {-1, 0};
    uint8_t moving[1];
    alvis_anim_node node = node_identity(-1);
    float times[2] = {0.0f, 1.0f}, tv[6] = {0, 0, 0, 1, 0, 0};
    alvis_anim_channel ch = {0, ALVIS_ANIM_TRANSLATION, ALVIS_ANIM_LINEAR, 2, times, tv};
    alvis_animation a;
    alvis_anim_binding b;
    alvis_anim_trs trs[1];
    float world[16], delta[32], before[3];
    uint32_t bad;
    int k;
    tsb_reset();
    tsb_quad(tsb_material(0.5f, 0.5f, 0.5f, 0, 0, 0, 0), f0, f1, f3);
    tsb_quad(tsb_material(0, 0, 0, 3, 3, 3, 0), l0, l1, l3); /* faces down */
    sc = tsb_finish();
    CHECK(sc && sc->light_count == 1);
    if (!sc) return;
    memcpy(rest_pos, sc->positions, sc->vertex_count * 3 * sizeof(float));
    memcpy(rest_nrm, sc->normals, sc->vertex_count * 3 * sizeof(float));
    for (k = 0; k < 2; k++) memcpy(rest_world + k * 16, sc->meshes[k].world, 16 * sizeof(float));
    memcpy(before, sc->lights[0].origin, sizeof before);
    memset(&a, 0, sizeof a);
    a.nodes = &node; a.node_count = 1; a.channels = &ch; a.channel_count = 1;
    CHECK(alvis_anim_validate(&a, NULL) == ALVIS_OK);
    alvis_anim_moving_nodes(&a, moving);
    memset(&b, 0, sizeof b);
    b.mesh_node = mesh_node; b.rest_world = rest_world; b.rest_positions = rest_pos;
    b.rest_normals = rest_nrm; b.camera_node = -1; b.moving = moving;
    memcpy(b.rest_bounds_min, sc->bounds_min, sizeof b.rest_bounds_min);
    memcpy(b.rest_bounds_max, sc->bounds_max, sizeof b.rest_bounds_max);
    alvis_anim_pose(&a, 1.0f, trs, world);
    CHECK(alvis_scene_apply_pose(sc, &a, &b, world, delta, &bad) == ALVIS_OK);
    CHECK_NEAR(sc->lights[0].origin[0], before[0] + 1.0, 1e-6);
    CHECK_NEAR(sc->lights[0].origin[1], before[1], 1e-6);
    CHECK_NEAR(sc->lights[0].area, 1.0, 1e-5);
    CHECK_NEAR(sc->lights[0].normal[1], -1.0, 1e-6);
    CHECK_NEAR(delta[12], 0.0, 0); /* the floor's delta is the identity */
    CHECK_NEAR(delta[16 + 12], 1.0, 1e-6);
    CHECK_NEAR(sc->positions[0], -2.0, 0); /* the floor stays */
    CHECK_NEAR(sc->bounds_max[0], 2.0, 1e-6); /* light at x in [0.5, 1.5]: inside */
    /* turned 90 degrees about Z around its centre... here: rotation of the node at the origin
     * turns the light (at y = 2) to x = -2, facing +x */
    {
        float rv[8] = {0, 0, 0, 1, 0, 0, 0, 0};
        alvis_anim_channel rc = {0, ALVIS_ANIM_ROTATION, ALVIS_ANIM_STEP, 2, times, rv};
        rv[6] = sinf(0.25f * PI_F);
        rv[7] = cosf(0.25f * PI_F);
        a.channels = &rc;
        alvis_anim_pose(&a, 1.0f, trs, world);
        CHECK(alvis_scene_apply_pose(sc, &a, &b, world, NULL, &bad) == ALVIS_OK);
        CHECK_NEAR(sc->lights[0].normal[0], 1.0, 1e-5); /* -y turned 90 degrees about z: +x */
        CHECK_NEAR(sc->lights[0].origin[0], -2.0, 1e-5);
        CHECK_NEAR(sc->bounds_min[0], -2.0, 1e-5);
        CHECK_NEAR(sc->normals[sc->meshes[1].first_vertex * 3], 1.0, 1e-5);
    }
    /* scale 0 collapses the light: its status and the mesh come back */
    {
        float sv[6] = {1, 1, 1, 0, 0, 0};
        alvis_anim_channel scc = {0, ALVIS_ANIM_SCALE, ALVIS_ANIM_STEP, 2, times, sv};
        a.channels = &scc;
        alvis_anim_pose(&a, 1.0f, trs, world);
        CHECK(alvis_scene_apply_pose(sc, &a, &b, world, NULL, &bad) != ALVIS_OK && bad == 1);
    }
}

int main(void) {
    RUN(test_linear_translation);
    RUN(test_step);
    RUN(test_cubicspline_reproduces_cubic);
    RUN(test_rotation_slerp);
    RUN(test_validate);
    RUN(test_loop_time);
    RUN(test_pose_hierarchy);
    RUN(test_apply_pose_moves_light);
    TEST_MAIN_END();
}
