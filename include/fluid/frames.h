/*
 * frames.h - where rendered frames go: a worker thread that writes each
 * frame as a PNG and feeds it to the film's ffmpeg stream, while the main
 * thread renders the next one.
 *
 * The queue holds FRAMES_QUEUE copies; push blocks while it is full (the
 * renderer never runs more than that far ahead of the disk).  A failed PNG
 * stops the run (push and close report it); a failed stream write only
 * stops the stream (the caller then encodes from the PNG frames).  The
 * worker blocks SIGINT/SIGTERM: signals reach the main thread.
 */
#ifndef FLUID_FRAMES_H
#define FLUID_FRAMES_H

#include <stddef.h>
#include <stdint.h>

#define FRAMES_QUEUE 3

struct frame_sink;
struct video_stream;

/* PNGs into framedir/frame_NNNNN.png; frames also into stream (may be NULL). */
struct frame_sink *frame_sink_open(const char *framedir, int w, int h,
                                   struct video_stream *stream);
/* Queue frame k (copied).  -1 when an earlier PNG failed (err says which). */
int frame_sink_push(struct frame_sink *s, int k, const uint8_t *bgra, int stride, char *err,
                    size_t cap);
/* Wait until every queued frame is written. -1 as push. */
int frame_sink_flush(struct frame_sink *s, char *err, size_t cap);

struct frame_sink_stats {
    double png_seconds;    /* worker: PNG compression and writing */
    double stream_seconds; /* worker: writing into ffmpeg's pipe */
    double wait_seconds;   /* main: waiting for a free slot */
    int stream_failed;     /* a write into the stream failed */
};
/* Flush, stop the worker, free.  -1 as push. */
int frame_sink_close(struct frame_sink *s, struct frame_sink_stats *st, char *err, size_t cap);

#endif
