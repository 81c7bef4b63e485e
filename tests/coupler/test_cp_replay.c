/* test_cp_replay.c - tools/replay-step.sh (the plain coupling iterations of a run's next step,
 * replayed from its last accepted step with the coupler's command lines) computes what the
 * coupler computes: a run stopped after two steps is replayed for step 3, and the flow_to_mech
 * and mech_to_flow files of iterations 0 and 1 equal those of an uninterrupted run that kept
 * every iteration (spawn workers, no acceleration: the replay's calls are those of the
 * coupler). The oracle is the coupler's own run; `exchange diff` compares every field and
 * header entry but the producer, exactly. */
#include "tests/testlib.h"

#include <stdio.h>
#include <string.h>

/* cases/cp-terzaghi.ini cut down to 6 cells and a fixed step of 50 s, so that step 3 of the
 * three-step run is the step after the two-step run's last ([coupling] is the file's last
 * section: its keys are appended) */
static const char *scene(const char *dir, const char *tag, const char *t_end)
{
    static char path[8192];
    char out[4096];
    snprintf(path, sizeof path, "%s/%s.ini", dir, tag);
    int rc = t_run(out, sizeof out,
                   "sed -e 's/^nz = .*/nz = 6/' -e 's/^t_end_s = .*/t_end_s = %s/' -e 's/^dt_init_s = .*/dt_init_s = 50/' "
                   "-e 's/^dt_max_s = .*/dt_max_s = 50/' cases/cp-terzaghi.ini > %s && "
                   "printf 'dt_init_s = 50\\ndt_max_s = 50\\nkeep_iterations = all\\n' >> %s",
                   t_end, path, path);
    CHECK_MSG(rc == 0, "writing %s: %s", path, out);
    return path;
}

TEST(cp_replay_step_equals_the_coupler_iterations)
{
    const char *d = t_tmpdir();
    char out[16384];
    const char *s2 = scene(d, "two", "100");
    char r2[4096], r3[4096], rp[4096];
    snprintf(r2, sizeof r2, "%s/run2", d);
    snprintf(r3, sizeof r3, "%s/run3", d);
    snprintf(rp, sizeof rp, "%s/replay", d);
    int rc = t_run(out, sizeof out, "%s/coupler run %s --out %s --workers spawn --quiet", t_bin(), s2, r2);
    CHECK_MSG(rc == 0, "two-step run: %s", out);
    const char *s3 = scene(d, "three", "150");
    rc = t_run(out, sizeof out, "%s/coupler run %s --out %s --workers spawn --quiet", t_bin(), s3, r3);
    CHECK_MSG(rc == 0, "three-step run: %s", out);
    /* the two runs' scenes differ only in t_end, which flowsim step does not read (--to) */
    rc = t_run(out, sizeof out, "sh tools/replay-step.sh %s %s 2 %s", t_bin(), r2, rp);
    CHECK_MSG(rc == 0, "replay-step.sh: %s", out);
    CHECK_HAS(out, "step 3 of");
    for (int k = 0; k < 2; k++) {
        static const char *const kind[2][2] = {{"f2m", "flow_to_mech"}, {"m2f_out", "mech_to_flow"}};
        for (int j = 0; j < 2; j++) {
            rc = t_run(out, sizeof out, "%s/exchange diff %s/%s_%02d.h5 %s/exchange/step_000003/iter_%02d/%s.h5", t_bin(),
                       rp, kind[j][0], k, r3, k, kind[j][1]);
            CHECK_MSG(rc == 0, "iteration %d, %s: the replay differs from the coupler's run:\n%s", k, kind[j][1], out);
        }
    }
    /* and it refuses what is not a run folder, with exit 2 */
    CHECK_INT(t_run(out, sizeof out, "sh tools/replay-step.sh %s %s 1 %s/x", t_bin(), d, d), 2);
    CHECK_HAS(out, "progress.json");
}
