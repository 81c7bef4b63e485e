/* mpi_serve.c - mechsim serve and batch under MPI (see mpi_serve.h). */
#include "mechsim/mpi_serve.h"
#include "mechsim/batch.h"
#include "mechsim/coupling.h"
#include "mechsim/deposit.h"
#include "mechsim/mpi_part.h"
#include "mechsim/mpi_results.h"
#include "mechsim/mpi_solve.h"
#include "mechsim/summary.h"
#include "exchange/cmdline.h"
#include "exchange/xblock.h"
#include "common/fault.h"
#include "common/mpi_bcast.h"
#include "common/fsutil.h"
#include "common/status.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct {
    MPI_Comm comm;
    int rank;
    double rtol;
    ms_mpi_keep *keep;      /* the matrices and PC of the last solve (mpi_solve.h) */
} serve_ctx;

static int hook_agree(void *ctx, int rc) { return cm_mpi_agree(((serve_ctx *)ctx)->comm, rc); }

/* solve.c's contract on the partition; on success every rank gets the whole state and the
 * porosity update solve.c applies after an equilibrium (coupling.h). A collapse leaves the
 * state as it was on every rank (ms_mpi_solve). */
static int hook_solve(void *ctx, ms_model *m, double ratio_target, int max_newton, ms_solve_info *si)
{
    serve_ctx *c = ctx;
    ms_mpi_part p;
    int rc = cm_mpi_agree(c->comm, ms_mpi_part_init(c->comm, m, &p));
    if (rc != CM_OK) return rc;
    ms_mpi_opts o = {c->rtol, c->keep};
    rc = cm_mpi_agree(c->comm, ms_mpi_solve(m, &p, &o, ratio_target, max_newton, si, NULL));
    if (rc != CM_OK) return rc;
    rc = cm_mpi_agree(c->comm, ms_mpi_allgather_state(m, &p));
    if (rc == CM_OK) rc = cm_mpi_agree(c->comm, ms_mpi_update_porosity(m, &p, 1));
    return rc;
}

/* ms_io_write_results' files: results.h5 collectively, the .xmf and the CSV from rank 0. */
static int hook_results(void *ctx, ms_model *m, const char *path, const cm_io *io)
{
    serve_ctx *c = ctx;
    ms_mpi_part p;
    int rc = cm_mpi_agree(c->comm, ms_mpi_part_init(c->comm, m, &p));
    if (rc == CM_OK) rc = ms_mpi_write_results(m, &p, path);
    if (rc == CM_OK && c->rank == 0) {
        char csv[4200];
        ms_deposit_csv_path(path, csv, sizeof csv);
        rc = ms_deposit_write_csv(m, csv, io);
    }
    return cm_mpi_agree(c->comm, rc);
}

/* One batch file on *cur (main.c's run_batch_on): the exit code, agreed. `--summary -`
 * (serve only: sum_text not NULL) puts rank 0's summary text in *sum_text for the reply
 * channel, as the serial serve does; batch refuses it. */
static int run_batch_on(serve_ctx *c, ms_session *ss, const ex_mech_batch *b, cm_fault *fault, ms_model **cur,
                        char **sum_text, size_t *sum_len)
{
    int to_channel = b->summary && !strcmp(b->summary, "-");
    if (to_channel && !sum_text) { /* batch: no reply channel */
        int rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT,
                                 "--summary -: only in mechsim serve (the reply channel); give a PATH");
        if (c->rank == 0) fprintf(stderr, "mechsim batch: %s: %s\n", cm_status_name(rc), cm_error_msg());
        return cm_exit_code(rc);
    }
    double t0 = cm_wall_s();
    const cm_io io = {!b->no_sync, fault};
    ms_session_set_io(ss, &io);
    ms_batch_stats st;
    int rc = ms_batch_run_in(ss, b->file, cur, &st);
    char msg[2048];
    snprintf(msg, sizeof msg, "%s", rc == CM_OK ? "" : cm_error_msg());
    if (b->summary) {
        ms_walls w = {cm_wall_s() - t0, st.mech_s, st.io_s};
        int jrc = CM_OK;
        if (c->rank == 0)
            jrc = to_channel ? ms_summary_text("the batch's summary", *cur, rc, msg, &w, b->brief, sum_text, sum_len)
                             : ms_summary_write_opt(b->summary, *cur, NULL, rc, msg, &w, &io, b->brief);
        jrc = cm_mpi_agree(c->comm, jrc);
        if (rc == CM_OK && jrc != CM_OK) rc = jrc;
        else if (rc != CM_OK) cm_error_set_at(__FILE__, __LINE__, rc, "%s", msg);
    }
    if (rc == CM_OK) return 0;
    if (c->rank == 0) fprintf(stderr, "mechsim batch: %s: %s\n", cm_status_name(rc), cm_error_msg());
    return cm_exit_code(rc);
}

static int session_open(serve_ctx *c, ms_session **ss, int serving)
{
    int rc = cm_mpi_agree(c->comm, ms_session_create(1, ss));
    if (rc == CM_OK) ms_session_set_serving(*ss, serving); /* `export -`: rank 0 sends the block */
    if (rc == CM_OK) rc = cm_mpi_agree(c->comm, ms_mpi_keep_create(&c->keep));
    if (rc != CM_OK) return rc;
    ms_session_hooks h = {c, hook_solve, hook_results, hook_agree, c->rank == 0};
    ms_session_set_hooks(*ss, &h);
    return CM_OK;
}

int ms_mpi_batch(MPI_Comm comm, double rtol, int argc, char **argv)
{
    serve_ctx c = {comm, 0, rtol, NULL};
    MPI_Comm_rank(comm, &c.rank);
    ex_mech_batch b;
    if (ex_mech_batch_parse(argc, argv, &b) != CM_OK) {
        if (c.rank == 0) fprintf(stderr, "mechsim batch: %s\n", cm_error_msg());
        return 2;
    }
    ms_session *ss = NULL;
    if (session_open(&c, &ss, 0) != CM_OK) return cm_exit_code(CM_ERR_NOMEM);
    cm_fault *fault = cm_fault_from_env();
    ms_model *m = NULL;
    int ec = run_batch_on(&c, ss, &b, fault, &m, NULL, NULL);
    ms_model_free(m);
    ms_session_free(ss);
    ms_mpi_keep_free(c.keep);
    cm_fault_free(fault);
    return ec;
}

int ms_mpi_serve(MPI_Comm comm, double rtol)
{
    serve_ctx c = {comm, 0, rtol, NULL};
    MPI_Comm_rank(comm, &c.rank);
    /* rank 0's stdout is the reply channel; every rank's other prints go to stderr */
    FILE *out = NULL;
    if (cm_mpi_reply_channel(comm, "mechsim", &out)) return 1;
    ms_session *ss = NULL;
    if (session_open(&c, &ss, 1) != CM_OK) { if (out) fclose(out); return cm_exit_code(CM_ERR_NOMEM); }
    cm_fault *fault = cm_fault_from_env(); /* HBSIM_FAULT, read once (common/fault.h) */
    ms_model *cur = NULL;                  /* the model the last batch left, on every rank */
    char *frame = NULL;                    /* rank 0: the last frame received, for the next line only */
    size_t frame_len = 0;
    long frames_in = 0, frames_out = 0;
    char line[16384];
    for (;;) {
        int state = 0;                     /* 0 a line, 1 end, 2 a line too long */
        if (c.rank == 0) {
            /* a frame (exchange/cmdline.h) is the block the next line's `import -` takes */
            int rq = ex_serve_read_request(stdin, line, sizeof line, &frame, &frame_len);
            if (rq == EX_SERVE_LOST)
                fprintf(stderr, "mechsim serve: a bad frame line or a frame cut short: the channel is lost\n");
            state = rq == EX_SERVE_LINE ? 0 : rq == EX_SERVE_TOO_LONG ? 2 : 1;
        }
        cm_mpi_bcast_idle(&state, 1, MPI_INT, comm);
        if (state == 1) break;
        if (state == 2) { if (out) ex_serve_reply(out, 2, "line too long"); free(frame); frame = NULL; continue; }
        MPI_Bcast(line, (int)sizeof line, MPI_CHAR, 0, comm);
        /* rank 0's time on the call from here (every rank has the line; the naps before it
         * are the channel's), for the reply `ok T_S` (exchange/cmdline.h) */
        const double t_req = cm_wall_s();
        char *tok[16];
        int nt = 0;
        int ec = ex_serve_split(line, tok, 16, &nt) == CM_OK ? -1 : 2;
        if (ec < 0 && nt == 0) continue;
        if (ec < 0 && !strcmp(tok[0], "quit")) break;
        ex_mech_batch b; /* exchange/cmdline.h */
        if (ec < 0 && ex_mech_batch_parse(nt, tok, &b) != CM_OK) ec = 2;
        /* the frame: rank 0 decodes it (a damaged message is refused, exit 2, never trusted),
         * then every rank takes the same bytes and decodes its own copy for `import -` */
        ex_xblock *in = NULL;
        int have = c.rank == 0 && frame;
        MPI_Bcast(&have, 1, MPI_INT, 0, comm);
        if (ec < 0 && have) {
            int rc = c.rank == 0 ? ex_xblock_decode(frame, frame_len, "mechsim serve: the frame received", &in) : CM_OK;
            rc = cm_mpi_agree(comm, rc);
            if (rc == CM_OK) rc = cm_mpi_bcast_bytes(comm, &frame, &frame_len);
            if (rc == CM_OK && c.rank != 0)
                rc = ex_xblock_decode(frame, frame_len, "mechsim serve: the frame broadcast", &in);
            rc = cm_mpi_agree(comm, rc);
            if (rc != CM_OK) ec = rc == CM_ERR_NOMEM ? 1 : 2;
            else frames_in++;
        }
        free(frame);
        frame = NULL;
        ms_session_set_pipe_in(ss, in);
        char *stx = NULL; /* `--summary -`: rank 0's summary text, sent first (a failed call's too) */
        size_t sl = 0;
        if (ec < 0) ec = run_batch_on(&c, ss, &b, fault, &cur, &stx, &sl);
        else if (c.rank == 0) fprintf(stderr, "mechsim serve: %s\n", cm_error_msg());
        ms_session_set_pipe_in(ss, NULL);
        ex_xblock_free(in);
        {
            int wr = stx && out ? ex_serve_summary_write(out, stx, sl) : CM_OK;
            if (cm_mpi_agree(comm, wr) != CM_OK && !ec) ec = 1;
        }
        free(stx);
        /* `export -`: rank 0's block goes before the reply; its status agreed */
        ex_xblock *xo = ms_session_take_pipe_out(ss);
        int sent = 0;
        if (!ec) {
            int rc = CM_OK;
            if (xo) {
                char *eb = NULL;
                size_t el = 0;
                rc = ex_xblock_encode(xo, &eb, &el);
                if (rc == CM_OK) rc = ex_serve_frame_write(out, eb, el);
                free(eb);
                sent = rc == CM_OK;
            }
            if (cm_mpi_agree(comm, rc) != CM_OK) ec = 1;
        }
        ex_xblock_free(xo);
        frames_out += sent;
        if (ec) {
            ms_model_free(cur); /* after a failure nothing goes on from a half-done batch */
            cur = NULL;
        }
        if (out && !ec) ex_serve_reply_ok(out, cm_wall_s() - t_req);
        else if (out) ex_serve_reply(out, ec, cm_error_msg());
        fflush(stdout);
        fflush(stderr);
    }
    free(frame);
    if (c.rank == 0) fprintf(stderr, "mechsim serve (MPI): %ld frames received, %ld sent\n", frames_in, frames_out);
    if (out) fclose(out);
    ms_model_free(cur);
    ms_session_free(ss);
    ms_mpi_keep_free(c.keep);
    cm_fault_free(fault);
    return 0;
}
