/* test_ex_cmdline.c - the children's command-line codec (exchange/cmdline.h): what the
 * builder writes the parser reads back to the same call (numbers bit for bit), as argv and
 * as a serve line; bad arguments are refused naming the option and what was expected. */
#include "tests/testlib.h"
#include "exchange/cmdline.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static int same_str(const char *a, const char *b) { return (!a && !b) || (a && b && !strcmp(a, b)); }

static void check_same_step(const ex_flow_step *a, const ex_flow_step *b)
{
    CHECK(a->to_s == b->to_s && a->dt_s == b->dt_s);
    CHECK(same_str(a->save, b->save) && same_str(a->state, b->state) && same_str(a->mech, b->mech));
    CHECK(same_str(a->export_path, b->export_path) && same_str(a->scheme, b->scheme));
    CHECK(same_str(a->summary, b->summary) && same_str(a->iterate, b->iterate));
    CHECK_INT(a->step, b->step);
    CHECK_INT(a->iter, b->iter);
    CHECK_INT(a->newton, b->newton);
    CHECK_INT(a->no_sync, b->no_sync);
    CHECK_INT(a->defer_save, b->defer_save);
    CHECK_INT(a->accept, b->accept);
}

TEST(ex_cmdline_flow_step_round_trip)
{
    ex_flow_step a;
    ex_flow_step_init(&a);
    a.scene = "cases/s.ini";
    a.to_s = 86400.0 / 3.0 + 1e-9; /* a time that needs 17 digits */
    a.dt_s = 123.4567891234;
    a.save = "run/work/flow_000003_01.h5";
    a.state = "run/state/flow_000002.h5";
    a.mech = "run/exchange/m2f.h5";
    a.export_path = "run/exchange/f2m.h5";
    a.scheme = "jacobian";
    a.step = 3;
    a.iter = 1;
    a.summary = "run/logs/a0_i01_flow.json";
    a.no_sync = 1;
    a.defer_save = 1;
    a.accept = 1;
    ex_argv v;
    CHECK_INT(ex_flow_step_argv(&a, "bin/flowsim", &v), CM_OK);
    CHECK(!strcmp(v.argv[0], "bin/flowsim") && !strcmp(v.argv[1], "step") && !strcmp(v.argv[2], "cases/s.ini"));
    CHECK(v.argv[v.argc] == NULL);
    ex_flow_step b;
    CHECK_INT(ex_flow_step_parse(v.argc - 2, v.argv + 2, 1, &b), CM_OK);
    CHECK(same_str(b.scene, a.scene));
    check_same_step(&a, &b);
    /* the serve line: the same options, after SCENE */
    char line[4096];
    CHECK_INT(ex_argv_line(&v, 3, line, sizeof line), CM_OK);
    CHECK(!strncmp(line, "--to ", 5) && !strchr(line, '\n'));
    char *w[64];
    int n;
    CHECK_INT(ex_serve_split(line, w, 64, &n), CM_OK);
    CHECK_INT(ex_flow_step_parse(n, w, 0, &b), CM_OK);
    CHECK(b.scene == NULL);
    check_same_step(&a, &b);
    /* the Newton-iteration call */
    a.newton = 1;
    a.iterate = "run/work/it.h5";
    a.dt_s = 0;
    CHECK_INT(ex_flow_step_argv(&a, NULL, &v), CM_OK);
    CHECK_INT(ex_flow_step_parse(v.argc, v.argv, 0, &b), CM_OK);
    check_same_step(&a, &b);
}

TEST(ex_cmdline_flow_step_rejects)
{
    struct { const char *line; const char *msg; } bad[] = {
        {"--to 10", "needs --save STATE"},
        {"--save s.h5", "needs --to T_S"},
        {"--to -1 --save s.h5", "--to -1: expected a time > 0 in seconds"},
        {"--to 10 --save s.h5 --dt 0", "--dt 0: expected a time > 0 in seconds"},
        {"--to 10 --save s.h5 --dt 5s", "--dt 5s: expected a time > 0"},
        {"--to 10 --save s.h5 --dt nan", "--dt nan"},
        {"--to 10 --save s.h5 --step -2", "--step -2: expected an integer >= 0"},
        {"--to 10 --save s.h5 --newton 0", "--newton 0: expected an integer >= 1"},
        {"--to 10 --save s.h5 --iterate x.h5", "--iterate needs --newton K"},
        {"--to 10 --save s.h5 --scheme fixed", "--scheme fixed: expected time-step, iterative, jacobian or none"},
        {"--to 10 --save s.h5 --bogus", "unknown option --bogus"},
        {"--to 10 --save s.h5 scene.ini", "a serve line holds options only"},
        {"--to 10 --save", "--save needs STATE"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char line[256], *w[32];
        int n;
        snprintf(line, sizeof line, "%s", bad[i].line);
        CHECK_INT(ex_serve_split(line, w, 32, &n), CM_OK);
        ex_flow_step b;
        CHECK_MSG(ex_flow_step_parse(n, w, 0, &b) == CM_ERR_INPUT, "accepted: %s", bad[i].line);
        CHECK_HAS(cm_error_msg(), bad[i].msg);
    }
    /* a path with a space cannot go on a serve line: the builder says so (spawn instead) */
    ex_flow_step a;
    ex_flow_step_init(&a);
    a.to_s = 1;
    a.save = "my run/s.h5";
    ex_argv v;
    CHECK_INT(ex_flow_step_argv(&a, NULL, &v), CM_OK);
    char line[256];
    CHECK_INT(ex_argv_line(&v, 0, line, sizeof line), CM_ERR_INPUT);
    CHECK_HAS(cm_error_msg(), "my run/s.h5");
    CHECK_INT(ex_argv_line(&v, 0, line, 8), CM_ERR_INPUT); /* does not fit */
    a.save = NULL;
    CHECK_INT(ex_flow_step_argv(&a, NULL, &v), CM_ERR_INPUT);
}

TEST(ex_cmdline_mech_batch_save_reply)
{
    ex_mech_batch m;
    ex_mech_batch_init(&m);
    m.file = "run/logs/a0_i00_mech.ini";
    m.summary = "run/logs/a0_i00_mech.json";
    m.no_sync = 1;
    ex_argv v;
    CHECK_INT(ex_mech_batch_argv(&m, "bin/mechsim", &v), CM_OK);
    CHECK_INT(v.argc, 6);
    ex_mech_batch b;
    CHECK_INT(ex_mech_batch_parse(v.argc - 1, v.argv + 1, &b), CM_OK);
    CHECK(same_str(b.file, m.file) && same_str(b.summary, m.summary) && b.no_sync == 1);
    char line[512], *w[16];
    int n;
    CHECK_INT(ex_argv_line(&v, 1, line, sizeof line), CM_OK);
    CHECK(!strcmp(line, "batch run/logs/a0_i00_mech.ini --summary run/logs/a0_i00_mech.json --no-sync"));
    CHECK_INT(ex_serve_split(line, w, 16, &n), CM_OK);
    CHECK_INT(ex_mech_batch_parse(n, w, &b), CM_OK);
    CHECK(same_str(b.file, m.file) && same_str(b.summary, m.summary) && b.no_sync == 1);
    char bad1[] = "batch a.ini b.ini", bad2[] = "batch --summary", bad3[] = "run a.ini";
    CHECK_INT(ex_serve_split(bad1, w, 16, &n), CM_OK);
    CHECK_INT(ex_mech_batch_parse(n, w, &b), CM_ERR_INPUT);
    CHECK_HAS(cm_error_msg(), "unexpected argument b.ini");
    CHECK_INT(ex_serve_split(bad2, w, 16, &n), CM_OK);
    CHECK_INT(ex_mech_batch_parse(n, w, &b), CM_ERR_INPUT);
    CHECK_INT(ex_serve_split(bad3, w, 16, &n), CM_OK);
    CHECK_INT(ex_mech_batch_parse(n, w, &b), CM_ERR_INPUT);
    /* flowsim serve's save line, of the kept state and (--accepted) of the accepted one */
    ex_flow_save s = {"run/state/flow_000004.h5", 1, 0}, t;
    static const char *const want[2] = {"save run/state/flow_000004.h5 --no-sync",
                                        "save run/state/flow_000004.h5 --no-sync --accepted"};
    for (int acc = 0; acc < 2; acc++) {
        s.accepted = acc;
        CHECK_INT(ex_flow_save_argv(&s, &v), CM_OK);
        CHECK_INT(ex_argv_line(&v, 0, line, sizeof line), CM_OK);
        CHECK(!strcmp(line, want[acc]));
        CHECK_INT(ex_serve_split(line, w, 16, &n), CM_OK);
        CHECK_INT(ex_flow_save_parse(n, w, &t), CM_OK);
        CHECK(same_str(t.state, s.state) && t.no_sync == 1 && t.accepted == acc);
    }
    char bad4[] = "save a.h5 b.h5";
    CHECK_INT(ex_serve_split(bad4, w, 16, &n), CM_OK);
    CHECK_INT(ex_flow_save_parse(n, w, &t), CM_ERR_INPUT);
    /* too many words */
    char many[] = "a b c d e";
    CHECK_INT(ex_serve_split(many, w, 4, &n), CM_ERR_INPUT);
    /* replies */
    char path[512];
    snprintf(path, sizeof path, "%s/replies", t_tmpdir());
    FILE *f = fopen(path, "w+");
    CHECK(f != NULL);
    if (!f) return;
    CHECK_INT(ex_serve_reply(f, 0, NULL), CM_OK);
    CHECK_INT(ex_serve_reply(f, 3, "did not converge\nat step 4"), CM_OK);
    rewind(f);
    char r1[128], r2[128];
    CHECK(fgets(r1, sizeof r1, f) && fgets(r2, sizeof r2, f));
    fclose(f);
    int code;
    const char *msg;
    CHECK_INT(ex_serve_reply_parse(r1, &code, &msg), CM_OK);
    CHECK_INT(code, 0);
    CHECK(!strcmp(r2, "error 3 did not converge at step 4\n"));
    CHECK_INT(ex_serve_reply_parse(r2, &code, &msg), CM_OK);
    CHECK_INT(code, 3);
    CHECK(!strncmp(msg, "did not converge at step 4", 26));
    CHECK_INT(ex_serve_reply_parse("fine", &code, &msg), CM_ERR_FORMAT);
    CHECK_INT(ex_serve_reply_parse("error x y", &code, &msg), CM_ERR_FORMAT);
    /* `ok T_S`: the worker's time on the call, read back to the same double (17 digits) */
    const double tw = 1.0 / 3.0 * 1e-4;
    f = fopen(path, "w+");
    CHECK(f != NULL);
    if (!f) return;
    CHECK_INT(ex_serve_reply_ok(f, tw), CM_OK);
    CHECK_INT(ex_serve_reply_ok(f, NAN), CM_OK); /* no time: plain `ok` */
    rewind(f);
    CHECK(fgets(r1, sizeof r1, f) && fgets(r2, sizeof r2, f));
    fclose(f);
    double ww = 0;
    CHECK_INT(ex_serve_reply_read(r1, &code, &msg, &ww), CM_OK);
    CHECK_INT(code, 0);
    CHECK(ww == tw);
    CHECK(!strcmp(r2, "ok\n"));
    CHECK_INT(ex_serve_reply_read(r2, &code, &msg, &ww), CM_OK);
    CHECK(isnan(ww));
    CHECK_INT(ex_serve_reply_parse(r1, &code, &msg), CM_OK); /* the plain parse takes it as ok */
    CHECK_INT(code, 0);
    CHECK_INT(ex_serve_reply_read("ok -1", &code, &msg, &ww), CM_ERR_FORMAT);
    CHECK_INT(ex_serve_reply_read("ok 1e-3x", &code, &msg, &ww), CM_ERR_FORMAT);
    CHECK_INT(ex_serve_reply_read("ok nan", &code, &msg, &ww), CM_ERR_FORMAT);
}

/* The usage text comes from the table: every option the parser knows is described, once. */
TEST(ex_cmdline_usage_from_table)
{
    size_t n;
    const ex_opt *o = ex_flow_step_options(&n);
    char path[512];
    snprintf(path, sizeof path, "%s/usage", t_tmpdir());
    FILE *f = fopen(path, "w+");
    CHECK(f != NULL);
    if (!f) return;
    ex_opts_usage(f, o, n, "  ");
    long len = ftell(f);
    rewind(f);
    char text[8192] = "";
    size_t got = fread(text, 1, sizeof text - 1, f);
    text[got] = 0;
    fclose(f);
    CHECK((long)got == len);
    for (size_t i = 0; i < n; i++) {
        char head[64];
        snprintf(head, sizeof head, "  %s ", o[i].name);
        CHECK_HAS(text, head);
        CHECK(strstr(strstr(text, head) + 1, head) == NULL);
    }
    CHECK_HAS(text, "--dt DT_S");
}
