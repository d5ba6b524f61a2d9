/* alvis gles: shader program building with the compile log reported, GL error checks. */
#include <stdio.h>
#include <string.h>

#include "alvis_shaders.h"
#include "gl_util.h"

static const char preamble[] =
    "#version 310 es\n"
    "precision highp float;\n"
    "precision highp int;\n"
    "precision highp sampler2D;\n"
    "precision highp usampler2D;\n";

static void first_line(char *dst, size_t cap, const char *log) {
    /* Skip empty lines; keep the first meaningful one. */
    while (*log == '\n' || *log == ' ') log++;
    size_t n = strcspn(log, "\n");
    if (n >= cap) n = cap - 1;
    memcpy(dst, log, n);
    dst[n] = '\0';
}

static GLuint compile(const char *name, GLenum kind, const char *defines, const char *src,
                      char *err, size_t errlen) {
    GLuint sh = glCreateShader(kind);
    const char *parts[4] = {preamble, alvis_shader_layout, defines ? defines : "", src};
    glShaderSource(sh, 4, parts, NULL);
    glCompileShader(sh);
    GLint ok = 0;
    glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048] = "", line[512];
        glGetShaderInfoLog(sh, sizeof log, NULL, log);
        first_line(line, sizeof line, log);
        snprintf(err, errlen, "shader %s: compile failed: %s", name, line);
        glDeleteShader(sh);
        return 0;
    }
    return sh;
}

alvis_status alvis_gles__program(const char *name, const char *defines, GLenum kind_a,
                                 const char *src_a, GLenum kind_b, const char *src_b,
                                 GLuint *dest, char *err, size_t errlen) {
    *dest = 0;
    GLuint a = compile(name, kind_a, defines, src_a, err, errlen);
    if (!a) return ALVIS_E_SHADER;
    GLuint b = 0;
    if (src_b) {
        b = compile(name, kind_b, defines, src_b, err, errlen);
        if (!b) {
            glDeleteShader(a);
            return ALVIS_E_SHADER;
        }
    }
    GLuint p = glCreateProgram();
    glAttachShader(p, a);
    if (b) glAttachShader(p, b);
    glLinkProgram(p);
    glDeleteShader(a);
    if (b) glDeleteShader(b);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[2048] = "", line[512];
        glGetProgramInfoLog(p, sizeof log, NULL, log);
        first_line(line, sizeof line, log);
        snprintf(err, errlen, "shader %s: link failed: %s", name, line);
        glDeleteProgram(p);
        return ALVIS_E_SHADER;
    }
    *dest = p;
    return ALVIS_OK;
}

alvis_status alvis_gles__check(const char *what, char *err, size_t errlen) {
    GLenum e = glGetError(), first = e;
    while (e != GL_NO_ERROR) e = glGetError();
    if (first == GL_NO_ERROR) return ALVIS_OK;
    snprintf(err, errlen, "%s: GL error 0x%04x", what, (unsigned)first);
    return ALVIS_E_GL;
}

GLuint alvis_gles__attach_tex(GLenum internal, int w, int h, GLenum attachment) {
    GLuint t;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_2D, t);
    glTexStorage2D(GL_TEXTURE_2D, 1, internal, w, h);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glFramebufferTexture2D(GL_FRAMEBUFFER, attachment, GL_TEXTURE_2D, t, 0);
    return t;
}
