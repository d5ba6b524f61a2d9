/* alvis core: interleaved-sampling tables and the dealing of VPLs into subsets. */
#include "alvis_vpl.h"

#include <string.h>

/* Fixed permutation of 0..n-1: Fisher-Yates driven by a 32-bit LCG (Numerical Recipes
 * constants) from a fixed seed, so CPU and GPU tables agree and never depend on time. */
static void alvis__permutation(int n, uint32_t seed, int *dest) {
    int i;
    uint32_t s = seed;
    for (i = 0; i < n; i++) dest[i] = i;
    for (i = n - 1; i > 0; i--) {
        int j, t;
        s = s * 1664525u + 1013904223u;
        j = (int)((s >> 8) % (uint32_t)(i + 1));
        t = dest[i];
        dest[i] = dest[j];
        dest[j] = t;
    }
}

alvis_status alvis_interleave_init(int tile_w, int tile_h, alvis_interleave *dest) {
    int n;
    if (!dest || tile_w < 1 || tile_h < 1 || tile_w > ALVIS_TILE_MAX || tile_h > ALVIS_TILE_MAX)
        return ALVIS_E_ARGUMENT;
    memset(dest, 0, sizeof *dest);
    dest->tile_w = tile_w;
    dest->tile_h = tile_h;
    n = dest->subset_count = tile_w * tile_h;
    alvis__permutation(n, 0x9e3779b9u, dest->subset_of);
    alvis__permutation(n, 0x85ebca6bu, dest->offset_of);
    return ALVIS_OK;
}

static uint32_t alvis__spread10(uint32_t x) {
    x &= 0x3ffu;
    x = (x | (x << 8)) & 0x00ff00ffu;
    x = (x | (x << 4)) & 0x0f0f0f0fu;
    x = (x | (x << 2)) & 0x33333333u;
    x = (x | (x << 1)) & 0x55555555u;
    return x;
}

static uint32_t alvis__morton(const alvis_vpl *v) {
    float s = 0.5f * (v->rect[0] + v->rect[2]), t = 0.5f * (v->rect[1] + v->rect[3]);
    uint32_t is, it;
    if (!(s >= 0.0f)) s = 0.0f;
    if (!(t >= 0.0f)) t = 0.0f;
    if (s > 1.0f) s = 1.0f;
    if (t > 1.0f) t = 1.0f;
    is = (uint32_t)(s * 1023.0f + 0.5f);
    it = (uint32_t)(t * 1023.0f + 0.5f);
    return alvis__spread10(is) | (alvis__spread10(it) << 1);
}

/* Heap sort of idx[0..n) by key[idx] then idx (a total order: the result is unique). */
static int alvis__less(const uint32_t *key, int a, int b) {
    return key[a] < key[b] || (key[a] == key[b] && a < b);
}

static void alvis__sift(int *idx, const uint32_t *key, int root, int n) {
    for (;;) {
        int c = 2 * root + 1, t;
        if (c >= n) return;
        if (c + 1 < n && alvis__less(key, idx[c], idx[c + 1])) c++;
        if (!alvis__less(key, idx[root], idx[c])) return;
        t = idx[root];
        idx[root] = idx[c];
        idx[c] = t;
        root = c;
    }
}

static void alvis__sort(int *idx, const uint32_t *key, int n) {
    int i;
    for (i = n / 2 - 1; i >= 0; i--) alvis__sift(idx, key, i, n);
    for (i = n - 1; i > 0; i--) {
        int t = idx[0];
        idx[0] = idx[i];
        idx[i] = t;
        alvis__sift(idx, key, 0, i);
    }
}

/* The dealing's rotation step: the least a >= 7 coprime to n, reduced mod n (7 for the
 * power-of-two tiles and 3 x 3; see alvis_interleave_assign in alvis_vpl.h). */
static int alvis__deal_step(int n) {
    int a = 7;
    for (;;) {
        int x = a, y = n;
        while (y) {
            int t = x % y;
            x = y;
            y = t;
        }
        if (x == 1) return a % n;
        a++;
    }
}

alvis_status alvis_interleave_assign(alvis_vpl *vpls, int count, int *scratch,
                                     alvis_interleave *ilv) {
    int i, n, step, full;
    int *idx;
    uint32_t *key;
    if (!ilv || count < 0 || (count > 0 && (!vpls || !scratch)) || ilv->subset_count < 1 ||
        ilv->subset_count > ALVIS_SUBSET_MAX)
        return ALVIS_E_ARGUMENT;
    n = ilv->subset_count;
    for (i = 0; i < n; i++) {
        ilv->subset_power[i] = 0.0f;
        ilv->subset_size[i] = 0;
    }
    if (count == 0) return ALVIS_OK;
    idx = scratch;
    key = (uint32_t *)(void *)(scratch + count);
    /* pass 1: Morton rank -> subset (run r = rank / n, member k = rank % n) */
    for (i = 0; i < count; i++) {
        key[i] = alvis__morton(&vpls[i]);
        idx[i] = i;
    }
    alvis__sort(idx, key, count);
    step = alvis__deal_step(n);
    full = count / n;
    for (i = 0; i < count; i++) {
        int r = i / n, k = i % n;
        vpls[idx[i]].subset = r < full ? (k + step * (r % n)) % n : k;
    }
    /* pass 2: order by (subset, rank): key = subset * count + rank */
    for (i = 0; i < count; i++) key[idx[i]] = (uint32_t)(vpls[idx[i]].subset * count + i);
    for (i = 0; i < count; i++) idx[i] = i;
    alvis__sort(idx, key, count);
    /* apply the permutation in place: position i receives record idx[i] (cycle walk; idx is
     * consumed, key reused as a visited mark) */
    for (i = 0; i < count; i++) key[i] = 0;
    for (i = 0; i < count; i++) {
        int cur = i;
        alvis_vpl tmp;
        if (key[i]) continue;
        tmp = vpls[i];
        for (;;) {
            int src = idx[cur];
            key[cur] = 1;
            if (src == i) {
                vpls[cur] = tmp;
                break;
            }
            vpls[cur] = vpls[src];
            cur = src;
        }
    }
    for (i = 0; i < count; i++) {
        const float *p = vpls[i].power;
        ilv->subset_power[vpls[i].subset] += 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
        ilv->subset_size[vpls[i].subset]++;
    }
    return ALVIS_OK;
}

void alvis_interleave_range(const alvis_vpl *vpls, int count, int subset, int *first, int *n) {
    int i = 0, k;
    while (i < count && vpls[i].subset < subset) i++;
    k = i;
    while (k < count && vpls[k].subset == subset) k++;
    *first = i;
    *n = k - i;
}

static int alvis__tile_pos(const alvis_interleave *ilv, int i, int j) {
    int a = i % ilv->tile_w, b = j % ilv->tile_h;
    if (a < 0) a += ilv->tile_w;
    if (b < 0) b += ilv->tile_h;
    return b * ilv->tile_w + a;
}

int alvis_interleave_subset(const alvis_interleave *ilv, int i, int j) {
    return ilv->subset_of[alvis__tile_pos(ilv, i, j)];
}

void alvis_interleave_offset(const alvis_interleave *ilv, int i, int j, float dest[2]) {
    int o = ilv->offset_of[alvis__tile_pos(ilv, i, j)];
    dest[0] = ((float)(o % ilv->tile_w) + 0.5f) / (float)ilv->tile_w;
    dest[1] = ((float)(o / ilv->tile_w) + 0.5f) / (float)ilv->tile_h;
}
