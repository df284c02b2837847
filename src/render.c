/*
 * render.c - the OpenGL back-end of render.h (OSMesa or EGL surfaceless, see
 * context_create).  OSMesa, EGL and GL appear in this
 * file only.
 *
 * Pipeline per frame: bind a multisampled FBO -> clear -> opaque triangles,
 * lines and sphere impostors -> translucent triangles sorted back to front
 * (depth test on, depth write off) -> blit (resolve) to the OSMesa buffer
 * -> glFinish.  The OSMesa buffer is BGRA with rows top-down.
 */
#define GL_GLEXT_PROTOTYPES 1
#include "fluid/render.h"

#if FLUID_HAVE_OSMESA
#include <GL/osmesa.h>
#endif
#if FLUID_HAVE_EGL
#include <EGL/egl.h>
#include <EGL/eglext.h>
#endif
#include <GL/gl.h>
#include <GL/glext.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/util.h"
#include "gl_table.h"

#if !FLUID_HAVE_OSMESA && !FLUID_HAVE_EGL
#error "fluid needs OSMesa or EGL (see scripts/deps.sh)"
#endif

/* Every GL call goes through the table of the back-end's entry points. */
static struct gl_table gl_;
#define glActiveTexture gl_.ActiveTexture
#define glAttachShader gl_.AttachShader
#define glBindBuffer gl_.BindBuffer
#define glBindFramebuffer gl_.BindFramebuffer
#define glBindRenderbuffer gl_.BindRenderbuffer
#define glBindTexture gl_.BindTexture
#define glBindVertexArray gl_.BindVertexArray
#define glBlendFunc gl_.BlendFunc
#define glBlitFramebuffer gl_.BlitFramebuffer
#define glBufferData gl_.BufferData
#define glCheckFramebufferStatus gl_.CheckFramebufferStatus
#define glClear gl_.Clear
#define glClearColor gl_.ClearColor
#define glClearDepth gl_.ClearDepth
#define glCompileShader gl_.CompileShader
#define glCopyTexSubImage2D gl_.CopyTexSubImage2D
#define glCreateProgram gl_.CreateProgram
#define glCreateShader gl_.CreateShader
#define glDeleteBuffers gl_.DeleteBuffers
#define glDeleteFramebuffers gl_.DeleteFramebuffers
#define glDeleteProgram gl_.DeleteProgram
#define glDeleteRenderbuffers gl_.DeleteRenderbuffers
#define glDeleteShader gl_.DeleteShader
#define glDeleteTextures gl_.DeleteTextures
#define glDeleteVertexArrays gl_.DeleteVertexArrays
#define glDepthFunc gl_.DepthFunc
#define glDepthMask gl_.DepthMask
#define glDisable gl_.Disable
#define glDisableVertexAttribArray gl_.DisableVertexAttribArray
#define glDrawArrays gl_.DrawArrays
#define glDrawArraysInstanced gl_.DrawArraysInstanced
#define glEnable gl_.Enable
#define glEnableVertexAttribArray gl_.EnableVertexAttribArray
#define glFinish gl_.Finish
#define glFramebufferRenderbuffer gl_.FramebufferRenderbuffer
#define glFramebufferTexture2D gl_.FramebufferTexture2D
#define glGenBuffers gl_.GenBuffers
#define glGenFramebuffers gl_.GenFramebuffers
#define glGenRenderbuffers gl_.GenRenderbuffers
#define glGenTextures gl_.GenTextures
#define glGenVertexArrays gl_.GenVertexArrays
#define glGetError gl_.GetError
#define glGetIntegerv gl_.GetIntegerv
#define glGetProgramInfoLog gl_.GetProgramInfoLog
#define glGetProgramiv gl_.GetProgramiv
#define glGetShaderInfoLog gl_.GetShaderInfoLog
#define glGetShaderiv gl_.GetShaderiv
#define glGetString gl_.GetString
#define glGetUniformLocation gl_.GetUniformLocation
#define glLinkProgram gl_.LinkProgram
#define glPixelStorei gl_.PixelStorei
#define glReadPixels gl_.ReadPixels
#define glRenderbufferStorage gl_.RenderbufferStorage
#define glRenderbufferStorageMultisample gl_.RenderbufferStorageMultisample
#define glShaderSource gl_.ShaderSource
#define glTexImage2D gl_.TexImage2D
#define glTexParameteri gl_.TexParameteri
#define glUniform1f gl_.Uniform1f
#define glUniform1i gl_.Uniform1i
#define glUniform2f gl_.Uniform2f
#define glUniform2i gl_.Uniform2i
#define glUniformMatrix4fv gl_.UniformMatrix4fv
#define glUseProgram gl_.UseProgram
#define glVertexAttribDivisor gl_.VertexAttribDivisor
#define glVertexAttribPointer gl_.VertexAttribPointer
#define glViewport gl_.Viewport

struct fbuf {
    float *v;
    size_t n, cap; /* floats */
};

struct render {
    int egl; /* the back-end: 0 OSMesa (renders into `pixels`), 1 EGL surfaceless */
#if FLUID_HAVE_OSMESA
    OSMesaContext ctx;
#endif
#if FLUID_HAVE_EGL
    EGLDisplay dpy;
    EGLContext ectx;
#endif
    int has_ctx;
    GLuint fb_out, out_rb; /* where the frame is resolved: 0 (OSMesa's buffer) or ours (EGL) */
    uint8_t *flip;         /* EGL: the read-back, rows bottom-up */
    int w, h, msaa;
    uint8_t *pixels;
    GLuint fbo, color_rb, depth_rb;
    GLuint vao, vbo_quad, vbo_inst, vbo_tri, vbo_line;
    GLuint prog_sphere, prog_tri, prog_line;
    struct render_camera cam;
    float view[16], proj[16];
    double bg[3];
    struct fbuf spheres; /* x y z r cr cg cb per sphere */
    struct fbuf fluid;   /* render_draw_fluid: the same layout */
    int fluid_tinted;
    /* the screen-space fluid (render_draw_fluid): programs, targets */
    GLuint prog_fdepth, prog_fthick, prog_blur, prog_comp;
    GLuint fbo_fd, tex_fd, depth_fd;   /* fluid depth (R32F, view z) + a copy of the scene depth */
    GLuint fbo_th, tex_th, depth_th;   /* back surface (R32F view z), half resolution */
    GLuint fbo_b1, tex_b1, fbo_b2, tex_b2; /* the smoothing's ping-pong */
    GLuint tex_scene;                  /* the scene behind, for refraction */
    int fluid_ready;
    struct fbuf tri_opaque, tri_clear; /* per vertex: x y z nx ny nz r g b a */
    struct fbuf lines;    /* per vertex: x y z r g b a */
    int *tri_group;       /* translucent triangle -> face group (a quad = 1 group) */
    size_t group_cap;
    int next_group;
    char backend[128];
    double draw_ms, readback_ms;
    uint8_t *image;  /* render_draw_image: BGRA, straight alpha */
    int has_image;
};

/* ---- small matrix helpers (column-major, as GL wants) ------------------ */

static void mat_identity(float m[16])
{
    memset(m, 0, 16 * sizeof *m);
    m[0] = m[5] = m[10] = m[15] = 1;
}

static void normalize3(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0)
        for (int i = 0; i < 3; i++)
            v[i] /= l;
}

static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static void look_at(float m[16], const double eye[3], const double target[3], const double up[3])
{
    double f[3] = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]}, s[3], u[3];
    normalize3(f);
    cross3(f, up, s);
    if (s[0] * s[0] + s[1] * s[1] + s[2] * s[2] < 1e-20) {
        double alt[3] = {0, 0, 1};
        cross3(f, alt, s);
    }
    normalize3(s);
    cross3(s, f, u);
    mat_identity(m);
    for (int i = 0; i < 3; i++) {
        m[4 * i + 0] = (float)s[i];
        m[4 * i + 1] = (float)u[i];
        m[4 * i + 2] = (float)-f[i];
    }
    m[12] = (float)-(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2]);
    m[13] = (float)-(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2]);
    m[14] = (float)(f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2]);
}

static void camera_matrices(const struct render_camera *c, int w, int h, float view[16],
                            float proj[16])
{
    look_at(view, c->eye, c->target, c->up);
    double n = c->znear, fz = c->zfar, aspect = (double)w / h;
    const double *v = c->view;
    int sub = v[2] > v[0] && v[3] > v[1];
    double sx = sub ? v[2] - v[0] : 1, sy = sub ? v[3] - v[1] : 1;
    aspect *= sx / sy; /* the aspect of the picture's own rectangle */
    memset(proj, 0, 16 * sizeof *proj);
    if (c->ortho) {
        double t = c->half_height, rr = t * aspect;
        proj[0] = (float)(1 / rr);
        proj[5] = (float)(1 / t);
        proj[10] = (float)(-2 / (fz - n));
        proj[14] = (float)(-(fz + n) / (fz - n));
        proj[15] = 1;
    } else {
        double f = 1.0 / tan(0.5 * c->fov_deg * M_PI / 180.0);
        proj[0] = (float)(f / aspect);
        proj[5] = (float)f;
        proj[10] = (float)((fz + n) / (n - fz));
        proj[11] = -1;
        proj[14] = (float)(2 * fz * n / (n - fz));
    }
    if (sub) {
        /* lens shift: NDC [-1, 1] onto the rectangle; rows 0 and 1 of the
         * column-major matrix gain a multiple of row 3 (clip w) */
        double tx = v[0] + v[2] - 1, ty = 1 - (v[1] + v[3]);
        for (int col = 0; col < 4; col++) {
            float w4 = proj[4 * col + 3];
            proj[4 * col] = (float)(sx * proj[4 * col] + tx * w4);
            proj[4 * col + 1] = (float)(sy * proj[4 * col + 1] + ty * w4);
        }
    }
}

static void compute_matrices(struct render *r)
{
    camera_matrices(&r->cam, r->w, r->h, r->view, r->proj);
}

static void xform(const float m[16], const double p[4], double out[4])
{
    for (int i = 0; i < 4; i++)
        out[i] = m[i] * p[0] + m[4 + i] * p[1] + m[8 + i] * p[2] + m[12 + i] * p[3];
}

double render_project(const struct render *r, const double p[3], double *px, double *py)
{
    double wp[4] = {p[0], p[1], p[2], 1}, vp[4], cp[4];
    xform(r->view, wp, vp);
    xform(r->proj, vp, cp);
    double nx = cp[0] / cp[3], ny = cp[1] / cp[3];
    *px = (nx * 0.5 + 0.5) * r->w;
    *py = (1 - (ny * 0.5 + 0.5)) * r->h;
    return -vp[2];
}

void render_camera_project(const struct render_camera *cam, int w, int h, const double p[3],
                           double *px, double *py)
{
    float view[16], proj[16];
    camera_matrices(cam, w, h, view, proj);
    double wp[4] = {p[0], p[1], p[2], 1}, vp[4], cp[4];
    xform(view, wp, vp);
    xform(proj, vp, cp);
    *px = (cp[0] / cp[3] * 0.5 + 0.5) * w;
    *py = (1 - (cp[1] / cp[3] * 0.5 + 0.5)) * h;
}

double render_pixels_per_metre(const struct render *r, double depth)
{
    const double *v = r->cam.view;
    double sy = v[2] > v[0] && v[3] > v[1] ? v[3] - v[1] : 1; /* the picture's share */
    if (r->cam.ortho)
        return sy * r->h / (2 * r->cam.half_height);
    double f = 1.0 / tan(0.5 * r->cam.fov_deg * M_PI / 180.0);
    return sy * 0.5 * r->h * f / depth;
}

void render_camera_frame_box(struct render_camera *cam, const double bmin[3],
                             const double bmax[3], const double dir[3], int ortho,
                             double aspect)
{
    double c[3], ext[3], d[3] = {dir[0], dir[1], dir[2]};
    normalize3(d);
    double rad = 0;
    for (int i = 0; i < 3; i++) {
        c[i] = 0.5 * (bmin[i] + bmax[i]);
        ext[i] = 0.5 * (bmax[i] - bmin[i]);
        rad += ext[i] * ext[i];
    }
    rad = sqrt(rad);
    if (rad <= 0)
        rad = 1;
    memcpy(cam->target, c, sizeof c);
    cam->ortho = ortho;
    if (cam->up[0] == 0 && cam->up[1] == 0 && cam->up[2] == 0)
        cam->up[1] = 1;
    if (cam->fov_deg <= 0)
        cam->fov_deg = 35;
    if (ortho) {
        /* Fit the box projected on the view plane. */
        double s[3], u[3];
        cross3(d, cam->up, s);
        normalize3(s);
        cross3(s, d, u);
        double hw = 0, hh = 0;
        for (int i = 0; i < 3; i++) {
            hw += fabs(s[i]) * ext[i];
            hh += fabs(u[i]) * ext[i];
        }
        cam->half_height = 1.08 * fmax(hh, hw / aspect);
        for (int i = 0; i < 3; i++)
            cam->eye[i] = c[i] + d[i] * (rad * 4 + 1);
        cam->znear = 0.01 * rad;
        cam->zfar = rad * 10 + 2;
    } else {
        double half = 0.5 * cam->fov_deg * M_PI / 180.0;
        double hfov = atan(tan(half) * aspect);
        double dist = rad / sin(fmin(half, hfov)) * 0.92;
        for (int i = 0; i < 3; i++)
            cam->eye[i] = c[i] + d[i] * dist;
        cam->znear = fmax(1e-3, 0.02 * dist);
        cam->zfar = dist + 4 * rad;
    }
}

void render_set_camera(struct render *r, const struct render_camera *cam)
{
    r->cam = *cam;
    if (r->cam.znear <= 0)
        r->cam.znear = 0.01;
    if (r->cam.zfar <= r->cam.znear)
        r->cam.zfar = r->cam.znear * 1e4;
    compute_matrices(r);
}

/* ---- colour maps --------------------------------------------------------- */

void render_colormap(int map, double t, float rgb[3])
{
    static const float viridis[][3] = {
        {0.267f, 0.005f, 0.329f}, {0.283f, 0.141f, 0.458f}, {0.254f, 0.265f, 0.530f},
        {0.207f, 0.372f, 0.553f}, {0.164f, 0.471f, 0.558f}, {0.128f, 0.567f, 0.551f},
        {0.135f, 0.659f, 0.518f}, {0.267f, 0.749f, 0.441f}, {0.478f, 0.821f, 0.318f},
        {0.741f, 0.873f, 0.150f}, {0.993f, 0.906f, 0.144f}};
    static const float water[][3] = {{0.03f, 0.19f, 0.42f}, {0.08f, 0.40f, 0.70f},
                                     {0.26f, 0.62f, 0.86f}, {0.62f, 0.84f, 0.95f},
                                     {0.95f, 0.98f, 1.00f}};
    static const float coolwarm[][3] = {{0.23f, 0.30f, 0.75f}, {0.55f, 0.69f, 0.99f},
                                        {0.87f, 0.87f, 0.87f}, {0.96f, 0.60f, 0.48f},
                                        {0.71f, 0.02f, 0.15f}};
    const float(*tab)[3] = viridis;
    int n = 11;
    if (map == RENDER_CMAP_WATER) {
        tab = water;
        n = 5;
    } else if (map == RENDER_CMAP_COOLWARM) {
        tab = coolwarm;
        n = 5;
    }
    if (!(t >= 0)) t = 0; /* also NaN */
    if (t > 1) t = 1;
    double x = t * (n - 1);
    int i = (int)x;
    if (i >= n - 1) i = n - 2;
    float f = (float)(x - i);
    for (int c = 0; c < 3; c++)
        rgb[c] = tab[i][c] * (1 - f) + tab[i + 1][c] * f;
}

/* ---- shaders -------------------------------------------------------------- */

static const char *sphere_vs =
    "#version 330 core\n"
    "layout(location=0) in vec2 corner;\n"
    "layout(location=1) in vec4 sphere;\n" /* xyz r */
    "layout(location=2) in vec3 color;\n"
    "uniform mat4 view, proj; uniform int ortho;\n"
    "out vec3 v_pos; flat out vec3 v_center; flat out float v_radius; flat out vec3 v_color;\n"
    "void main(){\n"
    "  vec3 c = (view * vec4(sphere.xyz, 1.0)).xyz; float r = sphere.w;\n"
    "  vec3 p;\n"
    "  if (ortho != 0) { p = c + vec3(corner * r * 1.02, r); }\n"
    "  else {\n"
    /* silhouette radius of the tangent cone at the centre plane, with a margin
     * for the off-axis stretch; the quad sits on the sphere's front plane */
    "    float d = length(c); float s = r * d / sqrt(max(d*d - r*r, 1e-12)) * 1.15;\n"
    "    float k = (c.z + r) / c.z;\n"
    "    if (c.z + r >= 0.0) k = 0.0;\n"
    "    p = vec3((c.xy + corner * s) * k, c.z + r);\n"
    "  }\n"
    "  v_pos = p; v_center = c; v_radius = r; v_color = color;\n"
    "  gl_Position = proj * vec4(p, 1.0);\n"
    "}\n";

static const char *sphere_fs =
    "#version 330 core\n"
    "in vec3 v_pos; flat in vec3 v_center; flat in float v_radius; flat in vec3 v_color;\n"
    "uniform mat4 proj; uniform int ortho;\n"
    "out vec4 frag;\n"
    "void main(){\n"
    "  vec3 ro = ortho != 0 ? vec3(v_pos.xy, 0.0) : vec3(0.0);\n"
    "  vec3 rd = ortho != 0 ? vec3(0.0, 0.0, -1.0) : normalize(v_pos);\n"
    "  vec3 oc = ro - v_center; float b = dot(oc, rd);\n"
    "  float q = dot(oc, oc) - v_radius * v_radius; float disc = b * b - q;\n"
    "  if (disc < 0.0) discard;\n"
    "  float t = -b - sqrt(disc); vec3 p = ro + t * rd; vec3 n = (p - v_center) / v_radius;\n"
    "  vec4 clip = proj * vec4(p, 1.0);\n"
    "  gl_FragDepth = clamp(0.5 * clip.z / clip.w + 0.5, 0.0, 1.0);\n"
    "  vec3 L = normalize(vec3(-0.4, 0.7, 0.6)); vec3 V = -rd; vec3 H = normalize(L + V);\n"
    "  float dif = max(dot(n, L), 0.0); float spec = pow(max(dot(n, H), 0.0), 48.0);\n"
    "  vec3 col = v_color * (0.28 + 0.72 * dif) + vec3(0.35) * spec;\n"
    "  frag = vec4(col, 1.0);\n"
    "}\n";

static const char *tri_vs =
    "#version 330 core\n"
    "layout(location=0) in vec3 pos; layout(location=1) in vec3 nrm; layout(location=2) in vec4 "
    "col;\n"
    "uniform mat4 view, proj; out vec3 v_n; out vec4 v_col;\n"
    "void main(){ v_n = mat3(view) * nrm; v_col = col; gl_Position = proj * view * vec4(pos, "
    "1.0); }\n";

static const char *tri_fs =
    "#version 330 core\n"
    "in vec3 v_n; in vec4 v_col; out vec4 frag;\n"
    "void main(){ vec3 n = normalize(v_n); vec3 L = normalize(vec3(-0.4, 0.7, 0.6));\n"
    "  float d = abs(dot(n, L)); frag = vec4(v_col.rgb * (0.45 + 0.55 * d), v_col.a); }\n";

static const char *line_vs =
    "#version 330 core\n"
    "layout(location=0) in vec3 pos; layout(location=2) in vec4 col; uniform mat4 view, proj;\n"
    "out vec4 v_col; void main(){ v_col = col; gl_Position = proj * view * vec4(pos, 1.0); }\n";

static const char *line_fs = "#version 330 core\n"
                             "in vec4 v_col; out vec4 frag; void main(){ frag = v_col; }\n";

/* ---- screen-space fluid: van der Laan, Green and Sainz, "Screen space fluid
 * rendering with curvature flow" (I3D 2009), with a bilateral filter of the
 * depth limited in range (in the spirit of Truong and Yuksel's narrow-range
 * filter, I3D 2018): spheres into a depth and a thickness buffer, the depth
 * smoothed (separable, radius in world units), normals from the smoothed
 * depth, then Fresnel reflection of a sky, refraction of the scene behind
 * offset by the normal, Beer-Lambert absorption by the thickness, and a
 * specular highlight. */
/* The fluid passes draw each sphere as one point sprite (a quarter of the
 * vertices of the quads the solid spheres use: on llvmpipe the instanced
 * quads' vertex work was most of the pass); the fragment shader casts the
 * pixel's own ray (from gl_FragCoord through the inverse projection). */
static const char *fluid_vs =
    "#version 330 core\n"
    "layout(location=1) in vec4 sphere;\n"
    "layout(location=2) in vec3 color;\n"
    "uniform mat4 view, proj; uniform int ortho; uniform float px_per_m; uniform int back;\n"
    "flat out vec3 v_center; flat out float v_radius; flat out vec3 v_color;\n"
    "void main(){\n"
    "  vec3 c = (view * vec4(sphere.xyz, 1.0)).xyz; float r = sphere.w;\n"
    /* the sprite sits at the sphere's front point: the rasteriser's depth
     * is then close enough for the depth test, and the fragment shader
     * need not write depth, which keeps llvmpipe's early depth test */
    "  float side = back != 0 ? -1.0 : 1.0;\n"
    "  vec3 front = ortho != 0 ? c + side * vec3(0.0, 0.0, r) : c - side * r * normalize(c);\n"
    "  gl_Position = proj * vec4(front, 1.0);\n"
    "  float d = ortho != 0 ? 1.0 : max(-c.z - r, 1e-4);\n"
    "  gl_PointSize = max(2.0 * r * px_per_m / d * 1.05 + 2.0, 1.0);\n"
    "  v_center = c; v_radius = r; v_color = color;\n"
    "}\n";

#define FLUID_IMPOSTOR_FS_HEAD                                                                    \
    "#version 330 core\n"                                                                        \
    "flat in vec3 v_center; flat in float v_radius; flat in vec3 v_color;\n"                    \
    "uniform mat4 proj; uniform int ortho; uniform vec2 size;\n"                                 \
    "out vec4 frag;\n"                                                                           \
    "void main(){\n"                                                                             \
    "  vec2 ndc = gl_FragCoord.xy / size * 2.0 - 1.0;\n"                                        \
    "  vec3 ro, rd;\n"                                                                           \
    "  if (ortho != 0) {\n"                                                                      \
    "    ro = vec3((ndc.x - proj[3][0]) / proj[0][0], (ndc.y - proj[3][1]) / proj[1][1], 0.0);\n" \
    "    rd = vec3(0.0, 0.0, -1.0);\n"                                                          \
    "  } else {\n"                                                                               \
    "    ro = vec3(0.0);\n"                                                                      \
    "    rd = normalize(vec3((ndc.x + proj[2][0]) / proj[0][0], (ndc.y + proj[2][1]) / proj[1][1], -1.0));\n" \
    "  }\n"                                                                                      \
    "  vec3 oc = ro - v_center; float b = dot(oc, rd);\n"                                        \
    "  float q = dot(oc, oc) - v_radius * v_radius; float disc = b * b - q;\n"                   \
    "  if (disc < 0.0) discard;\n"

/* front: the nearest surface's view z, and its particle's tint */
static const char *fdepth_fs = FLUID_IMPOSTOR_FS_HEAD
    "  float t = -b - sqrt(disc); vec3 p = ro + t * rd;\n"
    "  frag = vec4(p.z, v_color);\n"
    "}\n";

/* back: the farthest surface's view z (the thickness is front - back) */
static const char *fthick_fs = FLUID_IMPOSTOR_FS_HEAD
    "  float t = -b + sqrt(disc); vec3 p = ro + t * rd;\n"
    "  frag = vec4(p.z, 0.0, 0.0, 1.0);\n"
    "}\n";

static const char *screen_vs =
    "#version 330 core\n"
    "layout(location=0) in vec2 corner;\n"
    "void main(){ gl_Position = vec4(corner, 0.0, 1.0); }\n";

/* One direction of the depth smoothing: a Gaussian in pixels whose width is
 * world_r at the pixel's depth, times a range weight that keeps apart depths
 * more than sigma_z apart (droplets in front of the body stay droplets). */
static const char *blur_fs =
    "#version 330 core\n"
    "uniform sampler2D src; uniform ivec2 dir; uniform float px_per_m; uniform float world_r;\n"
    "uniform float sigma_z; uniform int ortho; out vec4 frag;\n"
    "void main(){\n"
    "  ivec2 size = textureSize(src, 0); ivec2 c = ivec2(gl_FragCoord.xy);\n"
    "  float d0 = texelFetch(src, c, 0).r;\n"
    "  if (d0 == 0.0) { frag = vec4(0.0); return; }\n"
    "  float rpx = ortho != 0 ? world_r * px_per_m : world_r * px_per_m / max(-d0, 1e-4);\n"
    "  int R = int(min(rpx, 20.0)); float sig = max(0.5 * rpx, 0.5);\n"
    "  float sum = 0.0, wsum = 0.0;\n"
    "  for (int i = -R; i <= R; i++) {\n"
    "    ivec2 p = clamp(c + dir * i, ivec2(0), size - 1);\n"
    "    float d = texelFetch(src, p, 0).r;\n"
    "    if (d == 0.0) continue;\n"
    "    float dz = (d - d0) / sigma_z;\n"
    "    float w = exp(-float(i * i) / (2.0 * sig * sig) - dz * dz);\n"
    "    sum += d * w; wsum += w;\n"
    "  }\n"
    "  frag = vec4(sum / wsum, 0.0, 0.0, 1.0);\n"
    "}\n";

static const char *comp_fs =
    "#version 330 core\n"
    "uniform sampler2D depth, thick, scene, front; uniform mat4 proj; uniform int ortho;\n"
    "uniform float radius; uniform int tinted; uniform float refract_px; out vec4 frag;\n"
    "vec3 viewpos(ivec2 p, float z, vec2 size){\n"
    "  vec2 ndc = (vec2(p) + 0.5) / size * 2.0 - 1.0; float w = ortho != 0 ? 1.0 : -z;\n"
    "  return vec3((ndc.x * w - proj[2][0] * z - proj[3][0]) / proj[0][0],\n"
    "              (ndc.y * w - proj[2][1] * z - proj[3][1]) / proj[1][1], z);\n"
    "}\n"
    "void main(){\n"
    "  ivec2 size = textureSize(depth, 0); vec2 fs = vec2(size); ivec2 c = ivec2(gl_FragCoord.xy);\n"
    "  float z = texelFetch(depth, c, 0).r;\n"
    "  if (z == 0.0) discard;\n"
    "  vec3 P = viewpos(c, z, fs);\n"
    "  ivec2 ex = ivec2(1, 0), ey = ivec2(0, 1);\n"
    "  float zr = texelFetch(depth, clamp(c + ex, ivec2(0), size - 1), 0).r;\n"
    "  float zl = texelFetch(depth, clamp(c - ex, ivec2(0), size - 1), 0).r;\n"
    "  float zu = texelFetch(depth, clamp(c + ey, ivec2(0), size - 1), 0).r;\n"
    "  float zd = texelFetch(depth, clamp(c - ey, ivec2(0), size - 1), 0).r;\n"
    "  vec3 dx1 = zr != 0.0 ? viewpos(c + ex, zr, fs) - P : vec3(0.0);\n"
    "  vec3 dx2 = zl != 0.0 ? P - viewpos(c - ex, zl, fs) : vec3(0.0);\n"
    "  vec3 dy1 = zu != 0.0 ? viewpos(c + ey, zu, fs) - P : vec3(0.0);\n"
    "  vec3 dy2 = zd != 0.0 ? P - viewpos(c - ey, zd, fs) : vec3(0.0);\n"
    "  vec3 ddx = (zr == 0.0 || (zl != 0.0 && abs(dx2.z) < abs(dx1.z))) ? dx2 : dx1;\n"
    "  vec3 ddy = (zu == 0.0 || (zd != 0.0 && abs(dy2.z) < abs(dy1.z))) ? dy2 : dy1;\n"
    "  vec3 n = (dot(ddx, ddx) > 0.0 && dot(ddy, ddy) > 0.0) ? normalize(cross(ddx, ddy))\n"
    "                                                       : vec3(0.0, 0.0, 1.0);\n"
    "  vec3 V = ortho != 0 ? vec3(0.0, 0.0, 1.0) : normalize(-P);\n"
    "  if (dot(n, V) < 0.0) n = -n;\n"
    "  float zb = texture(thick, (vec2(c) + 0.5) / fs).r;\n"
    "  float T = zb < 0.0 ? max(z - zb, 2.0 * radius) : 2.0 * radius;\n"
    "  vec3 water = vec3(0.10, 0.38, 0.74);\n"
    "  vec3 ft = texelFetch(front, c, 0).gba;\n"
    "  vec3 tint = tinted != 0 ? 0.4 * water + 0.6 * ft : water;\n"
    "  float cosv = max(dot(n, V), 0.0);\n"
    "  float F = 0.02 + 0.98 * pow(1.0 - cosv, 5.0);\n" /* Schlick, n = 1.33 */
    "  vec3 Rv = reflect(-V, n);\n"
    "  vec3 sky = mix(vec3(0.86, 0.90, 0.95), vec3(0.45, 0.64, 0.88), clamp(0.5 + 0.5 * Rv.y, 0.0, 1.0));\n"
    "  float depth_d = T / (2.0 * radius);\n" /* thickness in particle diameters */
    "  vec2 off = n.xy * refract_px * min(depth_d / 6.0, 1.0);\n"
    "  vec3 bg = texelFetch(scene, clamp(ivec2(gl_FragCoord.xy + off), ivec2(0), size - 1), 0).rgb;\n"
    "  vec3 trans = exp(-vec3(0.40, 0.12, 0.05) * depth_d);\n" /* Beer-Lambert */
    "  vec3 refr = bg * trans + tint * (1.0 - trans);\n"
    "  vec3 L = normalize(vec3(-0.4, 0.7, 0.6)); vec3 H = normalize(L + V);\n"
    "  float spec = pow(max(dot(n, H), 0.0), 90.0) * 0.7;\n"
    "  frag = vec4(mix(refr, sky, F) + vec3(spec), 1.0);\n"
    "}\n";

static GLuint compile(GLenum type, const char *src, char *err, size_t cap)
{
    GLuint s = glCreateShader(type);
    glShaderSource(s, 1, &src, NULL);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[1024];
        glGetShaderInfoLog(s, sizeof log, NULL, log);
        snprintf(err, cap, "render: shader compilation failed: %s", log);
        glDeleteShader(s);
        return 0;
    }
    return s;
}

static GLuint link_program(const char *vs, const char *fs, char *err, size_t cap)
{
    GLuint v = compile(GL_VERTEX_SHADER, vs, err, cap);
    if (!v)
        return 0;
    GLuint f = compile(GL_FRAGMENT_SHADER, fs, err, cap);
    if (!f) {
        glDeleteShader(v);
        return 0;
    }
    GLuint p = glCreateProgram();
    glAttachShader(p, v);
    glAttachShader(p, f);
    glLinkProgram(p);
    glDeleteShader(v);
    glDeleteShader(f);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[1024];
        glGetProgramInfoLog(p, sizeof log, NULL, log);
        snprintf(err, cap, "render: shader link failed: %s", log);
        glDeleteProgram(p);
        return 0;
    }
    return p;
}

typedef void (*gl_proc)(void);

static int gl_load(gl_proc (*get)(const char *), char *err, size_t cap)
{
#define GLTAB_LOAD(ret, name, args)                                                                  \
    gl_.name = (ret(APIENTRY *) args)get("gl" #name);                                             \
    if (!gl_.name) {                                                                              \
        snprintf(err, cap, "render: the OpenGL function gl%s is missing", #name);                \
        return -1;                                                                                \
    }
    GL_FUNCTIONS(GLTAB_LOAD)
#undef GLTAB_LOAD
    return 0;
}

#if FLUID_HAVE_OSMESA
static gl_proc osmesa_proc(const char *name)
{
    return (gl_proc)OSMesaGetProcAddress(name);
}
#endif
#if FLUID_HAVE_EGL
static gl_proc egl_proc(const char *name)
{
    return (gl_proc)eglGetProcAddress(name);
}
#endif

/* The back-end: FLUID_GL=egl|osmesa, else OSMesa when built with it, else
 * EGL (Mesa 25.1 removed OSMesa; EGL_MESA_platform_surfaceless renders on
 * llvmpipe without a window or a device).  Both give an OpenGL 3.3 core
 * context; the rest of this file does not know which. */
static int context_create(struct render *r, char *err, size_t cap)
{
    const char *want = getenv("FLUID_GL");
    int egl = !FLUID_HAVE_OSMESA;
    if (want && *want) {
        if (!strcmp(want, "egl"))
            egl = 1;
        else if (!strcmp(want, "osmesa"))
            egl = 0;
        else {
            snprintf(err, cap, "render: FLUID_GL=%s: expected egl or osmesa", want);
            return -1;
        }
    }
    r->egl = egl;
    if (egl) {
#if FLUID_HAVE_EGL
        PFNEGLGETPLATFORMDISPLAYEXTPROC get_display =
            (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
        r->dpy = get_display ? get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL)
                             : EGL_NO_DISPLAY;
        EGLint major, minor;
        if (r->dpy == EGL_NO_DISPLAY || !eglInitialize(r->dpy, &major, &minor)) {
            snprintf(err, cap, "render: EGL: no surfaceless display (EGL_MESA_platform_surfaceless)");
            return -1;
        }
        eglBindAPI(EGL_OPENGL_API);
        const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                  EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                  EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
        r->ectx = eglCreateContext(r->dpy, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attribs);
        if (r->ectx == EGL_NO_CONTEXT ||
            !eglMakeCurrent(r->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, r->ectx)) {
            snprintf(err, cap, "render: EGL could not make an OpenGL 3.3 core context current "
                               "(0x%x)",
                     (unsigned)eglGetError());
            return -1;
        }
        r->has_ctx = 1;
        return gl_load(egl_proc, err, cap);
#else
        snprintf(err, cap, "render: FLUID_GL=egl, but this fluid was built without EGL");
        return -1;
#endif
    }
#if FLUID_HAVE_OSMESA
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_BGRA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_ACCUM_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    r->ctx = OSMesaCreateContextAttribs(attribs, NULL);
    if (!r->ctx) {
        snprintf(err, cap, "render: OSMesa could not create an OpenGL 3.3 core context");
        return -1;
    }
    r->has_ctx = 1;
    if (!OSMesaMakeCurrent(r->ctx, r->pixels, GL_UNSIGNED_BYTE, r->w, r->h)) {
        snprintf(err, cap, "render: OSMesaMakeCurrent failed");
        return -1;
    }
    OSMesaPixelStore(OSMESA_Y_UP, 0); /* row 0 = top: the one flip */
    return gl_load(osmesa_proc, err, cap);
#else
    snprintf(err, cap, "render: FLUID_GL=osmesa, but this fluid was built without OSMesa");
    return -1;
#endif
}

struct render *render_create(int w, int h, int msaa, char *err, size_t cap)
{
    if (w < 1 || h < 1 || w > 16384 || h > 16384) {
        snprintf(err, cap, "render: bad frame size %dx%d", w, h);
        return NULL;
    }
    struct render *r = fluid_alloc(1, sizeof *r, "renderer");
    if (!r) {
        snprintf(err, cap, "render: out of memory");
        return NULL;
    }
    r->w = w;
    r->h = h;
    r->msaa = msaa < 1 ? 1 : msaa;
    r->pixels = fluid_alloc((size_t)w * (size_t)h, 4, "frame buffer");
    if (!r->pixels) {
        snprintf(err, cap, "render: out of memory for a %dx%d frame", w, h);
        free(r);
        return NULL;
    }
    if (context_create(r, err, cap)) {
        render_destroy(r);
        return NULL;
    }
    const GLubyte *rs = glGetString(GL_RENDERER);
    snprintf(r->backend, sizeof r->backend, "%s %s", r->egl ? "EGL" : "OSMesa",
             rs ? (const char *)rs : "unknown");
    if (r->egl) {
        /* no window, no default framebuffer: the frame is resolved into ours */
        glGenFramebuffers(1, &r->fb_out);
        glBindFramebuffer(GL_FRAMEBUFFER, r->fb_out);
        glGenRenderbuffers(1, &r->out_rb);
        glBindRenderbuffer(GL_RENDERBUFFER, r->out_rb);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, r->out_rb);
        r->flip = fluid_alloc((size_t)w * (size_t)h, 4, "frame read-back");
        if (!r->flip || glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            snprintf(err, cap, "render: the EGL output framebuffer is incomplete");
            render_destroy(r);
            return NULL;
        }
    }

    GLint max_samples = 1;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    if (r->msaa > max_samples)
        r->msaa = max_samples;
    glGenFramebuffers(1, &r->fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo);
    glGenRenderbuffers(1, &r->color_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, r->color_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, r->msaa > 1 ? r->msaa : 0, GL_RGBA8, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, r->color_rb);
    glGenRenderbuffers(1, &r->depth_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, r->depth_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, r->msaa > 1 ? r->msaa : 0,
                                     GL_DEPTH_COMPONENT24, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, r->depth_rb);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        snprintf(err, cap, "render: multisampled framebuffer incomplete (msaa %d)", r->msaa);
        render_destroy(r);
        return NULL;
    }
    r->prog_sphere = link_program(sphere_vs, sphere_fs, err, cap);
    r->prog_tri = r->prog_sphere ? link_program(tri_vs, tri_fs, err, cap) : 0;
    r->prog_line = r->prog_tri ? link_program(line_vs, line_fs, err, cap) : 0;
    if (!r->prog_line) {
        render_destroy(r);
        return NULL;
    }
    glGenVertexArrays(1, &r->vao);
    glBindVertexArray(r->vao);
    static const float quad[] = {-1, -1, 1, -1, -1, 1, 1, 1};
    glGenBuffers(1, &r->vbo_quad);
    glBindBuffer(GL_ARRAY_BUFFER, r->vbo_quad);
    glBufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STATIC_DRAW);
    glGenBuffers(1, &r->vbo_inst);
    glGenBuffers(1, &r->vbo_tri);
    glGenBuffers(1, &r->vbo_line);
    struct render_camera cam = {0};
    cam.fov_deg = 35;
    cam.eye[2] = 5;
    cam.up[1] = 1;
    cam.znear = 0.1;
    cam.zfar = 100;
    render_set_camera(r, &cam);
    return r;
}

void render_destroy(struct render *r)
{
    if (!r)
        return;
    if (r->has_ctx && gl_.DeleteProgram) {
        if (r->prog_sphere) glDeleteProgram(r->prog_sphere);
        if (r->prog_tri) glDeleteProgram(r->prog_tri);
        if (r->prog_line) glDeleteProgram(r->prog_line);
        GLuint progs[4] = {r->prog_fdepth, r->prog_fthick, r->prog_blur, r->prog_comp};
        for (int i = 0; i < 4; i++)
            if (progs[i])
                glDeleteProgram(progs[i]);
        GLuint fbos[4] = {r->fbo_fd, r->fbo_th, r->fbo_b1, r->fbo_b2};
        GLuint texs[5] = {r->tex_fd, r->tex_th, r->tex_b1, r->tex_b2, r->tex_scene};
        if (r->fluid_ready > 0) {
            glDeleteFramebuffers(4, fbos);
            glDeleteTextures(5, texs);
            glDeleteRenderbuffers(1, &r->depth_fd);
            glDeleteRenderbuffers(1, &r->depth_th);
        }
        if (r->fbo) glDeleteFramebuffers(1, &r->fbo);
        if (r->color_rb) glDeleteRenderbuffers(1, &r->color_rb);
        if (r->depth_rb) glDeleteRenderbuffers(1, &r->depth_rb);
        GLuint bufs[4] = {r->vbo_quad, r->vbo_inst, r->vbo_tri, r->vbo_line};
        glDeleteBuffers(4, bufs);
        if (r->vao) glDeleteVertexArrays(1, &r->vao);
        if (r->fb_out) glDeleteFramebuffers(1, &r->fb_out);
        if (r->out_rb) glDeleteRenderbuffers(1, &r->out_rb);
    }
#if FLUID_HAVE_EGL
    if (r->egl && r->dpy != EGL_NO_DISPLAY) {
        eglMakeCurrent(r->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (r->ectx != EGL_NO_CONTEXT)
            eglDestroyContext(r->dpy, r->ectx);
        /* no eglTerminate: the display is the process's, and terminating it
         * unloads Mesa's driver with a few of its allocations still out */
    }
#endif
#if FLUID_HAVE_OSMESA
    if (!r->egl && r->ctx)
        OSMesaDestroyContext(r->ctx);
#endif
    free(r->flip);
    free(r->spheres.v);
    free(r->fluid.v);
    free(r->tri_opaque.v);
    free(r->tri_clear.v);
    free(r->lines.v);
    free(r->tri_group);
    free(r->pixels);
    free(r->image);
    free(r);
}

static float *fbuf_grow(struct fbuf *b, size_t more)
{
    /* an empty buffer is allocated even for nothing, so that drawing no
     * spheres (a tower's jet from an orifice at ground level) is not read
     * as running out of memory */
    if (!b->v || b->n + more > b->cap) {
        size_t cap = b->cap ? b->cap : 1024;
        while (cap < b->n + more)
            cap *= 2;
        float *v = realloc(b->v, cap * sizeof *v);
        if (!v) {
            fprintf(stderr, "fluid: out of memory in the renderer\n");
            return NULL;
        }
        b->v = v;
        b->cap = cap;
    }
    float *p = b->v + b->n;
    b->n += more;
    return p;
}

void render_begin(struct render *r, const double background[3])
{
    memcpy(r->bg, background, sizeof r->bg);
    r->spheres.n = r->tri_opaque.n = r->tri_clear.n = r->lines.n = r->fluid.n = 0;
    r->next_group = 0;
    r->has_image = 0;
}

int render_draw_fluid(struct render *r, const float *xyz, double radius, const float *colors,
                      size_t n)
{
    float *p = fbuf_grow(&r->fluid, 7 * n);
    if (!p)
        return -1;
    for (size_t i = 0; i < n; i++, p += 7) {
        memcpy(p, xyz + 3 * i, 3 * sizeof *p);
        p[3] = (float)radius;
        for (int c = 0; c < 3; c++)
            p[4 + c] = colors ? colors[3 * i + c] : 1.0f;
    }
    r->fluid_tinted = colors != NULL;
    return 0;
}

int render_draw_image(struct render *r, const uint8_t *bgra)
{
    if (!r->image && !(r->image = fluid_alloc((size_t)r->w * (size_t)r->h, 4, "frame image")))
        return -1;
    memcpy(r->image, bgra, (size_t)r->w * (size_t)r->h * 4);
    r->has_image = 1;
    return 0;
}

/* Straight-alpha "over" onto the resolved frame. */
static void composite_image(struct render *r)
{
    const size_t n = (size_t)r->w * (size_t)r->h;
    const uint8_t *src = r->image;
    uint8_t *dst = r->pixels;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++) {
        unsigned a = src[4 * i + 3];
        if (!a)
            continue;
        for (int c = 0; c < 3; c++)
            dst[4 * i + c] =
                (uint8_t)((src[4 * i + c] * a + dst[4 * i + c] * (255u - a) + 127u) / 255u);
    }
}

int render_draw_spheres(struct render *r, const float *xyz, const float *radii, double radius,
                        const float *colors, const double rgb[3], size_t n)
{
    float *p = fbuf_grow(&r->spheres, 7 * n);
    if (!p)
        return -1;
    for (size_t i = 0; i < n; i++, p += 7) {
        p[0] = xyz[3 * i];
        p[1] = xyz[3 * i + 1];
        p[2] = xyz[3 * i + 2];
        p[3] = radii ? radii[i] : (float)radius;
        for (int c = 0; c < 3; c++)
            p[4 + c] = colors ? colors[3 * i + c] : (float)rgb[c];
    }
    return 0;
}

int render_draw_lines(struct render *r, const float *xyz, size_t n, const double rgba[4])
{
    float *p = fbuf_grow(&r->lines, 14 * n);
    if (!p)
        return -1;
    for (size_t i = 0; i < 2 * n; i++, p += 7) {
        memcpy(p, xyz + 3 * i, 3 * sizeof *p);
        for (int c = 0; c < 4; c++)
            p[3 + c] = (float)rgba[c];
    }
    return 0;
}

static int draw_triangles_grouped(struct render *r, const float *xyz, size_t n,
                                  const double rgba[4], int per_group);

int render_draw_triangles(struct render *r, const float *xyz, size_t n, const double rgba[4])
{
    return draw_triangles_grouped(r, xyz, n, rgba, 1);
}

/* Translucent triangles are sorted by face: `per_group` consecutive
 * triangles (2 for a quad) share one sort key, so a face never interleaves
 * with the faces behind it. */
static int draw_triangles_grouped(struct render *r, const float *xyz, size_t n,
                                  const double rgba[4], int per_group)
{
    struct fbuf *b = rgba[3] < 1 ? &r->tri_clear : &r->tri_opaque;
    if (b == &r->tri_clear) {
        size_t have = r->tri_clear.n / 30;
        if (have + n > r->group_cap) {
            size_t cap = r->group_cap ? r->group_cap : 256;
            while (cap < have + n)
                cap *= 2;
            int *g = realloc(r->tri_group, cap * sizeof *g);
            if (!g)
                return -1;
            r->tri_group = g;
            r->group_cap = cap;
        }
        for (size_t t = 0; t < n; t++)
            r->tri_group[have + t] = r->next_group + (int)(t / (size_t)per_group);
        r->next_group += (int)((n + (size_t)per_group - 1) / (size_t)per_group);
    }
    float *p = fbuf_grow(b, 30 * n);
    if (!p)
        return -1;
    for (size_t t = 0; t < n; t++) {
        const float *a = xyz + 9 * t, *bb = a + 3, *c = a + 6;
        double e1[3] = {bb[0] - a[0], bb[1] - a[1], bb[2] - a[2]};
        double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]}, nn[3];
        cross3(e1, e2, nn);
        normalize3(nn);
        for (int v = 0; v < 3; v++, p += 10) {
            memcpy(p, a + 3 * v, 3 * sizeof *p);
            for (int k = 0; k < 3; k++)
                p[3 + k] = (float)nn[k];
            for (int k = 0; k < 4; k++)
                p[6 + k] = (float)rgba[k];
        }
    }
    return 0;
}

int render_draw_quad(struct render *r, const double c[4][3], const double rgba[4])
{
    float t[18];
    static const int idx[6] = {0, 1, 2, 0, 2, 3};
    for (int i = 0; i < 6; i++)
        for (int k = 0; k < 3; k++)
            t[3 * i + k] = (float)c[idx[i]][k];
    return draw_triangles_grouped(r, t, 2, rgba, 2);
}

int render_draw_box(struct render *r, const double lo[3], const double hi[3], const double fill[4],
                    const double edge[4], int open_top)
{
    double v[8][3];
    for (int i = 0; i < 8; i++) {
        v[i][0] = (i & 1) ? hi[0] : lo[0];
        v[i][1] = (i & 2) ? hi[1] : lo[1];
        v[i][2] = (i & 4) ? hi[2] : lo[2];
    }
    static const int faces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                                    {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
    if (fill[3] > 0)
        for (int f = 0; f < 6; f++) {
            if (open_top && f == 3)
                continue;
            double q[4][3];
            for (int k = 0; k < 4; k++)
                memcpy(q[k], v[faces[f][k]], sizeof q[k]);
            if (render_draw_quad(r, q, fill))
                return -1;
        }
    if (edge[3] > 0) {
        static const int edges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                         {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
        float seg[72];
        for (int e = 0; e < 12; e++)
            for (int k = 0; k < 3; k++) {
                seg[6 * e + k] = (float)v[edges[e][0]][k];
                seg[6 * e + 3 + k] = (float)v[edges[e][1]][k];
            }
        if (render_draw_lines(r, seg, 12, edge))
            return -1;
    }
    return 0;
}

/* Sort translucent triangles back to front by centroid view depth. */
struct tri_key {
    float depth;
    size_t index;
};

static int cmp_key(const void *a, const void *b)
{
    const struct tri_key *ka = a, *kb = b;
    if (ka->depth != kb->depth)
        return (ka->depth > kb->depth) - (ka->depth < kb->depth);
    return (ka->index > kb->index) - (ka->index < kb->index);
}

static int sort_clear(struct render *r)
{
    size_t n = r->tri_clear.n / 30;
    if (n < 2)
        return 0;
    struct tri_key *k = fluid_alloc(n, sizeof *k, "triangle sort");
    float *tmp = fluid_alloc(r->tri_clear.n, sizeof *tmp, "triangle sort");
    if (!k || !tmp) {
        free(k);
        free(tmp);
        return -1;
    }
    for (size_t t = 0; t < n;) {
        size_t e = t;
        double c[4] = {0, 0, 0, 1}, vc[4];
        while (e < n && r->tri_group[e] == r->tri_group[t]) {
            const float *p = r->tri_clear.v + 30 * e;
            for (int d = 0; d < 3; d++)
                c[d] += (p[d] + p[10 + d] + p[20 + d]) / 3.0;
            e++;
        }
        for (int d = 0; d < 3; d++)
            c[d] /= (double)(e - t);
        xform(r->view, c, vc);
        for (size_t j = t; j < e; j++) {
            /* more negative = farther: draw first; ties keep face order */
            k[j].depth = (float)vc[2];
            k[j].index = j;
        }
        t = e;
    }
    qsort(k, n, sizeof *k, cmp_key);
    for (size_t t = 0; t < n; t++)
        memcpy(tmp + 30 * t, r->tri_clear.v + 30 * k[t].index, 30 * sizeof *tmp);
    memcpy(r->tri_clear.v, tmp, r->tri_clear.n * sizeof *tmp);
    free(k);
    free(tmp);
    return 0;
}

static void set_common_uniforms(struct render *r, GLuint prog)
{
    glUseProgram(prog);
    glUniformMatrix4fv(glGetUniformLocation(prog, "view"), 1, GL_FALSE, r->view);
    glUniformMatrix4fv(glGetUniformLocation(prog, "proj"), 1, GL_FALSE, r->proj);
    GLint lo = glGetUniformLocation(prog, "ortho");
    if (lo >= 0)
        glUniform1i(lo, r->cam.ortho);
}

static void draw_tris(struct render *r, const struct fbuf *b)
{
    if (!b->n)
        return;
    set_common_uniforms(r, r->prog_tri);
    glBindBuffer(GL_ARRAY_BUFFER, r->vbo_tri);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(b->n * sizeof(float)), b->v, GL_STREAM_DRAW);
    glEnableVertexAttribArray(0);
    glEnableVertexAttribArray(1);
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 40, (void *)0);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 40, (void *)12);
    glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, 40, (void *)24);
    glVertexAttribDivisor(1, 0);
    glVertexAttribDivisor(2, 0);
    glDrawArrays(GL_TRIANGLES, 0, (GLsizei)(b->n / 10));
    glDisableVertexAttribArray(1);
}

/* Sphere impostors, one instance per sphere (x y z r, colour). */
static void draw_impostors(struct render *r, GLuint prog, const struct fbuf *b)
{
    set_common_uniforms(r, prog);
    glBindBuffer(GL_ARRAY_BUFFER, r->vbo_quad);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 8, (void *)0);
    glVertexAttribDivisor(0, 0);
    glBindBuffer(GL_ARRAY_BUFFER, r->vbo_inst);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(b->n * sizeof(float)), b->v, GL_STREAM_DRAW);
    glEnableVertexAttribArray(1);
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 28, (void *)0);
    glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, 28, (void *)16);
    glVertexAttribDivisor(1, 1);
    glVertexAttribDivisor(2, 1);
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, (GLsizei)(b->n / 7));
    glVertexAttribDivisor(1, 0);
    glVertexAttribDivisor(2, 0);
    glDisableVertexAttribArray(1);
    glDisableVertexAttribArray(2);
}

/* The fluid's spheres as point sprites (one vertex each), on a frame of
 * w x h pixels. */
static void draw_fluid_points(struct render *r, GLuint prog, int w, int h)
{
    set_common_uniforms(r, prog);
    glUniform1i(glGetUniformLocation(prog, "back"), prog == r->prog_fthick);
    const double *v = r->cam.view;
    double sy = v[2] > v[0] && v[3] > v[1] ? v[3] - v[1] : 1;
    float px_per_m = r->cam.ortho ? (float)(0.5 * h * r->proj[5])
                                  : (float)(0.5 * h / tan(0.5 * r->cam.fov_deg * M_PI / 180) * sy);
    glUniform1f(glGetUniformLocation(prog, "px_per_m"), px_per_m);
    glUniform2f(glGetUniformLocation(prog, "size"), (float)w, (float)h);
    glEnable(GL_PROGRAM_POINT_SIZE);
    glBindBuffer(GL_ARRAY_BUFFER, r->vbo_inst);
    glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(r->fluid.n * sizeof(float)), r->fluid.v,
                 GL_STREAM_DRAW);
    glDisableVertexAttribArray(0);
    glEnableVertexAttribArray(1);
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 28, (void *)0);
    glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, 28, (void *)16);
    glVertexAttribDivisor(1, 0);
    glVertexAttribDivisor(2, 0);
    glDrawArrays(GL_POINTS, 0, (GLsizei)(r->fluid.n / 7));
    glDisableVertexAttribArray(1);
    glDisableVertexAttribArray(2);
    glDisable(GL_PROGRAM_POINT_SIZE);
}

static GLuint make_target(GLenum internal, GLenum format, GLenum type, int w, int h, GLuint *fbo)
{
    GLuint tex;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexImage2D(GL_TEXTURE_2D, 0, (GLint)internal, w, h, 0, format, type, NULL);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    if (fbo) {
        glGenFramebuffers(1, fbo);
        glBindFramebuffer(GL_FRAMEBUFFER, *fbo);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex, 0);
    }
    return tex;
}

/* The programs and buffers of the screen-space fluid, made on first use. */
static int fluid_setup(struct render *r)
{
    if (r->fluid_ready)
        return r->fluid_ready > 0 ? 0 : -1;
    char err[512];
    r->prog_fdepth = link_program(fluid_vs, fdepth_fs, err, sizeof err);
    r->prog_fthick = r->prog_fdepth ? link_program(fluid_vs, fthick_fs, err, sizeof err) : 0;
    r->prog_blur = r->prog_fthick ? link_program(screen_vs, blur_fs, err, sizeof err) : 0;
    r->prog_comp = r->prog_blur ? link_program(screen_vs, comp_fs, err, sizeof err) : 0;
    if (!r->prog_comp) {
        fprintf(stderr, "fluid: %s\n", err);
        r->fluid_ready = -1;
        return -1;
    }
    int w = r->w, h = r->h;
    r->tex_fd = make_target(GL_RGBA32F, GL_RGBA, GL_FLOAT, w, h, &r->fbo_fd);
    glGenRenderbuffers(1, &r->depth_fd);
    glBindRenderbuffer(GL_RENDERBUFFER, r->depth_fd);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, r->depth_fd);
    int ok = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    /* the back surface is smooth: half the resolution, with its own depth */
    r->tex_th = make_target(GL_R32F, GL_RED, GL_FLOAT, (w + 1) / 2, (h + 1) / 2, &r->fbo_th);
    glGenRenderbuffers(1, &r->depth_th);
    glBindRenderbuffer(GL_RENDERBUFFER, r->depth_th);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, (w + 1) / 2, (h + 1) / 2);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, r->depth_th);
    ok &= glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    r->tex_b1 = make_target(GL_R32F, GL_RED, GL_FLOAT, w, h, &r->fbo_b1);
    ok &= glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    r->tex_b2 = make_target(GL_R32F, GL_RED, GL_FLOAT, w, h, &r->fbo_b2);
    ok &= glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    r->tex_scene = make_target(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, w, h, NULL);
    if (!ok) {
        fprintf(stderr, "fluid: the screen-space fluid's framebuffers are incomplete\n");
        r->fluid_ready = -1;
        return -1;
    }
    r->fluid_ready = 1;
    return 0;
}

static void screen_quad(struct render *r)
{
    glBindBuffer(GL_ARRAY_BUFFER, r->vbo_quad);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 8, (void *)0);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
}

/* After the scene is resolved into the default framebuffer: the fluid's
 * passes, composited over it. */
static int fluid_passes(struct render *r)
{
    if (fluid_setup(r))
        return -1;
    int w = r->w, h = r->h;

    /* the scene's colour (refraction) and depth (occlusion by solids) */
    glBindFramebuffer(GL_READ_FRAMEBUFFER, r->fb_out);
    glBindTexture(GL_TEXTURE_2D, r->tex_scene);
    glCopyTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, 0, 0, w, h);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, r->fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, r->fbo_fd);
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_DEPTH_BUFFER_BIT, GL_NEAREST);
    /* 1. depth of the nearest sphere surface (view z; 0 = no fluid) */
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_fd);
    glViewport(0, 0, w, h);
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    draw_fluid_points(r, r->prog_fdepth, w, h);
    /* 2. the back surface: the farthest sphere, for the thickness */
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo_th);
    glViewport(0, 0, (w + 1) / 2, (h + 1) / 2);
    glClearDepth(0.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glClearDepth(1.0);
    glDepthFunc(GL_GREATER);
    draw_fluid_points(r, r->prog_fthick, (w + 1) / 2, (h + 1) / 2);
    glDepthFunc(GL_LESS);
    glViewport(0, 0, w, h);
    glDisable(GL_DEPTH_TEST); /* the screen passes: no depth (the default buffer's is stale) */
    /* 3. the depth smoothed: horizontal into b1, vertical into b2 */
    double radius = r->fluid.n ? r->fluid.v[3] : 0.01;
    float px_per_m = 0.5f * (float)h * r->proj[5];
    glUseProgram(r->prog_blur);
    glUniform1f(glGetUniformLocation(r->prog_blur, "px_per_m"), px_per_m);
    glUniform1f(glGetUniformLocation(r->prog_blur, "world_r"), (float)(2.0 * radius));
    glUniform1f(glGetUniformLocation(r->prog_blur, "sigma_z"), (float)(3.0 * radius));
    glUniform1i(glGetUniformLocation(r->prog_blur, "ortho"), r->cam.ortho);
    glUniform1i(glGetUniformLocation(r->prog_blur, "src"), 0);
    glActiveTexture(GL_TEXTURE0);
    for (int pass = 0; pass < 2; pass++) {
        glBindFramebuffer(GL_FRAMEBUFFER, pass ? r->fbo_b2 : r->fbo_b1);
        glBindTexture(GL_TEXTURE_2D, pass ? r->tex_b1 : r->tex_fd);
        glUniform2i(glGetUniformLocation(r->prog_blur, "dir"), pass ? 0 : 1, pass ? 1 : 0);
        screen_quad(r);
    }
    /* 4. shading, over the scene */
    glBindFramebuffer(GL_FRAMEBUFFER, r->fb_out);
    glUseProgram(r->prog_comp);
    glUniformMatrix4fv(glGetUniformLocation(r->prog_comp, "proj"), 1, GL_FALSE, r->proj);
    glUniform1i(glGetUniformLocation(r->prog_comp, "ortho"), r->cam.ortho);
    glUniform1f(glGetUniformLocation(r->prog_comp, "radius"), (float)radius);
    glUniform1i(glGetUniformLocation(r->prog_comp, "tinted"), r->fluid_tinted);
    glUniform1f(glGetUniformLocation(r->prog_comp, "refract_px"), 0.012f * (float)h);
    glUniform1i(glGetUniformLocation(r->prog_comp, "depth"), 0);
    glUniform1i(glGetUniformLocation(r->prog_comp, "thick"), 1);
    glUniform1i(glGetUniformLocation(r->prog_comp, "scene"), 2);
    glUniform1i(glGetUniformLocation(r->prog_comp, "front"), 3);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, r->tex_b2);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, r->tex_th);
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_2D, r->tex_scene);
    glActiveTexture(GL_TEXTURE3);
    glBindTexture(GL_TEXTURE_2D, r->tex_fd);
    screen_quad(r);
    glActiveTexture(GL_TEXTURE0);
    glEnable(GL_DEPTH_TEST);
    return 0;
}

int render_finish(struct render *r)
{
    double t0 = util_now();
    if (sort_clear(r))
        return -1;
    glBindFramebuffer(GL_FRAMEBUFFER, r->fbo);
    glViewport(0, 0, r->w, r->h);
    glClearColor((float)r->bg[0], (float)r->bg[1], (float)r->bg[2], 1);
    glClearDepth(1.0);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glBindVertexArray(r->vao);

    draw_tris(r, &r->tri_opaque);
    if (r->lines.n) {
        set_common_uniforms(r, r->prog_line);
        glBindBuffer(GL_ARRAY_BUFFER, r->vbo_line);
        glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(r->lines.n * sizeof(float)), r->lines.v,
                     GL_STREAM_DRAW);
        glEnableVertexAttribArray(0);
        glEnableVertexAttribArray(2);
        glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 28, (void *)0);
        glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, 28, (void *)12);
        glVertexAttribDivisor(2, 0);
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        glDrawArrays(GL_LINES, 0, (GLsizei)(r->lines.n / 7));
        glDisable(GL_BLEND);
    }
    if (r->spheres.n)
        draw_impostors(r, r->prog_sphere, &r->spheres);
    if (r->tri_clear.n) {
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        glDepthMask(GL_FALSE);
        draw_tris(r, &r->tri_clear);
        glDepthMask(GL_TRUE);
        glDisable(GL_BLEND);
    }
    glFinish();
    double t1 = util_now();
    /* Resolve the samples into the output (OSMesa's buffer is our memory). */
    glBindFramebuffer(GL_READ_FRAMEBUFFER, r->fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, r->fb_out);
    glBlitFramebuffer(0, 0, r->w, r->h, 0, 0, r->w, r->h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    if (r->fluid.n && fluid_passes(r))
        return -1;
    glFinish();
    if (r->egl) {
        /* GL's rows run bottom-up: read, then flip into the top-down frame */
        glBindFramebuffer(GL_READ_FRAMEBUFFER, r->fb_out);
        glPixelStorei(GL_PACK_ALIGNMENT, 4);
        glReadPixels(0, 0, r->w, r->h, GL_BGRA, GL_UNSIGNED_BYTE, r->flip);
        size_t row = (size_t)r->w * 4;
        for (int y = 0; y < r->h; y++)
            memcpy(r->pixels + (size_t)y * row, r->flip + (size_t)(r->h - 1 - y) * row, row);
    }
    if (r->has_image)
        composite_image(r);
    r->draw_ms = 1e3 * (t1 - t0);
    r->readback_ms = 1e3 * (util_now() - t1);
    GLenum e = glGetError();
    if (e != GL_NO_ERROR) {
        fprintf(stderr, "fluid: OpenGL error 0x%x while rendering\n", e);
        return -1;
    }
    return 0;
}

uint8_t *render_pixels(struct render *r, int *w, int *h, int *stride)
{
    *w = r->w;
    *h = r->h;
    *stride = 4 * r->w;
    return r->pixels;
}

const char *render_backend(const struct render *r)
{
    return r->backend;
}

void render_last_timings(const struct render *r, double *draw_ms, double *readback_ms)
{
    *draw_ms = r->draw_ms;
    *readback_ms = r->readback_ms;
}
