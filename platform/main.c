/* alvis command line program: dispatches to the subcommands in platform/cmd_*.c. */
#include <stdio.h>
#include <string.h>

#include "alvis_cmd.h"

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *synopsis;
} command;

/* One line per subcommand. Keep each on its own line (branches add theirs independently). */
static const command commands[] = {
    {"render", alvis_cmd_render, "render SCENE --size WxH --out FILE [--backend gles|osmesa|cpu] [--light FILE] ..."},
    {"reference", alvis_cmd_reference, "reference SCENE --size WxH --out FILE.pfm|.png [--spp N] [--threads N]"},
    {"compare", alvis_cmd_compare, "compare A B [--mask M]   (prints rmse, rel_rmse, relmse, psnr, max_abs, nonfinite, pixels)"},
    {"info", alvis_cmd_info, "info [--backend B]   (GL context, features beyond GLES 3.1 and their fallbacks, GPU memory per preset)"},
    {"montage", alvis_cmd_montage, "montage OUT.png IMAGE... [--columns N]   (contact sheet)"},
    {NULL, NULL, NULL},
};

static int usage(FILE *f) {
    fprintf(f, "usage: alvis COMMAND [options]   (alvis COMMAND --help for its options)\n");
    for (const command *c = commands; c->name; c++) fprintf(f, "  %s\n", c->synopsis);
    return 2;
}

int main(int argc, char **argv) {
    if (argc < 2) return usage(stderr);
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        usage(stdout);
        return 0;
    }
    for (const command *c = commands; c->name; c++)
        if (!strcmp(argv[1], c->name)) return c->run(argc - 1, argv + 1);
    fprintf(stderr, "alvis: unknown command '%s'\n", argv[1]);
    return usage(stderr);
}
