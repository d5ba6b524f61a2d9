/* alvis fuzzing: shared helpers for the libFuzzer harnesses (tests/fuzz/fuzz_*.c). */
#ifndef ALVIS_FUZZ_COMMON_H
#define ALVIS_FUZZ_COMMON_H
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* Writes data to /tmp/alvis_fuzz_<pid><suffix>; returns the path (static) or NULL. */
static inline const char *fuzz_temp_file(const char *suffix, const uint8_t *data, size_t size) {
    static char path[128];
    FILE *f;
    snprintf(path, sizeof path, "/tmp/alvis_fuzz_%ld%s", (long)getpid(), suffix);
    f = fopen(path, "wb");
    if (!f) return NULL;
    if (size && fwrite(data, 1, size, f) != size) {
        fclose(f);
        return NULL;
    }
    fclose(f);
    return path;
}
#endif
