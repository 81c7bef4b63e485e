/*
 * cp_run.c - the coupled run (see cp_run.h): preparation, the loop over coupling steps with
 * its retries, the acceptance of a step and the end of a session. The jobs it orchestrates
 * have their own modules: the run folder (cp_rundir.h), the child protocol (cp_protocol.h),
 * the exchange files (cp_xfile.h), an accepted step's results and production
 * (cp_production.h), summary.json (cp_summary.h); the scheme's numerics are its own too.
 * No physics is linked: the coupler launches flowsim and mechsim, reads their summaries and
 * exchange files, and decides.
 */
#include "coupler/cp_text.h"
#include "coupler/cp_run.h"
#include "coupler/cp_config.h"
#include "coupler/cp_iterfiles.h"
#include "coupler/cp_production.h"
#include "coupler/cp_protocol.h"
#include "coupler/cp_rundir.h"
#include "coupler/cp_scheme.h"
#include "coupler/cp_summary.h"
#include "coupler/cp_xfile.h"
#include "common/fsutil.h"
#include "common/scene.h"
#include "common/status.h"
#include "common/version.h"
#include "exchange/fields.h"
#include "exchange/reader.h"
#include "exchange/runpath.h"
#include "exchange/series.h"
#include "exchange/writer.h"
#include "exchange/xblock.h"
#include "exchange/xdmf.h"

#include <stdarg.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define PATHN CP_PATHN

/* An exchange file read and validated through one open (cp_xfile.h). */
typedef cp_xfile xfile;

typedef struct {
    cp_config cfg;
    char run[PATHN], scene[PATHN];
    cp_rundir *rd;           /* the run folder: lock, progress.json, history.csv */
    cp_protocol *pr;         /* flowsim and mechsim: command lines, launches, summaries */
    cp_progress pg;          /* the record in progress (cp_rundir_committed(): as last written) */
    int transient;           /* the last failure: a child killed by a signal or over its time limit */
    int quiet;
    double t_session0, w_total_at_start;
    int n;                                      /* cells */
    double *f_p, *f_pa, *f_pg, *f_t, *f_sa, *f_sg, *f_sh, *f_si;   /* last flow_to_mech */
    double *m_phi, *m_cfs, *x_in;               /* last mech_to_flow, porosity fed to flow */
    double *mp_in, *mp_out;                     /* pore pressure echoed by the m2f fed to flow / the last one */
    double *p_prev, *phi_out_prev;              /* previous iteration */
    cp_accel *acc;                              /* the relaxation (NULL: none; coupler/cp_accel.h) */
    /* predictor = linear (cp_scheme_predict): the first input of the step in progress as
     * accepted (porosity, echoed pressure, its time) and the same of the step before */
    double *st_phi, *st_p, *pr_phi, *pr_p;
    double st_t, pr_t;
    int pr_have;
    cp_xfile xf_pred;                           /* the accepted mech_to_flow the prediction copies */
    double *ts_p1, *ts_p2;                      /* time-step divergence: p of the last 2 steps */
    int ts_have, ts_growth, ts_have_any;
    char msg_extra[1024];
    double tau_step, tau_step_cfs; /* the step in progress: tau from its start state, b^2/K_dr there */
    int tau_step_cell;
    xfile xf_f2m, xf_m2f;                       /* the last flow_to_mech and mech_to_flow validated */
    int flow_converged;  /* the last flow call met its tolerances (granularity = newton: may be 0) */
    long disk_step;      /* the accepted step whose flow state and SAV are on disk (state_files = checkpoints:
                            the last checkpoint's; cp_protocol_in_memory) */
    int rollback;        /* the session failed because a worker lost the accepted state (cp_protocol_lost) */
    int mres_step;       /* the step in progress writes its mechanics results (mech_results) */
    double rate;         /* the last ratio of two successive coupling residuals (NAN: none yet) */
    /* the exchange in memory (piped(): exchange/xblock.h): the last flow_to_mech and
     * mech_to_flow blocks, the relaxed copy, the accepted step's mech_to_flow (NULL: read
     * from its file first) and the block the next flow call takes (one of those) */
    ex_xblock *b_f2m, *b_m2f, *b_rel, *b_acc;
    /* the accepted steps' two exchange files kept open in memory from one commit to the next
     * (exchange/writer.h ex_writer_open_kept; used by the commit only) */
    ex_writer_keep *keep_f2m, *keep_m2f;
    const ex_xblock *b_in;
    /* the accepted step's commit, run on the protocol's job thread while the loop goes on
     * with the next step's calls (accept_step, commit_rest; cp_protocol_overlap_set): the job
     * owns pend until the flush (commit_flush), and the loop leaves rd alone until then */
    struct {
        int on, ckpt, blocks;
        int commit;              /* progress.json is written (0: state_files = checkpoints between them) */
        int hashed;              /* sf holds the hashes the commit recorded (for pg at the flush) */
        long n;
        int k;
        cp_step_files sf;
        cp_progress before, rec; /* the record before the step, and the step's */
        ex_xblock *f2m;          /* its flow_to_mech block (owned) */
        cp_kept_summaries sums;  /* the accepted iteration's summaries from the channel (owned) */
        char fs_json[PATHN], ms_json[PATHN]; /* ... and where they go */
        const ex_xblock *m2f;    /* its mech_to_flow block (b_acc: freed only after the flush) */
    } pend;
} cp_ctx;

/* Candidates pass over the workers' sockets instead of files: persistent workers and
 * keep_iterations = accepted (the accepted iteration's files are written at acceptance). */
static int piped(const cp_ctx *x) { return cp_protocol_pipe(x->pr) && !x->cfg.keep_iter_all; }

static int xf_read(cp_ctx *x, const char *path, xfile *f);
static const double *xf_get(const xfile *f, const char *name) { return cp_xfile_get(f, name); }


/* ---------------------------------------------------------------- small helpers */

static void rel(const cp_ctx *x, const char *r, char *out, size_t n) { cp_rundir_rel(x->rd, r, out, n); }

static void rm_tree(const char *path) { cp_rm_tree(path); }

static void say(const cp_ctx *x, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void say(const cp_ctx *x, const char *fmt, ...)
{
    if (x->quiet) return;
    va_list ap;
    va_start(ap, fmt);
    fputs("coupler: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

/* ---------------------------------------------------------------- progress.json */

/* The commit: progress.json with the session's wall time so far; checkpoint: durable, with
 * the files it names (coupler/cp_rundir.h). */
static int progress_write_ckpt(cp_ctx *x, int checkpoint)
{
    x->pg.w_total = x->w_total_at_start + (cm_wall_s() - x->t_session0);
    return cp_rundir_commit(x->rd, &x->pg, checkpoint);
}
static int progress_write(cp_ctx *x) { return progress_write_ckpt(x, 1); }

/* Resume: what progress.json says must be self-consistent and name files that are there,
 * with the content they had when their step was accepted (cp_rundir.h), and its exchange
 * files must pass the check of every file the coupler reads. */
static int resume_validate(cp_ctx *x)
{
    char m2f[PATHN], f2m[PATHN];
    CM_TRY(cp_rundir_resume_check(x->rd, &x->pg, &x->cfg, m2f, f2m, sizeof m2f));
    int rc = cp_xfile_read(&x->xf_m2f, m2f, &x->pg.w_io);
    if (!rc && f2m[0]) rc = cp_xfile_read(&x->xf_f2m, f2m, &x->pg.w_io);
    if (rc) { cm_error_prefix("cannot resume %s", x->run); return CM_ERR_INPUT; }
    return CM_OK;
}

/* ---------------------------------------------------------------- exchange data */

/* Fields of one exchange file through one open (cp_xfile_fields). */
static int read_fields(const char *path, int nf, const char *const *names, double *const *out, const int *opt, int n)
{
    return cp_xfile_fields(path, NULL, nf, names, out, opt, n);
}

static int xf_read(cp_ctx *x, const char *path, xfile *f) { return cp_xfile_read(f, path, &x->pg.w_io); }

/* read_fields() from a file already read (xf), or from the file when xf is NULL. */
static int get_fields(const char *path, const xfile *xf, int nf, const char *const *names, double *const *out,
                      const int *opt, int n)
{
    return cp_xfile_fields(path, xf, nf, names, out, opt, n);
}

static int load_flow(cp_ctx *x, const char *f2m, const xfile *xf)
{
    int n = x->n;
    static const char *const names[8] = {"pore_pressure_effective", "pressure_aqueous", "pressure_gas", "temperature",
                                         "sat_aqueous", "sat_gas", "sat_hydrate", "sat_ice"};
    static const int opt[8] = {0, 0, 0, 1, 0, 0, 1, 1};
    double *const out[8] = {x->f_p, x->f_pa, x->f_pg, x->f_t, x->f_sa, x->f_sg, x->f_sh, x->f_si};
    CM_TRY(get_fields(f2m, xf, 8, names, out, opt, n));
    for (int c = 0; c < n; c++)
        if (!isfinite(x->f_p[c])) CM_FAIL(CM_ERR_NUMERIC, "%s: non-finite pore pressure in cell %d", f2m, c);
    return CM_OK;
}

/* What the coupler keeps of a mech_to_flow file: porosity, b^2/K_dr and (pp, may be NULL)
 * the pore pressure mechanics was solved for. */
static int load_mech(cp_ctx *x, const char *m2f, const xfile *xf, double *pp)
{
    static const char *const names[3] = {"porosity", "pore_compressibility_mech", "pore_pressure_effective"};
    double *const out[3] = {x->m_phi, x->m_cfs, pp};
    return get_fields(m2f, xf, pp ? 3 : 2, names, out, NULL, x->n);
}

/* The coupling strength of the step about to run, from the state at its start (the last
 * accepted flow_to_mech and mech_to_flow): a lagged split is unstable at tau > 1 from the
 * first step on, whereas the end of a long step may already hold gas (a softer fluid, a
 * smaller M) and hide it. */
static void tau_step_start(cp_ctx *x)
{
    x->tau_step = cp_scheme_tau(x->n, x->m_phi, x->m_cfs, x->f_p, x->f_pg, x->f_sa, x->f_sg, &x->tau_step_cell);
    x->tau_step_cfs = x->m_cfs[x->tau_step_cell];
}

static void divergence_message(cp_ctx *x, const char *what)
{
    cp_scheme_divergence_text(x->msg_extra, sizeof x->msg_extra, what, x->tau_step, x->tau_step_cell,
                              x->tau_step_cfs, x->cfg.scheme);
}

/* Relaxed copy of the mech_to_flow file m2f (read into xf) with porosity = xr; blk (not
 * NULL): as a block in memory (piped()), no file. */
static int write_relaxed(const char *m2f, const xfile *xf, const char *out, const double *xr, int n, int iter,
                         ex_xblock **blk)
{
    const double *phi = xf_get(xf, "porosity");
    if (!phi || xf->n_other) CM_FAIL(CM_ERR_FORMAT, "%s: no porosity, or cell fields the relaxed copy cannot carry", m2f);
    ex_header h = xf->h;
    cp_sfmt(h.producer, sizeof h.producer, "coupler %s (Aitken-relaxed porosity)", HBSIM_VERSION);
    h.iteration = iter;
    double *v = malloc(sizeof(double) * (size_t)n);
    ex_xblock *b = NULL;
    const cm_io cand = {0, NULL}; /* per iteration: atomic, not durable (common/fsutil.h) */
    int rc = v ? ex_xblock_create(&h, &b) : cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory");
    for (int i = 0; i < xf->nf && !rc; i++) {
        cp_scheme_relaxed_field(xf->names[i], n, xf->v[i], phi, xr, v);
        rc = ex_xblock_put(b, xf->names[i], v, n);
    }
    if (!rc && !blk) rc = ex_xblock_write_file(b, out, &cand);
    if (!rc && blk) { *blk = b; b = NULL; }
    ex_xblock_free(b);
    free(v);
    return rc;
}

/* ---------------------------------------------------------------- child calls */

typedef cp_call_info call_info;

/* A block a worker passed, validated as its file would be (cp_xfile.h): in memory, so its
 * time is summary.json's wall_s.other, not io. */
static int xf_from_block(cp_ctx *x, cp_xfile *f, const ex_xblock *b)
{
    double t0 = cm_wall_s();
    int rc = cp_xfile_from_block(f, b);
    x->pg.w_other += cm_wall_s() - t0;
    return rc;
}

/* One flowsim step call (cp_protocol_flow), then its flow_to_mech validated. iterate:
 * granularity = newton, the previous iteration's flow state (an unfinished Newton iterate,
 * or this step's converged end): one Newton iteration on from it. */
static int flow_call(cp_ctx *x, long n, int k, const char *logdir, int attempt, double t_to, double dt,
                     const char *state_in, const char *m2f_in, const char *state_out, const char *f2m,
                     const char *iterate, int write_now)
{
    const int pipe = piped(x);
    ex_xblock *got = NULL;
    const cp_flow_call fc = {n, k, attempt, logdir, t_to, dt, state_in, m2f_in, state_out, f2m, iterate, write_now,
                             x->pg.step == x->disk_step, pipe ? x->b_in : NULL, pipe ? &got : NULL};
    int rc = cp_protocol_flow(x->pr, &fc, &x->pg);
    x->transient = cp_protocol_transient(x->pr);
    if (rc) return rc;
    x->flow_converged = cp_protocol_flow_converged(x->pr);
    if (!pipe) return xf_read(x, f2m, &x->xf_f2m);
    ex_xblock_free(x->b_f2m);
    x->b_f2m = got;
    return xf_from_block(x, &x->xf_f2m, got);
}

/* One mechanics call (cp_protocol_mech), then its mech_to_flow (if any) validated; a call
 * with sav_in leaves the path of its summary (where the histories are) in msg_extra. */
static int mech_call(cp_ctx *x, long n, int k, const char *logdir, int attempt, const char *sav_in,
                     const char *f2m, const char *m2f, const char *sav_out, const char *results,
                     call_info *ci)
{
    /* a saved (candidate) state also leaves its mechanics fields beside the iteration's
     * exchange files, so the run's XDMF series has them (exchange/xdmf.h) */
    char mres[PATHN];
    if ((sav_out || (!sav_in && !f2m)) && !results && x->mres_step &&
        cp_iter_path(x->run, n, k, x->cfg.keep_iter_all, EX_RUN_MECH_RESULTS, mres, sizeof mres) == CM_OK)
        results = mres;
    const int pipe = piped(x) && f2m && m2f;
    ex_xblock *got = NULL;
    const cp_mech_call mc = {n, k, attempt, logdir, sav_in, f2m, m2f, sav_out, results,
                             pipe ? x->b_f2m : NULL, x->pg.step == x->disk_step, pipe ? &got : NULL};
    char js[PATHN];
    int rc = cp_protocol_mech(x->pr, &mc, &x->pg, ci, js, sizeof js);
    x->transient = cp_protocol_transient(x->pr);
    if (rc) return rc;
    if (sav_in) cp_sfmt(x->msg_extra, sizeof x->msg_extra, "%s", js);
    if (!pipe) return m2f ? xf_read(x, m2f, &x->xf_m2f) : CM_OK;
    ex_xblock_free(x->b_m2f);
    x->b_m2f = got;
    return xf_from_block(x, &x->xf_m2f, got);
}

/* ---------------------------------------------------------------- one step */

/* mech_results = outputs: a step from t0 to t_to writes its mechanics results when it
 * reaches an [output] time not reached before it (within 1e-9 relative, the loop's own
 * end-of-run tolerance) or ends the run; every_step: always. */
static int results_step(const cp_config *c, double t0, double t_to)
{
    if (c->mech_results_every || t_to >= c->t_end_s * (1 - 1e-9)) return 1;
    double eps = 1e-9 * fmax(fabs(t_to), 1.0);
    for (int i = 0; i < c->n_out; i++)
        if (c->out_times[i] > t0 + eps && c->out_times[i] <= t_to + eps) return 1;
    return 0;
}

typedef struct {
    int k_acc;                 /* accepted iteration */
    int diverged;              /* stop, do not retry */
    double r_phi, r_p;
    char ms_json[PATHN];
    char fs_json[PATHN];       /* the accepted iteration's flowsim summary */
    cp_kept_summaries sums;    /* their texts from the channel, for the commit to write (piped) */
    int saved;                 /* the accepted iteration wrote its SAV itself (no deferred save) */
    int ckpt;                  /* the step's flow state and SAV are written (promoted to state/ and mech/):
                                  every step, or (cp_protocol_in_memory) a checkpoint's only */
} step_out;

/* Persistent workers keep an iteration's flow state and model and write them once the step
 * is accepted: two more round trips a step. When the residuals so far say this iteration
 * will be the last (the last residual times its rate of decrease below half the tolerance,
 * cp_scheme.h's units), its files are written by the calls themselves; a wrong guess costs
 * one state and one SAV written for nothing (they are candidates, overwritten or removed). */
static int predict_last(const cp_iter_state *is, int k, double rate_before)
{
    /* rate: of this step's last two residuals, else the last one measured (earlier steps;
     * iteration 0's residual is infinite, so a step's first rate comes at iteration 2) */
    double r0 = is->r_hist[0], r1 = is->r_hist[1];
    double rate = isfinite(r1) && r1 > 0 ? r0 / r1 : rate_before;
    if (k < 2 || !isfinite(r0) || !(rate > 0) || rate >= 1) return 0;
    return r0 * rate <= 0.5;
}

/* Persistent mechsim keeps the model of the last call: the SAV is written by a separate
 * call once the step's iteration is accepted (the same file, the same bytes' content as a
 * batch's `save` writes, since nothing runs on the model in between). */
static int deferring(const cp_ctx *x) { return cp_protocol_deferring(x->pr); }

/* predictor = linear: the step's first input (x_in, the accepted mech_to_flow) kept, and,
 * when the step before is known, replaced by its linear extrapolation in time
 * (cp_scheme_predict; docs/mech-coupling.md 4.5), passed to flow as the relaxed copy is
 * (write_relaxed: the accepted file with that porosity; m2f_in then names the copy). */
static int predict_first(cp_ctx *x, long n, double dt, char *m2f_in, size_t m2f_size)
{
    int nc = x->n;
    double tw = cm_wall_s();
    cp_xfile_free(&x->xf_pred);
    int rc = piped(x) ? cp_xfile_from_block(&x->xf_pred, x->b_acc) : cp_xfile_read(&x->xf_pred, m2f_in, NULL);
    x->pg.w_io += cm_wall_s() - tw;
    CM_TRY(rc);
    /* the times are the files' own (their header's end of step), so that a resumed run,
     * which reads the step before's file (predict_resume), predicts as the uninterrupted one */
    memcpy(x->st_phi, x->x_in, sizeof(double) * (size_t)nc);
    memcpy(x->st_p, x->mp_in, sizeof(double) * (size_t)nc);
    x->st_t = x->xf_pred.h.time_s;
    double dt_last = x->st_t - x->pr_t;
    if (!x->pr_have || !(dt_last > 0)) return CM_OK;
    double *xr = malloc(sizeof(double) * (size_t)nc);
    if (!xr) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    /* c of the accepted file itself (after a failed attempt m_cfs holds that attempt's) */
    const double *cfs = x->cfg.scheme == CP_JACOBIAN ? cp_xfile_get(&x->xf_pred, "pore_compressibility_mech") : NULL;
    cp_scheme_predict(nc, x->st_phi, x->st_p, x->pr_phi, x->pr_p, cfs, dt / dt_last, xr);
    char rx[PATHN];
    tw = cm_wall_s();
    rc = cp_iter_path(x->run, n, 0, x->cfg.keep_iter_all, "mech_to_flow_predicted", rx, sizeof rx);
    if (!rc) {
        ex_xblock_free(x->b_rel);
        x->b_rel = NULL;
        rc = write_relaxed(m2f_in, &x->xf_pred, piped(x) ? NULL : rx, xr, nc, 0, piped(x) ? &x->b_rel : NULL);
    }
    x->pg.w_io += cm_wall_s() - tw;
    if (!rc) {
        if (piped(x)) x->b_in = x->b_rel;
        memcpy(x->x_in, xr, sizeof(double) * (size_t)nc);
        cp_sfmt(m2f_in, m2f_size, "%s", rx);
    }
    free(xr);
    return rc;
}

/* A resumed run with predictor = linear: the first input of its last accepted step (the
 * accepted mech_to_flow of the step before it, the highest iteration of that step's
 * exchange folder: a step's iterations end at the accepted one) as predict_first() kept it
 * in the uninterrupted run. Without that file (step 1, or removed) the first step predicts
 * nothing, as after step 1 of a new run. */
static int predict_resume(cp_ctx *x)
{
    long m = x->pg.step - 1;
    if (!x->cfg.predictor_linear || m < 0) return CM_OK;
    char path[PATHN] = "";
    for (int k = x->cfg.max_iter; k >= 0 && !path[0]; k--) {
        char q[PATHN];
        if (ex_run_exchange_path(x->run, m, k, "mech_to_flow", q, sizeof q) == CM_OK && cm_path_exists(q))
            cp_sfmt(path, sizeof path, "%s", q);
    }
    if (!path[0]) return CM_OK;
    cp_xfile f;
    memset(&f, 0, sizeof f);
    CM_TRY(cp_xfile_read(&f, path, &x->pg.w_io));
    const double *phi = cp_xfile_get(&f, "porosity"), *pp = cp_xfile_get(&f, "pore_pressure_effective");
    int rc = phi && pp ? CM_OK : cm_error_set_at(__FILE__, __LINE__, CM_ERR_FORMAT, "%s: no porosity or "
                                                 "pore_pressure_effective", path);
    if (!rc) {
        memcpy(x->pr_phi, phi, sizeof(double) * (size_t)x->n);
        memcpy(x->pr_p, pp, sizeof(double) * (size_t)x->n);
        x->pr_t = f.h.time_s;
        x->pr_have = 1;
    }
    cp_xfile_free(&f);
    return rc;
}

static int step_iterate(cp_ctx *x, long n, double t0, double dt, int attempt, step_out *so)
{
    const cp_config *c = &x->cfg;
    int nc = x->n;
    memset(so, 0, sizeof *so);
    so->k_acc = -1;
    char logdir[PATHN], exstep[PATHN], state_in[PATHN], sav_in[PATHN], m2f_in[PATHN];
    cp_sfmt(logdir, sizeof logdir, "%s/logs/step_%06ld", x->run, n);
    CM_TRY(cm_mkdir_p(logdir));
    CM_TRY(ex_run_iter_dir(x->run, n, 0, exstep, sizeof exstep));
    char *sl = strrchr(exstep, '/');
    if (sl) *sl = 0;
    rm_tree(exstep); /* an unaccepted earlier attempt */
    rel(x, x->pg.flow_state, state_in, sizeof state_in);
    rel(x, x->pg.mech_sav, sav_in, sizeof sav_in);
    rel(x, x->pg.m2f, m2f_in, sizeof m2f_in);
    double t_to = t0 + dt;
    x->mres_step = results_step(c, t0, t_to);
    int kmax = c->scheme == CP_TIME_STEP ? 1 : c->max_iter;
    cp_iter_state is;
    cp_iter_begin(&is);
    if (x->acc) cp_accel_begin_step(x->acc, x->pg.omega_prev);
    char fst_prev[PATHN] = "";
    /* granularity = newton: flow's Newton and the coupling converge together, so a step is
     * done only when the flow call converged too, and growth is judged only from then on */
    const int ng = c->newton_granular;
    for (int k = 0; k < kmax; k++) {
        char f2m[PATHN], m2f[PATHN], fst[PATHN], msav[PATHN];
        CM_TRY(cp_iter_path(x->run, n, k, c->keep_iter_all, "flow_to_mech", f2m, sizeof f2m));
        CM_TRY(cp_iter_path(x->run, n, k, c->keep_iter_all, "mech_to_flow", m2f, sizeof m2f));
        cp_sfmt(fst, sizeof fst, "%s/work/flow_%06ld_%02d_s%ld.h5", x->run, n, k, x->pg.sessions);
        cp_sfmt(msav, sizeof msav, "%s/work/mech_%06ld_%02d_s%ld.sav", x->run, n, k, x->pg.sessions);
        /* the porosity this iteration feeds to flow (and the pressure its file echoes); later
         * iterations were given what the coupler has in memory (the last mech_to_flow, or
         * its relaxed copy) */
        if (k == 0 && piped(x)) {
            /* the accepted mech_to_flow, kept since its step (read once a session) */
            if (!x->b_acc) CM_TRY(ex_xblock_read_file(m2f_in, &x->b_acc));
            const double *phi = ex_xblock_get(x->b_acc, "porosity"), *pp = ex_xblock_get(x->b_acc, "pore_pressure_effective");
            if (!phi || !pp) CM_FAIL(CM_ERR_FORMAT, "%s: no porosity or pore_pressure_effective", m2f_in);
            memcpy(x->x_in, phi, sizeof(double) * (size_t)nc);
            memcpy(x->mp_in, pp, sizeof(double) * (size_t)nc);
            x->b_in = x->b_acc;
        } else if (k == 0) {
            static const char *const names[2] = {"porosity", "pore_pressure_effective"};
            double *const out[2] = {x->x_in, x->mp_in};
            CM_TRY(read_fields(m2f_in, 2, names, out, NULL, nc));
        }
        if (k == 0 && c->predictor_linear) CM_TRY(predict_first(x, n, dt, m2f_in, sizeof m2f_in));
        /* (with the state in the workers' memory the saves are a checkpoint's: not guessed) */
        int last = deferring(x) && !ng && c->scheme != CP_TIME_STEP && !cp_protocol_in_memory(x->pr) &&
                   predict_last(&is, k, x->rate);
        int rc = flow_call(x, n, k, logdir, attempt, t_to, dt, state_in, m2f_in, fst, f2m, k > 0 ? fst_prev : NULL,
                           last);
        cp_sfmt(so->fs_json, sizeof so->fs_json, "%s/a%d_i%02d_flow.json", logdir, attempt, k); /* flow_call's */
        cp_sfmt(fst_prev, sizeof fst_prev, "%s", fst);
        if (!rc) rc = load_flow(x, f2m, &x->xf_f2m);
        call_info ci;
        if (!rc) rc = mech_call(x, n, k, logdir, attempt, sav_in, f2m, m2f, deferring(x) && !last ? NULL : msav, NULL, &ci);
        so->saved = last;
        if (rc && (rc == CM_NOT_CONVERGED || rc == CM_OUT_OF_RANGE || x->transient)) {
            /* a child that fails while the residual grows: the split, not the step length
             * (not for bad input or an I/O failure: those are reported as they are) */
            int growing = c->scheme == CP_TIME_STEP ? x->ts_growth >= 1 : cp_iter_growing(&is, k);
            if (growing && c->scheme != CP_JACOBIAN) {
                char what[2048];
                cp_sfmt(what, sizeof what, "%s, after the coupling residual grew", cm_error_msg());
                divergence_message(x, what);
                so->diverged = 1;
                return cm_error_set_at(__FILE__, __LINE__, CM_NOT_CONVERGED, "%s scheme diverges at step %ld "
                                       "(t = %.6g s, dt = %.6g s): %s", cp_scheme_name(c->scheme), n, t_to, dt, x->msg_extra);
            }
        }
        if (rc) return rc;
        cp_sfmt(so->ms_json, sizeof so->ms_json, "%s", x->msg_extra);
        x->msg_extra[0] = 0;
        CM_TRY(load_mech(x, m2f, &x->xf_m2f, x->mp_out));
        x->pg.coupling_iter++;
        so->k_acc = k;
        if (c->scheme == CP_TIME_STEP) return CM_OK;
        /* coupling residual: porosity out of mechanics vs what flow used; pressure vs the
         * previous iteration */
        cp_residual res = cp_scheme_residual(nc, k, x->m_phi, k > 0 ? x->phi_out_prev : x->x_in, x->f_p, x->p_prev,
                                             c->tol_phi, c->tol_p_pa);
        memcpy(x->phi_out_prev, x->m_phi, sizeof(double) * (size_t)nc);
        so->r_phi = res.r_phi;
        so->r_p = res.r_p;
        if (!x->quiet)
        {
            char rp[64] = "- (a first iteration has no previous pressure)";
            if (isfinite(res.r_p)) snprintf(rp, sizeof rp, "%.3e Pa", res.r_p);
            fprintf(stderr, "coupler:   step %ld iter %d: residual porosity %.3e, pressure %s\n", n, k, res.r_phi, rp);
        }
        int flow_ok = !ng || x->flow_converged;
        double r_before = is.r_hist[0];
        if (k >= 2 && isfinite(r_before) && r_before > 0 && isfinite(res.r)) x->rate = res.r / r_before;
        cp_iter_verdict v = cp_iter_judge(&is, c, k, kmax, &res, flow_ok);
        double r = res.r;
        if (v == CP_ITER_NONFINITE) {
            divergence_message(x, "non-finite coupling residual");
            so->diverged = 1;
            return cm_error_set_at(__FILE__, __LINE__, CM_NOT_CONVERGED, "step %ld (t = %.6g s, dt = %.6g s): %s", n,
                                   t_to, dt, x->msg_extra);
        }
        if (v == CP_ITER_CONVERGED) return CM_OK;
        if (v == CP_ITER_GROWING) {
            char what[256];
            cp_sfmt(what, sizeof what, "the coupling residual grew %d iterations in a row (now %.3g x tolerance, "
                     "growth factor %.3g per iteration)", is.growth, r, r / r_before);
            divergence_message(x, what);
            so->diverged = c->scheme != CP_JACOBIAN;
            return cm_error_set_at(__FILE__, __LINE__, CM_NOT_CONVERGED, "%s scheme diverges at step %ld (t = %.6g s, "
                                   "dt = %.6g s): %s", cp_scheme_name(c->scheme), n, t_to, dt, x->msg_extra);
        }
        if (v == CP_ITER_CAP_NEWTON)
            return cm_error_set_at(__FILE__, __LINE__, CM_NOT_CONVERGED, "step %ld: flow's Newton iteration did not "
                                   "converge within max_iterations = %d coupling iterations (granularity = newton)",
                                   n, kmax);
        if (v == CP_ITER_CAP_ACCEPT) {
            x->pg.not_converged_steps++;
            say(x, "step %ld: %d iterations without meeting the tolerance (residual %.3g x tol, first %.3g); accepted",
                n, kmax, r, is.r_first);
            return CM_OK;
        }
        if (v == CP_ITER_CAP_FAIL) {
            divergence_message(x, "the coupling residual did not decrease over max_iterations");
            so->diverged = c->scheme != CP_JACOBIAN;
            return cm_error_set_at(__FILE__, __LINE__, CM_NOT_CONVERGED, "%s scheme does not converge at step %ld: %s",
                                   cp_scheme_name(c->scheme), n, x->msg_extra);
        }
        /* next input: the new mech_to_flow, or its Aitken-relaxed porosity */
        memcpy(x->p_prev, x->f_p, sizeof(double) * (size_t)nc);
        if (x->acc) {
            /* the accelerator on what flow actually receives (cp_scheme_relax): the intercept
             * of its porosity law phi = y + c p, c = b^2/K_dr for the Jacobian scheme, 0 otherwise */
            double *xr = malloc(sizeof(double) * (size_t)nc);
            if (!xr) CM_FAIL(CM_ERR_NOMEM, "out of memory");
            cp_scheme_iterate it = {nc, x->x_in, x->mp_in, x->m_phi, x->mp_out,
                                    c->scheme == CP_JACOBIAN ? x->m_cfs : NULL, res.r};
            int rc1 = cp_scheme_relax(&it, x->acc, xr);
            if (rc1) { free(xr); return rc1; }
            char rx[PATHN];
            CM_TRY(cp_iter_path(x->run, n, k, c->keep_iter_all, "mech_to_flow_relaxed", rx, sizeof rx));
            double tw = cm_wall_s();
            ex_xblock_free(x->b_rel);
            x->b_rel = NULL;
            int rc2 = write_relaxed(m2f, &x->xf_m2f, piped(x) ? NULL : rx, xr, nc, k, piped(x) ? &x->b_rel : NULL);
            x->b_in = x->b_rel;
            x->pg.w_io += cm_wall_s() - tw;
            memcpy(x->x_in, xr, sizeof(double) * (size_t)nc);
            free(xr);
            CM_TRY(rc2);
            cp_sfmt(m2f_in, sizeof m2f_in, "%s", rx);
            x->pg.omega_prev = cp_accel_carry(x->acc);
        } else {
            memcpy(x->x_in, x->m_phi, sizeof(double) * (size_t)nc);
            cp_sfmt(m2f_in, sizeof m2f_in, "%s", m2f);
            x->b_in = x->b_m2f;
        }
        memcpy(x->mp_in, x->mp_out, sizeof(double) * (size_t)nc); /* the relaxed copy keeps the echo */
    }
    return CM_OK;
}

static int commit_flush(cp_ctx *x);

static int step_attempt(cp_ctx *x, long n, double t0, double dt, int attempt, step_out *so)
{
    int defer = deferring(x);
    int rc = step_iterate(x, n, t0, dt, attempt, so);
    /* the step before's commit (its job ran beside this step's calls) ends before this one
     * decides a checkpoint or writes anything of its own */
    int frc = commit_flush(x);
    if (!rc) rc = frc;
    /* state_files = checkpoints: the workers keep the accepted state in memory, and only a
     * checkpoint (cp_rundir_checkpoint_due: the cadence, the last step) writes it */
    so->ckpt = !cp_protocol_in_memory(x->pr) || cp_rundir_checkpoint_due(x->rd, &x->cfg, n, t0 + dt);
    /* flowsim serve kept the flow state of the step's accepted (its last) iteration: its
     * save is sent first, so that it writes while mechsim writes the SAV below */
    int flow_save = !rc && so->ckpt && cp_protocol_flow_kept(x->pr);
    if (flow_save) rc = cp_protocol_flow_save_begin(x->pr, n, so->k_acc, x->pg.sessions, &x->pg);
    /* (between checkpoints a step that reaches an [output] time still writes the accepted
     * iteration's mechanics results: a call with `results` and no `save`) */
    if (!rc && defer && !so->saved && (so->ckpt || x->mres_step)) {
        char logdir[PATHN], msav[PATHN], keep[sizeof x->msg_extra];
        cp_sfmt(logdir, sizeof logdir, "%s/logs/step_%06ld", x->run, n);
        cp_sfmt(msav, sizeof msav, "%s/work/mech_%06ld_%02d_s%ld.sav", x->run, n, so->k_acc, x->pg.sessions);
        cp_sfmt(keep, sizeof keep, "%s", x->msg_extra);
        call_info ci;
        rc = mech_call(x, n, so->k_acc, logdir, attempt, NULL, NULL, NULL, so->ckpt ? msav : NULL, NULL, &ci);
        cp_sfmt(x->msg_extra, sizeof x->msg_extra, "%s", keep);
    }
    if (flow_save) {
        int rc2 = cp_protocol_flow_save_end(x->pr, &x->pg); /* awaited whatever the SAV's fate */
        if (!rc) rc = rc2;
        if (rc2) x->transient = cp_protocol_transient(x->pr);
    }
    cp_protocol_forget_kept(x->pr);
    /* the accepted iteration's summaries, when they came on the workers' channel: written
     * with the commit (on its job thread when the blocks are piped: accept_step), else now */
    if (!rc && piped(x)) cp_protocol_take_summaries(x->pr, &so->sums);
    else if (!rc) {
        double tw = cm_wall_s();
        rc = cp_protocol_keep_summaries(x->pr, so->fs_json, so->ms_json);
        x->pg.w_io += cm_wall_s() - tw;
    }
    if (!rc && x->acc) cp_accel_end_step(x->acc);
    return rc;
}

/* Time-step scheme: a growing, sign-alternating pressure increment over steps. */
static int ts_diverging(cp_ctx *x)
{
    int nc = x->n, ok = 0;
    if (x->ts_have >= 2 && x->ts_have_any) {
        int c0 = 0;
        double best = -1;
        for (int c = 0; c < nc; c++) {
            double d = fabs(x->f_p[c] - x->ts_p1[c]);
            if (d > best) { best = d; c0 = c; }
        }
        double d1 = x->f_p[c0] - x->ts_p1[c0], d0 = x->ts_p1[c0] - x->ts_p2[c0];
        x->ts_growth = (d1 * d0 < 0 && fabs(d1) > fabs(d0)) ? x->ts_growth + 1 : 0;
        ok = x->ts_growth >= x->cfg.div_growth;
    }
    memcpy(x->ts_p2, x->ts_p1, sizeof(double) * (size_t)nc);
    memcpy(x->ts_p1, x->f_p, sizeof(double) * (size_t)nc);
    x->ts_have++;
    return ok;
}

/* ---------------------------------------------------------------- accept */

/* The rest of an accepted step's commit (docs/architecture.md 7): the accepted iteration's
 * exchange files from the blocks its calls passed in memory (the same files the children
 * write: exchange/xblock.h), its exchange folder, history.csv, the hashes, then the commit
 * (progress.json), then the clean-up. Nothing the next step's calls read: they start from
 * the promoted state and SAV and from the blocks in memory. With persistent workers it runs
 * on the protocol's job thread while the next step's calls go on (cp_protocol_overlap_set;
 * the flush at the step's end or before anything reads the run folder reports its failure),
 * else at once. It touches x->pend, x->rd and the files only (the loop leaves them alone
 * until the flush); the hashes reach x->pg at the flush. A kill before it ends leaves the
 * last commit's record, which a resume continues from (the step's row and files after it are
 * dropped or written again). */
static int commit_rest(cp_ctx *x)
{
    if (!x->pend.on) return CM_OK;
    const cp_config *c = &x->cfg;
    long n = x->pend.n;
    int k = x->pend.k;
    int rc = CM_OK;
    if (x->pend.blocks) {
        char f2m[PATHN], m2f[PATHN];
        const cm_io cand = {0, NULL};
        rc = cp_iter_path(x->run, n, k, 0, "flow_to_mech", f2m, sizeof f2m);
        if (!rc) rc = cp_iter_path(x->run, n, k, 0, "mech_to_flow", m2f, sizeof m2f);
        if (!rc && x->pend.f2m) rc = ex_xblock_write_file_kept(x->pend.f2m, f2m, &cand, x->keep_f2m);
        if (!rc && x->pend.m2f) rc = ex_xblock_write_file_kept(x->pend.m2f, m2f, &cand, x->keep_m2f);
    }
    ex_xblock_free(x->pend.f2m);
    x->pend.f2m = NULL;
    int src = cp_kept_summaries_write(&x->pend.sums, x->pend.fs_json, x->pend.ms_json);
    if (!rc) rc = src;
    x->pend.on = 0;
    if (!rc) rc = cp_iter_accept(x->run, n, k, c->keep_iter_all);
    /* history.csv's row (not synced): the checkpoint makes it durable with the step's files */
    const cm_io atomic_only = {0, NULL};
    if (!rc) rc = cp_rundir_hist_write_io(x->rd, &atomic_only);
    if (!rc && !x->pend.commit) { /* between checkpoints (state in memory): no record names this step */
        if (c->keep_last) cp_rundir_keep_last(x->rd, n, k, c->max_iter);
        return CM_OK;
    }
    if (!rc) rc = cp_rundir_hash_files(x->rd, n, k, &x->pend.sf);
    if (!rc) {
        cp_rundir_record_hashes(&x->pend.rec, &x->pend.sf);
        x->pend.hashed = 1;
        x->pend.rec.w_total = x->w_total_at_start + (cm_wall_s() - x->t_session0);
        rc = cp_rundir_commit(x->rd, &x->pend.rec, x->pend.ckpt);
    }
    if (rc) {
        char m[3072];
        cp_sfmt(m, sizeof m, "%s", cm_error_msg());
        return cm_error_set_at(__FILE__, __LINE__, rc, "accepting step %ld: %s (the run stays at step %ld, resumable)",
                               n, m, cp_rundir_committed(x->rd)->step);
    }
    /* after the commit: pointers, clean-up */
    cp_rundir_after_commit(x->rd, &x->pend.before, &x->pend.rec, k, c->keep_last, c->max_iter);
    return CM_OK;
}

static int commit_job(void *vx) { return commit_rest(vx); }

/* A commit still pending or running done now (before anything reads the run folder, decides
 * a checkpoint or ends the session), its failure reported; the hashes it recorded reach pg. */
static int commit_flush(cp_ctx *x)
{
    int rc = x->pr ? cp_protocol_overlap_flush(x->pr, &x->pg) : CM_OK;
    if (!rc && x->pend.on) rc = commit_rest(x); /* no job took it */
    if (x->pend.hashed) {
        cp_rundir_record_hashes(&x->pg, &x->pend.sf);
        x->pend.hashed = 0;
    }
    return rc;
}

/* The accepted iteration's files promoted, its results and history row added, then the
 * commit (progress.json), then the clean-up (cp_rundir.h). */
static int accept_step(cp_ctx *x, long n, double t, double dt, double dt_next, step_out *so)
{
    const cp_config *c = &x->cfg;
    cp_progress *p = &x->pg;
    int k = so->k_acc;
    double tw = cm_wall_s();
    /* a lagged split can "finish" with a wrong answer when it takes only a few long steps at
     * tau > 1: remember the strength (from the step's start state) so the summary says so */
    int frc = commit_flush(x); /* the step before's, when no call ran it (none pending: a no-op) */
    /* the summaries' texts are the commit's from here on (a failed accept frees them) */
    cp_kept_summaries_free(&x->pend.sums);
    x->pend.sums = so->sums;
    memset(&so->sums, 0, sizeof so->sums);
    CM_TRY(frc);
    if (x->tau_step > p->tau_max) { p->tau_max = x->tau_step; p->tau_cell = x->tau_step_cell; }
    /* results from the accepted iteration: history.csv's row (written by commit_rest, not
     * synced: a checkpoint makes it durable with the step's files, one batch of fsyncs) */
    const cp_step_fields fields = {x->n, x->f_p, x->f_pa, x->f_pg, x->f_t, x->f_sa, x->f_sg, x->f_sh, x->f_si, x->m_phi};
    CM_TRY(cp_production_accept(x->rd, p, c, &fields, cp_protocol_summary(x->pr, 1), cp_protocol_summary(x->pr, 0),
                                so->ms_json, so->fs_json, n, t, dt, k, so->r_phi, so->r_p));
    cp_rundir_hist_add(x->rd, "\n");
    /* the accepted candidates renamed into state/ and mech/ now (the next step's calls read
     * them), the record of the step taken; the rest of the commit (commit_rest) runs on the job
     * thread during the next step's calls, or at once without persistent workers */
    cp_step_files sf;
    const int mem = cp_protocol_in_memory(x->pr);
    if (so->ckpt) {
        CM_TRY(cp_rundir_promote_files(x->rd, n, k, p->sessions, &sf));
        cp_rundir_empty_work(x->rd);
        x->disk_step = n;
    } else CM_TRY(cp_rundir_step_names(x->rd, n, k, &sf)); /* in the workers' memory only: no files */
    cp_protocol_step_accepted(x->pr);
    x->pend.before = *p;
    cp_rundir_record_step(x->rd, p, &sf, n, t, dt_next);
    p->res_final = c->scheme == CP_TIME_STEP ? NAN : fmax(so->r_phi / c->tol_phi, so->r_p / c->tol_p_pa);
    x->pend.rec = *p;
    x->pend.sf = sf;
    x->pend.n = n;
    x->pend.k = k;
    /* every step commits atomically; at the cadence of [coupling] checkpoint_steps |
     * checkpoint_interval_s it is also a durable checkpoint (coupler/cp_rundir.h) */
    x->pend.ckpt = mem ? so->ckpt : cp_rundir_checkpoint_due(x->rd, c, n, t);
    x->pend.commit = so->ckpt;
    x->pend.blocks = piped(x);
    x->pend.f2m = x->pend.blocks ? x->b_f2m : NULL; /* the next flow call replaces b_f2m */
    if (x->pend.blocks) x->b_f2m = NULL;
    x->pend.on = 1;
    x->pend.hashed = 0;
    cp_sfmt(x->pend.fs_json, sizeof x->pend.fs_json, "%s", so->fs_json);
    cp_sfmt(x->pend.ms_json, sizeof x->pend.ms_json, "%s", so->ms_json);
    if (!x->pend.blocks) CM_TRY(commit_rest(x));
    p->w_io += cm_wall_s() - tw;
    if (c->predictor_linear) { /* this step's first input becomes the step before's */
        double *t1 = x->pr_phi, *t2 = x->pr_p;
        x->pr_phi = x->st_phi; x->pr_p = x->st_p;
        x->st_phi = t1; x->st_p = t2;
        x->pr_t = x->st_t;
        x->pr_have = 1;
    }
    if (x->b_m2f) { /* the next step's first flow call takes this step's mech_to_flow */
        ex_xblock_free(x->b_acc);
        x->b_acc = x->b_m2f;
        x->b_m2f = NULL;
        x->b_in = NULL;
    }
    if (x->pend.blocks) { /* the rest of the commit on the job thread, from here on */
        x->pend.m2f = x->b_acc;
        cp_protocol_overlap_set(x->pr, commit_job, x, p);
    }
    return CM_OK;
}

/* ---------------------------------------------------------------- summary */

static int final_mech_results(cp_ctx *x, double *s_min, double *s_max, double *s_mean, long *yielded)
{
    *s_min = *s_max = *s_mean = NAN;
    *yielded = -1;
    char logdir[PATHN], sav[PATHN], res[PATHN];
    cp_sfmt(logdir, sizeof logdir, "%s/logs/final", x->run);
    CM_TRY(cm_mkdir_p(logdir));
    rel(x, x->pg.mech_sav, sav, sizeof sav);
    rel(x, "mech_final.h5", res, sizeof res);
    call_info ci;
    CM_TRY(mech_call(x, x->pg.step, 0, logdir, 0, sav, NULL, NULL, NULL, res, &ci));
    x->msg_extra[0] = 0;
    CM_TRY(cm_make_durable(res, NULL)); /* a result of the run, written once */
    ex_series_reader *r = NULL;
    CM_TRY(ex_series_reader_open(res, &r));
    const ex_mesh *em = ex_series_reader_mesh(r);
    int nn = (int)em->n_nodes, nz = (int)em->n_cells;
    double *u = malloc(sizeof(double) * 3 * (size_t)nn);
    int32_t *ps = malloc(sizeof(int32_t) * (size_t)nz);
    int rc = u && ps ? CM_OK : cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory");
    int last = ex_series_reader_nsteps(r) - 1;
    if (!rc) rc = ex_series_reader_get(r, last, "displacement", u, nn);
    if (!rc) rc = ex_series_reader_get_int(r, last, "plastic_state", ps, nz);
    if (!rc) {
        double mn = HUGE_VAL, mx = -HUGE_VAL, sum = 0;
        for (int i = 0; i < x->cfg.n_top_nodes; i++) {
            double s = -u[3 * x->cfg.top_nodes[i] + 2];
            mn = fmin(mn, s); mx = fmax(mx, s); sum += s;
        }
        *s_min = mn; *s_max = mx; *s_mean = sum / x->cfg.n_top_nodes;
        long y = 0;
        for (int z = 0; z < nz; z++) y += ps[z] != 0;
        *yielded = y;
    }
    free(u); free(ps);
    ex_series_reader_close(r);
    return rc;
}

static int summary_write(cp_ctx *x, int status, const char *message)
{
    cp_progress *p = &x->pg;
    double s_min = NAN, s_max = NAN, s_mean = NAN;
    long yielded = -1;
    if (status == CM_OK && final_mech_results(x, &s_min, &s_max, &s_mean, &yielded) != CM_OK)
        say(x, "final mechanics results not available: %s", cm_error_msg());
    p->w_total = x->w_total_at_start + (cm_wall_s() - x->t_session0);
    const cp_summary_in in = {&x->cfg, p, status, message, cp_protocol_worker_starts(x->pr),
                              cp_protocol_sav_saves(x->pr), cp_protocol_state_saves(x->pr), s_min, s_max, s_mean,
                              yielded};
    char path[PATHN];
    rel(x, "summary.json", path, sizeof path);
    return cp_summary_write(path, &in);
}

/* ---------------------------------------------------------------- the loop */

static int alloc_arrays(cp_ctx *x)
{
    size_t n = (size_t)x->n;
    double **arr[] = {&x->f_p, &x->f_pa, &x->f_pg, &x->f_t, &x->f_sa, &x->f_sg, &x->f_sh, &x->f_si,
                      &x->m_phi, &x->m_cfs, &x->x_in, &x->p_prev, &x->phi_out_prev,
                      &x->ts_p1, &x->ts_p2, &x->mp_in, &x->mp_out, &x->st_phi, &x->st_p, &x->pr_phi, &x->pr_p};
    for (size_t i = 0; i < sizeof arr / sizeof arr[0]; i++) {
        *arr[i] = calloc(n, sizeof(double));
        if (!*arr[i]) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    }
    if (x->cfg.accel.kind != CP_ACCEL_NONE) CM_TRY(cp_accel_create(&x->cfg.accel, x->n, &x->acc));
    return CM_OK;
}

static void ctx_free(cp_ctx *x)
{
    /* first: a commit still queued runs (and ends) before what it reads is freed */
    cp_protocol_free(x->pr); /* stops the workers */
    x->pr = NULL;
    ex_writer_keep_free(x->keep_f2m);
    ex_writer_keep_free(x->keep_m2f);
    x->keep_f2m = x->keep_m2f = NULL;
    cp_kept_summaries_free(&x->pend.sums); /* a failed accept's (a commit frees its own) */
    ex_xblock_free(x->pend.f2m);
    x->pend.f2m = NULL;
    double *arr[] = {x->f_p, x->f_pa, x->f_pg, x->f_t, x->f_sa, x->f_sg, x->f_sh, x->f_si,
                     x->m_phi, x->m_cfs, x->x_in, x->p_prev, x->phi_out_prev, x->ts_p1, x->ts_p2,
                     x->mp_in, x->mp_out, x->st_phi, x->st_p, x->pr_phi, x->pr_p};
    for (size_t i = 0; i < sizeof arr / sizeof arr[0]; i++) free(arr[i]);
    cp_accel_free(x->acc);
    x->acc = NULL;
    cp_xfile_free(&x->xf_f2m);
    cp_xfile_free(&x->xf_m2f);
    cp_xfile_free(&x->xf_pred);
    ex_xblock_free(x->b_f2m);
    ex_xblock_free(x->b_m2f);
    ex_xblock_free(x->b_rel);
    ex_xblock_free(x->b_acc);
    cp_config_free(&x->cfg);
    cp_rundir_free(x->rd); /* releases the lock */
    x->rd = NULL;
}

static double next_dt(const cp_ctx *x, long n_next, double dt_prev)
{
    const cp_config *c = &x->cfg;
    if (c->n_dtlist > 0) return c->dtlist[n_next - 1 < c->n_dtlist ? n_next - 1 : c->n_dtlist - 1];
    if (n_next == 1) return c->dt_init_s;
    return fmin(dt_prev * c->dt_grow, c->dt_max_s);
}

static int loop(cp_ctx *x)
{
    const cp_config *c = &x->cfg;
    cp_progress *p = &x->pg;
    char err[4096] = "";
    {
        /* the pressure of the last equilibrium (echoed by mechsim): the time-step scheme's
         * divergence watch starts there; also the coupling-strength estimate's fallback */
        char m2f[PATHN];
        rel(x, p->m2f, m2f, sizeof m2f);
        if (load_mech(x, m2f, NULL, x->ts_p1) == CM_OK) {
            memcpy(x->f_p, x->ts_p1, sizeof(double) * (size_t)x->n);
            memcpy(x->f_pa, x->ts_p1, sizeof(double) * (size_t)x->n);
            for (int q = 0; q < x->n; q++) x->f_sa[q] = 1.0;
            x->ts_have = 1;
            x->ts_have_any = 1;
        }
        /* after an accepted step (resume): the flow state it ended with, which the next step
         * starts from (its coupling strength); before step 1 only the pressure is known */
        char *mk = strstr(m2f, "mech_to_flow.h5");
        if (p->step > 0 && mk) {
            memcpy(mk, "flow_to_mech", 12);
            if (cm_path_exists(m2f)) CM_TRY(load_flow(x, m2f, NULL));
        }
    }
    while (p->time_s < c->t_end_s * (1 - 1e-12)) {
        long n = p->step + 1;
        double dt = p->dt_next_s > 0 ? p->dt_next_s : next_dt(x, n, 0);
        if (p->time_s + dt > c->t_end_s * (1 - 1e-9)) dt = c->t_end_s - p->time_s;
        int rc = CM_OK, attempt, same_dt_used = 0, cut = 0;
        step_out so;
        tau_step_start(x);
        for (attempt = 0; attempt <= c->max_retries; attempt++) {
            cm_error_clear();
            x->transient = 0;
            cp_protocol_clear_transient(x->pr);
            rc = step_attempt(x, n, p->time_s, dt, attempt, &so);
            if (rc == CM_OK) break;
            cp_sfmt(err, sizeof err, "%s", cm_error_msg());
            if (so.diverged) break;
            if (attempt == c->max_retries) break;
            /* Only a step that did not converge (a child's exit 3, the coupling iteration) is
             * retried shorter. A child killed by a signal or over its time limit is retried
             * once at the same step (a transient fault then leaves no trace in the results).
             * Anything else stops the run with the last good state kept: bad input (exit 2)
             * fails again, and an I/O failure (a full disk, EIO: a child's exit 1, the
             * coupler's own writes) is no reason for a shorter step. */
            int converge = rc == CM_NOT_CONVERGED || rc == CM_OUT_OF_RANGE;
            if (!converge && !(x->transient && !same_dt_used)) break;
            p->retries++;
            double dtn = dt;
            if (converge) {
                dtn = dt * c->retry_cut;
                p->dt_cuts++;
                cut = 1;
            } else {
                same_dt_used = 1;
            }
            say(x, "step %ld failed (%s); retrying with dt = %.4g s", n, err, dtn);
            if (dtn < c->dt_min_s) break;
            dt = dtn;
        }
        if (rc != CM_OK) {
            x->rollback = cp_protocol_lost(x->pr);
            if (!so.diverged && c->scheme != CP_JACOBIAN && (rc == CM_NOT_CONVERGED || rc == CM_OUT_OF_RANGE)) {
                divergence_message(x, x->tau_step > 1 ? "the step failed at every step length tried: the split diverges "
                                               "for tau > 1" : "the step failed after the retries");
                size_t l = strlen(err);
                cp_sfmt(err + l, sizeof err - l, " [if the coupling is the cause: %s]", x->msg_extra);
            }
            return cm_error_set_at(__FILE__, __LINE__, rc, "step %ld at t = %.6g s: %s", n, p->time_s, err);
        }
        double t_new = p->time_s + dt;
        /* committed with the step (accept_step), never before: a failed commit leaves
         * progress.json's trajectory as it was */
        rc = accept_step(x, n, t_new, dt, cut ? dt : next_dt(x, n + 1, dt), &so);
        if (rc) {
            cp_sfmt(err, sizeof err, "%s", cm_error_msg());
            return cm_error_set_at(__FILE__, __LINE__, rc, "step %ld at t = %.6g s, accepting it: %s (the run stays at "
                                   "step %ld, resumable)", n, cp_rundir_committed(x->rd)->time_s, err,
                                   cp_rundir_committed(x->rd)->step);
        }
        if (c->scheme == CP_TIME_STEP && ts_diverging(x)) {
            divergence_message(x, "the pressure increment alternates in sign and grows from step to step");
            return cm_error_set_at(__FILE__, __LINE__, CM_NOT_CONVERGED, "time-step scheme diverges at step %ld "
                                   "(t = %.6g s): %s", n, t_new, x->msg_extra);
        }
        if (!x->quiet)
            fprintf(stderr, "coupler: step %ld  t = %.6g s (%.4g d)  dt = %.4g s  iterations %d\n", n, t_new,
                    t_new / 86400, dt, so.k_acc + 1);
    }
    return CM_OK;
}

/* A failed session's end is a checkpoint (state_files = checkpoints): the last accepted
 * step, when no checkpoint holds it yet and the workers still hold it in memory, is written
 * from there and committed, so that the steps since the last checkpoint are kept. Best
 * effort: without it the run stays at that checkpoint (a note says so). */
static void checkpoint_at_failure(cp_ctx *x)
{
    const cp_progress *cm = cp_rundir_committed(x->rd);
    long n = x->pend.rec.step;
    int k = x->pend.k;
    if (!cp_protocol_in_memory(x->pr) || x->pend.on || n <= cm->step || n <= x->disk_step) return;
    char logdir[PATHN];
    cp_sfmt(logdir, sizeof logdir, "%s/logs/checkpoint_s%ld", x->run, x->pg.sessions);
    cp_progress rec = x->pend.rec;
    cp_step_files sf;
    cm_error_clear();
    int rc = cm_mkdir_p(logdir);
    if (!rc) rc = cp_protocol_save_accepted(x->pr, n, k, x->pg.sessions, logdir, &x->pg);
    if (!rc) rc = cp_rundir_promote_files(x->rd, n, k, x->pg.sessions, &sf);
    if (!rc) rc = cp_rundir_hash_files(x->rd, n, k, &sf);
    if (!rc) {
        cp_rundir_record_hashes(&rec, &sf);
        rc = cp_rundir_commit(x->rd, &rec, 1);
    }
    if (!rc) {
        cp_rundir_after_commit(x->rd, &x->pend.before, &rec, k, x->cfg.keep_last, x->cfg.max_iter);
        x->disk_step = n;
        say(x, "the session ends with a checkpoint of step %ld, its last accepted one", n);
    } else {
        say(x, "no checkpoint at the session's end (%s): the run stays at the checkpoint of step %ld", cm_error_msg(),
            cm->step);
    }
    cp_rundir_empty_work(x->rd);
}

static int finish(cp_ctx *x, int rc)
{
    char msg[8192];
    cp_sfmt(msg, sizeof msg, "%s", rc ? cm_error_msg() : "");
    /* a commit still pending (the last step's: no call ran it) before anything else */
    int frc = commit_flush(x);
    if (!rc && frc) {
        rc = frc;
        cp_sfmt(msg, sizeof msg, "%s", cm_error_msg());
    }
    if (rc && !frc && !x->rollback) checkpoint_at_failure(x);
    if (rc) cp_rundir_back_to_commit(x->rd, &x->pg, x->quiet);
    cp_sfmt(x->pg.status, sizeof x->pg.status, "%s", rc ? "failed" : "ok");
    if (!rc) {
        x->msg_extra[0] = 0;
        if (x->cfg.scheme != CP_JACOBIAN && x->pg.tau_max > 1.0) {
            cp_sfmt(msg, sizeof msg,
                 "warning: coupling strength tau = b^2 M / K_dr reached %.3g (cell %d, from the state at the start "
                 "of a step) > 1: the %s scheme is "
                 "unstable for this coupling whatever the time step (docs/mech-coupling.md 3.2), so this result "
                 "is not to be trusted even though every step was accepted; use --scheme jacobian",
                 x->pg.tau_max, (int)x->pg.tau_cell, cp_scheme_name(x->cfg.scheme));
            if (!x->quiet) fprintf(stderr, "coupler: %s\n", msg);
        }
    }
    int src = summary_write(x, rc, msg);
    if (rc == CM_OK || rc != CM_ERR_INPUT) progress_write(x);
    if (rc) {
        cm_error_set_at(__FILE__, __LINE__, rc, "%s", msg);
        return rc;
    }
    return src;
}

/* The context of one session: no I/O yet (the run folder's object holds only its name). */
static cp_ctx *ctx_new(const char *run_dir, int quiet)
{
    cp_ctx *x = calloc(1, sizeof *x);
    if (!x) return NULL;
    x->t_session0 = cm_wall_s();
    x->quiet = quiet;
    cp_sfmt(x->run, sizeof x->run, "%s", run_dir);
    if (cp_rundir_create(x->run, &x->rd) != CM_OK) { free(x); return NULL; }
    if (ex_writer_keep_create(&x->keep_f2m) != CM_OK || ex_writer_keep_create(&x->keep_m2f) != CM_OK) {
        ex_writer_keep_free(x->keep_f2m);
        cp_rundir_free(x->rd);
        free(x);
        return NULL;
    }
    rel(x, "scene.ini", x->scene, sizeof x->scene); /* the copy every child reads */
    return x;
}

/* The files a scene names relative to its folder ([mesh] file, [initial] incon, [gener]
 * file) copied to the same relative place beside the run's copy of the scene, which every
 * child reads; absolute paths stay as they are; a relative path leaving the folder (..) is
 * refused, since the copy could not follow it. */
static int copy_scene_files(const char *scene, const char *run)
{
    static const char *const keys[][2] = {{"mesh", "file"}, {"initial", "incon"}, {"gener", "file"}};
    cm_scene *sc = NULL;
    CM_TRY(cm_scene_load(scene, &sc));
    int rc = CM_OK;
    for (size_t i = 0; i < sizeof keys / sizeof keys[0] && rc == CM_OK; i++) {
        const cm_section *s = cm_scene_find(sc, keys[i][0]);
        const char *v = NULL;
        if (!s || !cm_section_has(s, keys[i][1])) continue;
        if ((rc = cm_get_string(s, keys[i][1], &v)) != CM_OK || !*v || v[0] == '/') continue;
        if (strstr(v, "..")) {
            rc = cm_section_error(s, keys[i][1], "'%s' leaves the scene's folder: a coupled run copies the scene and "
                                  "the files it names into its folder; give a path below the scene's folder or an "
                                  "absolute one", v);
            break;
        }
        char from[PATHN], to[PATHN], dir[PATHN];
        if ((rc = cm_scene_file_path(s, keys[i][1], v, from, sizeof from)) != CM_OK) break;
        cp_sfmt(to, sizeof to, "%s/%s", run, v);
        cp_sfmt(dir, sizeof dir, "%s", to);
        char *sl = strrchr(dir, '/');
        if (sl) *sl = 0;
        rc = cm_mkdir_p(dir);
        if (!rc) rc = cp_copy_file(from, to);
    }
    cm_scene_free(sc);
    return rc;
}

/* A worker that ended took the accepted state it held in memory with it (state_files =
 * checkpoints, cp_protocol_lost): the session has ended as failed at its last checkpoint
 * (finish: cp_rundir_back_to_commit), and the run goes on from there as `coupler resume`
 * would, with new workers, up to CP_ROLLBACKS times in one command; calls: the test hooks'
 * count so far (cp_proc.h), carried on. */
#define CP_ROLLBACKS 3
typedef struct { long calls, starts; } carry;
static int run_resume(const char *run_dir, int quiet, int rollbacks, const carry *cr);

static int go_back(const char *run_dir, int quiet, int rollbacks, const carry *cr, int rc)
{
    char msg[4096];
    cp_sfmt(msg, sizeof msg, "%s", cm_error_msg());
    if (rollbacks > CP_ROLLBACKS)
        return cm_error_set_at(__FILE__, __LINE__, rc, "%s; the run went back to its last checkpoint %d times in this "
                               "command and stops there (`coupler resume %s` goes on from it)", msg, CP_ROLLBACKS,
                               run_dir);
    if (!quiet)
        fprintf(stderr, "coupler: %s; back to the last checkpoint (%d of at most %d), as `coupler resume` would\n", msg,
                rollbacks, CP_ROLLBACKS);
    return run_resume(run_dir, quiet, rollbacks, cr);
}

int cp_run_start(const cp_run_args *a)
{
    cp_ctx *x = ctx_new(a->run_dir, a->quiet);
    if (!x) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    int rc = cp_config_read(a->scene, a->scheme, NULL, &x->cfg);
    if (!rc) rc = cp_protocol_create(&x->cfg, x->run, x->scene, &x->pr);
    char path[PATHN];
    /* the folder, then its lock, then whether it already holds a run: of two runs started
     * together into one folder exactly one proceeds */
    if (!rc) rc = cm_mkdir_p(x->run);
    if (!rc) rc = cp_rundir_lock(x->rd);
    if (!rc) {
        rel(x, "progress.json", path, sizeof path);
        if (cm_path_exists(path))
            rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT,
                                 "%s already holds a run (use `coupler resume %s`, or another --out)", x->run, x->run);
    }
    if (!rc) rc = cp_rundir_make_dirs(x->rd);
    if (!rc) {
        rc = cp_copy_file(a->scene, x->scene);
        if (!rc) rc = copy_scene_files(a->scene, x->run);
        if (!rc) rc = cp_file_fnv(x->scene, x->pg.fnv_scene);
    }
    if (!rc) {
        /* the copy is what every child reads; its mesh goes to RUN/mesh.h5 */
        char mesh[PATHN];
        rc = ex_run_mesh_path(x->run, mesh, sizeof mesh);
        cp_config tmp;
        if (!rc) rc = cp_config_read(x->scene, a->scheme, mesh, &tmp);
        if (!rc) cp_config_free(&tmp);
    }
    x->n = x->cfg.n_cells;
    if (!rc) rc = alloc_arrays(x);
    cp_progress *p = &x->pg;
    cp_progress_init(p, cp_scheme_name(x->cfg.scheme), cp_workers_name(x->cfg.workers));
    if (!rc) rc = cp_protocol_workers_setup(x->pr);
    if (!rc) {
        /* geostatic equilibrium with the initial pore pressure */
        char out[PATHN], log[PATHN], logdir[PATHN];
        rel(x, "mech0", out, sizeof out);
        cp_sfmt(logdir, sizeof logdir, "%s/logs/step_000000", x->run);
        rc = cm_mkdir_p(logdir);
        cp_sfmt(log, sizeof log, "%s/mech0.log", logdir);
        if (!rc) rc = cp_protocol_mech_run(x->pr, out, log, p);
        char sav0[PATHN], m2f0[PATHN];
        cp_sfmt(sav0, sizeof sav0, "%s/mech.sav", out);
        cp_sfmt(p->mech_sav, sizeof p->mech_sav, "mech/mech_000000.sav");
        rel(x, p->mech_sav, path, sizeof path);
        if (!rc) rc = cp_copy_file(sav0, path);
        if (!rc) {
            char d[PATHN];
            rel(x, "mech", d, sizeof d);
            rc = cp_point_link(d, "mech.sav", "mech_000000.sav");
        }
        /* step 0: the mech_to_flow of the initial equilibrium, for the first flow call */
        call_info ci;
        if (!rc) rc = ex_run_exchange_path(x->run, 0, 0, "mech_to_flow", m2f0, sizeof m2f0);
        if (!rc) rc = mech_call(x, 0, 0, logdir, 0, path, NULL, m2f0, NULL, NULL, &ci);
        if (!rc) rc = cp_rundir_make_durable(x->rd, m2f0); /* progress.json names it */
        if (!rc) rc = cp_file_fnv(path, p->fnv_sav);
        if (!rc) rc = cp_file_fnv(m2f0, p->fnv_m2f);
        cp_sfmt(p->m2f, sizeof p->m2f, "exchange/step_000000/iter_00/mech_to_flow.h5");
        x->msg_extra[0] = 0;
    }
    if (!rc) {
        cp_rundir_hist_header(x->rd, &x->cfg);
        rc = cp_rundir_hist_write(x->rd);
        cp_rundir_hist_mark(x->rd, p);
    }
    if (!rc) rc = progress_write(x);
    if (!rc) {
        say(x, "%s: %d cells, scheme %s, t_end %.6g s, run folder %s", x->cfg.scene_name, x->n,
            cp_scheme_name(x->cfg.scheme), x->cfg.t_end_s, x->run);
        rc = loop(x);
        rc = finish(x, rc);
    } else if (x->n > 0 && rc != CM_ERR_INPUT) {
        char msg[4096];
        cp_sfmt(msg, sizeof msg, "%s", cm_error_msg());
        cp_sfmt(p->status, sizeof p->status, "failed");
        summary_write(x, rc, msg);
        cm_error_set_at(__FILE__, __LINE__, rc, "%s", msg);
    }
    int back = rc && x->rollback;
    carry cr;
    cp_protocol_carry_get(x->pr, &cr.calls, &cr.starts);
    ctx_free(x);
    free(x);
    return back ? go_back(a->run_dir, a->quiet, 1, &cr, rc) : rc;
}

int cp_run_resume(const char *run_dir, int quiet) { return run_resume(run_dir, quiet, 0, NULL); }

static int run_resume(const char *run_dir, int quiet, int rollbacks, const carry *cr)
{
    cp_ctx *x = ctx_new(run_dir, quiet);
    if (!x) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    char path[PATHN];
    rel(x, "progress.json", path, sizeof path);
    int rc = cm_path_exists(path) ? cp_rundir_lock(x->rd) : CM_OK; /* no lock file in a folder that is no run */
    if (!rc) rc = cp_rundir_progress_read(x->rd, &x->pg);
    cp_scheme sch = CP_JACOBIAN;
    if (!rc && cp_scheme_parse(x->pg.scheme, &sch) != CM_OK)
        rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "cannot resume %s: %s: scheme = '%s'", x->run, path,
                             x->pg.scheme);
    if (!rc) rc = cp_rundir_scene_check(x->rd, &x->pg);
    if (!rc) rc = cp_config_read(x->scene, (int)sch, NULL, &x->cfg);
    {   /* the workers the run was started with (--workers is not in the scene), unless this
         * command says otherwise (HBSIM_CP_WORKERS, `coupler resume RUN --workers W`) */
        const char *ev = getenv("HBSIM_CP_WORKERS");
        cp_workers w;
        if (!rc && !(ev && *ev) && x->pg.workers[0] && cp_workers_parse(x->pg.workers, &w) == CM_OK) x->cfg.workers = w;
        if (!rc) cp_sfmt(x->pg.workers, sizeof x->pg.workers, "%s", cp_workers_name(x->cfg.workers));
    }
    if (!rc) rc = cp_protocol_create(&x->cfg, x->run, x->scene, &x->pr);
    if (!rc && cr) cp_protocol_carry_set(x->pr, cr->calls, cr->starts);
    x->n = x->cfg.n_cells;
    x->disk_step = x->pg.step; /* progress.json names files on disk (resume_validate) */
    if (!rc) rc = alloc_arrays(x);
    if (!rc) rc = resume_validate(x);
    if (!rc && strcmp(x->pg.status, "ok")) rc = predict_resume(x);
    if (!rc && strcmp(x->pg.status, "ok")) rc = cp_rundir_hist_load(x->rd, &x->pg);
    if (rc) rc = cp_rundir_refusal_hint(x->rd, rc);
    if (!rc) cp_rundir_set_committed(x->rd, &x->pg);
    if (!rc && !strcmp(x->pg.status, "ok")) {
        say(x, "%s: the run is complete (step %ld, t = %.6g s)", x->run, x->pg.step, x->pg.time_s);
        ctx_free(x);
        free(x);
        return CM_OK;
    }
    if (!rc) {
        x->w_total_at_start = x->pg.w_total;
        x->pg.sessions++;
        cp_sfmt(x->pg.status, sizeof x->pg.status, "running");
        rc = cp_rundir_clear_work(x->rd);
    }
    if (!rc) rc = cp_rundir_hist_write(x->rd);
    if (!rc) rc = cp_protocol_workers_setup(x->pr);
    if (!rc) {
        say(x, "resuming %s at step %ld, t = %.6g s", x->run, x->pg.step, x->pg.time_s);
        rc = loop(x);
        rc = finish(x, rc);
    }
    int back = rc && x->rollback;
    carry next;
    cp_protocol_carry_get(x->pr, &next.calls, &next.starts);
    ctx_free(x);
    free(x);
    return back ? go_back(run_dir, quiet, rollbacks + 1, &next, rc) : rc;
}
