/*
 * video.c - ffmpeg and ffprobe as child processes (fork + execvp).
 */
#define _GNU_SOURCE /* pipe2 */
#include "fluid/video.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fluid/signals.h"
#include "fluid/util.h"

/* Start argv with stdin from in_fd, stdout to out_fd and stderr to err_fd
 * (-1: /dev/null); the child's pid, or -1.  The child gets its own process
 * group, so the terminal's Ctrl-C reaches only us and we decide, and dies
 * with us if we are killed (PR_SET_PDEATHSIG), so it is never orphaned. */
static pid_t spawn(const char *const argv[], int in_fd, int out_fd, int err_fd)
{
    /* execvp takes char *const[] for historical reasons and does not write
     * to the strings; copy the pointers instead of casting const away. */
    char *args[64];
    size_t n = 0;
    while (argv[n] && n < 63)
        n++;
    memcpy(args, argv, n * sizeof *args);
    args[n] = NULL;
    pid_t parent = getpid();
    pid_t pid = fork();
    if (pid == 0) {
        setpgid(0, 0);
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != parent)
            _exit(127); /* the parent died before the prctl */
        signal(SIGINT, SIG_DFL);
        signal(SIGTERM, SIG_DFL);
        signal(SIGPIPE, SIG_DFL);
        int null = open("/dev/null", O_RDWR);
        dup2(in_fd >= 0 ? in_fd : null, 0);
        dup2(out_fd >= 0 ? out_fd : null, 1);
        dup2(err_fd >= 0 ? err_fd : null, 2);
        execvp(args[0], args);
        _exit(127);
    }
    if (pid > 0)
        signals_set_child(pid);
    return pid;
}

/* Wait for a spawned child: its exit status, 128 when a signal ended it,
 * 127 when it cannot be waited for, VIDEO_CHILD_INTERRUPTED when a new
 * signal asked the run to stop (the child is then killed). */
#define VIDEO_CHILD_INTERRUPTED 1000
static int wait_child(pid_t pid)
{
    int st = 0, stopped = 0, pending0 = signals_count();
    while (waitpid(pid, &st, 0) < 0) {
        if (errno != EINTR) {
            signals_set_child(0);
            return 127;
        }
        if (signals_count() != pending0 && !stopped) {
            kill(pid, SIGKILL);
            stopped = 1;
        }
    }
    signals_set_child(0);
    if (stopped)
        return VIDEO_CHILD_INTERRUPTED;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

/* Run argv to its end (see spawn and wait_child). */
static int run_child(const char *const argv[], int out_fd, int err_fd)
{
    pid_t pid = spawn(argv, -1, out_fd, err_fd);
    return pid < 0 ? 127 : wait_child(pid);
}

int video_have_ffmpeg(void)
{
    const char *argv[] = {"ffmpeg", "-hide_banner", "-version", NULL};
    return run_child(argv, -1, -1) == 0;
}

/* ffmpeg's log at -loglevel error holds only errors: any line is one (the
 * Debian build exits 0 after "Error writing trailer ... No space left on
 * device"). */
static int log_has_errors(const char *log_path)
{
    FILE *fp = fopen(log_path, "r");
    if (!fp)
        return 0;
    int c, any = 0;
    while ((c = fgetc(fp)) != EOF)
        if (c != '\n' && c != ' ' && c != '\r') {
            any = 1;
            break;
        }
    fclose(fp);
    return any;
}

/* After ffmpeg exited with rc: name the film only when it exited 0, logged
 * no error, and the file probes with expected_frames frames (<= 0: at least
 * one); else remove it.  The log goes when the film is good (or when a
 * signal stopped it), and stays to say why otherwise.  A video_status. */
static int finish_film(int rc, const char *tmp, int slot, const char *out, const char *log,
                       int expected_frames)
{
    int status = VIDEO_OK;
    if (rc == VIDEO_CHILD_INTERRUPTED) {
        status = VIDEO_INTERRUPTED;
    } else if (rc != 0 || log_has_errors(log)) {
        status = VIDEO_FAILED;
    } else {
        /* Trust the file, not the exit code: it must open and hold every frame. */
        int frames = -1;
        if (video_count_frames(tmp, &frames) || frames < 1 ||
            (expected_frames > 0 && frames != expected_frames)) {
            FILE *lf = fopen(log, "a");
            if (lf) {
                fprintf(lf, "fluid: the encoded file is unreadable or incomplete (%d of %d "
                            "frames)\n",
                        frames, expected_frames);
                fclose(lf);
            }
            status = signals_pending() ? VIDEO_INTERRUPTED : VIDEO_FAILED;
        }
    }
    if (status == VIDEO_OK && rename(tmp, out) != 0)
        status = VIDEO_FAILED;
    if (status != VIDEO_OK)
        remove(tmp);
    signals_untrack(slot);
    if (status == VIDEO_OK)
        util_sync_dir(out);
    if (status != VIDEO_FAILED)
        remove(log);
    return status;
}

int video_encode(const char *frames_dir, double fps, int expected_frames, const char *out_mp4,
                 const char *log_path)
{
    if (!video_have_ffmpeg())
        return VIDEO_NO_FFMPEG;
    char pattern[1100], rate[32], tmp[1200];
    if (util_path(pattern, sizeof pattern, "%s/frame_%%05d.png", frames_dir))
        return VIDEO_FAILED;
    int slot;
    int fd = util_temp_next_to(out_mp4, tmp, sizeof tmp, &slot);
    if (fd < 0)
        return VIDEO_FAILED;
    close(fd); /* ffmpeg -y writes over it; its name does not end in .mp4, hence -f mp4 */
    snprintf(rate, sizeof rate, "%.6g", fps);
    /* Even sizes for yuv420p; +faststart puts the index first for players. */
    const char *argv[] = {"ffmpeg", "-hide_banner", "-nostdin", "-loglevel", "error", "-y",
                    "-framerate", rate, "-i", pattern,
                    "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                    "-c:v", "libx264", "-preset", "veryfast", "-crf", "20",
                    "-pix_fmt", "yuv420p", "-movflags", "+faststart",
                    "-r", rate, "-f", "mp4", tmp, NULL};
    int log = open(log_path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    int rc = run_child(argv, -1, log);
    if (log >= 0)
        close(log);
    return finish_film(rc, tmp, slot, out_mp4, log_path, expected_frames);
}

int video_count_frames(const char *path, int *frames)
{
    char tmpl[] = "/tmp/fluid-probe-XXXXXX";
    int fd = mkstemp(tmpl);
    if (fd < 0)
        return -1;
    /* nb_frames from the container's index: instant, and absent or wrong
     * when the file was cut short. */
    const char *argv[] = {"ffprobe", "-v", "error", "-select_streams", "v:0", "-show_entries",
                    "stream=nb_frames", "-of", "default=noprint_wrappers=1:nokey=1", path, NULL};
    int rc = run_child(argv, fd, -1);
    char buf[64] = "";
    ssize_t got = pread(fd, buf, sizeof buf - 1, 0);
    close(fd);
    remove(tmpl);
    if (rc != 0 || got <= 0)
        return -1;
    buf[got] = '\0';
    char *end;
    long n = strtol(buf, &end, 10);
    if (end == buf || n < 0 || n > 1000000000L)
        return -1;
    *frames = (int)n;
    return 0;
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

/* ---- a stream of raw frames into ffmpeg's stdin ------------------------------ */

struct video_stream {
    pid_t pid;
    int fd; /* the pipe to ffmpeg's stdin */
    int slot;
    int w, h;
    char tmp[1200], out[1100], log[1100];
};

struct video_stream *video_stream_open(const char *out_mp4, int w, int h, double fps,
                                       const char *log_path)
{
    if (!video_have_ffmpeg())
        return NULL;
    struct video_stream *v = fluid_alloc(1, sizeof *v, "video stream");
    if (!v)
        return NULL;
    v->w = w, v->h = h;
    if (util_path(v->out, sizeof v->out, "%s", out_mp4) ||
        util_path(v->log, sizeof v->log, "%s", log_path)) {
        free(v);
        return NULL;
    }
    int fd = util_temp_next_to(out_mp4, v->tmp, sizeof v->tmp, &v->slot);
    if (fd < 0) {
        free(v);
        return NULL;
    }
    close(fd);
    char rate[32], size[32];
    snprintf(rate, sizeof rate, "%.6g", fps);
    snprintf(size, sizeof size, "%dx%d", w, h);
    const char *argv[] = {"ffmpeg", "-hide_banner", "-loglevel", "error", "-y",
                    "-f", "rawvideo", "-pix_fmt", "bgra", "-s", size, "-framerate", rate,
                    "-i", "pipe:0", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                    "-c:v", "libx264", "-preset", "veryfast", "-crf", "20",
                    "-pix_fmt", "yuv420p", "-movflags", "+faststart",
                    "-r", rate, "-f", "mp4", v->tmp, NULL};
    int pfd[2];
    if (pipe2(pfd, O_CLOEXEC) != 0) {
        remove(v->tmp);
        signals_untrack(v->slot);
        free(v);
        return NULL;
    }
    int log = open(log_path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    pid_t pid = spawn(argv, pfd[0], -1, log);
    close(pfd[0]);
    if (log >= 0)
        close(log);
    if (pid < 0) {
        close(pfd[1]);
        remove(v->tmp);
        signals_untrack(v->slot);
        free(v);
        return NULL;
    }
    v->pid = pid;
    v->fd = pfd[1];
    return v;
}

int video_stream_frame(struct video_stream *v, const uint8_t *bgra, int stride)
{
    size_t row = (size_t)v->w * 4;
    for (int y = 0; y < v->h; y++) {
        const uint8_t *p = bgra + (size_t)y * (size_t)stride;
        size_t left = row;
        while (left > 0) {
            ssize_t n = write(v->fd, p, left);
            if (n < 0 && errno == EINTR)
                continue;
            if (n <= 0)
                return -1; /* ffmpeg is gone (EPIPE): its log says why */
            p += n;
            left -= (size_t)n;
        }
    }
    return 0;
}

int video_stream_close(struct video_stream *v, int expected_frames)
{
    close(v->fd); /* end of input: ffmpeg writes the trailer and exits */
    int status = finish_film(wait_child(v->pid), v->tmp, v->slot, v->out, v->log,
                             expected_frames);
    free(v);
    return status;
}

void video_stream_abort(struct video_stream *v)
{
    if (!v)
        return;
    close(v->fd);
    kill(v->pid, SIGKILL);
    while (waitpid(v->pid, NULL, 0) < 0 && errno == EINTR)
        ;
    signals_set_child(0);
    remove(v->tmp);
    remove(v->log);
    signals_untrack(v->slot);
    free(v);
}
