/* alvis tests: a tiny harness. Each test program runs its TEST functions and ends with the
 * line "N passed, N failed[, N skipped]"; tests/run.sh adds the programs' lines up.
 *
 * GL: where a program or a test cannot get a GL context it says so with TH_NO_GL_MAIN /
 * SKIP_NO_GL. In CI (CI=true, or ALVIS_REQUIRE_GL=1, which .ci/run sets) that is a failure,
 * so a CI run without a working driver cannot pass on suites that ran nothing; elsewhere it
 * is a skip. */
#ifndef ALVIS_TEST_HARNESS_H
#define ALVIS_TEST_HARNESS_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int th_passed, th_failed, th_cur_failed;
static const char *th_cur;

#define CHECK(cond)                                                                          \
    do {                                                                                     \
        if (!(cond)) {                                                                       \
            th_cur_failed = 1;                                                               \
            fprintf(stderr, "FAIL %s: %s:%d: %s\n", th_cur, __FILE__, __LINE__, #cond);      \
        }                                                                                    \
    } while (0)

/* |a - b| <= tol, printing both values when it fails */
#define CHECK_NEAR(a, b, tol)                                                                \
    do {                                                                                     \
        double th_a = (double)(a), th_b = (double)(b), th_t = (double)(tol);                 \
        if (!(fabs(th_a - th_b) <= th_t)) {                                                  \
            th_cur_failed = 1;                                                               \
            fprintf(stderr, "FAIL %s: %s:%d: %s = %.9g, %s = %.9g, tol %.3g\n", th_cur,      \
                    __FILE__, __LINE__, #a, th_a, #b, th_b, th_t);                           \
        }                                                                                    \
    } while (0)

#define RUN(fn)                                                                              \
    do {                                                                                     \
        th_cur = #fn;                                                                        \
        th_cur_failed = 0;                                                                   \
        fn();                                                                                \
        if (th_cur_failed) th_failed++; else th_passed++;                                    \
    } while (0)

/* A test that cannot run here (no GL driver, ...) says why; it counts as skipped. */
static int th_skipped;
#define SKIP(why)                                                                            \
    do {                                                                                     \
        fprintf(stderr, "SKIP %s: %s\n", th_cur, why);                                       \
        th_skipped++;                                                                        \
        th_passed--;                                                                         \
        return;                                                                              \
    } while (0)

/* 1 when a missing GL context must fail (CI=true or ALVIS_REQUIRE_GL=1) */
static inline int th_gl_required(void) {
    const char *ci = getenv("CI"), *req = getenv("ALVIS_REQUIRE_GL");
    return (ci && !strcmp(ci, "true")) || (req && !strcmp(req, "1"));
}

/* In a test: no GL context, so the test cannot run (a failure where GL is required). */
#define SKIP_NO_GL(why)                                                                      \
    do {                                                                                     \
        if (th_gl_required()) {                                                              \
            th_cur_failed = 1;                                                               \
            fprintf(stderr, "FAIL %s: no GL context (required: CI=true or ALVIS_REQUIRE_GL=1): %s\n", \
                    th_cur, why);                                                            \
            return;                                                                          \
        }                                                                                    \
        SKIP(why);                                                                           \
    } while (0)

/* In main, before any RUN: no GL context for the whole program (name: what it would have
 * tested). One failure where GL is required, else one skip; then the summary line. */
#define TH_NO_GL_MAIN(name, why)                                                             \
    do {                                                                                     \
        if (th_gl_required()) {                                                              \
            fprintf(stderr, "FAIL %s: no GL context (required: CI=true or ALVIS_REQUIRE_GL=1): %s\n", \
                    name, why);                                                              \
            th_failed++;                                                                     \
        } else {                                                                             \
            printf("SKIP %s: no GL context: %s\n", name, why);                               \
            th_skipped++;                                                                    \
        }                                                                                    \
        TEST_MAIN_END();                                                                     \
    } while (0)

#define TEST_MAIN_END()                                                                      \
    do {                                                                                     \
        if (th_skipped) printf("%d passed, %d failed, %d skipped\n", th_passed, th_failed, th_skipped); \
        else printf("%d passed, %d failed\n", th_passed, th_failed);                         \
        return th_failed ? 1 : 0;                                                            \
    } while (0)

#endif
