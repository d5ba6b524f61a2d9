/* alvis gles: private helpers for shader programs, GL errors and timers. */
#ifndef ALVIS_GL_UTIL_H
#define ALVIS_GL_UTIL_H

#include <stddef.h>

#include <GLES3/gl31.h>

#include "alvis_base.h"

/* Compiles and links a program from the shared preamble (version, precision, layout header),
 * `defines` (may be NULL) and one or two stage sources. kind_a/kind_b are GL shader types;
 * src_b may be NULL (compute). On failure writes "shader NAME: <first log line>" to err. */
alvis_status alvis_gles__program(const char *name, const char *defines, GLenum kind_a,
                                 const char *src_a, GLenum kind_b, const char *src_b,
                                 GLuint *dest, char *err, size_t errlen);
/* ALVIS_E_GL and "WHAT: GL error 0x..." if glGetError reports one (draining the queue). */
alvis_status alvis_gles__check(const char *what, char *err, size_t errlen);

/* A w x h texture of one level, nearest sampling, attached to the bound framebuffer. */
GLuint alvis_gles__attach_tex(GLenum internal, int w, int h, GLenum attachment);

#endif
