/*
 * frames.c - the frame queue: PNG frames and the film's stream, written by
 * a worker thread while the next frame renders.
 */
#include "fluid/frames.h"

#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/image.h"
#include "fluid/util.h"
#include "fluid/video.h"

struct frame_slot {
    uint8_t *px;
    int k;
};

struct frame_sink {
    char framedir[1100];
    int w, h;
    struct video_stream *stream;
    struct frame_slot slot[FRAMES_QUEUE];
    int head, count; /* queued: slot[head .. head + count) */
    int stop;
    int failed_k;    /* first frame whose PNG failed, or -1 */
    struct frame_sink_stats st;
    pthread_mutex_t mu;
    pthread_cond_t more, room;
    pthread_t thread;
};

static void *worker(void *arg)
{
    struct frame_sink *s = arg;
    pthread_mutex_lock(&s->mu);
    for (;;) {
        while (!s->count && !s->stop)
            pthread_cond_wait(&s->more, &s->mu);
        if (!s->count && s->stop)
            break;
        struct frame_slot *f = &s->slot[s->head];
        pthread_mutex_unlock(&s->mu);
        /* outside the lock: the main thread fills the other slots */
        char path[1200];
        double t0 = util_now();
        int bad = util_path(path, sizeof path, "%s/frame_%05d.png", s->framedir, f->k) ||
                  image_write_png(path, f->px, s->w, s->h, s->w * 4);
        double t1 = util_now();
        int sbad = 0;
        if (s->stream && !s->st.stream_failed)
            sbad = video_stream_frame(s->stream, f->px, s->w * 4) != 0;
        double t2 = util_now();
        pthread_mutex_lock(&s->mu);
        s->st.png_seconds += t1 - t0;
        s->st.stream_seconds += t2 - t1;
        if (sbad)
            s->st.stream_failed = 1;
        if (bad && s->failed_k < 0)
            s->failed_k = f->k;
        s->head = (s->head + 1) % FRAMES_QUEUE;
        s->count--;
        pthread_cond_broadcast(&s->room);
    }
    pthread_mutex_unlock(&s->mu);
    return NULL;
}

struct frame_sink *frame_sink_open(const char *framedir, int w, int h,
                                   struct video_stream *stream)
{
    struct frame_sink *s = fluid_alloc(1, sizeof *s, "frame queue");
    if (!s)
        return NULL;
    if (util_path(s->framedir, sizeof s->framedir, "%s", framedir)) {
        free(s);
        return NULL;
    }
    s->w = w, s->h = h, s->stream = stream, s->failed_k = -1;
    for (int i = 0; i < FRAMES_QUEUE; i++)
        if (!(s->slot[i].px = fluid_alloc((size_t)w * (size_t)h, 4, "frame"))) {
            for (int j = 0; j < i; j++)
                free(s->slot[j].px);
            free(s);
            return NULL;
        }
    pthread_mutex_init(&s->mu, NULL);
    pthread_cond_init(&s->more, NULL);
    pthread_cond_init(&s->room, NULL);
    /* the worker inherits this mask: signals stay with the main thread */
    sigset_t block, old;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &block, &old);
    int rc = pthread_create(&s->thread, NULL, worker, s);
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    if (rc) {
        for (int i = 0; i < FRAMES_QUEUE; i++)
            free(s->slot[i].px);
        free(s);
        return NULL;
    }
    return s;
}

static int report(struct frame_sink *s, char *err, size_t cap)
{
    if (s->failed_k < 0)
        return 0;
    snprintf(err, cap, "writing frame %d into %.500s failed", s->failed_k, s->framedir);
    return -1;
}

int frame_sink_push(struct frame_sink *s, int k, const uint8_t *bgra, int stride, char *err,
                    size_t cap)
{
    pthread_mutex_lock(&s->mu);
    double t0 = util_now();
    while (s->count == FRAMES_QUEUE)
        pthread_cond_wait(&s->room, &s->mu);
    s->st.wait_seconds += util_now() - t0;
    int rc = report(s, err, cap);
    struct frame_slot *f = &s->slot[(s->head + s->count) % FRAMES_QUEUE];
    pthread_mutex_unlock(&s->mu);
    if (rc)
        return rc;
    /* the slot is free: the worker only touches queued slots */
    for (int y = 0; y < s->h; y++)
        memcpy(f->px + (size_t)y * (size_t)s->w * 4, bgra + (size_t)y * (size_t)stride,
               (size_t)s->w * 4);
    f->k = k;
    pthread_mutex_lock(&s->mu);
    s->count++;
    pthread_cond_signal(&s->more);
    pthread_mutex_unlock(&s->mu);
    return 0;
}

int frame_sink_flush(struct frame_sink *s, char *err, size_t cap)
{
    pthread_mutex_lock(&s->mu);
    double t0 = util_now();
    while (s->count > 0)
        pthread_cond_wait(&s->room, &s->mu);
    s->st.wait_seconds += util_now() - t0;
    int rc = report(s, err, cap);
    pthread_mutex_unlock(&s->mu);
    return rc;
}

int frame_sink_close(struct frame_sink *s, struct frame_sink_stats *st, char *err, size_t cap)
{
    if (!s)
        return 0;
    int rc = frame_sink_flush(s, err, cap);
    pthread_mutex_lock(&s->mu);
    s->stop = 1;
    pthread_cond_signal(&s->more);
    pthread_mutex_unlock(&s->mu);
    pthread_join(s->thread, NULL);
    if (st)
        *st = s->st;
    pthread_mutex_destroy(&s->mu);
    pthread_cond_destroy(&s->more);
    pthread_cond_destroy(&s->room);
    for (int i = 0; i < FRAMES_QUEUE; i++)
        free(s->slot[i].px);
    free(s);
    return rc;
}
