/*
 * fsutil.h - file-system helpers: recursive mkdir, atomic publish of a file,
 * whole-file reads, path joins, wall clock.
 *
 * Atomic publish (shared/research/ecosystem.md §1.6): a writer creates
 * "<final>.tmp.<pid>" in the same folder, writes and closes it, then calls
 * cm_atomic_commit(), which fsyncs the file, renames it over the final name and
 * fsyncs the folder. A failed writer calls cm_atomic_abort(), which unlinks the
 * temporary, so no reader ever sees a half-written file under the final name.
 * Fault sites: "fsync", "rename".
 *
 * Atomic is not durable. The rename alone is what keeps readers and a killed process safe:
 * after SIGKILL (of the writer, a child, the coupler) the page cache still holds every
 * renamed file, so a resumed run sees either the old or the new file, never half of one.
 * The two fsyncs only protect against a power loss or kernel crash, and each costs ~1 ms
 * on this project's disks (a coupled run published ~3000 files a run: seconds). So:
 *   cm_atomic_publish()   temporary + rename, no fsync: for files nothing is resumed from
 *                         (per-iteration exchange files, summaries, candidate states);
 *   cm_atomic_commit()    + fsync of the file and its folder: for the commit record and
 *                         what it names (progress.json, the accepted flow state and SAV,
 *                         the mech_to_flow file the next step starts from, history.csv);
 *   cm_make_durable()     the fsyncs alone, for a file published earlier (by this process
 *                         or a child) that has just become part of the commit: the coupler
 *                         syncs a step's accepted files before it writes progress.json at a
 *                         durable checkpoint (every checkpoint_interval_s of wall, the last
 *                         step; the steps between commit by rename only: coupler/cp_rundir.h).
 * Writers below the program (the exchange library, the JSON writer, flowsim's restart
 * file) call cm_atomic_commit() with the cm_io options their caller passed down: a program
 * whose files are all candidates that its caller makes durable when it accepts them
 * (`flowsim step --no-sync`, `mechsim batch --no-sync`, the coupler's Aitken-relaxed
 * copies) passes durable = 0, and cm_atomic_commit() then publishes as cm_atomic_publish()
 * does. The same options carry the program's fault-injection table (common/fault.h). No
 * process-wide switch: the options are the caller's.
 */
#ifndef CM_FSUTIL_H
#define CM_FSUTIL_H

#include <stddef.h>

#include "fault.h"

/* A writer's options, owned by the program and passed down to every writer. A NULL
 * `const cm_io *` means { durable = 1, fault = NULL }: fsync at commit, no injected faults. */
typedef struct {
    int durable;        /* 1: commits fsync the file and its folder; 0: rename only */
    cm_fault *fault;    /* fault-injection table (tests; common/fault.h), NULL: none */
} cm_io;

static inline int cm_io_durable(const cm_io *io) { return !io || io->durable; }
static inline cm_fault *cm_io_fault(const cm_io *io) { return io ? io->fault : NULL; }

/* mkdir -p; CM_ERR_IO with the path on failure. */
int cm_mkdir_p(const char *path);

/* Temporary name for final path: writes "<final>.tmp.<pid>" into tmp (size n). */
int cm_atomic_tmpname(const char *final_path, char *tmp, size_t n);

/* fsync tmp, rename tmp -> final, fsync the folder (no fsyncs when io is not durable).
 * On failure unlinks tmp. Fault sites "fsync", "rename" (io's table). */
int cm_atomic_commit(const char *tmp, const char *final_path, const cm_io *io);

/* rename tmp -> final only: atomic for every reader, not durable against power loss. On
 * failure unlinks tmp. Fault site "rename". */
int cm_atomic_publish(const char *tmp, const char *final_path, const cm_io *io);

/* fsync an existing file and its folder (fault site "fsync"); CM_ERR_IO on failure. */
int cm_make_durable(const char *path, const cm_io *io);
/* Make the published files paths[0..n) (n <= 16) durable together: the write-back of all
 * started at once, then each fsynced (fault site "fsync" each), then every distinct folder
 * among theirs and dirs[0..nd) (nd <= 8, e.g. new folders up the tree) fsynced once (best
 * effort). One journal commit for a step's files instead of one per file and folder.
 * CM_ERR_IO naming the first file that cannot be flushed. */
int cm_make_durable_all(const char *const *paths, int n, const char *const *dirs, int nd, const cm_io *io);
/* fsync a folder (best effort: some file systems refuse; returns 0 or -1). */
int cm_sync_dir(const char *dir);

/* Remove a temporary after a failed write (ignores a missing file). */
void cm_atomic_abort(const char *tmp);

/* Read a whole file into a NUL-terminated malloc'ed buffer (caller frees). */
int cm_read_file(const char *path, char **out, size_t *len);

/* Write a whole buffer atomically (cm_atomic_commit with io). Fault site "write". */
int cm_write_file_atomic(const char *path, const char *data, size_t len, const cm_io *io);

/* 1 if path exists (file or folder). */
int cm_path_exists(const char *path);

/* Join a and b with one '/', into out (size n); CM_ERR_INPUT if too long. */
int cm_path_join(char *out, size_t n, const char *a, const char *b);

/* Monotonic wall clock in seconds. */
double cm_wall_s(void);

#endif
