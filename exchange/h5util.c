/*
 * h5util.c - HDF5 helpers for the exchange component (see ex_internal.h).
 * Why a layer: HDF5 reports failure as negative ids and prints its own stack; we want
 * one message per failure that names our file and field, and no stray stderr output.
 */
#define _GNU_SOURCE /* memfd_create */
#include "exchange/ex_h5.h"
#include "common/fsutil.h"
#include "exchange/schema.h"
#include "common/fault.h"
#include "common/status.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <libgen.h>
#include <linux/falloc.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

/* HDF5 1.10.8 keeps a file whose close failed (its metadata flush hit a full disk) in its ID
 * table half destroyed; H5_term_library, run at exit, then crashes on it (issue 10 (c):
 * SIGSEGV in H5F__close_cb). Our writers reserve disk space so that HDF5's writes do not fail
 * (ex_h5_reserve) and close discarded files against memory (ex_h5_close_written); this is the
 * last net for any other HDF5 writer in the process (flowsim's restart, mechsim's SAV): the
 * library is not shut down at exit. Nothing is lost by that: every file we write is closed
 * explicitly before it is published, and a file still open at exit is an unpublished
 * temporary. It must run before HDF5 initialises itself, hence a constructor. */
__attribute__((constructor)) static void ex_h5_no_atexit(void) { (void)H5dont_atexit(); }

void ex_h5_init(void)
{
    static int done = 0;
    if (done) return;
    done = 1;
    H5open();
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

static _Thread_local char ex_detail[512];

static herr_t detail_walk(unsigned n, const H5E_error2_t *e, void *data)
{
    (void)n;
    (void)data;
    /* The walk goes from the innermost (first raised) entry outwards; keep the first
     * one that says something, it is usually the real reason ("truncated file ..."). */
    if (!ex_detail[0] && e->desc && e->desc[0])
        snprintf(ex_detail, sizeof ex_detail, "%s", e->desc);
    return 0;
}

const char *ex_h5_detail(void)
{
    ex_detail[0] = '\0';
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, detail_walk, NULL);
    H5Eclear2(H5E_DEFAULT);
    return ex_detail;
}

/* The errno HDF5's sec2 driver recorded in its message ("..., errno = 28, ..."), or 0. */
static int detail_errno(const char *d)
{
    const char *p = strstr(d, "errno = ");
    return p ? atoi(p + 8) : 0;
}

int ex_h5_write_failed(const char *file, const char *what)
{
    int e = errno;
    const char *d = ex_h5_detail();
    int de = detail_errno(d);
    if (de > 0) e = de;
    /* The OS's reason when there is one (ENOSPC, EIO, EDQUOT): HDF5's own text is a
     * multi-line dump of its write call, not something to show a user. */
    if (e > 0 && (de > 0 || !d[0]))
        CM_FAIL(CM_ERR_IO, "cannot write %s: %s (%s)", file, strerror(e), what);
    CM_FAIL(CM_ERR_IO, "cannot write %s: %s (%s)", file, d[0] ? d : "write failed", what);
}

/* Point the descriptor of an open sec2 file at an anonymous in-memory file, so that what
 * HDF5 still writes while closing it cannot fail (the data are discarded anyway). */
static void divert_to_memory(hid_t f)
{
    /* a file in memory (ex_h5_create_mem) has no descriptor: nothing to divert */
    hid_t fapl = H5Fget_access_plist(f);
    int on_disk = fapl >= 0 && H5Pget_driver(fapl) == H5FD_SEC2;
    if (fapl >= 0) H5Pclose(fapl);
    if (!on_disk) { H5Eclear2(H5E_DEFAULT); return; }
    void *h = NULL;
    if (H5Fget_vfd_handle(f, H5P_DEFAULT, &h) < 0 || !h) { H5Eclear2(H5E_DEFAULT); return; }
    int fd = *(int *)h;
    int m = memfd_create("hbsim-discarded-h5", MFD_CLOEXEC);
    if (m < 0) return;
    if (fd >= 0) (void)dup2(m, fd);
    close(m);
}

int ex_h5_reserve(hid_t obj, const char *file, uint64_t need)
{
    hid_t f = H5Iget_file_id(obj);
    void *h = NULL;
    hsize_t size = 0;
    /* a file in memory (ex_h5_create_mem) has no disk blocks to reserve: its image is
     * written whole at the end, where a full disk is a plain write error */
    hid_t fapl = f >= 0 ? H5Fget_access_plist(f) : H5I_INVALID_HID;
    int on_disk = fapl >= 0 && H5Pget_driver(fapl) == H5FD_SEC2;
    if (fapl >= 0) H5Pclose(fapl);
    int ok = on_disk && H5Fget_vfd_handle(f, H5P_DEFAULT, &h) >= 0 && h &&
             H5Fget_filesize(f, &size) >= 0;
    if (f >= 0) H5Fclose(f);   /* the extra id only; the file stays open */
    if (!ok) { H5Eclear2(H5E_DEFAULT); return CM_OK; }
    int fd = *(int *)h;
    uint64_t end = (uint64_t)size + need + EX_H5_RESERVE_MARGIN;
    /* From 0: HDF5 allocates metadata addresses below its end of file that it writes only at
     * the next flush; those holes must be backed too. KEEP_SIZE: the file does not grow. */
    if (fallocate(fd, FALLOC_FL_KEEP_SIZE, 0, (off_t)end) != 0) {
        int e = errno;
        if (e == EOPNOTSUPP || e == ENOSYS || e == EINVAL) return CM_OK;  /* cannot reserve */
        CM_FAIL(CM_ERR_IO, "cannot write %s: %s (reserving %llu bytes on disk)", file, strerror(e),
                (unsigned long long)end);
    }
    return CM_OK;
}

void ex_h5_unreserve(const char *path)
{
    int fd = open(path, O_WRONLY | O_CLOEXEC);
    if (fd < 0) return;
    struct stat st;
    /* Give back what was reserved past the end (best effort; a file system that cannot punch
     * holes keeps the blocks until the file is truncated or removed). */
    /* nothing reserved past the end (a file written whole from memory): no truncate, which
     * costs a journal transaction on ext4 (7-11 ms under load) */
    if (fstat(fd, &st) == 0 && (uint64_t)st.st_blocks * 512 > (((uint64_t)st.st_size + 4095) & ~(uint64_t)4095)) {
        /* tmpfs frees blocks past the end on a punch; ext4 on a truncate to the same size
         * (measured: a 21 KB exchange file kept 96 KB on ext4 without it) */
        (void)fallocate(fd, FALLOC_FL_PUNCH_HOLE | FALLOC_FL_KEEP_SIZE, st.st_size,
                        (off_t)1 << 40);
        if (ftruncate(fd, st.st_size) != 0) { /* space not given back: the file itself is whole */ }
    }
    close(fd);
}

int ex_h5_close_written(hid_t f, const char *file, int keep)
{
    int rc = CM_OK;
    if (f < 0) return CM_OK;
    errno = 0;
    if (keep && H5Fflush(f, H5F_SCOPE_LOCAL) < 0) {
        rc = ex_h5_write_failed(file, "flushing");
        keep = 0;
    }
    /* A close whose metadata writes fail leaves the file in HDF5's ID table half destroyed,
     * and H5_term_library crashes on it at exit (issue 10 (c): SIGSEGV in H5F__close_cb). So
     * a file that is to be discarded is closed against memory, never against the full disk. */
    int discard = !keep;
    if (discard) divert_to_memory(f);
    errno = 0;
    if (H5Fclose(f) < 0 && rc == CM_OK)
        /* A discarded file's close leaves the message of the failure that caused it alone. */
        rc = discard ? CM_ERR_IO : ex_h5_write_failed(file, "closing");
    H5Eclear2(H5E_DEFAULT);
    return rc;
}

/* HDF5's signature (the HDF5 specification, "Format Signature"): at offset 0 in every file
 * hbsim writes; at 512, 1024, ... only in files with a user block, which are opened from disk. */
static const unsigned char h5_sig[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};

/* Open an in-memory copy of a whole file (HDF5's core driver with a file image, no backing
 * store): one open and one read of the file instead of the sec2 driver's many preads, its
 * file lock and H5Fis_hdf5's second open. -1 with the HDF5 stack set on failure. */
static hid_t open_image(const char *path, const void *buf, size_t len)
{
    /* the core driver refuses an image under the name of a file that exists ("file already
     * exists", H5FDcore.c): name it below the regular file path, which cannot exist */
    char name[4200];
    if (snprintf(name, sizeof name, "%s/.image", path) >= (int)sizeof name) return H5I_INVALID_HID;
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    hid_t f = H5I_INVALID_HID;
    if (fapl >= 0 && H5Pset_fapl_core(fapl, 64u << 10, 0) >= 0 &&
        H5Pset_file_image(fapl, (void *)buf, len) >= 0)
        f = H5Fopen(name, H5F_ACC_RDONLY, fapl);
    if (fapl >= 0) H5Pclose(fapl);
    return f;
}

int ex_h5_open_ro(const char *path, hid_t *out)
{
    ex_h5_init();
    *out = H5I_INVALID_HID;
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) CM_FAIL(CM_ERR_IO, "cannot open %s: %s", path, strerror(errno));
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        CM_FAIL(CM_ERR_IO, "cannot open %s: %s", path, strerror(e));
    }
    if (!S_ISREG(st.st_mode)) { close(fd); CM_FAIL(CM_ERR_IO, "%s is not a regular file", path); }
    /* small files (every exchange file, state and SAV of the scenes measured) are read
     * whole and opened in memory; a large results series is opened from disk */
    unsigned char *img = NULL;
    size_t len = (size_t)st.st_size;
    if (st.st_size >= 8 && st.st_size <= EX_H5_IMAGE_MAX) {
        img = malloc(len);
        size_t got = 0;
        while (img && got < len) {
            ssize_t k = read(fd, img + got, len - got);
            if (k < 0 && errno == EINTR) continue;
            if (k <= 0) break;
            got += (size_t)k;
        }
        if (img && got != len) { free(img); img = NULL; }   /* changed under us: from disk */
        if (img && memcmp(img, h5_sig, 8) != 0) { free(img); img = NULL; } /* a user block? */
    }
    close(fd);
    hid_t f = H5I_INVALID_HID;
    if (img) {
        f = open_image(path, img, len);
        free(img); /* H5Pset_file_image copied it */
        if (f < 0) {
            const char *d = ex_h5_detail();
            CM_FAIL(CM_ERR_FORMAT, "%s: truncated or damaged HDF5 file (%s)", path, d[0] ? d : "cannot open");
        }
        *out = f;
        return CM_OK;
    }
    htri_t is = H5Fis_hdf5(path);
    if (is == 0) {
        H5Eclear2(H5E_DEFAULT);
        CM_FAIL(CM_ERR_FORMAT, "%s: not an HDF5 file (no HDF5 signature)", path);
    }
    f = is > 0 ? H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT) : H5I_INVALID_HID;
    if (f < 0) {
        const char *d = ex_h5_detail();
        CM_FAIL(CM_ERR_FORMAT, "%s: truncated or damaged HDF5 file (%s)", path,
                d[0] ? d : "cannot open");
    }
    *out = f;
    return CM_OK;
}

hid_t ex_h5_create_mem(const char *path)
{
    ex_h5_init();
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    hid_t f = H5I_INVALID_HID;
    /* the core driver without a backing store: nothing touches the disk until the image is
     * written whole (ex_h5_take_image) */
    if (fapl >= 0 && H5Pset_fapl_core(fapl, 64u << 10, 0) >= 0)
        f = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    if (fapl >= 0) H5Pclose(fapl);
    return f;
}

int ex_h5_copy_image(hid_t f, const char *file, void **buf, size_t *len)
{
    *buf = NULL;
    *len = 0;
    if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) return ex_h5_write_failed(file, "flushing in memory");
    ssize_t n = H5Fget_file_image(f, NULL, 0);
    void *b = n > 0 ? malloc((size_t)n) : NULL;
    if (n <= 0 || !b || H5Fget_file_image(f, b, (size_t)n) != n) {
        int rc = b || n <= 0 ? ex_h5_write_failed(file, "taking its image")
                             : cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory writing %s", file);
        free(b);
        return rc;
    }
    *buf = b;
    *len = (size_t)n;
    return CM_OK;
}

int ex_h5_take_image(hid_t f, const char *file, void **buf, size_t *len)
{
    *buf = NULL;
    *len = 0;
    int rc = CM_OK;
    if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) rc = ex_h5_write_failed(file, "flushing in memory");
    ssize_t n = rc == CM_OK ? H5Fget_file_image(f, NULL, 0) : -1;
    void *b = n > 0 ? malloc((size_t)n) : NULL;
    if (rc == CM_OK && (n <= 0 || !b || H5Fget_file_image(f, b, (size_t)n) != n)) {
        rc = b || n <= 0 ? ex_h5_write_failed(file, "taking its image")
                         : cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory writing %s", file);
    }
    if (H5Fclose(f) < 0 && rc == CM_OK) rc = ex_h5_write_failed(file, "closing in memory");
    H5Eclear2(H5E_DEFAULT);
    if (rc != CM_OK) { free(b); return rc; }
    *buf = b;
    *len = (size_t)n;
    return CM_OK;
}

int ex_h5_exists(hid_t loc, const char *path)
{
    char buf[1024];
    if (snprintf(buf, sizeof buf, "%s", path) >= (int)sizeof buf) return 0;
    if (strcmp(buf, "/") == 0) return 1;
    /* H5Lexists needs every intermediate link to exist: test prefixes in turn. */
    for (char *p = buf + 1; ; p++) {
        if (*p == '/' || *p == '\0') {
            char c = *p;
            *p = '\0';
            htri_t e = H5Lexists(loc, buf, H5P_DEFAULT);
            if (e <= 0) { H5Eclear2(H5E_DEFAULT); return 0; }
            if (c == '\0') break;
            *p = c;
        }
    }
    htri_t o = H5Oexists_by_name(loc, path, H5P_DEFAULT);
    if (o <= 0) { H5Eclear2(H5E_DEFAULT); return 0; }
    return 1;
}

/* ---- attributes ---------------------------------------------------------------- */

/* buf written to the attribute a (created or opened: < 0 when that failed), then closed. */
static int attr_write(hid_t a, const char *file, const char *name, hid_t mtype, const void *buf)
{
    herr_t w = a >= 0 ? H5Awrite(a, mtype, buf) : -1;
    if (a >= 0) H5Aclose(a);
    if (w < 0) {
        char what[160];
        snprintf(what, sizeof what, "attribute %s", name);
        return ex_h5_write_failed(file, what);
    }
    return CM_OK;
}

static int attr_put(hid_t obj, const char *file, const char *name, hid_t ftype, hid_t mtype,
                    hid_t space, const void *buf)
{
    if (H5Aexists(obj, name) > 0) H5Adelete(obj, name);
    return attr_write(H5Acreate2(obj, name, ftype, space, H5P_DEFAULT, H5P_DEFAULT), file, name, mtype, buf);
}

int ex_h5_attr_set_num(hid_t obj, const char *file, const char *name, hid_t mtype, const void *v)
{
    /* an attribute of the file's own making (a kept writer: exchange/writer.c), overwritten in
     * place: its type and shape stay, so the object header keeps its size */
    return attr_write(H5Aopen(obj, name, H5P_DEFAULT), file, name, mtype, v);
}

int ex_h5_attr_put_str(hid_t obj, const char *file, const char *name, const char *val)
{
    /* Fixed-length, NUL-terminated UTF-8 of exactly the string's size: the value lives in the
     * object header, so readers never touch HDF5's global heap (H5HG_read in 1.10.8 runs a
     * memcpy with overlapping buffers on a damaged heap: issue 10 (b)). */
    const char *p = val ? val : "";
    size_t len = strlen(p);
    if (len + 1 > EX_H5_STR_MAX)
        CM_FAIL(CM_ERR_INPUT, "%s: attribute %s: string of %zu bytes (at most %d)", file, name,
                len, EX_H5_STR_MAX - 1);
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, len + 1);
    H5Tset_strpad(t, H5T_STR_NULLTERM);
    H5Tset_cset(t, H5T_CSET_UTF8);
    hid_t s = H5Screate(H5S_SCALAR);
    int rc = attr_put(obj, file, name, t, t, s, p);
    H5Sclose(s);
    H5Tclose(t);
    return rc;
}

static int attr_put_num(hid_t obj, const char *file, const char *name, hid_t ft, hid_t mt,
                        const void *v, int n)
{
    hid_t s;
    if (n < 0) s = H5Screate(H5S_SCALAR);
    else { hsize_t d = (hsize_t)n; s = H5Screate_simple(1, &d, NULL); }
    int rc = attr_put(obj, file, name, ft, mt, s, v);
    H5Sclose(s);
    return rc;
}

int ex_h5_attr_put_i64(hid_t obj, const char *file, const char *name, int64_t v)
{
    return attr_put_num(obj, file, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &v, -1);
}

int ex_h5_attr_put_i32(hid_t obj, const char *file, const char *name, int32_t v)
{
    return attr_put_num(obj, file, name, H5T_STD_I32LE, H5T_NATIVE_INT32, &v, -1);
}

int ex_h5_attr_put_f64(hid_t obj, const char *file, const char *name, double v)
{
    return attr_put_num(obj, file, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v, -1);
}

int ex_h5_attr_put_i32v(hid_t obj, const char *file, const char *name, const int32_t *v, int n)
{
    return attr_put_num(obj, file, name, H5T_STD_I32LE, H5T_NATIVE_INT32, v, n);
}

/* Open attribute `name` of obj, checking its class; CM_ERR_FORMAT if absent/wrong. */
static int attr_open(hid_t obj, const char *file, const char *objpath, const char *name,
                     H5T_class_t want, hid_t *out, hssize_t *npoints)
{
    *out = H5I_INVALID_HID;
    htri_t e = H5Aexists(obj, name);
    if (e <= 0) {
        H5Eclear2(H5E_DEFAULT);
        CM_FAIL(CM_ERR_FORMAT, "%s: %s: attribute '%s' is missing", file, objpath, name);
    }
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    if (a < 0) {
        const char *d = ex_h5_detail();
        CM_FAIL(CM_ERR_FORMAT, "%s: %s: cannot open attribute '%s' (%s)", file, objpath, name, d);
    }
    hid_t t = H5Aget_type(a);
    H5T_class_t c = H5Tget_class(t);
    H5Tclose(t);
    hid_t s = H5Aget_space(a);
    hssize_t np = H5Sget_simple_extent_npoints(s);
    H5Sclose(s);
    int ok = (c == want) || (want == H5T_FLOAT && c == H5T_INTEGER);
    if (!ok) {
        H5Aclose(a);
        CM_FAIL(CM_ERR_FORMAT, "%s: %s: attribute '%s' has the wrong type (expected %s)", file,
                objpath, name,
                want == H5T_STRING ? "a string" : want == H5T_INTEGER ? "an integer" : "a number");
    }
    *out = a;
    if (npoints) *npoints = np;
    return CM_OK;
}

int ex_h5_attr_get_str(hid_t obj, const char *file, const char *objpath, const char *name,
                       char *buf, size_t n)
{
    hid_t a;
    hssize_t np;
    buf[0] = '\0';
    CM_TRY(attr_open(obj, file, objpath, name, H5T_STRING, &a, &np));
    hid_t ft = H5Aget_type(a);
    htri_t vl = ft >= 0 ? H5Tis_variable_str(ft) : -1;
    size_t sz = ft >= 0 ? H5Tget_size(ft) : 0;
    /* Only what our writer makes is read: one fixed-length string of a bounded size. A
     * variable-length string would be read through HDF5's global heap, which a damaged file
     * can make HDF5 1.10.8 misread (issue 10 (b)), so it is refused before any read. */
    const char *bad = np != 1                       ? "must be one string"
                      : vl != 0                     ? "is a variable-length string (hbsim writes "
                                                      "fixed-length ones: damaged or foreign file)"
                      : sz == 0 || sz > EX_H5_STR_MAX ? "has an implausible string size"
                                                      : NULL;
    if (bad) {
        if (ft >= 0) H5Tclose(ft);
        H5Aclose(a);
        H5Eclear2(H5E_DEFAULT);
        CM_FAIL(CM_ERR_FORMAT, "%s: %s: attribute '%s' %s", file, objpath, name, bad);
    }
    int rc = CM_OK;
    char *tmp = calloc(sz + 1, 1);
    hid_t mt = H5Tcopy(H5T_C_S1);
    H5Tset_size(mt, sz);
    H5Tset_strpad(mt, H5T_STR_NULLPAD);
    H5Tset_cset(mt, H5Tget_cset(ft));   /* HDF5 converts no string between character sets */
    if (!tmp || mt < 0 || H5Aread(a, mt, tmp) < 0) rc = -1;
    else snprintf(buf, n, "%s", tmp);
    if (mt >= 0) H5Tclose(mt);
    free(tmp);
    H5Tclose(ft);
    H5Aclose(a);
    if (rc != CM_OK) {
        const char *d = ex_h5_detail();
        CM_FAIL(CM_ERR_FORMAT, "%s: %s: cannot read attribute '%s' (%s)", file, objpath, name, d);
    }
    return CM_OK;
}

static int attr_get_num(hid_t obj, const char *file, const char *objpath, const char *name,
                        H5T_class_t cls, hid_t mt, void *v, int n)
{
    hid_t a;
    hssize_t np;
    CM_TRY(attr_open(obj, file, objpath, name, cls, &a, &np));
    if (np != n) {
        H5Aclose(a);
        CM_FAIL(CM_ERR_FORMAT, "%s: %s: attribute '%s' has %lld values, expected %d", file,
                objpath, name, (long long)np, n);
    }
    herr_t r = H5Aread(a, mt, v);
    H5Aclose(a);
    if (r < 0) {
        const char *d = ex_h5_detail();
        CM_FAIL(CM_ERR_FORMAT, "%s: %s: cannot read attribute '%s' (%s)", file, objpath, name, d);
    }
    return CM_OK;
}

int ex_h5_attr_get_i64(hid_t obj, const char *file, const char *objpath, const char *name,
                       int64_t *v)
{
    return attr_get_num(obj, file, objpath, name, H5T_INTEGER, H5T_NATIVE_INT64, v, 1);
}

int ex_h5_attr_get_f64(hid_t obj, const char *file, const char *objpath, const char *name,
                       double *v)
{
    return attr_get_num(obj, file, objpath, name, H5T_FLOAT, H5T_NATIVE_DOUBLE, v, 1);
}

int ex_h5_attr_get_i32v(hid_t obj, const char *file, const char *objpath, const char *name,
                        int32_t *v, int n)
{
    return attr_get_num(obj, file, objpath, name, H5T_INTEGER, H5T_NATIVE_INT32, v, n);
}

/* ---- datasets ------------------------------------------------------------------ */

int ex_h5_dset_info(hid_t loc, const char *file, const char *path, ex_dset_info *out)
{
    memset(out, 0, sizeof *out);
    hid_t d = H5Dopen2(loc, path, H5P_DEFAULT);
    if (d < 0) {
        const char *dt = ex_h5_detail();
        CM_FAIL(CM_ERR_FORMAT, "%s: cannot open dataset %s (%s)", file, path, dt);
    }
    hid_t t = H5Dget_type(d), s = H5Dget_space(d);
    out->cls = H5Tget_class(t);
    int rank = H5Sget_simple_extent_ndims(s);
    hsize_t dims[8] = {0};
    if (rank > 0 && rank <= 8) H5Sget_simple_extent_dims(s, dims, NULL);
    out->rank = rank;
    out->rows = rank >= 1 ? (int64_t)dims[0] : 1;
    out->cols = rank >= 2 ? (int64_t)dims[1] : 1;
    for (int i = 2; i < rank && i < 8; i++)
        out->cols = dims[i] && out->cols > INT64_MAX / (int64_t)dims[i] ? INT64_MAX
                                                                        : out->cols * (int64_t)dims[i];
    if (rank < 0 || rank > 8) out->rows = out->cols = -1;   /* not a simple dataspace */
    H5Tclose(t);
    H5Sclose(s);
    H5Dclose(d);
    return CM_OK;
}

int ex_h5_read_as_f64(hid_t loc, const char *file, const char *path, double **out,
                      ex_dset_info *info)
{
    *out = NULL;
    ex_dset_info in;
    CM_TRY(ex_h5_dset_info(loc, file, path, &in));
    hid_t d = H5Dopen2(loc, path, H5P_DEFAULT);
    hid_t ft = H5Dget_type(d);
    int nmemb = in.cls == H5T_COMPOUND ? H5Tget_nmembers(ft) : 0;
    if (in.cls != H5T_FLOAT && in.cls != H5T_INTEGER && !(in.cls == H5T_COMPOUND && nmemb > 0)) {
        H5Tclose(ft);
        H5Dclose(d);
        CM_FAIL(CM_ERR_FORMAT, "%s: dataset %s is not numeric", file, path);
    }
    if (in.cls == H5T_COMPOUND) { in.cols = nmemb; }
    /* Dimensions come from the file: bound them before allocating (a damaged file can claim
     * 2^60 rows). */
    if (in.rows < 0 || in.cols < 0 || in.rows > EX_MAX_ROWS || in.cols > 64 ||
        in.rows * in.cols > 16 * EX_MAX_ROWS) {
        H5Tclose(ft);
        H5Dclose(d);
        CM_FAIL(CM_ERR_FORMAT, "%s: dataset %s has an implausible shape (%lld x %lld)", file, path,
                (long long)in.rows, (long long)in.cols);
    }
    size_t count = (size_t)(in.rows * in.cols);
    double *buf = malloc((count ? count : 1) * sizeof *buf);
    if (!buf) { H5Tclose(ft); H5Dclose(d); CM_FAIL(CM_ERR_NOMEM, "out of memory reading %s", path); }
    herr_t r = 0;
    if (in.cls != H5T_COMPOUND) {
        if (count) r = H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
    } else {
        /* Read member by member as a one-member compound of double, then interleave. */
        double *col = malloc((in.rows ? (size_t)in.rows : 1) * sizeof *col);
        for (int m = 0; m < nmemb && r >= 0 && col; m++) {
            char *mn = H5Tget_member_name(ft, (unsigned)m);
            hid_t mt = H5Tcreate(H5T_COMPOUND, sizeof(double));
            H5Tinsert(mt, mn, 0, H5T_NATIVE_DOUBLE);
            if (in.rows) r = H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, col);
            for (int64_t i = 0; i < in.rows && r >= 0; i++) buf[i * nmemb + m] = col[i];
            H5Tclose(mt);
            H5free_memory(mn);
        }
        if (!col) r = -1;
        free(col);
    }
    H5Tclose(ft);
    H5Dclose(d);
    if (r < 0) {
        free(buf);
        const char *dt = ex_h5_detail();
        CM_FAIL(CM_ERR_FORMAT, "%s: cannot read dataset %s (%s)", file, path,
                dt[0] ? dt : "read failed");
    }
    *out = buf;
    if (info) *info = in;
    return CM_OK;
}

static int write_field(hid_t g, const char *file, const char *gpath, const ex_field_desc *f, const void *data,
                       int64_t n_rows, cm_fault *fault, int reserve);

int ex_h5_check_field_values(const char *file, const ex_field_desc *f, const void *data, int64_t n_rows)
{
    size_t count = (size_t)n_rows * (size_t)f->ncomp;
    if (f->dtype == EX_FLOAT64 && data) {
        const double *v = data;
        for (size_t i = 0; i < count; i++)
            if (!isfinite(v[i]))
                CM_FAIL(CM_ERR_NUMERIC, "%s: field '%s': non-finite value %g at row %zu", file,
                        f->name, v[i], i / (size_t)f->ncomp);
    }
    if (count && !data) CM_FAIL(CM_ERR_INPUT, "%s: field '%s': no data", file, f->name);
    return CM_OK;
}

int ex_h5_write_field(hid_t g, const char *file, const char *gpath, const ex_field_desc *f,
                      const void *data, int64_t n_rows, cm_fault *fault)
{
    return write_field(g, file, gpath, f, data, n_rows, fault, 1);
}

int ex_h5_write_field_mem(hid_t g, const char *file, const char *gpath, const ex_field_desc *f,
                          const void *data, int64_t n_rows, cm_fault *fault)
{
    return write_field(g, file, gpath, f, data, n_rows, fault, 0);
}

static int write_field(hid_t g, const char *file, const char *gpath, const ex_field_desc *f, const void *data,
                       int64_t n_rows, cm_fault *fault, int reserve)
{
    if (n_rows < 0) CM_FAIL(CM_ERR_INPUT, "%s: field '%s': negative row count", file, f->name);
    if (H5Lexists(g, f->name, H5P_DEFAULT) > 0)
        CM_FAIL(CM_ERR_INPUT, "%s: field '%s' written twice (%s/%s)", file, f->name, gpath,
                f->name);
    H5Eclear2(H5E_DEFAULT);
    size_t count = (size_t)n_rows * (size_t)f->ncomp;
    CM_TRY(ex_h5_check_field_values(file, f, data, n_rows));
    if (reserve) CM_TRY(ex_h5_reserve(g, file, (uint64_t)count * 8 + 8192));
    hsize_t dims[2] = {(hsize_t)n_rows, (hsize_t)f->ncomp};
    hid_t s = H5Screate_simple(f->ncomp > 1 ? 2 : 1, dims, NULL);
    hid_t ft = f->dtype == EX_INT32 ? H5T_STD_I32LE : H5T_IEEE_F64LE;
    hid_t mt = f->dtype == EX_INT32 ? H5T_NATIVE_INT32 : H5T_NATIVE_DOUBLE;
    hid_t d = H5Dcreate2(g, f->name, ft, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Sclose(s);
    if (d < 0) {
        char what[512];
        snprintf(what, sizeof what, "creating dataset %s/%s", gpath, f->name);
        return ex_h5_write_failed(file, what);
    }
    int injected = cm_fault_hit(fault, "h5write");
    herr_t w = injected ? -1 : (count ? H5Dwrite(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : 0);
    int rc = CM_OK;
    if (w < 0) {
        char what[512];
        snprintf(what, sizeof what, "field '%s', %s/%s", f->name, gpath, f->name);
        if (!injected) rc = ex_h5_write_failed(file, what);
        H5Dclose(d);
        if (injected)
            CM_FAIL(CM_ERR_IO, "cannot write %s: injected fault (%s)", file, what);
        return rc;
    }
    if (rc == CM_OK) rc = ex_h5_attr_put_str(d, file, "units", f->units);
    if (rc == CM_OK) rc = ex_h5_attr_put_str(d, file, "location", ex_location_name(f->location));
    if (rc == CM_OK && f->ncomp > 1) rc = ex_h5_attr_put_str(d, file, "components", f->components);
    if (rc == CM_OK) rc = ex_h5_attr_put_str(d, file, "description", f->description);
    H5Dclose(d);
    return rc;
}

int ex_h5_read_field(hid_t g, const char *file, const char *gpath, const ex_field_desc *f,
                     void *out, int64_t n_rows)
{
    const char *loc = ex_location_name(f->location);
    if (H5Lexists(g, f->name, H5P_DEFAULT) <= 0) {
        H5Eclear2(H5E_DEFAULT);
        CM_FAIL(CM_ERR_FORMAT, "%s: field '%s' is missing (no dataset %s/%s)", file, f->name,
                gpath, f->name);
    }
    ex_dset_info in;
    CM_TRY(ex_h5_dset_info(g, file, f->name, &in));
    H5T_class_t want = f->dtype == EX_INT32 ? H5T_INTEGER : H5T_FLOAT;
    if (in.cls != want)
        CM_FAIL(CM_ERR_FORMAT, "%s: field '%s' (%s/%s) has the wrong type (expected %s)", file,
                f->name, gpath, f->name, f->dtype == EX_INT32 ? "integer" : "float64");
    int want_rank = f->ncomp > 1 ? 2 : 1;
    if (in.rank != want_rank || (f->ncomp > 1 && in.cols != f->ncomp))
        CM_FAIL(CM_ERR_FORMAT, "%s: field '%s' (%s/%s) has shape rank %d x %lld components, "
                "expected %d component(s)", file, f->name, gpath, f->name, in.rank,
                (long long)in.cols, f->ncomp);
    if (in.rows != n_rows)
        CM_FAIL(CM_ERR_FORMAT, "%s: field '%s' (%s/%s) has %lld rows, expected %lld (%s count)",
                file, f->name, gpath, f->name, (long long)in.rows, (long long)n_rows, loc);
    hid_t d = H5Dopen2(g, f->name, H5P_DEFAULT);
    char units[128], where[512], sloc[32];
    snprintf(where, sizeof where, "%s/%s", gpath, f->name);
    int rc = ex_h5_attr_get_str(d, file, where, "units", units, sizeof units);
    if (rc == CM_OK && strcmp(units, f->units) != 0)
        rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_FORMAT,
                             "%s: field '%s' (%s) has units '%s', expected '%s'", file, f->name,
                             where, units, f->units);
    if (rc == CM_OK) rc = ex_h5_attr_get_str(d, file, where, "location", sloc, sizeof sloc);
    if (rc == CM_OK && strcmp(sloc, loc) != 0)
        rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_FORMAT,
                             "%s: field '%s' (%s) has location '%s', expected '%s'", file,
                             f->name, where, sloc, loc);
    if (rc == CM_OK && n_rows > 0) {
        hid_t mt = f->dtype == EX_INT32 ? H5T_NATIVE_INT32 : H5T_NATIVE_DOUBLE;
        if (H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0) {
            const char *dt = ex_h5_detail();
            rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_FORMAT,
                                 "%s: cannot read field '%s' (%s): %s", file, f->name, where,
                                 dt[0] ? dt : "read failed");
        }
    }
    /* Finite and physically plausible (schema.h): what every reader of the field relies on. */
    if (rc == CM_OK) {
        char pre[32] = "";
        long long st;
        if (sscanf(gpath, "/steps/%lld", &st) == 1) snprintf(pre, sizeof pre, "step %lld: ", st);
        rc = ex_schema_check_values(file, pre, f, out, n_rows);
    }
    H5Dclose(d);
    return rc;
}

/* ---- listing ------------------------------------------------------------------- */

typedef struct { char **names; int count, cap, want_groups; int nomem; } list_ctx;

static herr_t list_cb(hid_t g, const char *name, const H5L_info_t *info, void *data)
{
    (void)info;
    list_ctx *c = data;
    H5O_info_t oi;
    if (H5Oget_info_by_name(g, name, &oi, H5P_DEFAULT) < 0) return 0;
    int is_group = oi.type == H5O_TYPE_GROUP, is_dset = oi.type == H5O_TYPE_DATASET;
    if (!(c->want_groups ? is_group : is_dset)) return 0;
    if (c->count == c->cap) {
        int nc = c->cap ? 2 * c->cap : 16;
        char **nn = realloc(c->names, (size_t)nc * sizeof *nn);
        if (!nn) { c->nomem = 1; return -1; }
        c->names = nn;
        c->cap = nc;
    }
    c->names[c->count] = strdup(name);
    if (!c->names[c->count]) { c->nomem = 1; return -1; }
    c->count++;
    return 0;
}

int ex_h5_list(hid_t loc, const char *file, const char *gpath, int want_groups,
               char ***names, int *count)
{
    *names = NULL;
    *count = 0;
    if (!ex_h5_exists(loc, gpath)) return CM_OK;
    list_ctx c = {NULL, 0, 0, want_groups, 0};
    hid_t g = H5Gopen2(loc, gpath, H5P_DEFAULT);
    if (g < 0) {
        const char *d = ex_h5_detail();
        CM_FAIL(CM_ERR_FORMAT, "%s: %s is not a group (%s)", file, gpath, d);
    }
    /* Name order (not creation order): listings and diffs are then deterministic. */
    herr_t r = H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, NULL, list_cb, &c);
    H5Gclose(g);
    if (c.nomem) { ex_names_free(c.names, c.count); CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
    if (r < 0) {
        ex_names_free(c.names, c.count);
        const char *d = ex_h5_detail();
        CM_FAIL(CM_ERR_FORMAT, "%s: cannot list %s (%s)", file, gpath, d);
    }
    *names = c.names;
    *count = c.count;
    return CM_OK;
}

void ex_names_free(char **names, int count)
{
    if (!names) return;
    for (int i = 0; i < count; i++) free(names[i]);
    free(names);
}

/* Create the folder that will hold path (so callers need not mkdir run layouts). */
int ex_mkdir_parent(const char *path)
{
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", path);
    char *d = dirname(buf);
    if (strcmp(d, ".") == 0 || strcmp(d, "/") == 0) return CM_OK;
    return cm_mkdir_p(d);
}
