/*
 * video.h - MP4 from PNG frames with ffmpeg, run as a child process with an
 * argument vector (no shell).
 */
#ifndef FLUID_VIDEO_H
#define FLUID_VIDEO_H

enum video_status { VIDEO_OK = 0, VIDEO_NO_FFMPEG = 1, VIDEO_FAILED = 2 };

/* 1 when an ffmpeg program can be run. */
int video_have_ffmpeg(void);

/* Encode frames_dir/frame_%05d.png at fps into out_mp4 (H.264, yuv420p),
 * written as out_mp4's temporary and renamed.  ffmpeg's stderr goes to
 * log_path, which is removed on success and kept on failure. */
int video_encode(const char *frames_dir, double fps, const char *out_mp4, const char *log_path);

/* ffprobe the first video stream: codec name, pixel format, frame count and
 * size.  0 on success. */
int video_probe(const char *path, char *codec, int codec_cap, char *pix_fmt, int pix_cap,
                int *frames, int *w, int *h);

#endif
