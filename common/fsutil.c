/* fsutil.c - see fsutil.h. POSIX only. */
#define _GNU_SOURCE /* sync_file_range */
#include "fsutil.h"
#include "status.h"
#include "fault.h"

#include <errno.h>
#include <fcntl.h>
#include <libgen.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

int cm_mkdir_p(const char *path)
{
    char buf[4096];
    if (snprintf(buf, sizeof buf, "%s", path) >= (int)sizeof buf)
        CM_FAIL(CM_ERR_INPUT, "path too long: %s", path);
    /* the leaf first: its parent mostly exists (a run's step folders), one call instead of
     * one a component and a stat */
    if (mkdir(buf, 0777) == 0) return CM_OK;
    if (errno != ENOENT && errno != EEXIST)
        CM_FAIL(CM_ERR_IO, "cannot create folder %s: %s", buf, strerror(errno));
    const int parents = errno == ENOENT; /* else it exists: is it a folder? (below) */
    for (char *p = buf + 1; parents && *p; p++) {
        if (*p != '/') continue;
        *p = '\0';
        if (mkdir(buf, 0777) != 0 && errno != EEXIST)
            CM_FAIL(CM_ERR_IO, "cannot create folder %s: %s", buf, strerror(errno));
        *p = '/';
    }
    if (mkdir(buf, 0777) != 0 && errno != EEXIST)
        CM_FAIL(CM_ERR_IO, "cannot create folder %s: %s", buf, strerror(errno));
    struct stat st;
    if (stat(buf, &st) != 0 || !S_ISDIR(st.st_mode))
        CM_FAIL(CM_ERR_IO, "%s exists and is not a folder", buf);
    return CM_OK;
}

int cm_atomic_tmpname(const char *final_path, char *tmp, size_t n)
{
    if (snprintf(tmp, n, "%s.tmp.%ld", final_path, (long)getpid()) >= (int)n)
        CM_FAIL(CM_ERR_INPUT, "path too long: %s", final_path);
    return CM_OK;
}

static int fsync_path(const char *path, int dir)
{
    int fd = open(path, dir ? O_RDONLY | O_DIRECTORY : O_RDONLY);
    if (fd < 0) return -1;
    int rc = fsync(fd);
    close(fd);
    return rc;
}

int cm_sync_dir(const char *dir) { return fsync_path(dir, 1); }

static void sync_parent(const char *path)
{
    char dbuf[4096];
    snprintf(dbuf, sizeof dbuf, "%s", path);
    (void)fsync_path(dirname(dbuf), 1); /* best effort: some file systems refuse */
}

int cm_make_durable(const char *path, const cm_io *io)
{
    errno = 0;
    if (cm_fault_hit(cm_io_fault(io), "fsync") || fsync_path(path, 0) != 0)
        CM_FAIL(CM_ERR_IO, "cannot flush %s: %s", path, errno ? strerror(errno) : "injected fault");
    sync_parent(path);
    return CM_OK;
}

int cm_make_durable_all(const char *const *paths, int n, const char *const *dirs, int nd, const cm_io *io)
{
    enum { MAXF = 16, MAXD = 24 };
    if (n > MAXF || nd > MAXD - MAXF) CM_FAIL(CM_ERR_INTERNAL, "cm_make_durable_all: %d files, %d folders", n, nd);
    int fd[MAXF];
    for (int i = 0; i < n; i++) {
        fd[i] = open(paths[i], O_RDONLY | O_CLOEXEC);
        /* the write-back of every file starts now, so the first fsync's journal commit
         * carries all of them and the later fsyncs find their data on disk */
#ifdef SYNC_FILE_RANGE_WRITE
        if (fd[i] >= 0) (void)sync_file_range(fd[i], 0, 0, SYNC_FILE_RANGE_WRITE);
#endif
    }
    int rc = CM_OK;
    for (int i = 0; i < n; i++) {
        errno = 0;
        if (rc == CM_OK && (fd[i] < 0 || cm_fault_hit(cm_io_fault(io), "fsync") || fsync(fd[i]) != 0))
            rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_IO, "cannot flush %s: %s", paths[i],
                                 errno ? strerror(errno) : "injected fault");
        if (fd[i] >= 0) close(fd[i]);
    }
    if (rc != CM_OK) return rc;
    /* each folder once: the files' own, then the caller's (new folders up the tree) */
    char d[MAXD][4096];
    int m = 0;
    for (int i = 0; i < n + nd; i++) {
        char buf[4096];
        if (i < n) {
            /* dirname() works in place: printing its result into the same buffer was an
             * overlapping snprintf that left "" (every file's folder went unsynced) */
            char tmp[4096];
            snprintf(tmp, sizeof tmp, "%s", paths[i]);
            snprintf(buf, sizeof buf, "%s", dirname(tmp));
        } else snprintf(buf, sizeof buf, "%s", dirs[i - n]);
        int seen = 0;
        for (int j = 0; j < m && !seen; j++) seen = !strcmp(d[j], buf);
        if (!seen && m < MAXD) { snprintf(d[m], sizeof d[m], "%s", buf); m++; }
    }
    for (int j = 0; j < m; j++) (void)fsync_path(d[j], 1); /* best effort, as cm_sync_dir */
    return CM_OK;
}

int cm_atomic_publish(const char *tmp, const char *final_path, const cm_io *io)
{
    errno = 0;
    if (cm_fault_hit(cm_io_fault(io), "rename") || rename(tmp, final_path) != 0) {
        int e = errno;
        cm_atomic_abort(tmp);
        CM_FAIL(CM_ERR_IO, "cannot rename %s to %s: %s", tmp, final_path,
                e ? strerror(e) : "injected fault");
    }
    return CM_OK;
}

int cm_atomic_commit(const char *tmp, const char *final_path, const cm_io *io)
{
    if (!cm_io_durable(io)) return cm_atomic_publish(tmp, final_path, io);
    errno = 0;
    if (cm_fault_hit(cm_io_fault(io), "fsync") || fsync_path(tmp, 0) != 0) {
        cm_atomic_abort(tmp);
        CM_FAIL(CM_ERR_IO, "cannot flush %s: %s", tmp, errno ? strerror(errno) : "injected fault");
    }
    CM_TRY(cm_atomic_publish(tmp, final_path, io));
    sync_parent(final_path);
    return CM_OK;
}

void cm_atomic_abort(const char *tmp)
{
    if (tmp && *tmp) (void)unlink(tmp);
}

int cm_read_file(const char *path, char **out, size_t *len)
{
    *out = NULL;
    FILE *f = fopen(path, "rb");
    if (!f) CM_FAIL(CM_ERR_IO, "cannot open %s: %s", path, strerror(errno));
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    if (!buf) { fclose(f); CM_FAIL(CM_ERR_NOMEM, "out of memory reading %s", path); }
    for (;;) {
        if (n + 1 >= cap) {
            char *nb = realloc(buf, cap * 2);
            if (!nb) { free(buf); fclose(f); CM_FAIL(CM_ERR_NOMEM, "out of memory reading %s", path); }
            buf = nb;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - n - 1, f);
        n += got;
        if (got == 0) break;
    }
    int err = ferror(f);
    fclose(f);
    if (err) { free(buf); CM_FAIL(CM_ERR_IO, "cannot read %s", path); }
    buf[n] = '\0';
    *out = buf;
    if (len) *len = n;
    return CM_OK;
}

int cm_write_file_atomic(const char *path, const char *data, size_t len, const cm_io *io)
{
    char tmp[4096];
    CM_TRY(cm_atomic_tmpname(path, tmp, sizeof tmp));
    FILE *f = fopen(tmp, "wb");
    if (!f) CM_FAIL(CM_ERR_IO, "cannot create %s: %s", tmp, strerror(errno));
    errno = 0;
    size_t put = fwrite(data, 1, len, f);
    int e = put != len ? errno : 0;
    if (fclose(f) != 0 && !e) e = errno ? errno : EIO;
    int injected = cm_fault_hit(cm_io_fault(io), "write");
    if (e || put != len || injected) {
        cm_atomic_abort(tmp);
        CM_FAIL(CM_ERR_IO, "cannot write %s: %s", tmp, injected && !e ? "injected fault" : strerror(e ? e : EIO));
    }
    return cm_atomic_commit(tmp, path, io);
}

int cm_path_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

int cm_path_join(char *out, size_t n, const char *a, const char *b)
{
    size_t la = strlen(a);
    const char *sep = (la > 0 && a[la - 1] == '/') ? "" : "/";
    if (snprintf(out, n, "%s%s%s", a, sep, b) >= (int)n)
        CM_FAIL(CM_ERR_INPUT, "path too long: %s/%s", a, b);
    return CM_OK;
}

double cm_wall_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
