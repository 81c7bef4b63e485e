/* test_cp_workers.c - workers = persistent (one `flowsim serve` and one `mechsim serve` kept
 * alive for the run) against the process-per-call path: the report scene shortened to 1
 * day gives a bit-identical history.csv and identical final exchange files; a worker
 * killed mid-run (HBSIM_CP_KILL names the call) is restarted, the step retried, and the
 * run ends exactly as the uninterrupted persistent run does (warm start on, the default);
 * the serve protocol answers `error CODE ...` to a bad line and ends at `quit`. Persistent
 * and spawn are bit-identical with flowsim serve's warm start off (HBSIM_FLOW_WARM=0); with
 * it on, the same within the coupling tolerance (test_cp_warm.c). */
#include "tests/testlib.h"
#include "exchange/runpath.h"
#include "exchange/summary.h"
#include "exchange/cmdline.h"
#include "coupler/cp_proc.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* cases/report-10x20.ini with t_end_d = DAYS and EXTRA appended to [coupling]. */
static const char *short_report(char *path, size_t n, const char *dir, const char *tag, const char *days,
                                const char *extra)
{
    snprintf(path, n, "%s/%s.ini", dir, tag);
    FILE *f = fopen("cases/report-10x20.ini", "r");
    CHECK(f != NULL);
    static char text[65536];
    size_t l = 0;
    char line[4096];
    int in_coupling = 0, had_coupling = 0;
    while (f && fgets(line, sizeof line, f)) {
        if (line[0] == '[') {
            if (in_coupling && extra) l += (size_t)snprintf(text + l, sizeof text - l, "%s\n", extra);
            in_coupling = !strncmp(line, "[coupling]", 10);
            had_coupling |= in_coupling;
        }
        if (!strncmp(line, "t_end_d", 7)) l += (size_t)snprintf(text + l, sizeof text - l, "t_end_d = %s\n", days);
        else l += (size_t)snprintf(text + l, sizeof text - l, "%s", line);
    }
    if (f) fclose(f);
    if (extra && (in_coupling || !had_coupling))
        l += (size_t)snprintf(text + l, sizeof text - l, "%s%s\n", had_coupling ? "" : "[coupling]\n", extra);
    t_write_text(path, text);
    return path;
}

/* Same history.csv (cmp) and same final exchange files (exchange diff, no tolerance). */
static void identical_runs(const char *a, const char *b, int same_calls)
{
    char out[8192];
    CHECK_MSG(t_run(out, sizeof out, "cmp %s/history.csv %s/history.csv", a, b) == 0, "%s", out);
    ex_run_index ia, ib;
    CHECK_INT(ex_run_scan(a, &ia), 0);
    CHECK_INT(ex_run_scan(b, &ib), 0);
    CHECK_INT(ia.n_steps, ib.n_steps);
    if (ia.n_steps > 0 && ia.n_steps == ib.n_steps) {
        const ex_run_step *sa = &ia.steps[ia.n_steps - 1], *sb = &ib.steps[ib.n_steps - 1];
        CHECK_INT(sa->iters[sa->n_iter - 1], sb->iters[sb->n_iter - 1]);
        static const char *const kinds[2] = {"flow_to_mech", "mech_to_flow"};
        for (int k = 0; k < 2; k++) {
            char pa[4096], pb[4096];
            CHECK_INT(ex_run_exchange_path(a, sa->step, sa->iters[sa->n_iter - 1], kinds[k], pa, sizeof pa), 0);
            CHECK_INT(ex_run_exchange_path(b, sb->step, sb->iters[sb->n_iter - 1], kinds[k], pb, sizeof pb), 0);
            CHECK_MSG(t_run(out, sizeof out, "cmp %s %s || %s/exchange diff %s %s", pa, pb, t_bin(), pa, pb) == 0, "%s", out);
        }
    }
    ex_run_index_free(&ia);
    ex_run_index_free(&ib);
    char ja[4096], jb[4096];
    snprintf(ja, sizeof ja, "%s/summary.json", a);
    snprintf(jb, sizeof jb, "%s/summary.json", b);
    CHECK(t_json_num(ja, "results.settlement_top_max_m") == t_json_num(jb, "results.settlement_top_max_m"));
    CHECK(t_json_num(ja, "results.well_pressure_min_pa") == t_json_num(jb, "results.well_pressure_min_pa"));
    CHECK(t_json_num(ja, "counts.steps") == t_json_num(jb, "counts.steps"));
    if (same_calls) {
        CHECK(t_json_num(ja, "counts.flow_calls") == t_json_num(jb, "counts.flow_calls"));
        CHECK(t_json_num(ja, "counts.mech_calls") == t_json_num(jb, "counts.mech_calls"));
    }
}

TEST(cp_workers_persistent_matches_spawn)
{
    const char *d = t_tmpdir();
    static char scb[2][4096];
    char out[8192], rs[4096], rp[4096], re[4096], js[8192];
    const char *sc = short_report(scb[0], sizeof scb[0], d, "rep", "1", NULL);
    const char *scp = short_report(scb[1], sizeof scb[0], d, "rep_p", "1", "workers = persistent");
    snprintf(rs, sizeof rs, "%s/spawn", d);
    snprintf(rp, sizeof rp, "%s/persistent", d);
    snprintf(re, sizeof re, "%s/env", d);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --quiet", t_bin(), sc, rs) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "HBSIM_FLOW_WARM=0 %s/coupler run %s --out %s --quiet", t_bin(), scp, rp) == 0,
              "%s", out);
    /* the environment overrides the scene */
    CHECK_MSG(t_run(out, sizeof out, "HBSIM_FLOW_WARM=0 HBSIM_CP_WORKERS=persistent %s/coupler run %s --out %s --quiet", t_bin(), sc,
                    re) == 0,
              "%s", out);
    snprintf(js, sizeof js, "%s/summary.json", rs);
    CHECK(!strcmp(t_json_str(js, "workers"), "spawn"));
    double spawn_s = t_json_num(js, "wall_s.spawn"), calls = t_json_num(js, "counts.flow_calls") + t_json_num(js, "counts.mech_calls");
    snprintf(js, sizeof js, "%s/summary.json", rp);
    CHECK(!strcmp(t_json_str(js, "workers"), "persistent"));
    /* one start each; a worker is restarted only after a failed call (then retried) */
    CHECK(t_json_num(js, "worker_starts") >= 2);
    CHECK(t_json_num(js, "worker_starts") <= 2 + t_json_num(js, "counts.retries"));
    t_info("%.0f calls: spawn share %.3f s (spawn) vs %.3f s (persistent)", calls, spawn_s, t_json_num(js, "wall_s.spawn"));
    snprintf(js, sizeof js, "%s/summary.json", re);
    CHECK(!strcmp(t_json_str(js, "workers"), "persistent"));
    identical_runs(rs, rp, 1);
    identical_runs(rs, re, 1);
    /* the other way round: HBSIM_CP_WORKERS=spawn wins over the scene's persistent */
    snprintf(re, sizeof re, "%s/env_spawn", d);
    CHECK_MSG(t_run(out, sizeof out, "HBSIM_CP_WORKERS=spawn %s/coupler run %s --out %s --quiet", t_bin(), scp, re) == 0,
              "%s", out);
    snprintf(js, sizeof js, "%s/summary.json", re);
    CHECK(!strcmp(t_json_str(js, "workers"), "spawn"));
    CHECK_INT(t_run(out, sizeof out, "HBSIM_CP_WORKERS=bogus %s/coupler run %s --out %s/bad --quiet", t_bin(), sc, d), 2);
    CHECK_HAS(out, "HBSIM_CP_WORKERS");
}

TEST(cp_workers_killed_worker_is_restarted)
{
    const char *d = t_tmpdir();
    static char scb[2][4096];
    char out[8192], clean[4096], cleanp[4096], ks[4096], kp[4096], js[8192];
    const char *sc = short_report(scb[0], sizeof scb[0], d, "rep", "0.5", NULL);
    snprintf(clean, sizeof clean, "%s/clean", d);
    snprintf(cleanp, sizeof cleanp, "%s/clean_persistent", d);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --quiet", t_bin(), sc, clean) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "HBSIM_CP_WORKERS=persistent %s/coupler run %s --out %s --quiet", t_bin(), sc, cleanp) == 0,
              "%s", out);
    /* the same kill through the process-per-call path: retried, ends as the clean spawn run */
    snprintf(ks, sizeof ks, "%s/kill_spawn", d);
    CHECK_MSG(t_run(out, sizeof out, "HBSIM_CP_KILL=9 %s/coupler run %s --out %s --quiet", t_bin(), sc, ks) == 0, "%s", out);
    snprintf(js, sizeof js, "%s/summary.json", ks);
    CHECK(t_json_num(js, "counts.retries") >= 1);
    identical_runs(clean, ks, 0);
    /* call 1 is `mechsim run`, 2 the step-0 export; then flowsim (odd), mechsim (even) */
    static const int kill_at[2] = {9, 12};
    for (int i = 0; i < 2; i++) {
        snprintf(kp, sizeof kp, "%s/kill_persistent%d", d, i);
        CHECK_MSG(t_run(out, sizeof out, "HBSIM_CP_KILL=%d HBSIM_CP_WORKERS=persistent %s/coupler run %s --out %s --quiet",
                        kill_at[i], t_bin(), sc, kp) == 0, "%s", out);
        snprintf(js, sizeof js, "%s/summary.json", kp);
        CHECK(t_json_num(js, "counts.retries") >= 1);
        /* the killed worker was started again: at least one restart, at most one per failed
         * call; a kill between checkpoints took the accepted state the worker held in memory
         * (state_files = checkpoints): the run went back to its last checkpoint as a resume
         * does, with two new workers (one more session) */
        long back = (long)t_json_num(js, "counts.sessions") - 1;
        CHECK(back >= 0 && back <= 1);
        CHECK(t_json_num(js, "worker_starts") >= 3);
        CHECK(t_json_num(js, "worker_starts") <= 2 + t_json_num(js, "counts.retries") + 2 * back);
        t_info("kill at call %d: %ld return(s) to the last checkpoint, %.0f worker starts", kill_at[i], back,
               t_json_num(js, "worker_starts"));
        snprintf(js, sizeof js, "%s/logs/%s_worker.log", kp, i == 0 ? "flow" : "mech");
        CHECK_MSG(t_run(out, sizeof out, "grep -c 'worker start' %s", js) == 0, "%s", out);
        CHECK_MSG(atoi(out) >= 2, "%s: %s", js, out);
        /* a transient kill: retried at the same dt, the run ends as the clean persistent one
         * (the flow worker's warm start on: a new worker, or one that lived through the
         * mechanics worker's death, decides warm or cold as the uninterrupted one did) */
        identical_runs(cleanp, kp, 0);
    }
}

TEST(cp_workers_serve_protocol)
{
    const char *d = t_tmpdir();
    static char scb[2][4096];
    char out[8192], in[4096];
    const char *sc = short_report(scb[0], sizeof scb[0], d, "rep", "1", NULL);
    snprintf(in, sizeof in, "%s/in.txt", d);
    t_write_text(in, "--to 100\n\n--bogus 1\nquit\n--to 100 --save x.h5\n");
    CHECK_INT(t_run(out, sizeof out, "%s/flowsim serve %s < %s 2>/dev/null", t_bin(), sc, in), 0);
    CHECK_MSG(!strcmp(out, "error 2 bad command line (see the worker's log)\nerror 2 bad command line (see the worker's log)\n"),
              "%s", out);
    t_write_text(in, "batch /nonexistent/FLAC3D.INI --summary /nonexistent/x.json\nhello\n");
    CHECK_INT(t_run(out, sizeof out, "%s/mechsim serve < %s 2>/dev/null", t_bin(), in), 0);
    CHECK_MSG(!strncmp(out, "error ", 6) && strstr(out, "\nerror 2 ") != NULL, "%s", out);
    CHECK_INT(t_run(out, sizeof out, "%s/mechsim serve extra < /dev/null", t_bin()), 2);
}

/* mechsim serve reads a batch file it read before from its copy only while the file is the
 * same (identity, size, modification time: mechsim/batch.c read_batch): a file rewritten in
 * place between two calls with other commands of the same length, then replaced by another
 * file (rename), runs the commands it holds each time, as `mechsim batch` would. */
TEST(cp_workers_mechsim_serve_reads_a_changed_batch_again)
{
    const char *d = t_tmpdir();
    char out[8192], f[4096], g[4096];
    CHECK_MSG(t_run(out, sizeof out, "%s/mechsim run cases/cp-terzaghi.ini --out %s/m0", t_bin(), d) == 0, "%s", out);
    snprintf(f, sizeof f, "%s/F.ini", d);
    snprintf(g, sizeof g, "%s/G.ini", d);
    /* (the batches name the files by absolute paths: the program runs where the tests run) */
    CHECK_MSG(t_run(out, sizeof out,
                    "printf 'restore %s/m0/mech.sav\\nsave %s/a1.sav\\n' > %s && "
                    "(echo 'batch %s'; while [ ! -s %s/a1.sav ]; do sleep 0.05; done; echo 'batch %s'; sleep 0.5; "
                    "printf 'restore %s/m0/mech.sav\\nsave %s/b1.sav\\n' > %s; echo 'batch %s'; sleep 0.3; "
                    "printf 'restore %s/m0/mech.sav\\nsave %s/c1.sav\\n' > %s && mv %s %s; echo 'batch %s'; sleep 0.3) | "
                    "%s/mechsim serve 2>/dev/null | sed 's/^ok [0-9.e+-]*$/ok/'", d, d, f, f, d, f, d, d, f, f, d, d, g, g,
                    f, f, t_bin()) == 0, "[%s]", out);
    CHECK_MSG(!strcmp(out, "ok\nok\nok\nok\n"), "%s", out);
    /* the two first calls wrote a1 (the second from the copy), the third b1, the fourth c1 */
    CHECK_MSG(t_run(out, sizeof out, "cd %s && test -s a1.sav && test -s b1.sav && test -s c1.sav", d) == 0,
              "a batch changed on disk was not read again");
    CHECK_MSG(t_run(out, sizeof out, "%s/exchange diff %s/a1.sav %s/c1.sav", t_bin(), d, d) == 0, "%s", out);
}

/* `flowsim serve` takes a start state from memory only when the --state file has the bytes
 * it read or wrote: the same name with other bytes (here replaced between two calls) is
 * read from the file, and the step ends exactly as `flowsim step` from that file does. */
TEST(cp_workers_flowsim_serve_keys_states_by_content)
{
    const char *d = t_tmpdir();
    static char scb[4096];
    char out[8192], log[4096];
    const char *sc = short_report(scb, sizeof scb, d, "rep", "1", NULL);
    CHECK_MSG(t_run(out, sizeof out, "%s/flowsim step %s --to 100 --save %s/a.h5", t_bin(), sc, d) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "%s/flowsim step %s --to 200 --state %s/a.h5 --save %s/b.h5", t_bin(), sc, d, d) == 0,
              "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "%s/flowsim step %s --to 300 --state %s/b.h5 --save %s/ref.h5 --export %s/ref_f2m.h5",
                    t_bin(), sc, d, d, d) == 0, "%s", out);
    /* call 1 keeps its state until `save` writes it (a second `save` writes it again: it
     * stays kept for an --accept); call 2 starts from that state (memory); then x.h5 is
     * replaced by b.h5 */
    snprintf(log, sizeof log, "%s/serve.log", d);
    CHECK_MSG(t_run(out, sizeof out,
                    "(echo '--to 100 --save %s/x.h5 --defer-save'; echo 'save %s/x.h5'; echo 'save %s/x2.h5'; "
                    "echo '--to 250 --state %s/x.h5 --save %s/junk.h5'; sleep 1; cp %s/x.h5 %s/saved.h5; "
                    "cp %s/b.h5 %s/x.h5; echo '--to 300 --state %s/x.h5 --save %s/y.h5 --export %s/y_f2m.h5') | "
                    "%s/flowsim serve %s 2> %s | sed 's/^ok [0-9.e+-]*$/ok/'", d, d, d, d, d, d, d, d, d, d, d, d, t_bin(),
                    sc, log) == 0, "%s", out);
    CHECK_MSG(!strcmp(out, "ok\nok\nok\nok\nok\n"), "%s", out); /* (`ok T_S` read as `ok`) */
    CHECK_MSG(t_run(out, sizeof out, "%s/exchange diff %s/ref_f2m.h5 %s/y_f2m.h5", t_bin(), d, d) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "grep -c 'from memory 1 times, read 1 times.*2 deferred saves' %s", log) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "h5diff %s/a.h5 %s/x2.h5", d, d) == 0, "%s", out);
    /* the deferred save wrote what `flowsim step` wrote (h5diff: same data; it does see a change) */
    CHECK_MSG(t_run(out, sizeof out, "h5diff %s/a.h5 %s/saved.h5", d, d) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "h5diff -q %s/a.h5 %s/b.h5", d, d) != 0, "%s", out);
}

/* The workers' accepted state (docs/architecture.md 8): flowsim serve's --accept makes the
 * end state the last call kept the accepted one, `--state -` starts from it and `save
 * --accepted` writes it; mechsim's batch `accept` keeps a copy of the model and `restore -`
 * gives a copy of that. Held to the files: the state written from memory has the data
 * `flowsim step` wrote (h5diff), a call from `--state -` exports what the same call from
 * that file exports, a retry from it the same again, and a batch from `restore -` what the
 * batch from the SAV exports (exchange diff); without an accepted state, exit 2. */
TEST(cp_workers_accepted_state_in_memory_equals_the_files)
{
    const char *d = t_tmpdir();
    static char scb[4096];
    char out[8192], run[4096], f2m[8192], sav[8192];
    const char *sc = short_report(scb, sizeof scb, d, "rep", "1", NULL);
    CHECK_MSG(t_run(out, sizeof out, "%s/flowsim step %s --to 100 --save %s/a.h5", t_bin(), sc, d) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "%s/flowsim step %s --to 200 --state %s/a.h5 --save %s/b.h5 --export %s/b_f2m.h5",
                    t_bin(), sc, d, d, d) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out,
                    "(echo '--state - --to 100 --save %s/j0.h5'; echo '--to 100 --save %s/x.h5 --defer-save'; "
                    "echo '--to 200 --save %s/y.h5 --accept --state - --export %s/y_f2m.h5 --defer-save'; "
                    "echo 'save %s/acc.h5 --accepted'; echo '--to 200 --state - --save %s/z.h5 --export %s/z_f2m.h5'; "
                    "echo '--to 300 --state - --save %s/j1.h5 --accept') | %s/flowsim serve %s 2>/dev/null | "
                    "sed 's/^ok [0-9.e+-]*$/ok/'",
                    d, d, d, d, d, d, d, d, t_bin(), sc) == 0, "%s", out);
    CHECK_MSG(!strncmp(out, "error 2 ", 8) && strstr(out, "\nok\nok\nok\nok\nerror 2 ") != NULL, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "h5diff %s/a.h5 %s/acc.h5", d, d) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "%s/exchange diff %s/b_f2m.h5 %s/y_f2m.h5", t_bin(), d, d) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "%s/exchange diff %s/b_f2m.h5 %s/z_f2m.h5", t_bin(), d, d) == 0, "%s", out);
    /* mechsim: a coupled run's first SAV and a flow_to_mech file of it */
    snprintf(run, sizeof run, "%s/run", d);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --quiet", t_bin(), sc, run) == 0, "%s", out);
    snprintf(sav, sizeof sav, "%s/mech/mech_000000.sav", run);
    CHECK_INT(t_run(out, sizeof out, "ls %s/exchange/step_000001/iter_*/flow_to_mech.h5 | head -1", run), 0);
    out[strcspn(out, "\n")] = 0;
    snprintf(f2m, sizeof f2m, "%s", out);
    char txt[32768], b[4][4096];
    for (int i = 0; i < 4; i++) snprintf(b[i], sizeof b[i], "%s/b%d.ini", d, i);
    snprintf(txt, sizeof txt, "restore %s\nimport %s\nsolve\nexport %s/m_ref.h5\n", sav, f2m, d);
    t_write_text(b[0], txt);
    snprintf(txt, sizeof txt, "restore %s\naccept\nimport %s\nsolve\nexport %s/m_a.h5\n", sav, f2m, d);
    t_write_text(b[1], txt);
    snprintf(txt, sizeof txt, "restore -\nimport %s\nsolve\nexport %s/m_b.h5\n", f2m, d);
    t_write_text(b[2], txt);
    t_write_text(b[3], "restore -\n");
    CHECK_MSG(t_run(out, sizeof out, "%s/mechsim batch %s", t_bin(), b[0]) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "(echo 'batch %s'; echo 'batch %s'; echo 'batch %s') | %s/mechsim serve 2>/dev/null | "
                    "sed 's/^ok [0-9.e+-]*$/ok/'",
                    b[3], b[1], b[2], t_bin()) == 0, "%s", out);
    CHECK_MSG(!strncmp(out, "error 2 ", 8) && strstr(out, "\nok\nok\n") != NULL, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "%s/exchange diff %s/m_ref.h5 %s/m_a.h5", t_bin(), d, d) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "%s/exchange diff %s/m_ref.h5 %s/m_b.h5", t_bin(), d, d) == 0, "%s", out);
}

/* keep_iterations = accepted with persistent workers passes the candidates over the workers'
 * sockets (exchange/xblock.h) and writes only the accepted iteration's exchange files: the
 * history is bit-identical to keep_iterations = all (every iteration a file), with Aitken's
 * relaxed copy in memory too; every file of the run passes `exchange check`, and each
 * accepted step's folder holds its flow_to_mech and mech_to_flow files. */
TEST(cp_workers_in_memory_candidates_match_keep_all)
{
    const char *d = t_tmpdir();
    char out[8192], sa[4096], sb[4096], ra[4096], rb[4096];
    snprintf(sa, sizeof sa, "%s/mem.ini", d);
    snprintf(sb, sizeof sb, "%s/all.ini", d);
    snprintf(ra, sizeof ra, "%s/mem", d);
    snprintf(rb, sizeof rb, "%s/all", d);
    CHECK_INT(t_run(out, sizeof out, "sed -e 's/^t_end_s = 4500/t_end_s = 600/' -e 's/^\\[coupling\\]/[coupling]\\n"
                    "acceleration = aitken/' cases/cp-terzaghi.ini > %s && sed 's/^\\[coupling\\]/[coupling]\\n"
                    "keep_iterations = all/' %s > %s", sa, sa, sb), 0);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --workers persistent --quiet", t_bin(), sa, ra) == 0,
              "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --workers persistent --quiet", t_bin(), sb, rb) == 0,
              "%s", out);
    identical_runs(ra, rb, 1);
    CHECK_MSG(t_run(out, sizeof out, "%s/exchange check %s", t_bin(), ra) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "find %s/exchange -name 'mech_to_flow_relaxed*' | grep -c . ", ra) != 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "find %s/exchange -name 'mech_to_flow_relaxed*' | grep -c . ", rb) == 0, "%s", out);
    ex_run_index ia;
    CHECK_INT(ex_run_scan(ra, &ia), 0);
    CHECK(ia.n_steps > 3);
    for (int s = 1; s < ia.n_steps; s++) {
        const ex_run_step *st = &ia.steps[s];
        CHECK_INT(st->n_iter, 1);
        for (int k = 0; k < 2 && st->n_iter == 1; k++) {
            char p[4096];
            CHECK_INT(ex_run_exchange_path(ra, st->step, st->iters[0], k ? "mech_to_flow" : "flow_to_mech", p, sizeof p), 0);
            CHECK_MSG(t_run(out, sizeof out, "test -s %s", p) == 0, "%s missing", p);
        }
    }
    ex_run_index_free(&ia);
}

/* Summaries on the serve channel (`--summary -`, exchange/cmdline.h): flowsim serve sends
 * `summary LEN` and LEN bytes of a summary that passes the schema check, before its `ok`;
 * `--summary -` outside serve is bad input (exit 2) for flowsim step and mechsim batch; the
 * coupler's reply reader hands the summary over, and refuses a malformed summary line
 * (exit_code 1, the worker killed). */
TEST(cp_workers_summary_on_the_channel)
{
    const char *d = t_tmpdir();
    static char scb[4096];
    char out[16384], in[1024];
    const char *sc = short_report(scb, sizeof scb, d, "rep", "1", NULL);
    snprintf(in, sizeof in, "%s/in.txt", d);
    char text[1200];
    snprintf(text, sizeof text, "--to 100 --save %s/s.h5 --summary -\n", d);
    t_write_text(in, text);
    CHECK_INT(t_run(out, sizeof out, "%s/flowsim serve %s < %s 2>/dev/null", t_bin(), sc, in), 0);
    size_t len = 0;
    CHECK_MSG(sscanf(out, "summary %zu\n", &len) == 1 && len > 0, "%.200s", out);
    const char *js = strchr(out, '\n') + 1;
    CHECK(strlen(js) >= len + 3);
    /* the reply line `ok T_S`: the worker's own time on the call, at least the summary's wall_s */
    int code = -1;
    const char *msg = NULL;
    double ww = NAN;
    char rl[256];
    snprintf(rl, sizeof rl, "%s", js + len);
    CHECK_MSG(ex_serve_reply_read(rl, &code, &msg, &ww) == CM_OK && code == 0, "after the summary: '%s'", js + len);
    ex_summary *sm = NULL;
    CHECK_MSG(ex_summary_parse(js, len, "the channel's summary", &sm) == CM_OK, "%s", cm_error_msg());
    CHECK_MSG(isfinite(ww) && ww >= ex_summary_get(sm)->wall_total_s && ww < 60, "T_S %g, summary wall_s %g", ww,
              ex_summary_get(sm)->wall_total_s);
    CHECK(ex_summary_get(sm)->is_flow);
    CHECK(ex_summary_get(sm)->newton_iterations > 0);
    ex_summary_free(sm);
    CHECK_INT(t_run(out, sizeof out, "%s/flowsim step %s --to 100 --save %s/t.h5 --summary -", t_bin(), sc, d), 2);
    char ini[1100];
    snprintf(ini, sizeof ini, "%s/b.ini", d);
    t_write_text(ini, "print ratio\n");
    CHECK_INT(t_run(out, sizeof out, "%s/mechsim batch %s --summary -", t_bin(), ini), 2);
    CHECK_HAS(out, "--summary -");
    /* the reader: a summary, a frame-less ok; then a malformed summary line */
    static const char *const fake[2] = {"read l; printf 'summary 5\\n{\"a\":ok\\n'; read l",
                                        "read l; printf 'summary x\\nok\\n'; read l"};
    for (int i = 0; i < 2; i++) {
        char log[1100];
        snprintf(log, sizeof log, "%s/fake%d.log", d, i);
        char *argv[] = {"/bin/sh", "-c", (char *)fake[i], NULL};
        long calls = 0;
        cp_worker w;
        CHECK_INT(cp_worker_init(&w, argv, log, &calls), CM_OK);
        char reply[256];
        cp_proc_result res;
        CHECK_INT(cp_worker_call(&w, "go", 10, reply, sizeof reply, &res), CM_OK);
        size_t sl = 0;
        char *st = cp_worker_take_summary(&w, &sl);
        if (i == 0) {
            CHECK_MSG(res.exit_code == 0 && !strcmp(reply, "ok"), "exit %d reply '%s'", res.exit_code, reply);
            CHECK(st && sl == 5 && !memcmp(st, "{\"a\":", 5));
        } else {
            CHECK_MSG(res.exit_code == 1 && strstr(reply, "malformed"), "exit %d reply '%s'", res.exit_code, reply);
            CHECK(st == NULL);
        }
        free(st);
        cp_worker_free(&w);
    }
}

/* The split of summary.json's wall_s (docs/architecture.md 6) accounts each interval of the
 * session once: per call, the worker's wall time (its Newton or solves, file work and the
 * rest, as its own summary reports them) plus the overlapped commit beyond it plus the
 * channel make the call's round trip, and the coupler's own intervals do not overlap, so
 * flow + mech + io + spawn + other cannot exceed total (a part counted twice, as a flush
 * inside a timed commit once was, breaks it); and a call's own file work is part of its
 * time outside compute: flowsim's wall_io_s <= wall_s - wall_flow_s, mechsim's wall_s.io
 * + wall_s.mech <= wall_s.total. */
TEST(cp_workers_wall_split_adds_up)
{
    const char *d = t_tmpdir();
    static char scb[4096];
    char out[8192], rp[4096], js[4200];
    const char *sc = short_report(scb, sizeof scb, d, "rep_split", "1", "workers = persistent");
    snprintf(rp, sizeof rp, "%s/split", d);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --quiet", t_bin(), sc, rp) == 0, "%s", out);
    snprintf(js, sizeof js, "%s/summary.json", rp);
    static const char *const part[5] = {"wall_s.flow", "wall_s.mech", "wall_s.io", "wall_s.spawn", "wall_s.other"};
    double sum = 0, total = t_json_num(js, "wall_s.total");
    for (int i = 0; i < 5; i++) {
        double v = t_json_num(js, part[i]);
        CHECK_MSG(isfinite(v) && v >= 0, "%s = %g", part[i], v);
        sum += v;
    }
    CHECK_MSG(sum <= total * (1 + 1e-9), "parts %.6f s > total %.6f s", sum, total);
    CHECK(t_json_num(js, "wall_s.other") > 0); /* summaries parsed, blocks decoded: never nothing */
    /* the accepted calls' own summaries (logs/step_N/, written when the step is accepted) */
    CHECK_INT(t_run(out, sizeof out, "ls %s/logs/step_000001/*_flow.json %s/logs/step_000001/*_mech.json", rp, rp), 0);
    char fj[4096], mj[4096];
    CHECK_MSG(sscanf(out, "%4095s %4095s", fj, mj) == 2, "%s", out);
    double fw = t_json_num(fj, "wall_s"), ff = t_json_num(fj, "wall_flow_s"), fi = t_json_num(fj, "wall_io_s");
    CHECK_MSG(fi >= 0 && ff >= 0 && fi + ff <= fw * (1 + 1e-9), "%s: wall %g, flow %g, io %g", fj, fw, ff, fi);
    double mw = t_json_num(mj, "wall_s.total"), mm = t_json_num(mj, "wall_s.mech"), mi = t_json_num(mj, "wall_s.io");
    CHECK_MSG(mi >= 0 && mm > 0 && mi + mm <= mw * (1 + 1e-9), "%s: total %g, mech %g, io %g", mj, mw, mm, mi);
}
