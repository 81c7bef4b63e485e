/* cp_jobs.c - a queue of jobs run in order on one thread (see cp_jobs.h). */
#include "coupler/cp_jobs.h"
#include "coupler/cp_text.h"
#include "common/fsutil.h"
#include "common/status.h"

#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>

typedef struct job {
    int kind;
    int (*fn)(void *ctx, cp_jobs_tally *out);
    void *ctx;
    struct job *next;
} job;

struct cp_jobs {
    pthread_t thr;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int up, quit;
    job *head, *tail; /* queued, not yet taken */
    int running;      /* a job taken and not done */
    long added;       /* the loop's thread: jobs added since the last wait */
    /* under mu: since the last wait */
    double wall[2];
    cp_jobs_tally tally;
    int rc;
    char msg[2048];
};

static void tally_add(cp_jobs_tally *a, const cp_jobs_tally *b)
{
    a->w_flow += b->w_flow;
    a->w_mech += b->w_mech;
    a->w_io += b->w_io;
    a->w_other += b->w_other;
    a->w_spawn += b->w_spawn;
    a->newton += b->newton;
    a->flow_substeps += b->flow_substeps;
    for (int q = 0; q < 5; q++) a->bal[q] = fmax(a->bal[q], b->bal[q]);
}

void cp_jobs_tally_init(cp_jobs_tally *t)
{
    memset(t, 0, sizeof *t);
    for (int q = 0; q < 5; q++) t->bal[q] = -1; /* below any balance (cp_protocol.c: 0 or -1 unsolved) */
}

int cp_jobs_create(cp_jobs **out)
{
    *out = calloc(1, sizeof **out);
    if (!*out) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    cp_jobs_tally_init(&(*out)->tally);
    return CM_OK;
}

/* Run one job (on the thread, or on the caller's when there is none), its outcome recorded
 * under mu once the thread is up. */
static void run_job(cp_jobs *j, int kind, int (*fn)(void *ctx, cp_jobs_tally *out), void *ctx)
{
    cp_jobs_tally t;
    cp_jobs_tally_init(&t);
    double t0 = cm_wall_s();
    cm_error_clear();
    int rc = fn(ctx, &t);
    double w = cm_wall_s() - t0;
    if (j->up) pthread_mutex_lock(&j->mu);
    j->wall[kind ? 1 : 0] += w;
    tally_add(&j->tally, &t);
    if (rc && !j->rc) {
        j->rc = rc;
        cp_sfmt(j->msg, sizeof j->msg, "%s", cm_error_msg());
    }
    if (j->up) pthread_mutex_unlock(&j->mu);
}

static void *thread_main(void *vp)
{
    cp_jobs *j = vp;
    pthread_mutex_lock(&j->mu);
    for (;;) {
        while (!j->quit && !j->head) pthread_cond_wait(&j->cv, &j->mu);
        job *jb = j->head;
        if (!jb) break; /* quit, nothing left */
        j->head = jb->next;
        if (!j->head) j->tail = NULL;
        j->running = 1;
        pthread_mutex_unlock(&j->mu);
        run_job(j, jb->kind, jb->fn, jb->ctx);
        free(jb);
        pthread_mutex_lock(&j->mu);
        j->running = 0;
        pthread_cond_broadcast(&j->cv);
    }
    pthread_mutex_unlock(&j->mu);
    return NULL;
}

static int start(cp_jobs *j)
{
    if (j->up) return 1;
    if (pthread_mutex_init(&j->mu, NULL)) return 0;
    if (pthread_cond_init(&j->cv, NULL)) { pthread_mutex_destroy(&j->mu); return 0; }
    sigset_t all, old;
    sigfillset(&all);
    int ok = pthread_sigmask(SIG_BLOCK, &all, &old) == 0;
    if (ok) {
        j->up = 1; /* before the thread runs: run_job locks */
        ok = pthread_create(&j->thr, NULL, thread_main, j) == 0;
        pthread_sigmask(SIG_SETMASK, &old, NULL);
    }
    if (!ok) {
        j->up = 0;
        pthread_cond_destroy(&j->cv);
        pthread_mutex_destroy(&j->mu);
    }
    return ok;
}

int cp_jobs_add(cp_jobs *j, int kind, int (*fn)(void *ctx, cp_jobs_tally *out), void *ctx)
{
    j->added++;
    job *jb = malloc(sizeof *jb);
    if (jb && start(j)) {
        *jb = (job){kind, fn, ctx, NULL};
        pthread_mutex_lock(&j->mu);
        if (j->tail) j->tail->next = jb;
        else j->head = jb;
        j->tail = jb;
        pthread_cond_broadcast(&j->cv);
        pthread_mutex_unlock(&j->mu);
        return 0;
    }
    /* no queue to be had: the job now, on this thread, after those queued before it (the
     * order is the contract); its ctx is still the job's to free */
    if (j->up) {
        pthread_mutex_lock(&j->mu);
        while (j->head || j->running) pthread_cond_wait(&j->cv, &j->mu);
        pthread_mutex_unlock(&j->mu);
    }
    free(jb);
    run_job(j, kind, fn, ctx);
    return 1;
}

int cp_jobs_pending(const cp_jobs *j) { return j && j->added > 0; }

int cp_jobs_wait(cp_jobs *j, double *waited, double wall[2], cp_jobs_tally *tally, char *msg, size_t n)
{
    *waited = 0;
    wall[0] = wall[1] = 0;
    if (msg && n) msg[0] = 0;
    if (!j) return CM_OK;
    if (j->up) {
        pthread_mutex_lock(&j->mu);
        double t0 = cm_wall_s();
        while (j->head || j->running) pthread_cond_wait(&j->cv, &j->mu);
        *waited = cm_wall_s() - t0;
    }
    wall[0] = j->wall[0];
    wall[1] = j->wall[1];
    j->wall[0] = j->wall[1] = 0;
    if (tally) *tally = j->tally;
    cp_jobs_tally_init(&j->tally);
    int rc = j->rc;
    if (rc && msg && n) cp_sfmt(msg, n, "%s", j->msg);
    j->rc = CM_OK;
    j->added = 0;
    if (j->up) pthread_mutex_unlock(&j->mu);
    return rc;
}

void cp_jobs_free(cp_jobs *j)
{
    if (!j) return;
    if (j->up) { /* what is queued runs, then the thread ends */
        pthread_mutex_lock(&j->mu);
        j->quit = 1;
        pthread_cond_broadcast(&j->cv);
        pthread_mutex_unlock(&j->mu);
        pthread_join(j->thr, NULL);
        pthread_cond_destroy(&j->cv);
        pthread_mutex_destroy(&j->mu);
    }
    free(j);
}
