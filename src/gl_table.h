/*
 * gl_table.h - the OpenGL entry points render.c uses, loaded at run time
 * from the back-end that made the context (OSMesaGetProcAddress or
 * eglGetProcAddress).  Calling through one table lets a binary carry both
 * back-ends: their libraries export the same gl* names, so direct calls
 * would bind to whichever the linker saw first.  Internal to render.c.
 */
#ifndef FLUID_GL_TABLE_H
#define FLUID_GL_TABLE_H

#define GL_FUNCTIONS(X)                                                                           \
    X(void, ActiveTexture, (GLenum))                                                              \
    X(void, AttachShader, (GLuint, GLuint))                                                       \
    X(void, BindBuffer, (GLenum, GLuint))                                                         \
    X(void, BindFramebuffer, (GLenum, GLuint))                                                    \
    X(void, BindRenderbuffer, (GLenum, GLuint))                                                   \
    X(void, BindTexture, (GLenum, GLuint))                                                        \
    X(void, BindVertexArray, (GLuint))                                                            \
    X(void, BlendFunc, (GLenum, GLenum))                                                          \
    X(void, BlitFramebuffer, (GLint, GLint, GLint, GLint, GLint, GLint, GLint, GLint, GLbitfield, \
                              GLenum))                                                            \
    X(void, BufferData, (GLenum, GLsizeiptr, const void *, GLenum))                               \
    X(GLenum, CheckFramebufferStatus, (GLenum))                                                   \
    X(void, Clear, (GLbitfield))                                                                  \
    X(void, ClearColor, (GLfloat, GLfloat, GLfloat, GLfloat))                                     \
    X(void, ClearDepth, (GLdouble))                                                               \
    X(void, CompileShader, (GLuint))                                                              \
    X(void, CopyTexSubImage2D, (GLenum, GLint, GLint, GLint, GLint, GLint, GLsizei, GLsizei))     \
    X(GLuint, CreateProgram, (void))                                                              \
    X(GLuint, CreateShader, (GLenum))                                                             \
    X(void, DeleteBuffers, (GLsizei, const GLuint *))                                             \
    X(void, DeleteFramebuffers, (GLsizei, const GLuint *))                                        \
    X(void, DeleteProgram, (GLuint))                                                              \
    X(void, DeleteRenderbuffers, (GLsizei, const GLuint *))                                       \
    X(void, DeleteShader, (GLuint))                                                               \
    X(void, DeleteTextures, (GLsizei, const GLuint *))                                            \
    X(void, DeleteVertexArrays, (GLsizei, const GLuint *))                                        \
    X(void, DepthFunc, (GLenum))                                                                  \
    X(void, DepthMask, (GLboolean))                                                               \
    X(void, Disable, (GLenum))                                                                    \
    X(void, DisableVertexAttribArray, (GLuint))                                                   \
    X(void, DrawArrays, (GLenum, GLint, GLsizei))                                                 \
    X(void, DrawArraysInstanced, (GLenum, GLint, GLsizei, GLsizei))                               \
    X(void, Enable, (GLenum))                                                                     \
    X(void, EnableVertexAttribArray, (GLuint))                                                    \
    X(void, Finish, (void))                                                                       \
    X(void, FramebufferRenderbuffer, (GLenum, GLenum, GLenum, GLuint))                            \
    X(void, FramebufferTexture2D, (GLenum, GLenum, GLenum, GLuint, GLint))                        \
    X(void, GenBuffers, (GLsizei, GLuint *))                                                      \
    X(void, GenFramebuffers, (GLsizei, GLuint *))                                                 \
    X(void, GenRenderbuffers, (GLsizei, GLuint *))                                                \
    X(void, GenTextures, (GLsizei, GLuint *))                                                     \
    X(void, GenVertexArrays, (GLsizei, GLuint *))                                                 \
    X(GLenum, GetError, (void))                                                                   \
    X(void, GetIntegerv, (GLenum, GLint *))                                                       \
    X(void, GetProgramInfoLog, (GLuint, GLsizei, GLsizei *, GLchar *))                            \
    X(void, GetProgramiv, (GLuint, GLenum, GLint *))                                              \
    X(void, GetShaderInfoLog, (GLuint, GLsizei, GLsizei *, GLchar *))                             \
    X(void, GetShaderiv, (GLuint, GLenum, GLint *))                                               \
    X(const GLubyte *, GetString, (GLenum))                                                       \
    X(GLint, GetUniformLocation, (GLuint, const GLchar *))                                        \
    X(void, LinkProgram, (GLuint))                                                                \
    X(void, PixelStorei, (GLenum, GLint))                                                         \
    X(void, ReadPixels, (GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, void *))                 \
    X(void, RenderbufferStorage, (GLenum, GLenum, GLsizei, GLsizei))                              \
    X(void, RenderbufferStorageMultisample, (GLenum, GLsizei, GLenum, GLsizei, GLsizei))          \
    X(void, ShaderSource, (GLuint, GLsizei, const GLchar *const *, const GLint *))                \
    X(void, TexImage2D, (GLenum, GLint, GLint, GLsizei, GLsizei, GLint, GLenum, GLenum,           \
                         const void *))                                                           \
    X(void, TexParameteri, (GLenum, GLenum, GLint))                                               \
    X(void, Uniform1f, (GLint, GLfloat))                                                          \
    X(void, Uniform1i, (GLint, GLint))                                                            \
    X(void, Uniform2f, (GLint, GLfloat, GLfloat))                                                 \
    X(void, Uniform2i, (GLint, GLint, GLint))                                                     \
    X(void, UniformMatrix4fv, (GLint, GLsizei, GLboolean, const GLfloat *))                       \
    X(void, UseProgram, (GLuint))                                                                 \
    X(void, VertexAttribDivisor, (GLuint, GLuint))                                                \
    X(void, VertexAttribPointer, (GLuint, GLint, GLenum, GLboolean, GLsizei, const void *))       \
    X(void, Viewport, (GLint, GLint, GLsizei, GLsizei))

struct gl_table {
#define GL_MEMBER(ret, name, args) ret(APIENTRY *name) args;
    GL_FUNCTIONS(GL_MEMBER)
#undef GL_MEMBER
};

#endif
