/* alvis tests: what the test programs that write files into a temporary folder and run the
 * alvis program on them as a child process share (next to harness.h, which counts the tests).
 * All static inline: a program includes it and uses what it needs. */
#ifndef ALVIS_TEST_CHILD_H
#define ALVIS_TEST_CHILD_H
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

/* The alvis program next to the test program: argv0 = BUILD/tests/SUITE/test_x, suite =
 * "/tests/SUITE/", bin = BUILD/alvis. 0 (with a SKIP summary printed) when argv0 is elsewhere. */
static inline int child_find_bin(const char *argv0, const char *suite, char *bin, size_t cap) {
    char *p;
    snprintf(bin, cap, "%s", argv0);
    p = strstr(bin, suite);
    if (!p) {
        printf("SKIP cannot find the alvis binary from %s\n0 passed, 0 failed\n", argv0);
        return 0;
    }
    snprintf(p, cap - (size_t)(p - bin), "/alvis");
    return 1;
}

/* dir/name, in one of 8 buffers used in turn (a call may take several such paths). */
static inline const char *child_path(const char *dir, const char *name) {
    static char buf[8][400];
    static int k;
    k = (k + 1) & 7;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

/* Runs "BIN ARGS >/dev/null 2>ERR_PATH" through the shell: the exit status, -1 if it did not
 * exit normally. */
static inline int child_run(const char *bin, const char *args, const char *err_path) {
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s %s >/dev/null 2>%s", bin, args, err_path);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static inline int child_exists(const char *path) {
    struct stat st;
    return stat(path, &st) == 0;
}

/* 1 if both files exist and hold the same bytes. */
static inline int child_files_equal(const char *a, const char *b) {
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int eq = fa && fb;
    while (eq) {
        int x = fgetc(fa), y = fgetc(fb);
        if (x != y) eq = 0;
        if (x == EOF || y == EOF) break;
    }
    if (fa) fclose(fa);
    if (fb) fclose(fb);
    return eq;
}

/* Entries of a folder but . and .., -1 if it cannot be read. */
static inline int child_count_entries(const char *path) {
    DIR *d = opendir(path);
    struct dirent *e;
    int n = 0;
    if (!d) return -1;
    while ((e = readdir(d)) != NULL)
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
    closedir(d);
    return n;
}

/* Reads a file (at most cap - 1 bytes) into buf, NUL-terminated ("" if it cannot be read);
 * returns its number of lines, -1 if it cannot be read. */
static inline int child_read_lines(const char *path, char *buf, size_t cap) {
    FILE *f = fopen(path, "r");
    size_t n, i;
    int lines = 0;
    buf[0] = 0;
    if (!f) return -1;
    n = fread(buf, 1, cap - 1, f);
    fclose(f);
    buf[n] = 0;
    for (i = 0; i < n; i++) lines += buf[i] == '\n';
    return lines;
}

/* Writes n bytes to path (nothing if it cannot be created: the test's checks then fail). */
static inline void child_write_file(const char *path, const void *data, size_t n) {
    FILE *f = fopen(path, "wb");
    if (!f) return;
    fwrite(data, 1, n, f);
    fclose(f);
}

/* Standard base64 of n bytes into dest (4 * ceil(n / 3) + 1 bytes): glTF data: URIs. */
static inline void child_base64(const unsigned char *p, size_t n, char *dest) {
    static const char b64chars[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    size_t i, o = 0;
    for (i = 0; i < n; i += 3) {
        unsigned v = (unsigned)p[i] << 16 | (i + 1 < n ? (unsigned)p[i + 1] << 8 : 0) |
                     (i + 2 < n ? p[i + 2] : 0);
        dest[o++] = b64chars[(v >> 18) & 63];
        dest[o++] = b64chars[(v >> 12) & 63];
        dest[o++] = i + 1 < n ? b64chars[(v >> 6) & 63] : '=';
        dest[o++] = i + 2 < n ? b64chars[v & 63] : '=';
    }
    dest[o] = 0;
}

/* Removes the temporary folder and all in it ("rm -rf"), saying so when it cannot. */
static inline void child_rm_tree(const char *dir) {
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
}

#endif
