/*
 * xblock.h - an exchange file's content in memory (its root header and its registry fields)
 * and the block's wire form, in which a persistent worker and the coupler pass a coupling
 * iteration's candidate over the worker's socket instead of through a file
 * ([coupling] keep_iterations = accepted; docs/architecture.md section 8).
 *
 * Contract:
 *  - A block holds what one flow_to_mech or mech_to_flow file holds: the header
 *    (exchange/header.h) and registry fields (exchange/fields.h), each with the header's row
 *    count for its location. ex_xblock_put*() check what ex_writer_put*() checks (registry,
 *    storage type, rows, finite values: exchange/writer.h), so a block is always a file
 *    exchange check would pass once written (ex_xblock_write_file(): the same file the
 *    program's own writer makes, through ex_writer).
 *  - Wire form (ex_xblock_encode): "HBXBLK" + two bytes of the block format version
 *    (EX_XBLOCK_VERSION), a byte-order mark, the schema version, the header's members as
 *    fixed-size fields, the field count, then per field its name (64 bytes), storage type,
 *    component count, rows and values (host byte order: both ends are one machine, the mark
 *    refuses any other), and last a 64-bit FNV-1a checksum of everything before it.
 *  - ex_xblock_decode() trusts nothing: length, magic, version, byte order, checksum,
 *    NUL-terminated strings, the header (ex_header_check; an exchange kind), the schema major
 *    (a newer minor is accepted, its unknown fields skipped as ex_reader skips them), each
 *    field's name (known, not twice), storage type, components and rows against the
 *    registry and the header, its values (exchange/schema.h ranges, as the reader checks
 *    them), the kind's required fields, and that the message ends where its last field does.
 *    Any failure is CM_ERR_FORMAT naming `what` (the message's origin) and the part at fault.
 *  - Owner: the caller frees a block with ex_xblock_free (NULL-safe). Pointers returned by
 *    ex_xblock_get*() and ex_xblock_field() point into the block.
 * What this module is not: it does no I/O but through ex_writer/ex_reader (the _file calls);
 * the framing of a block on the socket is exchange/cmdline.h's (ex_serve_frame_*).
 */
#ifndef EX_XBLOCK_H
#define EX_XBLOCK_H

#include <stddef.h>
#include <stdint.h>
#include "common/fsutil.h"
#include "exchange/fields.h"
#include "exchange/header.h"
#include "exchange/writer.h"

#define EX_XBLOCK_VERSION 1   /* the wire form's layout; bump when it changes */
#define EX_XBLOCK_MAX_FIELDS 256

typedef struct ex_xblock ex_xblock;

/* An empty block with header h (checked: ex_header_check, and an exchange kind). */
int ex_xblock_create(const ex_header *h, ex_xblock **out);
void ex_xblock_free(ex_xblock *b);
const ex_header *ex_xblock_header(const ex_xblock *b);

/* Add a registered field (a copy of n_rows x ncomp values); as ex_writer_put / _put_int. */
int ex_xblock_put(ex_xblock *b, const char *name, const double *values, int64_t n_rows);
int ex_xblock_put_int(ex_xblock *b, const char *name, const int32_t *values, int64_t n_rows);

/* Fields in the order they were put (decode: the message's order). */
int ex_xblock_nfields(const ex_xblock *b);
const ex_field_desc *ex_xblock_field(const ex_xblock *b, int i, const void **values, int64_t *n_rows);
int ex_xblock_has(const ex_xblock *b, const char *name);
/* The values of a float64 (int32) field, NULL when the block has no such field. */
const double *ex_xblock_get(const ex_xblock *b, const char *name);
const int32_t *ex_xblock_get_int(const ex_xblock *b, const char *name);

/* The wire form (malloc'ed, *len bytes) and back (see the contract). */
int ex_xblock_encode(const ex_xblock *b, char **buf, size_t *len);
int ex_xblock_decode(const char *buf, size_t len, const char *what, ex_xblock **out);

/* The block as an exchange file at path (ex_writer: atomic, io's durability and faults). */
int ex_xblock_write_file(const ex_xblock *b, const char *path, const cm_io *io);
/* The same through a kept writer (exchange/writer.h ex_writer_open_kept: the file of the
 * last call with the same layout overwritten in memory, not made again; keep NULL: as
 * ex_xblock_write_file). The file written is the same. */
int ex_xblock_write_file_kept(const ex_xblock *b, const char *path, const cm_io *io, ex_writer_keep *keep);
/* Every field of an exchange file (ex_reader's checks and the schema's ranges). */
int ex_xblock_read_file(const char *path, ex_xblock **out);

#endif
