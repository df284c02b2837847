/*
 * video.h - MP4 from PNG frames with ffmpeg, run as a child process with an
 * argument vector (no shell).
 */
#ifndef FLUID_VIDEO_H
#define FLUID_VIDEO_H

#include <stdint.h>

enum video_status { VIDEO_OK = 0, VIDEO_NO_FFMPEG = 1, VIDEO_FAILED = 2, VIDEO_INTERRUPTED = 3 };

/* 1 when an ffmpeg program can be run. */
int video_have_ffmpeg(void);

/* Encode frames_dir/frame_%05d.png at fps into out_mp4 (H.264, yuv420p),
 * written under a unique temporary next to it and renamed only when ffmpeg
 * exited 0, logged no error, and the file probes with expected_frames
 * frames (<= 0: at least one).  ffmpeg's stderr goes to log_path, which is
 * removed on success and kept on failure.  A signal during the encode
 * (signals.h) stops ffmpeg and returns VIDEO_INTERRUPTED, nothing renamed. */
int video_encode(const char *frames_dir, double fps, int expected_frames, const char *out_mp4,
                 const char *log_path);

/* The frame count of the first video stream from the container's index
 * (fast; fails on a file without its index).  0 on success. */
int video_count_frames(const char *path, int *frames);

/* ffprobe the first video stream: codec name, pixel format, frame count and
 * size.  0 on success. */
int video_probe(const char *path, char *codec, int codec_cap, char *pix_fmt, int pix_cap,
                int *frames, int *w, int *h);

/* A film encoded while it is rendered: raw BGRA frames (rows top-down) go to
 * ffmpeg's stdin as they come, so encoding runs beside the rendering.  The
 * same checks as video_encode decide whether the file gets its name.  open
 * returns NULL when ffmpeg cannot be started. */
struct video_stream;
struct video_stream *video_stream_open(const char *out_mp4, int w, int h, double fps,
                                       const char *log_path);
/* One frame (w x h BGRA).  -1 when ffmpeg is gone (see its log). */
int video_stream_frame(struct video_stream *v, const uint8_t *bgra, int stride);
/* End of the film: wait, check, rename; a video_status.  Frees v. */
int video_stream_close(struct video_stream *v, int expected_frames);
/* Stop ffmpeg and remove everything of the film.  Frees v. */
void video_stream_abort(struct video_stream *v);

#endif
