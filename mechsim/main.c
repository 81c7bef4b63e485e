/*
 * main.c - the mechsim program: `run` (build from a scene, initialise stress, solve, write
 * results/SAV/summary), `check` (read the scene only), `batch` (a FLAC3D.INI-style command
 * file), `bench` (timing).
 * Exit codes: 0 ok, 2 bad input (scene, batch file, command line), 3 no equilibrium
 * (collapse), 1 anything else (I/O, format, numerics).
 */
#include "mechsim/model.h"
#include "mechsim/history.h"
#include "mechsim/batch.h"
#include "mechsim/io.h"
#include "mechsim/sav.h"
#include "mechsim/summary.h"
#include "mechsim/solve.h"
#include "common/fsutil.h"
#include "common/sparse.h"
#include "common/status.h"
#include "common/hugepage.h"
#include "common/version.h"
#include "exchange/cmdline.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

static const char *USAGE =
    "usage: mechsim run SCENE --out DIR     build, initialise stress, solve; write DIR/results.h5,\n"
    "                                       DIR/results.xmf, DIR/mech.sav, DIR/summary.json\n"
    "       mechsim check SCENE             read and validate the scene's mechanics sections, nothing else\n"
    "       mechsim batch FILE [--summary PATH] [--no-sync]   execute a command file (restore,\n"
    "                                       import, solve, export, save, results, history, print)\n"
    "       mechsim serve                   one `batch FILE [--summary PATH] [--no-sync]` a line on stdin,\n"
    "                                       reply ok | error CODE MESSAGE a line on stdout\n"
    "       mechsim bench [--nx N] [--ny N] [--nz N] [--model elastic|mohr-coulomb] [--solver S] [--calls N [--vary-moduli]]   time one solve\n"
    "       mechsim --help | --version | COMMAND --help\n"
    "exit codes: 0 ok, 2 bad input, 3 no equilibrium (collapse), 1 other failures\n";

static const char *RUN_HELP =
    "usage: mechsim run SCENE --out DIR [--no-sync]\n"
    "Builds the mechanical model from the scene's [mesh], [mechanics], [mech_material LABEL],\n"
    "[mech_boundary LABEL] and [mech_initial] sections, sets the initial stress, solves to\n"
    "equilibrium (Newton, unbalanced-force ratio target) and writes DIR/results.h5 (+ .xmf),\n"
    "DIR/mech.sav and DIR/summary.json. A collapse writes the summary (status failed) and\n"
    "results of the last equilibrium, no SAV, and exits 3. --no-sync: the files atomic but not\n"
    "fsynced (the coupler's step 0: its checkpoint makes durable what it names).\n";

static const char *BATCH_HELP =
    "usage: mechsim batch FILE [--summary PATH] [--no-sync] [--brief]\n"
    "One command a line (';' or '#' comments):\n"
    "  restore FILE | import FILE | solve [ratio=R] [steps=N] | export FILE | save FILE |\n"
    "  results FILE | history NAME QUANTITY [zone=N|node=N] | print ratio|summary|history|zone N|node N |\n"
    "  accept (a copy of the model becomes the session's accepted one) | restore - (a copy of that)\n"
    "The file is checked completely before it runs (bad lines: exit 2 with FILE:LINE).\n"
    "A failed solve stops the file (exit 3) before any later save.\n"
    "Every file is written to a temporary name and renamed; --no-sync leaves out the fsyncs\n"
    "(atomic, not durable against power loss: the caller, the coupler, syncs what it accepts);\n"
    "--brief leaves the per-solve stress paths out of the summary. `results FILE xdmf=no`\n"
    "writes the results file without its XDMF sidecar.\n";

static const char *SERVE_HELP =
    "usage: mechsim serve\n"
    "The coupler's persistent worker: one `batch FILE [--summary PATH] [--no-sync]` a line on stdin, each run\n"
    "as `mechsim batch FILE --summary PATH` would run it, except that the model stays in memory:\n"
    "a file that does not begin with `restore` goes on with the model the previous batch left\n"
    "(e.g. a lone `save FILE`), and a `restore` of a SAV whose bytes are those of the last one\n"
    "restored copies the model read then. One reply line on stdout: ok | error CODE MESSAGE\n"
    "(CODE the exit code batch would have). EOF or quit ends it. The accepted model (`accept`,\n"
    "`restore -`) stays in memory between batches: the coupler's accepted step between checkpoints.\n";

static int fail(int rc, const char *what)
{
    fprintf(stderr, "mechsim %s: %s: %s\n", what, cm_status_name(rc), cm_error_msg());
    return cm_exit_code(rc);
}

static int has_help(int argc, char **argv)
{
    for (int i = 2; i < argc; i++) if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) return 1;
    return 0;
}

/* `mechsim check SCENE`: the scene read and the model built as `run` builds it (every
 * mechanics section and key validated, unknown keys refused), no solve, no file written: the
 * coupler's up-front check (`coupler check`). */
static int cmd_check(int argc, char **argv)
{
    if (has_help(argc, argv)) {
        puts("usage: mechsim check SCENE\nReads the scene's [mesh], [mechanics], [mech_material], [mech_boundary]\n"
             "and [mech_initial] sections as `mechsim run` does and builds the model; solves nothing,\n"
             "writes nothing. Exit 0 when they are valid, 2 with FILE:LINE otherwise.");
        return 0;
    }
    if (argc != 3 || argv[2][0] == '-') { fprintf(stderr, "mechsim check: need SCENE only\n"); return 2; }
    ms_model *m = NULL;
    int rc = ms_model_load(argv[2], &m);
    ms_model_free(m);
    if (rc != CM_OK) return fail(rc, "check");
    printf("mechsim check: %s: mechanics sections valid\n", argv[2]);
    return 0;
}

static int cmd_run(int argc, char **argv)
{
    if (has_help(argc, argv)) { fputs(RUN_HELP, stdout); return 0; }
    const char *scene = NULL, *out = NULL;
    int no_sync = 0;
    for (int i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--out") && i + 1 < argc) out = argv[++i];
        else if (!strcmp(argv[i], "--no-sync")) no_sync = 1;
        else if (argv[i][0] == '-' || scene) {
            fprintf(stderr, "mechsim run: unexpected argument '%s'\n%s", argv[i], RUN_HELP);
            return 2;
        } else scene = argv[i];
    }
    if (!scene || !out) { fprintf(stderr, "mechsim run: need SCENE and --out DIR\n%s", RUN_HELP); return 2; }
    double t0 = cm_wall_s();
    ms_walls w = {0, 0, 0};
    ms_model *m = NULL;
    int rc = ms_model_load(scene, &m);
    if (rc != CM_OK) return fail(rc, "run");
    /* the program's fault-injection table (tests), read once: HBSIM_FAULT (common/fault.h) */
    cm_fault *fault = cm_fault_from_env();
    const cm_io io = {!no_sync, fault};
    ms_model_set_fault(m, fault);
    rc = cm_mkdir_p(out);
    if (rc != CM_OK) { ms_model_free(m); return fail(rc, "run"); }
    char p_sum[4096], p_res[4096], p_sav[4096], msg[1024];
    cm_path_join(p_sum, sizeof p_sum, out, "summary.json");
    cm_path_join(p_res, sizeof p_res, out, "results.h5");
    cm_path_join(p_sav, sizeof p_sav, out, "mech.sav");
    double t1 = cm_wall_s();
    ms_solve_info si;
    double r_init[3] = {NAN, NAN, NAN};   /* the initial state's own balance (deposit.h) */
    if (ms_model_unbalanced(m, r_init) != CM_OK) cm_error_clear();
    int src = ms_model_solve(m, 0, 0, &si);
    w.mech = cm_wall_s() - t1;
    snprintf(msg, sizeof msg, "%s", src == CM_OK ? "" : cm_error_msg());
    if (src == CM_OK) {
        fprintf(stderr, "mechsim run: initial ratio %.3g (local; average %.3g), ratio %.3g, %d Newton iterations, "
                "%d sub-steps, %d cuts, %d plastic zones, %.3f s\n",
                r_init[0], r_init[1], si.ratio, si.newton, si.substeps, si.cuts, si.n_plastic, si.wall_s);
        if (ms_model_resets_displacement(m)) ms_model_reset_displacement(m);
        rc = ms_history_record(m);
    } else if (src < 0) {
        ms_model_free(m);
        return fail(src, "run");
    }
    double t2 = cm_wall_s();
    if (rc == CM_OK) rc = ms_io_write_results(m, p_res, NULL, 0, &io);
    if (rc == CM_OK && src == CM_OK) rc = ms_sav_write(m, p_sav, &io);
    w.io = cm_wall_s() - t2;
    w.total = cm_wall_s() - t0;
    int final = rc != CM_OK ? rc : src;
    if (rc != CM_OK) snprintf(msg, sizeof msg, "%s", cm_error_msg());
    int jrc = ms_summary_write(p_sum, m, NULL, final, msg, &w, &io);
    ms_model_free(m);
    cm_fault_free(fault);
    if (final != CM_OK) {
        cm_error_set_at(__FILE__, __LINE__, final, "%s", msg);
        return fail(final, "run");
    }
    if (jrc != CM_OK) return fail(jrc, "run");
    return 0;
}

/* `mechsim batch FILE [--summary PATH]` once on the model *mp (NULL: none; serve keeps
 * the model a batch leaves for the next one): the exit code. */
static int run_batch_on(ms_session *ss, const char *file, const char *sum, int no_sync, int brief, cm_fault *fault,
                        ms_model **mp, char **sum_text, size_t *sum_len)
{
    double t0 = cm_wall_s();
    const cm_io io = {!no_sync, fault}; /* --no-sync: candidates, published by rename */
    if (ss) ms_session_set_io(ss, &io);
    ms_batch_stats st;
    int rc = ss ? ms_batch_run_in(ss, file, mp, &st) : ms_batch_run(file, &io, mp, &st);
    ms_model *m = *mp;
    char msg[2048];
    snprintf(msg, sizeof msg, "%s", rc == CM_OK ? "" : cm_error_msg());
    if (sum) {
        ms_walls w = {cm_wall_s() - t0, st.mech_s, st.io_s};
        /* `--summary -` (mechsim serve): the text goes on the reply channel */
        int jrc = sum_text && !strcmp(sum, "-") ? ms_summary_text("the batch's summary", m, rc, msg, &w, brief, sum_text,
                                                                  sum_len)
                                                : ms_summary_write_opt(sum, m, NULL, rc, msg, &w, &io, brief);
        if (rc == CM_OK && jrc != CM_OK) rc = jrc;
        else if (rc != CM_OK) cm_error_set_at(__FILE__, __LINE__, rc, "%s", msg);
    }
    if (rc != CM_OK) return fail(rc, "batch");
    return 0;
}

static int run_batch(const char *file, const char *sum, int no_sync, int brief)
{
    ms_model *m = NULL;
    cm_fault *fault = cm_fault_from_env(); /* HBSIM_FAULT, read once (common/fault.h) */
    int ec = run_batch_on(NULL, file, sum, no_sync, brief, fault, &m, NULL, NULL);
    ms_model_free(m);
    cm_fault_free(fault);
    return ec;
}

static int cmd_batch(int argc, char **argv)
{
    if (has_help(argc, argv)) { fputs(BATCH_HELP, stdout); return 0; }
    ex_mech_batch b; /* exchange/cmdline.h: the coupler builds the call from the same table */
    if (ex_mech_batch_parse(argc - 1, argv + 1, &b) != CM_OK) {
        fprintf(stderr, "%s\n%s", cm_error_msg(), BATCH_HELP);
        return 2;
    }
    const char *file = b.file, *sum = b.summary;
    if (sum && !strcmp(sum, "-")) {
        fprintf(stderr, "mechsim batch: --summary -: the summary on the reply channel is mechsim serve's only; give a file\n");
        return 2;
    }
    int no_sync = b.no_sync;
    return run_batch(file, sum, no_sync, b.brief);
}

/* `mechsim serve`: one `batch FILE [--summary PATH]` a line on stdin, run as `mechsim batch`
 * would, on the model the previous batch left (a file that restores a SAV replaces it; the
 * coupler's deferred `save` goes on from it), one reply line on stdout: ok | error CODE
 * MESSAGE. EOF or `quit` ends it (exit 0). The batch's own prints go to stderr. */
static int cmd_serve(int argc, char **argv)
{
    if (has_help(argc, argv)) { fputs(SERVE_HELP, stdout); return 0; }
    if (argc > 2) { fprintf(stderr, "mechsim serve: unexpected argument '%s'\n%s", argv[2], SERVE_HELP); return 2; }
    int fd = dup(1);
    FILE *out = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!out || dup2(2, 1) < 0) { fprintf(stderr, "mechsim serve: cannot set up the reply channel\n"); return 1; }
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
    ms_session *ss = NULL;   /* the restore cache and the solver workspace of every batch */
    cm_fault *fault = cm_fault_from_env(); /* HBSIM_FAULT, read once (common/fault.h) */
    if (ms_session_create(1, &ss) != CM_OK) {
        fclose(out);
        free(obuf);
        fclose(stdin);
        free(ibuf);
        return fail(CM_ERR_NOMEM, "serve");
    }
    ms_session_set_serving(ss, 1);
    ms_model *cur = NULL; /* the model the last batch left */
    char *frame = NULL;   /* the last frame received, for the next line only */
    size_t frame_len = 0;
    char line[16384];
    for (;;) {
        /* a frame (exchange/cmdline.h) is the block the next line's `import -` takes */
        int rq = ex_serve_read_request(stdin, line, sizeof line, &frame, &frame_len);
        if (rq == EX_SERVE_END) break;
        if (rq == EX_SERVE_LOST) {
            fprintf(stderr, "mechsim serve: a bad frame line or a frame cut short: the channel is lost\n");
            break;
        }
        if (rq == EX_SERVE_TOO_LONG) { ex_serve_reply(out, 2, "line too long"); continue; }
        const double t_req = cm_wall_s(); /* the call's whole time here, for the reply (exchange/cmdline.h) */
        char *tok[16];
        int nt = 0;
        int ec = ex_serve_split(line, tok, 16, &nt) == CM_OK ? -1 : 2;
        if (ec < 0 && nt == 0) continue;
        if (ec < 0 && !strcmp(tok[0], "quit")) break;
        ex_mech_batch b; /* exchange/cmdline.h */
        if (ec < 0 && ex_mech_batch_parse(nt, tok, &b) != CM_OK) ec = 2;
        ex_xblock *in = NULL, *xo = NULL;
        if (ec < 0 && frame && ex_xblock_decode(frame, frame_len, "mechsim serve: the frame received", &in) != CM_OK)
            ec = 2; /* a damaged message is refused (exit 2: bad input), never trusted */
        free(frame);
        frame = NULL;
        ms_session_set_pipe_in(ss, in);
        char *st = NULL;  /* `--summary -`: the summary's text, sent first */
        size_t sl = 0;
        if (ec < 0) ec = run_batch_on(ss, b.file, b.summary, b.no_sync, b.brief, fault, &cur, &st, &sl);
        else fprintf(stderr, "mechsim serve: %s\n", cm_error_msg());
        ms_session_set_pipe_in(ss, NULL);
        ex_xblock_free(in);
        xo = ms_session_take_pipe_out(ss);
        if (st && ex_serve_summary_write(out, st, sl) != CM_OK && !ec) ec = 1;
        free(st);
        if (!ec && xo) { /* `export -`: the block goes before the reply */
            char *eb = NULL;
            size_t el = 0;
            if (ex_xblock_encode(xo, &eb, &el) != CM_OK || ex_serve_frame_write(out, eb, el) != CM_OK) ec = 1;
            free(eb);
        }
        ex_xblock_free(xo);
        if (!ec) ex_serve_reply_ok(out, cm_wall_s() - t_req);
        else {
            ms_model_free(cur); /* after a failure nothing goes on from a half-done batch */
            cur = NULL;
            ex_serve_reply(out, ec, cm_error_msg());
        }
        fflush(stdout);
        fflush(stderr);
    }
    fclose(out);
    free(obuf); /* after the fclose that flushed it */
    fclose(stdin);   /* nothing more is read; then its buffer can go */
    free(ibuf);
    free(frame);
    ms_model_free(cur);
    ms_session_free(ss);
    cm_fault_free(fault);
    return 0;
}

/* The bench's scene text written to path, built and solved once; the folder removed after.
 * t0, t1, t2: wall clock before the build, after it, after the solve. */
static int bench_solve(const char *dir, const char *path, const char *text, ms_model **m, ms_solve_info *si,
                       double *t0, double *t1, double *t2)
{
    int rc = cm_write_file_atomic(path, text, strlen(text), NULL);
    *t0 = cm_wall_s();
    if (rc == CM_OK) rc = ms_model_load(path, m);
    *t1 = cm_wall_s();
    if (rc == CM_OK) rc = ms_model_solve(*m, 0, 0, si);
    *t2 = cm_wall_s();
    remove(path);
    rmdir(dir);
    return rc;
}

static double cpu_s(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6 + ru.ru_stime.tv_sec + ru.ru_stime.tv_usec * 1e-6;
}

/* --calls N: N coupling-like calls after the first solve, through one kept workspace (as
 * `mechsim serve` keeps one): each imports a pore-pressure change (-1 kPa x (1 + 0.1 (z mod 7))
 * in the first third of the zones) and, with vary, a hydrate saturation 0.5 -> 0.5 - 1e-3 k at
 * call k in those zones (their moduli change: the tangent is refactorised, as in the coupled field scene, where
 * S_H moves every call); prints the mean wall and cpu seconds a call. */
static int bench_calls(ms_model *m, int calls, int vary)
{
    if (calls <= 0) return CM_OK;
    int nz = ms_model_n_zones(m), rc = CM_OK;
    double *p = malloc(sizeof(double) * (size_t)nz), *h = malloc(sizeof(double) * (size_t)nz);
    ms_solver *ws = NULL;
    if (!p || !h || ms_solver_create(&ws) != CM_OK) { free(p); free(h); return CM_ERR_NOMEM; }
    ms_solve_info si;
    rc = ms_model_solve_with(m, ws, 0, 0, &si);   /* the workspace's first solve (not timed) */
    double w0 = cm_wall_s(), c0 = cpu_s();
    int newton = 0;
    for (int k = 1; k <= calls && rc == CM_OK; k++) {
        for (int z = 0; z < nz; z++) {
            p[z] = ms_model_zone_pore_pressure(m, z) - (z < nz / 3 ? 1e3 * (1.0 + 0.1 * (z % 7)) : 0.0);
            h[z] = 0.5 - (z < nz / 3 ? 1e-3 * k : 0.0);
        }
        if (vary) rc = ms_model_set_saturation(m, h, NULL);
        if (rc == CM_OK) rc = ms_model_set_pore_pressure(m, p);
        if (rc == CM_OK) rc = ms_model_solve_with(m, ws, 0, 0, &si);
        newton += si.newton;
    }
    double w1 = cm_wall_s(), c1 = cpu_s();
    if (rc == CM_OK)
        printf("mechsim bench: %d calls%s through one workspace: %.4f s wall, %.4f s cpu a call (%.1f Newton "
               "iterations a call)\n", calls, vary ? " (moduli changed each call)" : " (same moduli)",
               (w1 - w0) / calls, (c1 - c0) / calls, (double)newton / calls);
    ms_solver_free(ws);
    free(p); free(h);
    return rc;
}

/* mechsim bench --ny: the 3D oedometer (see cmd_bench's help). */
static int bench_3d(int nx, int ny, int nz, const char *model, const char *solver, int calls, int vary)
{
    int mc = !strcmp(model, "mohr-coulomb");
    double K = 375e6, G = 343e6, p = mc ? 3e6 : 1e6;
    char dir[] = "/tmp/mechsim-bench-XXXXXX";
    if (!mkdtemp(dir)) { perror("mechsim bench"); return 1; }
    char path[256], text[2048];
    snprintf(path, sizeof path, "%s/bench.ini", dir);
    snprintf(text, sizeof text,
             "[mesh]\nnx = %d\nny = %d\nnz = %d\ndx_m = 1\ndy_m = 1\ndz_m = 1\n"
             "[mechanics]\nlinear_solver = %s\n"
             "[mech_material S]\nmodel = %s\nbulk_modulus_pa = %g\nshear_modulus_pa = %g\n%s%s"
             "[mech_boundary L]\nface = xmin\ntype = roller\n[mech_boundary R]\nface = xmax\ntype = roller\n"
             "[mech_boundary F]\nface = ymin\ntype = roller\n[mech_boundary K]\nface = ymax\ntype = roller\n"
             "[mech_boundary B]\nface = zmin\ntype = roller\n"
             "[mech_boundary T]\nface = zmax\ntype = traction\npressure_pa = %g\n",
             nx, ny, nz, solver, model, K, G, vary ? "bulk_modulus_per_solid_sat_pa = 100e6\n" : "",
             mc ? "cohesion_pa = 1e5\nfriction_deg = 30\n[mech_initial]\nstress = uniform\nstress_xx_pa = -0.5e6\n"
                  "stress_yy_pa = -0.8e6\nstress_zz_pa = -1e6\n" : "", p);
    ms_model *m = NULL;
    ms_solve_info si;
    double t0, t1, t2;
    int rc = bench_solve(dir, path, text, &m, &si, &t0, &t1, &t2);
    if (rc != CM_OK) { ms_model_free(m); return fail(rc, "bench"); }
    const cm_mesh *me = ms_model_mesh(m);
    const double *u = ms_model_displacement(m), *x = cm_mesh_nodes(me);
    double top = p * nz / (K + 4.0 / 3.0 * G), err = 0.0;   /* |u_z| at the top, closed form */
    long nn = cm_mesh_n_nodes(me), unknowns = 0;
    for (long q = 0; q < nn; q++) {
        double ez = -p * x[3 * q + 2] / (K + 4.0 / 3.0 * G);
        err = fmax(err, fmax(fmax(fabs(u[3 * q]), fabs(u[3 * q + 1])), fabs(u[3 * q + 2] - ez)) / top);
    }
    unknowns = 3 * nn - 2L * (ny + 1) * (nz + 1) - 2L * (nx + 1) * (nz + 1) - (long)(nx + 1) * (ny + 1);
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    printf("mechsim bench 3d: %d zones (%s, %s), %ld unknowns: build %.3f s, solve %.3f s (%d Newton iterations, "
           "%d sub-steps, %d plastic zones, ratio %.2g), error %s%.3g, peak RSS %.0f MB = %.0f bytes per unknown\n",
           nx * ny * nz, model, cm_ls_kind_name((cm_ls_kind)ms_model_linear_solver(m)), unknowns, t1 - t0, t2 - t1, si.newton,
           si.substeps, si.n_plastic, si.ratio, mc ? "(elastic closed form, n/a) " : "", err,
           ru.ru_maxrss / 1024.0, ru.ru_maxrss * 1024.0 / (double)unknowns);
    rc = bench_calls(m, calls, vary);
    ms_model_free(m);
    return rc == CM_OK ? 0 : fail(rc, "bench --calls");
}

static int cmd_bench(int argc, char **argv)
{
    if (has_help(argc, argv)) {
        puts("usage: mechsim bench [--nx N] [--ny N] [--nz N] [--model elastic|mohr-coulomb] [--solver S] [--calls N [--vary-moduli]]\n"
             "Plane-strain block (nx x nz zones, default 100 x 100) under a footing load; prints the\n"
             "build and solve wall times. With --ny: a 3D oedometer (nx x ny x nz zones of 1 m, rollers\n"
             "on the sides and the base, 1 MPa on the top; 3 MPa and c = 0.1 MPa, phi = 30 deg for\n"
             "mohr-coulomb, which yields everywhere, from a uniform initial stress with\n"
             "sigma_xx != sigma_yy: off the triaxial edge), also printing the unknowns, the largest\n"
             "error of the elastic displacement against the closed form u_z = -p z / M (relative to\n"
             "the top's), and the peak memory per unknown. --solver: [mechanics] linear_solver (auto).\n"
             "--calls N: then N coupling-like calls (a pore-pressure change each) through one kept\n"
             "workspace, as `mechsim serve` runs them, with the mean wall and cpu time a call;\n"
             "--vary-moduli: each call also changes the hydrate saturation, hence the moduli, of a\n"
             "third of the zones (the tangent is refactorised, as in a coupled hydrate run).");
        return 0;
    }
    int nx = 100, ny = 0, nz = 100, calls = 0, vary = 0;
    const char *model = "elastic", *solver = "auto";
    for (int i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--nx") && i + 1 < argc) nx = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--ny") && i + 1 < argc) ny = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--nz") && i + 1 < argc) nz = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--model") && i + 1 < argc) model = argv[++i];
        else if (!strcmp(argv[i], "--solver") && i + 1 < argc) solver = argv[++i];
        else if (!strcmp(argv[i], "--calls") && i + 1 < argc) calls = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--vary-moduli")) vary = 1;
        else { fprintf(stderr, "mechsim bench: unexpected argument '%s'\n", argv[i]); return 2; }
    }
    if (nx < 1 || nz < 1 || ny < 0 || calls < 0 || calls > 100000 || (strcmp(model, "elastic") && strcmp(model, "mohr-coulomb")) ||
        strlen(solver) > 16 || strspn(solver, "abcdefghijklmnopqrstuvwxyz") != strlen(solver)) {
        fprintf(stderr, "mechsim bench: bad --nx/--ny/--nz/--model/--solver\n");
        return 2;
    }
    if (ny > 0) return bench_3d(nx, ny, nz, model, solver, calls, vary);
    char dir[] = "/tmp/mechsim-bench-XXXXXX";
    if (!mkdtemp(dir)) { perror("mechsim bench"); return 1; }
    char path[256], text[2048];
    snprintf(path, sizeof path, "%s/bench.ini", dir);
    snprintf(text, sizeof text,
             "[mesh]\nnx = %d\nnz = %d\nlength_x_m = 100\nlength_z_m = 100\n"
             "[mechanics]\ngravity_m_s2 = 9.81\n"
             "[mech_material S]\nmodel = %s\nbulk_modulus_pa = 375e6\nshear_modulus_pa = 343e6\n"
             "%s%sdensity_kg_m3 = 2000\n"
             "[mech_initial]\nstress = geostatic\nk0 = 0.5\n"
             "[mech_boundary L]\nface = xmin\ntype = roller\n[mech_boundary R]\nface = xmax\ntype = roller\n"
             "[mech_boundary B]\nface = zmin\ntype = fixed\n"
             "[mech_boundary T]\nface = zmax\ntype = traction\npressure_pa = %s\n",
             nx, nz, model, vary ? "bulk_modulus_per_solid_sat_pa = 100e6\n" : "", strcmp(model, "elastic") ? "cohesion_pa = 1e5\nfriction_deg = 30\n" : "",
             strcmp(model, "elastic") ? "3e6" : "1e6");
    ms_model *m = NULL;
    ms_solve_info si;
    double t0, t1, t2;
    int rc = bench_solve(dir, path, text, &m, &si, &t0, &t1, &t2);
    if (rc != CM_OK) { ms_model_free(m); return fail(rc, "bench"); }
    printf("mechsim bench: %d zones (%s): build %.3f s, solve %.3f s (%d Newton iterations, %d sub-steps, "
           "%d plastic zones, ratio %.2g)\n", nx * nz, model, t1 - t0, t2 - t1, si.newton, si.substeps,
           si.n_plastic, si.ratio);
    rc = bench_calls(m, calls, vary);
    ms_model_free(m);
    return rc == CM_OK ? 0 : fail(rc, "bench --calls");
}

int main(int argc, char **argv)
{
    char v[256];
    if (argc < 2) { fputs(USAGE, stderr); return 2; }
    if (!strcmp(argv[1], "--version")) { puts(cm_version_string("mechsim", v, sizeof v)); return 0; }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) { fputs(USAGE, stdout); return 0; }
    for (int i = 2; i < argc; i++)
        if (!strcmp(argv[i], "--version")) { puts(cm_version_string("mechsim", v, sizeof v)); return 0; }
    /* the long-lived commands on huge pages (common/hugepage.h); not batch: a coupling call */
    if (!strcmp(argv[1], "run") || !strcmp(argv[1], "bench") || !strcmp(argv[1], "serve")) cm_hugepage_reexec(argv);
    if (!strcmp(argv[1], "run")) return cmd_run(argc, argv);
    if (!strcmp(argv[1], "check")) return cmd_check(argc, argv);
    if (!strcmp(argv[1], "batch")) return cmd_batch(argc, argv);
    if (!strcmp(argv[1], "bench")) return cmd_bench(argc, argv);
    if (!strcmp(argv[1], "serve")) return cmd_serve(argc, argv);
    fprintf(stderr, "mechsim: unknown command '%s'\n%s", argv[1], USAGE);
    return 2;
}
