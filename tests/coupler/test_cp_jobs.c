/* test_cp_jobs.c - the coupler's job queue (coupler/cp_jobs.h), no processes: jobs run in the
 * order queued, each once, on one thread; a wait sees every job queued before it done, the
 * first failure since the last wait with its message (the later jobs still run), the tally
 * the jobs added, and their wall time by kind; the queue can be used again after a wait, and
 * freeing it runs what is queued. */
#include "tests/testlib.h"
#include "coupler/cp_jobs.h"
#include "common/status.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    int *log, *n; /* the order the jobs ran in (written by the job thread only) */
    int id;
} rec_job;

static int rec_run(void *vc, cp_jobs_tally *t)
{
    rec_job *r = vc;
    r->log[(*r->n)++] = r->id;
    t->w_flow += 1.0;
    t->newton += 2;
    t->bal[0] = fmax(t->bal[0], 1e-3 * r->id);
    int fail = r->id == 50 || r->id == 70;
    int id = r->id;
    free(r);
    if (fail) return cm_error_set_at(__FILE__, __LINE__, CM_ERR_FORMAT, "job %d failed", id);
    return CM_OK;
}

static void queue(cp_jobs *j, int from, int to, int *log, int *n)
{
    for (int i = from; i < to; i++) {
        rec_job *r = malloc(sizeof *r);
        CHECK(r != NULL);
        if (!r) return;
        *r = (rec_job){log, n, i};
        cp_jobs_add(j, i % 2, rec_run, r);
    }
}

TEST(cp_jobs_run_in_order_and_report_the_first_failure)
{
    cp_jobs *j = NULL;
    CHECK_INT(cp_jobs_create(&j), CM_OK);
    if (!j) return;
    static int log[300];
    int n = 0;
    CHECK(!cp_jobs_pending(j));
    queue(j, 0, 100, log, &n);
    CHECK(cp_jobs_pending(j));
    double waited = -1, wall[2] = {-1, -1};
    cp_jobs_tally t;
    memset(&t, 0, sizeof t);
    for (int q = 0; q < 5; q++) t.bal[q] = -1;
    char msg[256];
    int rc = cp_jobs_wait(j, &waited, wall, &t, msg, sizeof msg);
    CHECK_INT(rc, CM_ERR_FORMAT);
    CHECK_MSG(strstr(msg, "job 50 failed") != NULL, "%s", msg); /* the first, not job 70 */
    CHECK_INT(n, 100);
    for (int i = 0; i < 100; i++) CHECK_INT(log[i], i);
    CHECK_ABS(t.w_flow, 100.0, 0);
    CHECK_INT(t.newton, 200);
    CHECK_ABS(t.bal[0], 0.099, 1e-15);
    CHECK_ABS(t.bal[1], -1.0, 0); /* untouched: stays below any balance */
    CHECK(waited >= 0 && wall[0] >= 0 && wall[1] >= 0);
    CHECK(!cp_jobs_pending(j));
    /* again: the failure was forgotten, the tally starts afresh */
    queue(j, 100, 150, log, &n);
    memset(&t, 0, sizeof t);
    CHECK_INT(cp_jobs_wait(j, &waited, wall, &t, msg, sizeof msg), CM_OK);
    CHECK_INT(n, 150);
    for (int i = 100; i < 150; i++) CHECK_INT(log[i], i);
    CHECK_ABS(t.w_flow, 50.0, 0);
    /* freed with jobs queued: they run first */
    queue(j, 150, 200, log, &n);
    cp_jobs_free(j);
    CHECK_INT(n, 200);
    for (int i = 150; i < 200; i++) CHECK_INT(log[i], i);
}
