/*
 * video.c - ffmpeg and ffprobe as child processes (fork + execvp).
 */
#include "fluid/video.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fluid/util.h"

/* Run argv with stdout to out_fd (-1 = /dev/null) and stderr to err_fd (-1 =
 * /dev/null); return the exit status, 127 when it could not be started. */
static int run_child(const char *const argv[], int out_fd, int err_fd)
{
    /* execvp takes char *const[] for historical reasons and does not write
     * to the strings; copy the pointers instead of casting const away. */
    char *args[64];
    size_t n = 0;
    while (argv[n] && n < 63)
        n++;
    memcpy(args, argv, n * sizeof *args);
    args[n] = NULL;
    pid_t pid = fork();
    if (pid < 0)
        return 127;
    if (pid == 0) {
        int null = open("/dev/null", O_RDWR);
        dup2(null, 0);
        dup2(out_fd >= 0 ? out_fd : null, 1);
        dup2(err_fd >= 0 ? err_fd : null, 2);
        execvp(args[0], args);
        _exit(127);
    }
    int st;
    while (waitpid(pid, &st, 0) < 0)
        if (errno != EINTR)
            return 127;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

int video_have_ffmpeg(void)
{
    const char *argv[] = {"ffmpeg", "-hide_banner", "-version", NULL};
    return run_child(argv, -1, -1) == 0;
}

int video_encode(const char *frames_dir, double fps, const char *out_mp4, const char *log_path)
{
    if (!video_have_ffmpeg())
        return VIDEO_NO_FFMPEG;
    char pattern[1100], rate[32], tmp[1100];
    if (util_path(pattern, sizeof pattern, "%s/frame_%%05d.png", frames_dir) ||
        util_path(tmp, sizeof tmp, "%s.tmp.mp4", out_mp4))
        return VIDEO_FAILED;
    snprintf(rate, sizeof rate, "%.6g", fps);
    /* Even sizes for yuv420p; +faststart puts the index first for players. */
    const char *argv[] = {"ffmpeg", "-hide_banner", "-loglevel", "error", "-y",
                    "-framerate", rate, "-i", pattern,
                    "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                    "-c:v", "libx264", "-preset", "veryfast", "-crf", "20",
                    "-pix_fmt", "yuv420p", "-movflags", "+faststart",
                    "-r", rate, tmp, NULL};
    int log = open(log_path, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    int rc = run_child(argv, -1, log);
    if (log >= 0)
        close(log);
    if (rc != 0) {
        remove(tmp);
        return VIDEO_FAILED;
    }
    if (rename(tmp, out_mp4) != 0) {
        remove(tmp);
        return VIDEO_FAILED;
    }
    remove(log_path);
    return VIDEO_OK;
}

int video_probe(const char *path, char *codec, int codec_cap, char *pix_fmt, int pix_cap,
                int *frames, int *w, int *h)
{
    char tmpl[] = "/tmp/fluid-probe-XXXXXX";
    int fd = mkstemp(tmpl);
    if (fd < 0)
        return -1;
    const char *argv[] = {"ffprobe", "-v", "error", "-select_streams", "v:0", "-count_frames",
                    "-show_entries", "stream=codec_name,pix_fmt,nb_read_frames,width,height",
                    "-of", "default=noprint_wrappers=1", path, NULL};
    int rc = run_child(argv, fd, -1);
    close(fd);
    FILE *fp = fopen(tmpl, "r");
    remove(tmpl);
    if (!fp)
        return -1;
    if (rc != 0) {
        fclose(fp);
        return -1;
    }
    char line[256];
    *frames = *w = *h = -1;
    codec[0] = pix_fmt[0] = '\0';
    while (fgets(line, sizeof line, fp)) {
        line[strcspn(line, "\r\n")] = '\0';
        char *eq = strchr(line, '=');
        if (!eq)
            continue;
        *eq = '\0';
        const char *v = eq + 1;
        if (!strcmp(line, "codec_name")) snprintf(codec, (size_t)codec_cap, "%s", v);
        else if (!strcmp(line, "pix_fmt")) snprintf(pix_fmt, (size_t)pix_cap, "%s", v);
        else if (!strcmp(line, "nb_read_frames")) *frames = atoi(v);
        else if (!strcmp(line, "width")) *w = atoi(v);
        else if (!strcmp(line, "height")) *h = atoi(v);
    }
    fclose(fp);
    return 0;
}
