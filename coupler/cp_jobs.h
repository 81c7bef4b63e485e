/*
 * cp_jobs.h - a queue of jobs run in order on one thread of their own: the coupler's work
 * that the loop need not wait for (an accepted step's commit, the summaries of the calls
 * parsed and checked: coupler/cp_protocol.c, docs/architecture.md 8).
 *
 * Contract: cp_jobs_add queues fn(ctx, out) to run after the jobs before it; the thread is
 * made at the first job (every signal blocked in it, so that the loop's thread takes them as
 * before); when it cannot be made, the job runs at once on the caller's thread (and
 * cp_jobs_add returns 1). A job owns ctx (frees it) and may add to *out, the queue's tally of
 * the calls' figures, which the caller takes at cp_jobs_wait. cp_jobs_wait returns when every
 * job queued so far has run: the time it waited, the jobs' own wall time since the last wait
 * by kind (0, 1: the caller's meaning), the tally since the last wait (*tally set), and the first failure
 * since the last wait (status returned, its message copied; CM_OK when none). The status
 * and message of a job are its thread's (common/status.h keeps one a thread).
 * cp_jobs_free runs what is queued, then ends the thread. No state outside the struct.
 */
#ifndef CP_JOBS_H
#define CP_JOBS_H

#include <stddef.h>

typedef struct cp_jobs cp_jobs;

/* What the jobs add up for the caller (the wall-time split of coupler/cp_rundir.h's
 * cp_progress and the calls' counts): see coupler/cp_protocol.c. */
typedef struct {
    double w_flow, w_mech, w_io, w_other, w_spawn;
    long newton, flow_substeps;
    double bal[5];
} cp_jobs_tally;

/* A tally of nothing yet: zero figures, the balances below any (-1). */
void cp_jobs_tally_init(cp_jobs_tally *t);

int cp_jobs_create(cp_jobs **out);
void cp_jobs_free(cp_jobs *j);
/* kind: 0 or 1, the bucket of the job's wall time in cp_jobs_wait. */
int cp_jobs_add(cp_jobs *j, int kind, int (*fn)(void *ctx, cp_jobs_tally *out), void *ctx);
/* Whether a job is queued or running (the loop's thread's view). */
int cp_jobs_pending(const cp_jobs *j);
int cp_jobs_wait(cp_jobs *j, double *waited, double wall[2], cp_jobs_tally *tally, char *msg, size_t n);

#endif
