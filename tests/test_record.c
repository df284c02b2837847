/*
 * test_record.c - timeseries.csv and summary.json read back with the exact
 * doubles that were written (round-trip precision), by a real parser
 * (strtod for CSV, cJSON for JSON).
 */
#include "helpers.h"

#include <cjson/cJSON.h>
#include <float.h>

#include "fluid/record.h"
#include "fluid/util.h"

/* Awkward doubles: thirds, tiny, huge, negative zero neighbours, integers. */
static const double values[] = {1.0 / 3.0, 2.0 / 3.0, 1e-300, 6.02214076e23, -0.1,
                                36121.891278858471, 8.85889383614004, 0.0, 42.0,
                                DBL_MAX, DBL_MIN, -123456789.123456789};
#define NV (sizeof values / sizeof values[0])

static void test_csv_round_trip(void **state)
{
    (void)state;
    const char *names[3] = {"t", "h", "q"};
    struct record_series *ts = record_series_create(3, names);
    assert_non_null(ts);
    for (size_t i = 0; i + 2 < NV; i++) {
        double row[3] = {values[i], values[i + 1], values[i + 2]};
        assert_int_equal(record_series_add(ts, row), 0);
    }
    char dir[128], path[256];
    temp_dir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/ts.csv", dir);
    assert_int_equal(record_series_write_csv(ts, path), 0);
    char tmp[300];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    assert_false(path_exists(tmp)); /* renamed into place */
    char *text = read_all(path);
    assert_non_null(text);
    assert_memory_equal(text, "t,h,q\n", 6);
    char *p = text + 6;
    for (size_t i = 0; i + 2 < NV; i++)
        for (int c = 0; c < 3; c++) {
            char *end;
            double v = strtod(p, &end);
            assert_true(end != p);
            assert_true(v == values[i + c]); /* exactly */
            assert_true(*end == (c < 2 ? ',' : '\n'));
            p = end + 1;
        }
    assert_int_equal(*p, '\0');
    free(text);
    remove(path);
    rmdir(dir);
    record_series_destroy(ts);
}

static void test_json_round_trip(void **state)
{
    (void)state;
    cJSON *root = cJSON_CreateObject();
    char key[16];
    for (size_t i = 0; i < NV; i++) {
        snprintf(key, sizeof key, "k%zu", i);
        record_json_add(root, key, values[i]);
    }
    record_json_add(root, "nan", NAN);
    char dir[128], path[256];
    temp_dir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/s.json", dir);
    assert_int_equal(record_write_json(root, path), 0);
    cJSON_Delete(root);
    char *text = read_all(path);
    cJSON *back = cJSON_Parse(text);
    assert_non_null(back);
    for (size_t i = 0; i < NV; i++) {
        snprintf(key, sizeof key, "k%zu", i);
        cJSON *it = cJSON_GetObjectItemCaseSensitive(back, key);
        assert_true(cJSON_IsNumber(it));
        assert_true(it->valuedouble == values[i]);
    }
    assert_true(cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(back, "nan")));
    cJSON_Delete(back);
    free(text);
    remove(path);
    rmdir(dir);
}

/* The shortest round-trip text: exact for every double, and short. */
static void test_shortest_double(void **state)
{
    (void)state;
    char b[UTIL_DOUBLE_CHARS];
    assert_string_equal(util_fmt_double(b, sizeof b, 9.81), "9.81");
    assert_string_equal(util_fmt_double(b, sizeof b, 0.0004), "0.0004");
    assert_string_equal(util_fmt_double(b, sizeof b, -9.81), "-9.81");
    assert_string_equal(util_fmt_double(b, sizeof b, 1000), "1000");
    assert_string_equal(util_fmt_double(b, sizeof b, -0.0), "0");
    assert_string_equal(util_fmt_double(b, sizeof b, 0.1 + 0.2), "0.30000000000000004");
    assert_string_equal(util_fmt_double(b, sizeof b, 1e-300), "1e-300");
    /* Random bit patterns over the whole range, and values near 1: each
     * reads back exactly, and no shorter %g form would. */
    unsigned long long x = 88172645463325252ULL;
    for (int i = 0; i < 200000; i++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        double v;
        if (i % 2) {
            memcpy(&v, &x, sizeof v);
            if (!isfinite(v))
                continue;
        } else {
            v = 1.0 + (double)(x >> 11) * 0x1p-53 * 10.0;
        }
        util_fmt_double(b, sizeof b, v);
        assert_true(strtod(b, NULL) == v || (v == 0.0 && strtod(b, NULL) == 0.0));
        char shorter[UTIL_DOUBLE_CHARS];
        int digits = 0;
        for (const char *c = b; *c && *c != 'e'; c++)
            digits += *c >= '0' && *c <= '9';
        if (digits > 1 && digits <= 17) {
            snprintf(shorter, sizeof shorter, "%.*g", digits - 1, v);
            assert_false(strtod(shorter, NULL) == v && strlen(shorter) < strlen(b));
        }
    }
}

static void test_series_columns(void **state)
{
    (void)state;
    const char *names[2] = {"t", "level"};
    struct record_series *ts = record_series_create(2, names);
    for (int i = 0; i < 1000; i++) {
        double row[2] = {i, 2.0 * i};
        assert_int_equal(record_series_add(ts, row), 0);
    }
    assert_int_equal(ts->rows, 1000);
    assert_int_equal(record_series_column(ts, "level"), 1);
    assert_int_equal(record_series_column(ts, "nope"), -1);
    assert_double_equal(record_series_get(ts, 999, 1), 1998, 0);
    record_series_destroy(ts);
    record_series_destroy(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_csv_round_trip),
        cmocka_unit_test(test_json_round_trip),
        cmocka_unit_test(test_series_columns),
        cmocka_unit_test(test_shortest_double),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
