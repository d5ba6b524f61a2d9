/* alvis command line program: one entry point per subcommand, each in its own platform/cmd_*.c.
 * Each takes argv with argv[0] = the subcommand name and returns the process exit status:
 * 0 success, 2 bad usage or bad input (one line on stderr naming the file and the problem),
 * 1 any other failure. */
#ifndef ALVIS_CMD_H
#define ALVIS_CMD_H

int alvis_cmd_render(int argc, char **argv);    /* platform/cmd_render.c */
int alvis_cmd_reference(int argc, char **argv); /* platform/cmd_reference.c */
int alvis_cmd_compare(int argc, char **argv);   /* platform/cmd_reference.c */
int alvis_cmd_montage(int argc, char **argv);   /* platform/cmd_montage.c */
int alvis_cmd_info(int argc, char **argv);      /* platform/cmd_info.c */

#endif
