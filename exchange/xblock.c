/* xblock.c - an exchange file's content in memory and its wire form (see xblock.h). */
#include "exchange/xblock.h"
#include "exchange/reader.h"
#include "exchange/schema.h"
#include "exchange/writer.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    const ex_field_desc *d;
    int64_t rows;
    void *v;            /* double[] or int32_t[] as d->dtype says */
} xfield;

struct ex_xblock {
    ex_header h;
    int nf;
    xfield f[EX_XBLOCK_MAX_FIELDS];
};

#define MAGIC "HBXBLK"
#define BOM 0x01020304u
#define NAMEN 64

int ex_xblock_create(const ex_header *h, ex_xblock **out)
{
    *out = NULL;
    CM_TRY(ex_header_check(h, "exchange block"));
    if (!ex_schema_is_exchange(h->kind))
        CM_FAIL(CM_ERR_INPUT, "exchange block: kind '%s' is not an exchange kind", h->kind);
    ex_xblock *b = calloc(1, sizeof *b);
    if (!b) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    b->h = *h;
    b->h.schema_major = EX_SCHEMA_MAJOR;
    b->h.schema_minor = EX_SCHEMA_MINOR;
    *out = b;
    return CM_OK;
}

void ex_xblock_free(ex_xblock *b)
{
    if (!b) return;
    for (int i = 0; i < b->nf; i++) free(b->f[i].v);
    free(b);
}

const ex_header *ex_xblock_header(const ex_xblock *b) { return &b->h; }
int ex_xblock_nfields(const ex_xblock *b) { return b->nf; }

const ex_field_desc *ex_xblock_field(const ex_xblock *b, int i, const void **values, int64_t *n_rows)
{
    if (i < 0 || i >= b->nf) return NULL;
    if (values) *values = b->f[i].v;
    if (n_rows) *n_rows = b->f[i].rows;
    return b->f[i].d;
}

static const xfield *find(const ex_xblock *b, const char *name)
{
    for (int i = 0; i < b->nf; i++)
        if (!strcmp(b->f[i].d->name, name)) return &b->f[i];
    return NULL;
}

int ex_xblock_has(const ex_xblock *b, const char *name) { return find(b, name) != NULL; }

const double *ex_xblock_get(const ex_xblock *b, const char *name)
{
    const xfield *f = find(b, name);
    return f && f->d->dtype == EX_FLOAT64 ? f->v : NULL;
}

const int32_t *ex_xblock_get_int(const ex_xblock *b, const char *name)
{
    const xfield *f = find(b, name);
    return f && f->d->dtype == EX_INT32 ? f->v : NULL;
}

/* The registry's checks of ex_writer_put (exchange/writer.c): name, type, rows, finite. */
static int put(ex_xblock *b, const char *name, const void *values, int64_t n_rows, ex_dtype dt)
{
    const ex_field_desc *d;
    CM_TRY(ex_field_lookup(name, &d));
    if (d->dtype != dt) CM_FAIL(CM_ERR_INPUT, "exchange block: field '%s' has another storage type", name);
    int64_t want = d->location == EX_NODE ? b->h.n_nodes : b->h.n_cells;
    if (n_rows != want)
        CM_FAIL(CM_ERR_INPUT, "exchange block: field '%s': %lld rows, the header says %lld", name, (long long)n_rows,
                (long long)want);
    if (find(b, name)) CM_FAIL(CM_ERR_INPUT, "exchange block: field '%s' put twice", name);
    if (b->nf >= EX_XBLOCK_MAX_FIELDS) CM_FAIL(CM_ERR_INPUT, "exchange block: more than %d fields", EX_XBLOCK_MAX_FIELDS);
    size_t count = (size_t)n_rows * (size_t)d->ncomp, es = dt == EX_INT32 ? 4 : 8;
    if (dt == EX_FLOAT64)
        for (size_t k = 0; k < count; k++)
            if (!isfinite(((const double *)values)[k]))
                CM_FAIL(CM_ERR_NUMERIC, "exchange block: field '%s' has a non-finite value at row %zu", name,
                        k / (size_t)d->ncomp);
    void *v = malloc(count * es + 1);
    if (!v) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    if (count) memcpy(v, values, count * es);
    b->f[b->nf++] = (xfield){d, n_rows, v};
    return CM_OK;
}

int ex_xblock_put(ex_xblock *b, const char *name, const double *values, int64_t n_rows)
{
    return put(b, name, values, n_rows, EX_FLOAT64);
}

int ex_xblock_put_int(ex_xblock *b, const char *name, const int32_t *values, int64_t n_rows)
{
    return put(b, name, values, n_rows, EX_INT32);
}

/* ---------------------------------------------------------------- wire form */

/* 64-bit FNV-1a (Fowler, Noll, Vo): a cheap check against a damaged or cut message, not
 * against a forger (the socket is the coupler's own). */
static uint64_t fnv(const char *p, size_t n)
{
    uint64_t h = 0xcbf29ce484222325ull; /* the 64-bit offset basis and prime */
    for (size_t i = 0; i < n; i++) { h ^= (unsigned char)p[i]; h *= 0x100000001b3ull; }
    return h;
}

/* the header's part of the message: strings of the header struct's sizes, then numbers */
#define HDR_BYTES (32 + 128 + 256 + 16 + 32 + 8 + 4 + 4 + 8 + 8 + 8 + 8)
#define PRE_BYTES (8 + 4 + 4 + 4)        /* magic + version, byte order, schema major, minor */
#define FLD_BYTES (NAMEN + 4 + 4 + 8)

typedef struct { char *p; size_t at; } wbuf;
static void w_put(wbuf *w, const void *src, size_t n) { memcpy(w->p + w->at, src, n); w->at += n; }
static void w_str(wbuf *w, const char *s, size_t n)
{
    memset(w->p + w->at, 0, n);
    size_t l = strnlen(s, n - 1);
    memcpy(w->p + w->at, s, l);
    w->at += n;
}

int ex_xblock_encode(const ex_xblock *b, char **buf, size_t *len)
{
    *buf = NULL;
    *len = 0;
    size_t n = PRE_BYTES + HDR_BYTES + 4;
    for (int i = 0; i < b->nf; i++)
        n += FLD_BYTES + (size_t)b->f[i].rows * (size_t)b->f[i].d->ncomp * (b->f[i].d->dtype == EX_INT32 ? 4 : 8);
    n += 8;
    wbuf w = {malloc(n), 0};
    if (!w.p) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    char magic[8] = MAGIC;
    magic[6] = (char)(EX_XBLOCK_VERSION / 256);
    magic[7] = (char)(EX_XBLOCK_VERSION % 256);
    w_put(&w, magic, 8);
    uint32_t u = BOM;
    w_put(&w, &u, 4);
    u = (uint32_t)EX_SCHEMA_MAJOR; w_put(&w, &u, 4);
    u = (uint32_t)EX_SCHEMA_MINOR; w_put(&w, &u, 4);
    const ex_header *h = &b->h;
    w_str(&w, h->kind, sizeof h->kind);
    w_str(&w, h->producer, sizeof h->producer);
    w_str(&w, h->scene, sizeof h->scene);
    w_str(&w, h->scheme, sizeof h->scheme);
    w_str(&w, h->stress_sign, sizeof h->stress_sign);
    int64_t step = h->step;
    int32_t it = h->iteration, pad = 0;
    w_put(&w, &step, 8);
    w_put(&w, &it, 4);
    w_put(&w, &pad, 4);
    w_put(&w, &h->time_s, 8);
    w_put(&w, &h->dt_s, 8);
    int64_t nc = h->n_cells, nn = h->n_nodes;
    w_put(&w, &nc, 8);
    w_put(&w, &nn, 8);
    u = (uint32_t)b->nf;
    w_put(&w, &u, 4);
    for (int i = 0; i < b->nf; i++) {
        const xfield *f = &b->f[i];
        w_str(&w, f->d->name, NAMEN);
        u = (uint32_t)f->d->dtype; w_put(&w, &u, 4);
        u = (uint32_t)f->d->ncomp; w_put(&w, &u, 4);
        int64_t rows = f->rows;
        w_put(&w, &rows, 8);
        w_put(&w, f->v, (size_t)f->rows * (size_t)f->d->ncomp * (f->d->dtype == EX_INT32 ? 4 : 8));
    }
    uint64_t c = fnv(w.p, w.at);
    w_put(&w, &c, 8);
    *buf = w.p;
    *len = w.at;
    return CM_OK;
}

typedef struct { const char *p; size_t n, at; const char *what; } rbuf;

static int r_get(rbuf *r, void *dst, size_t n, const char *part)
{
    if (r->n - r->at < n)
        CM_FAIL(CM_ERR_FORMAT, "%s: exchange block cut short in %s (%zu bytes)", r->what, part, r->n);
    memcpy(dst, r->p + r->at, n);
    r->at += n;
    return CM_OK;
}

static int r_str(rbuf *r, char *dst, size_t n, const char *part)
{
    CM_TRY(r_get(r, dst, n, part));
    if (memchr(dst, 0, n) == NULL) CM_FAIL(CM_ERR_FORMAT, "%s: exchange block: %s is not a terminated string", r->what, part);
    return CM_OK;
}

static int has_cb(const void *b, const char *name) { return ex_xblock_has(b, name); }

static int decode(rbuf *r, ex_xblock *b)
{
    const char *what = r->what;
    char magic[8];
    CM_TRY(r_get(r, magic, 8, "the magic"));
    if (memcmp(magic, MAGIC, 6) != 0) CM_FAIL(CM_ERR_FORMAT, "%s: not an exchange block (bad magic)", what);
    int ver = (unsigned char)magic[6] * 256 + (unsigned char)magic[7];
    if (ver != EX_XBLOCK_VERSION)
        CM_FAIL(CM_ERR_FORMAT, "%s: exchange block format %d, this build reads %d", what, ver, EX_XBLOCK_VERSION);
    uint32_t u, maj, min;
    CM_TRY(r_get(r, &u, 4, "the byte-order mark"));
    if (u != BOM) CM_FAIL(CM_ERR_FORMAT, "%s: exchange block of another byte order", what);
    CM_TRY(r_get(r, &maj, 4, "the schema version"));
    CM_TRY(r_get(r, &min, 4, "the schema version"));
    if (maj != EX_SCHEMA_MAJOR)
        CM_FAIL(CM_ERR_FORMAT, "%s: schema version %u.%u, this build reads %d.x", what, maj, min, EX_SCHEMA_MAJOR);
    ex_header *h = &b->h;
    CM_TRY(r_str(r, h->kind, sizeof h->kind, "kind"));
    CM_TRY(r_str(r, h->producer, sizeof h->producer, "producer"));
    CM_TRY(r_str(r, h->scene, sizeof h->scene, "scene"));
    CM_TRY(r_str(r, h->scheme, sizeof h->scheme, "scheme"));
    CM_TRY(r_str(r, h->stress_sign, sizeof h->stress_sign, "stress_sign"));
    int64_t step, nc, nn;
    int32_t it, pad;
    CM_TRY(r_get(r, &step, 8, "step"));
    CM_TRY(r_get(r, &it, 4, "iteration"));
    CM_TRY(r_get(r, &pad, 4, "iteration"));
    CM_TRY(r_get(r, &h->time_s, 8, "time_s"));
    CM_TRY(r_get(r, &h->dt_s, 8, "dt_s"));
    CM_TRY(r_get(r, &nc, 8, "n_cells"));
    CM_TRY(r_get(r, &nn, 8, "n_nodes"));
    h->step = step;
    h->iteration = it;
    h->n_cells = nc;
    h->n_nodes = nn;
    h->schema_major = (int)maj;
    h->schema_minor = (int)min;
    if (ex_header_check(h, what) != CM_OK) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", cm_error_msg());
        CM_FAIL(CM_ERR_FORMAT, "%s", msg);
    }
    if (!ex_schema_is_exchange(h->kind)) CM_FAIL(CM_ERR_FORMAT, "%s: a %s block is not an exchange block", what, h->kind);
    uint32_t nf;
    CM_TRY(r_get(r, &nf, 4, "the field count"));
    if (nf > EX_XBLOCK_MAX_FIELDS) CM_FAIL(CM_ERR_FORMAT, "%s: exchange block claims %u fields", what, nf);
    for (uint32_t i = 0; i < nf; i++) {
        char name[NAMEN];
        uint32_t dt, ncomp;
        int64_t rows;
        CM_TRY(r_str(r, name, NAMEN, "a field name"));
        CM_TRY(r_get(r, &dt, 4, name));
        CM_TRY(r_get(r, &ncomp, 4, name));
        CM_TRY(r_get(r, &rows, 8, name));
        const ex_field_desc *d = ex_field_find(name);
        size_t es = dt == EX_INT32 ? 4 : 8;
        if (dt != EX_INT32 && dt != EX_FLOAT64) CM_FAIL(CM_ERR_FORMAT, "%s: field '%s': storage type %u", what, name, dt);
        if (rows < 0 || rows > EX_MAX_ROWS || ncomp < 1 || ncomp > 64)
            CM_FAIL(CM_ERR_FORMAT, "%s: field '%s': %lld rows of %u components", what, name, (long long)rows, ncomp);
        size_t bytes = (size_t)rows * ncomp * es;
        if (r->n - r->at < bytes) CM_FAIL(CM_ERR_FORMAT, "%s: exchange block cut short in field '%s'", what, name);
        if (!d) {
            if ((int)min > EX_SCHEMA_MINOR) { r->at += bytes; continue; } /* a newer writer's field */
            CM_FAIL(CM_ERR_FORMAT, "%s: field '%s' is not in the field registry", what, name);
        }
        int64_t want = d->location == EX_NODE ? h->n_nodes : h->n_cells;
        if ((int)dt != (int)d->dtype || (int)ncomp != d->ncomp || rows != want)
            CM_FAIL(CM_ERR_FORMAT, "%s: field '%s': %s, %u components, %lld rows; the registry and header say %s, %d, %lld",
                    what, name, dt == EX_INT32 ? "int32" : "float64", ncomp, (long long)rows,
                    d->dtype == EX_INT32 ? "int32" : "float64", d->ncomp, (long long)want);
        if (find(b, name)) CM_FAIL(CM_ERR_FORMAT, "%s: field '%s' twice", what, name);
        void *v = malloc(bytes + 1);
        if (!v) CM_FAIL(CM_ERR_NOMEM, "out of memory");
        memcpy(v, r->p + r->at, bytes);
        r->at += bytes;
        b->f[b->nf++] = (xfield){d, rows, v};
        CM_TRY(ex_schema_check_values(what, "", d, v, rows));
    }
    if (r->at != r->n) CM_FAIL(CM_ERR_FORMAT, "%s: exchange block has %zu bytes after its last field", what, r->n - r->at);
    return ex_schema_check_required(what, h->kind, has_cb, b);
}

int ex_xblock_decode(const char *buf, size_t len, const char *what, ex_xblock **out)
{
    *out = NULL;
    if (!buf || len < PRE_BYTES + HDR_BYTES + 4 + 8)
        CM_FAIL(CM_ERR_FORMAT, "%s: exchange block of %zu bytes is too short", what, buf ? len : 0);
    uint64_t c;
    memcpy(&c, buf + len - 8, 8);
    if (c != fnv(buf, len - 8)) CM_FAIL(CM_ERR_FORMAT, "%s: exchange block checksum mismatch (damaged message)", what);
    ex_xblock *b = calloc(1, sizeof *b);
    if (!b) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    rbuf r = {buf, len - 8, 0, what};
    int rc = decode(&r, b);
    if (rc) { ex_xblock_free(b); return rc; }
    *out = b;
    return CM_OK;
}

/* ---------------------------------------------------------------- files */

int ex_xblock_write_file(const ex_xblock *b, const char *path, const cm_io *io)
{
    return ex_xblock_write_file_kept(b, path, io, NULL);
}

int ex_xblock_write_file_kept(const ex_xblock *b, const char *path, const cm_io *io, ex_writer_keep *keep)
{
    ex_writer *w = NULL;
    ex_header h = b->h;
    const char *names[EX_XBLOCK_MAX_FIELDS];
    for (int i = 0; i < b->nf; i++) names[i] = b->f[i].d->name;
    CM_TRY(ex_writer_open_kept(keep, path, &h, io, b->nf, names, &w));
    int rc = CM_OK;
    for (int i = 0; i < b->nf && !rc; i++) {
        const xfield *f = &b->f[i];
        rc = f->d->dtype == EX_INT32 ? ex_writer_put_int(w, f->d->name, f->v, f->rows)
                                     : ex_writer_put(w, f->d->name, f->v, f->rows);
    }
    if (!rc) return ex_writer_commit(w);
    ex_writer_abort(w);
    return rc;
}

int ex_xblock_read_file(const char *path, ex_xblock **out)
{
    *out = NULL;
    ex_reader *r = NULL;
    CM_TRY(ex_reader_open(path, &r));
    ex_xblock *b = calloc(1, sizeof *b);
    int rc = b ? CM_OK : cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory");
    if (b) b->h = *ex_reader_header(r);
    int nf = ex_reader_nfields(r);
    for (int i = 0; i < nf && !rc; i++) {
        const char *name = ex_reader_field_name(r, i), *grp = ex_reader_field_group(r, i);
        const ex_field_desc *d = ex_field_find(name);
        if (!d) {
            if (b->h.schema_minor > EX_SCHEMA_MINOR) continue; /* a newer writer's field */
            rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_FORMAT, "%s: field '%s' is not in the field registry", path, name);
            break;
        }
        if (strcmp(grp, d->location == EX_NODE ? "/node" : "/cell") != 0) {
            rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_FORMAT, "%s: field '%s' is under %s, but it is a %s field",
                                 path, name, grp, ex_location_name(d->location));
            break;
        }
        if (b->nf >= EX_XBLOCK_MAX_FIELDS) {
            rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_FORMAT, "%s: more than %d fields", path, EX_XBLOCK_MAX_FIELDS);
            break;
        }
        int64_t rows = d->location == EX_NODE ? b->h.n_nodes : b->h.n_cells;
        size_t count = (size_t)rows * (size_t)d->ncomp;
        void *v = malloc(count * (d->dtype == EX_INT32 ? 4 : 8) + 1);
        if (!v) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); break; }
        rc = d->dtype == EX_INT32 ? ex_reader_get_int(r, name, v, rows) : ex_reader_get(r, name, v, rows);
        if (rc) { free(v); break; }
        b->f[b->nf++] = (xfield){d, rows, v};
    }
    ex_reader_close(r);
    if (rc) { ex_xblock_free(b); return rc; }
    *out = b;
    return CM_OK;
}
