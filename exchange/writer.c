/* writer.c - exchange file writer, temp + rename (see writer.h).
 * The file is built in memory (ex_h5_create_mem) and written whole at commit: one create,
 * one write, one rename, where HDF5 on disk cost a reservation per field, a truncate and
 * dozens of small writes (measured: the truncate alone 7-11 ms an exchange file on this
 * project's ext4 disk under load). */
#define _POSIX_C_SOURCE 200809L
#include "exchange/writer.h"
#include "exchange/ex_internal.h"
#include "common/fsutil.h"
#include "common/status.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define KEEP_MAX 256 /* fields of a kept file (exchange/xblock.h EX_XBLOCK_MAX_FIELDS) */

/* A file kept open in memory after its commit (ex_writer_open_kept): its layout (header
 * strings and sizes, the fields in the order they were put) and its datasets. */
struct ex_writer_keep {
    hid_t file, gcell, gnode;
    ex_header h;
    int nf;
    char names[KEEP_MAX][64];
    int64_t rows[KEEP_MAX];
    hid_t dset[KEEP_MAX];
};

struct ex_writer {
    char path[4096];
    char tmp[4200];
    hid_t file, gcell, gnode;
    ex_header h;
    cm_io io;            /* the caller's options (durability, faults) */
    int failed;          /* a put failed: the file is incomplete and must not be published */
    char why[1024];      /* the first failure's message, repeated by commit */
    ex_writer_keep *keep; /* ex_writer_open_kept: the file goes to (or came from) keep */
    int reuse;           /* the file is keep's: puts overwrite its datasets, in its order */
    int nput;
};

static void keep_drop(ex_writer_keep *k);

/* Close every object, then the in-memory file; keep: hand back its image (*img, *len). */
static int writer_close_h5(ex_writer *w, int keep, void **img, size_t *len)
{
    if (w->keep) {
        /* a kept writer: the file is keep's (a new one from now on), the image copied and the
         * file kept open for the next one, or dropped on a failure (the next starts afresh) */
        if (!w->reuse) {
            w->keep->file = w->file;
            w->keep->gcell = w->gcell;
            w->keep->gnode = w->gnode;
            w->keep->h = w->h;
        }
        int rc = keep && !w->failed ? ex_h5_copy_image(w->file, w->path, img, len) : CM_ERR_IO;
        if (!keep || rc != CM_OK) keep_drop(w->keep);
        w->file = w->gcell = w->gnode = H5I_INVALID_HID;
        return keep ? rc : CM_OK;
    }
    int bad = 0;
    if (w->gcell >= 0 && H5Gclose(w->gcell) < 0) bad = 1;
    if (w->gnode >= 0 && H5Gclose(w->gnode) < 0) bad = 1;
    w->gcell = w->gnode = H5I_INVALID_HID;
    if (bad) H5Eclear2(H5E_DEFAULT);
    int rc = CM_OK;
    if (w->file >= 0) {
        if (keep && !bad) rc = ex_h5_take_image(w->file, w->path, img, len);
        else { H5Fclose(w->file); H5Eclear2(H5E_DEFAULT); }
    }
    w->file = H5I_INVALID_HID;
    if (rc == CM_OK && bad && keep)
        rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_IO, "cannot write %s: closing /cell or "
                             "/node failed", w->path);
    return rc;
}

int ex_writer_open(const char *path, const ex_header *h, const cm_io *io, ex_writer **out)
{
    *out = NULL;
    ex_h5_init();
    CM_TRY(ex_header_check(h, path));
    ex_writer *w = calloc(1, sizeof *w);
    if (!w) CM_FAIL(CM_ERR_NOMEM, "out of memory opening %s", path);
    w->file = w->gcell = w->gnode = H5I_INVALID_HID;
    w->h = *h;
    w->io = io ? *io : (cm_io){1, NULL};
    if (snprintf(w->path, sizeof w->path, "%s", path) >= (int)sizeof w->path) {
        free(w);
        CM_FAIL(CM_ERR_INPUT, "path too long: %s", path);
    }
    int rc = cm_atomic_tmpname(path, w->tmp, sizeof w->tmp);
    if (rc == CM_OK) rc = ex_mkdir_parent(path);
    if (rc != CM_OK) { free(w); return rc; }
    errno = 0;
    w->file = ex_h5_create_mem(w->tmp);
    if (w->file < 0) {
        rc = ex_h5_write_failed(path, "creating it in memory");
        free(w);
        return rc;
    }
    rc = ex_header_write_h5(w->file, path, h);
    if (rc == CM_OK) {
        w->gcell = H5Gcreate2(w->file, "cell", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        w->gnode = H5Gcreate2(w->file, "node", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        if (w->gcell < 0 || w->gnode < 0) rc = ex_h5_write_failed(path, "creating /cell, /node");
    }
    if (rc != CM_OK) { ex_writer_abort(w); return rc; }
    *out = w;
    return CM_OK;
}

/* A field of a new kept file: its dataset kept open for the next file's put. */
static int keep_add(ex_writer *w, const ex_field_desc *f, int64_t n_rows)
{
    ex_writer_keep *k = w->keep;
    hid_t d = k->nf < KEEP_MAX && strlen(f->name) < sizeof k->names[0]
                  ? H5Dopen2(f->location == EX_NODE ? w->gnode : w->gcell, f->name, H5P_DEFAULT)
                  : H5I_INVALID_HID;
    if (d < 0) { /* not keepable: this file is written, the next made afresh */
        H5Eclear2(H5E_DEFAULT);
        w->keep = NULL;
        for (int i = 0; i < k->nf; i++) H5Dclose(k->dset[i]);
        k->nf = 0;
        return CM_OK;
    }
    snprintf(k->names[k->nf], sizeof k->names[0], "%s", f->name);
    k->rows[k->nf] = n_rows;
    k->dset[k->nf++] = d;
    return CM_OK;
}

/* A put into the kept file: the next field of its layout, overwritten in place (checked as
 * a new one is: its values finite; the fault site "h5write" hit once). */
static int reuse_put(ex_writer *w, const ex_field_desc *f, const void *values, int64_t n_rows)
{
    ex_writer_keep *k = w->keep;
    int i = w->nput;
    if (i >= k->nf || strcmp(k->names[i], f->name) || k->rows[i] != n_rows)
        CM_FAIL(CM_ERR_INTERNAL, "%s: field '%s' is not the kept file's field %d", w->path, f->name, i);
    size_t count = (size_t)n_rows * (size_t)f->ncomp;
    CM_TRY(ex_h5_check_field_values(w->path, f, values, n_rows));
    if (cm_fault_hit(w->io.fault, "h5write")) CM_FAIL(CM_ERR_IO, "cannot write %s: injected fault (field '%s')", w->path, f->name);
    hid_t mt = f->dtype == EX_INT32 ? H5T_NATIVE_INT32 : H5T_NATIVE_DOUBLE;
    if (count && H5Dwrite(k->dset[i], mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, values) < 0) {
        char what[256];
        snprintf(what, sizeof what, "field '%s' (kept file)", f->name);
        return ex_h5_write_failed(w->path, what);
    }
    w->nput++;
    return CM_OK;
}

int ex_writer_keep_create(ex_writer_keep **out)
{
    *out = calloc(1, sizeof **out);
    if (!*out) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    (*out)->file = (*out)->gcell = (*out)->gnode = H5I_INVALID_HID;
    return CM_OK;
}

static void keep_drop(ex_writer_keep *k)
{
    for (int i = 0; i < k->nf; i++) H5Dclose(k->dset[i]);
    k->nf = 0;
    if (k->gcell >= 0) H5Gclose(k->gcell);
    if (k->gnode >= 0) H5Gclose(k->gnode);
    if (k->file >= 0) H5Fclose(k->file);
    k->file = k->gcell = k->gnode = H5I_INVALID_HID;
    H5Eclear2(H5E_DEFAULT);
}

void ex_writer_keep_free(ex_writer_keep *k)
{
    if (!k) return;
    keep_drop(k);
    free(k);
}

/* Whether k's file has the layout of a file with header h and fields names[0..nf). */
static int keep_fits(const ex_writer_keep *k, const ex_header *h, int nf, const char *const *names)
{
    if (k->file < 0 || k->nf != nf || strcmp(k->h.kind, h->kind) || strcmp(k->h.producer, h->producer) ||
        strcmp(k->h.scene, h->scene) || strcmp(k->h.scheme, h->scheme) || strcmp(k->h.stress_sign, h->stress_sign) ||
        k->h.n_cells != h->n_cells || k->h.n_nodes != h->n_nodes)
        return 0;
    for (int i = 0; i < nf; i++) if (strcmp(k->names[i], names[i])) return 0;
    return 1;
}

int ex_writer_open_kept(ex_writer_keep *k, const char *path, const ex_header *h, const cm_io *io, int nf,
                        const char *const *names, ex_writer **out)
{
    *out = NULL;
    if (!k) return ex_writer_open(path, h, io, out);
    if (!keep_fits(k, h, nf, names)) {
        keep_drop(k); /* another layout: a new file, kept after its commit */
        CM_TRY(ex_writer_open(path, h, io, out));
        (*out)->keep = k;
        return CM_OK;
    }
    CM_TRY(ex_header_check(h, path));
    ex_writer *w = calloc(1, sizeof *w);
    if (!w) CM_FAIL(CM_ERR_NOMEM, "out of memory opening %s", path);
    w->h = *h;
    w->io = io ? *io : (cm_io){1, NULL};
    w->keep = k;
    w->reuse = 1;
    if (snprintf(w->path, sizeof w->path, "%s", path) >= (int)sizeof w->path) {
        free(w);
        CM_FAIL(CM_ERR_INPUT, "path too long: %s", path);
    }
    int rc = cm_atomic_tmpname(path, w->tmp, sizeof w->tmp);
    if (rc == CM_OK) rc = ex_mkdir_parent(path);
    /* what changes from one file of a layout to the next: the root's step and time */
    int64_t step = h->step;
    int32_t it = h->iteration;
    if (rc == CM_OK) rc = ex_h5_attr_set_num(k->file, path, "step", H5T_NATIVE_INT64, &step);
    if (rc == CM_OK) rc = ex_h5_attr_set_num(k->file, path, "iteration", H5T_NATIVE_INT32, &it);
    if (rc == CM_OK) rc = ex_h5_attr_set_num(k->file, path, "time_s", H5T_NATIVE_DOUBLE, &h->time_s);
    if (rc == CM_OK) rc = ex_h5_attr_set_num(k->file, path, "dt_s", H5T_NATIVE_DOUBLE, &h->dt_s);
    if (rc != CM_OK) {
        keep_drop(k);
        free(w);
        return rc;
    }
    w->file = k->file;
    w->gcell = k->gcell;
    w->gnode = k->gnode;
    k->h = *h;
    *out = w;
    return CM_OK;
}

static int writer_put(ex_writer *w, const char *name, const void *values, int64_t n_rows,
                      ex_dtype dtype)
{
    if (w->failed)
        CM_FAIL(CM_ERR_INTERNAL, "%s: writer already failed; abort it", w->path);
    const ex_field_desc *f;
    CM_TRY(ex_field_lookup(name, &f));
    if (f->dtype != dtype)
        CM_FAIL(CM_ERR_INPUT, "%s: field '%s' is %s; use %s", w->path, name,
                f->dtype == EX_INT32 ? "an integer field" : "a float64 field",
                f->dtype == EX_INT32 ? "ex_writer_put_int" : "ex_writer_put");
    int64_t want = f->location == EX_NODE ? w->h.n_nodes : w->h.n_cells;
    if (n_rows != want)
        CM_FAIL(CM_ERR_INPUT, "%s: field '%s' given %lld rows, header says %lld %ss", w->path,
                name, (long long)n_rows, (long long)want, ex_location_name(f->location));
    int rc;
    if (w->reuse) rc = reuse_put(w, f, values, n_rows);
    else {
        rc = ex_h5_write_field_mem(f->location == EX_NODE ? w->gnode : w->gcell, w->path,
                                   f->location == EX_NODE ? "/node" : "/cell", f, values, n_rows, w->io.fault);
        if (rc == CM_OK && w->keep) rc = keep_add(w, f, n_rows);
    }
    /* Input errors leave the file intact; I/O errors leave it in an unknown state. */
    if (rc == CM_ERR_IO || rc == CM_ERR_NOMEM) {
        w->failed = rc;
        snprintf(w->why, sizeof w->why, "%s", cm_error_msg());
    }
    return rc;
}

int ex_writer_put(ex_writer *w, const char *name, const double *values, int64_t n_rows)
{
    return writer_put(w, name, values, n_rows, EX_FLOAT64);
}

int ex_writer_put_int(ex_writer *w, const char *name, const int32_t *values, int64_t n_rows)
{
    return writer_put(w, name, values, n_rows, EX_INT32);
}

int ex_writer_commit(ex_writer *w)
{
    if (!w) CM_FAIL(CM_ERR_INTERNAL, "ex_writer_commit(NULL)");
    if (w->failed) {
        char why[1100];
        if (w->why[0]) snprintf(why, sizeof why, "%s", w->why);
        else snprintf(why, sizeof why, "cannot write %.1000s", w->path);
        ex_writer_abort(w);
        CM_FAIL(CM_ERR_IO, "%s; not published", why);
    }
    if (w->reuse && w->nput != w->keep->nf) { /* the kept file's other fields would be the last file's */
        int got = w->nput, of = w->keep->nf;
        ex_writer_abort(w);
        CM_FAIL(CM_ERR_INTERNAL, "a kept exchange file given %d of its %d fields; not published", got, of);
    }
    void *img = NULL;
    size_t len = 0;
    int rc = writer_close_h5(w, 1, &img, &len);
    /* temporary + one write + rename (+ fsync when durable): common/fsutil.h */
    if (rc == CM_OK) rc = cm_write_file_atomic(w->path, img, len, &w->io);
    free(img);
    free(w);
    return rc;
}

void ex_writer_abort(ex_writer *w)
{
    if (!w) return;
    (void)writer_close_h5(w, 0, NULL, NULL);
    cm_atomic_abort(w->tmp);
    free(w);
}

const char *ex_writer_tmpname(const ex_writer *w) { return w ? w->tmp : ""; }
