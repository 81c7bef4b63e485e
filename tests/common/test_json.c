/* test_json.c - the summary writer produces exact, valid JSON. */
#include "tests/testlib.h"
#include "common/json.h"
#include "common/status.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "common/fsutil.h"
#include <string.h>

TEST(json_nested_exact_text)
{
    cm_json *j = NULL;
    CHECK_INT(cm_json_create(&j), CM_OK);
    cm_json_begin_object(j, NULL);
    cm_json_str(j, "program", "flow\"sim");
    cm_json_begin_object(j, "wall_s");
    cm_json_num(j, "total", 1.5);
    cm_json_num(j, "bad", NAN);
    cm_json_end_object(j);
    cm_json_begin_array(j, "list");
    cm_json_int(j, NULL, 3);
    cm_json_null(j, NULL);
    cm_json_end_array(j);
    cm_json_bool(j, "ok", 1);
    cm_json_end_object(j);
    const char *want = "{\n  \"program\": \"flow\\\"sim\",\n  \"wall_s\": {\n    \"total\": 1.5,\n"
                       "    \"bad\": null\n  },\n  \"list\": [\n    3,\n    null\n  ],\n  \"ok\": true\n}";
    CHECK_MSG(strcmp(cm_json_text(j), want) == 0, "got:\n%s", cm_json_text(j));
    char path[512];
    snprintf(path, sizeof path, "%s/s.json", t_tmpdir());
    CHECK_INT(cm_json_write(j, path, NULL), CM_OK);
    char *back = NULL;
    CHECK_INT(cm_read_file(path, &back, NULL), CM_OK);
    CHECK(strncmp(back, want, strlen(want)) == 0 && back[strlen(want)] == '\n');
    free(back);
    /* unbalanced nesting is refused rather than written */
    cm_json_begin_object(j, "open");
    CHECK_INT(cm_json_write(j, path, NULL), CM_ERR_INTERNAL);
    cm_json_free(j);
}

/* Numbers are written round-trip exact (the coupler resumes from progress.json's time_s and
 * dt_next_s): every value read back with strtod is the same double, bit for bit. */
TEST(json_numbers_round_trip_exactly)
{
    const double v[] = {123.4567891234, 0.1, 1.0 / 3.0, 2.0 / 3.0 * 1e-300, 6.02214076e23, -1e-7 * M_PI,
                        4.9406564584124654e-324, 1.7976931348623157e308, 182.4 * 1.0000000000000002, 1.5, 0.0};
    const int n = (int)(sizeof v / sizeof v[0]);
    cm_json *j = NULL;
    CHECK_INT(cm_json_create(&j), CM_OK);
    cm_json_begin_array(j, NULL);
    for (int i = 0; i < n; i++) cm_json_num(j, NULL, v[i]);
    /* 1000 pseudo-random doubles over many decades (a fixed LCG: reproducible) */
    unsigned long long s = 88172645463325252ULL;
    double r[1000];
    for (int i = 0; i < 1000; i++) {
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        r[i] = ldexp((double)(s >> 11) / 9007199254740992.0, (int)((s >> 3) % 200) - 100) * ((s & 1) ? -1 : 1);
        cm_json_num(j, NULL, r[i]);
    }
    cm_json_end_array(j);
    const char *t = cm_json_text(j) + 1;
    for (int i = 0; i < n + 1000; i++) {
        char *end;
        double back = strtod(t, &end);
        double want = i < n ? v[i] : r[i - n];
        CHECK_MSG(end != t && back == want, "value %d: wrote %.40s, read %.17g, want %.17g", i, t, back, want);
        t = end + (*end == ',' ? 1 : 0);
    }
    /* short values stay short */
    CHECK_HAS(cm_json_text(j), "\n  1.5,");
    CHECK_HAS(cm_json_text(j), "\n  0.1,");
    CHECK_HAS(cm_json_text(j), "\n  123.4567891234,");
    cm_json_free(j);
}

/* The reader (Jansson) reads back what the writer wrote: every number bit for bit, strings
 * with their escapes, lookups by dotted path; bad JSON is refused naming source:line:column;
 * a missing or mistyped key names the source and the key. */
TEST(json_reader_reads_the_writer_exactly)
{
    cm_json *j = NULL;
    CHECK_INT(cm_json_create(&j), CM_OK);
    const double v[] = {123.4567891234, 0.1, 1.0 / 3.0, 4.9406564584124654e-324, 1.7976931348623157e308, -0.0};
    cm_json_begin_object(j, NULL);
    cm_json_str(j, "s", "a\"b\\c\nd\te");
    cm_json_begin_object(j, "o");
    for (int i = 0; i < 6; i++) { char k[8]; snprintf(k, sizeof k, "v%d", i); cm_json_num(j, k, v[i]); }
    cm_json_int(j, "n", -1234567890123L);
    cm_json_bool(j, "b", 1);
    cm_json_num(j, "nan", NAN);
    cm_json_num(j, "LABEL:q.x", 2.5); /* a key with a dot: reached as a member */
    cm_json_end_object(j);
    cm_json_begin_array(j, "a");
    cm_json_int(j, NULL, 1);
    cm_json_end_array(j);
    cm_json_end_object(j);
    char path[512];
    snprintf(path, sizeof path, "%s/r.json", t_tmpdir());
    CHECK_INT(cm_json_write(j, path, NULL), CM_OK);
    cm_json_free(j);
    cm_json_doc *d = NULL;
    CHECK_INT(cm_json_load(path, &d), CM_OK);
    if (!d) return;
    const char *s;
    CHECK_INT(cm_json_doc_str(d, "s", &s), CM_OK);
    CHECK(!strcmp(s, "a\"b\\c\nd\te"));
    for (int i = 0; i < 6; i++) {
        char k[16];
        snprintf(k, sizeof k, "o.v%d", i);
        double x = 1;
        CHECK_INT(cm_json_doc_num(d, k, &x), CM_OK);
        CHECK_MSG(x == v[i] && signbit(x) == signbit(v[i]), "%s: read %.17g, wrote %.17g", k, x, v[i]);
    }
    long n = 0;
    CHECK_INT(cm_json_doc_int(d, "o.n", &n), CM_OK);
    CHECK(n == -1234567890123L);
    int b = 0;
    CHECK_INT(cm_json_doc_bool(d, "o.b", &b), CM_OK);
    CHECK_INT(b, 1);
    double x = 0;
    CHECK_INT(cm_json_doc_num(d, "o.nan", &x), CM_OK);
    CHECK(isnan(x));
    CHECK_INT(cm_json_doc_member(d, "o", "LABEL:q.x", &x, NULL), CM_JSON_REAL);
    CHECK(x == 2.5);
    CHECK_INT(cm_json_doc_type(d, "a"), CM_JSON_ARRAY);
    CHECK_INT(cm_json_doc_type(d, "o.missing"), CM_JSON_MISSING);
    CHECK_INT(cm_json_doc_type(d, "s.deeper"), CM_JSON_MISSING);
    CHECK_INT(cm_json_doc_num(d, "o.missing", &x), CM_ERR_FORMAT);
    CHECK_HAS(cm_error_msg(), path);
    CHECK_HAS(cm_error_msg(), "o.missing is missing");
    CHECK_INT(cm_json_doc_num(d, "s", &x), CM_ERR_FORMAT);
    CHECK_HAS(cm_error_msg(), "key s is a string, expected a number");
    CHECK_INT(cm_json_doc_int(d, "o.v0", &n), CM_ERR_FORMAT);
    cm_json_doc_free(d);
    /* not JSON: where */
    const char *bad = "{\n  \"a\": 1,\n  \"b\": tru\n}";
    CHECK_INT(cm_json_parse(bad, strlen(bad), "bad.json", &d), CM_ERR_FORMAT);
    CHECK(d == NULL);
    CHECK_HAS(cm_error_msg(), "bad.json:3:");
    const char *dup = "{\"a\": 1, \"a\": 2}";
    CHECK_INT(cm_json_parse(dup, strlen(dup), "dup.json", &d), CM_ERR_FORMAT);
    CHECK_INT(cm_json_load("/nonexistent/x.json", &d), CM_ERR_IO);
}

/* The writer's number text against an independent oracle, the search it replaced: the first
 * of "%.15g", "%.16g", "%.17g" that strtod reads back as the value (C11 7.21.6.1 and glibc's
 * correctly rounded conversions). Over random bit patterns (every exponent: subnormals,
 * huge values), powers of ten and of two, whole numbers beyond 10^15, values whose 17 digits end in
 * exactly half a unit of the 15th or 16th place (where rounding the 17 digits again could
 * differ from a direct conversion), negative zero and the extremes: the same text (so never
 * more than 17 significant digits, and never longer than %.17g's except where %g's style
 * turns exponential at fewer digits, 1e15 <= |v| < 1e17), read back bit for bit, and the
 * whole array is JSON. */
static int oracle_text(char *b, size_t cap, double v)
{
    int n = 0;
    for (int p = 15; p <= 17; p++) {
        n = snprintf(b, cap, "%.*g", p, v);
        if (strtod(b, NULL) == v) break;
    }
    return n;
}

TEST(json_number_text_matches_the_digit_search)
{
    enum { NR = 60000, NL = 40000 };
    static double v[NR + NL + 8000];
    int n = 0;
    unsigned long long s = 0x9E3779B97F4A7C15ULL;
    while (n < NR) { /* random bit patterns: every exponent and sign, NaN/inf skipped */
        s ^= s << 13; s ^= s >> 7; s ^= s << 17;
        double d;
        memcpy(&d, &s, sizeof d);
        if (isfinite(d)) v[n++] = d;
    }
    for (int i = 0; i < NL; i++) { /* log-uniform over 1e-8..1e40, where the digits come from integer arithmetic */
        s ^= s << 13; s ^= s >> 7; s ^= s << 17;
        double f = (double)(s >> 11) / 9007199254740992.0;
        v[n++] = pow(10.0, -8.0 + 48.0 * f) * (s & 1 ? -1 : 1);
    }
    for (int e = -7; e <= 39; e++) { /* next to the powers of ten: the exponent's guess one off */
        char t[32];
        snprintf(t, sizeof t, "1e%d", e);
        double p10 = strtod(t, NULL);
        v[n++] = nextafter(p10, 0.0);
        v[n++] = nextafter(p10, HUGE_VAL);
        v[n++] = nextafter(nextafter(p10, 0.0), 0.0);
        v[n++] = p10 * (1 - 5e-17);
    }
    for (int e = -1074; e <= 1023; e++) { /* powers of two (the gap below is half the gap above) */
        double p2 = ldexp(1.0, e);
        v[n++] = p2;
        if (e % 3 == 0) { v[n++] = nextafter(p2, 0.0); v[n++] = -nextafter(p2, HUGE_VAL); }
    }
    for (int e = -323; e <= 308; e++) { /* powers of ten, both signs */
        char t[32];
        snprintf(t, sizeof t, "1e%d", e);
        v[n++] = strtod(t, NULL) * (e % 2 ? -1 : 1);
    }
    const double fixed[] = {-0.0, 0.0, 1e308, -1e308, 1.7976931348623157e308, 4.9406564584124654e-324,
                            2.2250738585072014e-308, 2.2250738585072009e-308, 1e15, 1e15 + 1, 9007199254740993.0,
                            123456789012345678.0, 1e21, 1e22, 0.1, 0.5, 1.0 / 3.0, 9.9999999999999995e-5,
                            0.0001, 99999999999999.99, 999999999999999.9, 0.30000000000000004};
    for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++) v[n++] = fixed[i];
    for (int k = 0; k < 300; k++) { /* whole numbers below 10^15 (their own path): random, and 10^k - 1 */
        s ^= s << 13; s ^= s >> 7; s ^= s << 17;
        double w = k < 15 ? pow(10.0, k + 1) - 1 : (double)(s % 1000000000000000ULL) / (double)(1ULL << (k % 40));
        v[n++] = floor(w) * (k % 2 ? -1 : 1);
    }
    int halves = 0; /* 17 digits ending in "50" (15 digits) or "5" (16): the direct-conversion cases */
    for (int i = 0; i < n; i++) {
        char e[40];
        snprintf(e, sizeof e, "%.16e", fabs(v[i]));
        if ((e[16] == '5' && e[17] == '0') || e[17] == '5') halves++;
    }
    CHECK_MSG(halves > 100, "only %d values exercise the half-unit case", halves);
    cm_json *j = NULL;
    CHECK_INT(cm_json_create(&j), CM_OK);
    cm_json_begin_array(j, NULL);
    for (int i = 0; i < n; i++) cm_json_num(j, NULL, v[i]);
    cm_json_end_array(j);
    const char *text = cm_json_text(j), *t = text + 1;
    int bad = 0;
    for (int i = 0; i < n; i++) {
        while (*t == '\n' || *t == ' ') t++;
        const char *end = strpbrk(t, ",\n");
        size_t len = end ? (size_t)(end - t) : strlen(t);
        char got[64] = "", want[64], w17[64];
        if (len < sizeof got) { memcpy(got, t, len); got[len] = 0; }
        if (v[i] == 0 && signbit(v[i])) snprintf(want, sizeof want, "-0.0"); /* a real, not the integer 0 */
        else oracle_text(want, sizeof want, v[i]);
        int l17 = snprintf(w17, sizeof w17, "%.17g", v[i]);
        double back = strtod(got, NULL);
        int ok = !strcmp(got, want) && back == v[i] && signbit(back) == signbit(v[i]) &&
                 ((int)len <= l17 || (fabs(v[i]) >= 1e15 && fabs(v[i]) < 1e17) || !strcmp(got, "-0.0"));
        if (!ok && bad++ < 5)
            t_fail(__FILE__, __LINE__, "value %d (%a): wrote '%s', the search gives '%s' (%%.17g '%s')", i, v[i], got, want, w17);
        t = end ? end + 1 : t + len;
    }
    CHECK_INT(bad, 0);
    /* integers: the text of %ld, the extremes included */
    const long li[] = {0, 1, -1, 9, 10, -10, 1234567890123L, LONG_MAX, LONG_MIN};
    for (size_t i = 0; i < sizeof li / sizeof li[0]; i++) {
        cm_json *ji = NULL;
        CHECK_INT(cm_json_create(&ji), CM_OK);
        if (!ji) break;
        cm_json_int(ji, NULL, li[i]);
        char want[32];
        snprintf(want, sizeof want, "%ld", li[i]);
        CHECK_MSG(!strcmp(cm_json_text(ji), want), "%ld written as '%s'", li[i], cm_json_text(ji));
        cm_json_free(ji);
    }
    cm_json_doc *d = NULL;
    CHECK_MSG(cm_json_parse(text, strlen(text), "numbers", &d) == CM_OK, "%s", cm_error_msg());
    cm_json_doc_free(d);
    cm_json_free(j);
}
