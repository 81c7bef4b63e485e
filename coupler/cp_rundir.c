/* cp_rundir.c - the run folder: lock, progress.json, history.csv, resume checks, commit
 * and back-to-commit (see cp_rundir.h). */
#include "coupler/cp_text.h"
#include "coupler/cp_rundir.h"
#include "common/fsutil.h"
#include "common/json.h"
#include "common/status.h"
#include "common/version.h"
#include "exchange/runpath.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#define HIST_UNKNOWN ((size_t)-1)

struct cp_rundir {
    char run[CP_PATHN];
    int lock_fd;             /* RUN/.lock, flock'ed for the session's life (-1: none) */
    cp_progress commit;      /* the record as the last progress.json written holds it */
    char *hist;              /* history.csv as it is to be written */
    size_t hist_len, hist_cap;
    /* how many of hist's bytes history.csv holds as this session last wrote them (its
     * size then); HIST_UNKNOWN: not known (a new session, a resume, a cut back), so the next
     * write is whole */
    size_t hist_disk;
    /* the last durable checkpoint (checkpoint.json): its state and SAV are kept until the
     * next checkpoint is durable ("": none known); its wall clock and step */
    char ckpt_flow[256], ckpt_sav[256];
    double ckpt_wall;
    long ckpt_step;
};


int cp_rundir_create(const char *run, cp_rundir **out)
{
    *out = NULL;
    cp_rundir *d = calloc(1, sizeof *d);
    if (!d) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    cp_sfmt(d->run, sizeof d->run, "%s", run);
    d->lock_fd = -1;
    d->hist_disk = HIST_UNKNOWN;
    *out = d;
    return CM_OK;
}

void cp_rundir_free(cp_rundir *d)
{
    if (!d) return;
    if (d->lock_fd >= 0) close(d->lock_fd); /* releases the flock */
    free(d->hist);
    free(d);
}

const char *cp_rundir_path(const cp_rundir *d) { return d->run; }

void cp_rundir_rel(const cp_rundir *d, const char *r, char *out, size_t n)
{
    if (!r[0]) { out[0] = 0; return; }
    cp_sfmt(out, n, "%s/%s", d->run, r);
}

/* ---------------------------------------------------------------- files */

/* The entries of folder path removed (cp_rm_tree each); 0 when it cannot be read. */
static int rm_entries(const char *path)
{
    DIR *dd = opendir(path);
    if (!dd) return 0;
    struct dirent *e;
    while ((e = readdir(dd))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        char sub[CP_PATHN];
        cp_sfmt(sub, sizeof sub, "%s/%s", path, e->d_name);
        cp_rm_tree(sub);
    }
    closedir(dd);
    return 1;
}

void cp_rm_tree(const char *path)
{
    struct stat st;
    if (lstat(path, &st) != 0) return;
    if (S_ISDIR(st.st_mode)) {
        rm_entries(path);
        rmdir(path);
    } else {
        unlink(path);
    }
}

/* The entries of folder path removed, the folder kept (created when missing): no rmdir and
 * mkdir of it, each a journal transaction on ext4 (rmdir of work/ measured 0.16-8 ms a
 * step, perf trace at load 7, against ~0.01 ms for the readdir of an empty folder). */
static void empty_dir(const char *path)
{
    if (!rm_entries(path)) { cm_mkdir_p(path); cm_error_clear(); }
}

int cp_copy_file(const char *from, const char *to)
{
    char *buf = NULL;
    size_t len = 0;
    CM_TRY(cm_read_file(from, &buf, &len));
    int rc = cm_write_file_atomic(to, buf, len, NULL);
    free(buf);
    return rc;
}

int cp_point_link(const char *dir, const char *name, const char *target)
{
    char tmp[CP_PATHN], fin[CP_PATHN];
    cp_sfmt(tmp, sizeof tmp, "%s/.%s.tmp.%ld", dir, name, (long)getpid());
    cp_sfmt(fin, sizeof fin, "%s/%s", dir, name);
    unlink(tmp);
    if (symlink(target, tmp) != 0 || rename(tmp, fin) != 0) {
        unlink(tmp);
        CM_FAIL(CM_ERR_IO, "cannot point %s at %s", fin, target);
    }
    return CM_OK;
}

static int rename_checked(const char *from, const char *to)
{
    if (rename(from, to) != 0) CM_FAIL(CM_ERR_IO, "cannot rename %s to %s", from, to);
    return CM_OK;
}

/* A file of the run becomes part of the commit: fsync it, its folder and the folders
 * between that and the run folder (a step's exchange folders are new; the run folder
 * itself is synced with progress.json). The children publish without fsync (--no-sync,
 * common/fsutil.h): only what progress.json names, and what resume reads, is synced. */
int cp_rundir_make_durable(const cp_rundir *d, const char *path)
{
    CM_TRY(cm_make_durable(path, NULL));
    char p[CP_PATHN];
    cp_sfmt(p, sizeof p, "%s", path);
    size_t lr = strlen(d->run);
    char *sl = strrchr(p, '/');
    if (sl) *sl = 0;                        /* the file's folder: synced above */
    while ((sl = strrchr(p, '/')) != NULL) {
        *sl = 0;
        if (strlen(p) <= lr) break;
        (void)cm_sync_dir(p);
    }
    return CM_OK;
}

int cp_rundir_make_dirs(const cp_rundir *d)
{
    static const char *const dirs[] = {"mech", "state", "work", "logs", "exchange"};
    for (size_t i = 0; i < sizeof dirs / sizeof dirs[0]; i++) {
        char p[CP_PATHN];
        cp_rundir_rel(d, dirs[i], p, sizeof p);
        CM_TRY(cm_mkdir_p(p));
    }
    return CM_OK;
}

int cp_rundir_clear_work(const cp_rundir *d)
{
    char p[CP_PATHN];
    cp_rundir_rel(d, "work", p, sizeof p);
    cp_rm_tree(p);
    return cm_mkdir_p(p);
}

/* ---------------------------------------------------------------- checks */

/* FNV-1a 64 (Fowler, Noll, Vo; the public-domain reference parameters): not a
 * cryptographic hash, a check that a file is the one accepted, byte for byte. */
void cp_fnv_hex(const char *data, size_t len, char out[20])
{
    unsigned long long h = 14695981039346656037ULL;
    for (size_t i = 0; i < len; i++) { h ^= (unsigned char)data[i]; h *= 1099511628211ULL; }
    cp_sfmt(out, 20, "%016llx", h);
}

int cp_file_fnv(const char *path, char out[20])
{
    char *t = NULL;
    size_t len = 0;
    CM_TRY(cm_read_file(path, &t, &len));
    cp_fnv_hex(t, len, out);
    free(t);
    return CM_OK;
}

/* A file progress.json names, checked against the hash recorded at its commit ("": none). */
static int check_named(const cp_rundir *d, const cp_progress *p, const char *relpath, const char *fnv,
                       const char *what)
{
    char path[CP_PATHN], h[20];
    cp_rundir_rel(d, relpath, path, sizeof path);
    if (!cm_path_exists(path))
        CM_FAIL(CM_ERR_INPUT, "cannot resume %s: %s (%s of step %ld, named by progress.json) is missing", d->run, path,
                what, p->step);
    if (!fnv[0]) return CM_OK;
    if (cp_file_fnv(path, h) != CM_OK)
        CM_FAIL(CM_ERR_INPUT, "cannot resume %s: %s (%s of step %ld) cannot be read", d->run, path, what, p->step);
    if (strcmp(h, fnv))
        CM_FAIL(CM_ERR_INPUT, "cannot resume %s: %s (%s of step %ld) is damaged: its content differs from the file "
                "accepted (FNV-1a %s, progress.json recorded %s)", d->run, path, what, p->step, h, fnv);
    return CM_OK;
}

/* ---------------------------------------------------------------- progress.json */

void cp_progress_put_counts(cm_json *j, const cp_progress *p)
{
    cm_json_begin_object(j, "counts");
    cm_json_int(j, "steps", p->n_steps);
    cm_json_int(j, "newton_iterations", p->newton);
    cm_json_int(j, "coupling_iterations", p->coupling_iter);
    cm_json_int(j, "dt_cuts", p->dt_cuts);
    cm_json_int(j, "flow_calls", p->flow_calls);
    cm_json_int(j, "mech_calls", p->mech_calls);
    cm_json_int(j, "retries", p->retries);
    cm_json_int(j, "flow_substeps", p->flow_substeps);
    cm_json_int(j, "not_converged_steps", p->not_converged_steps);
    cm_json_int(j, "sessions", p->sessions);
    cm_json_end_object(j);
}

void cp_progress_put_balance(cm_json *j, const cp_progress *p)
{
    cm_json_begin_object(j, "balance_rel");
    cm_json_num(j, "water", p->bal[0]);
    cm_json_num(j, "methane", p->bal[1]);
    cm_json_num(j, "energy", p->bal[2]);
    if (p->bal[3] >= 0) cm_json_num(j, "hydrate", p->bal[3]); /* only the equations flowsim solved */
    if (p->bal[4] >= 0) cm_json_num(j, "salt", p->bal[4]);
    cm_json_end_object(j);
}

/* progress.json's "acc" block, the results accumulated over the accepted steps: one table
 * for the writer and the reader, with the value an absent field reads as. */
typedef struct {
    const char *key;
    size_t off;
    int is_long;
    double def;
} acc_field;
#define ACC_D(k, d) {#k, offsetof(cp_progress, k), 0, d}
#define ACC_L(k, d) {#k, offsetof(cp_progress, k), 1, d}
static const acc_field ACC[] = {
    ACC_D(p_well_min, HUGE_VAL), ACC_D(t_well_min, HUGE_VAL), ACC_D(ice_first, NAN), ACC_D(sh_well_final, NAN),
    ACC_D(k_well_min, HUGE_VAL), ACC_D(c_well_min, HUGE_VAL), ACC_D(settle_max, 0), ACC_L(plastic_final, 0),
    ACC_D(mob_final, NAN), ACC_D(mob_max, NAN), ACC_L(mob_zone, -1), ACC_D(omega_prev, NAN), ACC_D(tau_max, 0),
    ACC_L(tau_cell, 0),
    ACC_D(vp_cum, 0), ACC_D(mw_cum, 0), ACC_D(vr_cum, 0), ACC_D(q_p_last, NAN), ACC_D(q_w_last, NAN),
    ACC_D(q_r_last, NAN), ACC_D(ch4_init, NAN), ACC_D(ch4_final, NAN), ACC_D(ch4_in_bnd, 0), ACC_D(ch4_in_src, 0),
    ACC_D(subs_final, NAN), ACC_D(subs_max, NAN), ACC_D(pl_r_well, NAN), ACC_D(pl_r_top, NAN), ACC_D(pl_first, NAN),
    ACC_L(pl_ever, -1), ACC_L(pl_well_now, -1), ACC_L(pl_well_ever, -1), ACC_D(pl_well_first, NAN),
    ACC_D(mob_wall_final, NAN), ACC_D(mob_wall_max, NAN), ACC_D(pl_r_bore, NAN),
};
#undef ACC_D
#undef ACC_L
#define N_ACC (sizeof ACC / sizeof ACC[0])

static void acc_set(cp_progress *p, size_t i, double v)
{
    char *f = (char *)p + ACC[i].off;
    if (ACC[i].is_long) *(long *)f = (long)v;
    else *(double *)f = v;
}

void cp_progress_init(cp_progress *p, const char *scheme, const char *workers)
{
    cp_sfmt(p->status, sizeof p->status, "running");
    cp_sfmt(p->scheme, sizeof p->scheme, "%s", scheme);
    cp_sfmt(p->workers, sizeof p->workers, "%s", workers);
    for (size_t i = 0; i < N_ACC; i++) acc_set(p, i, ACC[i].def); /* nothing accumulated yet */
    p->res_final = NAN;
    p->bal[3] = p->bal[4] = -1; /* hydrate and salt balances: only when flowsim solves them */
    p->sessions = 1;
    p->hist_bytes = -1;
}

int cp_rundir_progress_write(cp_rundir *d, const cp_progress *p) { return cp_rundir_commit(d, p, 1); }

/* Unlink RUN/r unless it is "" or one of the names keep[0..n). */
static void unlink_unless(const cp_rundir *d, const char *r, const char *const *keep, int n)
{
    if (!r[0]) return;
    for (int i = 0; i < n; i++)
        if (!strcmp(r, keep[i])) return;
    char path[CP_PATHN];
    cp_rundir_rel(d, r, path, sizeof path);
    unlink(path);
}

/* progress.json's text published: by rename alone, or (checkpoint) fsynced, renamed, then
 * linked as checkpoint.json (the same bytes, the same inode: the next progress.json is a
 * new file) and the run folder synced once for both names. The data is on disk before
 * either name can point at it, so a power loss at any moment leaves a checkpoint.json
 * that names the last durable record or the one before. */
static int publish_record(const cp_rundir *d, const char *text, size_t len, int checkpoint)
{
    char path[CP_PATHN], ck[CP_PATHN], tmp[CP_PATHN + 32];
    cp_rundir_rel(d, "progress.json", path, sizeof path);
    if (!checkpoint) {
        const cm_io atomic_only = {0, NULL};
        return cm_write_file_atomic(path, text, len, &atomic_only);
    }
    CM_TRY(cm_atomic_tmpname(path, tmp, sizeof tmp));
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) CM_FAIL(CM_ERR_IO, "cannot write %s: %s", tmp, strerror(errno));
    int ok = write(fd, text, len) == (ssize_t)len && fsync(fd) == 0;
    int e = errno;
    if (close(fd) != 0 && ok) { ok = 0; e = errno; }
    if (!ok || rename(tmp, path) != 0) {
        if (ok) e = errno;
        unlink(tmp);
        CM_FAIL(CM_ERR_IO, "cannot write %s: %s", path, strerror(e));
    }
    cp_rundir_rel(d, "checkpoint.json", ck, sizeof ck);
    cp_sfmt(tmp, sizeof tmp, "%s.tmp.%ld", ck, (long)getpid());
    unlink(tmp);
    if (link(path, tmp) != 0 || rename(tmp, ck) != 0) {
        e = errno;
        unlink(tmp);
        CM_FAIL(CM_ERR_IO, "cannot link %s to %s: %s", ck, path, strerror(e));
    }
    (void)cm_sync_dir(d->run); /* best effort, as every folder sync (common/fsutil.h) */
    return CM_OK;
}

static int record_write(cp_rundir *d, const cp_progress *p, int checkpoint);
static int sync_named(const cp_rundir *d, const cp_progress *p);

int cp_rundir_commit(cp_rundir *d, const cp_progress *p, int checkpoint)
{
    /* a checkpoint: the files the record names durable before the record itself */
    if (checkpoint && (p->step > 0 || p->m2f[0])) CM_TRY(sync_named(d, p));
    return record_write(d, p, checkpoint);
}

static int record_write(cp_rundir *d, const cp_progress *p, int checkpoint)
{
    cm_json *j;
    CM_TRY(cm_json_create(&j));
    cm_json_begin_object(j, NULL);
    cm_json_str(j, "program", "coupler");
    /* FNV-1a of this file's bytes with these 16 digits zeroed: a resume refuses a damaged
     * progress.json (early in the file, so a truncated one loses the fields after it) */
    cm_json_str(j, "checksum", "0000000000000000");
    cm_json_str(j, "version", HBSIM_VERSION);
    cm_json_str(j, "status", p->status);
    cm_json_str(j, "scheme", p->scheme);
    cm_json_str(j, "workers", p->workers);
    cm_json_int(j, "step", p->step);
    cm_json_num(j, "time_s", p->time_s);
    cm_json_num(j, "dt_next_s", p->dt_next_s);
    cm_json_str(j, "flow_state", p->flow_state);
    cm_json_str(j, "mech_sav", p->mech_sav);
    cm_json_str(j, "mech_to_flow", p->m2f);
    cp_progress_put_counts(j, p);
    cm_json_begin_object(j, "wall_s");
    cm_json_num(j, "total", p->w_total);
    cm_json_num(j, "flow", p->w_flow);
    cm_json_num(j, "mech", p->w_mech);
    cm_json_num(j, "io", p->w_io);
    cm_json_num(j, "spawn", p->w_spawn);
    cm_json_num(j, "io_overlapped", p->w_overlap);
    cm_json_num(j, "other_overlapped", p->w_overlap_other);
    cm_json_num(j, "other", p->w_other);
    cm_json_end_object(j);
    cp_progress_put_balance(j, p);
    cm_json_num(j, "coupling_residual_final", p->res_final);
    cm_json_begin_object(j, "acc");
    for (size_t i = 0; i < N_ACC; i++) {
        const char *f = (const char *)p + ACC[i].off;
        if (ACC[i].is_long) cm_json_int(j, ACC[i].key, *(const long *)f);
        else cm_json_num(j, ACC[i].key, *(const double *)f);
    }
    cm_json_end_object(j);
    cm_json_begin_object(j, "files_fnv1a");
    cm_json_str(j, "scene", p->fnv_scene);
    cm_json_str(j, "flow_state", p->fnv_flow);
    cm_json_str(j, "mech_sav", p->fnv_sav);
    cm_json_str(j, "mech_to_flow", p->fnv_m2f);
    cm_json_str(j, "flow_to_mech", p->fnv_f2m);
    cm_json_str(j, "history", p->fnv_hist);
    cm_json_int(j, "history_bytes", p->hist_bytes);
    cm_json_end_object(j);
    cm_json_end_object(j);
    char path[CP_PATHN];
    cp_rundir_rel(d, "progress.json", path, sizeof path);
    const char *txt = cm_json_text(j);
    size_t len = strlen(txt);
    char *text = malloc(len + 2);
    int rc = text ? CM_OK : cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory");
    if (!rc) {
        memcpy(text, txt, len);
        text[len] = '\n';
        text[len + 1] = 0;
        char *ck = strstr(text, "\"checksum\": \"");
        char h[20];
        cp_fnv_hex(text, len + 1, h);
        if (ck) memcpy(ck + 13, h, 16);
        rc = publish_record(d, text, len + 1, checkpoint);
        free(text);
    }
    cm_json_free(j);
    if (!rc) d->commit = *p;
    if (!rc && checkpoint) {
        /* the checkpoint before this one is superseded: its state and SAV go (unless this
         * record names them) */
        const char *keep[2] = {p->flow_state, p->mech_sav};
        if (d->ckpt_step > 0 || d->ckpt_flow[0]) unlink_unless(d, d->ckpt_flow, keep, 2);
        if (d->ckpt_step > 0) unlink_unless(d, d->ckpt_sav, keep, 2);
        cp_sfmt(d->ckpt_flow, sizeof d->ckpt_flow, "%s", p->flow_state);
        cp_sfmt(d->ckpt_sav, sizeof d->ckpt_sav, "%s", p->mech_sav);
        d->ckpt_step = p->step;
        d->ckpt_wall = cm_wall_s();
    }
    return rc;
}

const cp_progress *cp_rundir_committed(const cp_rundir *d) { return &d->commit; }

void cp_rundir_set_committed(cp_rundir *d, const cp_progress *p) { d->commit = *p; }

/* progress.json's own checksum (absent in a file of an older coupler: CM_OK). */
static int progress_checksum_ok(char *t, size_t len)
{
    char *ck = strstr(t, "\"checksum\": \"");
    if (!ck) return 1;
    if ((size_t)(ck - t) + 13 + 16 > len) return 0;
    char want[20], got[20];
    memcpy(want, ck + 13, 16);
    want[16] = 0;
    memset(ck + 13, '0', 16);
    cp_fnv_hex(t, len, got);
    memcpy(ck + 13, want, 16);
    return !strcmp(want, got);
}

/* An optional number of the record: absent reads as def (a record of an older coupler). */
static double dnum(const cm_json_doc *d, const char *k, double def)
{
    double v = def;
    if (cm_json_doc_type(d, k) != CM_JSON_MISSING && cm_json_doc_num(d, k, &v) != CM_OK) v = def;
    return v;
}

/* A string of the record into buf (n bytes). */
static int dstr(const cm_json_doc *d, const char *k, char *buf, size_t n)
{
    const char *v;
    CM_TRY(cm_json_doc_str(d, k, &v));
    cp_sfmt(buf, n, "%s", v);
    return CM_OK;
}

static int read_record(cp_rundir *d, const char *name, cp_progress *p);

int cp_rundir_progress_read(cp_rundir *d, cp_progress *p)
{
    CM_TRY(read_record(d, "progress.json", p));
    /* the last durable checkpoint's state stays until this session makes the next one */
    cp_progress *c = malloc(sizeof *c);
    const cp_progress *src = p;
    if (c && read_record(d, "checkpoint.json", c) == CM_OK) src = c;
    cm_error_clear();
    cp_sfmt(d->ckpt_flow, sizeof d->ckpt_flow, "%s", src->flow_state);
    cp_sfmt(d->ckpt_sav, sizeof d->ckpt_sav, "%s", src->mech_sav);
    d->ckpt_step = src->step;
    d->ckpt_wall = cm_wall_s();
    free(c);
    return CM_OK;
}

static int read_record(cp_rundir *d, const char *name, cp_progress *p)
{
    char path[CP_PATHN];
    cp_rundir_rel(d, name, path, sizeof path);
    char *t = NULL;
    size_t len;
    int rc = cm_read_file(path, &t, &len);
    if (rc) {
        cm_error_prefix("%s is not a coupler run (no readable progress.json)", d->run);
        return rc;
    }
    memset(p, 0, sizeof *p);
    if (!progress_checksum_ok(t, len)) {
        free(t);
        CM_FAIL(CM_ERR_INPUT, "cannot resume %s: %s is damaged (its checksum does not match its content)", d->run, path);
    }
    cm_json_doc *j = NULL;
    rc = cm_json_parse(t, len, path, &j); /* common/json.h (Jansson) */
    free(t);
    if (!rc) rc = dstr(j, "status", p->status, sizeof p->status);
    if (!rc) rc = dstr(j, "scheme", p->scheme, sizeof p->scheme);
    if (!rc && dstr(j, "workers", p->workers, sizeof p->workers) != CM_OK) p->workers[0] = 0; /* older runs */
    if (!rc) rc = dstr(j, "flow_state", p->flow_state, sizeof p->flow_state);
    if (!rc) rc = dstr(j, "mech_sav", p->mech_sav, sizeof p->mech_sav);
    if (!rc) rc = dstr(j, "mech_to_flow", p->m2f, sizeof p->m2f);
    double v = 0;
    if (!rc) rc = cm_json_doc_num(j, "step", &v);
    p->step = (long)v;
    if (!rc) rc = cm_json_doc_num(j, "time_s", &p->time_s);
    if (!rc) rc = cm_json_doc_num(j, "dt_next_s", &p->dt_next_s);
    if (rc) {
        cm_error_prefix("cannot resume %s: %s is damaged or incomplete", d->run, path);
        cm_json_doc_free(j);
        return CM_ERR_INPUT;
    }
    if (v != floor(v) || v < 0 || v > 1e9) {
        cm_json_doc_free(j);
        CM_FAIL(CM_ERR_INPUT, "cannot resume %s: %s: step = %g, expected a whole number >= 0", d->run, path, v);
    }
    p->hist_bytes = -1;
    if (cm_json_doc_type(j, "files_fnv1a") != CM_JSON_MISSING) {
        char *const dst[6] = {p->fnv_scene, p->fnv_flow, p->fnv_sav, p->fnv_m2f, p->fnv_f2m, p->fnv_hist};
        static const char *const keys[6] = {"scene", "flow_state", "mech_sav", "mech_to_flow", "flow_to_mech", "history"};
        for (int i = 0; i < 6 && !rc; i++) {
            char key[64];
            cp_sfmt(key, sizeof key, "files_fnv1a.%s", keys[i]);
            rc = dstr(j, key, dst[i], 20);
        }
        double hb = -1;
        if (!rc) rc = cm_json_doc_num(j, "files_fnv1a.history_bytes", &hb);
        p->hist_bytes = (long)hb;
        if (rc || hb != floor(hb) || hb < -1) {
            cm_json_doc_free(j);
            CM_FAIL(CM_ERR_INPUT, "cannot resume %s: %s: the files_fnv1a block is damaged", d->run, path);
        }
    }
    p->n_steps = (long)dnum(j, "counts.steps", 0);
    p->newton = (long)dnum(j, "counts.newton_iterations", 0);
    p->coupling_iter = (long)dnum(j, "counts.coupling_iterations", 0);
    p->dt_cuts = (long)dnum(j, "counts.dt_cuts", 0);
    p->flow_calls = (long)dnum(j, "counts.flow_calls", 0);
    p->mech_calls = (long)dnum(j, "counts.mech_calls", 0);
    p->retries = (long)dnum(j, "counts.retries", 0);
    p->flow_substeps = (long)dnum(j, "counts.flow_substeps", 0);
    p->not_converged_steps = (long)dnum(j, "counts.not_converged_steps", 0);
    p->sessions = (long)dnum(j, "counts.sessions", 0);
    p->w_total = dnum(j, "wall_s.total", 0);
    p->w_flow = dnum(j, "wall_s.flow", 0);
    p->w_mech = dnum(j, "wall_s.mech", 0);
    p->w_io = dnum(j, "wall_s.io", 0);
    p->w_spawn = dnum(j, "wall_s.spawn", 0);
    p->w_overlap = dnum(j, "wall_s.io_overlapped", 0); /* absent before it was recorded */
    p->w_overlap_other = dnum(j, "wall_s.other_overlapped", 0);
    p->w_other = dnum(j, "wall_s.other", 0);          /* likewise (in io before) */
    p->bal[0] = dnum(j, "balance_rel.water", 0);
    p->bal[1] = dnum(j, "balance_rel.methane", 0);
    p->bal[2] = dnum(j, "balance_rel.energy", 0);
    p->bal[3] = dnum(j, "balance_rel.hydrate", -1);
    p->bal[4] = dnum(j, "balance_rel.salt", -1);
    p->res_final = dnum(j, "coupling_residual_final", NAN);
    for (size_t i = 0; i < N_ACC; i++) {
        char key[64];
        cp_sfmt(key, sizeof key, "acc.%s", ACC[i].key);
        double av = dnum(j, key, ACC[i].def);
        /* JSON has no infinity: the writer stores a minimum not yet seen as null, read back as NaN */
        acc_set(p, i, isnan(av) && isinf(ACC[i].def) ? ACC[i].def : av);
    }
    cm_json_doc_free(j);
    return CM_OK;
}

/* ---------------------------------------------------------------- history.csv */

/* Append len bytes (a committed history read back: any length). */
static int hist_raw(cp_rundir *d, const char *data, size_t len)
{
    if (d->hist_len + len + 1 > d->hist_cap) {
        size_t cap = (d->hist_len + len + 1) * 2;
        char *h = realloc(d->hist, cap);
        if (!h) CM_FAIL(CM_ERR_NOMEM, "out of memory");
        d->hist = h;
        d->hist_cap = cap;
    }
    memcpy(d->hist + d->hist_len, data, len);
    d->hist_len += len;
    d->hist[d->hist_len] = 0;
    return CM_OK;
}

void cp_rundir_hist_add(cp_rundir *d, const char *fmt, ...)
{
    char line[8192];
    va_list ap;
    va_start(ap, fmt);
    int l = vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    if (l < 0) return;
    if ((size_t)l >= sizeof line) l = (int)sizeof line - 1;
    if (d->hist_len + (size_t)l + 1 > d->hist_cap) {
        size_t cap = (d->hist_cap + (size_t)l + 1) * 2;
        char *h = realloc(d->hist, cap);
        if (!h) return;
        d->hist = h;
        d->hist_cap = cap;
    }
    memcpy(d->hist + d->hist_len, line, (size_t)l + 1);
    d->hist_len += (size_t)l;
}

void cp_rundir_hist_header(cp_rundir *d, const cp_config *c)
{
    cp_rundir_hist_add(d, "step,time_s,time_d,dt_s,coupling_iterations,residual_porosity,residual_pressure_pa");
    for (int i = 0; i < c->n_mon; i++) {
        const char *L = c->mon[i].label;
        cp_rundir_hist_add(d, ",%s_pressure_pa,%s_pressure_aqueous_pa,%s_pore_pressure_effective_pa,%s_temperature_k,"
                           "%s_sat_aqueous,%s_sat_gas,%s_sat_hydrate,%s_sat_ice,%s_porosity,%s_vol_strain,"
                           "%s_bulk_modulus_pa,%s_cohesion_pa,%s_stress_eff_zz_pa", L, L, L, L, L, L, L, L, L, L, L,
                           L, L);
    }
    cp_rundir_hist_add(d, ",settlement_top_max_m,ice_cells,plastic_zones");
    if (c->n_wells)
        cp_rundir_hist_add(d, ",methane_prod_rate_kg_s,water_prod_rate_kg_s,methane_release_rate_kg_s,"
                           "methane_prod_cum_kg,methane_prod_cum_std_m3,water_prod_cum_kg,methane_release_cum_kg,"
                           "gas_water_ratio_std_m3_m3,methane_closure_rel,subsidence_top_max_m,plastic_zones_ever,"
                           "plastic_zones_well,shear_mobilised_wall");
    cp_rundir_hist_add(d, "\n");
}

int cp_rundir_hist_write(cp_rundir *d) { return cp_rundir_hist_write_io(d, NULL); }

/* The rows after the hist_disk bytes this session last wrote appended in place, when the file
 * still has exactly those bytes' length (1) ; 0: not possible, write it whole. A step's row
 * so costs a write instead of a temporary file and a rename over history.csv, which on ext4
 * (auto_da_alloc) starts the new file's write-back and waits on the journal: 0.35-6.7 ms a
 * step measured (perf trace and strace at load 7). A row cut short by a kill or a full disk
 * lies past the committed bytes progress.json records (history_bytes), which a resume or
 * cp_rundir_back_to_commit cuts away, as it drops a whole uncommitted row. */
static int hist_append(cp_rundir *d, const char *path)
{
    if (d->hist_disk == HIST_UNKNOWN || d->hist_disk > d->hist_len) return 0;
    int fd = open(path, O_WRONLY | O_CLOEXEC);
    if (fd < 0) return 0;
    struct stat st;
    int ok = fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && (size_t)st.st_size == d->hist_disk;
    size_t at = d->hist_disk;
    while (ok && at < d->hist_len) {
        ssize_t k = pwrite(fd, d->hist + at, d->hist_len - at, (off_t)at);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) ok = 0;
        else at += (size_t)k;
    }
    if (close(fd) != 0) ok = 0;
    if (!ok) d->hist_disk = HIST_UNKNOWN; /* what the file holds now is not known */
    else d->hist_disk = d->hist_len;
    return ok;
}

int cp_rundir_hist_write_io(cp_rundir *d, const cm_io *io)
{
    char path[CP_PATHN];
    cp_rundir_rel(d, "history.csv", path, sizeof path);
    /* durable (the session's first and last writes): whole, atomically, synced */
    if (io && !io->durable && hist_append(d, path)) return CM_OK;
    int rc = cm_write_file_atomic(path, d->hist ? d->hist : "", d->hist_len, io);
    d->hist_disk = rc == CM_OK ? d->hist_len : HIST_UNKNOWN;
    return rc;
}

void cp_rundir_hist_mark(const cp_rundir *d, cp_progress *p)
{
    p->hist_bytes = (long)d->hist_len;
    cp_fnv_hex(d->hist ? d->hist : "", d->hist_len, p->fnv_hist);
}

/* Resume: history.csv as it was at the commit of step `last`. With the length and hash
 * progress.json recorded, its first hist_bytes bytes must be those (a row after them is the
 * uncommitted one of a step that did not commit: dropped, an exact recovery); a shorter or
 * different file is refused, naming it. Without them (an older run folder): the header and
 * one row for each step 1..last, in order, are required, later rows are dropped. */
int cp_rundir_hist_load(cp_rundir *d, const cp_progress *p)
{
    long last = p->step;
    char path[CP_PATHN];
    cp_rundir_rel(d, "history.csv", path, sizeof path);
    char *t = NULL;
    size_t len = 0;
    d->hist_len = 0;
    d->hist_disk = HIST_UNKNOWN;
    if (cm_read_file(path, &t, &len) != CM_OK)
        CM_FAIL(CM_ERR_INPUT, "cannot resume %s: %s is missing or unreadable (progress.json records step %ld)", d->run,
                path, last);
    if (p->hist_bytes >= 0 && p->fnv_hist[0]) {
        char h[20] = "";
        if ((size_t)p->hist_bytes <= len) cp_fnv_hex(t, (size_t)p->hist_bytes, h);
        int ok = (size_t)p->hist_bytes <= len && !strcmp(h, p->fnv_hist);
        int rc = ok ? hist_raw(d, t, (size_t)p->hist_bytes) : CM_OK;
        free(t);
        if (rc) return rc;
        if (!ok || d->hist_len != (size_t)p->hist_bytes)
            CM_FAIL(CM_ERR_INPUT, "cannot resume %s: %s is %s (%zu bytes; at the commit of step %ld it had %ld bytes "
                    "with FNV-1a %s)", d->run, path, (size_t)p->hist_bytes > len ? "truncated" : "damaged", len, last,
                    p->hist_bytes, p->fnv_hist);
        return CM_OK;
    }
    char *line = t;
    long row = 0;
    int first = 1, bad = 0;
    while (line && *line && !bad) {
        char *nl = strchr(line, '\n');
        if (!nl) break; /* a last line without its newline is incomplete */
        *nl = 0;
        char *end = NULL;
        long k = first ? 0 : strtol(line, &end, 10);
        if (first) cp_rundir_hist_add(d, "%s\n", line);
        else if (k == row + 1 && k <= last && end && *end == ',') { cp_rundir_hist_add(d, "%s\n", line); row = k; }
        else if (k <= last) bad = 1;
        first = 0;
        line = nl + 1;
    }
    free(t);
    if (first || bad || row != last)
        CM_FAIL(CM_ERR_INPUT, "cannot resume %s: %s holds the rows of steps 1..%ld in order, progress.json records step "
                "%ld: the file is truncated or damaged", d->run, path, row, last);
    return CM_OK;
}

/* ---------------------------------------------------------------- resume */

int cp_rundir_scene_check(const cp_rundir *d, const cp_progress *p)
{
    if (!p->fnv_scene[0]) return CM_OK;
    char sc[CP_PATHN], h[20] = "";
    cp_rundir_rel(d, "scene.ini", sc, sizeof sc);
    if (cp_file_fnv(sc, h) != CM_OK || strcmp(h, p->fnv_scene))
        CM_FAIL(CM_ERR_INPUT, "cannot resume %s: %s is missing or differs from the scene the run started with (FNV-1a "
                "%s, progress.json recorded %s)", d->run, sc, h, p->fnv_scene);
    return CM_OK;
}

int cp_rundir_resume_check(const cp_rundir *d, const cp_progress *p, const cp_config *c, char *m2f, char *f2m_out,
                           size_t n)
{
    char path[CP_PATHN], want[CP_PATHN];
    cp_rundir_rel(d, "progress.json", path, sizeof path);
#define BAD(...) do { char m_[1024]; cp_sfmt(m_, sizeof m_, __VA_ARGS__); \
        CM_FAIL(CM_ERR_INPUT, "cannot resume %s: %s: %s", d->run, path, m_); } while (0)
    if (strcmp(p->status, "running") && strcmp(p->status, "ok") && strcmp(p->status, "failed"))
        BAD("status = '%s', expected running, ok or failed", p->status);
    if (!isfinite(p->time_s) || p->time_s < 0 || p->time_s > c->t_end_s * (1 + 1e-9))
        BAD("time_s = %g, expected a number in [0, t_end = %g s]", p->time_s, c->t_end_s);
    if (!isfinite(p->dt_next_s) || p->dt_next_s < 0) BAD("dt_next_s = %g, expected a number >= 0", p->dt_next_s);
    if ((p->step == 0) != (p->time_s == 0)) BAD("step = %ld at time_s = %g", p->step, p->time_s);
    if (p->step > 0 && p->dt_next_s <= 0) BAD("dt_next_s = %g after step %ld, expected > 0", p->dt_next_s, p->step);
    if (p->n_steps != p->step) BAD("counts.steps = %ld, but step = %ld", p->n_steps, p->step);
    if (p->step == 0 ? p->flow_state[0] != 0 : (cp_sfmt(want, sizeof want, "state/flow_%06ld.h5", p->step),
                                                strcmp(p->flow_state, want)))
        BAD("flow_state = '%s' is not the state of step %ld", p->flow_state, p->step);
    cp_sfmt(want, sizeof want, "mech/mech_%06ld.sav", p->step);
    if (strcmp(p->mech_sav, want)) BAD("mech_sav = '%s' is not the SAV of step %ld", p->mech_sav, p->step);
    cp_sfmt(want, sizeof want, "exchange/step_%06ld/iter_", p->step);
    size_t lw = strlen(want), lm = strlen(p->m2f);
    if (strncmp(p->m2f, want, lw) || lm < lw + 2 + 16 || strcmp(p->m2f + lm - 16, "/mech_to_flow.h5") ||
        strspn(p->m2f + lw, "0123456789") != lm - lw - 16)
        BAD("mech_to_flow = '%s' is not an exchange file of step %ld", p->m2f, p->step);
#undef BAD
    char sc[CP_PATHN], h[20];
    if (p->fnv_scene[0]) {
        cp_rundir_rel(d, "scene.ini", sc, sizeof sc);
        if (cp_file_fnv(sc, h) != CM_OK || strcmp(h, p->fnv_scene))
            CM_FAIL(CM_ERR_INPUT, "cannot resume %s: %s differs from the scene the run started with (FNV-1a %s, "
                    "progress.json recorded %s)", d->run, sc, h, p->fnv_scene);
    }
    if (p->step > 0) CM_TRY(check_named(d, p, p->flow_state, p->fnv_flow, "the flow state"));
    CM_TRY(check_named(d, p, p->mech_sav, p->fnv_sav, "the SAV"));
    CM_TRY(check_named(d, p, p->m2f, p->fnv_m2f, "the mech_to_flow file"));
    char f2m[CP_PATHN];
    cp_sfmt(f2m, sizeof f2m, "%.*sflow_to_mech.h5", (int)(lm - 15), p->m2f);
    if (p->step > 0) CM_TRY(check_named(d, p, f2m, p->fnv_f2m, "the flow_to_mech file"));
    cp_rundir_rel(d, p->m2f, m2f, n);
    if (p->step > 0) cp_rundir_rel(d, f2m, f2m_out, n);
    else f2m_out[0] = 0;
    return CM_OK;
}

/* ---------------------------------------------------------------- accepting a step */

/* The step's new exchange folders (step_N/iter_K and step_N) of an exchange file path. */
static void exchange_dirs(const char *m2f, char *step_dir, char *ex_dir, size_t n)
{
    cp_sfmt(step_dir, n, "%s", m2f);
    for (int up = 0; up < 2; up++) {
        char *sl = strrchr(step_dir, '/');
        if (sl) *sl = 0;
    }
    cp_sfmt(ex_dir, n, "%s", step_dir);
    char *sl = strrchr(ex_dir, '/');
    if (sl) *sl = 0;
}

/* The files record p names (state, SAV, its two exchange files, history.csv) made durable
 * together with their folders and the exchange folders up to the run folder (which is
 * synced with progress.json): one batch of fsyncs (common/fsutil.h). */
static int sync_named(const cp_rundir *d, const cp_progress *p)
{
    char fl[CP_PATHN], sv[CP_PATHN], m2f[CP_PATHN], f2m[CP_PATHN], hist[CP_PATHN], sd[CP_PATHN], ed[CP_PATHN];
    const char *files[5];
    int nf = 0;
    cp_rundir_rel(d, p->mech_sav, sv, sizeof sv);
    files[nf++] = sv;
    cp_rundir_rel(d, p->m2f, m2f, sizeof m2f);
    files[nf++] = m2f;
    if (p->step > 0) {
        cp_rundir_rel(d, p->flow_state, fl, sizeof fl);
        files[nf++] = fl;
        size_t lm = strlen(m2f);
        cp_sfmt(f2m, sizeof f2m, "%.*sflow_to_mech.h5", (int)(lm > 15 ? lm - 15 : 0), m2f);
        files[nf++] = f2m;
    }
    cp_rundir_rel(d, "history.csv", hist, sizeof hist);
    if (cm_path_exists(hist)) files[nf++] = hist;
    exchange_dirs(m2f, sd, ed, sizeof sd);
    const char *dirs[2] = {sd, ed};
    return cm_make_durable_all(files, nf, dirs, 2, NULL);
}

int cp_rundir_checkpoint_due(const cp_rundir *d, const cp_config *c, long step, double t)
{
    if (t >= c->t_end_s * (1 - 1e-9)) return 1;               /* the last step */
    if (c->ckpt_steps > 0 && step - d->ckpt_step >= c->ckpt_steps) return 1;
    return cm_wall_s() - d->ckpt_wall >= c->ckpt_wall_s;
}

int cp_rundir_step_names(const cp_rundir *d, long n, int k, cp_step_files *f)
{
    memset(f->h_flow, 0, sizeof f->h_flow);
    memset(f->h_sav, 0, sizeof f->h_sav);
    memset(f->h_m2f, 0, sizeof f->h_m2f);
    memset(f->h_f2m, 0, sizeof f->h_f2m);
    cp_sfmt(f->r_flow, sizeof f->r_flow, "state/flow_%06ld.h5", n);
    cp_sfmt(f->r_sav, sizeof f->r_sav, "mech/mech_%06ld.sav", n);
    return ex_run_exchange_path(".", n, k, "mech_to_flow", f->r_m2f, sizeof f->r_m2f);
}

int cp_rundir_promote_files(const cp_rundir *d, long n, int k, long session, cp_step_files *f)
{
    char fst[CP_PATHN], msav[CP_PATHN], dflow[CP_PATHN], dsav[CP_PATHN];
    CM_TRY(cp_rundir_step_names(d, n, k, f));
    cp_sfmt(fst, sizeof fst, "%s/work/flow_%06ld_%02d_s%ld.h5", d->run, n, k, session);
    cp_sfmt(msav, sizeof msav, "%s/work/mech_%06ld_%02d_s%ld.sav", d->run, n, k, session);
    cp_rundir_rel(d, f->r_flow, dflow, sizeof dflow);
    /* made durable by the commit when it is a checkpoint (cp_rundir_commit); until then
     * published by rename only: atomic for every reader and a killed process */
    CM_TRY(rename_checked(fst, dflow));
    cp_rundir_rel(d, f->r_sav, dsav, sizeof dsav);
    CM_TRY(rename_checked(msav, dsav));
    return CM_OK;
}

int cp_rundir_hash_files(const cp_rundir *d, long n, int k, cp_step_files *f)
{
    char dflow[CP_PATHN], dsav[CP_PATHN], f2m[CP_PATHN], m2f[CP_PATHN];
    cp_rundir_rel(d, f->r_flow, dflow, sizeof dflow);
    cp_rundir_rel(d, f->r_sav, dsav, sizeof dsav);
    CM_TRY(ex_run_exchange_path(d->run, n, k, "flow_to_mech", f2m, sizeof f2m));
    CM_TRY(ex_run_exchange_path(d->run, n, k, "mech_to_flow", m2f, sizeof m2f));
    /* what a resume checks: the hashes of the files the next step starts from */
    CM_TRY(cp_file_fnv(dflow, f->h_flow));
    CM_TRY(cp_file_fnv(dsav, f->h_sav));
    CM_TRY(cp_file_fnv(f2m, f->h_f2m));
    CM_TRY(cp_file_fnv(m2f, f->h_m2f));
    return CM_OK;
}

void cp_rundir_record_hashes(cp_progress *p, const cp_step_files *f)
{
    cp_sfmt(p->fnv_flow, sizeof p->fnv_flow, "%s", f->h_flow);
    cp_sfmt(p->fnv_sav, sizeof p->fnv_sav, "%s", f->h_sav);
    cp_sfmt(p->fnv_m2f, sizeof p->fnv_m2f, "%s", f->h_m2f);
    cp_sfmt(p->fnv_f2m, sizeof p->fnv_f2m, "%s", f->h_f2m);
}

void cp_rundir_record_step(const cp_rundir *d, cp_progress *p, const cp_step_files *f, long n, double t,
                           double dt_next)
{
    cp_sfmt(p->flow_state, sizeof p->flow_state, "%s", f->r_flow);
    cp_sfmt(p->mech_sav, sizeof p->mech_sav, "%s", f->r_sav);
    cp_sfmt(p->m2f, sizeof p->m2f, "%s", f->r_m2f + 2); /* drop "./" */
    p->step = n;
    p->time_s = t;
    p->dt_next_s = dt_next;
    p->n_steps++;
    cp_rundir_record_hashes(p, f);
    p->hist_bytes = (long)d->hist_len;
    cp_fnv_hex(d->hist, d->hist_len, p->fnv_hist);
}

void cp_rundir_after_commit(const cp_rundir *d, const cp_progress *old, const cp_progress *p, int k, int keep_last,
                            int max_iter)
{
    char dd[CP_PATHN];
    cp_rundir_rel(d, "state", dd, sizeof dd);
    cp_point_link(dd, "flow.h5", p->flow_state + 6);
    cp_rundir_rel(d, "mech", dd, sizeof dd);
    cp_point_link(dd, "mech.sav", p->mech_sav + 5);
    /* the previous step's state and SAV, unless the last durable checkpoint names them
     * (kept until the next checkpoint is durable: cp_rundir_commit) */
    const char *keep[4] = {p->flow_state, p->mech_sav, d->ckpt_flow, d->ckpt_sav};
    unlink_unless(d, old->flow_state, keep, 4);
    if (old->step > 0) unlink_unless(d, old->mech_sav, keep, 4);
    if (keep_last) cp_rundir_keep_last(d, p->step, k, max_iter);
}

void cp_rundir_keep_last(const cp_rundir *d, long step, int k, int max_iter)
{
    char dd[CP_PATHN];
    for (int q = 0; q < max_iter + 1; q++) {
        if (q == k) continue;
        if (ex_run_iter_dir(d->run, step, q, dd, sizeof dd) == CM_OK) cp_rm_tree(dd);
    }
}

void cp_rundir_empty_work(const cp_rundir *d)
{
    char dd[CP_PATHN];
    cp_rundir_rel(d, "work", dd, sizeof dd);
    empty_dir(dd);
}

/* A failed session: the run stays as the last commit left it. progress.json's trajectory
 * (step, time, dt_next, the files, the accumulated results) is the committed one (a step
 * that failed to commit, e.g. on a full disk, may have changed it in memory), history.csv
 * is cut back to its committed bytes (truncate needs no free space), and the state files
 * a failed commit had already moved in are removed. The call counts stay: they count the
 * work done. */
void cp_rundir_back_to_commit(cp_rundir *d, cp_progress *p, int quiet)
{
    cp_progress cur = *p;
    *p = d->commit;
    p->newton = cur.newton;
    p->coupling_iter = cur.coupling_iter;
    p->dt_cuts = cur.dt_cuts;
    p->flow_calls = cur.flow_calls;
    p->mech_calls = cur.mech_calls;
    p->retries = cur.retries;
    p->flow_substeps = cur.flow_substeps;
    p->w_flow = cur.w_flow;
    p->w_mech = cur.w_mech;
    p->w_io = cur.w_io;
    p->w_spawn = cur.w_spawn;
    p->w_overlap = cur.w_overlap;
    p->w_overlap_other = cur.w_overlap_other;
    p->w_other = cur.w_other;
    p->sessions = cur.sessions;
    cp_sfmt(p->status, sizeof p->status, "%s", cur.status);
    char path[CP_PATHN], r[256];
    struct stat st;
    cp_rundir_rel(d, "history.csv", path, sizeof path);
    if (p->hist_bytes >= 0 && stat(path, &st) == 0 && st.st_size > p->hist_bytes) {
        if (truncate(path, (off_t)p->hist_bytes) != 0 && !quiet)
            fprintf(stderr, "coupler: cannot cut %s back to its committed rows\n", path);
    }
    if (p->hist_bytes >= 0 && (size_t)p->hist_bytes <= d->hist_len) d->hist_len = (size_t)p->hist_bytes;
    d->hist_disk = HIST_UNKNOWN;
    cp_sfmt(r, sizeof r, "state/flow_%06ld.h5", p->step + 1);
    cp_rundir_rel(d, r, path, sizeof path);
    unlink(path);
    cp_sfmt(r, sizeof r, "mech/mech_%06ld.sav", p->step + 1);
    cp_rundir_rel(d, r, path, sizeof path);
    unlink(path);
}

int cp_rundir_refusal_hint(const cp_rundir *d, int rc)
{
    char pj[CP_PATHN], ck[CP_PATHN];
    cp_rundir_rel(d, "progress.json", pj, sizeof pj);
    cp_rundir_rel(d, "checkpoint.json", ck, sizeof ck);
    struct stat a, b;
    if (rc != CM_ERR_INPUT || stat(ck, &b) != 0 || (stat(pj, &a) == 0 && a.st_ino == b.st_ino && a.st_dev == b.st_dev))
        return rc;
    char msg[8192];
    cp_sfmt(msg, sizeof msg, "%s", cm_error_msg());
    return cm_error_set_at(__FILE__, __LINE__, rc, "%s; %s is the last durable checkpoint, an earlier step (after a "
                           "power loss: `cp %s %s`, then resume again)", msg, ck, ck, pj);
}

/* ---------------------------------------------------------------- lock */

/* RUN/.lock, flock'ed (exclusive, not blocking) for the session's life: a second run or
 * resume of the same folder is refused while one runs. The lock ends with the process,
 * however it ends, so a killed run leaves no stale lock; the pid in the file is for the
 * message only. The descriptor is close-on-exec: no child holds the lock. */
int cp_rundir_lock(cp_rundir *d)
{
    char path[CP_PATHN], buf[32] = "";
    cp_rundir_rel(d, ".lock", path, sizeof path);
    int fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) CM_FAIL(CM_ERR_IO, "cannot open %s: %s", path, strerror(errno));
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        int e = errno;
        ssize_t k = pread(fd, buf, sizeof buf - 1, 0);
        buf[k > 0 ? k : 0] = 0;
        close(fd);
        if (e == EWOULDBLOCK)
            CM_FAIL(CM_ERR_INPUT, "%s is in use by pid %ld (another `coupler run` or `coupler resume` of it is "
                    "running; wait for it to end, or use another --out)", d->run, strtol(buf, NULL, 10));
        CM_FAIL(CM_ERR_IO, "cannot lock %s: %s", path, strerror(e));
    }
    int l = cp_sfmt(buf, sizeof buf, "%ld\n", (long)getpid());
    if (ftruncate(fd, 0) != 0 || pwrite(fd, buf, (size_t)l, 0) != l) {
        close(fd);
        CM_FAIL(CM_ERR_IO, "cannot write %s: %s", path, strerror(errno));
    }
    d->lock_fd = fd;
    return CM_OK;
}
