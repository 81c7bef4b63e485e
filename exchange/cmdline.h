/*
 * cmdline.h - the command lines and serve lines the coupler sends to its children: one
 * table per call describing every option (name, argument, meaning), a builder the coupler
 * calls and a parser the child calls, so that the two cannot disagree; the usage text the
 * children print comes from the same table.
 *
 * Calls:
 *   flowsim step SCENE OPTIONS           (argv)        ex_flow_step
 *   OPTIONS                              (a line to `flowsim serve SCENE`: step's options
 *                                         after SCENE)
 *   save STATE [--no-sync] [--accepted]  (a line to `flowsim serve`)  ex_flow_save
 *   mechsim batch FILE [--summary PATH] [--no-sync]   (argv, and the same words as a line
 *                                         to `mechsim serve`)          ex_mech_batch
 *   quit                                 (a line to either worker: ends it, exit 0)
 * A serve line is the words separated by single spaces and ended by a newline; a word may
 * not be empty or hold white space (the builder refuses such a path: CM_ERR_INPUT naming the
 * option; the caller then spawns the program instead). A reply is one line:
 * `ok`, `ok T_S` or `error CODE MESSAGE` (CODE the exit code the command would have had;
 * T_S the worker's wall time on the call, from its request read to the reply: the line
 * parsed, the frame decoded, the call, its summary and frame built; the coupler's split of
 * the round trip, docs/architecture.md 6).
 * Numbers are written with 17 significant digits (strtod reads back the same double).
 * Parse errors are CM_ERR_INPUT naming the option, its argument and what was expected.
 */
#ifndef EX_CMDLINE_H
#define EX_CMDLINE_H

#include <stddef.h>
#include <stdio.h>

typedef enum {
    EX_ARG_PATH,     /* a file name */
    EX_ARG_TIME,     /* a time in seconds, finite and > 0 */
    EX_ARG_COUNT,    /* an integer >= 0 */
    EX_ARG_POSITIVE, /* an integer >= 1 */
    EX_ARG_SCHEME,   /* time-step | iterative | jacobian | none */
    EX_ARG_FLAG      /* no argument */
} ex_arg_kind;

typedef struct {
    const char *name;  /* "--to" */
    ex_arg_kind kind;
    const char *meta;  /* "T_S" (NULL for a flag) */
    size_t offset;     /* of the member in the call's struct */
    const char *help;
} ex_opt;

/* ---- flowsim step / a flowsim serve line ---- */
typedef struct {
    const char *scene;       /* SCENE (argv only; NULL on a serve line) */
    double to_s;             /* --to T_S: the time to advance to (required) */
    const char *save;        /* --save STATE: the state written (required) */
    const char *state;       /* --state STATE0: the start state (NULL: the scene's initial) */
    const char *mech;        /* --mech M2F.h5: the mechanics update applied at the start */
    const char *export_path; /* --export F2M.h5: the flow->mech file written */
    const char *scheme;      /* --scheme: the coupling scheme (NULL: none) */
    long step, iter;         /* --step N, --iter K: the coupled step and iteration (tags) */
    double dt_s;             /* --dt DT_S: the first time step; 0: the start state's dt_next_s */
    const char *summary;     /* --summary FILE.json: this call's summary (exchange/summary.h) */
    int no_sync;             /* --no-sync: atomic but not fsynced (common/fsutil.h) */
    long newton;             /* --newton K: at most K Newton iterations of one step; 0: whole steps */
    const char *iterate;     /* --iterate X.h5: the Newton iterate to go on from (needs --newton) */
    int defer_save;          /* --defer-save: serve keeps the end state for a `save` line */
    int accept;              /* --accept: serve makes the state the last call kept its accepted state first */
} ex_flow_step;

/* Defaults: every path NULL, numbers 0, flags off. */
void ex_flow_step_init(ex_flow_step *a);
const ex_opt *ex_flow_step_options(size_t *n);

/* ---- save STATE [--no-sync] [--accepted] (flowsim serve) ----
 * Writes the state the last call kept (--defer-save), which stays kept (the next call's
 * --accept makes it the worker's accepted state); with --accepted, the accepted state itself
 * (the last --accept or --state FILE set it). */
typedef struct {
    const char *state;
    int no_sync;
    int accepted;            /* --accepted: write the accepted state, not the kept one */
} ex_flow_save;

/* ---- mechsim batch FILE [--summary PATH] [--no-sync] [--brief] (argv and mechsim serve) ---- */
typedef struct {
    const char *file;        /* FILE: the command file (required) */
    const char *summary;     /* --summary PATH */
    int no_sync;             /* --no-sync */
    int brief;               /* --brief: the summary leaves out stress_paths (mechsim/summary.h) */
} ex_mech_batch;

void ex_mech_batch_init(ex_mech_batch *a);
const ex_opt *ex_mech_batch_options(size_t *n);

/* A built command: argv[0..argc) (NULL-terminated) points into the call's struct (paths) and
 * into buf (numbers): valid while both live. */
#define EX_ARGV_MAX 40
typedef struct {
    int argc;
    char *argv[EX_ARGV_MAX + 1];
    char buf[512];
    size_t used;
} ex_argv;

/* Builders. program (the executable) NULL: the words without program and command (and,
 * for step, without SCENE). CM_ERR_INPUT when a required value is missing. */
int ex_flow_step_argv(const ex_flow_step *a, const char *program, ex_argv *out);
int ex_flow_save_argv(const ex_flow_save *a, ex_argv *out);            /* save STATE [--no-sync] [--accepted] */
int ex_mech_batch_argv(const ex_mech_batch *a, const char *program, ex_argv *out); /* [P] batch FILE ... */
/* The serve line of words argv[from..argc) (no newline). CM_ERR_INPUT for an empty word or
 * one with white space, CM_ERR_INPUT when it does not fit in n. */
int ex_argv_line(const ex_argv *v, int from, char *line, size_t n);

/* Parsers. argv[0..argc): for step, the words after "step" (SCENE and options) when
 * with_scene, or a serve line's words; for save and batch, from the command word ("save",
 * "batch"). Strings point into argv. The result is checked (required options, --iterate
 * needs --newton). */
int ex_flow_step_parse(int argc, char *const argv[], int with_scene, ex_flow_step *out);
int ex_flow_save_parse(int argc, char *const argv[], ex_flow_save *out);
int ex_mech_batch_parse(int argc, char *const argv[], ex_mech_batch *out);

/* Split a serve line into words in place (white space separates; the newline ends it).
 * CM_ERR_INPUT when there are more than max - 1; argv[*argc] = NULL. */
int ex_serve_split(char *line, char **argv, int max, int *argc);

/* Replies: write `ok\n` (exit_code 0) or `error CODE MESSAGE\n` (newlines in message
 * replaced by spaces); parse one (CM_ERR_FORMAT when it is neither; *msg points into reply). */
int ex_serve_reply(FILE *out, int exit_code, const char *message);
int ex_serve_reply_parse(const char *reply, int *exit_code, const char **msg);
/* `ok T_S` (wall_s not finite or < 0: `ok`), flushed; and the parse that also gives T_S
 * (NaN when the reply has none). */
int ex_serve_reply_ok(FILE *out, double wall_s);
int ex_serve_reply_read(const char *reply, int *exit_code, const char **msg, double *wall_s);

/* Frames: a binary message on a serve channel (an exchange block, exchange/xblock.h), sent
 * as the line `frame LEN` and LEN bytes. The coupler sends a frame before the command line
 * that takes it (`--mech -`, a batch's `import -`); a worker sends its frame (`--export -`,
 * `export -`) before its `ok`. A worker keeps the last frame received for the next command
 * only, so that a refused command never leaves bytes to be read as lines.
 * ex_serve_frame_line: 1 and *len when line is a frame line with 0 < LEN <= EX_FRAME_MAX,
 * -1 when it starts with "frame" but is malformed, 0 otherwise. */
#define EX_FRAME_MAX ((size_t)1 << 30)
int ex_serve_frame_write(FILE *out, const char *buf, size_t len);
int ex_serve_frame_line(const char *line, size_t *len);
/* Summaries on the channel (`--summary -` of a serve line, flowsim's step and mechsim's
 * batch): the line `summary LEN` and the LEN bytes of the call's summary.json text
 * (exchange/summary.h), sent by the worker first, before its frame and its reply line (a
 * failed call's too). ex_serve_summary_write writes one. */
int ex_serve_summary_write(FILE *out, const char *text, size_t len);
/* Read the LEN bytes that follow a frame line (malloc'ed into *buf). CM_ERR_IO on EOF. */
int ex_serve_frame_read(FILE *in, size_t len, char **buf);

/* One request of a worker's serve loop: reads lines from in until one that is not a frame
 * line, keeping the last frame received before it in *frame (malloc'ed, *frame_len bytes;
 * an earlier one is freed). Returns EX_SERVE_LINE with the command line in line (n bytes),
 * EX_SERVE_END at the end of input, EX_SERVE_TOO_LONG for a line longer than n - 1 (the rest
 * of it skipped, the held frame dropped: a refused command takes its frame with it), or
 * EX_SERVE_LOST for a bad frame line or a frame cut short (the channel cannot be read
 * further; the held frame is freed). The worker frees *frame after each command. */
enum { EX_SERVE_LINE = 0, EX_SERVE_END = 1, EX_SERVE_TOO_LONG = 2, EX_SERVE_LOST = 3 };
int ex_serve_read_request(FILE *in, char *line, size_t n, char **frame, size_t *frame_len);

/* The options as usage lines ("  --to T_S   the time ..."), each line prefixed by indent. */
void ex_opts_usage(FILE *f, const ex_opt *opts, size_t n, const char *indent);

#endif
