/* test_ex_xblock.c - the exchange block (exchange/xblock.h), the in-memory form in which a
 * persistent worker and the coupler pass a coupling iteration's candidate: encode + decode
 * gives back every value bit for bit; the block written as a file passes `exchange check`
 * and reads back equal; a damaged message (every single-byte change, every truncation) and a
 * well-formed one with bad content (a checksum recomputed here with an independent FNV-1a)
 * are refused naming what is wrong; a worker refuses a damaged frame with exit 2. */
#include "tests/testlib.h"
#include "exchange/cmdline.h"
#include "exchange/xblock.h"
#include "common/status.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { NC = 5 };

/* A flow_to_mech header of the tests' blocks. */
static void sample_header(ex_header *h, const char *scheme, int64_t step, int32_t iter, double t, double dt, int64_t nc)
{
    ex_header_init(h, EX_KIND_FLOW_TO_MECH);
    snprintf(h->producer, sizeof h->producer, "flowsim test");
    snprintf(h->scene, sizeof h->scene, "xblock");
    snprintf(h->scheme, sizeof h->scheme, "%s", scheme);
    h->step = step;
    h->iteration = iter;
    h->time_s = t;
    h->dt_s = dt;
    h->n_cells = nc;
}

/* A flow_to_mech block with its required fields, values that need all 17 digits. */
static ex_xblock *sample(void)
{
    ex_header h;
    sample_header(&h, "jacobian", 7, 3, 86400.0 / 3.0, 123.4567891234, NC);
    ex_xblock *b = NULL;
    CHECK_INT(ex_xblock_create(&h, &b), CM_OK);
    static const char *const names[5] = {"pressure_aqueous", "pressure_gas", "pore_pressure_effective", "sat_aqueous",
                                         "sat_gas"};
    for (int f = 0; f < 5; f++) {
        double v[NC];
        for (int c = 0; c < NC; c++) v[c] = f < 3 ? 1e6 * (1 + c / 3.0) + f / 7.0 : (f == 3 ? 1.0 - c / 11.0 : c / 11.0);
        CHECK_INT(ex_xblock_put(b, names[f], v, NC), CM_OK);
    }
    int32_t ps[NC] = {1, 1, 2, 2, 1};
    CHECK_INT(ex_xblock_put_int(b, "phase_state", ps, NC), CM_OK);
    return b;
}

static void same_blocks(const ex_xblock *a, const ex_xblock *b)
{
    const ex_header *ha = ex_xblock_header(a), *hb = ex_xblock_header(b);
    CHECK(!strcmp(ha->kind, hb->kind) && !strcmp(ha->producer, hb->producer) && !strcmp(ha->scene, hb->scene));
    CHECK(!strcmp(ha->scheme, hb->scheme));
    CHECK(ha->step == hb->step && ha->iteration == hb->iteration && ha->n_cells == hb->n_cells);
    CHECK(ha->time_s == hb->time_s && ha->dt_s == hb->dt_s);
    CHECK_INT(ex_xblock_nfields(a), ex_xblock_nfields(b));
    for (int i = 0; i < ex_xblock_nfields(a); i++) {
        const void *va;
        int64_t ra;
        const ex_field_desc *d = ex_xblock_field(a, i, &va, &ra);
        const void *vb = d->dtype == EX_INT32 ? (const void *)ex_xblock_get_int(b, d->name) : ex_xblock_get(b, d->name);
        CHECK_MSG(vb && !memcmp(va, vb, (size_t)ra * (d->dtype == EX_INT32 ? 4 : 8)), "field %s", d->name);
    }
}

/* 64-bit FNV-1a, written here again (the oracle for the block's checksum). */
static uint64_t fnv1a(const char *p, size_t n)
{
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < n; i++) h = (h ^ (unsigned char)p[i]) * 0x100000001b3ull;
    return h;
}

static void reseal(char *buf, size_t len)
{
    uint64_t c = fnv1a(buf, len - 8);
    memcpy(buf + len - 8, &c, 8);
}

static size_t find(const char *buf, size_t len, const char *s)
{
    size_t l = strlen(s);
    for (size_t i = 0; i + l <= len; i++)
        if (!memcmp(buf + i, s, l)) return i;
    return (size_t)-1;
}

TEST(ex_xblock_round_trip_file_and_refuses_damage)
{
    ex_xblock *b = sample();
    char *buf = NULL;
    size_t len = 0;
    CHECK_INT(ex_xblock_encode(b, &buf, &len), CM_OK);
    ex_xblock *c = NULL;
    CHECK_INT(ex_xblock_decode(buf, len, "test", &c), CM_OK);
    if (c) same_blocks(b, c);
    ex_xblock_free(c);
    /* as a file: exchange check passes, and the file reads back to the same block */
    char path[4096], out[8192];
    snprintf(path, sizeof path, "%s/f2m.h5", t_tmpdir());
    CHECK_INT(ex_xblock_write_file(b, path, NULL), CM_OK);
    CHECK_MSG(t_run(out, sizeof out, "%s/exchange check %s", t_bin(), path) == 0, "%s", out);
    CHECK_INT(ex_xblock_read_file(path, &c), CM_OK);
    if (c) same_blocks(b, c);
    ex_xblock_free(c);
    /* every single-byte change and every truncation is refused (FNV-1a: a one-byte change
     * always changes the hash, the multiplication by an odd prime being a bijection) */
    int refused = 0, total = 0;
    for (size_t i = 0; i < len; i++) {
        buf[i] ^= 0x20;
        c = NULL;
        total++;
        if (ex_xblock_decode(buf, len, "test", &c) == CM_ERR_FORMAT && !c) refused++;
        ex_xblock_free(c);
        buf[i] ^= 0x20;
    }
    for (size_t l = 0; l < len; l++) {
        c = NULL;
        total++;
        if (ex_xblock_decode(buf, l, "test", &c) == CM_ERR_FORMAT && !c) refused++;
        ex_xblock_free(c);
    }
    CHECK_INT(refused, total);
    /* well-formed messages with bad content (checksum recomputed): each refused by name */
    struct { const char *at, *to, *expect; } bad[] = {
        {"sat_gas", "sat_gaz", "not in the field registry"},
        {"flow_to_mech", "mech_to_flow", "must have field"},
        {"jacobian", "jacobiax", "scheme"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        char *m = malloc(len);
        memcpy(m, buf, len);
        size_t at = find(m, len, bad[k].at);
        CHECK(at != (size_t)-1);
        if (at != (size_t)-1) memcpy(m + at, bad[k].to, strlen(bad[k].to));
        reseal(m, len);
        c = NULL;
        CHECK_INT(ex_xblock_decode(m, len, "test", &c), CM_ERR_FORMAT);
        CHECK_MSG(t_contains(cm_error_msg(), bad[k].expect), "%s: %s", bad[k].to, cm_error_msg());
        ex_xblock_free(c);
        free(m);
    }
    /* a value outside its range (sat_aqueous 1.5) and a non-finite one */
    for (int k = 0; k < 2; k++) {
        char *m = malloc(len);
        memcpy(m, buf, len);
        size_t at = find(m, len, "sat_aqueous");
        CHECK(at != (size_t)-1);
        double v = k ? NAN : 1.5;
        if (at != (size_t)-1) memcpy(m + at + 64 + 4 + 4 + 8, &v, 8); /* name, type, components, rows */
        reseal(m, len);
        c = NULL;
        CHECK_INT(ex_xblock_decode(m, len, "test", &c), CM_ERR_FORMAT);
        CHECK_MSG(t_contains(cm_error_msg(), "sat_aqueous") && t_contains(cm_error_msg(), "row 0"), "%s", cm_error_msg());
        ex_xblock_free(c);
        free(m);
    }
    /* trailing bytes after the last field */
    char *m = malloc(len + 8);
    memcpy(m, buf, len - 8);
    memset(m + len - 8, 0, 8);
    reseal(m, len + 8);
    CHECK_INT(ex_xblock_decode(m, len + 8, "test", &c), CM_ERR_FORMAT);
    CHECK_HAS(cm_error_msg(), "after its last field");
    free(m);
    /* the put side refuses what ex_writer_put refuses */
    double nanv[NC] = {0, 0, NAN, 0, 0};
    CHECK_INT(ex_xblock_put(b, "porosity", nanv, NC), CM_ERR_NUMERIC);
    CHECK_INT(ex_xblock_put(b, "porosity", nanv, NC - 1), CM_ERR_INPUT);
    CHECK_INT(ex_xblock_put(b, "sat_gas", nanv, NC), CM_ERR_INPUT); /* twice */
    CHECK_INT(ex_xblock_put(b, "no_such_field", nanv, NC), CM_ERR_INPUT);
    /* frame lines */
    size_t fl;
    CHECK_INT(ex_serve_frame_line("frame 123\n", &fl), 1);
    CHECK(fl == 123);
    CHECK_INT(ex_serve_frame_line("frame 0\n", &fl), -1);
    CHECK_INT(ex_serve_frame_line("frame 12x\n", &fl), -1);
    CHECK_INT(ex_serve_frame_line("frames 1\n", &fl), -1);
    CHECK_INT(ex_serve_frame_line("--to 100\n", &fl), 0);
    free(buf);
    ex_xblock_free(b);
}

/* The workers take a frame only whole and valid: a damaged one is `error 2` naming the
 * checksum, `--mech -` or `import -` without a frame is `error 2`, and the worker goes on
 * serving the next line. */
TEST(ex_xblock_workers_refuse_damaged_frames)
{
    const char *d = t_tmpdir();
    ex_header h;
    ex_header_init(&h, EX_KIND_MECH_TO_FLOW);
    h.n_cells = 2; /* cases/cp-terzaghi.ini has 40: the size check would refuse it anyway */
    ex_xblock *b = NULL;
    CHECK_INT(ex_xblock_create(&h, &b), CM_OK);
    static const char *const names[5] = {"porosity", "pore_pressure_effective", "perm_factor", "pc_scale",
                                         "pore_compressibility_mech"};
    double v[2] = {0.3, 0.3};
    for (int f = 0; f < 5; f++) CHECK_INT(ex_xblock_put(b, names[f], v, 2), CM_OK);
    char *buf = NULL;
    size_t len = 0;
    CHECK_INT(ex_xblock_encode(b, &buf, &len), CM_OK);
    buf[len / 2] ^= 1;
    char in[4096], ini[4096], out[8192];
    snprintf(in, sizeof in, "%s/in.bin", d);
    FILE *f = fopen(in, "wb");
    CHECK(f != NULL);
    if (f) {
        fprintf(f, "frame %zu\n", len);
        fwrite(buf, 1, len, f);
        fprintf(f, "--to 100 --mech - --save %s/x.h5\n--to 100 --mech - --save %s/x.h5\nquit\n", d, d);
        fclose(f);
    }
    CHECK_INT(t_run(out, sizeof out, "%s/flowsim serve cases/cp-terzaghi.ini < %s 2>/dev/null", t_bin(), in), 0);
    CHECK_MSG(!strncmp(out, "error 2 ", 8) && t_contains(out, "checksum") && t_contains(out, "\nerror 2 --mech -"),
              "%s", out);
    snprintf(ini, sizeof ini, "%s/b.ini", d);
    t_write_text(ini, "import -\n");
    f = fopen(in, "wb");
    if (f) {
        fprintf(f, "frame %zu\n", len);
        fwrite(buf, 1, len, f);
        fprintf(f, "batch %s\nbatch %s\n", ini, ini);
        fclose(f);
    }
    CHECK_INT(t_run(out, sizeof out, "%s/mechsim serve < %s 2>/dev/null", t_bin(), in), 0);
    CHECK_MSG(!strncmp(out, "error 2 ", 8) && t_contains(out, "checksum") && t_contains(out, "\nerror 2 "), "%s", out);
    free(buf);
    ex_xblock_free(b);
}

/* `export -` leaves the block for mechsim serve to send back; a batch run alone has no one to
 * take it, so it is bad input naming the line, not a block silently dropped. */
TEST(ex_xblock_batch_alone_refuses_export_dash)
{
    const char *d = t_tmpdir();
    char out[8192], ini[4096];
    CHECK_MSG(t_run(out, sizeof out, "%s/mechsim run cases/mech-oedometer.ini --out %s/mo", t_bin(), d) == 0, "%s", out);
    snprintf(ini, sizeof ini, "%s/e.ini", d);
    char text[4200];
    snprintf(text, sizeof text, "restore %s/mo/mech.sav\nexport -\n", d);
    t_write_text(ini, text);
    CHECK_INT(t_run(out, sizeof out, "%s/mechsim batch %s", t_bin(), ini), 2);
    CHECK_MSG(t_contains(out, "e.ini:2: export") && t_contains(out, "mechsim serve"), "%s", out);
}

/* A block like sample()'s at step n, its values moved with n (a file of the same layout);
 * other: another layout (another scheme and one cell more). */
static ex_xblock *sample_at(int n, int other)
{
    const int nc = other ? NC + 1 : NC;
    ex_header h;
    sample_header(&h, other ? "iterative" : "jacobian", n, n % 3, 100.0 * n / 3.0, 1.0 / (n + 1), nc);
    ex_xblock *b = NULL;
    CHECK_INT(ex_xblock_create(&h, &b), CM_OK);
    static const char *const names[5] = {"pressure_aqueous", "pressure_gas", "pore_pressure_effective", "sat_aqueous",
                                         "sat_gas"};
    for (int f = 0; f < 5; f++) {
        double v[NC + 1];
        for (int c = 0; c < nc; c++) v[c] = f < 3 ? 1e6 * (1 + c / 3.0) + n / 7.0 + f : (c + n) / 17.0 / 2;
        CHECK_INT(ex_xblock_put(b, names[f], v, nc), CM_OK);
    }
    int32_t ps[NC + 1] = {1, 1, 2, 2, 1 + n % 2, 1};
    CHECK_INT(ex_xblock_put_int(b, "phase_state", ps, nc), CM_OK);
    return b;
}

/* The kept writer (exchange/writer.h ex_writer_open_kept): files of one layout written
 * through it read back exactly as written (header and every value), as one written alone
 * does, pass `exchange check`, and so do files after a change of layout (another scheme, a
 * cell more) and back. */
TEST(ex_xblock_kept_writer_writes_the_same_files)
{
    ex_writer_keep *k = NULL;
    CHECK_INT(ex_writer_keep_create(&k), CM_OK);
    if (!k) return;
    char path[4096], fresh[4096], out[8192];
    static const int other[8] = {0, 0, 0, 1, 1, 0, 0, 0};
    for (int n = 0; n < 8; n++) {
        ex_xblock *b = sample_at(n, other[n]);
        snprintf(path, sizeof path, "%s/kept_%d.h5", t_tmpdir(), n);
        snprintf(fresh, sizeof fresh, "%s/fresh_%d.h5", t_tmpdir(), n);
        CHECK_INT(ex_xblock_write_file_kept(b, path, NULL, k), CM_OK);
        CHECK_INT(ex_xblock_write_file(b, fresh, NULL), CM_OK);
        ex_xblock *c = NULL;
        CHECK_MSG(ex_xblock_read_file(path, &c) == CM_OK, "step %d: %s", n, cm_error_msg());
        if (c) same_blocks(b, c);
        ex_xblock_free(c);
        CHECK_MSG(t_run(out, sizeof out, "%s/exchange check %s && %s/exchange diff %s %s --rtol 0 --atol 0", t_bin(), path,
                        t_bin(), path, fresh) == 0, "step %d: %s", n, out);
        ex_xblock_free(b);
    }
    ex_writer_keep_free(k);
}
