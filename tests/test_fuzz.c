/*
 * test_fuzz.c - replays the fuzzing corpus (tests/fuzz/corpus/) and every
 * shipped scene through the fuzz target, so a crash the fuzzer once found
 * stays fixed.  The target aborts on a broken invariant; the sanitizer
 * build catches memory errors.
 */
#include "helpers.h"

#include <dirent.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
extern int fuzz_scene_accepted;

static int replay_dir(const char *dir, const char *suffix)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t l = strlen(e->d_name), ls = strlen(suffix);
        if (e->d_name[0] == '.' || l < ls || strcmp(e->d_name + l - ls, suffix))
            continue;
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        FILE *fp = fopen(path, "rb");
        if (!fp)
            continue;
        static uint8_t buf[1 << 20];
        size_t got = fread(buf, 1, sizeof buf, fp);
        fclose(fp);
        LLVMFuzzerTestOneInput(buf, got);
        n++;
    }
    closedir(d);
    return n;
}

static void test_replay(void **state)
{
    (void)state;
    int corpus = replay_dir("tests/fuzz/corpus", "");
    int scenes = replay_dir("scenes", ".scene") + replay_dir("scenes/verification", ".scene");
    print_message("replayed %d corpus inputs and %d shipped scenes (%d accepted)\n", corpus, scenes,
                  fuzz_scene_accepted);
    assert_true(corpus >= 10);
    assert_true(scenes >= 10);
    /* every shipped scene loads and round-trips through scene.resolved */
    assert_true(fuzz_scene_accepted >= scenes);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_replay),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
