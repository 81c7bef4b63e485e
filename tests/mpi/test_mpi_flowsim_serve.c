/* test_mpi_flowsim_serve.c - `mpiexec -n N bin-mpi/flowsim serve SCENE` as the coupler's
 * persistent flow worker ([coupling] ranks_flow = N; `make test-mpi`, not `make test`):
 * Terzaghi's column (cases/cp-terzaghi.ini, the jacobian scheme, to 20 s) coupled with the
 * flow worker on 2 ranks gives the serial coupled run's settlement and monitor pressures
 * within the coupling tolerances, and so with ranks_mech = 2 as well (both workers under
 * MPI); ranks_flow without the MPI program, and with granularity
 * = newton, is refused with exit 2 naming the key; a request stream to the 2-rank worker
 * (a bad line, a step with --defer-save, `save`, a step from that state with the flow->mech
 * export, a damaged frame and a `--mech -` without one; then the accepted state: `--state -`,
 * `--accept`, `save --accepted`) is answered as the serial serve answers it, and its state and export files hold
 * the serial worker's values; a run on MPI workers killed after half its calls resumes (new
 * MPI workers) to the uninterrupted run's history. Skipped (a line says so) when mpiexec or bin-mpi/flowsim
 * ($HBSIM_BIN_MPI) is missing. */
#include "tests/testlib.h"
#include "exchange/series.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char *mpi_bin(void)
{
    const char *b = getenv("HBSIM_BIN_MPI");
    return b && *b ? b : "bin-mpi";
}

static const char *mpiexec(void)
{
    static char cmd[256];
    char path[512], out[512];
    snprintf(path, sizeof path, "%s/flowsim", mpi_bin());
    if (access(path, X_OK) != 0) { t_info("skipped: no %s (make mpi)", path); return ""; }
    if (t_run(out, sizeof out, "command -v mpiexec") != 0) { t_info("skipped: no mpiexec on PATH"); return ""; }
    int ompi = t_run(out, sizeof out, "mpiexec --version") == 0 &&
               (t_contains(out, "Open MPI") || t_contains(out, "OpenRTE") || t_contains(out, "open-mpi"));
    snprintf(cmd, sizeof cmd, "mpiexec %s", ompi ? "--allow-run-as-root --oversubscribe" : "");
    return cmd;
}

/* Column col (by its header name) of every row of a history.csv into v (at most n). */
static int history_column(const char *path, const char *col, double *v, int n)
{
    FILE *f = fopen(path, "r");
    CHECK_MSG(f != NULL, "%s", path);
    if (!f) return 0;
    char line[16384];
    int k = -1, rows = 0;
    if (fgets(line, sizeof line, f)) {
        int i = 0;
        for (char *t = strtok(line, ",\n"); t; t = strtok(NULL, ",\n"), i++)
            if (!strcmp(t, col)) k = i;
    }
    CHECK_MSG(k >= 0, "%s: no column %s", path, col);
    while (k >= 0 && rows < n && fgets(line, sizeof line, f)) {
        int i = 0;
        for (char *t = strtok(line, ",\n"); t; t = strtok(NULL, ",\n"), i++)
            if (i == k) v[rows++] = strtod(t, NULL);
    }
    fclose(f);
    return rows;
}

/* Both MPI programs are there (bin-mpi/flowsim, bin-mpi/mechsim) and mpiexec: else a line
 * says what is missing and the caller skips. */
static int both_mpi_programs(void)
{
    if (!*mpiexec()) return 0;
    char msim[1100];
    snprintf(msim, sizeof msim, "%s/mechsim", mpi_bin());
    if (access(msim, X_OK) != 0) { t_info("skipped: no %s (make mpi)", msim); return 0; }
    return 1;
}

/* The monitors of two coupled Terzaghi runs (folders da, db) agree step by step within the
 * coupling tolerances: 1 Pa in the two pressures, 1e-8 m in the settlement (the test below
 * says why), over the same number (>= 3) of steps. */
static void monitors_match(const char *da, const char *db, const char *what)
{
    static const char *const cols[] = {"BASE_pressure_pa", "TOP_pressure_pa", "settlement_top_max_m"};
    char a[1200], b[1200];
    snprintf(a, sizeof a, "%s/history.csv", da);
    snprintf(b, sizeof b, "%s/history.csv", db);
    for (int c = 0; c < 3; c++) {
        double va[64], vb[64];
        int na = history_column(a, cols[c], va, 64), nb = history_column(b, cols[c], vb, 64);
        CHECK_INT(na, nb);
        CHECK(na >= 3);
        double e = 0.0;
        for (int i = 0; i < na && i < nb; i++) e = fmax(e, fabs(va[i] - vb[i]));
        double tol = c < 2 ? 1.0 : 1e-8;
        t_info("%s: %s max diff over %d steps %.2g (tolerance %.0e)", what, cols[c], na, e, tol);
        CHECK(e <= tol);
    }
}

/* cases/cp-terzaghi.ini to 20 s with persistent workers: head (up to and with [coupling]'s
 * header and workers = persistent) and tail (the rest), a key put between. */
static int terzaghi(char *head, size_t nh, char *tail, size_t nt)
{
    FILE *f = fopen("cases/cp-terzaghi.ini", "r");
    CHECK(f != NULL);
    if (!f) return 0;
    size_t lh = 0, lt = 0;
    int after = 0;
    char line[4096];
    head[0] = tail[0] = 0;
    while (fgets(line, sizeof line, f) && lh < nh - 4096 && lt < nt - 4096) {
        char *dst = after ? tail : head;
        size_t *l = after ? &lt : &lh, cap = after ? nt : nh;
        if (!strncmp(line, "t_end_s", 7)) *l += (size_t)snprintf(dst + *l, cap - *l, "t_end_s = 20\n");
        else *l += (size_t)snprintf(dst + *l, cap - *l, "%s", line);
        if (!strncmp(line, "[coupling]", 10)) {
            lh += (size_t)snprintf(head + lh, nh - lh, "workers = persistent\n");
            after = 1;
        }
    }
    fclose(f);
    CHECK(after);
    return after;
}

/* Both runs converge each coupled step to tol_pressure_pa = 1 Pa and tol_porosity = 1e-9
 * (relative), so the monitors' pressures may differ by ~1 Pa and the settlement by ~1e-9 x
 * the column's 10 m = 1e-8 m; the flow's Newton and Krylov tolerances are far below both. */
TEST(mpi_coupled_terzaghi_with_ranks_flow_2_matches_serial)
{
    const char *mpx = mpiexec();
    if (!*mpx) return;
    const char *d = t_tmpdir();
    static char head[65536], tail[65536], scene[140000];
    char path[1024], path2[1024], out[8192], a[1200], b[1200], key[1400];
    if (!terzaghi(head, sizeof head, tail, sizeof tail)) return;
    snprintf(path, sizeof path, "%s/terz.ini", d);
    snprintf(scene, sizeof scene, "%s%s", head, tail);
    t_write_text(path, scene);
    snprintf(path2, sizeof path2, "%s/terz2.ini", d);
    snprintf(key, sizeof key, "ranks_flow = 2\nmpi_bin_dir = %s\n", mpi_bin());
    snprintf(scene, sizeof scene, "%s%s%s", head, key, tail);
    t_write_text(path2, scene);
    int ec = t_run(out, sizeof out, "%s/coupler run %s --out %s/serial --quiet", t_bin(), path, d);
    CHECK_MSG(ec == 0, "serial coupled run: exit %d\n%s", ec, out);
    ec = t_run(out, sizeof out, "%s/coupler run %s --out %s/np2 --quiet", t_bin(), path2, d);
    CHECK_MSG(ec == 0, "ranks_flow = 2: exit %d\n%s", ec, out);
    snprintf(a, sizeof a, "%s/serial/summary.json", d);
    snprintf(b, sizeof b, "%s/np2/summary.json", d);
    CHECK(t_json_num(a, "counts.steps") == t_json_num(b, "counts.steps"));
    double sa = t_json_num(a, "results.settlement_top_max_m"), sb = t_json_num(b, "results.settlement_top_max_m");
    t_info("settlement %.12g m serial, %.12g m with the flow on 2 ranks (diff %.2g m, tolerance 1e-8 m)", sa, sb,
           fabs(sa - sb));
    CHECK(sa > 1e-3);
    CHECK(fabs(sa - sb) <= 1e-8);
    /* the MPI worker ran: its start line names mpiexec's options and the log its ranks */
    snprintf(a, sizeof a, "%s/np2/logs/flow_worker.log", d);
    CHECK_MSG(t_run(out, sizeof out, "grep -E 'worker start 1: --(oversubscribe|allow-run-as-root)' %s", a) == 0, "%s",
              out);
    CHECK_MSG(t_run(out, sizeof out, "grep -F 'flowsim serve (MPI, 2 ranks)' %s", a) == 0, "%s", out);
    snprintf(a, sizeof a, "%s/serial", d);
    snprintf(b, sizeof b, "%s/np2", d);
    monitors_match(a, b, "flow on 2 ranks");
    /* both workers under MPI (ranks_mech = 2 as well, mechsim/mpi_serve.h): the same figures */
    char msim[1100];
    snprintf(msim, sizeof msim, "%s/mechsim", mpi_bin());
    if (access(msim, X_OK) != 0) t_info("no %s: the run with both workers under MPI skipped", msim);
    else {
        snprintf(key, sizeof key, "ranks_flow = 2\nranks_mech = 2\nmpi_bin_dir = %s\n", mpi_bin());
        snprintf(scene, sizeof scene, "%s%s%s", head, key, tail);
        t_write_text(path2, scene);
        ec = t_run(out, sizeof out, "%s/coupler run %s --out %s/both --quiet", t_bin(), path2, d);
        CHECK_MSG(ec == 0, "ranks_flow = ranks_mech = 2: exit %d\n%s", ec, out);
        snprintf(a, sizeof a, "%s/serial/summary.json", d);
        snprintf(b, sizeof b, "%s/both/summary.json", d);
        CHECK(t_json_num(a, "counts.steps") == t_json_num(b, "counts.steps"));
        double sc = t_json_num(b, "results.settlement_top_max_m");
        t_info("settlement with both workers on 2 ranks %.12g m (diff %.2g m)", sc, fabs(sa - sc));
        CHECK(fabs(sa - sc) <= 1e-8);
    }
    /* without the MPI program, and with the per-iteration coupling: exit 2 naming the key */
    snprintf(scene, sizeof scene, "%s%s%s", head, "ranks_flow = 2\nmpi_bin_dir = /nonexistent\n", tail);
    t_write_text(path2, scene);
    ec = t_run(out, sizeof out, "%s/coupler run %s --out %s/none --quiet", t_bin(), path2, d);
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "ranks_flow");
    CHECK_HAS(out, "make mpi");
    snprintf(key, sizeof key, "ranks_flow = 2\nmpi_bin_dir = %s\ngranularity = newton\n", mpi_bin());
    snprintf(scene, sizeof scene, "%s%s%s", head, key, tail);
    t_write_text(path2, scene);
    ec = t_run(out, sizeof out, "%s/coupler run %s --out %s/gran --quiet", t_bin(), path2, d);
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "granularity = newton");
}

/* A request stream to `flowsim serve` serially and to `mpiexec -n 2 bin-mpi/flowsim serve`
 * on a hydrate line (24 cells along x cut in two, one face held at 4 MPa: dissociation at
 * the face; a heat [source]): the replies are the same, line for line, and the
 * state and flow->mech files equal the serial ones to 1e-7 relative + 1e-8 absolute (the
 * fields agree to ~1e-9 of their scale, test_mpi_flowsim.c run_compare; 1e-8 absolute for
 * the saturations and mass fractions near 0). */
TEST(mpi_flowsim_serve_answers_as_the_serial_serve)
{
    const char *mpx = mpiexec();
    if (!*mpx) return;
    const char *d = t_tmpdir();
    char path[1024], out[16384], req[32768], a[1200], b[1200];
    snprintf(path, sizeof path, "%s/line.ini", d);
    t_write_text(path,
                 "[run]\nname = serve-line\nt_end_s = 7200\ndt_init_s = 100\ndt_max_s = 600\n"
                 "[mesh]\nnx = 24\nny = 1\nnz = 1\nlength_x_m = 12\nlength_y_m = 1\nlength_z_m = 1\n"
                 "[physics]\nheat = true\nhydrate = equilibrium\n"
                 "[material SAND]\nporosity = 0.3\npermeability_m2 = 1e-13\npore_compressibility_1_pa = 1e-9\n"
                 "relperm = power\nrelperm_n = 3\nsaturation_basis = fluid\n"
                 "[initial]\nstate = AqH\npressure_pa = 10e6\ntemperature_degC = 12\nsat_hydrate = 0.5\n"
                 "[boundary WELL]\nface = xmin\nstate = Aqu\npressure_pa = 4e6\ntemperature_degC = 12\n"
                 "[source H]\ntype = heat\nheat_w = 20\ncell_xyz_m = 6.25 0.5 0.5\n"
                 "[solver]\nlinear = klu\n");
    const char *who[2] = {"serial", "np2"};
    for (int r = 0; r < 2; r++) {
        char w[1100];
        snprintf(w, sizeof w, "%s/%s", d, who[r]);
        CHECK(t_run(out, sizeof out, "mkdir -p %s", w) == 0);
        snprintf(req, sizeof req,
                 "--to\n"                                                            /* bad: error 2 */
                 "save %s/none.h5\n"                                                 /* nothing kept: error 2 */
                 "--to 1800 --save %s/s1.h5 --summary %s/j1.json --defer-save\n"
                 "save %s/s1.h5\n"
                 "--to 3600 --state %s/s1.h5 --save %s/s2.h5 --export %s/f2m.h5 --summary %s/j2.json "
                 "--scheme iterative --step 2 --iter 0\n"
                 "--to 3000 --state %s/missing.h5 --save %s/x.h5\n"                  /* no such state: error */
                 "frame 16\nXXXXXXXXXXXXXXXX"                                       /* a damaged frame: error 2 */
                 "--to 3700 --state %s/s1.h5 --save %s/y.h5 --mech -\n"
                 "--to 3700 --state %s/s1.h5 --save %s/y.h5 --mech -\n"              /* no frame: error 2 */
                 /* the accepted state (s1.h5, the last state read): from it, kept; accepted */
                 "--to 3600 --state - --save %s/a2.h5 --defer-save\n"
                 "save %s/a2.h5\n"
                 "--to 5400 --accept --state - --save %s/a3.h5\n"
                 "save %s/acc.h5 --accepted\n"
                 "--to 6000 --accept --state - --save %s/x.h5\n"                   /* nothing kept: error 2 */
                 "quit\n", w, w, w, w, w, w, w, w, w, w, w, w, w, w, w, w, w, w, w);
        snprintf(a, sizeof a, "%s/req.txt", w);
        t_write_text(a, req);
        if (r == 0) snprintf(b, sizeof b, "%s/flowsim serve %s", t_bin(), path);
        else snprintf(b, sizeof b, "%s -n 2 %s/flowsim serve %s --rtol 1e-12", mpx, mpi_bin(), path);
        int ec = t_run(out, sizeof out, "%s < %s/req.txt > %s/replies.txt 2> %s/log.txt", b, w, w, w);
        CHECK_MSG(ec == 0, "%s serve: exit %d\n%s", who[r], ec, out);
    }
    /* the replies, line for line: the exit codes (the messages may name the flavour; a
     * step's `ok T_S` carries the worker's own time on the call, exchange/cmdline.h) */
    char ra[2][4096];
    for (int r = 0; r < 2; r++) {
        snprintf(a, sizeof a, "%s/%s/replies.txt", d, who[r]);
        CHECK(t_run(ra[r], sizeof ra[r], "awk '{print ($1 == \"ok\" ? \"ok\" : $1 \" \" $2)}' %s", a) == 0);
    }
    t_info("replies (serial):\n%s", ra[0]);
    CHECK_HAS(ra[0], "error 2\nerror 2\nok\nok\nok\nerror 2\nerror 2\nerror 2\nok\nok\nok\nok\nerror 2\n");
    CHECK_HAS(ra[1], ra[0]);
    for (int f = 0; f < 6; f++) {
        static const char *const files[] = {"s1.h5", "s2.h5", "f2m.h5", "a2.h5", "a3.h5", "acc.h5"};
        snprintf(a, sizeof a, "%s/serial/%s", d, files[f]);
        snprintf(b, sizeof b, "%s/np2/%s", d, files[f]);
        int ec = t_run(out, sizeof out, "%s/exchange diff %s %s --rtol 1e-7 --atol 1e-8", t_bin(), a, b);
        CHECK_MSG(ec == 0, "%s differs from the serial worker's:\n%s", files[f], out);
    }
    /* from the accepted state (s1.h5's, in memory) to 3600 s is the call that wrote s2.h5
     * from the file, and `save --accepted` writes what that call kept and --accept took:
     * the same doubles (fs_snap.h), in either flavour */
    for (int r = 0; r < 2; r++) {
        int ec = t_run(out, sizeof out, "%s/exchange diff %s/%s/s2.h5 %s/%s/a2.h5 --rtol 0 --atol 0 && "
                       "%s/exchange diff %s/%s/a2.h5 %s/%s/acc.h5 --rtol 0 --atol 0", t_bin(), d, who[r], d, who[r],
                       t_bin(), d, who[r], d, who[r]);
        CHECK_MSG(ec == 0, "%s: the state from memory differs from the one from the file:\n%s", who[r], out);
    }
    snprintf(a, sizeof a, "%s/serial/j2.json", d);
    snprintf(b, sizeof b, "%s/np2/j2.json", d);
    CHECK_HAS(t_json_str(b, "status"), "ok");
    CHECK(t_json_num(a, "steps") == t_json_num(b, "steps"));
    double va = t_json_num(a, "production.methane_released_cum_kg"), vb = t_json_num(b, "production.methane_released_cum_kg");
    t_info("call 2: %g steps; methane released %.10g kg serial, %.10g kg on 2 ranks", t_json_num(b, "steps"), va, vb);
    CHECK(va > 0);
    CHECK_REL(vb, va, 1e-6);
    /* the per-iteration call is the serial worker's: refused with exit code 2 */
    snprintf(a, sizeof a, "%s/np2/req2.txt", d);
    snprintf(req, sizeof req, "--to 1900 --state %s/np2/s1.h5 --save %s/np2/x.h5 --newton 2\n", d, d);
    t_write_text(a, req);
    int ec = t_run(out, sizeof out, "%s -n 2 %s/flowsim serve %s < %s 2>/dev/null", mpx, mpi_bin(), path, a);
    CHECK_INT(ec, 0);
    CHECK_HAS(out, "error 2");
    CHECK_HAS(out, "--newton");
}

/* The in-memory exchange with MPI workers (exchange/xblock.h frames; coupler/cp_protocol.c
 * cp_protocol_pipe): Terzaghi's column with both workers on 2 ranks, once with the candidates
 * passed as frames (keep_iterations = accepted, the default) and once through files
 * (keep_iterations = all), gives the same coupled run: the same steps, settlement and monitor
 * pressures. The two runs do the same arithmetic on the same values (a frame carries the
 * float64 values a file holds), so the tolerances (1e-10 m, 1e-4 Pa) are far below the
 * coupling tolerances (1e-8 m, 1 Pa) a wrong, stale or missing block would show at. The
 * workers' logs count the frames: > 0 each way in the first run, 0 in the second. */
TEST(mpi_coupled_terzaghi_frames_equal_files)
{
    if (!both_mpi_programs()) return;
    const char *d = t_tmpdir();
    static char head[65536], tail[65536], scene[140000];
    char path[1024], out[8192], a[1200], b[1200], key[1400];
    if (!terzaghi(head, sizeof head, tail, sizeof tail)) return;
    static const char *const keep[2] = {"accepted", "all"}, *const dir[2] = {"pipe", "files"};
    for (int r = 0; r < 2; r++) {
        snprintf(path, sizeof path, "%s/terz-%s.ini", d, dir[r]);
        snprintf(key, sizeof key, "ranks_flow = 2\nranks_mech = 2\nmpi_bin_dir = %s\nkeep_iterations = %s\n", mpi_bin(),
                 keep[r]);
        snprintf(scene, sizeof scene, "%s%s%s", head, key, tail);
        t_write_text(path, scene);
        int ec = t_run(out, sizeof out, "%s/coupler run %s --out %s/%s --quiet", t_bin(), path, d, dir[r]);
        CHECK_MSG(ec == 0, "%s: exit %d\n%s", dir[r], ec, out);
        /* the frames each worker received and sent (its closing log line) */
        long fr[2][2];
        static const char *const wk[2] = {"flow", "mech"};
        for (int w = 0; w < 2; w++) {
            snprintf(a, sizeof a, "%s/%s/logs/%s_worker.log", d, dir[r], wk[w]);
            int e = t_run(out, sizeof out, "sed -n 's/.* \\([0-9]*\\) frames received, \\([0-9]*\\) sent.*/\\1 \\2/p' %s | tail -1",
                          a);
            CHECK_MSG(e == 0 && sscanf(out, "%ld %ld", &fr[w][0], &fr[w][1]) == 2, "%s: no frame count: %s", a, out);
            t_info("%s: %s worker: %ld frames received, %ld sent", dir[r], wk[w], fr[w][0], fr[w][1]);
            if (r == 0) { CHECK(fr[w][0] > 0); CHECK(fr[w][1] > 0); }
            else { CHECK_INT(fr[w][0], 0); CHECK_INT(fr[w][1], 0); }
        }
    }
    snprintf(a, sizeof a, "%s/pipe/summary.json", d);
    snprintf(b, sizeof b, "%s/files/summary.json", d);
    CHECK(t_json_num(a, "counts.steps") == t_json_num(b, "counts.steps"));
    double sa = t_json_num(a, "results.settlement_top_max_m"), sb = t_json_num(b, "results.settlement_top_max_m");
    t_info("settlement %.12g m with frames, %.12g m through files (diff %.2g m, tolerance 1e-10 m)", sa, sb, fabs(sa - sb));
    CHECK(sa > 1e-3);
    CHECK(fabs(sa - sb) <= 1e-10);
    static const char *const cols[] = {"BASE_pressure_pa", "TOP_pressure_pa", "settlement_top_max_m"};
    for (int c = 0; c < 3; c++) {
        double va[64], vb[64];
        snprintf(a, sizeof a, "%s/pipe/history.csv", d);
        snprintf(b, sizeof b, "%s/files/history.csv", d);
        int na = history_column(a, cols[c], va, 64), nb = history_column(b, cols[c], vb, 64);
        CHECK_INT(na, nb);
        CHECK(na >= 3);
        double e = 0.0;
        for (int i = 0; i < na && i < nb; i++) e = fmax(e, fabs(va[i] - vb[i]));
        double tol = c < 2 ? 1e-4 : 1e-10;
        t_info("%s: max diff over %d steps %.2g (tolerance %.0e)", cols[c], na, e, tol);
        CHECK(e <= tol);
    }
}

/* A run on MPI workers (ranks_flow = ranks_mech = 2) killed after half its calls (the
 * coupler's own SIGKILL, HBSIM_CP_SELFKILL: the workers see their channels close and end)
 * and resumed: `coupler resume` starts new MPI workers from the last commit, and the run ends
 * as the uninterrupted one, every step's monitors within the coupling tolerances (1 Pa,
 * 1e-8 m; as the test above) and the same steps; the summary counts the two sessions. */
TEST(mpi_coupled_resume_after_a_kill_matches_the_uninterrupted_run)
{
    if (!both_mpi_programs()) return;
    const char *d = t_tmpdir();
    static char head[65536], tail[65536], scene[140000];
    char path[1024], out[8192], a[1200], b[1200], key[1400];
    if (!terzaghi(head, sizeof head, tail, sizeof tail)) return;
    snprintf(path, sizeof path, "%s/terz.ini", d);
    snprintf(key, sizeof key, "ranks_flow = 2\nranks_mech = 2\nmpi_bin_dir = %s\n", mpi_bin());
    snprintf(scene, sizeof scene, "%s%s%s", head, key, tail);
    t_write_text(path, scene);
    int ec = t_run(out, sizeof out, "%s/coupler run %s --out %s/full --quiet", t_bin(), path, d);
    CHECK_MSG(ec == 0, "uninterrupted run: exit %d\n%s", ec, out);
    snprintf(a, sizeof a, "%s/full/summary.json", d);
    int calls = (int)(t_json_num(a, "counts.flow_calls") + t_json_num(a, "counts.mech_calls"));
    CHECK(calls >= 6);
    ec = t_run(out, sizeof out, "HBSIM_CP_SELFKILL=%d %s/coupler run %s --out %s/killed --quiet", calls / 2, t_bin(),
               path, d);
    CHECK_MSG(ec == 128 + 9, "killed after call %d of %d: exit %d\n%s", calls / 2, calls, ec, out);
    ec = t_run(out, sizeof out, "%s/coupler resume %s/killed --quiet", t_bin(), d);
    CHECK_MSG(ec == 0, "resume: exit %d\n%s", ec, out);
    snprintf(b, sizeof b, "%s/killed/summary.json", d);
    CHECK(t_json_num(a, "counts.steps") == t_json_num(b, "counts.steps"));
    CHECK(t_json_num(b, "counts.sessions") == 2);
    snprintf(a, sizeof a, "%s/full", d);
    snprintf(b, sizeof b, "%s/killed", d);
    monitors_match(a, b, "killed after half its calls and resumed");
}

/* Terzaghi's column to 20 s (6 steps) with checkpoints every 2 steps and no wall-time cadence
 * (steps 0, 2, 4 and the last, 6: docs/architecture.md 10), the [coupling] keys `key` (the
 * MPI ones) and `extra` added, into folder DIR/name; *steps its steps. */
static int checkpointed_run(const char *d, const char *name, const char *key, const char *extra, int *steps)
{
    static char head[65536], tail[65536], scene[140000];
    char path[1200], out[8192], sj[1300];
    if (!terzaghi(head, sizeof head, tail, sizeof tail)) return 0;
    snprintf(path, sizeof path, "%s/%s.ini", d, name);
    snprintf(scene, sizeof scene, "%s%scheckpoint_steps = 2\ncheckpoint_interval_s = 1e9\n%s%s", head, key, extra, tail);
    t_write_text(path, scene);
    int ec = t_run(out, sizeof out, "%s/coupler run %s --out %s/%s --quiet", t_bin(), path, d, name);
    CHECK_MSG(ec == 0, "%s: exit %d\n%s", name, ec, out);
    snprintf(sj, sizeof sj, "%s/%s/summary.json", d, name);
    *steps = (int)t_json_num(sj, "counts.steps");
    return ec == 0;
}

/* The number of lines of a file that match a grep -E pattern (-1: no file). */
static int count_lines(const char *pattern, const char *files)
{
    char out[256];
    if (t_run(out, sizeof out, "cat %s | grep -c -E -e '%s'", files, pattern) > 1) return -1;
    return atoi(out);
}

/* state_files = checkpoints with both workers under MPI (flowsim/mpi_serve.c,
 * mechsim/mpi_serve.c keep the accepted step's state in memory: `--accept`, `--state -`,
 * `accept`, `restore -`): the run's history.csv is byte for byte that of state_files =
 * every_step, which writes every step's state and SAV and starts each step from them. The
 * same arithmetic: the accepted flow state is rank 0's gathered values broadcast to every
 * rank, the doubles its state file holds and every rank reads back; the accepted model a
 * copy of the one the SAV holds (ms_sav_clone's contract), and the mechanics workers make
 * the same solves in the same order. Written: with checkpoints, no step call writes its
 * state (every flow call defers its save), and the states and SAVs written are the
 * checkpoints' after step 0 (steps 2, 4, 6: (steps + 1) / 2 with this cadence), counted in
 * the summary, in the flow worker's `save` lines and in the batch files with a `save`;
 * with every_step, each step's state and SAV (steps). */
TEST(mpi_coupled_state_files_checkpoints_equal_every_step)
{
    if (!both_mpi_programs()) return;
    const char *d = t_tmpdir();
    char key[1400], a[1300], out[8192];
    snprintf(key, sizeof key, "ranks_flow = 2\nranks_mech = 2\nmpi_bin_dir = %s\n", mpi_bin());
    int ns[2] = {0, 0};
    if (!checkpointed_run(d, "every", key, "state_files = every_step\n", &ns[0])) return;
    if (!checkpointed_run(d, "ckpt", key, "", &ns[1])) return;
    CHECK_INT(ns[1], ns[0]);
    CHECK(ns[0] >= 4);
    CHECK_MSG(t_run(out, sizeof out, "cmp %s/every/history.csv %s/ckpt/history.csv", d, d) == 0, "%s", out);
    static const char *const run[2] = {"every", "ckpt"};
    const int ck = (ns[1] + 1) / 2;
    for (int r = 0; r < 2; r++) {
        char fl[1300], ini[1300];
        snprintf(fl, sizeof fl, "%s/%s/logs/flow_worker.log", d, run[r]);
        snprintf(ini, sizeof ini, "%s/%s/logs/step_*/*.ini", d, run[r]);
        snprintf(a, sizeof a, "%s/%s/summary.json", d, run[r]);
        int calls = count_lines("^== call [0-9]+: --to ", fl), written = calls - count_lines("--defer-save", fl);
        int saves = count_lines("^== call [0-9]+: save ", fl), savs = 0;
        CHECK(t_run(out, sizeof out, "grep -l '^save ' %s | wc -l", ini) == 0);
        savs = atoi(out);
        t_info("%s: %d steps, %d flow calls, %d wrote their state, %d save lines; %d batches saved a SAV; summary "
               "worker_state_saves %g, worker_sav_saves %g", run[r], ns[r], calls, written, saves, savs,
               t_json_num(a, "worker_state_saves"), t_json_num(a, "worker_sav_saves"));
        CHECK(calls > ns[r]);
        CHECK_INT(savs, r ? ck : ns[r]);
        CHECK_INT(written + saves, r ? ck : ns[r]);
        if (r) {
            CHECK_INT(written, 0);
            CHECK_INT((int)t_json_num(a, "worker_state_saves"), ck);
            CHECK_INT((int)t_json_num(a, "worker_sav_saves"), ck);
            CHECK(count_lines("--state - ", fl) > 0);
            CHECK(t_run(out, sizeof out, "grep -l '^restore -' %s | wc -l", ini) == 0 && atoi(out) > 0);
        }
    }
}

/* A worker under MPI killed (HBSIM_CP_KILL: SIGKILL of its mpiexec right after the call was
 * sent) in step 4, which starts from step 3's accepted state, held in the workers' memory
 * only (step 3 is no checkpoint): the coupler goes back to the checkpoint of step 2 with new
 * workers, saying which worker took which state, and the run ends as the uninterrupted one.
 * The flow worker killed (ranks_flow = 2, serial mechanics): history.csv byte for byte (a
 * flow call's arithmetic does not depend on the worker's past: each call makes its
 * simulation and its PETSc solver afresh). The mechanics worker killed (both under MPI): each
 * step's monitors within the coupling tolerances (1 Pa, 1e-8 m, as the tests above), since
 * the MPI mechanics solve starts its Krylov iteration from the last solve's correction
 * (mechsim/mpi_solve.c's guess), which a new worker has not: its answers differ from the
 * uninterrupted run's within the Krylov tolerance, far below the coupling tolerances. */
TEST(mpi_coupled_killed_worker_goes_back_to_the_last_checkpoint)
{
    if (!both_mpi_programs()) return;
    const char *d = t_tmpdir();
    char key[1400], path[1300], out[16384], a[1400], b[1300];
    static const char *const who[2] = {"flow", "mech"};
    for (int w = 0; w < 2; w++) {
        snprintf(key, sizeof key, "ranks_flow = 2\n%smpi_bin_dir = %s\n", w ? "ranks_mech = 2\n" : "", mpi_bin());
        char clean[64];
        snprintf(clean, sizeof clean, "clean_%s", who[w]);
        int steps = 0;
        if (!checkpointed_run(d, clean, key, "", &steps)) return;
        CHECK(steps >= 5);
        /* the flow call of step 4's second iteration, and the mechanics call before it */
        snprintf(a, sizeof a, "%s/%s/logs/flow_worker.log", d, clean);
        CHECK(t_run(out, sizeof out, "sed -n 's/^== call \\([0-9]*\\): .*--step 4 --iter 1 .*/\\1/p' %s", a) == 0);
        int call = atoi(out) - w;
        CHECK(call > 2);
        snprintf(path, sizeof path, "%s/%s.ini", d, clean);
        snprintf(b, sizeof b, "%s/killed_%s", d, who[w]);
        int ec = t_run(out, sizeof out, "HBSIM_CP_KILL=%d %s/coupler run %s --out %s 2>&1", call, t_bin(), path, b);
        CHECK_MSG(ec == 0, "%s worker killed at call %d: exit %d: %.3000s", who[w], call, ec, out);
        CHECK_HAS(out, "back to the last checkpoint");
        CHECK_HAS(out, "which was in its memory only");
        CHECK_HAS(out, w ? "the mechanics worker" : "the flow worker");
        CHECK_HAS(out, "accepted");
        snprintf(a, sizeof a, "%s/summary.json", b);
        CHECK_INT((int)t_json_num(a, "counts.sessions"), 2);
        CHECK_INT((int)t_json_num(a, "counts.steps"), steps);
        snprintf(a, sizeof a, "%s/%s", d, clean);
        if (!w) CHECK_MSG(t_run(out, sizeof out, "cmp %s/history.csv %s/history.csv", a, b) == 0, "%s", out);
        else monitors_match(a, b, "the mechanics worker killed in step 4");
    }
}
