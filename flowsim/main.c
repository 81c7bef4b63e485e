/*
 * main.c - the flowsim command line.
 *   flowsim run SCENE --out DIR [--restart FILE] [--quiet]
 *   flowsim check SCENE            parse and validate the scene only
 *   flowsim step SCENE --to T_S --save STATE [OPTIONS]
 *                                  the coupler's call: advance from STATE0 (or the scene's
 *                                  initial state) to time T_S with the mechanics update of
 *                                  M2F, save the state, write the flow->mech file. The
 *                                  options (--state, --mech, --export, --scheme, --step,
 *                                  --iter, --dt, --summary, --no-sync, --newton, --iterate,
 *                                  --defer-save, --accept) are described once, in exchange/cmdline.c's
 *                                  table, which the coupler builds its calls from and which
 *                                  `flowsim --help` prints; the summary's keys are
 *                                  exchange/summary.c's schema. With wells, the summary
 *                                  carries the call's own "production" block
 *                                  (fs_production.h) from its start state.
 *   flowsim serve SCENE            the coupler's persistent worker: the scene once, then
 *                                  one line per call on stdin (step's options after SCENE),
 *                                  one reply line on stdout: ok | error CODE MESSAGE;
 *                                  EOF or `quit` ends it (exit 0). Start states it read or
 *                                  wrote are kept in memory, and the next call's simulation
 *                                  is made between calls (see serve_cache). A call with
 *                                  --defer-save keeps its end state instead of writing it;
 *                                  a later line `save STATE [--no-sync]` writes it (the
 *                                  coupler's accepted iteration at a checkpoint). The
 *                                  worker's accepted state: --state FILE sets it (the state
 *                                  read), --accept (the kept end state, the coupler's
 *                                  accepted step), --state - starts from it, `save STATE
 *                                  --accepted` writes it (docs/architecture.md 8, 10)
 *   flowsim --help | --version
 * Exit codes: 0 ok, 1 runtime failure, 2 bad input, 3 did not converge.
 */
#include "fs_couple.h"
#include "fs_model.h"
#include "fs_output.h"
#include "fs_production.h"
#include "fs_reference.h"
#include "fs_restart.h"
#include "fs_sim.h"
#include "fs_snap.h"
#include "common/fsutil.h"
#include "common/hugepage.h"
#include "common/json.h"
#include "common/scene.h"
#include "common/status.h"
#include "common/version.h"
#include "exchange/cmdline.h"
#include "exchange/summary.h"

#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static void usage(FILE *f)
{
    size_t n;
    const ex_opt *o = ex_flow_step_options(&n);
    fprintf(f,
        "usage: flowsim run SCENE --out DIR [--restart FILE] [--quiet]\n"
        "       flowsim check SCENE\n"
        "       flowsim step SCENE --to T_S --save STATE [OPTIONS]   (the coupler's call)\n"
        "       flowsim serve SCENE   (then step's options after SCENE, one call a line on stdin;\n"
        "                    replies ok | error CODE MESSAGE on stdout; EOF or quit ends it;\n"
        "                    --defer-save keeps the end state for a later line `save STATE [--no-sync]`;\n"
        "                    --accept makes it the accepted state, --state - starts from that,\n"
        "                    `save STATE --accepted` writes it)\n"
        "       flowsim --help | --version\n"
        "step's options (exchange/cmdline.h):\n");
    ex_opts_usage(f, o, n, "  ");
    fprintf(f,
        "\n"
        "Multiphase flow and heat in hydrate-bearing sediments (water, methane, heat; aqueous,\n"
        "gas, hydrate and ice phases; TOUGH+HYDRATE's eleven phase states), integral finite\n"
        "differences, fully implicit Newton-Raphson.\n"
        "DIR receives results.h5 (+ results.xmf), history.csv, steps.csv, restart.h5, summary.json.\n"
        "Exit codes: 0 ok, 1 runtime failure, 2 bad input, 3 did not converge.\n");
}

static int fail(int rc, const char *what)
{
    fprintf(stderr, "flowsim: %s%s%s\n", what ? what : "", what ? ": " : "", cm_error_msg());
    return cm_exit_code(rc);
}

/* A call's options: exchange/cmdline.h (the coupler builds them from the same table). */
typedef ex_flow_step step_args;

/* ---- serve: start states kept in memory, and fresh simulations made between calls ----
 *
 * A coupled step's iterations all start from the same accepted state, and the next step
 * starts from the state the last iteration wrote. `flowsim serve` keeps both in memory
 * (what fs_restart_read() takes from the file: fs_snap) keyed by the file's bytes: a call
 * whose --state file has exactly those bytes takes the state from memory instead of parsing
 * HDF5; any other file is read as `flowsim step` reads it. Keyed by content, never by name
 * or time (the coupler renames the written state into state/ when it accepts it).
 *
 * Each call still runs on a fresh fs_sim, as `flowsim step` does: a simulation kept from
 * the last call would carry what fs_sim's API cannot reset (the KLU factorisation whose
 * pivot order the next refactorisation reuses, the balance's cumulative throughput), and
 * the results would no longer be bit-identical to the process-per-call path. The next
 * call's fresh simulation (fs_sim_create + fs_sim_init: the KLU analysis, the Jacobian
 * pattern, the initial state) is made after the reply, while the coupler runs mechanics;
 * the call then only sets its start state (from memory or the file), applies the mechanics
 * update and steps. The state kept: fs_snap (fs_snap.h). */
typedef struct {
    char *bytes;        /* the state file's content (NULL: unused slot) */
    size_t len;
    fs_snap snap;
    fs_sim *sim;        /* snap applied to a fresh simulation (made at the entry's first use,
                           NULL before): the later uses copy it (fs_sim_reset), which spares
                           snap_apply's secondaries of every cell */
} serve_entry;

/* ---- serve: the warm start of a coupling iteration ----
 *
 * A coupled step's iterations all advance the same start state over the same interval,
 * with a porosity that changes by less each iteration. Cold, each iteration's Newton starts
 * from the start state and re-finds the step's sub-steps, cuts included (field-class3-rz:
 * ~26 Newton iterations a call, 6 a flow-only step). Warm, a call whose start state (the
 * PVs and phase states, bit for bit), start time, --to and --dt equal the last call's takes
 * the last call's sub-steps (their lengths) and starts each sub-step's Newton from the last
 * call's end state of that sub-step: the same equations, solved to the same tolerances
 * (fs_sim.h: every step's residual and balance), from a closer first iterate, at least one
 * Newton iteration each, its linear solver the last call's (KLU: that call's pivot order,
 * a refactorisation instead of a new factorisation with pivoting, which was 20 % of a
 * report-scene worker's instructions). Any failure of the warm path (a sub-step that does not converge,
 * a length that does not land as before) redoes the call cold from its start state, so the
 * warm start never makes a call fail. The answer differs from the cold one by what two
 * Newton solutions within tol_rel can differ by, far below the coupling tolerance
 * (tests/coupler/test_cp_warm.c).
 *
 * The plan applies only to the next coupling iteration of the same step (--step equal,
 * --iter one more than the plan's): so whether a call goes warm is fixed by the call's own
 * words, never by what else this worker happened to run before. Without that, a step
 * retried after a failed call (a mechanics worker killed, the same dt) started its
 * iteration 0 warm from the aborted attempt's last iteration, where the uninterrupted run
 * and a new worker start it cold: the history differed at round-off. With it, a retried
 * step, a restarted worker and a resumed run (iteration 0 of a step is always cold) repeat
 * the uninterrupted persistent run bit for bit (tests/coupler/test_cp_warm.c). `flowsim
 * step` (spawn workers) keeps no plan: a persistent run equals a spawn run within the
 * coupling tolerance, bit for bit only with HBSIM_FLOW_WARM=0 (the off switch;
 * tests/coupler/test_cp_workers.c). */
#define WARM_MAX_SUB 200
typedef struct {
    int valid, nsub;
    long step, iter;      /* the key: --step, --iter of the call that made the plan */
    double t0, to, dt_s;  /* the key: start time, --to, --dt */
    double *pv0;          /* n x FS_NEQ_MAX: the start state's PVs (key) */
    int *st0;             /* n: its phase states (key) */
    double *dt;           /* nsub: the sub-steps' lengths */
    double *pv;           /* nsub x n x FS_NEQ_MAX: their end PVs */
    int *st;              /* nsub x n: their end states */
    int cap;
    cm_linsolver *ls;     /* the linear solver of the call that made the plan (or NULL) */
} warm_plan;

static void warm_free(warm_plan *w)
{
    free(w->pv0); free(w->st0); free(w->dt); free(w->pv); free(w->st);
    cm_linsolver_free(w->ls);
    memset(w, 0, sizeof *w);
}

/* A new plan keyed by s's current state (before the mechanics import) and the call. */
static int warm_key(warm_plan *w, fs_sim *s, const step_args *a)
{
    int n = fs_sim_n_cells(s);
    memset(w, 0, sizeof *w);
    w->pv0 = malloc(sizeof(double) * (size_t)n * FS_NEQ_MAX);
    w->st0 = malloc(sizeof(int) * (size_t)n);
    if (!w->pv0 || !w->st0) { warm_free(w); CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
    memcpy(w->pv0, fs_sim_pv(s), sizeof(double) * (size_t)n * FS_NEQ_MAX);
    memcpy(w->st0, fs_sim_states(s), sizeof(int) * (size_t)n);
    w->t0 = fs_sim_time(s);
    w->to = a->to_s;
    w->dt_s = a->dt_s;
    w->step = a->step;
    w->iter = a->iter;
    return CM_OK;
}

/* Record s's just-accepted sub-step; a plan that cannot grow is left invalid. */
static void warm_record(warm_plan *w, fs_sim *s)
{
    if (!w->pv0 || w->nsub < 0) return;
    int n = fs_sim_n_cells(s);
    if (w->nsub == w->cap) {
        int cap = w->cap ? 2 * w->cap : 4;
        double *dt = cap <= WARM_MAX_SUB ? realloc(w->dt, sizeof(double) * (size_t)cap) : NULL;
        if (dt) w->dt = dt;
        double *pv = dt ? realloc(w->pv, sizeof(double) * (size_t)cap * (size_t)n * FS_NEQ_MAX) : NULL;
        if (pv) w->pv = pv;
        int *st = pv ? realloc(w->st, sizeof(int) * (size_t)cap * (size_t)n) : NULL;
        if (st) w->st = st;
        if (!st) { w->nsub = -1; return; } /* too many sub-steps, or no memory: no plan */
        w->cap = cap;
    }
    w->dt[w->nsub] = fs_sim_dt_last(s);
    memcpy(w->pv + (size_t)w->nsub * n * FS_NEQ_MAX, fs_sim_pv(s), sizeof(double) * (size_t)n * FS_NEQ_MAX);
    memcpy(w->st + (size_t)w->nsub * n, fs_sim_states(s), sizeof(int) * (size_t)n);
    w->nsub++;
}

/* The last call's plan applies to this call (s: its start state, before the import): the
 * next iteration of the plan's step, from the same start state, time, --to and --dt. */
static int warm_matches(const warm_plan *w, fs_sim *s, const step_args *a)
{
    int n = fs_sim_n_cells(s);
    return w->valid && w->nsub > 0 && a->step == w->step && a->iter == w->iter + 1 && w->t0 == fs_sim_time(s) &&
           w->to == a->to_s && w->dt_s == a->dt_s &&
           !memcmp(w->pv0, fs_sim_pv(s), sizeof(double) * (size_t)n * FS_NEQ_MAX) &&
           !memcmp(w->st0, fs_sim_states(s), sizeof(int) * (size_t)n);
}

/* The plan's sub-steps, each from its recorded end state; *ok = 0 (CM_OK) when one did not
 * converge or land as before (the caller redoes the call cold). Accepted sub-steps are
 * recorded in np and counted in prod. */
static int warm_steps(fs_sim *s, const warm_plan *w, fs_production *prod, warm_plan *np, int *ok)
{
    int n = fs_sim_n_cells(s);
    *ok = 0;
    for (int i = 0; i < w->nsub; i++) {
        fs_sim_set_time(s, fs_sim_time(s), w->dt[i]);
        /* Newton from the recorded end state (the secondaries once, there) */
        int rc = fs_sim_step_begin_from(s, w->pv + (size_t)i * n * FS_NEQ_MAX, w->st + (size_t)i * n);
        if (rc) { cm_error_clear(); return CM_OK; }
        if (fabs(fs_sim_dt(s) - w->dt[i]) > 1e-12 * w->dt[i]) { cm_error_clear(); return CM_OK; }
        int conv = 0;
        double norm = 0;
        rc = fs_sim_iterate(s, 1 << 30, &conv, &norm);
        if (rc || !conv) { cm_error_clear(); return CM_OK; } /* not converged, or a bad state: cold */
        if (prod) fs_production_step(prod, s);
        warm_record(np, s);
    }
    *ok = 1;
    return CM_OK;
}

/* [0]: the state the last call started from; [1]: the state it wrote */
typedef struct {
    serve_entry e[2];
    fs_sim *init;       /* fs_sim_create + fs_sim_init, made once: every call's simulation is
                           reset to it (fs_sim_reset), not made and initialised again */
#define N_SPARE 4
    fs_sim *spare[N_SPARE]; /* simulations of earlier calls, for reuse (or NULL) */
    fs_sim *kept;       /* the end state of the last call, when it deferred its save */
    /* the accepted state (the coupler's last accepted step), in memory: set by a call's
     * --state FILE (the state it read) or --accept (the kept end state), taken by --state -
     * and written by `save STATE --accepted`; its bytes are unused */
    serve_entry acc;
    int acc_on;
    const ex_xblock *pipe_in;   /* `--mech -`: the mech_to_flow block received with the line (not owned) */
    ex_xblock *pipe_out;        /* `--export -`: the flow_to_mech block to send before the reply */
    char *sum_text;             /* `--summary -`: the summary's text, sent first (exchange/cmdline.h) */
    size_t sum_len;
    long hits, misses, made, reused, saves;
    int warm_on;        /* unless HBSIM_FLOW_WARM = "0" */
    warm_plan plan;     /* the last call's sub-steps (warm start of the next iteration) */
    long warm_calls, warm_fallbacks;
} serve_cache;

static void sim_recycle(serve_cache *sc, fs_sim *s);

static void entry_free(serve_cache *sc, serve_entry *e)
{
    free(e->bytes);
    fs_snap_free(&e->snap);
    sim_recycle(sc, e->sim);
    memset(e, 0, sizeof *e);
}

/* A simulation no longer needed, kept for the next call's fresh_sim (or freed). */
static void sim_recycle(serve_cache *sc, fs_sim *s)
{
    if (!s) return;
    for (int i = 0; i < N_SPARE; i++)
        if (!sc->spare[i]) { sc->spare[i] = s; return; }
    fs_sim_free(s);
}

/* The scene's initial simulation, made once (serve: the first call, or between calls). */
static int init_sim(serve_cache *sc, const fs_model *m)
{
    if (sc->init) return CM_OK;
    int rc = fs_sim_create(m, &sc->init);
    if (!rc) rc = fs_sim_init(sc->init);
    if (rc) { fs_sim_free(sc->init); sc->init = NULL; }
    return rc;
}

/* A copy of `from` (fs_sim_reset's contract): a spare simulation reset to it, or a new one. */
static int sim_copy(serve_cache *sc, const fs_model *m, const fs_sim *from, fs_sim **out)
{
    fs_sim *s = NULL;
    int rc = CM_OK;
    for (int i = 0; !s && i < N_SPARE; i++)
        if (sc->spare[i]) { s = sc->spare[i]; sc->spare[i] = NULL; sc->reused++; }
    if (!s) { rc = fs_sim_create(m, &s); sc->made++; }
    if (!rc) rc = fs_sim_reset(s, from);
    if (rc) { fs_sim_free(s); s = NULL; }
    *out = s;
    return rc;
}

/* A fresh simulation holding sn (NULL: the scene's initial state): a spare one reset to
 * the initial one (a copy of its arrays: per call, the Jacobian pattern, the solver's
 * analysis and the initial state were 20 % of a report-scene worker's instructions), as
 * `flowsim step` would make it (fs_sim_reset's contract). */
static int fresh_sim(serve_cache *sc, const fs_model *m, const fs_snap *sn, fs_sim **out)
{
    fs_sim *s = NULL;
    int rc = init_sim(sc, m);
    if (!rc) rc = sim_copy(sc, m, sc->init, &s);
    if (!rc && sn) rc = fs_snap_apply(sn, s);
    if (rc) { fs_sim_free(s); s = NULL; }
    *out = s;
    return rc;
}

/* s's state (what a restart file of it holds) becomes the accepted state. */
static int acc_set(serve_cache *sc, fs_sim *s)
{
    entry_free(sc, &sc->acc);
    sc->acc_on = 0;
    CM_TRY(fs_snap_take(s, &sc->acc.snap));
    sc->acc_on = 1;
    return CM_OK;
}

/* A simulation holding the accepted state (`--state -`), made as a cache hit's is: a copy
 * of one made from its values (what fs_restart_read() of its file gives: snap_take). */
static int acc_start(serve_cache *sc, const fs_model *m, fs_sim **out)
{
    *out = NULL;
    if (!sc->acc_on)
        CM_FAIL(CM_ERR_INPUT, "--state -: no accepted state in memory (a call's --state FILE, --accept or a `save` "
                "keeps one)");
    if (!sc->acc.sim) CM_TRY(fresh_sim(sc, m, &sc->acc.snap, &sc->acc.sim));
    return sim_copy(sc, m, sc->acc.sim, out);
}

/* The simulation a call starts on: from the cache when the state file's bytes are known
 * (*used = the entry), else as `flowsim step` makes it (*fresh_entry: the file's bytes and
 * state, for the cache, when the file did not change while it was read). *t_io: plus the
 * time spent reading the file (the summary's wall_io_s; the simulation's copy is not). */
static int serve_start(serve_cache *sc, const fs_model *m, const char *state_in, fs_sim **out, int *used,
                       serve_entry *fresh_entry, double *t_io)
{
    *used = -1;
    memset(fresh_entry, 0, sizeof *fresh_entry);
    char *b = NULL;
    size_t len = 0;
    double t0 = cm_wall_s();
    if (cm_read_file(state_in, &b, &len) != CM_OK) b = NULL; /* fs_restart_read() says why */
    *t_io += cm_wall_s() - t0;
    cm_error_clear();
    for (int i = 0; b && i < 2; i++) {
        serve_entry *e = &sc->e[i];
        if (!e->bytes || e->len != len || memcmp(e->bytes, b, len) != 0) continue;
        free(b);
        *used = i;
        sc->hits++;
        if (!e->sim) CM_TRY(fresh_sim(sc, m, &e->snap, &e->sim));
        return sim_copy(sc, m, e->sim, out);
    }
    sc->misses++;
    int rc = fresh_sim(sc, m, NULL, out);
    t0 = cm_wall_s();
    if (!rc) rc = fs_restart_read(state_in, *out);
    char *b2 = NULL;
    size_t len2 = 0;
    int same = !rc && b && cm_read_file(state_in, &b2, &len2) == CM_OK && len2 == len && memcmp(b, b2, len) == 0;
    *t_io += cm_wall_s() - t0;
    if (same && fs_snap_take(*out, &fresh_entry->snap) == CM_OK) {
        fresh_entry->bytes = b;
        fresh_entry->len = len;
        b = NULL;
    }
    if (!rc) cm_error_clear();
    free(b);
    free(b2);
    return rc;
}

/* Between calls (the coupler runs mechanics meanwhile): the initial simulation and a
 * spare one, so that no call makes them. */
static void serve_prepare(serve_cache *sc, const fs_model *m)
{
    int rc = init_sim(sc, m), any = 0;
    for (int i = 0; i < N_SPARE; i++) any |= sc->spare[i] != NULL;
    if (!rc && !any) {
        fs_sim *s = NULL;
        rc = fs_sim_create(m, &s);
        if (!rc) { sc->spare[0] = s; sc->made++; }
    }
    cm_error_clear();
}

/* The coupler's call (see usage). Exit codes as for run. sc: serve's cache (or NULL);
 * fault: the program's fault-injection table (common/fault.h; NULL: none). */
static int cmd_step(fs_model *m, const step_args *a, serve_cache *sc, cm_fault *fault)
{
    double t0 = cm_wall_s();
    /* of the call's wall time, reading and writing files (the summary's wall_io_s): the
     * coupler reports it as io and the rest outside Newton as set-up and encoding, not io */
    double t_io = 0, ti;
    const cm_io io = {!a->no_sync, fault}; /* --no-sync: candidates, published by rename */
    fs_sim *s = NULL;
    int rc, used = -1;
    serve_entry start, wrote;
    memset(&start, 0, sizeof start);
    memset(&wrote, 0, sizeof wrote);
    int keep = 0;
    rc = CM_OK;
    if (sc && a->accept) { /* the coupler accepted the step the last call ended */
        if (!sc->kept) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "--accept: no state kept (the last call "
                                            "did not pass --defer-save, failed, or a `save` took it)");
        else rc = acc_set(sc, sc->kept);
    }
    if (sc) { sim_recycle(sc, sc->kept); sc->kept = NULL; } /* a `save` writes this call's state or none */
    if (rc) { /* nothing to start on */
    } else if (sc && a->state && !strcmp(a->state, "-")) rc = acc_start(sc, m, &s);
    else if (sc && a->state) {
        rc = serve_start(sc, m, a->state, &s, &used, &start, &t_io);
        if (!rc) rc = acc_set(sc, s); /* the state the coupler names is the accepted one from now on */
    } else if (sc) rc = fresh_sim(sc, m, NULL, &s);
    else {
        rc = fs_sim_create(m, &s);
        if (!rc) rc = fs_sim_init(s);
        ti = cm_wall_s();
        if (!rc && a->state) rc = fs_restart_read(a->state, s);
        t_io += cm_wall_s() - ti;
    }
    if (!rc && a->dt_s > 0) fs_sim_set_time(s, fs_sim_time(s), a->dt_s);
    /* the call's production account (fs_production.h), from the state it starts from and
     * before the import, so that a coupled run's per-call figures add up over its steps:
     * each call's start is the state the previous accepted call ended with */
    fs_production *prod = NULL;
    /* serve, a whole-step call: the warm start (warm_plan above) when the last call's plan
     * applies, keyed by this start state; snap0 for a cold redo */
    warm_plan np;
    memset(&np, 0, sizeof np);
    fs_snap snap0;
    memset(&snap0, 0, sizeof snap0);
    int warm = 0, want_plan = !rc && sc && sc->warm_on && a->newton <= 0;
    if (want_plan && warm_key(&np, s, a) != CM_OK) { want_plan = 0; cm_error_clear(); }
    if (want_plan && warm_matches(&sc->plan, s, a)) {
        warm = fs_snap_take(s, &snap0) == CM_OK;
        cm_error_clear();
        /* the last call's solver; the plan keeps s's fresh one for this call's end */
        if (warm && sc->plan.ls) sc->plan.ls = fs_sim_swap_solver(s, sc->plan.ls);
    }
    if (!rc && fs_production_reported(m)) rc = fs_production_create(s, &prod);
    int jac = a->scheme && !strcmp(a->scheme, "jacobian");
    /* `-`: flowsim serve's in-memory exchange (exchange/xblock.h, frames of exchange/cmdline.h) */
    if (!rc && a->mech && !strcmp(a->mech, "-")) {
        if (sc && sc->pipe_in) rc = fs_couple_import_block(s, sc->pipe_in, "the coupler's mech_to_flow frame", jac);
        else rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "--mech -: takes the block flowsim serve received "
                                  "with the line (a frame), and there is none");
    } else if (!rc && a->mech) {
        ti = cm_wall_s();
        rc = fs_couple_import(s, a->mech, jac);
        t_io += cm_wall_s() - ti;
    }
    fs_counters k0 = rc ? (fs_counters){0} : *fs_sim_counters(s);
    double t_start = rc ? 0 : fs_sim_time(s);
    int converged = 1, iters_step = 0;
    double norm = 0;
    if (!rc && a->newton > 0) { /* one step, a few iterations at a time */
        fs_sim_set_stop(s, a->to_s);
        fs_sim_set_output_landing(s, 0);
        fs_sim_set_time(s, t_start, a->to_s - t_start); /* the one step ends at --to */
        rc = fs_sim_step_begin(s);
        ti = cm_wall_s();
        if (!rc && a->iterate) rc = fs_restart_read_iterate(a->iterate, s, &iters_step);
        t_io += cm_wall_s() - ti;
        if (!rc) k0 = *fs_sim_counters(s);
        if (!rc) rc = fs_sim_iterate(s, (int)a->newton, &converged, &norm);
        if (!rc && converged && prod) fs_production_step(prod, s);
        iters_step += (int)(fs_sim_counters(s)->newton - k0.newton);
        if (!rc && converged && fs_sim_time(s) < a->to_s * (1 - 1e-12))
            rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT,
                                 "--newton: the step from t = %.9g s ends at %.9g s, not at --to %.9g s",
                                 t_start, fs_sim_time(s), a->to_s);
        ti = cm_wall_s();
        if (!rc && !converged) rc = fs_restart_write_iterate(a->save, s, iters_step, &io);
        else if (!rc) rc = fs_restart_write(a->save, s, &io);
        t_io += cm_wall_s() - ti;
    } else if (!rc) {
        fs_sim_set_stop(s, a->to_s);
        if (warm) {
            int ok = 0;
            sc->warm_calls++;
            rc = warm_steps(s, &sc->plan, prod, &np, &ok);
            if (!rc && !ok) {
                /* cold from the start state: a fresh simulation, account and import; the
                 * warm attempt's Newton work stays in the counters */
                fs_counters kw = *fs_sim_counters(s);
                sc->warm_fallbacks++;
                np.nsub = 0;
                fs_production_free(prod);
                prod = NULL;
                sim_recycle(sc, s);
                s = NULL;
                rc = fresh_sim(sc, m, &snap0, &s);
                if (!rc && a->dt_s > 0) fs_sim_set_time(s, fs_sim_time(s), a->dt_s);
                if (!rc && fs_production_reported(m)) rc = fs_production_create(s, &prod);
                if (!rc && a->mech && !strcmp(a->mech, "-"))
                    rc = fs_couple_import_block(s, sc->pipe_in, "the coupler's mech_to_flow frame", jac);
                else if (!rc && a->mech) rc = fs_couple_import(s, a->mech, jac);
                if (!rc) {
                    fs_counters k = *fs_sim_counters(s);
                    k.newton += kw.newton - k0.newton;
                    k.wall_newton_s += kw.wall_newton_s - k0.wall_newton_s;
                    k.wall_linear_s += kw.wall_linear_s - k0.wall_linear_s;
                    k.wall_jacobian_s += kw.wall_jacobian_s - k0.wall_jacobian_s;
                    fs_sim_set_counters(s, &k);
                    fs_sim_set_stop(s, a->to_s);
                }
            }
        }
        while (!rc && fs_sim_time(s) < a->to_s * (1 - 1e-12)) {
            rc = fs_sim_step(s);
            if (!rc && prod) fs_production_step(prod, s);
            if (!rc && want_plan) warm_record(&np, s);
        }
        if (sc) { /* this call's sub-steps and its solver, for the next iteration of the same step */
            cm_linsolver *spare = sc->plan.ls;
            sc->plan.ls = NULL;
            warm_free(&sc->plan);
            if (!rc && want_plan && np.nsub > 0) {
                np.ls = fs_sim_swap_solver(s, spare); /* s solves no more in this call */
                sc->plan = np;
                sc->plan.valid = 1;
                memset(&np, 0, sizeof np);
            } else cm_linsolver_free(spare);
        }
        keep = !rc && sc && a->defer_save;
        ti = cm_wall_s();
        if (!rc && !keep) rc = fs_restart_write(a->save, s, &io);
        /* serve: the state just written, keyed by the bytes now in the file (the coupler
         * renames it only after the reply) */
        int rd = !rc && !keep && sc ? cm_read_file(a->save, &wrote.bytes, &wrote.len) : CM_OK;
        t_io += cm_wall_s() - ti;
        if (!rc && !keep && sc && (rd != CM_OK || fs_snap_take(s, &wrote.snap) != CM_OK)) {
            entry_free(sc, &wrote);
            cm_error_clear();
        }
    }
    if (!rc && a->export_path) {
        fs_couple_tag tag = {a->step, (int)a->iter, a->scheme ? a->scheme : "none", fs_sim_time(s) - t_start};
        if (strcmp(a->export_path, "-") != 0) {
            ti = cm_wall_s();
            rc = fs_couple_export(s, a->export_path, &tag, &io);
            t_io += cm_wall_s() - ti;
        } else if (sc) { ex_xblock_free(sc->pipe_out); sc->pipe_out = NULL; rc = fs_couple_export_block(s, &tag, &sc->pipe_out); }
        else rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "--export -: only in flowsim serve");
    }
    if (a->summary && s) {
        const fs_counters *k = fs_sim_counters(s);
        cm_json *j;
        if (cm_json_create(&j) == CM_OK) {
            ex_summary_begin(j, "flowsim", rc, cm_error_msg()); /* exchange/summary.c: the schema */
            cm_json_num(j, "time_s", fs_sim_time(s));
            cm_json_num(j, "dt_next_s", fs_sim_dt(s));
            cm_json_int(j, "steps", k->steps - k0.steps);
            cm_json_int(j, "newton_iterations", k->newton - k0.newton);
            cm_json_int(j, "dt_cuts", k->cuts - k0.cuts);
            if (a->newton > 0) { /* the per-iteration call: where the step stands */
                cm_json_bool(j, "converged", converged);
                cm_json_int(j, "newton_iterations_step", iters_step);
                cm_json_num(j, "residual_norm", norm);
            }
            cm_json_num(j, "wall_s", cm_wall_s() - t0);
            cm_json_num(j, "wall_flow_s", k->wall_newton_s - k0.wall_newton_s);
            cm_json_num(j, "wall_io_s", t_io);
            cm_json_begin_object(j, "balance_rel");
            for (int q = 0; q < m->neq; q++) cm_json_num(j, fs_equation_name(m, q), k->balance_step_worst[q]);
            cm_json_end_object(j);
            if (prod && !rc && converged) fs_production_json(prod, j); /* this call's figures */
            char msg[2048];
            snprintf(msg, sizeof msg, "%s", cm_error_msg());
            int wr;
            if (strcmp(a->summary, "-") != 0) wr = ex_summary_publish(j, a->summary, &io);
            else if (sc) {  /* `--summary -` (serve): the text goes on the reply channel */
                free(sc->sum_text);
                sc->sum_text = NULL;
                wr = ex_summary_publish_text(j, "the step's summary", &sc->sum_text, &sc->sum_len);
            }
            else wr = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "--summary -: only in flowsim serve");
            cm_json_free(j);
            if (!rc && wr) rc = wr;
            else if (rc) cm_error_set_at(__FILE__, __LINE__, rc, "%s", msg);
        }
    }
    warm_free(&np);
    fs_snap_free(&snap0);
    fs_production_free(prod);
    if (keep && !rc) sc->kept = s;
    else if (sc) sim_recycle(sc, s);
    else fs_sim_free(s);
    if (sc) {
        /* keep the state this call started from and the one it wrote (older ones after a
         * failed call), two at most */
        if (rc) entry_free(sc, &wrote);
        serve_entry cand[4] = {start, wrote, sc->e[0], sc->e[1]};
        if (used >= 0) { cand[0] = sc->e[used]; cand[2 + used] = start; } /* start is empty then */
        memset(sc->e, 0, sizeof sc->e);
        int k = 0;
        for (int i = 0; i < 4; i++) {
            if (cand[i].bytes && k < 2) sc->e[k++] = cand[i];
            else entry_free(sc, &cand[i]);
        }
    }
    return rc;
}

/* run's and check's words after the command: SCENE, --out DIR, --restart FILE, --quiet.
 * Returns -1 to go on, else the exit code (0: --help). */
static int parse_run_args(int argc, char **argv, int i0, const char **scene, const char **outdir,
                          const char **restart, int *quiet)
{
    for (int i = i0; i < argc; i++) {
        if (!strcmp(argv[i], "--out") && i + 1 < argc) *outdir = argv[++i];
        else if (!strcmp(argv[i], "--restart") && i + 1 < argc) *restart = argv[++i];
        else if (!strcmp(argv[i], "--quiet")) *quiet = 1;
        else if (!strcmp(argv[i], "--help")) { usage(stdout); return 0; }
        else if (argv[i][0] == '-') { fprintf(stderr, "flowsim: unknown option %s\n", argv[i]); usage(stderr); return 2; }
        else if (!*scene) *scene = argv[i];
        else { fprintf(stderr, "flowsim: unexpected argument %s\n", argv[i]); return 2; }
    }
    return -1;
}

/* `save STATE [--no-sync]`: write the state the last call kept (--defer-save), as that call
 * would have written it; the file's bytes become a cached start state, and the state stays
 * kept for the next call's --accept. `save STATE --accepted`: write the accepted state. */
static void serve_save(const fs_model *m, serve_cache *sc, int argc, char **argv, FILE *out, cm_fault *fault)
{
    ex_flow_save sv;
    if (ex_flow_save_parse(argc, argv, &sv) != CM_OK) { ex_serve_reply(out, 2, cm_error_msg()); return; }
    const cm_io io = {!sv.no_sync, fault};
    if (sv.accepted) { /* the accepted state, as a restart of it would hold it */
        int rc = sc->acc_on ? CM_OK : cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "save --accepted: no accepted "
                                                      "state in memory");
        if (!rc && !sc->acc.sim) rc = fresh_sim(sc, m, &sc->acc.snap, &sc->acc.sim);
        if (!rc) rc = fs_restart_write(sv.state, sc->acc.sim, &io);
        if (rc) { int ec = fail(rc, "save"); ex_serve_reply(out, ec, cm_error_msg()); return; }
        sc->saves++;
        ex_serve_reply(out, 0, NULL);
        return;
    }
    if (!sc->kept) { ex_serve_reply(out, 2, "no state kept (the last call did not pass --defer-save, or failed)"); return; }
    int rc = fs_restart_write(sv.state, sc->kept, &io);
    if (rc) {
        int ec = fail(rc, "save");
        ex_serve_reply(out, ec, cm_error_msg());
        return;
    }
    serve_entry w;
    memset(&w, 0, sizeof w);
    if (cm_read_file(sv.state, &w.bytes, &w.len) == CM_OK && fs_snap_take(sc->kept, &w.snap) == CM_OK) {
        entry_free(sc, &sc->e[1]); /* e[0]: the state the step's iterations started from */
        sc->e[1] = w;
    } else entry_free(sc, &w);
    cm_error_clear();
    /* still kept: the coupler accepts it with its next call (--accept), or drops it (a step
     * that failed after the save: the next call starts from the accepted state) */
    sc->saves++;
    ex_serve_reply(out, 0, NULL);
}

/* One line of `serve`: the arguments of `step` after the scene (exchange/cmdline.h), or
 * `save STATE [--no-sync]`. Answers on out; why a line was refused goes to the log. */
static void serve_line(fs_model *m, serve_cache *sc, char *line, FILE *out, cm_fault *fault, const char *frame,
                       size_t frame_len)
{
    const double t_req = cm_wall_s(); /* the call's whole time here, for the reply (exchange/cmdline.h) */
    char *argv[64];
    int argc = 0;
    if (ex_serve_split(line, argv, 64, &argc) != CM_OK) { ex_serve_reply(out, 2, "too many arguments"); return; }
    if (argc > 0 && !strcmp(argv[0], "save")) { serve_save(m, sc, argc, argv, out, fault); return; }
    step_args sa;
    if (ex_flow_step_parse(argc, argv, 0, &sa) != CM_OK) {
        fprintf(stderr, "flowsim: %s\n", cm_error_msg());
        ex_serve_reply(out, 2, "bad command line (see the worker's log)");
        return;
    }
    ex_xblock *in = NULL;
    if (frame && ex_xblock_decode(frame, frame_len, "flowsim serve: the frame received", &in) != CM_OK) {
        ex_serve_reply(out, 2, cm_error_msg()); /* a damaged message is refused (bad input), never trusted */
        return;
    }
    sc->pipe_in = in;
    int rc = cmd_step(m, &sa, sc, fault);
    sc->pipe_in = NULL;
    ex_xblock_free(in);
    ex_xblock *xo = sc->pipe_out;
    sc->pipe_out = NULL;
    if (sc->sum_text) { /* `--summary -`: first, a failed call's too */
        int src = ex_serve_summary_write(out, sc->sum_text, sc->sum_len);
        if (!rc) rc = src;
        free(sc->sum_text);
        sc->sum_text = NULL;
    }
    if (!rc && xo) { /* `--export -`: the block goes before the reply */
        char *eb = NULL;
        size_t el = 0;
        rc = ex_xblock_encode(xo, &eb, &el);
        if (!rc) rc = ex_serve_frame_write(out, eb, el);
        free(eb);
    }
    ex_xblock_free(xo);
    if (!rc) { ex_serve_reply_ok(out, cm_wall_s() - t_req); return; }
    int ec = fail(rc, "step");
    ex_serve_reply(out, ec, cm_error_msg());
}

/* `flowsim serve SCENE`: the scene once, then one step command a line on stdin, one reply
 * line (ok | error CODE MESSAGE) on stdout; EOF or `quit` ends it. Anything else the
 * program prints to stdout goes to stderr, so the reply channel carries replies only. */
static int cmd_serve(fs_model *m, cm_fault *fault)
{
    int fd = dup(1);
    FILE *out = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!out || dup2(2, 1) < 0) { fprintf(stderr, "flowsim serve: cannot set up the reply channel\n"); return 1; }
    /* a reply (summary, frame, line) leaves in one write at the flush, not in 4 kB pieces
     * (a socket's default stdio buffer), each a wake-up of the coupler. The buffer is given:
     * glibc's setvbuf with a NULL buffer keeps the default size (st_blksize, 4096 on a
     * socket) whatever size is asked (strace: a mechsim reply in two write()s) */
    const size_t obuf_len = (size_t)1 << 16;
    char *obuf = malloc(obuf_len);
    if (obuf) setvbuf(out, obuf, _IOFBF, obuf_len);
    /* and a request (line and frame, sent in one write by the coupler) arrives in one read():
     * stdin's default buffer on a socket is 4 KiB too, less than a 60-cell flow_to_mech frame
     * (strace: flowsim serve 2 reads a call) */
    char *ibuf = malloc(obuf_len);
    if (ibuf) setvbuf(stdin, ibuf, _IOFBF, obuf_len);
    serve_cache sc;
    memset(&sc, 0, sizeof sc);
    const char *ew = getenv("HBSIM_FLOW_WARM");
    sc.warm_on = !(ew && !strcmp(ew, "0")); /* the off switch: see the warm start's comment above */
    char line[16384];
    char *frame = NULL; /* the last frame received, for the next line only */
    size_t frame_len = 0;
    for (;;) {
        /* a frame (exchange/cmdline.h) is the block the next line's `--mech -` takes */
        int rq = ex_serve_read_request(stdin, line, sizeof line, &frame, &frame_len);
        if (rq == EX_SERVE_END) break;
        if (rq == EX_SERVE_LOST) {
            fprintf(stderr, "flowsim serve: a bad frame line or a frame cut short: the channel is lost\n");
            break;
        }
        size_t l = strlen(line);
        if (rq == EX_SERVE_TOO_LONG) {
            fprintf(out, "error 2 line too long\n");
        } else if (!strcmp(line, "quit\n") || !strcmp(line, "quit")) break;
        else if (strspn(line, " \t\r\n") == l) continue;
        else {
            serve_line(m, &sc, line, out, fault, frame, frame_len);
            free(frame);
            frame = NULL;
            fflush(stderr);
            fflush(out);
            serve_prepare(&sc, m); /* after the reply: the coupler runs mechanics meanwhile */
            continue;
        }
        fflush(stderr);
        fflush(out);
    }
    fclose(out);
    free(obuf); /* after the fclose that flushed it */
    fclose(stdin);   /* nothing more is read; then its buffer can go */
    free(ibuf);
    free(frame);
    fprintf(stderr, "flowsim serve: start states from memory %ld times, read %ld times; %ld simulations made, reused %ld times; %ld deferred saves\n",
            sc.hits, sc.misses, sc.made, sc.reused, sc.saves);
    fprintf(stderr, "flowsim serve: warm start %s: %ld calls warm, %ld of them redone cold\n", sc.warm_on ? "on" : "off",
            sc.warm_calls, sc.warm_fallbacks);
    warm_free(&sc.plan);
    for (int i = 0; i < 2; i++) entry_free(&sc, &sc.e[i]);
    entry_free(&sc, &sc.acc);
    fs_sim_free(sc.init);
    for (int i = 0; i < N_SPARE; i++) fs_sim_free(sc.spare[i]);
    fs_sim_free(sc.kept);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) { usage(stderr); return 2; }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) { usage(stdout); return 0; }
    if (!strcmp(argv[1], "--version")) { char v[256]; puts(cm_version_string("flowsim", v, sizeof v)); return 0; }
    /* the long-lived commands on huge pages (common/hugepage.h): bench-3d-30's Newton loop
     * 0.104-0.106 -> 0.097-0.101 s an iteration, user CPU 1.55-1.59 -> 1.33-1.38 s (four
     * pairs side by side, load ~1.7); not step, a coupling call of its own process */
    if (!strcmp(argv[1], "run") || !strcmp(argv[1], "serve")) cm_hugepage_reexec(argv);
    const char *cmd = argv[1], *scene = NULL, *outdir = NULL, *restart = NULL;
    int quiet = 0;
    step_args sa;
    ex_flow_step_init(&sa);
    for (int i = 2; i < argc; i++) if (!strcmp(argv[i], "--help")) { usage(stdout); return 0; }
    if (!strcmp(cmd, "step")) {
        /* exchange/cmdline.h: the table the coupler builds the call from */
        if (ex_flow_step_parse(argc - 2, argv + 2, 1, &sa) != CM_OK) {
            fprintf(stderr, "flowsim: %s\n", cm_error_msg());
            return 2;
        }
        scene = sa.scene;
    } else {
        int ec = parse_run_args(argc, argv, 2, &scene, &outdir, &restart, &quiet);
        if (ec >= 0) return ec;
    }
    if (strcmp(cmd, "run") && strcmp(cmd, "check") && strcmp(cmd, "step") && strcmp(cmd, "serve")) { fprintf(stderr, "flowsim: unknown command '%s'\n", cmd); usage(stderr); return 2; }
    if (!scene) { fprintf(stderr, "flowsim: %s needs a SCENE file\n", cmd); return 2; }
    if (!strcmp(cmd, "run") && !outdir) { fprintf(stderr, "flowsim: run needs --out DIR\n"); return 2; }
    double t0 = cm_wall_s();
    /* the program's fault-injection table (tests), read once: HBSIM_FAULT (common/fault.h) */
    cm_fault *fault = cm_fault_from_env();
    const cm_io io = {1, fault};
    cm_scene *sc = NULL;
    int rc = cm_scene_load(scene, &sc);
    if (rc) return fail(rc, NULL);
    fs_model *m = NULL;
    rc = fs_model_from_scene(sc, &m);
    fs_reference *ref = NULL;
    if (!rc) rc = fs_reference_from_scene(m, sc, &ref);
    if (!rc) {
        /* sections the coupler and mechsim own are theirs to validate */
        static const char *const owned[] = {"reference", NULL};
        rc = cm_scene_check_unread(sc, owned);
    }
    if (rc) { fs_reference_free(ref); fs_model_free(m); cm_scene_free(sc); return fail(rc, NULL); }
    if (!strcmp(cmd, "step")) {
        rc = cmd_step(m, &sa, NULL, fault);
        fs_reference_free(ref); fs_model_free(m); cm_scene_free(sc);
        if (rc) return fail(rc, "step");
        return 0;
    }
    if (!strcmp(cmd, "serve")) {
        rc = cmd_serve(m, fault);
        fs_reference_free(ref); fs_model_free(m); cm_scene_free(sc);
        return rc;
    }
    if (!strcmp(cmd, "check")) {
        printf("%s: ok (%d cells, %d equations, heat %s, hydrate %s, ice %s)\n", scene, m->n_cells, m->neq,
               m->heat ? "on" : "off", m->hydrate == 2 ? "kinetic" : m->hydrate ? "equilibrium" : "off", m->ice ? "on" : "off");
        fs_reference_free(ref); fs_model_free(m); cm_scene_free(sc);
        return 0;
    }
    fs_sim *s = NULL;
    fs_output *o = NULL;
    rc = fs_sim_create(m, &s);
    if (!rc) rc = fs_sim_init(s);
    if (!rc && restart) rc = fs_restart_read(restart, s);
    if (!rc) rc = fs_output_create(m, outdir, &io, &o);
    if (rc) { fs_output_free(o); fs_sim_free(s); fs_reference_free(ref); fs_model_free(m); cm_scene_free(sc); return fail(rc, NULL); }
    if (!quiet)
        fprintf(stderr, "flowsim: %s: %d cells, %d equations, heat %s, hydrate %s, ice %s\n", m->scene_name,
                m->n_cells, m->neq, m->heat ? "on" : "off", m->hydrate == 2 ? "kinetic" : m->hydrate ? "equilibrium" : "off", m->ice ? "on" : "off");
    rc = fs_output_fields(o, s);
    double next_report = cm_wall_s();
    while (!rc && fs_sim_time(s) < m->t_end_s * (1 - 1e-12)) {
        if (fs_sim_counters(s)->steps >= m->max_steps) {
            rc = cm_error_set_at(__FILE__, __LINE__, CM_NOT_CONVERGED, "reached max_steps = %ld", m->max_steps);
            break;
        }
        long sw0 = fs_sim_counters(s)->switches;
        rc = fs_sim_step(s);
        if (rc) break;
        rc = fs_output_step(o, s);
        const fs_counters *k = fs_sim_counters(s);
        if (!quiet && (cm_wall_s() >= next_report || k->switches != sw0)) {
            fprintf(stderr, "  step %6ld  t = %12.6g s  dt = %10.4g s  newton %6ld  cuts %4ld  switches %+ld\n",
                    k->steps, fs_sim_time(s), fs_sim_dt(s), k->newton, k->cuts, k->switches - sw0);
            next_report = cm_wall_s() + 1.0;
        }
        /* output times */
        for (int i = 0; i < m->n_out; i++)
            if (fabs(m->out_times[i] - fs_sim_time(s)) <= 1e-9 * m->out_times[i] && fs_sim_time(s) < m->t_end_s * (1 - 1e-12))
                rc = fs_output_fields(o, s);
        if (!rc && m->out_every > 0 && k->steps % m->out_every == 0 && fs_sim_time(s) < m->t_end_s * (1 - 1e-12))
            rc = fs_output_fields(o, s);
    }
    int rc_run = rc;
    char msg[2048];
    snprintf(msg, sizeof msg, "%s", rc_run ? cm_error_msg() : "");
    rc = fs_output_fields(o, s); /* the last accepted state, also after a failure */
    if (!rc && ref) rc = fs_reference_compare(ref, s, o, quiet);
    if (rc && !rc_run) { rc_run = rc; snprintf(msg, sizeof msg, "%s", cm_error_msg()); }
    int rc_fin = fs_output_finish(o, s, rc_run, msg, cm_wall_s() - t0);
    if (!quiet && fs_output_production(o) && fs_production_reported(m)) fs_production_print(fs_output_production(o), stderr);
    fs_output_free(o);
    const fs_counters *k = fs_sim_counters(s);
    if (!quiet || rc_run) {
        fprintf(stderr, "flowsim: %s at t = %.6g s: %ld steps, %ld Newton iterations, %ld cuts, wall %.3f s, balance (worst step)",
                rc_run ? "FAILED" : "done", fs_sim_time(s), k->steps, k->newton, k->cuts, cm_wall_s() - t0);
        for (int q = 0; q < m->neq; q++) fprintf(stderr, " %s %.2e", fs_equation_name(m, q), k->balance_step_worst[q]);
        fprintf(stderr, "\n");
    }
    fs_sim_free(s);
    fs_reference_free(ref);
    fs_model_free(m);
    cm_scene_free(sc);
    if (rc_run) { fprintf(stderr, "flowsim: %s\n", msg); return cm_exit_code(rc_run); }
    if (rc_fin) return fail(rc_fin, "writing results");
    return 0;
}
