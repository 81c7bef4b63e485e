/*
 * cp_rundir.h - the run folder of a coupled run (docs/architecture.md section 7): its lock,
 * the commit record progress.json with its checksums, history.csv, the resume checks, the
 * promotion of an accepted step's files and the return to the last commit after a failure.
 *
 * Layout (owned by the coupler):
 *   scene.ini                 the scene as given (every child reads this copy)
 *   mesh.h5                   exchange mesh (`exchange xdmf RUN`)
 *   mech0/                    `mechsim run` output: geostatic equilibrium
 *   mech/mech_NNNNNN.sav      SAV of the last accepted step; mech/mech.sav -> it (symlink)
 *   state/flow_NNNNNN.h5      flow state of the last accepted step; state/flow.h5 -> it
 *   FLAC3D.INI                the batch file of the step's saving mechanics call, the final
 *                             call or a failed call (the latest of those)
 *   exchange/step_NNNNNN/iter_NN/{flow_to_mech,mech_to_flow}.h5 (+ mech_to_flow_relaxed.h5)
 *   work/                     candidate states of the step in progress (never accepted ones)
 *   logs/step_NNNNNN/         every child's stdout+stderr and summary
 *   progress.json             the commit record: written atomically after each accepted step
 *   history.csv, summary.json
 *   .lock                     flock'ed by the run or resume using the folder (a second one
 *                             is refused: "RUN is in use by pid N", exit 2)
 *
 * Contract:
 *  - progress.json carries its own FNV-1a checksum and those of the scene copy, the state,
 *    SAV and exchange files of the last accepted step and of history.csv's committed bytes;
 *    numbers are written round-trip exact (common/json.h). cp_rundir_progress_read() refuses
 *    (CM_ERR_INPUT, naming the file) a damaged or incomplete record; absent counters of an
 *    older coupler read as 0 and absent accumulated results as their start values.
 *  - cp_rundir_resume_check() refuses a record that is not self-consistent (status, times,
 *    the file names of its step) or that names a file that is missing or differs from the
 *    one accepted; cp_rundir_hist_load() restores history.csv's committed rows exactly
 *    (a row after them, of a step that did not commit, is dropped).
 *  - A step's candidates get new names; cp_rundir_promote_files() moves the accepted ones in
 *    (rename); the previous accepted state is deleted (cp_rundir_after_commit) only after
 *    progress.json names the new one, so a SIGKILL anywhere leaves a resumable run: every
 *    commit is atomic (temporary + rename), and a killed process loses nothing the page
 *    cache holds (common/fsutil.h).
 *  - Durable checkpoints (power loss, kernel crash): a commit is also a checkpoint at the
 *    cadence of cp_rundir_checkpoint_due() and at the start and end of a session. Its files
 *    are fsynced before the record, and the record is linked as checkpoint.json; the state
 *    and SAV it names are kept until the next checkpoint is durable (however many steps
 *    commit in between). After a power loss progress.json may name files that never
 *    reached the disk: the resume refuses it naming the file, and
 *    `cp RUN/checkpoint.json RUN/progress.json` then `coupler resume RUN` goes on from the
 *    checkpoint (history.csv is cut back to its rows, later steps are recomputed).
 *  - cp_rundir_back_to_commit(): after a failed session the record is the committed one
 *    again (the call counts and wall times stay: they count the work done), history.csv is
 *    cut back to its committed bytes and the state files a failed commit moved in are removed.
 * Every failure is returned as a cm_status with a message naming the file.
 */
#ifndef CP_RUNDIR_H
#define CP_RUNDIR_H

#include "coupler/cp_config.h"
#include "common/fsutil.h"
#include "common/json.h"

#include <stddef.h>

#define CP_PATHN 4096

/* The commit record (progress.json). Paths are relative to the run folder. */
typedef struct {
    char status[16];       /* running | ok | failed */
    char scheme[16];
    char workers[16];      /* spawn | persistent: a resume keeps it (unless HBSIM_CP_WORKERS / --workers) */
    long step;             /* last accepted step (0: none) */
    double time_s, dt_next_s;
    char flow_state[256], mech_sav[256], m2f[256];
    long n_steps, newton, coupling_iter, dt_cuts, flow_calls, mech_calls, retries, flow_substeps;
    double w_flow, w_mech, w_io, w_spawn, w_total;
    double w_overlap;     /* the loop's file work done on its job thread, not waited on (not in w_io) */
    double w_overlap_other; /* the calls' summaries parsed and checked there, not waited on (not in w_other) */
    double w_other;       /* neither compute nor files nor the channel: the children's set-up and summary
                             and block encoding, the coupler's block encoding, decoding and checks and its
                             summary parsing (cp_protocol.c); before session 10 part of w_io */
    double bal[5];        /* water, methane, energy, hydrate (kinetic), salt; -1: not solved */
    double res_final;
    double p_well_min, t_well_min, ice_first, sh_well_final, k_well_min, c_well_min, settle_max;
    long plastic_final, not_converged_steps;
    double mob_final, mob_max; /* largest mobilised MC shear strength (mechsim): last, over the run */
    long mob_zone;
    double omega_prev;
    double tau_max;        /* largest start-of-step tau of the accepted steps (lagged schemes' warning) */
    long tau_cell;
    long sessions;
    /* production (scenes with wells): sums over the accepted steps of each flowsim call's
     * own account (fs_production.h), kg; the methane inventory of the first step's start
     * and of the last step's end, and the net methane inflow through boundaries and sources */
    double vp_cum, mw_cum, vr_cum, q_p_last, q_w_last, q_r_last;
    double ch4_init, ch4_final, ch4_in_bnd, ch4_in_src;
    /* deposit mechanics (mechsim/deposit.h) of the last accepted step; the time plastic
     * zones were first reported (NAN: never) */
    double subs_final, subs_max, pl_r_well, pl_r_top, pl_first;
    long pl_ever;
    /* near the well (mechsim/deposit.h): plastic zones in the well's range (last step, ever),
     * the time they first appeared, the mobilised strength at the well-bore wall (last step,
     * largest over the run), the ever-plastic ring around the bore (last step) */
    long pl_well_now, pl_well_ever;
    double pl_well_first, mob_wall_final, mob_wall_max, pl_r_bore;
    /* what a resume checks it starts from: FNV-1a 64 (hex) of the files named above and of
     * the scene copy, and the bytes of history.csv at the commit ("" / -1: not recorded) */
    char fnv_scene[20], fnv_flow[20], fnv_sav[20], fnv_m2f[20], fnv_f2m[20], fnv_hist[20];
    long hist_bytes;
} cp_progress;

/* A fresh run's record: status running, the scheme and workers named, nothing accumulated. */
void cp_progress_init(cp_progress *p, const char *scheme, const char *workers);

/* The counts and balance blocks that progress.json and summary.json share. */
void cp_progress_put_counts(cm_json *j, const cp_progress *p);
void cp_progress_put_balance(cm_json *j, const cp_progress *p);

typedef struct cp_rundir cp_rundir;

/* No I/O: the folder's name (paths under it are cut at CP_PATHN bytes). */
int cp_rundir_create(const char *run, cp_rundir **out);
/* Releases the lock. NULL-safe. */
void cp_rundir_free(cp_rundir *d);
const char *cp_rundir_path(const cp_rundir *d);
/* RUN/r into out ("" for ""). */
void cp_rundir_rel(const cp_rundir *d, const char *r, char *out, size_t n);

/* RUN/.lock, flock'ed (exclusive, not blocking) until cp_rundir_free(): CM_ERR_INPUT naming
 * the pid when another run or resume holds it. */
int cp_rundir_lock(cp_rundir *d);
/* mech/ state/ work/ logs/ exchange/ */
int cp_rundir_make_dirs(const cp_rundir *d);
/* work/ emptied (a session's start, an accepted step's end). */
int cp_rundir_clear_work(const cp_rundir *d);

/* ---- progress.json */
/* A checkpoint (cp_rundir_commit(d, p, 1)); on success p is the committed record. */
int cp_rundir_progress_write(cp_rundir *d, const cp_progress *p);
/* progress.json for p: published by rename (checkpoint 0), or a durable checkpoint: the
 * files p names (state, SAV, exchange files, history.csv) and their folders fsynced, then
 * progress.json fsynced, renamed and hard-linked as checkpoint.json, the run folder synced;
 * the previous checkpoint's state and SAV removed (see the contract). */
int cp_rundir_commit(cp_rundir *d, const cp_progress *p, int checkpoint);
/* Whether the step just accepted (number step, ending at t) is to be a durable checkpoint:
 * the last step, checkpoint_steps since the last, or checkpoint_interval_s of wall time
 * since the last (cp_config.h). */
int cp_rundir_checkpoint_due(const cp_rundir *d, const cp_config *c, long step, double t);
int cp_rundir_progress_read(cp_rundir *d, cp_progress *p);
const cp_progress *cp_rundir_committed(const cp_rundir *d);
void cp_rundir_set_committed(cp_rundir *d, const cp_progress *p);

/* Resume: p (as read) against the scene c and the files it names (hashes included). The
 * exchange files it names, for the caller's exchange validation: m2f and (step > 0) f2m. */
int cp_rundir_resume_check(const cp_rundir *d, const cp_progress *p, const cp_config *c, char *m2f, char *f2m,
                           size_t n);
/* The scene copy against the hash recorded ("" recorded: CM_OK). */
int cp_rundir_scene_check(const cp_rundir *d, const cp_progress *p);

/* ---- history.csv (kept in memory; written whole and atomically, or, atomic only and the
 * file as this session left it, its new rows appended: see cp_rundir_hist_write_io) */
void cp_rundir_hist_add(cp_rundir *d, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* The header row for the scene's monitors and wells. */
void cp_rundir_hist_header(cp_rundir *d, const cp_config *c);
int cp_rundir_hist_write(cp_rundir *d);
/* The same with the writer's options (io->durable = 0: atomic only; a checkpoint makes it
 * durable with the step's files, cp_rundir_commit). Atomic only, when history.csv still has
 * the length this session last wrote, the rows after those bytes are appended in place
 * instead (no temporary file, no rename): a reader may then see a row being written, and a
 * row cut short (a kill, a full disk) lies after the bytes progress.json commits, which
 * cp_rundir_hist_load and cp_rundir_back_to_commit cut away. */
int cp_rundir_hist_write_io(cp_rundir *d, const cm_io *io);
/* The committed rows of p's step (see the contract). */
int cp_rundir_hist_load(cp_rundir *d, const cp_progress *p);
/* Record the rows so far in p (history_bytes and its hash). */
void cp_rundir_hist_mark(const cp_rundir *d, cp_progress *p);

/* ---- accepting a step */
typedef struct {
    char r_flow[256], r_sav[256], r_m2f[CP_PATHN];      /* relative to the run folder */
    char h_flow[20], h_sav[20], h_m2f[20], h_f2m[20];   /* their FNV-1a */
} cp_step_files;

/* work/flow_N_K_sS.h5 and work/mech_N_K_sS.sav renamed to state/flow_N.h5 and
 * mech/mech_N.sav (made durable, with iteration K's exchange files and history.csv, by a
 * checkpoint: cp_rundir_commit): f's names, its hashes empty; then, once step n iteration
 * k's exchange files are written, the hashes of the state, the SAV and those files. */
int cp_rundir_promote_files(const cp_rundir *d, long n, int k, long session, cp_step_files *f);
/* f's names for step n iteration k (state/flow_N.h5, mech/mech_N.sav, its mech_to_flow),
 * hashes empty, nothing moved: a step whose state stays in the workers' memory. */
int cp_rundir_step_names(const cp_rundir *d, long n, int k, cp_step_files *f);
int cp_rundir_hash_files(const cp_rundir *d, long n, int k, cp_step_files *f);
/* f's hashes into the record (cp_rundir_record_step does it too). */
void cp_rundir_record_hashes(cp_progress *p, const cp_step_files *f);
/* The record of step n accepted at time t (the files, hashes and history marked). */
void cp_rundir_record_step(const cp_rundir *d, cp_progress *p, const cp_step_files *f, long n, double t,
                           double dt_next);
/* After the commit: the links state/flow.h5 and mech/mech.sav, the previous accepted
 * state removed (old: the committed record before this step) and, with keep_last, step
 * n's iterations other than k removed. */
void cp_rundir_after_commit(const cp_rundir *d, const cp_progress *old, const cp_progress *p, int k, int keep_last,
                            int max_iter);
/* keep_exchange = last: step's iterations other than k removed. */
void cp_rundir_keep_last(const cp_rundir *d, long step, int k, int max_iter);
/* work/ emptied (the folder kept): once the accepted iteration's candidates are promoted,
 * what is left there are the other iterations', which nothing reads. */
void cp_rundir_empty_work(const cp_rundir *d);

/* A resume refused with rc (CM_ERR_INPUT) while checkpoint.json is another record than
 * progress.json: the message gets the way back to the checkpoint; rc returned. */
int cp_rundir_refusal_hint(const cp_rundir *d, int rc);

/* After a failed session (see the contract); quiet: no note on stderr. */
void cp_rundir_back_to_commit(cp_rundir *d, cp_progress *p, int quiet);

/* ---- files of the run */
/* fsync path, its folder and the folders between that and the run folder. */
int cp_rundir_make_durable(const cp_rundir *d, const char *path);
/* dir/name -> target (relative), replaced atomically by rename. */
int cp_point_link(const char *dir, const char *name, const char *target);
int cp_copy_file(const char *from, const char *to);
void cp_rm_tree(const char *path);
/* FNV-1a 64 of data / of a file's bytes, as 16 hex digits. */
void cp_fnv_hex(const char *data, size_t len, char out[20]);
int cp_file_fnv(const char *path, char out[20]);

#endif
