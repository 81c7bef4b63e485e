/* json.c - see json.h. */
#include "json.h"
#include "status.h"
#include "fsutil.h"

#include <jansson.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define JSON_DEPTH 32

struct cm_json {
    char *buf;
    size_t len, cap;
    int depth;
    int count[JSON_DEPTH]; /* members written at each depth */
    int failed;
};

int cm_json_create(cm_json **out)
{
    cm_json *j = calloc(1, sizeof *j);
    if (!j) CM_FAIL(CM_ERR_NOMEM, "json: out of memory");
    j->cap = 1024;
    j->buf = malloc(j->cap);
    if (!j->buf) { free(j); CM_FAIL(CM_ERR_NOMEM, "json: out of memory"); }
    j->buf[0] = '\0';
    *out = j;
    return CM_OK;
}

void cm_json_free(cm_json *j)
{
    if (!j) return;
    free(j->buf);
    free(j);
}

static void put(cm_json *j, const char *fmt, ...)
{
    if (j->failed) return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(j->buf + j->len, j->cap - j->len, fmt, ap);
        va_end(ap);
        if (n < 0) { j->failed = 1; return; }
        if ((size_t)n < j->cap - j->len) { j->len += (size_t)n; return; }
        char *nb = realloc(j->buf, 2 * j->cap + (size_t)n);
        if (!nb) { j->failed = 1; return; }
        j->buf = nb;
        j->cap = 2 * j->cap + (size_t)n;
    }
}

/* n bytes appended as they are (the buffer stays NUL-terminated): the writer's common case,
 * without a format to parse (a summary's keys and numbers: vsnprintf per character cost a
 * mechsim summary ~1.5M instructions, callgrind) */
static void put_raw(cm_json *j, const char *s, size_t n)
{
    if (j->failed) return;
    if (j->len + n + 1 > j->cap) {
        size_t cap = 2 * j->cap + n + 1;
        char *nb = realloc(j->buf, cap);
        if (!nb) { j->failed = 1; return; }
        j->buf = nb;
        j->cap = cap;
    }
    memcpy(j->buf + j->len, s, n);
    j->len += n;
    j->buf[j->len] = '\0';
}

static void put_string(cm_json *j, const char *s)
{
    put_raw(j, "\"", 1);
    const unsigned char *run = (const unsigned char *)s, *p = run;
    for (; *p; p++) {
        if (*p != '"' && *p != '\\' && *p >= 0x20) continue;
        put_raw(j, (const char *)run, (size_t)(p - run)); /* the plain characters before it */
        if (*p == '"' || *p == '\\') put(j, "\\%c", *p);
        else if (*p == '\n') put_raw(j, "\\n", 2);
        else put(j, "\\u%04x", *p);
        run = p + 1;
    }
    put_raw(j, (const char *)run, (size_t)(p - run));
    put_raw(j, "\"", 1);
}

static void member(cm_json *j, const char *key)
{
    if (j->depth > 0 && j->count[j->depth - 1]++ > 0) put_raw(j, ",", 1);
    if (j->depth > 0) {
        static const char pad[] = "\n                                                                ";
        size_t w = 2 * (size_t)j->depth;
        if (w + 1 < sizeof pad) put_raw(j, pad, w + 1);
        else put(j, "\n%*s", (int)w, "");
    }
    if (key) { put_string(j, key); put_raw(j, ": ", 2); }
}

static void open_(cm_json *j, const char *key, const char *br)
{
    member(j, key);
    put_raw(j, br, strlen(br));
    if (j->depth < JSON_DEPTH) j->count[j->depth] = 0;
    j->depth++;
}

static void close_(cm_json *j, const char *br)
{
    j->depth--;
    if (j->depth < 0) { j->failed = 2; j->depth = 0; return; }
    if (j->count[j->depth] > 0) put(j, "\n%*s", 2 * j->depth, "");
    put_raw(j, br, strlen(br));
}

void cm_json_begin_object(cm_json *j, const char *key) { open_(j, key, "{"); }
void cm_json_end_object(cm_json *j) { close_(j, "}"); }
void cm_json_begin_array(cm_json *j, const char *key) { open_(j, key, "["); }
void cm_json_end_array(cm_json *j) { close_(j, "]"); }

/* What "%.*g" prints for a positive value whose p significant digits (correctly rounded)
 * are dig[0..p-1] and whose decimal exponent is x (d.dd..d x 10^x), the sign given by neg:
 * C11 7.21.6.1's %g, style e when x < -4 or x >= p, else style f with p - 1 - x decimals;
 * trailing zeros removed, and the point when no decimals remain; at least two exponent
 * digits. b holds 32 characters or more; the length is returned. */
static int g_text(char *b, int neg, const char *dig, int p, int x)
{
    int q = p, n = 0;
    while (q > 1 && dig[q - 1] == '0') q--;
    if (neg) b[n++] = '-';
    if (x < -4 || x >= p) {
        b[n++] = dig[0];
        if (q > 1) { b[n++] = '.'; memcpy(b + n, dig + 1, (size_t)(q - 1)); n += q - 1; }
        b[n++] = 'e';
        b[n++] = x < 0 ? '-' : '+';
        int ax = x < 0 ? -x : x;
        if (ax >= 100) b[n++] = (char)('0' + ax / 100);
        b[n++] = (char)('0' + ax / 10 % 10);
        b[n++] = (char)('0' + ax % 10);
    } else if (x >= 0) {
        memcpy(b + n, dig, (size_t)x + 1);
        n += x + 1;
        if (q > x + 1) { b[n++] = '.'; memcpy(b + n, dig + x + 1, (size_t)(q - x - 1)); n += q - x - 1; }
    } else {
        b[n++] = '0';
        b[n++] = '.';
        for (int k = 0; k < -x - 1; k++) b[n++] = '0';
        memcpy(b + n, dig, (size_t)q);
        n += q;
    }
    b[n] = '\0';
    return n;
}

/* 128-bit unsigned integers (GCC and Clang on 64-bit targets) for exact decimal scaling */
__extension__ typedef unsigned __int128 u128;

/* A positive v scaled by 10^k (k = 16 - x, x its decimal exponent) as the exact fraction
 * num / den, and its spacing: v's ulp 2^e scaled the same, in units of 1/den (ulp), and
 * whether the gap below v is half of it (m = 2^52: v a power of two); m even decides ties. */
typedef struct {
    u128 num, den, ulp, rem;   /* rem: num - qt den */
    uint64_t qt;               /* num / den, truncated: the first 17 digits */
    int x, m_even, half_below;
} scaled_v;

/* The 17 significant digits of v > 0, correctly rounded (what "%.16e" prints), into d17, and
 * v scaled exactly into *sv, by integer arithmetic: v = m 2^e (m < 2^53) times 10^k is num /
 * den with integers below 2^127 when 1e-6 <= v < 1e38 (then |k| <= 22, 10^22 < 2^74).
 * 0 when v is outside that range or the digits after the 17th are exactly half (a tie:
 * glibc's rounding rule decides there, so the caller converts with snprintf). */
static int digits17(double v, char d17[17], scaled_v *sv)
{
    if (!(v >= 1e-6 && v < 1e38)) return 0;
    int e2;
    uint64_t m = (uint64_t)ldexp(frexp(v, &e2), 53);   /* exact: v = m 2^(e2 - 53) */
    int e = e2 - 53;
    /* v in [2^(e2-1), 2^e2): log10 v in [(e2-1) log10 2, e2 log10 2), so this is floor(log10 v)
     * or one less: corrected below */
    int x = (int)floor((e2 - 1) * 0.30102999566398120);
    static const uint64_t p10s[20] = {1ULL, 10ULL, 100ULL, 1000ULL, 10000ULL, 100000ULL, 1000000ULL, 10000000ULL,
                                      100000000ULL, 1000000000ULL, 10000000000ULL, 100000000000ULL,
                                      1000000000000ULL, 10000000000000ULL, 100000000000000ULL,
                                      1000000000000000ULL, 10000000000000000ULL, 100000000000000000ULL,
                                      1000000000000000000ULL, 10000000000000000000ULL};
    for (int tries = 0; tries < 4; tries++) {
        int k = 16 - x, ak = k < 0 ? -k : k;
        if (ak > 22) return 0;
        u128 p10 = ak < 20 ? (u128)p10s[ak] : (u128)p10s[19] * p10s[ak - 19], num, den, ulp, q, rem;
        if (k >= 0) {   /* v 10^k = m 10^k 2^e */
            num = (u128)m * p10;                       /* < 2^53 2^74 */
            if (e >= 0) {                              /* v >= 2^52: e <= 4 while v < 1e17 (k >= 0) */
                if (e > 40) return 0;
                num <<= e; den = 1; ulp = p10 << e;
                q = num; rem = 0;
            } else {
                if (-e > 126) return 0;
                den = (u128)1 << -e; ulp = p10;
                q = num >> -e; rem = num & (den - 1);
            }
        } else {        /* v >= 1e17 > 2^53: the integer m 2^e < 2^127 (e <= 74) over 10^-k */
            if (e < 0 || e > 74) return 0;
            num = (u128)m << e; den = p10; ulp = (u128)1 << e;
            q = num / den; rem = num % den;
        }
        if (q < (u128)10000000000000000ULL) { x--; continue; }
        if (q >= (u128)100000000000000000ULL) { x++; continue; }
        uint64_t qt = (uint64_t)q;
        /* to nearest: rem / den against 1/2 (exactly half: the caller's snprintf) */
        u128 twice = rem << 1;                         /* rem < den <= 2^126 */
        if (twice == den) return 0;
        if (twice > den) q++;
        int xr = x;
        if (q == (u128)100000000000000000ULL) { q = 10000000000000000ULL; xr++; }   /* 9.99..95 -> 10.0 */
        uint64_t u = (uint64_t)q;
        for (int i = 16; i >= 0; i--) { d17[i] = (char)('0' + u % 10); u /= 10; }
        *sv = (scaled_v){num, den, ulp, rem, qt, x, (m & 1) == 0, m == (1ULL << 52)};
        if (xr != x) return 0;   /* 17 nines rounded up a decade: rare, the caller's snprintf keeps it simple */
        return 1;
    }
    return 0;
}

/* Does the decimal of p digits dig, exponent xr, read back as the v of sv (strtod's rule:
 * the nearest double, ties to the even mantissa)? Exactly, in sv's integers: the decimal
 * scaled by 10^k is c (an integer below 10^17 + 1), v's rounding interval around num / den
 * is half an ulp above and half (a quarter when v is a power of two) below. */
static int reads_back(const scaled_v *sv, const char *dig, int p, int xr)
{
    uint64_t c = 0;   /* <= 10^17 < 2^57 */
    for (int i = 0; i < p; i++) c = c * 10u + (uint64_t)(dig[i] - '0');
    for (int i = p; i < 17 + (xr - sv->x); i++) c *= 10u;
    u128 cd = (u128)c * sv->den;   /* within 101 den of num (< 2^127): no overflow */
    int above = cd > sv->num;
    u128 d4 = (above ? cd - sv->num : sv->num - cd) << 2, lim = above || !sv->half_below ? sv->ulp << 1 : sv->ulp;
    return d4 < lim || (d4 == lim && sv->m_even);
}

/* The p digits (p = 15 or 16) of sv's value correctly rounded, into dig, the exponent into
 * *xr: its first 17 digits qt and the rest rem / den give the digits dropped exactly, against
 * half a unit of the p-th place. 0 when exactly half (glibc's rule decides: the caller's
 * snprintf). */
static int exact_digits(const scaled_v *sv, int p, char *dig, int *xr)
{
    uint64_t unit = p == 15 ? 100 : 10, t = sv->qt / unit, r = sv->qt % unit;
    u128 dropped = (u128)r * sv->den + sv->rem, half = (u128)(unit / 2) * sv->den;   /* < 2^81 */
    if (dropped == half) return 0;
    if (dropped > half) t++;
    *xr = sv->x;
    if (t == (p == 15 ? 1000000000000000ULL : 10000000000000000ULL)) { t /= 10; (*xr)++; }   /* 9.9..9 -> 10.0 */
    for (int i = p - 1; i >= 0; i--) { dig[i] = (char)('0' + t % 10); t /= 10; }
    return 1;
}

/* The p digits (p = 15 or 16) rounded from the 17 digits d17 into dig, the exponent into
 * *xr; 0 when the digits dropped are exactly half a unit of the kept last place ("50" for
 * 15, "5" for 16): the 17 digits may then have been rounded up or down to that half, so only
 * a direct conversion tells. */
static int round_digits(const char *d17, int x, int p, char *dig, int *xr)
{
    if (p == 15 ? d17[15] == '5' && d17[16] == '0' : d17[16] == '5') return 0;
    memcpy(dig, d17, (size_t)p);
    *xr = x;
    if (d17[p] >= '5') { /* round up, carrying */
        int k = p - 1;
        while (k >= 0 && dig[k] == '9') dig[k--] = '0';
        if (k >= 0) dig[k]++;
        else { dig[0] = '1'; (*xr)++; }   /* 9.99..9 -> 10.0..0: one decade up */
    }
    return 1;
}

/* The text "%.*g" with the fewest of 15, 16 or 17 significant digits that strtod reads back
 * as v (17 always do, IEEE 754 binary64) for a finite v other than 0, from its 17 digits
 * (digits17, or one "%.16e", correctly rounded by glibc's printf, outside digits17's range)
 * and the 16 and 15 digit candidates rounded from them, each checked: exactly in integers
 * where digits17 gave the digits (reads_back, strtod's own rule), else by strtod; so the text
 * round-trips by construction. 16 digits are tried first: if the 15 digit text reads back,
 * the 16 digit one, at least as close to v (the nearest 16 digit decimal), reads back too,
 * unless v is a power of two (its rounding interval reaches half as far below as above: the
 * 15 digit text above v may read back where the 16 digit one below does not); so when 16
 * fail, 17 it is, without trying 15, but for powers of two. The result is the text of the search
 * "%.15g", "%.16g", "%.17g" it replaces (tests/common/test_json.c: over 100k values against
 * that search), without its up to three conversions and strtod calls (callgrind: ~7.7k
 * instructions a number before). */
static int num_text(char *b, size_t cap, double v)
{
    char b16[40], d17[17], dig[17];
    int neg = v < 0, x, xr;
    scaled_v sv;
    int exact = digits17(neg ? -v : v, d17, &sv);
    if (exact) x = sv.x;
    else {
        char e[40];
        snprintf(e, sizeof e, "%.16e", neg ? -v : v);   /* d.dddddddddddddddde[+-]X.. */
        d17[0] = e[0];
        memcpy(d17 + 1, e + 2, 16);
        x = atoi(e + 19);
    }
    /* 16 digits, then 15: each text rounded from the 17 digits and checked exactly (sv) or
     * by strtod, or at a half unit converted directly and checked by strtod */
    int n16, ok;
    if (exact ? exact_digits(&sv, 16, dig, &xr) : round_digits(d17, x, 16, dig, &xr)) {
        n16 = g_text(b16, neg, dig, 16, xr);
        ok = exact ? reads_back(&sv, dig, 16, xr) : strtod(b16, NULL) == v;
    } else {
        n16 = snprintf(b16, sizeof b16, "%.16g", v);
        ok = strtod(b16, NULL) == v;
    }
    int e2, pow2 = frexp(v, &e2) == (neg ? -0.5 : 0.5); /* the gap below a power of two is half the gap above */
    if (!ok && !pow2) return g_text(b, neg, d17, 17, x);
    int ok16 = ok, n;
    if (exact ? exact_digits(&sv, 15, dig, &xr) : round_digits(d17, x, 15, dig, &xr)) {
        n = g_text(b, neg, dig, 15, xr);
        if (!strcmp(b, b16)) ok = ok16;   /* the same text: the 16th digit a 0 */
        else ok = exact ? reads_back(&sv, dig, 15, xr) : strtod(b, NULL) == v;
    } else {
        n = snprintf(b, cap, "%.15g", v);
        ok = strtod(b, NULL) == v;
    }
    if (ok) return n;
    if (!ok16) return g_text(b, neg, d17, 17, x);
    memcpy(b, b16, (size_t)n16 + 1);
    return n16;
}

/* The decimal text of v at b (what "%lld" prints; b holds 21 characters or more): its length. */
static int int_text(char *b, long long v)
{
    char t[24];
    int n = 0, k = 0;
    unsigned long long u = v < 0 ? 0ULL - (unsigned long long)v : (unsigned long long)v;
    do { t[k++] = (char)('0' + u % 10); u /= 10; } while (u);
    if (v < 0) b[n++] = '-';
    while (k) b[n++] = t[--k];
    b[n] = '\0';
    return n;
}

/* Round-trip exact: the fewest of 15, 16 or 17 significant digits that strtod reads back as
 * the same double (17 always do, IEEE 754 binary64), so a value written and read again (the
 * coupler's progress.json: time_s, dt_next_s) continues exactly, and short values stay short. */
void cm_json_num(cm_json *j, const char *key, double v)
{
    member(j, key);
    if (!isfinite(v)) { put_raw(j, "null", 4); return; }
    /* "-0" would read back as the integer 0: a negative zero keeps its sign as a real */
    if (v == 0 && signbit(v)) { put_raw(j, "-0.0", 4); return; }
    char b[40];
    int n;
    if (v == floor(v) && fabs(v) < 1e15) {
        /* a whole number below 10^15 is exact in binary64 and in 15 digits: what %.15g
         * prints for it, without the round trip's search (its integer's digits) */
        n = int_text(b, (long long)v);
    } else {
        n = num_text(b, sizeof b, v);
    }
    put_raw(j, b, n > 0 ? (size_t)n : 0);
}

void cm_json_int(cm_json *j, const char *key, long v)
{
    member(j, key);
    char b[24];
    put_raw(j, b, (size_t)int_text(b, v));
}
void cm_json_bool(cm_json *j, const char *key, int v) { member(j, key); put_raw(j, v ? "true" : "false", v ? 4 : 5); }
void cm_json_null(cm_json *j, const char *key) { member(j, key); put_raw(j, "null", 4); }
void cm_json_str(cm_json *j, const char *key, const char *v) { member(j, key); put_string(j, v ? v : ""); }

const char *cm_json_text(const cm_json *j) { return j->buf; }

int cm_json_state(const cm_json *j)
{
    if (j->failed == 1) return CM_ERR_NOMEM;
    if (j->failed == 2 || j->depth != 0) return CM_ERR_INTERNAL;
    return CM_OK;
}

int cm_json_write(const cm_json *j, const char *path, const cm_io *io)
{
    if (j->failed == 1) CM_FAIL(CM_ERR_NOMEM, "json: out of memory writing %s", path);
    if (j->failed == 2 || j->depth != 0) CM_FAIL(CM_ERR_INTERNAL, "json: unbalanced nesting writing %s", path);
    {   /* what is published is JSON (a writer bug shows here, not in the reader) */
        cm_json_doc *d = NULL;
        int prc = cm_json_parse(j->buf, j->len, path, &d);
        cm_json_doc_free(d);
        if (prc == CM_ERR_FORMAT) CM_FAIL(CM_ERR_INTERNAL, "json: the text for %s is not JSON: %s", path, cm_error_msg());
        if (prc) return prc;
    }
    char *text = malloc(j->len + 2);
    if (!text) CM_FAIL(CM_ERR_NOMEM, "json: out of memory");
    memcpy(text, j->buf, j->len);
    text[j->len] = '\n';
    text[j->len + 1] = '\0';
    int rc = cm_write_file_atomic(path, text, j->len + 1, io);
    free(text);
    return rc;
}

/* ---------------------------------------------------------------- reader (Jansson) */

struct cm_json_doc {
    json_t *root;
    char *source;
};

int cm_json_parse(const char *text, size_t len, const char *source, cm_json_doc **out)
{
    *out = NULL;
    if (!source) source = "(json text)";
    json_error_t e;
    /* JSON_DECODE_ANY: a document may be an array (an array of numbers in the tests);
     * JSON_REJECT_DUPLICATES: a key given twice is ambiguous, so refused */
    json_t *root = json_loadb(text, len, JSON_DECODE_ANY | JSON_REJECT_DUPLICATES | JSON_ALLOW_NUL, &e);
    if (!root) CM_FAIL(CM_ERR_FORMAT, "%s:%d:%d: not JSON: %s", source, e.line, e.column, e.text);
    cm_json_doc *d = calloc(1, sizeof *d);
    if (d) d->source = strdup(source);
    if (!d || !d->source) {
        json_decref(root);
        if (d) free(d);
        CM_FAIL(CM_ERR_NOMEM, "json: out of memory");
    }
    d->root = root;
    *out = d;
    return CM_OK;
}

int cm_json_load(const char *path, cm_json_doc **out)
{
    *out = NULL;
    char *t = NULL;
    size_t len = 0;
    CM_TRY(cm_read_file(path, &t, &len));
    int rc = cm_json_parse(t, len, path, out);
    free(t);
    return rc;
}

void cm_json_doc_free(cm_json_doc *d)
{
    if (!d) return;
    json_decref(d->root);
    free(d->source);
    free(d);
}

const char *cm_json_doc_source(const cm_json_doc *d) { return d->source; }

/* The value at a dotted path (NULL: absent; a step through a non-object is absent too). */
static json_t *at(const cm_json_doc *d, const char *path)
{
    json_t *v = d->root;
    if (!path || !*path) return v;
    char key[256];
    for (const char *p = path; v;) {
        const char *dot = strchr(p, '.');
        size_t n = dot ? (size_t)(dot - p) : strlen(p);
        if (n >= sizeof key || !json_is_object(v)) return NULL;
        memcpy(key, p, n);
        key[n] = 0;
        v = json_object_get(v, key);
        if (!dot) return v;
        p = dot + 1;
    }
    return NULL;
}

static cm_json_type type_of(const json_t *v)
{
    if (!v) return CM_JSON_MISSING;
    switch (json_typeof(v)) {
    case JSON_OBJECT: return CM_JSON_OBJECT;
    case JSON_ARRAY: return CM_JSON_ARRAY;
    case JSON_STRING: return CM_JSON_STR;
    case JSON_INTEGER: return CM_JSON_INT;
    case JSON_REAL: return CM_JSON_REAL;
    case JSON_TRUE: case JSON_FALSE: return CM_JSON_BOOL;
    default: return CM_JSON_NULL;
    }
}

static const char *type_name(cm_json_type t)
{
    static const char *const nm[] = {"missing", "null", "a boolean", "an integer", "a number", "a string",
                                     "an object", "an array"};
    return nm[t];
}

cm_json_type cm_json_doc_type(const cm_json_doc *d, const char *path) { return type_of(at(d, path)); }

static int wrong(const cm_json_doc *d, const char *path, const json_t *v, const char *want)
{
    if (!v) CM_FAIL(CM_ERR_FORMAT, "%s: key %s is missing (expected %s)", d->source, path, want);
    CM_FAIL(CM_ERR_FORMAT, "%s: key %s is %s, expected %s", d->source, path, type_name(type_of(v)), want);
}

int cm_json_doc_num(const cm_json_doc *d, const char *path, double *out)
{
    json_t *v = at(d, path);
    if (json_is_null(v)) { *out = NAN; return CM_OK; }
    if (!json_is_number(v)) return wrong(d, path, v, "a number");
    *out = json_number_value(v);
    return CM_OK;
}

int cm_json_doc_int(const cm_json_doc *d, const char *path, long *out)
{
    json_t *v = at(d, path);
    if (json_is_integer(v)) { *out = (long)json_integer_value(v); return CM_OK; }
    if (json_is_real(v)) {
        double x = json_real_value(v);
        if (x == floor(x) && fabs(x) < 9.2e18) { *out = (long)x; return CM_OK; }
    }
    return wrong(d, path, v, "an integer");
}

int cm_json_doc_bool(const cm_json_doc *d, const char *path, int *out)
{
    json_t *v = at(d, path);
    if (!json_is_boolean(v)) return wrong(d, path, v, "true or false");
    *out = json_is_true(v);
    return CM_OK;
}

int cm_json_doc_str(const cm_json_doc *d, const char *path, const char **out)
{
    json_t *v = at(d, path);
    if (!json_is_string(v)) return wrong(d, path, v, "a string");
    *out = json_string_value(v);
    return CM_OK;
}

static cm_json_type member_value(const json_t *v, double *num, const char **str)
{
    if (num) *num = json_is_number(v) ? json_number_value(v) : NAN;
    if (str) *str = json_is_string(v) ? json_string_value(v) : NULL;
    return type_of(v);
}

int cm_json_doc_each(const cm_json_doc *d, const char *path, cm_json_member_fn fn, void *ctx)
{
    json_t *o = at(d, path);
    if (!json_is_object(o)) return wrong(d, path && *path ? path : "(root)", o, "an object");
    const char *key;
    json_t *v;
    json_object_foreach(o, key, v) {
        double num;
        const char *str;
        cm_json_type t = member_value(v, &num, &str);
        int rc = fn(ctx, key, t, num, str);
        if (rc) return rc;
    }
    return CM_OK;
}

cm_json_type cm_json_doc_member(const cm_json_doc *d, const char *path, const char *key, double *num,
                                const char **str)
{
    json_t *o = at(d, path);
    return member_value(json_is_object(o) ? json_object_get(o, key) : NULL, num, str);
}
