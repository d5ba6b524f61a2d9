/* alvis command line program: render | reference | compare | bench. */
#include <stdio.h>
#include <string.h>

static int usage(void) {
    fprintf(stderr,
            "usage: alvis render SCENE --size WxH --out FILE [options]\n"
            "       alvis reference SCENE --size WxH --out FILE.pfm [--spp N]\n"
            "       alvis compare A B [--mask M]\n");
    return 2;
}

int main(int argc, char **argv) {
    if (argc < 2) return usage();
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) { usage(); return 0; }
    return usage();
}
