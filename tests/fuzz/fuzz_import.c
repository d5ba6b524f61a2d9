/* libFuzzer: bytes -> a temporary .gltf / .glb / .obj (first byte % 3 selects) ->
 * alvis_scene_import -> alvis_scene_free. Any status is fine; crashes, leaks in our code,
 * UB and an OK scene violating its own invariants (counts <= capacities, finite bounds,
 * indices in range) are not. */
#include "fuzz_common.h"

#include <math.h>
#include <stdlib.h>

#include "alvis_io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static const char *const ext[3] = {".gltf", ".glb", ".obj"};
    alvis_scene sc;
    char err[512];
    const char *path;
    uint32_t i;
    if (size < 1) return 0;
    path = fuzz_temp_file(ext[data[0] % 3], data + 1, size - 1);
    if (!path) return 0;
    memset(&sc, 0, sizeof sc);
    if (alvis_scene_import(path, &sc, err, sizeof err) == ALVIS_OK) {
        if (sc.vertex_count > sc.vertex_capacity || sc.triangle_count > sc.triangle_capacity ||
            sc.light_count > sc.light_capacity || sc.mesh_count > sc.mesh_capacity)
            abort();
        for (i = 0; i < 3; i++)
            if (!isfinite(sc.bounds_min[i]) || !isfinite(sc.bounds_max[i])) abort();
        for (i = 0; i < sc.triangle_count * 3; i++)
            if (sc.indices[i] >= sc.vertex_count) abort();
        for (i = 0; i < sc.light_count; i++)
            if (!(sc.lights[i].area > 0) || !isfinite(sc.lights[i].area)) abort();
    } else if (!err[0]) {
        abort(); /* every failure names the file and the problem */
    }
    alvis_scene_free(&sc);
    unlink(path);
    return 0;
}
