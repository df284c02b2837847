/*
 * datadir.c - the shipped scenes: where they are and finding one by name.
 */
#include "fluid/datadir.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fluid/util.h"

#ifndef FLUID_DATADIR_DEFAULT
#define FLUID_DATADIR_DEFAULT "/usr/local/share/fluid"
#endif

static int is_file(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

static int is_dir(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 && S_ISDIR(st.st_mode);
}

static char g_datadir[1024];
static int g_datadir_done;

/* Try dir as the data folder: it must hold scenes/. */
static int take(const char *dir)
{
    char probe[1100], real[PATH_MAX];
    if (util_path(probe, sizeof probe, "%s/scenes", dir) || !is_dir(probe))
        return 0;
    return util_path(g_datadir, sizeof g_datadir, "%s", realpath(dir, real) ? real : dir) == 0;
}

const char *datadir_path(void)
{
    if (g_datadir_done)
        return g_datadir;
    g_datadir_done = 1;
    g_datadir[0] = '\0';
    const char *env = getenv("FLUID_DATADIR");
    if (env && *env) {
        /* An explicit choice is used even when it holds no scenes/ yet, so
         * the error names the folder the user set. */
        if (!take(env))
            util_path(g_datadir, sizeof g_datadir, "%s", env);
        return g_datadir;
    }
    char exe[1024];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n > 0) {
        exe[n] = '\0';
        char *slash = strrchr(exe, '/');
        if (slash) {
            *slash = '\0'; /* exe is now the binary's folder */
            char cand[1100], src[1100];
            if (util_path(cand, sizeof cand, "%s/../share/fluid", exe) == 0 && take(cand))
                return g_datadir;
            if (util_path(cand, sizeof cand, "%s/..", exe) == 0 &&
                util_path(src, sizeof src, "%s/../src/main.c", exe) == 0 && is_file(src) &&
                take(cand))
                return g_datadir;
        }
    }
    take(FLUID_DATADIR_DEFAULT);
    return g_datadir;
}

static int ends_with(const char *s, const char *tail)
{
    size_t a = strlen(s), b = strlen(tail);
    return a >= b && !strcmp(s + a - b, tail);
}

/* dir/arg, then dir/arg.ext; dir NULL means the working folder. */
static int try_in(const char *dir, const char *arg, const char *ext, char *out, size_t cap)
{
    for (int with_ext = 0; with_ext < 2; with_ext++) {
        if (with_ext && ends_with(arg, ext))
            break;
        char p[1100];
        if (util_path(p, sizeof p, "%s%s%s%s", dir ? dir : "", dir ? "/" : "", arg,
                      with_ext ? ext : ""))
            continue;
        if (is_file(p))
            return util_path(out, cap, "%s", p) ? -1 : 1;
    }
    return 0;
}

int datadir_find(enum datadir_kind kind, const char *arg, char *out, size_t cap)
{
    const char *ext = kind == DATADIR_STUDY ? ".study" : ".scene";
    const char *subs_scene[] = {"scenes", "scenes/verification", NULL};
    const char *subs_study[] = {"scenes/studies", NULL};
    const char *const *subs = kind == DATADIR_STUDY ? subs_study : subs_scene;
    int r = try_in(NULL, arg, ext, out, cap);
    if (r)
        return r > 0 ? 0 : -1;
    const char *data = datadir_path();
    if (data[0] && arg[0] != '/') {
        if (strchr(arg, '/')) {
            r = try_in(data, arg, ext, out, cap);
        } else {
            for (int i = 0; subs[i] && !r; i++) {
                char dir[1100];
                if (util_path(dir, sizeof dir, "%s/%s", data, subs[i]) == 0)
                    r = try_in(dir, arg, ext, out, cap);
            }
        }
        if (r)
            return r > 0 ? 0 : -1;
    }
    fprintf(stderr, "fluid: no %s named \"%s\": looked for %s%s in the working folder%s%s%s\n"
                    "(see `fluid scenes` for the shipped ones)\n",
            kind == DATADIR_STUDY ? "study" : "scene", arg, arg, ends_with(arg, ext) ? "" : ext,
            data[0] ? " and in " : " (no data folder found; set FLUID_DATADIR)",
            data[0] ? data : "", data[0] ? (kind == DATADIR_STUDY ? "/scenes/studies" : "/scenes")
                                         : "");
    return -1;
}

/* The first sentence of a file's opening comment, without the "# ". */
static void description(const char *path, char *buf, size_t cap)
{
    buf[0] = '\0';
    FILE *fp = fopen(path, "r");
    if (!fp)
        return;
    char line[512], text[1024] = "";
    size_t len = 0;
    while (fgets(line, sizeof line, fp)) {
        char *s = line;
        while (*s == ' ' || *s == '\t')
            s++;
        if (*s != '#' && *s != ';')
            break;
        while (*s == '#' || *s == ';' || *s == ' ' || *s == '\t')
            s++;
        s[strcspn(s, "\r\n")] = '\0';
        if (!*s)
            break; /* the first paragraph only */
        len += (size_t)snprintf(text + len, sizeof text - len, "%s%s", len ? " " : "", s);
        if (len >= sizeof text - 1 || strstr(text, ". ") || text[len - 1] == '.')
            break;
    }
    fclose(fp);
    char *end = strstr(text, ". ");
    if (end)
        end[1] = '\0';
    if (strlen(text) > 96)
        memcpy(text + 93, "...", 4);
    snprintf(buf, cap, "%s", text);
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* List DATA/sub/ *ext under a heading. */
static int list_dir(FILE *fp, const char *data, const char *sub, const char *ext,
                    const char *heading)
{
    char dir[1100];
    if (util_path(dir, sizeof dir, "%s/%s", data, sub))
        return -1;
    DIR *d = opendir(dir);
    if (!d)
        return -1;
    char *names[512];
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) && n < 512)
        if (e->d_name[0] != '.' && ends_with(e->d_name, ext) && (names[n] = strdup(e->d_name)))
            n++;
    closedir(d);
    qsort(names, (size_t)n, sizeof *names, by_name);
    fprintf(fp, "%s (%s):\n", heading, dir);
    for (int i = 0; i < n; i++) {
        char path[1400], desc[512];
        if (util_path(path, sizeof path, "%s/%s", dir, names[i]) == 0)
            description(path, desc, sizeof desc);
        else
            desc[0] = '\0';
        names[i][strlen(names[i]) - strlen(ext)] = '\0';
        fprintf(fp, "  %-26s %s\n", names[i], desc);
        free(names[i]);
    }
    fputc('\n', fp);
    return 0;
}

int datadir_list(FILE *fp)
{
    const char *data = datadir_path();
    if (!data[0] || list_dir(fp, data, "scenes", ".scene", "Scenes, `fluid run NAME`")) {
        fprintf(stderr, "fluid: no shipped scenes found%s%s (set FLUID_DATADIR to the folder "
                        "that holds scenes/)\n",
                data[0] ? " in " : "", data);
        return -1;
    }
    list_dir(fp, data, "scenes/verification", ".scene",
             "Verification cases, `fluid verify` or `fluid run NAME`");
    list_dir(fp, data, "scenes/studies", ".study", "Studies, `fluid study NAME`");
    return 0;
}
