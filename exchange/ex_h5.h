/*
 * ex_h5.h - HDF5-level helpers shared inside the exchange component only (h5util.c,
 * writer.c). Not for flowsim/mechsim/coupler: they use the public headers. It knows the
 * field registry (fields.h) and nothing above it, so header.c and mesh.c build on it.
 *
 * Every helper that can fail returns a cm_status and records a message naming the file
 * (`file`) and the object; HDF5's own error printing is switched off by ex_h5_init() and
 * its innermost message is appended as detail where it helps.
 */
#ifndef EX_H5_H
#define EX_H5_H

#include <hdf5.h>
#include <stddef.h>
#include <stdint.h>

#include "exchange/fields.h"

/* Switch HDF5's automatic error printing off (idempotent; call before any HDF5 use). */
void ex_h5_init(void);

/* The innermost message on HDF5's default error stack ("" if none); clears the stack.
 * Thread-local buffer, valid until the next call. */
const char *ex_h5_detail(void);

/* Open an existing file read-only. Missing -> CM_ERR_IO; not HDF5 -> CM_ERR_FORMAT
 * "not an HDF5 file"; HDF5 but unreadable -> CM_ERR_FORMAT "truncated or damaged". */
int ex_h5_open_ro(const char *path, hid_t *out);
/* Files up to this size are read whole and opened from memory by ex_h5_open_ro. */
#define EX_H5_IMAGE_MAX (64 << 20)

/* Create a file that lives in memory (HDF5's core driver, no backing store; path only names
 * it): -1 on failure (ex_h5_write_failed() gives the reason). Write it as any other, then
 * ex_h5_take_image(). Nothing of it reaches the disk before its image is written whole, so
 * a full disk never meets HDF5 half-way through a file (no ex_h5_reserve needed). */
hid_t ex_h5_create_mem(const char *path);
/* Flush and close the in-memory file f (every object in it closed) and hand back its bytes
 * (malloc'ed, caller frees): what H5Fcreate on disk would have left in the file. */
int ex_h5_take_image(hid_t f, const char *file, void **buf, size_t *len);
/* The same image, f left open (flushed) for more writes (a kept writer: exchange/writer.c). */
int ex_h5_copy_image(hid_t f, const char *file, void **buf, size_t *len);

/* Record CM_ERR_IO "cannot write FILE: REASON (WHAT)" for a failed HDF5 write and return it:
 * REASON is the OS's (strerror of the errno HDF5's driver saw, "No space left on device"),
 * else HDF5's innermost message. Clears the HDF5 error stack. */
int ex_h5_write_failed(const char *file, const char *what);

/* Reserve disk blocks for file (the file holding object obj) up to its current size + need +
 * EX_H5_RESERVE_MARGIN, so that HDF5's writes until the next reservation cannot meet a full
 * disk (a failed HDF5 flush leaves a file that can no longer be closed). A full disk is
 * reported here instead: CM_ERR_IO "cannot write FILE: No space left on device". A file
 * system without fallocate is not an error (nothing reserved). Call before every bulk write
 * and before the closing flush; the margin covers the metadata created in between. */
#define EX_H5_RESERVE_MARGIN (64u << 10)
int ex_h5_reserve(hid_t obj, const char *file, uint64_t need);

/* Release the reservation past the end of the closed file path (best effort). */
void ex_h5_unreserve(const char *path);

/* Close file f that we created. keep: flush first and report a failure (then the file is
 * treated as discarded). A discarded file (keep 0 or a failed flush) is closed with its
 * descriptor diverted to memory, so that the close cannot fail and leave HDF5 a half-closed
 * file to crash on at exit; the caller removes the temporary. All objects in f must be
 * closed before. CM_OK only when kept and flushed and closed cleanly; keep 0 records no
 * message (the caller's failure message stays). */
int ex_h5_close_written(hid_t f, const char *file, int keep);

/* 1 if every component of the relative or absolute link path exists under loc. */
int ex_h5_exists(hid_t loc, const char *path);

/* Attributes. `file` and `obj` (object path) only feed messages. Strings are stored as
 * fixed-length NUL-terminated UTF-8 of at most EX_H5_STR_MAX bytes (terminator included);
 * the reader refuses variable-length strings and larger sizes as a damaged file, so that no
 * read goes through HDF5's global heap. */
#define EX_H5_STR_MAX 4096
int ex_h5_attr_put_str(hid_t obj, const char *file, const char *name, const char *val);
int ex_h5_attr_put_i64(hid_t obj, const char *file, const char *name, int64_t v);
int ex_h5_attr_put_i32(hid_t obj, const char *file, const char *name, int32_t v);
int ex_h5_attr_put_f64(hid_t obj, const char *file, const char *name, double v);
/* Overwrite the value of obj's existing attribute name (same type and shape; mtype the
 * memory type of v). */
int ex_h5_attr_set_num(hid_t obj, const char *file, const char *name, hid_t mtype, const void *v);
int ex_h5_attr_put_i32v(hid_t obj, const char *file, const char *name, const int32_t *v, int n);
/* Missing or of the wrong class -> CM_ERR_FORMAT "FILE: OBJ: attribute NAME ...". */
int ex_h5_attr_get_str(hid_t obj, const char *file, const char *objpath, const char *name,
                       char *buf, size_t n);
int ex_h5_attr_get_i64(hid_t obj, const char *file, const char *objpath, const char *name,
                       int64_t *v);
int ex_h5_attr_get_f64(hid_t obj, const char *file, const char *objpath, const char *name,
                       double *v);
int ex_h5_attr_get_i32v(hid_t obj, const char *file, const char *objpath, const char *name,
                        int32_t *v, int n);

/* Shape and class of a dataset. */
typedef struct {
    int rank;            /* 1 or 2 (others reported as is) */
    int64_t rows;        /* dims[0] */
    int64_t cols;        /* dims[1], or 1 for rank 1 */
    H5T_class_t cls;     /* H5T_FLOAT, H5T_INTEGER, H5T_COMPOUND, ... */
} ex_dset_info;
int ex_h5_dset_info(hid_t loc, const char *file, const char *path, ex_dset_info *out);

/* Read a numeric dataset (any integer or float class, rank <= 2) as doubles into a
 * malloc'ed array of rows*cols (caller frees). Compound datasets: each member read as
 * double, row-major (rows x members). */
int ex_h5_read_as_f64(hid_t loc, const char *file, const char *path, double **out,
                      ex_dset_info *info);

/* Write field f as dataset `f->name` in group g (whose path is gpath, for messages):
 * shape (n_rows) or (n_rows, ncomp), attributes units/location/components/description.
 * data is double* for EX_FLOAT64 and int32_t* for EX_INT32. Non-finite values are
 * refused (CM_ERR_NUMERIC). Fault site "h5write" of the table fault (NULL: none; CM_ERR_IO
 * "injected fault"). */
typedef struct cm_fault cm_fault;
int ex_h5_write_field(hid_t g, const char *file, const char *gpath, const ex_field_desc *f,
                      const void *data, int64_t n_rows, cm_fault *fault);
/* The same for a file in memory (ex_h5_create_mem): no disk blocks to reserve, so the
 * reservation's property-list queries (~57k instructions a field, callgrind) are skipped. */
int ex_h5_write_field_mem(hid_t g, const char *file, const char *gpath, const ex_field_desc *f,
                          const void *data, int64_t n_rows, cm_fault *fault);
/* The values a field is given, checked as a write checks them: finite (CM_ERR_NUMERIC naming
 * the row), present when there are rows (CM_ERR_INPUT). */
int ex_h5_check_field_values(const char *file, const ex_field_desc *f, const void *data, int64_t n_rows);

/* Read field f from group g, checking presence, class, rank, rows == n_rows, ncomp,
 * `units` and `location` against the registry. CM_ERR_FORMAT naming file and field. */
int ex_h5_read_field(hid_t g, const char *file, const char *gpath, const ex_field_desc *f,
                     void *out, int64_t n_rows);

/* Names of the datasets directly inside group `gpath` of loc (sorted by name). Returns a
 * malloc'ed array of malloc'ed strings; free with ex_names_free. Missing group -> 0 names. */
int ex_h5_list(hid_t loc, const char *file, const char *gpath, int want_groups,
               char ***names, int *count);
void ex_names_free(char **names, int count);

/* mkdir -p of the folder holding path (no-op for a bare file name). */
int ex_mkdir_parent(const char *path);

#endif
