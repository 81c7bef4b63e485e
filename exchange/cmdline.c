/* cmdline.c - the children's command lines and serve lines (see cmdline.h). */
#include "exchange/cmdline.h"
#include "common/status.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#define F(m) offsetof(ex_flow_step, m)
/* The order is the order the builder writes them in. */
static const ex_opt FLOW_OPTS[] = {
    {"--to", EX_ARG_TIME, "T_S", F(to_s), "advance to this time, s (required)"},
    {"--save", EX_ARG_PATH, "STATE", F(save), "write the end state here (required; with --newton the "
                                              "accepted state or the new iterate)"},
    {"--state", EX_ARG_PATH, "STATE0", F(state), "start from this state (default: the scene's initial state; serve: `-`, "
                                                 "the worker's accepted state in memory)"},
    {"--mech", EX_ARG_PATH, "M2F.h5", F(mech), "apply this mech_to_flow file's update at the start (serve: `-`, the frame sent with the line)"},
    {"--export", EX_ARG_PATH, "F2M.h5", F(export_path), "write the flow_to_mech file here (serve: `-`, a frame before the reply)"},
    {"--scheme", EX_ARG_SCHEME, "S", F(scheme), "coupling scheme: time-step, iterative, jacobian or none"},
    {"--step", EX_ARG_COUNT, "N", F(step), "the coupled step (a tag in the exported file)"},
    {"--iter", EX_ARG_COUNT, "K", F(iter), "the coupling iteration (a tag in the exported file)"},
    {"--dt", EX_ARG_TIME, "DT_S", F(dt_s), "the first time step, s (default: the start state's dt_next_s; "
                                           "with --newton the one step ends at --to)"},
    {"--summary", EX_ARG_PATH, "FILE.json", F(summary), "write this call's summary (exchange/summary.h; `-` in serve: on the reply channel)"},
    {"--no-sync", EX_ARG_FLAG, NULL, F(no_sync), "publish files atomically but without fsync (the coupler "
                                                 "makes durable what it accepts)"},
    {"--newton", EX_ARG_POSITIVE, "K", F(newton), "at most K Newton iterations of the one step to --to"},
    {"--iterate", EX_ARG_PATH, "X.h5", F(iterate), "go on from this Newton iterate of earlier calls (needs "
                                                   "--newton)"},
    {"--defer-save", EX_ARG_FLAG, NULL, F(defer_save), "serve: keep the end state for a later `save STATE` "
                                                       "line (step: ignored)"},
    {"--accept", EX_ARG_FLAG, NULL, F(accept), "serve: before this call, the end state the last call kept "
                                               "(--defer-save) becomes the worker's accepted state (`--state -`)"},
};
#undef F

#define M(m) offsetof(ex_mech_batch, m)
static const ex_opt MECH_OPTS[] = {
    {"--summary", EX_ARG_PATH, "PATH", M(summary), "write this call's summary (exchange/summary.h; `-` in serve: on the reply channel)"},
    {"--no-sync", EX_ARG_FLAG, NULL, M(no_sync), "publish files atomically but without fsync"},
    {"--brief", EX_ARG_FLAG, NULL, M(brief), "a summary without the per-solve stress paths (the coupler's "
                                             "per-iteration calls: the paths grow with every solve)"},
};
#undef M

#define NOPT(t) (sizeof t / sizeof t[0])

const ex_opt *ex_flow_step_options(size_t *n) { *n = NOPT(FLOW_OPTS); return FLOW_OPTS; }
const ex_opt *ex_mech_batch_options(size_t *n) { *n = NOPT(MECH_OPTS); return MECH_OPTS; }

void ex_flow_step_init(ex_flow_step *a) { memset(a, 0, sizeof *a); }
void ex_mech_batch_init(ex_mech_batch *a) { memset(a, 0, sizeof *a); }

/* ---------------------------------------------------------------- building */

static void v_reset(ex_argv *v) { v->argc = 0; v->used = 0; v->argv[0] = NULL; }

static int v_add(ex_argv *v, const char *w)
{
    if (v->argc >= EX_ARGV_MAX) CM_FAIL(CM_ERR_INTERNAL, "cmdline: more than %d words", EX_ARGV_MAX);
    v->argv[v->argc++] = (char *)w;
    v->argv[v->argc] = NULL;
    return CM_OK;
}

static int v_addf(ex_argv *v, const char *fmt, double x, long k, int is_num)
{
    size_t room = sizeof v->buf - v->used;
    int l = is_num ? snprintf(v->buf + v->used, room, fmt, x) : snprintf(v->buf + v->used, room, fmt, k);
    if (l < 0 || (size_t)l >= room) CM_FAIL(CM_ERR_INTERNAL, "cmdline: number buffer full");
    char *w = v->buf + v->used;
    v->used += (size_t)l + 1;
    return v_add(v, w);
}

/* The options of table t set in the struct at base, in the table's order. */
static int add_opts(ex_argv *v, const ex_opt *t, size_t n, const void *base)
{
    const char *b = base;
    for (size_t i = 0; i < n; i++) {
        const ex_opt *o = &t[i];
        const void *p = b + o->offset;
        switch (o->kind) {
        case EX_ARG_PATH: case EX_ARG_SCHEME: {
            const char *s = *(const char *const *)p;
            if (s && *s) { CM_TRY(v_add(v, o->name)); CM_TRY(v_add(v, s)); }
            break;
        }
        case EX_ARG_TIME: {
            double x = *(const double *)p;
            if (x != 0) {
                if (!isfinite(x) || x < 0) CM_FAIL(CM_ERR_INPUT, "cmdline: %s %g: expected a time > 0 in seconds", o->name, x);
                CM_TRY(v_add(v, o->name));
                CM_TRY(v_addf(v, "%.17g", x, 0, 1));
            }
            break;
        }
        case EX_ARG_COUNT: case EX_ARG_POSITIVE: {
            long k = *(const long *)p;
            if (k < 0) CM_FAIL(CM_ERR_INPUT, "cmdline: %s %ld: expected an integer >= 0", o->name, k);
            /* counts are tags: always written; a positive count's 0 means "not given" */
            if (o->kind == EX_ARG_COUNT || k > 0) { CM_TRY(v_add(v, o->name)); CM_TRY(v_addf(v, "%ld", 0, k, 0)); }
            break;
        }
        case EX_ARG_FLAG:
            if (*(const int *)p) CM_TRY(v_add(v, o->name));
            break;
        }
    }
    return CM_OK;
}

static int flow_check(const ex_flow_step *a, const char *where);

int ex_flow_step_argv(const ex_flow_step *a, const char *program, ex_argv *out)
{
    v_reset(out);
    CM_TRY(flow_check(a, "flowsim step"));
    if (program) {
        if (!a->scene || !*a->scene) CM_FAIL(CM_ERR_INPUT, "flowsim step: no SCENE");
        CM_TRY(v_add(out, program));
        CM_TRY(v_add(out, "step"));
        CM_TRY(v_add(out, a->scene));
    }
    return add_opts(out, FLOW_OPTS, NOPT(FLOW_OPTS), a);
}

int ex_flow_save_argv(const ex_flow_save *a, ex_argv *out)
{
    v_reset(out);
    if (!a->state || !*a->state) CM_FAIL(CM_ERR_INPUT, "flowsim save: no STATE");
    CM_TRY(v_add(out, "save"));
    CM_TRY(v_add(out, a->state));
    if (a->no_sync) CM_TRY(v_add(out, "--no-sync"));
    if (a->accepted) CM_TRY(v_add(out, "--accepted"));
    return CM_OK;
}

int ex_mech_batch_argv(const ex_mech_batch *a, const char *program, ex_argv *out)
{
    v_reset(out);
    if (!a->file || !*a->file) CM_FAIL(CM_ERR_INPUT, "mechsim batch: no FILE");
    if (program) CM_TRY(v_add(out, program));
    CM_TRY(v_add(out, "batch"));
    CM_TRY(v_add(out, a->file));
    return add_opts(out, MECH_OPTS, NOPT(MECH_OPTS), a);
}

int ex_argv_line(const ex_argv *v, int from, char *line, size_t n)
{
    size_t l = 0;
    if (n) line[0] = 0;
    for (int i = from; i < v->argc; i++) {
        const char *w = v->argv[i];
        if (!*w) CM_FAIL(CM_ERR_INPUT, "serve line: word %d is empty", i - from + 1);
        if (strpbrk(w, " \t\r\n"))
            CM_FAIL(CM_ERR_INPUT, "serve line: '%s'%s%s holds white space (a serve line cannot carry it)", w,
                    i > from && v->argv[i - 1][0] == '-' ? " after " : "", i > from && v->argv[i - 1][0] == '-' ? v->argv[i - 1] : "");
        int k = snprintf(line + l, n - l, "%s%s", l ? " " : "", w);
        if (k < 0 || (size_t)k >= n - l) CM_FAIL(CM_ERR_INPUT, "serve line: longer than %zu bytes", n - 1);
        l += (size_t)k;
    }
    return CM_OK;
}

/* ---------------------------------------------------------------- parsing */

static int set_opt(const ex_opt *o, const char *arg, void *base)
{
    char *p = (char *)base + o->offset, *end = NULL;
    switch (o->kind) {
    case EX_ARG_PATH:
        if (!*arg) CM_FAIL(CM_ERR_INPUT, "%s: expected a file name, got an empty word", o->name);
        *(const char **)p = arg;
        return CM_OK;
    case EX_ARG_SCHEME:
        if (strcmp(arg, "time-step") && strcmp(arg, "iterative") && strcmp(arg, "jacobian") && strcmp(arg, "none"))
            CM_FAIL(CM_ERR_INPUT, "%s %s: expected time-step, iterative, jacobian or none", o->name, arg);
        *(const char **)p = arg;
        return CM_OK;
    case EX_ARG_TIME: {
        errno = 0;
        double x = strtod(arg, &end);
        if (end == arg || *end || errno || !isfinite(x) || !(x > 0))
            CM_FAIL(CM_ERR_INPUT, "%s %s: expected a time > 0 in seconds", o->name, arg);
        *(double *)p = x;
        return CM_OK;
    }
    case EX_ARG_COUNT: case EX_ARG_POSITIVE: {
        errno = 0;
        long k = strtol(arg, &end, 10);
        long lo = o->kind == EX_ARG_COUNT ? 0 : 1;
        if (end == arg || *end || errno || k < lo)
            CM_FAIL(CM_ERR_INPUT, "%s %s: expected an integer >= %ld", o->name, arg, lo);
        *(long *)p = k;
        return CM_OK;
    }
    default:
        *(int *)p = 1;
        return CM_OK;
    }
}

/* Options of table t from argv[i0..argc); the one positional word (if any) into *pos (NULL:
 * none allowed). what names the call in messages. */
static int parse_opts(int argc, char *const argv[], int i0, const ex_opt *t, size_t n, void *base,
                      const char **pos, const char *posname, const char *what)
{
    for (int i = i0; i < argc; i++) {
        const char *w = argv[i];
        const ex_opt *o = NULL;
        for (size_t q = 0; q < n && !o; q++) if (!strcmp(w, t[q].name)) o = &t[q];
        if (o) {
            if (o->kind == EX_ARG_FLAG) { CM_TRY(set_opt(o, NULL, base)); continue; }
            if (i + 1 >= argc) CM_FAIL(CM_ERR_INPUT, "%s: %s needs %s", what, o->name, o->meta);
            int rc = set_opt(o, argv[++i], base);
            if (rc) { cm_error_prefix("%s: ", what); return rc; }
            continue;
        }
        if (w[0] == '-' && w[1]) CM_FAIL(CM_ERR_INPUT, "%s: unknown option %s", what, w);
        if (!pos) CM_FAIL(CM_ERR_INPUT, "%s: unexpected argument %s (a serve line holds options only)", what, w);
        if (*pos) CM_FAIL(CM_ERR_INPUT, "%s: unexpected argument %s (%s is %s)", what, w, posname, *pos);
        *pos = w;
    }
    return CM_OK;
}

static int flow_check(const ex_flow_step *a, const char *where)
{
    if (!(a->to_s > 0) || !isfinite(a->to_s)) CM_FAIL(CM_ERR_INPUT, "%s needs --to T_S (a time > 0 in seconds)", where);
    if (!a->save || !*a->save) CM_FAIL(CM_ERR_INPUT, "%s needs --save STATE", where);
    if (a->iterate && a->newton < 1) CM_FAIL(CM_ERR_INPUT, "%s: --iterate needs --newton K", where);
    if (a->newton < 0 || a->step < 0 || a->iter < 0) CM_FAIL(CM_ERR_INPUT, "%s: negative count", where);
    if (a->dt_s < 0 || !isfinite(a->dt_s)) CM_FAIL(CM_ERR_INPUT, "%s: --dt must be > 0", where);
    return CM_OK;
}

int ex_flow_step_parse(int argc, char *const argv[], int with_scene, ex_flow_step *out)
{
    ex_flow_step_init(out);
    const char *what = with_scene ? "flowsim step" : "flowsim serve line";
    CM_TRY(parse_opts(argc, argv, 0, FLOW_OPTS, NOPT(FLOW_OPTS), out, with_scene ? &out->scene : NULL, "SCENE", what));
    if (with_scene && !out->scene) CM_FAIL(CM_ERR_INPUT, "flowsim step needs a SCENE file");
    return flow_check(out, what);
}

int ex_flow_save_parse(int argc, char *const argv[], ex_flow_save *out)
{
    out->state = NULL;
    out->no_sync = 0;
    out->accepted = 0;
    if (argc < 1 || strcmp(argv[0], "save")) CM_FAIL(CM_ERR_INPUT, "expected `save STATE [--no-sync] [--accepted]`");
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--no-sync")) out->no_sync = 1;
        else if (!strcmp(argv[i], "--accepted")) out->accepted = 1;
        else if (argv[i][0] == '-' || out->state)
            CM_FAIL(CM_ERR_INPUT, "save: unexpected %s (expected `save STATE [--no-sync] [--accepted]`)", argv[i]);
        else out->state = argv[i];
    }
    if (!out->state) CM_FAIL(CM_ERR_INPUT, "expected `save STATE [--no-sync] [--accepted]`");
    return CM_OK;
}

int ex_mech_batch_parse(int argc, char *const argv[], ex_mech_batch *out)
{
    ex_mech_batch_init(out);
    if (argc < 1 || strcmp(argv[0], "batch")) CM_FAIL(CM_ERR_INPUT, "expected `batch FILE [--summary PATH] [--no-sync] [--brief]`");
    CM_TRY(parse_opts(argc, argv, 1, MECH_OPTS, NOPT(MECH_OPTS), out, &out->file, "FILE", "mechsim batch"));
    if (!out->file) CM_FAIL(CM_ERR_INPUT, "mechsim batch needs FILE");
    return CM_OK;
}

int ex_serve_split(char *line, char **argv, int max, int *argc)
{
    int n = 0;
    char *save = NULL;
    for (char *tok = strtok_r(line, " \t\r\n", &save); tok; tok = strtok_r(NULL, " \t\r\n", &save)) {
        if (n >= max - 1) { argv[0] = NULL; *argc = 0; CM_FAIL(CM_ERR_INPUT, "serve line: more than %d words", max - 1); }
        argv[n++] = tok;
    }
    argv[n] = NULL;
    *argc = n;
    return CM_OK;
}

int ex_serve_reply(FILE *out, int exit_code, const char *message)
{
    int rc;
    if (exit_code == 0) rc = fputs("ok\n", out);
    else {
        rc = fprintf(out, "error %d ", exit_code);
        for (const char *c = message ? message : ""; rc >= 0 && *c; c++)
            rc = fputc(*c == '\n' || *c == '\r' ? ' ' : *c, out);
        if (rc >= 0) rc = fputc('\n', out);
    }
    if (rc < 0 || fflush(out) != 0) CM_FAIL(CM_ERR_IO, "serve: cannot write the reply");
    return CM_OK;
}

int ex_serve_reply_ok(FILE *out, double wall_s)
{
    int rc = isfinite(wall_s) && wall_s >= 0 ? fprintf(out, "ok %.17g\n", wall_s) : fputs("ok\n", out);
    if (rc < 0 || fflush(out) != 0) CM_FAIL(CM_ERR_IO, "serve: cannot write the reply");
    return CM_OK;
}

int ex_serve_reply_parse(const char *reply, int *exit_code, const char **msg)
{
    double w;
    return ex_serve_reply_read(reply, exit_code, msg, &w);
}

int ex_serve_reply_read(const char *reply, int *exit_code, const char **msg, double *wall_s)
{
    *msg = "";
    *wall_s = NAN;
    if (!strcmp(reply, "ok") || !strcmp(reply, "ok\n")) { *exit_code = 0; return CM_OK; }
    if (!strncmp(reply, "ok ", 3)) { /* ok T_S: the worker's wall time on the call */
        char *e = NULL;
        double w = strtod(reply + 3, &e);
        if (e != reply + 3 && (*e == 0 || *e == '\n') && isfinite(w) && w >= 0) {
            *exit_code = 0;
            *wall_s = w;
            return CM_OK;
        }
    }
    char *end = NULL;
    if (!strncmp(reply, "error ", 6)) {
        long c = strtol(reply + 6, &end, 10);
        if (end != reply + 6 && c > 0 && c < 256 && (*end == ' ' || *end == 0 || *end == '\n')) {
            *exit_code = (int)c;
            *msg = *end == ' ' ? end + 1 : end;
            return CM_OK;
        }
    }
    CM_FAIL(CM_ERR_FORMAT, "serve reply '%.80s': expected `ok`, `ok T_S` or `error CODE MESSAGE`", reply);
}

int ex_serve_frame_write(FILE *out, const char *buf, size_t len)
{
    if (fprintf(out, "frame %zu\n", len) < 0 || fwrite(buf, 1, len, out) != len)
        CM_FAIL(CM_ERR_IO, "serve: cannot write a frame of %zu bytes", len);
    return CM_OK;
}

int ex_serve_summary_write(FILE *out, const char *text, size_t len)
{
    if (fprintf(out, "summary %zu\n", len) < 0 || fwrite(text, 1, len, out) != len)
        CM_FAIL(CM_ERR_IO, "serve: cannot write a summary of %zu bytes", len);
    return CM_OK;
}

int ex_serve_frame_line(const char *line, size_t *len)
{
    *len = 0;
    if (strncmp(line, "frame", 5) != 0) return 0;
    if (line[5] != ' ') return -1;
    char *end = NULL;
    unsigned long long v = strtoull(line + 6, &end, 10);
    if (end == line + 6 || (*end && *end != '\n' && *end != '\r') || v == 0 || v > EX_FRAME_MAX) return -1;
    *len = (size_t)v;
    return 1;
}

int ex_serve_frame_read(FILE *in, size_t len, char **buf)
{
    *buf = NULL;
    char *b = malloc(len ? len : 1);
    if (!b) CM_FAIL(CM_ERR_NOMEM, "out of memory for a frame of %zu bytes", len);
    if (fread(b, 1, len, in) != len) { free(b); CM_FAIL(CM_ERR_IO, "serve: a frame cut short (%zu bytes announced)", len); }
    *buf = b;
    return CM_OK;
}

int ex_serve_read_request(FILE *in, char *line, size_t n, char **frame, size_t *frame_len)
{
    for (;;) {
        if (!fgets(line, (int)n, in)) return EX_SERVE_END;
        size_t l = strlen(line);
        if (l == n - 1 && line[l - 1] != '\n') {
            int ch;
            while ((ch = getc(in)) != EOF && ch != '\n') {}
            free(*frame);
            *frame = NULL;
            *frame_len = 0;
            return EX_SERVE_TOO_LONG;
        }
        size_t flen = 0;
        int fl = ex_serve_frame_line(line, &flen);
        if (fl == 0) return EX_SERVE_LINE;
        free(*frame);
        *frame = NULL;
        *frame_len = 0;
        if (fl < 0 || ex_serve_frame_read(in, flen, frame) != CM_OK) return EX_SERVE_LOST;
        *frame_len = flen;
    }
}

void ex_opts_usage(FILE *f, const ex_opt *opts, size_t n, const char *indent)
{
    for (size_t i = 0; i < n; i++) {
        char head[64];
        snprintf(head, sizeof head, "%s%s%s", opts[i].name, opts[i].meta ? " " : "", opts[i].meta ? opts[i].meta : "");
        fprintf(f, "%s%-20s %s\n", indent ? indent : "", head, opts[i].help);
    }
}
