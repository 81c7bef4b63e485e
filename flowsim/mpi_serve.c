/* mpi_serve.c - flowsim serve under MPI (see mpi_serve.h); the call is main.c's cmd_step
 * (whole steps) with the parallel step. */
#include "flowsim/mpi_serve.h"
#include "flowsim/fs_couple.h"
#include "flowsim/fs_production.h"
#include "flowsim/fs_restart.h"
#include "flowsim/fs_sim.h"
#include "flowsim/fs_sim_parts.h"
#include "flowsim/fs_snap.h"
#include "flowsim/mpi_part.h"
#include "flowsim/mpi_sim.h"
#include "exchange/cmdline.h"
#include "exchange/summary.h"
#include "exchange/xblock.h"
#include "common/fault.h"
#include "common/fsutil.h"
#include "common/mpi_bcast.h"
#include "common/json.h"
#include "common/status.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct {
    MPI_Comm comm;
    int rank;
    double rtol;
    fs_model *m;
    fs_mpi_part p;
    cm_fault *fault;
    fs_sim *kept;       /* rank 0: the end state of the last call, when it deferred its save */
    int kept_any;       /* every rank: whether rank 0 keeps one */
    /* every rank: the accepted state (the coupler's last accepted step; flowsim/main.c's
     * serve_cache.acc), whole on every rank, as a --state file read by every rank gives it:
     * set by a call's --state FILE (the state read) or --accept (rank 0's kept end state,
     * broadcast), taken by --state -, written by rank 0 for `save STATE --accepted` */
    fs_snap acc;
    int acc_on;
    const ex_xblock *pipe_in; /* `--mech -`: the mech_to_flow frame of the line, every rank's copy (not owned) */
    char *pipe_out;     /* rank 0, `--export -`: the flow_to_mech block encoded, sent before the reply */
    size_t pipe_out_len;
    char *sum_text;     /* rank 0, `--summary -`: the call's summary text, sent first (a failed call's too) */
    size_t sum_len;
    long calls, saves, frames_in, frames_out;
} serve_ctx;

/* The owned cells' PVs, states and secondaries into rank 0's arrays (its whole state then
 * is the partition's, bit for bit: the owners' values). */
static int gather_state(serve_ctx *c, fs_sim *s)
{
    const fs_mpi_part *p = &c->p;
    int *cnt = malloc(sizeof(int) * 2 * (size_t)p->size);
    if (!cnt) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    int *dsp = cnt + p->size, rc = CM_OK;
    struct { void *v; size_t per; } arr[3] = {{fs_sim_pv(s), sizeof(double) * FS_NEQ_MAX},
                                             {fs_sim_states(s), sizeof(int)},
                                             {fs_sim_part_secs(s), sizeof(fs_sec)}};
    for (int a = 0; a < 3 && rc == CM_OK; a++) {
        size_t per = arr[a].per;
        if ((double)per * p->n > 2147483647.0) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT,
            "%d cells: the state gather's byte counts exceed an int", p->n); break; }
        for (int r = 0; r < p->size; r++) {
            int r0, r1;
            fs_mpi_part_range(p, r, &r0, &r1);
            cnt[r] = (int)(per * (size_t)(r1 - r0));
            dsp[r] = (int)(per * (size_t)r0);
        }
        char *base = arr[a].v;
        int e = p->rank == 0 ? MPI_Gatherv(MPI_IN_PLACE, 0, MPI_BYTE, base, cnt, dsp, MPI_BYTE, 0, p->comm)
                             : MPI_Gatherv(base + dsp[p->rank], cnt[p->rank], MPI_BYTE, NULL, NULL, NULL, MPI_BYTE, 0,
                                           p->comm);
        if (e != MPI_SUCCESS) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INTERNAL, "MPI: gathering the state failed");
    }
    free(cnt);
    return rc;
}

/* Rank 0's sn onto every rank (the others' allocated for p.n cells: fs_snap_alloc). */
static int snap_bcast(serve_ctx *c, fs_snap *sn)
{
    size_t n = (size_t)c->p.n;
    if ((double)n * FS_NEQ_MAX > INT_MAX || (double)n * FS_SNAP_NCR > INT_MAX)
        CM_FAIL(CM_ERR_INPUT, "%d cells: the accepted state's broadcast counts exceed an int", c->p.n);
    double sc[2 + 4 * FS_NEQ_MAX];
    sc[0] = sn->t;
    sc[1] = sn->dt;
    memcpy(sc + 2, sn->cum, sizeof sn->cum);
    memcpy(sc + 2 + 2 * FS_NEQ_MAX, sn->kb, sizeof sn->kb);
    int e = MPI_Bcast(sc, 2 + 4 * FS_NEQ_MAX, MPI_DOUBLE, 0, c->comm);
    if (e == MPI_SUCCESS) e = MPI_Bcast(sn->kc, 5, MPI_LONG_LONG, 0, c->comm);
    if (e == MPI_SUCCESS) e = MPI_Bcast(sn->pv, (int)(n * FS_NEQ_MAX), MPI_DOUBLE, 0, c->comm);
    if (e == MPI_SUCCESS) e = MPI_Bcast(sn->st, (int)n, MPI_INT, 0, c->comm);
    if (e == MPI_SUCCESS) e = MPI_Bcast(sn->cr, (int)(n * FS_SNAP_NCR), MPI_DOUBLE, 0, c->comm);
    if (e != MPI_SUCCESS) CM_FAIL(CM_ERR_INTERNAL, "MPI: broadcasting the accepted state failed");
    sn->t = sc[0];
    sn->dt = sc[1];
    memcpy(sn->cum, sc + 2, sizeof sn->cum);
    memcpy(sn->kb, sc + 2 + 2 * FS_NEQ_MAX, sizeof sn->kb);
    return CM_OK;
}

/* s's state (every rank's whole, just read) becomes the accepted state. */
static int acc_set(serve_ctx *c, fs_sim *s)
{
    fs_snap_free(&c->acc);
    c->acc_on = 0;
    CM_TRY(fs_snap_take(s, &c->acc));
    c->acc_on = 1;
    return CM_OK;
}

/* `--accept`: the end state rank 0 kept (the gathered owners' values, what its `save` writes)
 * becomes the accepted state of every rank. Collective; the status agreed. */
static int acc_accept(serve_ctx *c)
{
    if (!c->kept_any) /* the same on every rank */
        CM_FAIL(CM_ERR_INPUT, "--accept: no state kept (the last call did not pass --defer-save, or failed)");
    fs_snap_free(&c->acc);
    c->acc_on = 0;
    int rc = cm_mpi_agree(c->comm, c->rank == 0 ? fs_snap_take(c->kept, &c->acc) : fs_snap_alloc(c->p.n, &c->acc));
    if (rc == CM_OK) rc = cm_mpi_agree(c->comm, snap_bcast(c, &c->acc));
    if (rc == CM_OK) c->acc_on = 1;
    else fs_snap_free(&c->acc);
    return rc;
}

/* main.c cmd_step's summary (exchange/summary.c's schema), rank 0. */
static int write_summary(serve_ctx *c, const ex_flow_step *a, fs_sim *s, const fs_counters *k0,
                         fs_production *prod, int rc, double wall_s, const cm_io *io)
{
    const fs_model *m = c->m;
    const fs_counters *k = fs_sim_counters(s);
    cm_json *j;
    CM_TRY(cm_json_create(&j));
    ex_summary_begin(j, "flowsim", rc, rc ? cm_error_msg() : "");
    cm_json_num(j, "time_s", fs_sim_time(s));
    cm_json_num(j, "dt_next_s", fs_sim_dt(s));
    cm_json_int(j, "steps", k->steps - k0->steps);
    cm_json_int(j, "newton_iterations", k->newton - k0->newton);
    cm_json_int(j, "dt_cuts", k->cuts - k0->cuts);
    cm_json_num(j, "wall_s", wall_s);
    cm_json_num(j, "wall_flow_s", k->wall_newton_s - k0->wall_newton_s);
    cm_json_begin_object(j, "balance_rel");
    for (int q = 0; q < m->neq; q++) cm_json_num(j, fs_equation_name(m, q), k->balance_step_worst[q]);
    cm_json_end_object(j);
    if (prod && !rc) fs_production_json(prod, j);
    int wr;
    if (strcmp(a->summary, "-") != 0) wr = ex_summary_publish(j, a->summary, io);
    else { /* `--summary -`: the text goes on the reply channel (main.c's serve) */
        free(c->sum_text);
        c->sum_text = NULL;
        wr = ex_summary_publish_text(j, "the step's summary", &c->sum_text, &c->sum_len);
    }
    cm_json_free(j);
    return wr;
}

/* One step call (main.c cmd_step, whole steps): the status, agreed. */
static int call_step(serve_ctx *c, const ex_flow_step *a)
{
    double t0 = cm_wall_s();
    fs_model *m = c->m;
    const cm_io io = {!a->no_sync, c->fault};
    fs_sim *s = NULL;
    fs_mpi_sim *w = NULL;
    fs_production *prod = NULL;
    /* --accept first, whatever the call's outcome: the coupler accepted the step the last call ended */
    int rc = a->accept ? acc_accept(c) : CM_OK;
    if (c->rank == 0) fs_sim_free(c->kept); /* a `save` writes this call's state or none */
    c->kept = NULL;
    c->kept_any = 0;
    c->calls++;
    if (rc != CM_OK) return rc;
    if (a->newton > 0 || a->iterate)
        CM_FAIL(CM_ERR_INPUT, "--newton/--iterate: the per-iteration coupling is not served by the MPI flavour of "
                "flowsim (ranks_flow = 0 runs it)");
    rc = fs_sim_part_create_bare(m, &s);
    if (rc == CM_OK) rc = fs_sim_init(s);
    rc = cm_mpi_agree(c->comm, rc);
    if (rc == CM_OK && a->state && !strcmp(a->state, "-")) /* the accepted state (acc_on: the same on every rank) */
        rc = c->acc_on ? cm_mpi_agree(c->comm, fs_snap_apply(&c->acc, s))
                       : cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "--state -: no accepted state in memory (a "
                                         "call's --state FILE or --accept keeps one)");
    else if (rc == CM_OK && a->state) {
        rc = cm_mpi_agree(c->comm, fs_restart_read(a->state, s));
        /* the state the coupler names is the accepted one from now on */
        if (rc == CM_OK) rc = cm_mpi_agree(c->comm, acc_set(c, s));
    }
    if (rc == CM_OK && a->dt_s > 0) fs_sim_set_time(s, fs_sim_time(s), a->dt_s);
    /* the call's production account from its start state (main.c: before the import); the
     * start state is whole on every rank */
    if (rc == CM_OK && fs_production_reported(m)) rc = cm_mpi_agree(c->comm, fs_production_create(s, &prod));
    int jac = a->scheme && !strcmp(a->scheme, "jacobian");
    if (rc == CM_OK && a->mech && strcmp(a->mech, "-") != 0) rc = cm_mpi_agree(c->comm, fs_couple_import(s, a->mech, jac));
    else if (rc == CM_OK && a->mech) /* `-`: the frame of the line (main.c's serve; every rank's copy) */
        rc = cm_mpi_agree(c->comm, c->pipe_in ? fs_couple_import_block(s, c->pipe_in, "the coupler's mech_to_flow frame", jac)
                                              : cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "--mech -: takes the block "
                                                                "flowsim serve received with the line (a frame), and there is none"));
    fs_counters k0 = s && rc == CM_OK ? *fs_sim_counters(s) : (fs_counters){0};
    double t_start = s ? fs_sim_time(s) : 0;
    fs_mpi_opts o = {c->rtol};
    if (rc == CM_OK) rc = cm_mpi_agree(c->comm, fs_mpi_sim_create(s, &c->p, &o, &w));
    if (rc == CM_OK) fs_sim_set_stop(s, a->to_s);
    while (rc == CM_OK && fs_sim_time(s) < a->to_s * (1 - 1e-12)) {
        rc = fs_mpi_sim_step(w);
        if (rc == CM_OK && prod) rc = fs_mpi_sim_production(w, prod);
    }
    fs_mpi_sim_free(w);
    if (rc == CM_OK) rc = cm_mpi_agree(c->comm, gather_state(c, s));
    int keep = rc == CM_OK && a->defer_save;
    int r0 = CM_OK;
    if (c->rank == 0) {
        if (rc == CM_OK && !keep) r0 = fs_restart_write(a->save, s, &io);
        if (rc == CM_OK && r0 == CM_OK && a->export_path) {
            fs_couple_tag tag = {a->step, (int)a->iter, a->scheme ? a->scheme : "none", fs_sim_time(s) - t_start};
            if (strcmp(a->export_path, "-") != 0) r0 = fs_couple_export(s, a->export_path, &tag, &io);
            else { /* `--export -`: the block, encoded, goes before the reply (cmd_serve) */
                ex_xblock *xo = NULL;
                r0 = fs_couple_export_block(s, &tag, &xo);
                if (r0 == CM_OK) r0 = ex_xblock_encode(xo, &c->pipe_out, &c->pipe_out_len);
                ex_xblock_free(xo);
            }
        }
        if (rc == CM_OK) rc = r0;
        if (a->summary && s) {
            char msg[2048];
            snprintf(msg, sizeof msg, "%s", cm_error_msg());
            int wr = write_summary(c, a, s, &k0, prod, rc, cm_wall_s() - t0, &io);
            if (rc == CM_OK && wr) rc = wr;
            else if (rc) cm_error_set_at(__FILE__, __LINE__, rc, "%s", msg);
        }
    }
    rc = cm_mpi_agree(c->comm, rc);
    fs_production_free(prod);
    if (rc == CM_OK && keep) {
        c->kept_any = 1;
        if (c->rank == 0) { c->kept = s; s = NULL; }
    }
    fs_sim_free(s);
    return rc;
}

/* `save STATE [--no-sync]`: rank 0 writes the kept state, which stays kept for the next
 * call's --accept; `save STATE --accepted`: rank 0 writes the accepted state, as a restart
 * of it would hold it (main.c serve_save). */
static int call_save(serve_ctx *c, int argc, char **argv)
{
    ex_flow_save sv;
    if (ex_flow_save_parse(argc, argv, &sv) != CM_OK) return CM_ERR_INPUT;
    if (sv.accepted && !c->acc_on) CM_FAIL(CM_ERR_INPUT, "save --accepted: no accepted state in memory");
    if (!sv.accepted && !c->kept_any)
        CM_FAIL(CM_ERR_INPUT, "no state kept (the last call did not pass --defer-save, or failed)");
    int rc = CM_OK;
    if (c->rank == 0) {
        const cm_io io = {!sv.no_sync, c->fault};
        fs_sim *s = NULL;
        if (sv.accepted) { /* a fresh simulation holding it (rare: a failed session's last checkpoint) */
            rc = fs_sim_part_create_bare(c->m, &s);
            if (rc == CM_OK) rc = fs_sim_init(s);
            if (rc == CM_OK) rc = fs_snap_apply(&c->acc, s);
        }
        if (rc == CM_OK) rc = fs_restart_write(sv.state, sv.accepted ? s : c->kept, &io);
        fs_sim_free(s);
    }
    c->saves++;
    return cm_mpi_agree(c->comm, rc);
}

int fs_mpi_serve(MPI_Comm comm, fs_model *m, double rtol)
{
    serve_ctx c;
    memset(&c, 0, sizeof c);
    c.comm = comm;
    c.rtol = rtol;
    c.m = m;
    MPI_Comm_rank(comm, &c.rank);
    /* rank 0's stdout is the reply channel; every rank's other prints go to stderr */
    FILE *out = NULL;
    if (cm_mpi_reply_channel(comm, "flowsim", &out)) return 1;
    int prc = cm_mpi_agree(comm, fs_mpi_part_init(comm, m, &c.p));
    c.fault = cm_fault_from_env(); /* HBSIM_FAULT, read once (common/fault.h) */
    char line[16384];
    char *frame = NULL; /* rank 0: the last frame received, for the next line only */
    size_t frame_len = 0;
    for (;;) {
        int state = 0;                     /* 0 a line, 1 end, 2 a line too long */
        if (c.rank == 0) {
            /* a frame (exchange/cmdline.h) is the block the next line's `--mech -` takes */
            int rq = ex_serve_read_request(stdin, line, sizeof line, &frame, &frame_len);
            if (rq == EX_SERVE_LOST)
                fprintf(stderr, "flowsim serve: a bad frame line or a frame cut short: the channel is lost\n");
            state = rq == EX_SERVE_LINE ? 0 : rq == EX_SERVE_TOO_LONG ? 2 : 1;
        }
        /* the other ranks nap while the coupler runs mechanics (common/mpi_bcast.h) */
        cm_mpi_bcast_idle(&state, 1, MPI_INT, comm);
        if (state == 1) break;
        if (state == 2) {
            if (out) { ex_serve_reply(out, 2, "line too long"); fflush(out); }
            free(frame);
            frame = NULL;
            continue;
        }
        MPI_Bcast(line, (int)sizeof line, MPI_CHAR, 0, comm);
        /* rank 0's time on the call from here (every rank has the line; the naps before it
         * are the channel's), for the reply `ok T_S` (exchange/cmdline.h) */
        const double t_req = cm_wall_s();
        char *tok[64];
        int nt = 0, rc;
        if (ex_serve_split(line, tok, 64, &nt) != CM_OK) rc = CM_ERR_INPUT;
        else if (nt == 0) continue;
        else if (!strcmp(tok[0], "quit")) break;
        else if (prc != CM_OK) rc = prc; /* the partition could not be made: every call says why */
        else if (!strcmp(tok[0], "save")) rc = call_save(&c, nt, tok);
        else {
            ex_flow_step sa;
            rc = ex_flow_step_parse(nt, tok, 0, &sa);
            /* the frame: rank 0 decodes it (a damaged message is refused, exit 2, never
             * trusted), then every rank takes the same bytes and decodes its own copy */
            ex_xblock *in = NULL;
            int have = c.rank == 0 && frame;
            MPI_Bcast(&have, 1, MPI_INT, 0, comm);
            if (rc == CM_OK && have) {
                rc = c.rank == 0 ? ex_xblock_decode(frame, frame_len, "flowsim serve: the frame received", &in) : CM_OK;
                rc = cm_mpi_agree(comm, rc);
                if (rc == CM_OK) rc = cm_mpi_bcast_bytes(comm, &frame, &frame_len);
                if (rc == CM_OK && c.rank != 0)
                    rc = ex_xblock_decode(frame, frame_len, "flowsim serve: the frame broadcast", &in);
                rc = cm_mpi_agree(comm, rc);
                if (rc == CM_OK) c.frames_in++;
                else if (rc != CM_ERR_NOMEM) { /* a damaged frame is bad input (exit 2), as main.c's serve says */
                    char msg[2048];
                    snprintf(msg, sizeof msg, "%s", cm_error_msg());
                    rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s", msg);
                }
            }
            c.pipe_in = in;
            if (rc == CM_OK) rc = call_step(&c, &sa);
            c.pipe_in = NULL;
            ex_xblock_free(in);
        }
        free(frame);
        frame = NULL;
        { /* `--summary -`: rank 0's text first, a failed call's too (main.c's serve) */
            int wr = c.sum_text && out ? ex_serve_summary_write(out, c.sum_text, c.sum_len) : CM_OK;
            wr = cm_mpi_agree(comm, wr);
            if (rc == CM_OK) rc = wr;
        }
        free(c.sum_text);
        c.sum_text = NULL;
        c.sum_len = 0;
        if (rc == CM_OK) { /* `--export -`: rank 0's block before the reply (rc is agreed here) */
            int wr = c.pipe_out ? ex_serve_frame_write(out, c.pipe_out, c.pipe_out_len) : CM_OK;
            if (c.pipe_out && wr == CM_OK) c.frames_out++;
            rc = cm_mpi_agree(comm, wr);
        }
        free(c.pipe_out);
        c.pipe_out = NULL;
        c.pipe_out_len = 0;
        int ec = rc == CM_OK ? 0 : cm_exit_code(rc);
        if (ec && c.rank == 0) fprintf(stderr, "flowsim serve: %s: %s\n", cm_status_name(rc), cm_error_msg());
        if (out && !ec) ex_serve_reply_ok(out, cm_wall_s() - t_req);
        else if (out) ex_serve_reply(out, ec, cm_error_msg());
        fflush(stdout);
        fflush(stderr);
        if (out) fflush(out);
    }
    free(frame);
    if (out) fclose(out);
    if (c.rank == 0)
        fprintf(stderr, "flowsim serve (MPI, %d ranks): %ld calls, %ld deferred saves, %ld frames received, %ld sent\n",
                c.p.size, c.calls, c.saves, c.frames_in, c.frames_out);
    fs_sim_free(c.kept);
    fs_snap_free(&c.acc);
    fs_mpi_part_free(&c.p);
    cm_fault_free(c.fault);
    return 0;
}
