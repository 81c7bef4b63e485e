/* test_cp_resume.c - a coupled run survives interruption and damage exactly or refuses:
 *  - killed at >= 10 points (the coupler's own SIGKILL after a call, HBSIM_CP_SELFKILL,
 *    and SIGKILL of its process group at random times) with spawn and with persistent
 *    workers, every `coupler resume` ends with a history.csv byte-identical to the
 *    uninterrupted run (a non-round dt_init_s = 123.4567891234, so progress.json's time and
 *    next step must round-trip exactly); HBSIM_TEST_RESUME_KILLS=N for more points; also
 *    with predictor = linear (a step's first input extrapolated from the two before);
 *  - a full disk (a small tmpfs, root only) or a child's injected write failure stops the
 *    run with exit 1 and the child's message, no dt cut, the last good state intact, and a
 *    resume after space is freed gives the identical history;
 *  - a damaged run folder (truncated history.csv, damaged or truncated progress.json, a
 *    changed state file, a missing SAV) is refused with exit 2 naming the file, an
 *    uncommitted extra history row is dropped (exact recovery);
 *  - a bad scene is exit 2 naming the user's file, line and key before anything runs
 *    (`coupler check`, and `coupler run` first), a child's exit 2 during a run is exit 2,
 *    not retried, with the child's words (persistent: from the worker's log);
 *  - two runs started together into one --out: exactly one proceeds;
 *  - after a simulated power loss (the files of the steps after the last durable checkpoint
 *    gone), the checkpoint resumes to the identical history. */
#include "tests/testlib.h"
#include "tests/coupler/tiny_terzaghi.h"

#include <dirent.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    char *b = malloc(1 << 20);
    size_t n = b ? fread(b, 1, (1 << 20) - 1, f) : 0;
    fclose(f);
    if (b) b[n] = 0;
    return b;
}

static void same_history(const char *clean, const char *run, const char *what)
{
    char a[8192], b[4096], out[4096];
    snprintf(a, sizeof a, "%s/history.csv", clean);
    snprintf(b, sizeof b, "%s/history.csv", run);
    CHECK_MSG(t_run(out, sizeof out, "cmp %s %s", a, b) == 0, "%s: %s", what, out);
}

static unsigned long long rng = 0x9E3779B97F4A7C15ULL;
static double urand(void)
{
    rng = rng * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* Whether a live (not zombie) process of process group pgid remains, from /proc. */
static int group_alive(pid_t pgid)
{
    DIR *dir = opendir("/proc");
    if (!dir) return 0;
    int alive = 0;
    struct dirent *e;
    while (!alive && (e = readdir(dir))) {
        if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
        char path[300], buf[512];
        snprintf(path, sizeof path, "/proc/%s/stat", e->d_name);
        FILE *f = fopen(path, "r");
        if (!f) continue;
        size_t n = fread(buf, 1, sizeof buf - 1, f);
        fclose(f);
        buf[n] = 0;
        char *rp = strrchr(buf, ')'); /* the command name may hold spaces */
        char state = 0;
        long ppid = 0, pgrp = 0;
        if (rp && sscanf(rp + 1, " %c %ld %ld", &state, &ppid, &pgrp) == 3 && pgrp == (long)pgid && state != 'Z')
            alive = 1;
    }
    closedir(dir);
    return alive;
}

/* `coupler run` in its own process group, SIGKILLed with the group after delay_s; its
 * wait status (0 when it ended first). It returns when no process of the group is alive:
 * a child the kill caught between fork and exec holds the run folder's lock until it has
 * died (the lock's descriptor closes at exec, not at fork), and at load that can outlast
 * the coupler's own waitpid by milliseconds; a resume then is refused "in use", rightly. */
static int run_killed_after(const char *scene, const char *run, const char *workers, double delay_s)
{
    char exe[4096];
    snprintf(exe, sizeof exe, "%s/coupler", t_bin());
    pid_t pid = fork();
    if (pid == 0) {
        setpgid(0, 0);
        freopen("/dev/null", "w", stderr);
        execl(exe, exe, "run", scene, "--out", run, "--workers", workers, "--quiet", (char *)NULL);
        _exit(127);
    }
    CHECK(pid > 0);
    setpgid(pid, pid);
    struct timespec ts = {(time_t)delay_s, (long)((delay_s - (double)(time_t)delay_s) * 1e9)};
    nanosleep(&ts, NULL);
    kill(-pid, SIGKILL);
    int st = 0;
    waitpid(pid, &st, 0);
    for (int i = 0; i < 10000 && group_alive(pid); i++) { /* at most ~10 s */
        struct timespec ms = {0, 1000000};
        nanosleep(&ms, NULL);
    }
    return st;
}

static void resume_at_kill_points(const char *workers, const char *extra)
{
    const char *d = t_tmpdir();
    char out[8192], clean[4096], r[4096], sj[8192];
    const char *sc = tiny_scene(d, "tiny", extra);
    snprintf(clean, sizeof clean, "%s/clean", d);
    double w0;
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --workers %s --quiet", t_bin(), sc, clean, workers) == 0,
              "%s", out);
    clock_gettime(CLOCK_MONOTONIC, &b);
    w0 = (double)(b.tv_sec - a.tv_sec) + 1e-9 * (double)(b.tv_nsec - a.tv_nsec);
    snprintf(sj, sizeof sj, "%s/summary.json", clean);
    CHECK(t_json_num(sj, "counts.steps") == 3);
    int calls = (int)(t_json_num(sj, "counts.flow_calls") + t_json_num(sj, "counts.mech_calls"));
    const char *env = getenv("HBSIM_TEST_RESUME_KILLS");
    int kills = env && atoi(env) > 10 ? atoi(env) : 10, hit = 0, identical = 0;
    for (int i = 0; i < kills; i++) {
        snprintf(r, sizeof r, "%s/k%02d", d, i);
        char where[128];
        int rc;
        if (i % 2 == 0) {
            int call = 1 + (int)(urand() * calls);
            snprintf(where, sizeof where, "self-kill after call %d of %d", call, calls);
            rc = t_run(out, sizeof out, "HBSIM_CP_SELFKILL=%d %s/coupler run %s --out %s --workers %s --quiet", call,
                       t_bin(), sc, r, workers);
            CHECK_MSG(rc == 128 + 9, "%s: exit %d: %s", where, rc, out);
        } else {
            double delay = (0.05 + 0.9 * urand()) * w0;
            snprintf(where, sizeof where, "SIGKILL of the process group after %.3f s of %.3f s", delay, w0);
            int st = run_killed_after(sc, r, workers, delay);
            rc = WIFSIGNALED(st) ? 128 + WTERMSIG(st) : WEXITSTATUS(st);
            CHECK_MSG(rc == 0 || rc == 128 + 9, "%s: exit %d", where, rc);
        }
        hit += rc != 0;
        char pj[8192];
        snprintf(pj, sizeof pj, "%s/progress.json", r);
        if (access(pj, F_OK) != 0) {
            /* killed before its first commit: no run to resume (said so), a new run there */
            rc = t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), r);
            CHECK_MSG(rc != 0 && strstr(out, "progress.json"), "%s: resume exit %d: %s", where, rc, out);
            rc = t_run(out, sizeof out, "%s/coupler run %s --out %s --workers %s --quiet", t_bin(), sc, r, workers);
        } else {
            rc = t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), r);
        }
        CHECK_MSG(rc == 0, "%s: resume exit %d: %s", where, rc, out);
        snprintf(pj, sizeof pj, "%s/summary.json", r);
        CHECK_MSG(!strcmp(t_json_str(pj, "workers"), workers), "%s: resumed with %s workers", where,
                  t_json_str(pj, "workers"));
        same_history(clean, r, where);
        identical++;
    }
    t_info("%s workers: %d kill points (%d interrupted the run), %d resumed byte-identical; clean run %d calls, %.2f s",
           workers, kills, hit, identical, calls, w0);
    CHECK(hit >= kills / 2);
}

TEST(cp_resume_identical_at_kill_points_spawn) { resume_at_kill_points("spawn", NULL); }
TEST(cp_resume_identical_at_kill_points_persistent) { resume_at_kill_points("persistent", NULL); }
/* state_files = checkpoints with a checkpoint every 2 steps (steps 0, 2 and the last, 3):
 * kill points between checkpoints resume from the last one (history rows after it cut and
 * computed again) and at a checkpoint from it, all to the same bytes */
TEST(cp_resume_identical_at_kill_points_between_checkpoints)
{
    resume_at_kill_points("persistent", "checkpoint_steps = 2\ncheckpoint_interval_s = 1e9\n");
}
/* predictor = linear: steps 2 and 3 start from an extrapolation of the two steps before, so
 * a resumed run must find the step before's accepted mech_to_flow again (coupler/cp_run.c
 * predict_resume) */
TEST(cp_resume_identical_at_kill_points_predictor)
{
    resume_at_kill_points("persistent", "predictor = linear\n");
}

/* history.csv of a stopped run: the header and `step` rows, those of the clean run. */
static void stopped_prefix(const char *clean, const char *run, long step)
{
    char h[8192], hc[8192];
    snprintf(h, sizeof h, "%s/history.csv", run);
    snprintf(hc, sizeof hc, "%s/history.csv", clean);
    char *a = slurp(h), *b = slurp(hc);
    CHECK(a && b);
    long rows = -1;
    for (const char *c = a; *c; c++) rows += *c == '\n';
    CHECK_MSG(rows == step, "%s: history.csv has %ld rows, progress.json step %ld", run, rows, step);
    CHECK_MSG(!strncmp(a, b, strlen(a)), "%s: history.csv is not a prefix of the clean run's", run);
    free(a);
    free(b);
}

/* Progress of a stopped run: step, time and the history's rows agree with a prefix of the
 * clean run, no step was cut. */
static void stopped_at_a_commit(const char *clean, const char *run, const char *what)
{
    char pj[8192];
    snprintf(pj, sizeof pj, "%s/progress.json", run);
    long step = (long)t_json_num(pj, "step");
    CHECK_MSG(t_json_num(pj, "counts.dt_cuts") == 0, "%s", what);
    stopped_prefix(clean, run, step);
    CHECK(step < 3);
}


TEST(cp_child_write_failure_stops_keeps_state_resumes)
{
    /* launch 9 (a flowsim step of step 1) fails writing HDF5 (the fault layer: what ENOSPC
     * or EIO gives it): exit 1 with mechsim's message, no retry with a smaller step */
    const char *d = t_tmpdir();
    char out[8192], clean[4096], r[4096], sj[8192];
    const char *sc = tiny_scene(d, "tiny", NULL);
    snprintf(clean, sizeof clean, "%s/clean", d);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --quiet", t_bin(), sc, clean) == 0, "%s", out);
    snprintf(r, sizeof r, "%s/f", d);
    int rc = t_run(out, sizeof out, "HBSIM_CP_FAULT=9:h5write:1 %s/coupler run %s --out %s --quiet", t_bin(), sc, r);
    t_info("child write failure: exit %d: %.300s", rc, out);
    CHECK_INT(rc, 1);
    CHECK_HAS(out, "exited with code 1");
    CHECK_HAS(out, "cannot write");
    CHECK_HAS(out, "log ");
    snprintf(sj, sizeof sj, "%s/summary.json", r);
    CHECK(t_json_num(sj, "counts.retries") == 0);
    stopped_at_a_commit(clean, r, "h5write fault");
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), r) == 0, "%s", out);
    same_history(clean, r, "resume after the write failure");
}

TEST(cp_full_disk_stops_keeps_state_resumes)
{
    if (geteuid() != 0) { t_info("skipped: not root (a small tmpfs is mounted)"); return; }
    const char *d = t_tmpdir();
    char out[8192], clean[8192], mnt[4096], r[8192];
    const char *sc = tiny_scene(d, "tiny", NULL);
    snprintf(clean, sizeof clean, "%s/clean", d);
    snprintf(mnt, sizeof mnt, "%s/mnt", d);
    CHECK(mkdir(mnt, 0755) == 0);
    /* the clean run inside a roomy tmpfs: how much it writes there */
    if (mount("tmpfs", mnt, "tmpfs", 0, "size=16m") != 0) { t_info("skipped: cannot mount a tmpfs"); return; }
    snprintf(r, sizeof r, "%s/clean", mnt);
    int rc = t_run(out, sizeof out, "%s/coupler run %s --out %s --quiet", t_bin(), sc, r);
    CHECK_MSG(t_run(out, sizeof out, "df -k --output=used %s | tail -1", mnt) == 0, "%s", out);
    long used_k = atol(out);
    /* and what it holds at its first commit (the initial progress.json): the scene copy,
     * the mesh, the initial equilibrium (mech0/, whose SAV was also copied to mech/) and
     * step 0's exchange files and logs */
    CHECK_MSG(t_run(out, sizeof out, "cd %s && du -skc scene.ini mesh.h5 mech0 mech0/mech.sav exchange/step_000000 "
                    "logs/step_000000 | tail -1", r) == 0, "%s", out);
    long base_k = atol(out);
    CHECK(base_k > 0 && base_k < used_k);
    CHECK_MSG(rc == 0 && t_run(out, sizeof out, "cp -r %s %s", r, clean) == 0, "%s", out);
    /* each stopped run is held to the uninterrupted run with its own workers: persistent
     * flowsim warm-starts a step's later iterations (flowsim/main.c), spawn does not, so
     * the two agree within the coupling tolerance, not bit for bit; and persistent workers
     * write less (the state and SAV at checkpoints only): what it adds is its own */
    char cleanp[8192];
    snprintf(cleanp, sizeof cleanp, "%s/clean_persistent", d);
    snprintf(r, sizeof r, "%s/clean_persistent", mnt);
    CHECK_MSG(t_run(out, sizeof out, "rm -rf %s/clean && %s/coupler run %s --out %s --workers persistent --quiet", mnt,
                    t_bin(), sc, r) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "df -k --output=used %s | tail -1", mnt) == 0, "%s", out);
    long used_kw[2] = {used_k, atol(out)};
    CHECK(used_kw[1] > base_k);
    CHECK_MSG(t_run(out, sizeof out, "cp -r %s %s", r, cleanp) == 0, "%s", out);
    umount(mnt);
    const char *ref[2] = {clean, cleanp};
    /* then with room for 40 % and 75 % of what the steps add: the run must stop at some
     * write after its first commit */
    static const double frac[2] = {0.4, 0.75};
    static const char *const wk[2] = {"spawn", "persistent"};
    int stopped = 0;
    for (int i = 0; i < 2; i++) {
        char opt[64];
        snprintf(opt, sizeof opt, "size=%ldk", base_k + (long)(frac[i] * (double)(used_kw[i] - base_k)));
        CHECK(mount("tmpfs", mnt, "tmpfs", 0, opt) == 0);
        snprintf(r, sizeof r, "%s/r", mnt);
        rc = t_run(out, sizeof out, "%s/coupler run %s --out %s --workers %s --quiet", t_bin(), sc, r, wk[i]);
        t_info("%s of %ld kB (%ld kB at the first commit), %s workers: exit %d: %.240s", opt, used_kw[i], base_k, wk[i],
               rc, out);
        CHECK_MSG(rc == 1, "%s: exit %d: %s", opt, rc, out);
        CHECK(strstr(out, "cannot") || strstr(out, "disk full") || strstr(out, "No space") || strstr(out, "I/O"));
        CHECK(strstr(out, "retrying") == NULL);
        stopped_at_a_commit(ref[i], r, opt);
        /* space freed: the resume ends as the clean run */
        CHECK(mount("tmpfs", mnt, "tmpfs", MS_REMOUNT, "size=16m") == 0);
        CHECK_MSG(t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), r) == 0, "%s", out);
        same_history(ref[i], r, opt);
        stopped++;
        umount(mnt);
    }
    CHECK_INT(stopped, 2);
}

/* A run stopped after step 2 (self-kill after its last call but one), copied for each damage. */
static void damaged_copy(const char *src, const char *dst, const char *damage)
{
    char out[8192];
    CHECK_MSG(t_run(out, sizeof out, "rm -rf %s && cp -a %s %s && cd %s && %s", dst, src, dst, dst, damage) == 0,
              "%s: %s", damage, out);
}

/* Every call the test hooks number in the run of folder clean (cp_proc.h): the launches and
 * worker calls of both programs, the persistent workers' separate SAV and state saves. */
static int calls_of(const char *clean)
{
    char sj[8192];
    snprintf(sj, sizeof sj, "%s/summary.json", clean);
    return (int)(t_json_num(sj, "counts.flow_calls") + t_json_num(sj, "counts.mech_calls") +
                 t_json_num(sj, "worker_sav_saves") + t_json_num(sj, "worker_state_saves"));
}

/* The run of sc into k (persistent workers) killed after the last call of its last step
 * but the final results call, i.e. before that step commits, whatever the number of
 * coupling iterations a step takes: the calls counted from the clean run's summary. */
static void killed_in_the_last_step(const char *sc, const char *clean, const char *k)
{
    char out[8192];
    CHECK_INT(t_run(out, sizeof out, "HBSIM_CP_SELFKILL=%d %s/coupler run %s --out %s --workers persistent --quiet",
                    calls_of(clean) - 1, t_bin(), sc, k), 128 + 9);
}

TEST(cp_resume_refuses_damaged_run_or_recovers_exactly)
{
    const char *d = t_tmpdir();
    char out[8192], clean[4096], k[4096], r[8192], sj[8192];
    /* 14 more monitors (16 in all): history.csv longer than 8 KB by step 2, so that its
     * committed bytes are read back whole (a row buffer once cut them at 8 KB) */
    char mons[4096];
    /* ([coupling] first:) every step a checkpoint: with persistent workers a commit
     * (progress.json naming a step's state and SAV) is a checkpoint's (state_files =
     * checkpoints, coupler/cp_protocol.h) */
    size_t lm = (size_t)snprintf(mons, sizeof mons, "checkpoint_interval_s = 0\n");
    for (int i = 0; i < 14; i++)
        lm += (size_t)snprintf(mons + lm, sizeof mons - lm, "[monitor MONITOR_WITH_A_LONG_LABEL_%02d]\ncell = %d\n", i, i % 4);
    const char *sc = tiny_scene(d, "tiny", mons);
    snprintf(clean, sizeof clean, "%s/clean", d);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --workers persistent --quiet", t_bin(), sc, clean) == 0,
              "%s", out);
    snprintf(k, sizeof k, "%s/killed", d);
    /* killed late in step 3, after its last call: steps 1 and 2 are committed */
    killed_in_the_last_step(sc, clean, k);
    snprintf(sj, sizeof sj, "%s/progress.json", k);
    CHECK(t_json_num(sj, "step") == 2);
    CHECK(t_json_num(sj, "files_fnv1a.history_bytes") > 8192);
    static const struct { const char *damage, *named; } bad[] = {
        {"head -n 2 history.csv > h && mv h history.csv", "history.csv"},            /* a row lost */
        {"truncate -s -7 history.csv", "history.csv"},                             /* a row cut short */
        {"sed -i 's/^1,123.4567891,/1,123.4567892,/' history.csv", "history.csv"}, /* a value changed */
        {"truncate -s 300 progress.json", "progress.json"},
        {"sed -i 's/\"time_s\": 308/\"time_s\": 309/' progress.json", "progress.json"},
        {"sed -i 's/\"dt_next_s\": /\"dt_next_s\": -/' progress.json", "progress.json"},
        {"printf 'x' | dd of=state/flow_000002.h5 bs=1 seek=2000 conv=notrunc 2>/dev/null", "flow_000002.h5"},
        {"rm mech/mech_000002.sav", "mech_000002.sav"},
        {"f=$(sed -n 's/^  \"mech_to_flow\": \"\\(.*\\)\",$/\\1/p' progress.json) && test -f \"$f\" && "
         "printf 'x' | dd of=\"$f\" bs=1 seek=3000 conv=notrunc 2>/dev/null", "mech_to_flow.h5"},
        {"echo '; edited' >> scene.ini", "scene.ini"},
    };
    int refused = 0;
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        snprintf(r, sizeof r, "%s/bad%zu", d, i);
        damaged_copy(k, r, bad[i].damage);
        int rc = t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), r);
        CHECK_MSG(rc == 2, "%s: exit %d: %s", bad[i].damage, rc, out);
        CHECK_MSG(strstr(out, bad[i].named) != NULL, "%s: the message does not name %s: %s", bad[i].damage,
                  bad[i].named, out);
        refused++;
    }
    t_info("%d damaged run folders refused with exit 2 naming the file", refused);
    /* an uncommitted extra row (a step that wrote history.csv but did not commit): dropped */
    snprintf(r, sizeof r, "%s/extra_row", d);
    damaged_copy(k, r, "tail -n 1 history.csv | sed 's/^2,/3,/' >> history.csv");
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), r) == 0, "%s", out);
    same_history(clean, r, "extra uncommitted row");
    /* and the untouched copy resumes to the clean run */
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), k) == 0, "%s", out);
    same_history(clean, k, "undamaged");
}

/* killed_in_the_last_step, then progress.json and checkpoint.json hold these steps. */
static void killed_with_records(const char *sc, const char *clean, const char *k, long progress, long checkpoint)
{
    char pj[8192], ck[8192];
    killed_in_the_last_step(sc, clean, k);
    snprintf(pj, sizeof pj, "%s/progress.json", k);
    snprintf(ck, sizeof ck, "%s/checkpoint.json", k);
    CHECK_INT((long)t_json_num(pj, "step"), progress);
    CHECK_INT((long)t_json_num(ck, "step"), checkpoint);
}

/* The 4-step column (t_end_s = 1000: 123.46, 185.19, 277.78, 413.57 s) with a checkpoint
 * every 2 steps and no wall-time cadence (checkpoints at steps 0, 2 and 4), plus extra
 * [coupling] lines; its uninterrupted run with persistent workers into clean (n bytes). */
static const char *four_steps(const char *d, const char *tag, const char *extra, char *clean, size_t n)
{
    char out[8192], ex[1024];
    snprintf(ex, sizeof ex, "checkpoint_steps = 2\ncheckpoint_interval_s = 1e9\n%s", extra ? extra : "");
    const char *sc = tiny_scene(d, tag, ex);
    CHECK_INT(t_run(out, sizeof out, "sed -i 's/^t_end_s = 400$/t_end_s = 1000/' %s", sc), 0);
    snprintf(clean, n, "%s/clean", d);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --workers persistent --quiet", t_bin(), sc, clean) == 0,
              "%s", out);
    return sc;
}

/* Durable checkpoints ([coupling] checkpoint_steps = 2, no wall-time cadence): the tiny
 * column to t_end = 1000 s is 4 steps (123.46, 185.19, 277.78, 413.57 s), checkpoints at
 * steps 0, 2 and 4 (the last step always). Killed in step 4, the run has committed step 3
 * (progress.json, by rename) while checkpoint.json names step 2, whose state and SAV must
 * still be there. A power loss is simulated by removing what only the step-3 commit named
 * (its state and SAV were never fsynced): the resume refuses, naming the missing file and
 * the checkpoint; put back, the checkpoint resumes to a history byte-identical to the
 * uninterrupted run's, and exchange check passes on the resumed folder. */
TEST(cp_power_loss_resumes_from_the_last_durable_checkpoint)
{
    const char *d = t_tmpdir();
    char out[8192], clean[4096], k[4096], r[8192], sj[8192], ck[8192];
    /* state_files = every_step: persistent workers that write every step's state and SAV
     * (as spawn and MPI workers always do), so that a step between checkpoints commits */
    const char *sc = four_steps(d, "ckpt", "state_files = every_step\n", clean, sizeof clean);
    snprintf(sj, sizeof sj, "%s/summary.json", clean);
    CHECK(t_json_num(sj, "counts.steps") == 4);
    snprintf(ck, sizeof ck, "%s/checkpoint.json", clean);
    CHECK(t_json_num(ck, "step") == 4); /* the last step is a checkpoint */
    snprintf(k, sizeof k, "%s/killed", d);
    killed_with_records(sc, clean, k, 3, 2);
    snprintf(ck, sizeof ck, "%s/checkpoint.json", k);
    CHECK_MSG(!strcmp(t_json_str(ck, "flow_state"), "state/flow_000002.h5"), "%s", t_json_str(ck, "flow_state"));
    CHECK_INT(t_run(out, sizeof out, "cd %s && test -f state/flow_000002.h5 && test -f mech/mech_000002.sav", k), 0);
    snprintf(r, sizeof r, "%s/lost", d);
    damaged_copy(k, r, "rm state/flow_000003.h5 mech/mech_000003.sav");
    int rc = t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), r);
    CHECK_MSG(rc == 2 && strstr(out, "flow_000003.h5") && strstr(out, "checkpoint.json"), "exit %d: %s", rc, out);
    CHECK_INT(t_run(out, sizeof out, "cp %s/checkpoint.json %s/progress.json", r, r), 0);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), r) == 0, "%s", out);
    same_history(clean, r, "resumed from the checkpoint");
    CHECK_MSG(t_run(out, sizeof out, "%s/exchange check -q %s", t_bin(), r) == 0, "%s", out);
    /* and the killed run itself resumes from its last commit, to the same history */
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), k) == 0, "%s", out);
    same_history(clean, k, "resumed from the last commit");
}

/* state_files = checkpoints (the default; coupler/cp_protocol.h): the persistent workers
 * keep each accepted step's state in memory, and only the checkpoints (steps 0, 2 and 4 of
 * the 4-step column, as above) write it. Killed in step 4, the run's progress.json is the
 * checkpoint of step 2 (checkpoint.json, the same file), no state or SAV of step 3 was
 * ever written, while step 3's exchange files and its history row are on disk; the resume
 * cuts that row and computes step 3 again, to the uninterrupted run's history. */
TEST(cp_kill_between_checkpoints_resumes_from_the_last_one)
{
    const char *d = t_tmpdir();
    char out[8192], clean[4096], k[4096], sj[8192];
    const char *sc = four_steps(d, "mem", NULL, clean, sizeof clean);
    snprintf(sj, sizeof sj, "%s/summary.json", clean);
    CHECK(t_json_num(sj, "counts.steps") == 4);
    /* two checkpoints wrote a state and a SAV (steps 2 and 4), not four steps */
    CHECK_INT((int)t_json_num(sj, "worker_state_saves"), 2);
    CHECK_INT((int)t_json_num(sj, "worker_sav_saves"), 2);
    snprintf(k, sizeof k, "%s/killed", d);
    killed_with_records(sc, clean, k, 2, 2);
    CHECK_INT(t_run(out, sizeof out, "cd %s && test -f state/flow_000002.h5 && test -f mech/mech_000002.sav && "
                    "test ! -e state/flow_000003.h5 && test ! -e mech/mech_000003.sav && "
                    "ls exchange/step_000003/iter_*/flow_to_mech.h5 exchange/step_000003/iter_*/mech_to_flow.h5 && "
                    "test $(wc -l < history.csv) = 4", k), 0);
    CHECK_MSG(t_run(out, sizeof out, "%s/exchange check -q %s", t_bin(), k) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), k) == 0, "%s", out);
    same_history(clean, k, "resumed from the checkpoint of step 2");
}

/* A worker killed (HBSIM_CP_KILL: SIGKILL before a call is sent) takes the accepted
 * state it held in memory with it: the coupler goes back to the last checkpoint, as
 * `coupler resume` does from the folder, with new workers, saying so, and the run ends as
 * the uninterrupted one (history.csv byte-identical); a kill in a step that starts from a
 * checkpoint (its files on disk) is retried in place. Kill points over the whole run, the
 * 4-step column with checkpoints at steps 0, 2 and 4. */
TEST(cp_killed_worker_goes_back_to_the_last_checkpoint)
{
    const char *d = t_tmpdir();
    char out[16384], clean[4096], r[4096], sj[8192];
    const char *sc = four_steps(d, "wk", NULL, clean, sizeof clean);
    int calls = calls_of(clean), back = 0, in_place = 0;
    for (int call = 3; call <= calls; call += 2) {
        snprintf(r, sizeof r, "%s/k%02d", d, call);
        int rc = t_run(out, sizeof out, "HBSIM_CP_KILL=%d %s/coupler run %s --out %s --workers persistent 2>&1", call,
                       t_bin(), sc, r);
        CHECK_MSG(rc == 0, "kill at call %d of %d: exit %d: %.2000s", call, calls, rc, out);
        same_history(clean, r, "a worker killed");
        snprintf(sj, sizeof sj, "%s/summary.json", r);
        long sessions = (long)t_json_num(sj, "counts.sessions");
        CHECK(sessions == 1 || sessions == 2);
        if (sessions == 2) {
            back++;
            CHECK_HAS(out, "back to the last checkpoint");
            CHECK_HAS(out, "which was in its memory only");
            CHECK(strstr(out, "flow worker") || strstr(out, "mechanics worker"));
        } else in_place++;
    }
    t_info("%d kill points of %d calls: %d went back to the last checkpoint, %d retried in place", back + in_place, calls,
           back, in_place);
    CHECK(back >= 2);
    CHECK(in_place >= 1);
}

/* The n-th call number (1-based, in the log's order) of the calls that started step 2 in a
 * run's flow worker log (one a session: its first flow call of that step); 0 if fewer. */
static int step2_start(const char *run, int nth)
{
    char out[4096];
    if (t_run(out, sizeof out, "awk '/^== call [0-9]+: .* --step 2 --iter 0 / {sub(\":\", \"\", $3); print $3}' "
              "%s/logs/flow_worker.log | sed -n %dp", run, nth) != 0) return 0;
    return atoi(out);
}

/* The going back is bounded (coupler/cp_run.c CP_ROLLBACKS = 3): a worker killed in step 2
 * of the 4-step column with a checkpoint at step 0 only (step 1's state in memory) sends the
 * run back to step 0, and a fourth such kill in one command stops it there with the reason,
 * still resumable: `coupler resume` ends with the uninterrupted run's history. The kill
 * points: the first call of step 2, and after each return the same call of the session's
 * repeat (a session after a return makes the same calls: its period read from a run with
 * the first kill only). */
TEST(cp_stops_after_three_returns_to_the_last_checkpoint)
{
    const char *d = t_tmpdir();
    char out[16384], clean[4096], one[4096], r[4096], pj[8192];
    const char *sc = tiny_scene(d, "rb", "checkpoint_steps = 100\ncheckpoint_interval_s = 1e9\n");
    CHECK_INT(t_run(out, sizeof out, "sed -i 's/^t_end_s = 400$/t_end_s = 1000/' %s", sc), 0);
    snprintf(clean, sizeof clean, "%s/clean", d);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --workers persistent --quiet", t_bin(), sc, clean) == 0,
              "%s", out);
    int k0 = step2_start(clean, 1);
    CHECK(k0 > 0);
    snprintf(one, sizeof one, "%s/one", d);
    CHECK_MSG(t_run(out, sizeof out, "HBSIM_CP_KILL=%d %s/coupler run %s --out %s --workers persistent 2>&1", k0, t_bin(),
                    sc, one) == 0, "one kill at call %d: %.2000s", k0, out);
    CHECK_HAS(out, "back to the last checkpoint (1 of at most 3)");
    same_history(clean, one, "one return to the last checkpoint");
    int p = step2_start(one, 2) - k0; /* the session after the return: its step 2 starts p calls later */
    CHECK_MSG(p > 0, "no second start of step 2 in %s/logs/flow_worker.log", one);
    snprintf(r, sizeof r, "%s/four", d);
    int rc = t_run(out, sizeof out, "HBSIM_CP_KILL=%d,%d,%d,%d %s/coupler run %s --out %s --workers persistent 2>&1", k0,
                   k0 + p, k0 + 2 * p, k0 + 3 * p, t_bin(), sc, r);
    CHECK_MSG(rc == 1, "four kills (calls %d + %d k): exit %d: %.3000s", k0, p, rc, out);
    CHECK_HAS(out, "back to the last checkpoint (3 of at most 3)");
    CHECK_HAS(out, "the run went back to its last checkpoint 3 times in this command and stops there");
    CHECK(!t_contains(out, "(4 of at most 3)"));
    snprintf(pj, sizeof pj, "%s/progress.json", r);
    CHECK_INT((long)t_json_num(pj, "step"), 0);
    CHECK_MSG(t_run(out, sizeof out, "%s/exchange check -q %s", t_bin(), r) == 0, "%s", out);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), r) == 0, "%s", out);
    same_history(clean, r, "resumed after the run stopped going back");
}

/* A session that fails with its workers alive ends with a checkpoint of its last accepted
 * step (state_files = checkpoints: written from the workers' memory, coupler/cp_run.c
 * checkpoint_at_failure), so the steps since the last checkpoint are kept. The failure: a
 * worker's N-th rename fails (HBSIM_CP_FAULT=0:rename:N, call 0 the workers' start: every
 * worker runs with HBSIM_FAULT=rename:N), for a few N, so that one lands in the saves of
 * the step-4 checkpoint after step 3 (no checkpoint) was accepted. Each stopped run holds a
 * prefix of the uninterrupted history as far as progress.json says, and its resume ends
 * byte-identical to it. */
TEST(cp_failed_session_ends_with_a_checkpoint)
{
    const char *d = t_tmpdir();
    char out[16384], clean[4096], r[4096], pj[8192];
    const char *sc = four_steps(d, "fail", NULL, clean, sizeof clean);
    int kept = 0, failed = 0;
    for (int nth = 2; nth <= 6; nth++) {
        snprintf(r, sizeof r, "%s/f%d", d, nth);
        int rc = t_run(out, sizeof out, "HBSIM_CP_FAULT=0:rename:%d %s/coupler run %s --out %s --workers persistent 2>&1",
                       nth, t_bin(), sc, r);
        if (rc == 0) { same_history(clean, r, "no fault hit"); continue; }
        CHECK_MSG(rc == 1, "rename %d: exit %d: %.2000s", nth, rc, out);
        CHECK_HAS(out, "injected fault");
        failed++;
        snprintf(pj, sizeof pj, "%s/progress.json", r);
        long step = (long)t_json_num(pj, "step");
        if (strstr(out, "the session ends with a checkpoint of step 3")) {
            kept++;
            CHECK_INT(step, 3); /* not the checkpoint of step 2 */
            CHECK_INT(t_run(out, sizeof out, "cd %s && test -f state/flow_000003.h5 && test -f mech/mech_000003.sav", r), 0);
        }
        stopped_prefix(clean, r, step);
        CHECK_MSG(t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), r) == 0, "rename %d: %s", nth, out);
        same_history(clean, r, "resumed after the fault");
    }
    t_info("%d runs stopped by the fault, %d ended with a checkpoint of step 3", failed, kept);
    CHECK(kept >= 1);
}

/* bin_dir with a flowsim that passes `check` and fails every `step`/`serve` with exit 2 */
static const char *bad_input_bin(const char *d)
{
    static char dir[4096];
    char path[8192], text[8192], real[4096];
    snprintf(dir, sizeof dir, "%s/fakebin", d);
    CHECK(mkdir(dir, 0755) == 0);
    CHECK(realpath(t_bin(), real) != NULL);
    snprintf(path, sizeof path, "%s/flowsim", dir);
    snprintf(text, sizeof text,
             "#!/bin/sh\ncase \"$1\" in step|serve) echo 'flowsim: fake.ini:7: [solver] tol_rel = -1: out of range, "
             "expected a number > 0' >&2; exit 2;; esac\nexec %s/flowsim \"$@\"\n", real);
    t_write_text(path, text);
    CHECK(chmod(path, 0755) == 0);
    snprintf(path, sizeof path, "%s/mechsim", dir);
    char target[4200];
    snprintf(target, sizeof target, "%s/mechsim", real);
    CHECK(symlink(target, path) == 0);
    return dir;
}

TEST(cp_bad_scene_is_exit_2_naming_the_users_file)
{
    const char *d = t_tmpdir();
    char out[8192], p[4096], run[4096], sj[8192];
    /* line 40 of cases/cp-terzaghi.ini is [boundary TOP]'s face */
    snprintf(p, sizeof p, "%s/x.ini", d);
    CHECK_INT(t_run(out, sizeof out, "sed 40d cases/cp-terzaghi.ini > %s", p), 0);
    static const char *const wk[2] = {"spawn", "persistent"};
    for (int i = 0; i < 2; i++) {
        snprintf(run, sizeof run, "%s/xr_%s", d, wk[i]);
        int rc = t_run(out, sizeof out, "%s/coupler run %s --workers %s --out %s", t_bin(), p, wk[i], run);
        t_info("%s: exit %d: %.200s", wk[i], rc, out);
        CHECK_INT(rc, 2);
        char want[4200];
        snprintf(want, sizeof want, "%s:39:", p);
        CHECK_HAS(out, want);
        CHECK_HAS(out, "face");
        CHECK(strstr(out, "scene.ini") == NULL && strstr(out, "retrying") == NULL);
        CHECK(access(run, F_OK) != 0); /* refused before the run folder was made */
    }
    CHECK_INT(t_run(out, sizeof out, "%s/coupler check %s", t_bin(), p), 2);
    CHECK_HAS(out, "face");
    /* a mechanics key: mechsim check */
    CHECK_INT(t_run(out, sizeof out, "sed 's/^bulk_modulus_pa = 50e6/bulk_modulus_pa = -5/' cases/cp-terzaghi.ini > %s", p), 0);
    CHECK_INT(t_run(out, sizeof out, "%s/coupler check %s", t_bin(), p), 2);
    CHECK_HAS(out, "bulk_modulus_pa");
    CHECK_HAS(out, p);
    CHECK_INT(t_run(out, sizeof out, "%s/coupler check cases/cp-terzaghi.ini", t_bin()), 0);
    CHECK_INT(t_run(out, sizeof out, "%s/mechsim check cases/cp-terzaghi.ini", t_bin()), 0);
    /* a child's exit 2 in a run: exit 2 at once, its words in the message */
    char extra[4200];
    snprintf(extra, sizeof extra, "bin_dir = %s\n", bad_input_bin(d));
    const char *sc = tiny_scene(d, "tiny_fake", extra);
    for (int i = 0; i < 2; i++) {
        snprintf(run, sizeof run, "%s/fake_%s", d, wk[i]);
        int rc = t_run(out, sizeof out, "%s/coupler run %s --workers %s --out %s --quiet", t_bin(), sc, wk[i], run);
        t_info("child exit 2, %s: exit %d: %.240s", wk[i], rc, out);
        CHECK_INT(rc, 2);
        CHECK_HAS(out, "tol_rel = -1");
        snprintf(sj, sizeof sj, "%s/summary.json", run);
        CHECK(t_json_num(sj, "counts.retries") == 0);
        CHECK(t_json_num(sj, "counts.flow_calls") == 1);
    }
}

TEST(cp_two_runs_into_one_out_one_proceeds)
{
    const char *d = t_tmpdir();
    char out[8192], run[4096], clean[4096];
    const char *sc = tiny_scene(d, "tiny", NULL);
    snprintf(run, sizeof run, "%s/shared", d);
    snprintf(clean, sizeof clean, "%s/clean", d);
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler run %s --out %s --workers persistent --quiet", t_bin(), sc, clean) == 0,
              "%s", out);
    CHECK_INT(t_run(out, sizeof out,
                    "B=%s; ($B/coupler run %s --out %s --workers persistent --quiet > %s/a.txt 2>&1; echo $? > %s/a.rc) & "
                    "($B/coupler run %s --out %s --workers persistent --quiet > %s/b.txt 2>&1; echo $? > %s/b.rc) & wait",
                    t_bin(), sc, run, d, d, sc, run, d, d), 0);
    CHECK_INT(t_run(out, sizeof out, "cat %s/a.rc %s/b.rc | sort | tr '\\n' ' '", d, d), 0);
    t_info("exit codes %s", out);
    CHECK_MSG(!strcmp(out, "0 2 "), "%s", out);
    CHECK_INT(t_run(out, sizeof out, "cat %s/a.txt %s/b.txt", d, d), 0);
    CHECK(strstr(out, "is in use by pid") || strstr(out, "already holds a run"));
    same_history(clean, run, "the run that proceeded");
    /* a resume of a finished run is fine, and a resume of a folder in use is refused */
    CHECK_MSG(t_run(out, sizeof out, "%s/coupler resume %s --quiet", t_bin(), run) == 0, "%s", out);
    CHECK_INT(t_run(out, sizeof out, "flock -n %s/.lock %s/coupler resume %s --quiet", run, t_bin(), run), 2);
    CHECK_HAS(out, "in use by pid");
}
