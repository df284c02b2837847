/*
 * test_render.c - renderer, PNG, video and HUD.
 *
 * Mesa versions differ in their exact bytes, so the checks are geometric and
 * colorimetric with tolerances: a sphere's pixels sit where the camera
 * projection puts them (centre within 1 px, radius within 2 px: MSAA edges
 * and the discrete pixel count blur the silhouette by about a pixel), depth
 * order holds, the background stays background (within 2/255).
 */
#include "helpers.h"
#include <dirent.h>

#include <math.h>

#include "fluid/image.h"
#include "fluid/overlay.h"
#include "fluid/render.h"
#include "fluid/runner.h"
#include "fluid/scene.h"
#include "fluid/sph.h"
#include "fluid/sph_film.h"
#include "fluid/sph_scene.h"
#include "fluid/video.h"

#define W 320
#define H 240

static const double bg[3] = {0.9, 0.92, 0.95};

struct blob {
    double cx, cy, radius;
    long count;
};

/* Pixels that differ from the background by more than 24/255 in any channel. */
static struct blob find_blob(const uint8_t *px, int stride)
{
    struct blob b = {0, 0, 0, 0};
    uint8_t bgb[3] = {(uint8_t)lround(bg[2] * 255), (uint8_t)lround(bg[1] * 255),
                      (uint8_t)lround(bg[0] * 255)};
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            const uint8_t *p = px + (size_t)y * stride + 4 * x;
            int d = 0;
            for (int c = 0; c < 3; c++)
                d = d > abs(p[c] - bgb[c]) ? d : abs(p[c] - bgb[c]);
            if (d > 24) {
                b.cx += x + 0.5;
                b.cy += y + 0.5;
                b.count++;
            }
        }
    if (b.count) {
        b.cx /= b.count;
        b.cy /= b.count;
        b.radius = sqrt(b.count / M_PI);
    }
    return b;
}

static struct render *make(void)
{
    char err[256];
    struct render *r = render_create(W, H, 4, err, sizeof err);
    if (!r) {
        print_error("%s\n", err);
        fail();
    }
    return r;
}

static struct render_camera persp(void)
{
    struct render_camera c = {0};
    c.eye[2] = 5;
    c.up[1] = 1;
    c.fov_deg = 40;
    c.znear = 0.1;
    c.zfar = 50;
    return c;
}

static void test_sphere_lands_where_projected(void **state)
{
    (void)state;
    struct render *r = make();
    struct render_camera cam = persp();
    render_set_camera(r, &cam);
    render_begin(r, bg);
    float pos[3] = {0.5f, 0.3f, 0.0f};
    const double red[3] = {0.9, 0.2, 0.1};
    assert_int_equal(render_draw_spheres(r, pos, NULL, 0.4, NULL, red, 1), 0);
    assert_int_equal(render_finish(r), 0);
    int w, h, stride;
    uint8_t *px = render_pixels(r, &w, &h, &stride);
    assert_int_equal(w, W);
    struct blob b = find_blob(px, stride);
    double p[3] = {0.5, 0.3, 0}, ex, ey;
    double depth = render_project(r, p, &ex, &ey);
    /* silhouette: angular radius asin(r/d), focal length (H/2)/tan(fov/2) */
    double d = sqrt(0.25 + 0.09 + 25);
    double f = 0.5 * H / tan(20 * M_PI / 180);
    double er = f * tan(asin(0.4 / d));
    print_message("    centre (%.2f, %.2f) expected (%.2f, %.2f); radius %.2f expected %.2f px\n",
                  b.cx, b.cy, ex, ey, b.radius, er);
    assert_double_equal(depth, 5, 1e-6);
    assert_double_equal(b.cx, ex, 1.0);
    assert_double_equal(b.cy, ey, 1.0);
    assert_double_equal(b.radius, er, 2.0);
    /* lit centre: brighter than the ambient term alone (0.28 of the colour) */
    const uint8_t *c = px + (size_t)lround(ey) * stride + 4 * lround(ex);
    assert_true(c[2] > 0.5 * 0.9 * 255); /* red channel (BGRA) */
    assert_true(c[2] > c[1] + 60);
    /* background corner */
    assert_true(abs(px[0] - (int)lround(bg[2] * 255)) <= 2);
    assert_true(abs(px[1] - (int)lround(bg[1] * 255)) <= 2);
    assert_true(abs(px[2] - (int)lround(bg[0] * 255)) <= 2);
    render_destroy(r);
}

static void test_depth_order(void **state)
{
    (void)state;
    struct render *r = make();
    struct render_camera cam = persp();
    render_set_camera(r, &cam);
    for (int order = 0; order < 2; order++) {
        render_begin(r, bg);
        float nearp[3] = {0, 0, 1}, farp[3] = {0.1f, 0, -1};
        const double red[3] = {1, 0, 0}, green[3] = {0, 1, 0};
        if (order == 0) {
            render_draw_spheres(r, nearp, NULL, 0.3, NULL, red, 1);
            render_draw_spheres(r, farp, NULL, 0.8, NULL, green, 1);
        } else {
            render_draw_spheres(r, farp, NULL, 0.8, NULL, green, 1);
            render_draw_spheres(r, nearp, NULL, 0.3, NULL, red, 1);
        }
        assert_int_equal(render_finish(r), 0);
        int w, h, stride;
        uint8_t *px = render_pixels(r, &w, &h, &stride);
        const uint8_t *c = px + (size_t)(H / 2) * stride + 4 * (W / 2);
        assert_true(c[2] > 100 && c[1] < 40); /* red wins, whatever the draw order */
    }
    render_destroy(r);
}

/* Drawing nothing is not a failure: a first frame with no spheres, lines,
 * quads or fluid (a tower whose orifice is at the ground has no jet to
 * draw: such a tower's film used to stop at frame 0, "rendering frame 0
 * failed") draws the background. */
static void test_nothing_to_draw(void **state)
{
    (void)state;
    struct render *r = make();
    struct render_camera cam = persp();
    render_set_camera(r, &cam);
    render_begin(r, bg);
    const double blue[3] = {0, 0, 1}, rgba[4] = {0, 0, 0, 1};
    assert_int_equal(render_draw_spheres(r, NULL, NULL, 0.1, NULL, blue, 0), 0);
    assert_int_equal(render_draw_lines(r, NULL, 0, rgba), 0);
    assert_int_equal(render_finish(r), 0);
    int w, h, stride;
    uint8_t *px = render_pixels(r, &w, &h, &stride);
    assert_int_equal(find_blob(px, stride).count, 0);
    render_destroy(r);
}

static void test_cameras_map_known_points(void **state)
{
    (void)state;
    struct render *r = make();
    struct render_camera cam = persp();
    render_set_camera(r, &cam);
    double px, py;
    double o[3] = {0, 0, 0};
    render_project(r, o, &px, &py);
    assert_double_equal(px, W / 2.0, 1e-6);
    assert_double_equal(py, H / 2.0, 1e-6);
    double top[3] = {0, 5 * tan(20 * M_PI / 180), 0}; /* top edge of the view at depth 5 */
    render_project(r, top, &px, &py);
    assert_double_equal(py, 0, 1e-4);
    /* orthographic: half height 2 m over H/2 px */
    struct render_camera oc = {0};
    oc.ortho = 1;
    oc.eye[2] = 10;
    oc.up[1] = 1;
    oc.half_height = 2;
    oc.znear = 0.1;
    oc.zfar = 20;
    render_set_camera(r, &oc);
    double q[3] = {1, 0.5, -3};
    render_project(r, q, &px, &py);
    double s = H / 4.0;
    assert_double_equal(px, W / 2.0 + 1 * s, 1e-4);
    assert_double_equal(py, H / 2.0 - 0.5 * s, 1e-4);
    assert_double_equal(render_pixels_per_metre(r, 7), s, 1e-9);
    /* and a sphere (a disc in 2D views) lands there with radius r * s */
    render_begin(r, bg);
    float pos[3] = {1, 0.5f, -3};
    const double blue[3] = {0.1, 0.3, 0.9};
    render_draw_spheres(r, pos, NULL, 0.25, NULL, blue, 1);
    assert_int_equal(render_finish(r), 0);
    int w, h, stride;
    uint8_t *pix = render_pixels(r, &w, &h, &stride);
    struct blob b = find_blob(pix, stride);
    print_message("    ortho disc centre (%.2f, %.2f) radius %.2f, expected (%.2f, %.2f) %.2f\n",
                  b.cx, b.cy, b.radius, px, py, 0.25 * s);
    assert_double_equal(b.cx, px, 1.0);
    assert_double_equal(b.cy, py, 1.0);
    assert_double_equal(b.radius, 0.25 * s, 2.0);
    render_destroy(r);
}

static void test_large_sprite(void **state)
{
    (void)state;
    /* A sphere much larger than llvmpipe's 255 px point limit still renders
     * whole (impostors are quads). */
    char err[256];
    struct render *r = render_create(800, 800, 1, err, sizeof err);
    assert_non_null(r);
    struct render_camera cam = persp();
    render_set_camera(r, &cam);
    render_begin(r, bg);
    float pos[3] = {0, 0, 0};
    const double red[3] = {0.9, 0.1, 0.1};
    render_draw_spheres(r, pos, NULL, 1.5, NULL, red, 1);
    assert_int_equal(render_finish(r), 0);
    int w, h, stride;
    uint8_t *px = render_pixels(r, &w, &h, &stride);
    long n = 0; /* pixels away from the background, shaded or lit */
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            n += abs(px[(size_t)y * stride + 4 * x] - (int)lround(bg[2] * 255)) > 24;
    double f = 400 / tan(20 * M_PI / 180), er = f * tan(asin(1.5 / 5));
    print_message("    large sphere radius %.1f px, expected %.1f\n", sqrt(n / M_PI), er);
    assert_true(er > 300);
    assert_double_equal(sqrt(n / M_PI), er, 3.0);
    render_destroy(r);
}

static void test_png_round_trip(void **state)
{
    (void)state;
    enum { PW = 37, PH = 23 };
    uint8_t bgra[PW * PH * 4];
    for (int i = 0; i < PW * PH * 4; i++)
        bgra[i] = (uint8_t)(i * 131 + 7);
    char dir[128], path[256];
    temp_dir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/f.png", dir);
    assert_int_equal(image_write_png(path, bgra, PW, PH, PW * 4), 0);
    uint8_t *rgba;
    int w, h;
    assert_int_equal(image_read_png(path, &rgba, &w, &h), 0);
    assert_int_equal(w, PW);
    assert_int_equal(h, PH);
    for (int i = 0; i < PW * PH; i++) {
        assert_int_equal(rgba[4 * i + 0], bgra[4 * i + 2]);
        assert_int_equal(rgba[4 * i + 1], bgra[4 * i + 1]);
        assert_int_equal(rgba[4 * i + 2], bgra[4 * i + 0]);
        assert_int_equal(rgba[4 * i + 3], 255);
    }
    free(rgba);
    remove(path);
    rmdir(dir);
}

static void test_video_clip(void **state)
{
    (void)state;
    if (!video_have_ffmpeg()) {
        print_message("    SKIPPED: ffmpeg is not installed (apt-get install ffmpeg)\n");
        skip();
    }
    char dir[128], frames[200], path[300], mp4[300], logp[300];
    temp_dir(dir, sizeof dir);
    snprintf(frames, sizeof frames, "%s/frames", dir);
    mkdir(frames, 0777);
    enum { VW = 160, VH = 90 };
    static uint8_t px[VW * VH * 4];
    for (int k = 0; k < 10; k++) {
        for (int i = 0; i < VW * VH; i++) {
            px[4 * i] = (uint8_t)(k * 25);
            px[4 * i + 1] = (uint8_t)(i % VW);
            px[4 * i + 2] = 90;
        }
        snprintf(path, sizeof path, "%s/frame_%05d.png", frames, k);
        assert_int_equal(image_write_png(path, px, VW, VH, VW * 4), 0);
    }
    snprintf(mp4, sizeof mp4, "%s/clip.mp4", dir);
    snprintf(logp, sizeof logp, "%s/ffmpeg.log", dir);
    assert_int_equal(video_encode(frames, 10, 10, mp4, logp), VIDEO_OK);
    assert_false(path_exists(logp)); /* removed on success */
    char codec[32], pix[32];
    int n, w, h;
    assert_int_equal(video_probe(mp4, codec, sizeof codec, pix, sizeof pix, &n, &w, &h), 0);
    assert_string_equal(codec, "h264");
    assert_string_equal(pix, "yuv420p");
    assert_int_equal(n, 10);
    assert_int_equal(w, VW);
    assert_int_equal(h, VH);
    /* a failing encode keeps its log and leaves no mp4 */
    char bad[300];
    snprintf(bad, sizeof bad, "%s/none", dir);
    snprintf(mp4, sizeof mp4, "%s/bad.mp4", dir);
    assert_int_equal(video_encode(bad, 10, 10, mp4, logp), VIDEO_FAILED);
    assert_false(path_exists(mp4));
    assert_true(path_exists(logp));
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

static void test_hud_text(void **state)
{
    (void)state;
    enum { HW = 640, HH = 360 };
    static uint8_t px[HW * HH * 4], before[HW * HH * 4];
    for (int i = 0; i < HW * HH; i++) {
        px[4 * i] = 200;
        px[4 * i + 1] = 210;
        px[4 * i + 2] = 220;
        px[4 * i + 3] = 255;
    }
    memcpy(before, px, sizeof px);
    struct frame_hud hud;
    overlay_clear(&hud);
    snprintf(hud.title, sizeof hud.title, "Title");
    overlay_line(&hud, "h = %.3f m", 1.234);
    assert_int_equal(overlay_draw(px, HW, HH, HW * 4, &hud), 0);
    /* the read-out panel is at the top left: pixels changed there ... */
    long inside = 0, outside = 0;
    for (int y = 0; y < HH; y++)
        for (int x = 0; x < HW; x++) {
            int changed = memcmp(px + 4 * (y * HW + x), before + 4 * (y * HW + x), 3) != 0;
            if (x < HW / 3 && y < HH / 4)
                inside += changed;
            else
                outside += changed;
        }
    print_message("    HUD changed %ld pixels inside its box, %ld outside\n", inside, outside);
    assert_true(inside > 2000);
    assert_int_equal(outside, 0);
    /* text is drawn over the panel: light glyph pixels exist in the box */
    long light = 0;
    for (int y = 0; y < HH / 4; y++)
        for (int x = 0; x < HW / 3; x++)
            light += px[4 * (y * HW + x) + 1] > 220;
    assert_true(light > 50);
}

static void test_colormap(void **state)
{
    (void)state;
    float a[3], b[3], c[3];
    render_colormap(RENDER_CMAP_VIRIDIS, 0, a);
    render_colormap(RENDER_CMAP_VIRIDIS, 1, b);
    render_colormap(RENDER_CMAP_VIRIDIS, NAN, c);
    assert_double_equal(a[0], 0.267, 1e-3);
    assert_double_equal(b[1], 0.906, 1e-3);
    assert_double_equal(c[0], a[0], 0); /* NaN maps to the start, never garbage */
    /* viridis luminance increases monotonically */
    double last = -1;
    for (int i = 0; i <= 20; i++) {
        render_colormap(RENDER_CMAP_VIRIDIS, i / 20.0, a);
        double l = 0.2126 * a[0] + 0.7152 * a[1] + 0.0722 * a[2];
        assert_true(l > last);
        last = l;
    }
}

/* The layout: for every shipped scene, the scene's bounds as the film frames
 * them (hud->scene_box) meet none of the read-out boxes (panel, inset,
 * colour bar), on the first frame and after the read-out has changed. */
static int overlaps(const double a[4], const double b[4])
{
    return a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
}

static void check_layout(const char *path)
{
    struct scene *sc = calloc(1, sizeof *sc);
    struct scene_error e;
    const char *sets[] = {"render.msaa=1"};
    assert_int_equal(scene_load(sc, path, sets, 1, &e), 0);
    const struct sim_ops *ops = sc->scene.kind == SCENE_TOWER ? &tower_scene_ops : &sph_scene_ops;
    struct run_options o = {0};
    o.quiet = 1;
    char err[512];
    void *sim = ops->create(sc, &o, err, sizeof err);
    assert_non_null(sim);
    struct render *r = render_create(sc->render.width, sc->render.height, 1, err, sizeof err);
    assert_non_null(r);
    struct frame_hud *hud = calloc(1, sizeof *hud);
    int nf = ops->nframes(sim);
    int frames[2] = {0, nf / 2};
    for (int f = 0; f < 2; f++) {
        if (f == 1 && sc->scene.kind == SCENE_SPH)
            break; /* the SPH read-out's shape is that of frame 0 (advancing costs seconds) */
        assert_int_equal(ops->advance(sim, ops->frame_time(sim, frames[f]), err, sizeof err), 0);
        overlay_clear(hud);
        assert_int_equal(ops->draw(sim, r, hud), 0);
        assert_true(hud->has_scene);
        double box[4][4];
        int nb = overlay_boxes(hud, sc->render.width, sc->render.height, box, 4);
        assert_true(nb >= 1); /* the read-out panel at least */
        for (int b = 0; b < nb; b++) {
            if (overlaps(hud->scene_box, box[b]))
                print_error("%s: the scene [%.0f %.0f %.0f %.0f] px meets read-out box %d "
                            "[%.0f %.0f %.0f %.0f]\n",
                            path, hud->scene_box[0], hud->scene_box[1], hud->scene_box[2],
                            hud->scene_box[3], b, box[b][0], box[b][1], box[b][2], box[b][3]);
            assert_false(overlaps(hud->scene_box, box[b]));
        }
        /* and the scene still fills a fair part of the frame */
        double sw = hud->scene_box[2] - hud->scene_box[0], sh = hud->scene_box[3] - hud->scene_box[1];
        assert_true(sw > 0.3 * sc->render.width || sh > 0.3 * sc->render.height);
    }
    free(hud);
    render_destroy(r);
    ops->destroy(sim);
    free(sc);
}

/* A scene file's first frame, drawn off-screen: the scene, its solver, its
 * film and the renderer (640x360, no multisampling), for the film tests. */
struct drawn {
    struct scene *sc;
    struct sph *s;
    struct sph_film *f;
    struct render *r;
    struct frame_hud *hud;
};

static void drawn_open(struct drawn *d, const char *path)
{
    char err[256];
    struct scene_error e;
    d->sc = calloc(1, sizeof *d->sc);
    assert_non_null(d->sc);
    assert_int_equal(scene_load(d->sc, path, NULL, 0, &e), 0);
    d->s = sph_create_from_scene(d->sc, err, sizeof err, NULL);
    assert_non_null(d->s);
    d->f = sph_film_create(d->sc, d->s);
    d->r = render_create(640, 360, 1, err, sizeof err);
    d->hud = calloc(1, sizeof *d->hud);
    assert_non_null(d->f);
    assert_non_null(d->r);
    assert_non_null(d->hud);
}

/* draw the solver's state (the style the scene says) and return the pixels */
static uint8_t *drawn_frame(struct drawn *d, int *w, int *h, int *stride)
{
    overlay_clear(d->hud);
    assert_int_equal(sph_film_draw(d->f, d->r, d->hud, d->s, NULL), 0);
    assert_int_equal(render_finish(d->r), 0);
    return render_pixels(d->r, w, h, stride);
}

static void drawn_close(struct drawn *d, const char *path)
{
    free(d->hud);
    render_destroy(d->r);
    sph_film_destroy(d->f);
    sph_destroy(d->s);
    free(d->sc);
    remove(path);
}

/* The 2D surface: a slab is one filled region with no holes and no bloat
 * beyond 1.5 particle radii, and an isolated particle still shows. */
static int is_water(const uint8_t *px) /* BGRA: clearly blue, not the grey background */
{
    return px[0] > px[2] + 60;
}

static void test_surface_2d(void **state)
{
    (void)state;
    char scene[128];
    write_temp(scene, sizeof scene, ".scene",
               "[scene]\nname = slab\nkind = sph\ndim = 2\nduration = 0.1\ngravity = 0 0\n"
               "[fluid]\nparticle_spacing = 0.02\n"
               "[block]\nmin = 0 0\nmax = 0.8 0.2\n"
               "[block]\nmin = 1.0 0.3\nmax = 1.02 0.32\n" /* one particle, alone */
               "[domain]\nmin = -0.2 -0.2\nmax = 1.3 0.6\n"
               "[render]\nwidth = 640\nheight = 360\nmsaa = 1\nhud = false\ncolor_by = none\n");
    struct drawn d;
    drawn_open(&d, scene);
    assert_int_equal(sph_film_style(d.sc), STYLE_SURFACE); /* auto, in 2D */
    struct render *r = d.r;
    int w, h, stride;
    uint8_t *px = drawn_frame(&d, &w, &h, &stride);
    double ppm = render_pixels_per_metre(r, 1.0), rad = 0.01 * ppm; /* particle radius, px */
    /* the slab's outline: the outer particles' spheres (centres 0.01 .. 0.79 x 0.01 .. 0.19) */
    double a[3] = {0.0, 0.0, 0}, b[3] = {0.8, 0.2, 0}, ax, ay, bx, by;
    render_project(r, a, &ax, &ay);
    render_project(r, b, &bx, &by);
    int holes = 0, bloat = 0, inside = 0;
    double slack = 1.5 * rad;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            double cx = x + 0.5, cy = y + 0.5;
            int water = is_water(px + (size_t)y * (size_t)stride + 4 * (size_t)x);
            int in = cx > ax + rad && cx < bx - rad && cy > by + rad && cy < ay - rad;
            int near = cx > ax - slack && cx < bx + slack && cy > by - slack && cy < ay + slack;
            inside += in;
            holes += in && !water;
            double d3[3] = {1.01, 0.31, 0}, dx, dy;
            render_project(r, d3, &dx, &dy);
            int drop = hypot(cx - dx, cy - dy) < 3 * rad;
            bloat += water && !near && !drop;
        }
    print_message("surface 2D: %d px inside the slab, %d holes, %d px beyond 1.5 radii "
                  "(radius %.1f px)\n",
                  inside, holes, bloat, rad);
    assert_true(inside > 10000);
    assert_int_equal(holes, 0);
    assert_int_equal(bloat, 0);
    /* the lone particle: a droplet at its place */
    double d3[3] = {1.01, 0.31, 0}, dx, dy;
    render_project(r, d3, &dx, &dy);
    assert_true(is_water(px + (size_t)dy * (size_t)stride + 4 * (size_t)dx));
    /* spheres are still there when asked for */
    d.sc->render.style = STYLE_SPHERES;
    px = drawn_frame(&d, &w, &h, &stride);
    /* a sphere's centre pixel is shaded, not the background (0.93 0.95 0.97) */
    double c3[3] = {0.41, 0.11, 0}, cx, cy;
    render_project(r, c3, &cx, &cy);
    const uint8_t *q = px + (size_t)cy * (size_t)stride + 4 * (size_t)cx;
    assert_true(abs(q[0] - 247) + abs(q[1] - 242) + abs(q[2] - 237) > 60);
    drawn_close(&d, scene);
}

/* A 2D plane collider is a strip across the whole picture: in a domain
 * narrower than the frame (the camera shows more than the domain) both
 * ends of the frame show the plate at its height, and the empty air above
 * it the background.  (Drawn 0.75 of the domain long, the plate of
 * sessile_drop_2d ended mid-picture.) */
static void test_plane_spans_view(void **state)
{
    (void)state;
    char scene[128];
    write_temp(scene, sizeof scene, ".scene",
               "[scene]\nname = plate\nkind = sph\ndim = 2\nduration = 0.1\ngravity = 0 0\n"
               "[fluid]\nparticle_spacing = 0.001\n"
               "[block]\nmin = -0.002 0\nmax = 0.002 0.004\n"
               "[domain]\nmin = -0.005 -0.005\nmax = 0.005 0.035\n"
               "[collider]\nshape = plane\npoint = 0 0\nnormal = 0 1\n"
               "[render]\nwidth = 640\nheight = 360\nmsaa = 1\nhud = false\ncolor_by = none\n");
    struct drawn d;
    drawn_open(&d, scene);
    struct render *r = d.r;
    int w, h, stride;
    uint8_t *px = drawn_frame(&d, &w, &h, &stride);
    /* the plate's middle (0.75 mm under its face) and the air at y = 20 mm */
    double a[3] = {0, -0.00075, 0}, b[3] = {0, 0.02, 0}, ax, ay, bx, by;
    render_project(r, a, &ax, &ay);
    render_project(r, b, &bx, &by);
    assert_true(ay > 0 && ay < h && by > 0 && by < h);
    const uint8_t *plate = px + (size_t)ay * (size_t)stride + 4 * (size_t)(w / 2);
    const uint8_t *air = px + (size_t)by * (size_t)stride + 4 * (size_t)(w / 2);
    assert_true(abs(plate[0] - air[0]) + abs(plate[1] - air[1]) + abs(plate[2] - air[2]) > 60);
    int xs[2] = {1, w - 2};
    for (int k = 0; k < 2; k++) {
        const uint8_t *q = px + (size_t)ay * (size_t)stride + 4 * (size_t)xs[k];
        const uint8_t *o = px + (size_t)by * (size_t)stride + 4 * (size_t)xs[k];
        print_message("plate at x = %d px: %d %d %d (middle %d %d %d), air %d %d %d\n", xs[k],
                      q[0], q[1], q[2], plate[0], plate[1], plate[2], o[0], o[1], o[2]);
        assert_true(abs(q[0] - plate[0]) + abs(q[1] - plate[1]) + abs(q[2] - plate[2]) < 12);
        assert_true(abs(o[0] - air[0]) + abs(o[1] - air[1]) + abs(o[2] - air[2]) < 12);
    }
    drawn_close(&d, scene);
}

/* The 3D surface: a still slab drawn with `surface` is smooth on top (the
 * pixel-to-pixel variation of its shaded top at most a quarter of the same
 * slab drawn as spheres), does not bloat beyond 1.5 radii of its outline,
 * and a lone particle still shows. */
static double top_roughness(const uint8_t *px, int stride, const double box[4])
{
    double sum = 0;
    int n = 0;
    for (int y = (int)box[1]; y < (int)box[3]; y++)
        for (int x = (int)box[0]; x + 1 < (int)box[2]; x++) {
            const uint8_t *a = px + (size_t)y * (size_t)stride + 4 * (size_t)x;
            for (int c = 0; c < 3; c++)
                sum += abs(a[c] - a[c + 4]);
            n++;
        }
    return n ? sum / n : 0;
}

static void test_surface_3d(void **state)
{
    (void)state;
    char scene[128];
    write_temp(scene, sizeof scene, ".scene",
               "[scene]\nname = slab3\nkind = sph\ndim = 3\nduration = 0.1\ngravity = 0 0 0\n"
               "[fluid]\nparticle_spacing = 0.02\n"
               "[block]\nmin = 0 0 0\nmax = 0.4 0.1 0.4\n"
               "[block]\nmin = 0.6 0.3 0.2\nmax = 0.62 0.32 0.22\n" /* one particle */
               "[domain]\nmin = -0.2 -0.2 -0.2\nmax = 0.8 0.5 0.6\n"
               "[camera]\nposition = 0.2 0.9 1.1\nlook_at = 0.3 0.05 0.2\n"
               "[render]\nwidth = 640\nheight = 360\nmsaa = 1\nhud = false\ncolor_by = none\n");
    struct drawn d;
    drawn_open(&d, scene);
    assert_int_equal(sph_film_style(d.sc), STYLE_SURFACE);
    struct sph *s = d.s;
    struct render *r = d.r;
    assert_int_equal(sph_update_density(s), 0);
    s->t = 1e-3; /* past t = 0, where every particle is drawn */
    uint8_t *img[2];
    int w, h, stride;
    for (int style = 0; style < 2; style++) {
        d.sc->render.style = style ? STYLE_SPHERES : STYLE_SURFACE;
        uint8_t *px = drawn_frame(&d, &w, &h, &stride);
        img[style] = malloc((size_t)stride * (size_t)h);
        memcpy(img[style], px, (size_t)stride * (size_t)h);
    }
    /* the top face's middle: around the projection of its centre */
    double c[3] = {0.2, 0.1, 0.2}, cx, cy;
    render_project(r, c, &cx, &cy);
    double top[4] = {cx - 40, cy - 15, cx + 40, cy + 15};
    double rs = top_roughness(img[0], stride, top), rp = top_roughness(img[1], stride, top);
    /* the outline: the slab's corners pushed out by 1.5 particle radii */
    double rad = 1.5 * s->prm.radius, x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (int k = 0; k < 8; k++) {
        double p[3] = {k & 1 ? 0.4 + rad : -rad, k & 2 ? 0.1 + rad : -rad, k & 4 ? 0.4 + rad : -rad};
        double px, py;
        render_project(r, p, &px, &py);
        x0 = fmin(x0, px), y0 = fmin(y0, py), x1 = fmax(x1, px), y1 = fmax(y1, py);
    }
    double d3[3] = {0.61, 0.31, 0.21}, dx, dy;
    render_project(r, d3, &dx, &dy);
    int bloat = 0;
    const uint8_t bk[3] = {247, 242, 237}; /* the background, BGR */
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            const uint8_t *q = img[0] + (size_t)y * (size_t)stride + 4 * (size_t)x;
            int water = abs(q[0] - bk[0]) + abs(q[1] - bk[1]) + abs(q[2] - bk[2]) > 30;
            int in = x + 0.5 >= x0 && x + 0.5 <= x1 && y + 0.5 >= y0 && y + 0.5 <= y1;
            int drop = hypot(x + 0.5 - dx, y + 0.5 - dy) < 20;
            bloat += water && !in && !drop;
        }
    const uint8_t *q = img[0] + (size_t)dy * (size_t)stride + 4 * (size_t)dx;
    int lone = abs(q[0] - bk[0]) + abs(q[1] - bk[1]) + abs(q[2] - bk[2]) > 30;
    print_message("surface 3D: top roughness %.2f (spheres %.2f), %d px beyond 1.5 radii, "
                  "lone particle %s\n",
                  rs, rp, bloat, lone ? "shown" : "lost");
    assert_true(rp > 0);
    assert_true(rs <= 0.25 * rp);
    assert_int_equal(bloat, 0);
    assert_true(lone);
    free(img[0]), free(img[1]);
    drawn_close(&d, scene);
}

/* The two back-ends draw the same picture: a sphere, a translucent box,
 * lines and a body of water, through OSMesa and through EGL surfaceless. */
static uint8_t *backend_frame(const char *backend, char *err, size_t cap)
{
    setenv("FLUID_GL", backend, 1);
    struct render *r = render_create(320, 180, 4, err, cap);
    unsetenv("FLUID_GL");
    if (!r)
        return NULL;
    struct render_camera cam = {0};
    double lo[3] = {-1, -0.5, -0.5}, hi[3] = {1, 0.5, 0.5}, dir[3] = {0.4, 0.5, 1};
    render_camera_frame_box(&cam, lo, hi, dir, 0, 320.0 / 180.0);
    render_set_camera(r, &cam);
    render_begin(r, bg);
    const float c[3] = {-0.4f, 0, 0};
    const double blue[3] = {0.2, 0.4, 0.9}, glass[4] = {0.7, 0.85, 0.9, 0.3}, edge[4] = {0, 0, 0, 1};
    render_draw_spheres(r, c, NULL, 0.3, NULL, blue, 1);
    render_draw_box(r, lo, hi, glass, edge, 1);
    float water[3 * 125];
    int n = 0;
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 5; j++)
            for (int k = 0; k < 5; k++, n++) {
                water[3 * n] = 0.3f + 0.08f * i;
                water[3 * n + 1] = -0.4f + 0.08f * j;
                water[3 * n + 2] = -0.2f + 0.08f * k;
            }
    render_draw_fluid(r, water, 0.06, NULL, (size_t)n);
    uint8_t *out = NULL;
    if (render_finish(r) == 0) {
        int w, h, stride;
        uint8_t *px = render_pixels(r, &w, &h, &stride);
        out = malloc((size_t)stride * (size_t)h);
        memcpy(out, px, (size_t)stride * (size_t)h);
    }
    render_destroy(r);
    return out;
}

static void test_backends_agree(void **state)
{
    (void)state;
    char err[256];
    uint8_t *a = backend_frame("osmesa", err, sizeof err);
    assert_non_null(a);
    uint8_t *b = backend_frame("egl", err, sizeof err);
    if (!b) {
        print_message("EGL is not available here (%s): only OSMesa checked\n", err);
        free(a);
        skip();
    }
    double sum = 0;
    int far = 0, n = 320 * 180, drawn = 0;
    for (int i = 0; i < n; i++) /* the picture is not empty */
        drawn += abs(a[4 * i] - (int)(255 * bg[2] + 0.5)) + abs(a[4 * i + 2] - (int)(255 * bg[0] + 0.5)) > 24;
    assert_true(drawn > n / 20);
    for (int i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) {
            int d = abs(a[4 * i + c] - b[4 * i + c]);
            sum += d;
            far += d > 16;
        }
    print_message("OSMesa vs EGL: mean difference %.3f levels, %d channel values differ by > 16\n",
                  sum / (3.0 * n), far);
    assert_true(sum / (3.0 * n) < 1.0);
    assert_true(far < n * 3 / 200); /* under 0.5%: edge samples may round differently */
    free(a);
    free(b);
}

static void test_layout_every_scene(void **state)
{
    (void)state;
    const char *dirs[] = {"scenes", "scenes/verification"};
    int n = 0;
    for (int d = 0; d < 2; d++) {
        DIR *dp = opendir(dirs[d]);
        assert_non_null(dp);
        struct dirent *en;
        while ((en = readdir(dp))) {
            size_t l = strlen(en->d_name);
            if (l < 7 || strcmp(en->d_name + l - 6, ".scene"))
                continue;
            char path[600];
            snprintf(path, sizeof path, "%s/%s", dirs[d], en->d_name);
            check_layout(path);
            n++;
        }
        closedir(dp);
    }
    print_message("layout checked for %d shipped scenes\n", n);
    assert_true(n >= 15);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere_lands_where_projected),
        cmocka_unit_test(test_depth_order),
        cmocka_unit_test(test_nothing_to_draw),
        cmocka_unit_test(test_cameras_map_known_points),
        cmocka_unit_test(test_large_sprite),
        cmocka_unit_test(test_png_round_trip),
        cmocka_unit_test(test_video_clip),
        cmocka_unit_test(test_hud_text),
        cmocka_unit_test(test_colormap),
        cmocka_unit_test(test_layout_every_scene),
        cmocka_unit_test(test_surface_2d),
        cmocka_unit_test(test_plane_spans_view),
        cmocka_unit_test(test_surface_3d),
        cmocka_unit_test(test_backends_agree),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
