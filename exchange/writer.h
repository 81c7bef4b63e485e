/*
 * writer.h - write one exchange file (one direction of one coupling call).
 *
 * Contract: an exchange file is immutable once published. ex_writer_open() starts the file
 * in memory (creating the folder of path if needed) with the root header; ex_writer_put*() add one registered field each, checked against the
 * registry (location, component count, storage type) and against the header's row count
 * (n_cells or n_nodes); ex_writer_commit() closes the HDF5 file (checked), writes its
 * image whole to "<path>.tmp.<pid>" in the same folder, fsyncs it (when durable) and
 * renames it to <path>. ex_writer_abort() removes the temporary. Both free the writer.
 * After any failed put the writer is poisoned: commit then aborts and returns the error,
 * so a half-written file never appears under the final name, and an older file there
 * survives. Fault site "h5write" (one hit per put) of the table in io.
 * Owner: the caller owns the ex_writer until commit/abort.
 */
#ifndef EX_WRITER_H
#define EX_WRITER_H

#include <stdint.h>
#include "common/fsutil.h"
#include "exchange/header.h"

typedef struct ex_writer ex_writer;

/* Start writing path with header h (validated: CM_ERR_INPUT on bad values). io: the
 * commit's durability and the fault table (common/fsutil.h; copied; NULL: durable, none). */
int ex_writer_open(const char *path, const ex_header *h, const cm_io *io, ex_writer **out);

/* Write float64 field `name`: n_rows rows of ncomp values (row-major). n_rows must equal
 * the header's n_cells or n_nodes for the field's location (CM_ERR_INPUT otherwise);
 * values must be finite (CM_ERR_NUMERIC). I/O failure -> CM_ERR_IO. */
int ex_writer_put(ex_writer *w, const char *name, const double *values, int64_t n_rows);

/* Same for an integer (EX_INT32) field. */
int ex_writer_put_int(ex_writer *w, const char *name, const int32_t *values, int64_t n_rows);

/* Publish (close, fsync, rename) and free w. CM_ERR_IO if any step fails (nothing is then
 * left under either name). w may not be used afterwards. */
int ex_writer_commit(ex_writer *w);

/* Discard the temporary and free w (accepts NULL). */
void ex_writer_abort(ex_writer *w);

/* A file kept open in memory from one commit to the next (the coupler's exchange files of
 * one kind, one a step, all of one layout): ex_writer_open_kept(k, ...) with the names of
 * the fields that will be put, in order. When k holds a file of that layout (the header's
 * kind, producer, scene, scheme, stress_sign, n_cells, n_nodes and those fields), the
 * writer overwrites its root's step, iteration, time_s and dt_s and, put by put, its
 * datasets, and commit publishes its image (no new HDF5 file: H5Fcreate's set-up is most of
 * a small file's cost); else it makes a new file as ex_writer_open does and k keeps it after
 * the commit. The puts are checked as ever (rows, finite values, the fault site); a put out
 * of the layout's order, or a commit with fields missing, is an error (CM_ERR_INTERNAL). A
 * failed put, commit or abort drops the kept file. k NULL: ex_writer_open. */
typedef struct ex_writer_keep ex_writer_keep;
int ex_writer_keep_create(ex_writer_keep **out);
void ex_writer_keep_free(ex_writer_keep *k);
int ex_writer_open_kept(ex_writer_keep *k, const char *path, const ex_header *h, const cm_io *io, int nf,
                        const char *const *names, ex_writer **out);

/* The temporary file name commit writes (for tests and messages; it exists only inside
 * commit). */
const char *ex_writer_tmpname(const ex_writer *w);

#endif
