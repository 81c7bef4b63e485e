/*
 * json.h - JSON for machine output and input (summary.json, progress.json).
 *
 * Writer: a streaming writer. Objects and arrays nest by begin/end calls; keys are given
 * for object members and NULL for array items. Non-finite numbers are written as null
 * (JSON has no NaN); finite ones with the fewest of 15-17 significant digits that read back
 * as the same double (round-trip exact). The text is built in memory, checked by the
 * reader below (well-formed JSON or nothing is written) and published atomically with
 * cm_json_write().
 *
 * Reader (cm_json_doc): parsed by Jansson (Debian's libjansson, a maintained parser; the
 * project's readers were hand-written scanners). Numbers go through strtod, so what the
 * writer wrote reads back bit for bit. Lookups take a path "a.b.c" that descends objects by
 * key (a key holding a dot is reached with cm_json_doc_each). Every failed lookup records a
 * message naming the document's source (file) and the path, and what was expected.
 */
#ifndef CM_JSON_H
#define CM_JSON_H

#include <stddef.h>

#include "fsutil.h"

typedef struct cm_json cm_json;

int cm_json_create(cm_json **out);
void cm_json_free(cm_json *j);
void cm_json_begin_object(cm_json *j, const char *key);
void cm_json_end_object(cm_json *j);
void cm_json_begin_array(cm_json *j, const char *key);
void cm_json_end_array(cm_json *j);
void cm_json_num(cm_json *j, const char *key, double v);
void cm_json_int(cm_json *j, const char *key, long v);
void cm_json_bool(cm_json *j, const char *key, int v);
void cm_json_null(cm_json *j, const char *key);
void cm_json_str(cm_json *j, const char *key, const char *v);
/* The text so far (valid JSON once every begin has its end). */
const char *cm_json_text(const cm_json *j);
/* CM_ERR_NOMEM if any append failed, CM_ERR_INTERNAL if nesting is unbalanced,
 * else publish to path atomically (temp + rename). */
int cm_json_write(const cm_json *j, const char *path, const cm_io *io);
/* The writer's own state, without parsing its text: CM_ERR_NOMEM if any append failed,
 * CM_ERR_INTERNAL if a begin has no end (or an end no begin), else CM_OK (the text is then
 * JSON: the writer escapes strings and prints only finite numbers, null, true, false). */
int cm_json_state(const cm_json *j);

/* ---- reader ---- */
typedef struct cm_json_doc cm_json_doc;

typedef enum {
    CM_JSON_MISSING = 0, CM_JSON_NULL, CM_JSON_BOOL, CM_JSON_INT, CM_JSON_REAL, CM_JSON_STR,
    CM_JSON_OBJECT, CM_JSON_ARRAY
} cm_json_type;

/* Parse len bytes of text (source: the name errors give, e.g. the file). CM_ERR_FORMAT with
 * source:line:column and Jansson's reason when the text is not JSON; CM_ERR_NOMEM. */
int cm_json_parse(const char *text, size_t len, const char *source, cm_json_doc **out);
/* Read and parse a file (CM_ERR_IO when it cannot be read). */
int cm_json_load(const char *path, cm_json_doc **out);
void cm_json_doc_free(cm_json_doc *d);
const char *cm_json_doc_source(const cm_json_doc *d);

/* The type at path ("" or NULL: the root); CM_JSON_MISSING when a step is absent. */
cm_json_type cm_json_doc_type(const cm_json_doc *d, const char *path);
/* A number (integer or real; null reads as NaN). CM_ERR_FORMAT: missing or not a number. */
int cm_json_doc_num(const cm_json_doc *d, const char *path, double *out);
/* An integer (a real with an integral value is accepted). */
int cm_json_doc_int(const cm_json_doc *d, const char *path, long *out);
int cm_json_doc_bool(const cm_json_doc *d, const char *path, int *out);
/* A string, valid while d lives. */
int cm_json_doc_str(const cm_json_doc *d, const char *path, const char **out);
/* Each member of the object at path, in the document's order: fn(ctx, key, type, number
 * (NaN unless a number), string (NULL unless a string)); a non-zero return stops the walk
 * and is returned. CM_ERR_FORMAT when path is not an object. */
typedef int (*cm_json_member_fn)(void *ctx, const char *key, cm_json_type t, double num, const char *str);
int cm_json_doc_each(const cm_json_doc *d, const char *path, cm_json_member_fn fn, void *ctx);
/* The member key of the object at path (a key that may hold dots). */
cm_json_type cm_json_doc_member(const cm_json_doc *d, const char *path, const char *key, double *num,
                                const char **str);

#endif
