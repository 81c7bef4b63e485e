/*
 * cp_protocol.h - the coupler's side of the child protocol (docs/architecture.md section 8):
 * the command lines of `flowsim step`, `mechsim batch` (with its FLAC3D.INI batch file) and
 * `mechsim run`, sent either as a new process per call (cp_proc_run) or as a line to a
 * persistent worker (`flowsim serve SCENE`, `mechsim serve`, cp_worker_call); the reading of
 * each call's summary.json; the mapping of the outcome to a status.
 *
 * Outcome of a call (every cp_protocol_* call below):
 *   CM_OK              the child exited 0 (a worker replied ok) and wrote its summary;
 *   CM_NOT_CONVERGED   exit 3: did not converge (the caller may cut dt);
 *   CM_ERR_INPUT       exit 2: bad input (never retried: the same input fails again);
 *   CM_ERR_IO          exit 1 or any other code, no summary, a child that could not be
 *                      started: a runtime failure, I/O included (ENOSPC, EIO);
 *   killed by a signal or over call_timeout_s: CM_ERR_IO with cp_protocol_transient() set
 *                      (the caller retries once at the same dt).
 * A failure's message names the program, how it ended, its last words (a worker's: from
 * its log) and its log file.
 *
 * Accounting: each call adds to the run's record (cp_progress): calls of each program,
 * Newton iterations and flow sub-steps, the worst balances, and wall time split into flow
 * (flowsim's Newton), mech (mechsim's solves), io (the children's time outside those, and
 * the batch file written here) and spawn (the round trip minus the child's own wall time).
 *
 * Persistent workers: with workers = persistent and a run folder whose name holds no white
 * space, flowsim keeps its end state in memory (--defer-save) and mechsim its model, and
 * the accepted iteration's state and SAV are written once, by cp_protocol_flow_save() and a
 * mechanics call without a SAV to restore (cp_protocol_deferring()). A worker that fails or
 * is killed is restarted by its next call.
 */
#ifndef CP_PROTOCOL_H
#define CP_PROTOCOL_H

#include "coupler/cp_config.h"
#include "coupler/cp_rundir.h"
#include "exchange/summary.h"
#include "exchange/xblock.h"

typedef struct cp_protocol cp_protocol;

/* What a call's summary.json reported (exchange/summary.h), for the caller's accounting. */
typedef struct {
    double newton, substeps, wall_child;
    double wall_compute;  /* of wall_child: flowsim's Newton, mechsim's solves (the rest: set-up and file I/O) */
    double wall_io;       /* of wall_child: the child's file reads and writes (its summary's wall_io_s or
                             wall_s.io; a summary without it: all of wall_child - wall_compute) */
    double bal[5];        /* water, methane, energy, hydrate (kinetic), salt; -1: not solved */
    int flow_converged;   /* flowsim step --newton: the step met its tolerances (a whole solve always does) */
    int deferred;         /* the summary goes to the job thread (cp_protocol_overlap_flush): the figures
                             above are unset, and the job adds them to the run's record */
} cp_call_info;

/* The programs bin_dir/flowsim and bin_dir/mechsim must be executable (CM_ERR_IO naming
 * the one that is not). run: the run folder; scene: the scene copy every child reads. c is
 * kept (it must outlive the protocol). */
int cp_protocol_create(const cp_config *c, const char *run, const char *scene, cp_protocol **out);
void cp_protocol_free(cp_protocol *pr);     /* stops the workers; NULL-safe */

/* workers = persistent: set up the two workers (each starts with its first call). Done
 * before the first call of a session, fresh or resumed, so that whether mechsim's SAV save
 * is deferred is the same in a step's every call. */
int cp_protocol_workers_setup(cp_protocol *pr);
/* The accepted iteration's SAV and flow state are written by separate calls (see above). */
int cp_protocol_deferring(const cp_protocol *pr);
/* The calls may pass their exchange blocks in memory (persistent workers set up, a run
 * folder whose name the line protocol carries): the m2f_blk / f2m_out members below. A
 * damaged frame either way is refused: the worker replies exit 2, the coupler's decoding
 * fails with CM_ERR_FORMAT naming the call. */
int cp_protocol_pipe(const cp_protocol *pr);

/* state_files = checkpoints with persistent workers, serial or MPI (cp_config.h): the accepted step's
 * flow state and model stay in the workers' memory (flowsim serve's --accept and `--state
 * -`, mechsim's batch `accept` and `restore -`), written only by the saves of a checkpoint
 * (cp_protocol_flow_save_begin and a mechanics call without sav_in: they write what the
 * workers' last calls ended with and accept nothing, so that a step failing after them
 * retries from the accepted state). Once a step is accepted, cp_protocol_step_accepted():
 * the workers' next calls accept it first. An `error` reply leaves a worker running; a
 * worker that ended has lost its accepted state: its next call starts from the file the
 * call names if that is on disk (state_on_disk, sav_on_disk), else fails with CM_ERR_IO and
 * cp_protocol_lost() set (the run goes back to its last checkpoint). cp_protocol_carry_get /
 * _set: the test hooks' call count and the worker starts, carried into the session that
 * goes back (its summary counts them all). cp_protocol_save_accepted: below. */
int cp_protocol_in_memory(const cp_protocol *pr);
void cp_protocol_step_accepted(cp_protocol *pr);
int cp_protocol_lost(const cp_protocol *pr);
void cp_protocol_carry_get(const cp_protocol *pr, long *calls, long *starts);
void cp_protocol_carry_set(cp_protocol *pr, long calls, long starts);

/* The last failed call was a child killed by a signal or over its time limit. */
int cp_protocol_transient(const cp_protocol *pr);
void cp_protocol_clear_transient(cp_protocol *pr);
/* The last flow call met its tolerances (granularity = newton: it may not have). */
int cp_protocol_flow_converged(const cp_protocol *pr);
/* The last flow call's end state waits in flowsim serve for cp_protocol_flow_save(). */
int cp_protocol_flow_kept(const cp_protocol *pr);
void cp_protocol_forget_kept(cp_protocol *pr);

/* For summary.json: worker starts, deferred SAV saves, flow state saves (0 for NULL). */
long cp_protocol_worker_starts(const cp_protocol *pr);
long cp_protocol_sav_saves(const cp_protocol *pr);
long cp_protocol_state_saves(const cp_protocol *pr);

/* `mechsim run SCENE --out OUT` (the geostatic equilibrium), logged to log; its summary is
 * OUT/summary.json. */
int cp_protocol_mech_run(cp_protocol *pr, const char *out, const char *log, cp_progress *acc);

/* One flowsim step call of coupling step n, iteration k, attempt a (logs and summary in
 * logdir: aA_iKK_flow.log / .json): from state_in (NULL or "": the scene's initial state)
 * with the mechanics update m2f_in (NULL or "": none) to t_to with first step dt, writing
 * state_out and the flow_to_mech file f2m; iterate: granularity = newton, the previous
 * iteration's state (NULL: none). */
typedef struct {
    long n;
    int k, attempt;
    const char *logdir;
    double t_to, dt;
    const char *state_in, *m2f_in, *state_out, *f2m, *iterate;
    int write_now;   /* persistent workers: write the state now rather than keep it for a `save` */
    int state_on_disk; /* state_in is on disk (a checkpoint's): cp_protocol_in_memory() passes it when the
                          worker no longer holds the accepted state */
    /* cp_protocol_pipe(): the exchange in memory over the worker's socket (exchange/xblock.h):
     * m2f_blk (not NULL) is sent as a frame for `--mech -` (m2f_in is then ignored), and
     * f2m_out (not NULL) receives the decoded, validated flow_to_mech block of `--export -`
     * (f2m is then ignored; the caller owns the block) */
    const ex_xblock *m2f_blk;
    ex_xblock **f2m_out;
} cp_flow_call;
int cp_protocol_flow(cp_protocol *pr, const cp_flow_call *fc, cp_progress *acc);

/* One mechanics call: the batch file restore SAV_IN / import F2M + solve / export M2F / save
 * SAV_OUT / results RESULTS (each NULL: left out) written to logdir/aA_iKK_mech.ini and
 * run as mechsim batch, linked as RUN/FLAC3D.INI when it saves, has no import (the final
 * call) or fails. Without sav_in it is the persistent
 * worker's deferred save of the model the last call left (aA_iKK_save.*, not counted as a
 * mechanics call). summary (may be NULL, n bytes): the path of the call's summary. */
typedef struct {
    long n;
    int k, attempt;
    const char *logdir;
    const char *sav_in, *f2m, *m2f, *sav_out, *results;
    const ex_xblock *f2m_blk;   /* as cp_flow_call's: the batch's `import -` and `export -` */
    int sav_on_disk;            /* sav_in is on disk (as cp_flow_call's state_on_disk) */
    ex_xblock **m2f_out;
} cp_mech_call;
int cp_protocol_mech(cp_protocol *pr, const cp_mech_call *mc, cp_progress *acc, cp_call_info *ci, char *summary,
                     size_t n);

/* Summaries on the workers' channel (cp_protocol_pipe(): `--summary -`, exchange/cmdline.h):
 * the accepted iteration's (the last flow call's and the last mechanics call's with an
 * import) are written to flow_json and mech_json, the paths their calls named (logs/,
 * atomic, not durable), for cp_production and the user; the other iterations' are read
 * from the channel only. A no-op when the summaries came as files. */
int cp_protocol_keep_summaries(cp_protocol *pr, const char *flow_json, const char *mech_json);
/* The same, in two parts, for a writer that runs later (the commit's job thread): the texts
 * taken out of pr (text[i] NULL: none; pr keeps no pointer to them), then written to the two
 * paths and freed (the texts are freed whatever the outcome; a kept set all NULL is a no-op).
 * With them the last piped iteration call's batch (cp_protocol_mech: the worker read a
 * shared file), text[2], written to ini (logs/step_N/aA_iK_mech.ini) as the step's record. */
typedef struct {
    char *text[3];
    size_t len[3];
    char ini[CP_PATHN];
} cp_kept_summaries;
void cp_protocol_take_summaries(cp_protocol *pr, cp_kept_summaries *out);
int cp_kept_summaries_write(cp_kept_summaries *k, const char *flow_json, const char *mech_json);
void cp_kept_summaries_free(cp_kept_summaries *k); /* the texts, unwritten */
/* The summary of the last flow call (which = 0) or of the last mechanics call with an import
 * (1) as its launch parsed and checked it (exchange/summary.h), whichever way it came; NULL
 * before such a call (or a failed parse). Owned by pr, valid until the next such call. */
const ex_summary *cp_protocol_summary(const cp_protocol *pr, int which);

/* flowsim serve kept the state of step n's accepted iteration k: `save
 * RUN/work/flow_N_K_sS.h5 --no-sync` (session s). */
int cp_protocol_flow_save(cp_protocol *pr, long n, int k, long session, cp_progress *acc);
/* The same in two halves: the `save` line sent, flowsim writes while the coupler goes on
 * (the mechanics save call of the same step: the two workers write in parallel), then its
 * reply awaited. _end after a failed _begin, or without one, is a no-op. */
int cp_protocol_flow_save_begin(cp_protocol *pr, long n, int k, long session, cp_progress *acc);
int cp_protocol_flow_save_end(cp_protocol *pr, cp_progress *acc);
/* state_files = checkpoints: the accepted step n (iteration k) written from the workers'
 * memory as RUN/work/flow_N_K_sS.h5 and RUN/work/mech_N_K_sS.sav (its batch file in
 * logdir), for a checkpoint after the step (a failed session's end: coupler/cp_run.c). */
int cp_protocol_save_accepted(cp_protocol *pr, long n, int k, long session, const char *logdir, cp_progress *acc);

/* Overlap: the loop's file work that the coming calls do not read (the commit of the step
 * just accepted: coupler/cp_run.c), done on a thread of its own while the loop goes on with
 * the next step's calls. cp_protocol_overlap_set awaits a job still running and sets fn(ctx)
 * as the next job; the next call sent to a persistent worker hands it to the thread right
 * after its line is sent (so that it runs while the loop's thread waits for the worker), and
 * it may run on beyond that call. When no thread can be made, or no worker call comes before
 * the flush, it runs on the loop's thread, its wall time io in acc. fn must touch only what
 * the loop leaves alone until the flush (coupler/cp_run.c: the step's pending commit).
 * cp_protocol_overlap_flush awaits it: the time waited is io in acc, the rest of the job's
 * wall time w_overlap (hidden, not part of the total); it returns the status of the first
 * job that failed since the last flush (its message set again; CM_OK when none) and forgets
 * it. cp_protocol_free awaits a job still running. */
void cp_protocol_overlap_set(cp_protocol *pr, int (*fn)(void *ctx), void *ctx, cp_progress *acc);
int cp_protocol_overlap_flush(cp_protocol *pr, cp_progress *acc);

#endif
