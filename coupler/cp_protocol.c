/* cp_protocol.c - command lines, launches and summaries of the coupler's calls (see
 * cp_protocol.h). */
#include "coupler/cp_text.h"
#include "coupler/cp_protocol.h"
#include "coupler/cp_proc.h"
#include "coupler/cp_jobs.h"
#include "common/fsutil.h"
#include "common/status.h"
#include "exchange/cmdline.h"
#include "exchange/summary.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

struct cp_protocol {
    const cp_config *cfg;
    char run[CP_PATHN], scene[CP_PATHN], flowsim[CP_PATHN], mechsim[CP_PATHN];
    cp_worker wf, wm;    /* workers = persistent: flowsim serve, mechsim serve */
    int workers_up;
    int defer_save;      /* persistent workers: the SAV and the flow state are saved once per accepted step */
    long saves_deferred; /* those save calls (mechsim) */
    long flow_saves;     /* flowsim serve's `save` calls */
    int via_worker;      /* the last launch went to a persistent worker */
    int flow_kept;       /* the last flow call was a worker's, with --defer-save: its state waits for `save` */
    int flow_converged;  /* the last flow call met its tolerances (granularity = newton: may be 0) */
    int transient;       /* the last failure: a child killed by a signal or over its time limit */
    long calls;          /* launches and worker calls of this run (cp_proc.h: the test hooks' numbering) */
    int save_sent;       /* a flow `save` is in progress (cp_protocol_flow_save_begin) */
    /* state_files = checkpoints (cp_protocol_in_memory): the accepted step's flow state and
     * model stay in the workers' memory. flow_mem, mech_mem: the worker's start
     * (cp_worker.starts) in which it took the accepted state (0: it holds none); *_accept:
     * the worker's last call ended the step just accepted, so its next call accepts that
     * end first (--accept, the batch's `accept`); lost: a call needed the accepted state of
     * a worker that has ended since, and the state is not on disk either */
    int mem;
    long flow_mem, mech_mem;
    long flow_live, mech_live; /* the worker's start of its last successful call (its kept end state, its model) */
    int flow_accept, mech_accept;
    int lost;
    long starts_before;  /* worker starts of the sessions this command went back from (cp_protocol_carry_set) */
    char save_path[CP_PATHN];
    /* summaries on the workers' channel (`--summary -`): the texts of the last flow call and
     * of the last mechanics call with an import, written to logs/ once the step is accepted
     * (cp_protocol_keep_summaries); NULL: none (or they came as files) */
    char *sum_text[2];
    size_t sum_len[2];
    /* the last piped iteration call's batch as its step's record (logs/step_N/aA_iK_mech.ini,
     * written with the step's commit: cp_protocol_take_summaries), and the content names of
     * the shared batch files written in this session (RUN/logs/batch/: cp_protocol_mech) */
    char *batch_text;
    size_t batch_len;
    char batch_ini[CP_PATHN];
    unsigned long long batch_known[16];
    int n_batch_known;
    /* the same two calls' summaries as parsed and checked by launch (whether they came on
     * the channel or as files), for cp_protocol_summary(): the accepted step's row is made
     * from them without reading and parsing the files again */
    ex_summary *sum_doc[2];
    /* the job thread (coupler/cp_jobs.h): the commit set by cp_protocol_overlap_set, handed
     * to it at the next worker call's send (ov_next), and the calls' summaries parsed there
     * (defer_sum: persistent workers, whole steps); the first failure since the last flush */
    cp_jobs *jobs;
    int (*ov_next)(void *ctx);
    void *ov_next_ctx;
    int commit_queued;   /* a commit is among the jobs since the last flush */
    int defer_sum;
    int ov_rc;
    char ov_msg[2048];
};

/* A call's figures (cp_call_info) as its caller counts them: flowsim's Newton time, Newton
 * iterations, time steps and balances (flow), or mechsim's solve time; then the child's
 * file work io and the rest of its wall time other. */
static void tally_call(const cp_call_info *ci, int flow, cp_jobs_tally *t)
{
    if (flow) {
        t->w_flow += ci->wall_compute;
        t->newton += (long)ci->newton;
        t->flow_substeps += (long)ci->substeps;
        for (int q = 0; q < 5; q++) t->bal[q] = fmax(t->bal[q], ci->bal[q]);
    } else t->w_mech += ci->wall_compute;
    t->w_io += ci->wall_io;
    t->w_other += fmax(ci->wall_child - ci->wall_compute - ci->wall_io, 0.0);
}

/* A tally added to the run's record. */
static void tally_to(cp_progress *acc, const cp_jobs_tally *t)
{
    acc->w_flow += t->w_flow;
    acc->w_mech += t->w_mech;
    acc->w_io += t->w_io;
    acc->w_other += t->w_other;
    acc->w_spawn += t->w_spawn;
    acc->newton += t->newton;
    acc->flow_substeps += t->flow_substeps;
    for (int q = 0; q < 5; q++) acc->bal[q] = fmax(acc->bal[q], t->bal[q]);
}

/* A call's figures added to the run's record at once (its summary parsed on the loop's thread). */
static void account_call(cp_progress *acc, const cp_call_info *ci, int flow)
{
    cp_jobs_tally t;
    cp_jobs_tally_init(&t);
    tally_call(ci, flow, &t);
    tally_to(acc, &t);
}

/* The first failure is the one the flush reports. */
static void overlap_keep(cp_protocol *pr, int rc, const char *msg)
{
    if (rc && !pr->ov_rc) {
        pr->ov_rc = rc;
        cp_sfmt(pr->ov_msg, sizeof pr->ov_msg, "%s", msg);
    }
}

/* The commit set runs now (waited on: io), when no call takes it before the flush. */
static void overlap_inline(cp_protocol *pr, cp_progress *acc)
{
    int (*fn)(void *) = pr->ov_next;
    pr->ov_next = NULL;
    if (!fn) return;
    double t0 = cm_wall_s();
    int rc = fn(pr->ov_next_ctx);
    acc->w_io += cm_wall_s() - t0;
    overlap_keep(pr, rc, rc ? cm_error_msg() : "");
}

typedef struct { int (*fn)(void *); void *ctx; } commit_job;
static int run_commit(void *vc, cp_jobs_tally *out)
{
    (void)out;
    commit_job c = *(commit_job *)vc;
    free(vc);
    return c.fn(c.ctx);
}

/* The commit set handed to the job thread: by a worker call right after its line is sent,
 * so that it runs while the loop's thread waits for the worker (two of the three busy, not
 * all three at once on a two-core machine), and on after the call if it needs to. */
static void overlap_kick(cp_protocol *pr, cp_progress *acc)
{
    if (!pr->ov_next) return;
    commit_job *c = malloc(sizeof *c);
    if (!c) { overlap_inline(pr, acc); return; }
    *c = (commit_job){pr->ov_next, pr->ov_next_ctx};
    pr->ov_next = NULL;
    pr->commit_queued = 1;
    cp_jobs_add(pr->jobs, 0, run_commit, c);
}

/* Every job queued done: the waited time is io as far as the commit's wall goes (the commit
 * is the first job queued, the summaries behind it), the rest other; what the jobs took
 * beyond it is hidden (w_overlap, w_overlap_other: not part of the total); the calls'
 * figures the summaries gave are added to acc. */
static void jobs_join(cp_protocol *pr, cp_progress *acc)
{
    if (!cp_jobs_pending(pr->jobs)) return;
    double waited, wall[2];
    cp_jobs_tally t;
    char msg[2048];
    int rc = cp_jobs_wait(pr->jobs, &waited, wall, &t, msg, sizeof msg);
    double wio = pr->commit_queued ? fmin(waited, wall[0]) : 0.0;
    pr->commit_queued = 0;
    acc->w_io += wio;
    acc->w_other += waited - wio;
    acc->w_overlap += fmax(wall[0] - wio, 0.0);
    acc->w_overlap_other += fmax(wall[1] - (waited - wio), 0.0);
    tally_to(acc, &t);
    overlap_keep(pr, rc, msg);
}

void cp_protocol_overlap_set(cp_protocol *pr, int (*fn)(void *ctx), void *ctx, cp_progress *acc)
{
    jobs_join(pr, acc); /* one commit at a time */
    overlap_inline(pr, acc);
    pr->ov_next = fn;
    pr->ov_next_ctx = ctx;
}

int cp_protocol_overlap_flush(cp_protocol *pr, cp_progress *acc)
{
    jobs_join(pr, acc);
    overlap_inline(pr, acc); /* set, and no call since to take it */
    int rc = pr->ov_rc;
    pr->ov_rc = CM_OK;
    if (rc) return cm_error_set_at(__FILE__, __LINE__, rc, "%s", pr->ov_msg);
    return CM_OK;
}

/* Summaries come on the channel: every call a persistent worker takes (cp_protocol_pipe()),
 * the MPI flavours' too (flowsim/mpi_serve.c, mechsim/mpi_serve.c: rank 0 sends the text). */
static int sock_summary(const cp_protocol *pr)
{
    return cp_protocol_pipe(pr);
}


int cp_protocol_create(const cp_config *c, const char *run, const char *scene, cp_protocol **out)
{
    *out = NULL;
    cp_protocol *pr = calloc(1, sizeof *pr);
    if (!pr) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    pr->cfg = c;
    cp_sfmt(pr->run, sizeof pr->run, "%s", run);
    cp_sfmt(pr->scene, sizeof pr->scene, "%s", scene);
    cp_sfmt(pr->flowsim, sizeof pr->flowsim, "%s/flowsim", c->bin_dir);
    cp_sfmt(pr->mechsim, sizeof pr->mechsim, "%s/mechsim", c->bin_dir);
    pr->defer_save = c->workers == CP_WORKERS_PERSISTENT && !strpbrk(run, " \t\r\n");
    /* the MPI workers too (flowsim/mpi_serve.c, mechsim/mpi_serve.c: the same serve lines);
     * granularity = newton (an iterate file per call) and state_files = every_step keep the
     * files of every step */
    pr->mem = pr->defer_save && !c->newton_granular && !c->state_every_step;
    /* an iteration call's summary is parsed and checked on the job thread, off the loop's
     * path: the loop reads nothing in it before the step's end (granularity = newton reads
     * flowsim's `converged` at once) */
    pr->defer_sum = c->workers == CP_WORKERS_PERSISTENT && !c->newton_granular;
    int rc = cp_jobs_create(&pr->jobs);
    if (!rc && access(pr->flowsim, X_OK) != 0)
        rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_IO, "program %s not found (or not executable)", pr->flowsim);
    else if (!rc && access(pr->mechsim, X_OK) != 0)
        rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_IO, "program %s not found (or not executable)", pr->mechsim);
    if (rc) { cp_jobs_free(pr->jobs); free(pr); return rc; }
    *out = pr;
    return CM_OK;
}

void cp_protocol_free(cp_protocol *pr)
{
    if (!pr) return;
    cp_jobs_free(pr->jobs); /* a job never outlives its protocol: what is queued runs first */
    if (pr->workers_up) { cp_worker_free(&pr->wf); cp_worker_free(&pr->wm); }
    free(pr->sum_text[0]);
    free(pr->sum_text[1]);
    free(pr->batch_text);
    ex_summary_free(pr->sum_doc[0]);
    ex_summary_free(pr->sum_doc[1]);
    free(pr);
}

int cp_protocol_workers_setup(cp_protocol *pr)
{
    if (pr->cfg->workers != CP_WORKERS_PERSISTENT || pr->workers_up) return CM_OK;
    char fl[CP_PATHN], ml[CP_PATHN];
    cp_sfmt(fl, sizeof fl, "%s/logs/flow_worker.log", pr->run);
    cp_sfmt(ml, sizeof ml, "%s/logs/mech_worker.log", pr->run);
    char *fa[] = {pr->flowsim, "serve", pr->scene, NULL};
    char *ma[] = {pr->mechsim, "serve", NULL};
    int rc = pr->cfg->ranks_flow ? cp_worker_init_mpi_arg(&pr->wf, pr->cfg->mpiexec, pr->cfg->ranks_flow,
                                                          pr->cfg->mpi_flowsim, pr->scene, fl, &pr->calls)
                                 : cp_worker_init(&pr->wf, fa, fl, &pr->calls);
    if (!rc) rc = pr->cfg->ranks_mech ? cp_worker_init_mpi(&pr->wm, pr->cfg->mpiexec, pr->cfg->ranks_mech,
                                                            pr->cfg->mpi_mechsim, ml, &pr->calls)
                                      : cp_worker_init(&pr->wm, ma, ml, &pr->calls);
    if (rc) { cp_worker_free(&pr->wf); return rc; }
    pr->workers_up = 1;
    /* a failed call leaves the accepted state in the workers as it was (flowsim/main.c
     * serve, mechsim/batch.h `accept`): a retry needs the workers that hold it */
    pr->wf.keep_on_error = pr->wm.keep_on_error = pr->mem;
    return CM_OK;
}

int cp_protocol_in_memory(const cp_protocol *pr) { return pr && pr->mem; }
int cp_protocol_lost(const cp_protocol *pr) { return pr && pr->lost; }
void cp_protocol_carry_get(const cp_protocol *pr, long *calls, long *starts)
{
    *calls = pr ? pr->calls : 0;
    *starts = cp_protocol_worker_starts(pr);
}
void cp_protocol_carry_set(cp_protocol *pr, long calls, long starts)
{
    if (!pr) return;
    pr->calls = calls;
    pr->starts_before = starts;
}

/* The worker still runs in the start in which it took the accepted state. */
static int holds(const cp_worker *w, long mem) { return mem > 0 && w->pid > 0 && w->starts == mem; }

/* A checkpoint's saves write what the workers' last calls kept and accept nothing: a step
 * that fails after them starts its retry from the accepted state. */
void cp_protocol_step_accepted(cp_protocol *pr)
{
    if (!pr->mem) return;
    pr->flow_accept = pr->mech_accept = 1;
}

/* A call that needs the accepted state of a worker that no longer holds it, and the state
 * is not on disk: the run must go back to its last checkpoint (cp_run.c). */
static int lost_state(cp_protocol *pr, const char *who, const char *what, long n)
{
    pr->lost = 1;
    CM_FAIL(CM_ERR_IO, "%s ended, and with it the accepted %s of step %ld, which was in its memory only "
            "(state_files = checkpoints: written at the checkpoints)", who, what, n - 1);
}

/* Persistent mechsim keeps the model of the last call: the SAV is written by a separate
 * call once the step's iteration is accepted (the same file, the same bytes' content as a
 * batch's `save` writes, since nothing runs on the model in between). */
int cp_protocol_deferring(const cp_protocol *pr) { return pr->defer_save && pr->workers_up; }
/* MPI workers (ranks_mech, ranks_flow) take and send frames as the serial ones do (rank 0
 * reads and writes them: mechsim/mpi_serve.c, flowsim/mpi_serve.c) */
int cp_protocol_pipe(const cp_protocol *pr)
{
    return cp_protocol_deferring(pr);
}
int cp_protocol_transient(const cp_protocol *pr) { return pr->transient; }
void cp_protocol_clear_transient(cp_protocol *pr) { pr->transient = 0; }
int cp_protocol_flow_converged(const cp_protocol *pr) { return pr->flow_converged; }
int cp_protocol_flow_kept(const cp_protocol *pr) { return pr->flow_kept; }
void cp_protocol_forget_kept(cp_protocol *pr) { pr->flow_kept = 0; }
long cp_protocol_worker_starts(const cp_protocol *pr)
{
    return pr ? pr->starts_before + (pr->workers_up ? pr->wf.starts + pr->wm.starts : 0) : 0;
}
long cp_protocol_sav_saves(const cp_protocol *pr) { return pr ? pr->saves_deferred : 0; }
long cp_protocol_state_saves(const cp_protocol *pr) { return pr ? pr->flow_saves : 0; }

/* ---------------------------------------------------------------- launching */

/* workers = persistent: the worker for this call (flowsim step, mechsim batch), or NULL
 * (any other call, or a word the line protocol cannot carry: then the program is spawned);
 * line: the command, the words of argv after the program and command (exchange/cmdline.h:
 * for step also after SCENE; for batch from "batch" on). */
static cp_worker *worker_for(cp_protocol *pr, const ex_argv *v, char *line, size_t n)
{
    if (pr->cfg->workers != CP_WORKERS_PERSISTENT || v->argc < 2 || !pr->workers_up) return NULL;
    int from;
    cp_worker *w;
    if (!strcmp(v->argv[1], "step") && v->argc > 2) { w = &pr->wf; from = 3; }
    else if (!strcmp(v->argv[1], "batch")) { w = &pr->wm; from = 1; }
    else return NULL;
    if (ex_argv_line(v, from, line, n) != CM_OK) { cm_error_clear(); return NULL; }
    return w;
}

/* The last two non-empty lines of text that are not the coupler's own "== " lines (text is
 * cut at its newlines). */
static void last_lines(char *text, char *buf, size_t n)
{
    char *lines[2] = {NULL, NULL};
    for (char *line = text; line && *line;) {
        char *nl = strchr(line, '\n');
        if (nl) *nl = 0;
        if (*line && strncmp(line, "== ", 3)) { lines[0] = lines[1]; lines[1] = line; }
        line = nl ? nl + 1 : NULL;
    }
    buf[0] = 0;
    if (lines[1]) cp_sfmt(buf, n, "%s%s%s", lines[0] ? lines[0] : "", lines[0] ? " | " : "", lines[1]);
}

/* What a worker wrote to its log about the call that ended it: the lines after the
 * coupler's last "== call" line, or, when there are none (a worker may write before the
 * coupler logs the call), the lines before it. */
static void worker_tail(const char *log, char *buf, size_t n)
{
    char raw[4096];
    cp_proc_log_tail(log, raw, sizeof raw);
    char *cl = NULL;
    for (char *c = raw; (c = strstr(c, "== call ")) != NULL; c++) cl = c;
    buf[0] = 0;
    if (cl) {
        char *after = strchr(cl, '\n');
        if (after) last_lines(after + 1, buf, n);
        *cl = 0;
    }
    if (!buf[0]) last_lines(raw, buf, n);
}

/* A call's figures from its summary sm (exchange/summary.h) into ci. */
static void call_figures(const ex_summary *sm, cp_call_info *ci)
{
    const ex_summary_values *sv = ex_summary_get(sm);
    double w = isfinite(sv->wall_total_s) ? sv->wall_total_s : 0.0;
    ci->wall_child = w;
    ci->wall_compute = fmin(w, isfinite(sv->wall_compute_s) ? sv->wall_compute_s : w);
    ci->wall_io = isfinite(sv->wall_io_s) ? fmin(fmax(sv->wall_io_s, 0.0), w - ci->wall_compute) : w - ci->wall_compute;
    ci->newton = sv->newton_iterations > 0 ? (double)sv->newton_iterations : 0;
    ci->substeps = sv->is_flow && sv->steps > 0 ? (double)sv->steps : 0; /* flowsim's time steps */
    /* the balances of the equations solved; an equation not solved reads as 0 (water,
     * methane, energy) or -1 (hydrate, salt: left out of the run's summary) */
    for (int q = 0; q < 5; q++) ci->bal[q] = isfinite(sv->balance_rel[q]) ? sv->balance_rel[q] : q < 3 ? 0 : -1;
    ci->flow_converged = sv->converged;
}

/* The round trip rt of a call whose worker replied `ok T_S` (ww; NaN: none) split: the
 * worker's own time on it (the line parsed, the frame decoded, the call, the summary and the
 * frame built) beyond the summary's wall w is in memory, other; the rest is the channel,
 * spawn (without T_S, all but w). */
static void round_trip(double rt, double ww, double w, double *other, double *spawn)
{
    double own = isfinite(ww) && ww >= w ? fmin(ww, rt) : w;
    *other += own - w;
    *spawn += fmax(rt - own, 0.0);
}

/* An iteration call's summary from the channel, parsed and checked on the job thread
 * (pr->defer_sum): kept as launch keeps it (sum_doc, sum_text: the loop reads them after
 * the flush), its figures added to the jobs' tally as the call's caller adds them. */
typedef struct {
    cp_protocol *pr;
    char *text;
    size_t len;
    int keep;            /* 0 a flow call's, 1 a mechanics call's */
    double rt, ww;       /* the round trip, the worker's T_S */
    char src[160], who[32], log[CP_PATHN];
} sum_job;

static int run_summary(void *vj, cp_jobs_tally *t)
{
    sum_job *j = vj;
    cp_protocol *pr = j->pr;
    ex_summary *sm = NULL;
    int rc = ex_summary_parse(j->text, j->len, j->src, &sm);
    if (rc) {
        cm_error_prefix("%s (log %s)", j->who, j->log);
        free(j->text);
        free(j);
        return rc;
    }
    cp_call_info ci;
    memset(&ci, 0, sizeof ci);
    call_figures(sm, &ci);
    tally_call(&ci, j->keep == 0, t);
    round_trip(j->rt, j->ww, ci.wall_child, &t->w_other, &t->w_spawn);
    ex_summary_free(pr->sum_doc[j->keep]);
    pr->sum_doc[j->keep] = sm;
    free(pr->sum_text[j->keep]);
    pr->sum_text[j->keep] = j->text;
    pr->sum_len[j->keep] = j->len;
    free(j);
    return CM_OK;
}

/* The block a worker's reply carried, decoded and checked (in memory: other). */
static int take_frame(cp_worker *wk, const char *what, const char *who, const char *log, ex_xblock **fout,
                      cp_progress *acc)
{
    double t0 = cm_wall_s();
    size_t n = 0;
    char *f = cp_worker_take_frame(wk, &n);
    int rc = f ? ex_xblock_decode(f, n, what, fout)
               : cm_error_set_at(__FILE__, __LINE__, CM_ERR_FORMAT, "%s: %s replied ok without its frame (log %s)", what,
                                 who, log);
    free(f);
    acc->w_other += cm_wall_s() - t0;
    return rc;
}

/* Launch (a process, or a line to the worker); on failure set a message with the child's
 * last words and its log; on success read its summary sum_json into ci. */
/* fin (may be NULL): a block sent as a frame before the line; fout (may be NULL): the block
 * the worker's reply must carry, decoded (what: its name in messages). Both need a worker. */
static int launch(cp_protocol *pr, const ex_argv *v, const char *log, const char *sum_json, const char *who,
                  cp_call_info *ci, cp_progress *acc, const ex_xblock *fin, ex_xblock **fout, const char *what,
                  int keep)
{
    cp_proc_result res;
    char line[4 * CP_PATHN], reply[1024];
    cp_worker *wk = worker_for(pr, v, line, sizeof line);
    double limit = pr->cfg->timeout_s;
    pr->via_worker = wk != NULL;
    if (fout) *fout = NULL;
    if (!wk && (fin || fout))
        CM_FAIL(CM_ERR_INPUT, "%s: the exchange in memory needs a persistent worker (internal)", who);
    char *fb = NULL;
    size_t fl = 0;
    if (fin) { /* in memory: other, not io */
        double t0 = cm_wall_s();
        CM_TRY(ex_xblock_encode(fin, &fb, &fl));
        acc->w_other += cm_wall_s() - t0;
    }
    int rc = wk ? cp_worker_send_frame(wk, line, fb, fl) : CM_OK;
    if (wk) overlap_kick(pr, acc); /* the commit's job runs while the worker computes */
    else rc = cp_proc_run(v->argv, log, limit, &pr->calls, &res);
    free(fb);
    if (!rc && wk) rc = cp_worker_finish(wk, limit, reply, sizeof reply, &res);
    if (rc) return rc;
    if (wk) log = wk->log;
    char tail[2048];
    pr->transient = 0;
    if (res.timed_out || res.exit_code != 0) {
        if (wk && (res.exit_code < 0 || res.timed_out || !strncmp(reply, "the worker ended", 16))) {
            /* a worker that ended (e.g. on a scene it rejected) or was killed sent no reason:
             * what it last wrote to its log is the reason */
            char wt[1200];
            worker_tail(log, wt, sizeof wt);
            cp_sfmt(tail, sizeof tail, "%s%s%s", reply, wt[0] ? "; the worker's log ends: " : "", wt);
        } else if (wk) cp_sfmt(tail, sizeof tail, "%s", reply);
        else cp_proc_log_tail(log, tail, sizeof tail);
        char how[128];
        if (res.timed_out) cp_sfmt(how, sizeof how, "exceeded call_timeout_s = %g s and was killed", limit);
        else if (res.exit_code < 0) cp_sfmt(how, sizeof how, "was killed by signal %d", res.signal);
        else cp_sfmt(how, sizeof how, "exited with code %d", res.exit_code);
        /* exit 3: did not converge (the caller may cut dt); 2: bad input (stop, never
         * retried: the same input fails again); 1 and any other code: a runtime failure,
         * I/O included (ENOSPC, EIO: stop, keep the last good state, never cut dt for it);
         * killed by a signal or over the time limit: transient (retried once, same dt) */
        int code = res.exit_code == 3 ? CM_NOT_CONVERGED : res.exit_code == 2 ? CM_ERR_INPUT : CM_ERR_IO;
        pr->transient = res.timed_out || res.exit_code < 0;
        return cm_error_set_at(__FILE__, __LINE__, code, "%s %s: %s (log %s)", who, how,
                               tail[0] ? tail : "no output", log);
    }
    /* the call's summary, read and checked against its program's schema (exchange/summary.h):
     * a missing required key is an error, not a zero */
    ex_summary *sm = NULL;
    double t_sum = cm_wall_s();
    int from_file = 1;
    if (wk && !strcmp(sum_json, "-")) {
        from_file = 0;
        /* the summary came on the channel, before the reply (exchange/cmdline.h) */
        size_t sl = 0;
        char *st = cp_worker_take_summary(wk, &sl);
        if (!st) return cm_error_set_at(__FILE__, __LINE__, CM_ERR_IO, "%s replied ok without its summary (log %s)", who, log);
        char src[160];
        cp_sfmt(src, sizeof src, "%s's summary of call %ld", who, wk->call);
        if (pr->defer_sum && keep >= 0) { /* parsed and accounted on the job thread (the caller skips its accounting) */
            sum_job *sj = malloc(sizeof *sj);
            /* (never parsed here instead: the jobs own sum_doc and sum_text until the flush) */
            if (!sj) { free(st); return cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); }
            *sj = (sum_job){pr, st, sl, keep, res.wall_s, res.worker_wall_s, "", "", ""};
            cp_sfmt(sj->src, sizeof sj->src, "%s", src);
            cp_sfmt(sj->who, sizeof sj->who, "%s", who);
            cp_sfmt(sj->log, sizeof sj->log, "%s", log);
            cp_jobs_add(pr->jobs, 1, run_summary, sj);
            ci->deferred = 1;
            ci->flow_converged = 1; /* whole steps (pr->defer_sum) */
            acc->w_other += cm_wall_s() - t_sum;
            return fout ? take_frame(wk, what, who, log, fout, acc) : CM_OK;
        }
        rc = ex_summary_parse(st, sl, src, &sm);
        if (!rc && keep >= 0) {
            free(pr->sum_text[keep]);
            pr->sum_text[keep] = st;
            pr->sum_len[keep] = sl;
            st = NULL;
        }
        free(st);
    } else rc = ex_summary_read(sum_json, &sm);
    /* a summary file read is io; one on the channel parsed and checked in memory, other */
    if (from_file) acc->w_io += cm_wall_s() - t_sum;
    else acc->w_other += cm_wall_s() - t_sum;
    if (rc == CM_ERR_IO)
        return cm_error_set_at(__FILE__, __LINE__, CM_ERR_IO, "%s wrote no summary %s (log %s)", who, sum_json, log);
    if (rc) {
        cm_error_prefix("%s (log %s)", who, log);
        return rc;
    }
    call_figures(sm, ci);
    double w = ci->wall_child;
    if (keep >= 0) { /* kept for cp_protocol_summary() */
        ex_summary_free(pr->sum_doc[keep]);
        pr->sum_doc[keep] = sm;
    } else ex_summary_free(sm);
    round_trip(res.wall_s, res.worker_wall_s, w, &acc->w_other, &acc->w_spawn);
    return fout ? take_frame(wk, what, who, log, fout, acc) : CM_OK;
}

int cp_protocol_mech_run(cp_protocol *pr, const char *out, const char *log, cp_progress *acc)
{
    char js[CP_PATHN];
    cp_sfmt(js, sizeof js, "%s/summary.json", out);
    /* --no-sync: the step-0 checkpoint makes durable the files progress.json names (the SAV's
     * copy in mech/, the mech_to_flow file); mech0/ itself needs no fsync */
    ex_argv v = {.argc = 6, .argv = {pr->mechsim, "run", pr->scene, "--out", (char *)out, "--no-sync", NULL}};
    cp_call_info ci;
    memset(&ci, 0, sizeof ci);
    acc->mech_calls++;
    CM_TRY(launch(pr, &v, log, js, "mechsim run", &ci, acc, NULL, NULL, NULL, -1));
    account_call(acc, &ci, 0);
    return CM_OK;
}

int cp_protocol_flow(cp_protocol *pr, const cp_flow_call *fc, cp_progress *acc)
{
    const cp_config *c = pr->cfg;
    char log[CP_PATHN], js[CP_PATHN];
    cp_sfmt(log, sizeof log, "%s/a%d_i%02d_flow.log", fc->logdir, fc->attempt, fc->k);
    cp_sfmt(js, sizeof js, "%s/a%d_i%02d_flow.json", fc->logdir, fc->attempt, fc->k);
    if (!sock_summary(pr)) unlink(js); /* a file summary: none left from an earlier attempt */
    ex_flow_step a;
    ex_flow_step_init(&a);
    a.scene = pr->scene;
    a.to_s = fc->t_to;
    a.save = fc->state_out;
    a.state = fc->state_in;
    int state_arg = fc->state_in && *fc->state_in;
    if (pr->mem && state_arg) {
        /* the accepted state from the worker's memory (the end state its last call kept, when
         * that ended the step just accepted); after the worker ended, the file when the step
         * it names is a checkpoint's */
        if (pr->flow_accept && holds(&pr->wf, pr->flow_live)) { a.accept = 1; a.state = "-"; }
        else if (!pr->flow_accept && holds(&pr->wf, pr->flow_mem)) a.state = "-";
        else if (!fc->state_on_disk) return lost_state(pr, "the flow worker (flowsim serve)", "flow state", fc->n);
    }
    a.mech = fc->m2f_blk ? "-" : fc->m2f_in;
    a.export_path = fc->f2m_out ? "-" : fc->f2m;
    a.scheme = cp_scheme_name(c->scheme);
    a.step = fc->n;
    a.iter = fc->k;
    a.dt_s = fc->dt;
    a.summary = sock_summary(pr) ? "-" : js; /* `-`: on the worker's channel */
    a.no_sync = 1; /* candidates: the accepted step's are made durable when it is accepted */
    if (c->newton_granular) { /* its state is the next call's --iterate: written at once */
        a.newton = 1;
        a.iterate = fc->iterate;
    } else a.defer_save = pr->defer_save && !fc->write_now; /* flowsim serve; `flowsim step` writes at once */
    ex_argv v;
    CM_TRY(ex_flow_step_argv(&a, pr->flowsim, &v));
    cp_call_info ci;
    memset(&ci, 0, sizeof ci);
    acc->flow_calls++;
    pr->flow_kept = 0;
    char what[96];
    cp_sfmt(what, sizeof what, "the flow_to_mech frame of step %ld iteration %d", fc->n, fc->k);
    int lrc = launch(pr, &v, log, a.summary, "flowsim", &ci, acc, fc->m2f_blk, fc->f2m_out, what, 0);
    if (pr->mem) {
        /* --accept is done at the call's start, whatever its outcome; a file read becomes
         * the accepted state too */
        if (a.accept || (!lrc && state_arg)) pr->flow_mem = pr->wf.starts;
        if (state_arg) pr->flow_accept = 0;
        if (!lrc) pr->flow_live = pr->wf.starts;
    }
    CM_TRY(lrc);
    pr->flow_kept = a.defer_save && pr->via_worker && !c->newton_granular;
    pr->flow_converged = ci.flow_converged;
    if (ci.deferred) return CM_OK; /* its figures come with its summary, on the job thread */
    account_call(acc, &ci, 1);
    return CM_OK;
}

/* A batch file, written in place: mechsim reads it only after the line naming it is sent,
 * when it is whole, and nothing is resumed from it (each call has its own name), so neither
 * an fsync nor a temporary name and a rename: a create and a write, one metadata change on
 * the file system a call instead of two (a rename waits on ext4's journal: 0.01-16 ms each,
 * perf trace at load 7). A failed write removes the file. */
static int write_scratch(const char *path, const char *text, size_t len)
{
    errno = 0;
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    int ok = fd >= 0;
    for (size_t at = 0; ok && at < len;) {
        ssize_t k = write(fd, text + at, len - at);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) ok = 0;
        else at += (size_t)k;
    }
    if (fd >= 0 && close(fd) != 0) ok = 0;
    if (ok) return CM_OK;
    int e = errno;
    if (fd >= 0) unlink(path);
    CM_FAIL(CM_ERR_IO, "cannot write %s: %s", path, e ? strerror(e) : "write failed");
}

/* FNV-1a, 64 bits (Fowler, Noll, Vo): names a batch by its text. */
static unsigned long long fnv1a64(const char *s, size_t n)
{
    unsigned long long h = 14695981039346656037ULL;
    for (size_t i = 0; i < n; i++) { h ^= (unsigned char)s[i]; h *= 1099511628211ULL; }
    return h;
}

/* A piped iteration call's batch (candidates in memory: keep_iterations = accepted). Its
 * commands are the same at every iteration of every step but the first's `accept`, so the
 * worker is given a shared file named by their text, RUN/logs/batch/bHASH.ini, written once a
 * session (no file written a call; the worker's log names the file of each call), and the
 * call's own text (its header names the step and iteration) is kept as the step's record,
 * written to logs/step_N/ with the step's commit if the step accepts this iteration. On
 * entry ini is that record's path; on return the shared file's. */
static int shared_batch(cp_protocol *pr, const char *text, size_t len, char *ini, size_t n)
{
    const char *body = memchr(text, '\n', len);
    body = body ? body + 1 : text;
    size_t bl = len - (size_t)(body - text);
    unsigned long long h = fnv1a64(body, bl);
    free(pr->batch_text);
    pr->batch_text = malloc(len + 1);
    if (!pr->batch_text) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    memcpy(pr->batch_text, text, len);
    pr->batch_text[len] = 0;
    pr->batch_len = len;
    cp_sfmt(pr->batch_ini, sizeof pr->batch_ini, "%s", ini);
    cp_sfmt(ini, n, "%s/logs/batch/b%016llx.ini", pr->run, h);
    for (int i = 0; i < pr->n_batch_known; i++) if (pr->batch_known[i] == h) return CM_OK;
    char dir[CP_PATHN], shared[4 * CP_PATHN + 512];
    cp_sfmt(dir, sizeof dir, "%s/logs/batch", pr->run);
    CM_TRY(cm_mkdir_p(dir));
    int sl = cp_sfmt(shared, sizeof shared, "; FLAC3D.INI - a mechanics call of the coupler; the same commands for every "
                     "call that names this file (the worker's log numbers the calls, logs/step_N/ keeps the accepted "
                     "iteration's)\n%.*s", (int)bl, body);
    CM_TRY(write_scratch(ini, shared, (size_t)sl < sizeof shared ? (size_t)sl : sizeof shared - 1));
    if (pr->n_batch_known < (int)(sizeof pr->batch_known / sizeof pr->batch_known[0]))
        pr->batch_known[pr->n_batch_known++] = h;
    return CM_OK;
}

int cp_protocol_mech(cp_protocol *pr, const cp_mech_call *mc, cp_progress *acc, cp_call_info *ci_out, char *summary,
                     size_t nsum)
{
    char ini[CP_PATHN], log[CP_PATHN], js[CP_PATHN], text[4 * CP_PATHN + 256], ratio[64] = "";
    const char *what = mc->sav_in ? "mech" : "save";
    if (pr->cfg->mech_ratio > 0) cp_sfmt(ratio, sizeof ratio, " ratio=%.6g", pr->cfg->mech_ratio);
    int l = cp_sfmt(text, sizeof text, "; FLAC3D.INI - mechanics call of step %ld, iteration %d (written by the coupler)\n",
                 mc->n, mc->k);
    /* state_files = checkpoints: the accepted model from the worker's memory (`restore -`,
     * after an `accept` of the model its last batch left when that ended the step just
     * accepted); after the worker ended, the SAV when it is a checkpoint's. A call without
     * sav_in (a checkpoint's save, an output step's results) writes from the model of the
     * worker's last batch and accepts nothing. */
    int live = pr->mem && holds(&pr->wm, pr->mech_live), accept = 0;
    if (pr->mem && !mc->sav_in && !live) return lost_state(pr, "the mechanics worker (mechsim serve)", "model", mc->n + 1);
    if (pr->mem && mc->sav_in && pr->mech_accept && live) {
        accept = 1;
        l += cp_sfmt(text + l, sizeof text - (size_t)l, "accept ; the model the last batch left: the accepted step's\n");
    }
    if (!mc->sav_in)
        l += cp_sfmt(text + l, sizeof text - (size_t)l, "; the model of the accepted iteration, kept by mechsim serve\n");
    else if (!pr->mem) l += cp_sfmt(text + l, sizeof text - (size_t)l, "restore %s\n", mc->sav_in);
    else if (accept || holds(&pr->wm, pr->mech_mem)) l += cp_sfmt(text + l, sizeof text - (size_t)l, "restore -\n");
    else if (!mc->sav_on_disk) return lost_state(pr, "the mechanics worker (mechsim serve)", "model", mc->n);
    else {
        l += cp_sfmt(text + l, sizeof text - (size_t)l, "restore %s\naccept\n", mc->sav_in);
        accept = 1;
    }
    /* `-`: the block passed in memory (exchange/xblock.h; mechsim serve's frames) */
    const char *f2m = mc->f2m_blk ? "-" : mc->f2m, *m2f = mc->m2f_out ? "-" : mc->m2f;
    if (f2m) l += cp_sfmt(text + l, sizeof text - (size_t)l, "import %s\nsolve%s\n", f2m, ratio);
    if (m2f) l += cp_sfmt(text + l, sizeof text - (size_t)l, "export %s\n", m2f);
    if (mc->sav_out) l += cp_sfmt(text + l, sizeof text - (size_t)l, "save %s\n", mc->sav_out);
    /* the run's final results call: restore, results, nothing imported or saved */
    const int final = mc->results && mc->sav_in && !mc->f2m && !mc->sav_out;
    /* a step's results: no sidecar (RUN/run.xmf of `exchange xdmf RUN` covers them; ~5M
     * instructions a step to re-read the file for it); the run's final results keep theirs */
    if (mc->results)
        l += cp_sfmt(text + l, sizeof text - (size_t)l, "results %s%s\n", mc->results, final ? "" : " xdmf=no");
    double t0 = cm_wall_s();
    cp_sfmt(ini, sizeof ini, "%s/a%d_i%02d_%s.ini", mc->logdir, mc->attempt, mc->k, what);
    if (mc->f2m_blk) CM_TRY(shared_batch(pr, text, (size_t)l, ini, sizeof ini)); /* an iteration's, piped */
    else CM_TRY(write_scratch(ini, text, (size_t)l));
    acc->w_io += cm_wall_s() - t0;
    cp_sfmt(log, sizeof log, "%s/a%d_i%02d_%s.log", mc->logdir, mc->attempt, mc->k, what);
    cp_sfmt(js, sizeof js, "%s/a%d_i%02d_%s.json", mc->logdir, mc->attempt, mc->k, what);
    if (!sock_summary(pr)) unlink(js); /* see cp_protocol_flow */
    ex_mech_batch b;
    ex_mech_batch_init(&b);
    b.file = ini;
    b.summary = sock_summary(pr) ? "-" : js;
    b.no_sync = 1; /* see cp_protocol_flow */
    /* the stress paths (one value a solve of the run) only in the final results call's
     * summary: in every iteration's they grew with the run (~2M instructions a call at 100 steps) */
    b.brief = !final;
    ex_argv v;
    CM_TRY(ex_mech_batch_argv(&b, pr->mechsim, &v));
    cp_call_info ci;
    memset(&ci, 0, sizeof ci);
    if (mc->sav_in) acc->mech_calls++;
    else pr->saves_deferred++;
    char fwhat[96];
    cp_sfmt(fwhat, sizeof fwhat, "the mech_to_flow frame of step %ld iteration %d", mc->n, mc->k);
    int rc = launch(pr, &v, log, b.summary, "mechsim", &ci, acc, mc->f2m_blk, mc->m2f_out, fwhat, mc->f2m ? 1 : -1);
    if (pr->mem) {
        /* `accept` runs first, whatever the batch's outcome (a bad line stops the run) */
        if (accept && pr->wm.pid > 0) pr->mech_mem = pr->wm.starts;
        if (accept) pr->mech_accept = 0;
        if (!rc) pr->mech_live = pr->wm.starts;
    }
    /* RUN/FLAC3D.INI -> the batch file of the call that saves a step's model (or of the last,
     * final call), and of a failed call: not of every iteration (a link and a rename each) */
    size_t lr = strlen(pr->run);
    if ((rc || mc->sav_out || !mc->f2m) && !strncmp(ini, pr->run, lr) && ini[lr] == '/') {
        t0 = cm_wall_s();
        int lrc = cp_point_link(pr->run, "FLAC3D.INI", ini + lr + 1);
        acc->w_io += cm_wall_s() - t0;
        if (!rc) rc = lrc;
    }
    if (rc) return rc;
    if (!ci.deferred) account_call(acc, &ci, 0); /* else they come with its summary, on the job thread */
    if (ci_out) *ci_out = ci;
    if (summary) cp_sfmt(summary, nsum, "%s", js);
    return CM_OK;
}

/* accepted: the worker's accepted state (`save --accepted`), else the end state its last
 * call kept (it stays kept: the next call's --accept takes it). */
static int save_begin(cp_protocol *pr, long n, int k, long session, int accepted, cp_progress *acc)
{
    char line[CP_PATHN + 32];
    if (pr->mem && !holds(&pr->wf, accepted ? pr->flow_mem : pr->flow_live))
        return lost_state(pr, "the flow worker (flowsim serve)", "flow state", n + 1);
    cp_sfmt(pr->save_path, sizeof pr->save_path, "%s/work/flow_%06ld_%02d_s%ld.h5", pr->run, n, k, session);
    ex_flow_save a = {pr->save_path, 1, accepted};
    ex_argv v;
    CM_TRY(ex_flow_save_argv(&a, &v));
    CM_TRY(ex_argv_line(&v, 0, line, sizeof line));
    double t0 = cm_wall_s();
    int rc = cp_worker_send(&pr->wf, line);
    acc->w_io += cm_wall_s() - t0;
    pr->save_sent = rc == CM_OK;
    return rc;
}

int cp_protocol_flow_save_begin(cp_protocol *pr, long n, int k, long session, cp_progress *acc)
{
    return save_begin(pr, n, k, session, 0, acc);
}

int cp_protocol_save_accepted(cp_protocol *pr, long n, int k, long session, const char *logdir, cp_progress *acc)
{
    if (!pr->mem) CM_FAIL(CM_ERR_INTERNAL, "cp_protocol_save_accepted: the state is not in the workers' memory");
    /* a step accepted and no call since: the workers' last calls kept it (*_accept) */
    CM_TRY(save_begin(pr, n, k, session, !pr->flow_accept, acc));
    char sav[CP_PATHN];
    cp_sfmt(sav, sizeof sav, "%s/work/mech_%06ld_%02d_s%ld.sav", pr->run, n, k, session);
    const cp_mech_call mc = {n, k, 0, logdir, sav, NULL, NULL, sav, NULL, NULL, 0, NULL};
    cp_call_info ci;
    int rc = cp_protocol_mech(pr, &mc, acc, &ci, NULL, 0); /* [accept] restore - / save SAV */
    int rc2 = cp_protocol_flow_save_end(pr, acc);
    return rc ? rc : rc2;
}

int cp_protocol_flow_save_end(cp_protocol *pr, cp_progress *acc)
{
    if (!pr->save_sent) return CM_OK;
    pr->save_sent = 0;
    char reply[1024];
    cp_proc_result res;
    double t0 = cm_wall_s();
    int rc = cp_worker_finish(&pr->wf, pr->cfg->timeout_s, reply, sizeof reply, &res);
    acc->w_io += cm_wall_s() - t0;
    pr->flow_saves++;
    pr->flow_kept = 0;
    if (!rc && (res.timed_out || res.exit_code != 0)) {
        /* killed or over its time: transient, as a call's (the step is retried) */
        pr->transient = res.timed_out || res.exit_code < 0;
        rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_IO, "flowsim serve could not save %s: %s (log %s)",
                             pr->save_path, reply[0] ? reply : "no reply", pr->wf.log);
    }
    return rc;
}

int cp_protocol_flow_save(cp_protocol *pr, long n, int k, long session, cp_progress *acc)
{
    CM_TRY(cp_protocol_flow_save_begin(pr, n, k, session, acc));
    return cp_protocol_flow_save_end(pr, acc);
}

const ex_summary *cp_protocol_summary(const cp_protocol *pr, int which)
{
    return pr && (which == 0 || which == 1) ? pr->sum_doc[which] : NULL;
}

void cp_protocol_take_summaries(cp_protocol *pr, cp_kept_summaries *out)
{
    for (int i = 0; i < 2; i++) {
        out->text[i] = pr->sum_text[i];
        out->len[i] = pr->sum_len[i];
        pr->sum_text[i] = NULL;
    }
    out->text[2] = pr->batch_text;
    out->len[2] = pr->batch_len;
    cp_sfmt(out->ini, sizeof out->ini, "%s", pr->batch_text ? pr->batch_ini : "");
    pr->batch_text = NULL;
}

int cp_kept_summaries_write(cp_kept_summaries *k, const char *flow_json, const char *mech_json)
{
    const char *to[3] = {flow_json, mech_json, k->ini};
    const cm_io cand = {0, NULL}; /* logs: atomic, not durable */
    int rc = CM_OK;
    for (int i = 0; i < 3; i++) {
        if (!rc && k->text[i] && to[i] && to[i][0]) rc = cm_write_file_atomic(to[i], k->text[i], k->len[i], &cand);
        free(k->text[i]);
        k->text[i] = NULL;
    }
    return rc;
}

void cp_kept_summaries_free(cp_kept_summaries *k)
{
    for (int i = 0; i < 3; i++) {
        free(k->text[i]);
        k->text[i] = NULL;
    }
}

int cp_protocol_keep_summaries(cp_protocol *pr, const char *flow_json, const char *mech_json)
{
    cp_kept_summaries k;
    cp_protocol_take_summaries(pr, &k);
    if (!mech_json) k.ini[0] = 0;
    return cp_kept_summaries_write(&k, flow_json, mech_json);
}
