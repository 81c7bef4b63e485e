/*
 * cp_proc.h - launch one child program (posix_spawn, no shell), wait for it with a time
 * limit, capture its stdout and stderr into a log file.
 *
 * Contract: cp_proc_run() returns CM_OK when the child could be started and was reaped;
 * the outcome is in *res: exit code (0..255, or -1 when killed by a signal), the signal,
 * timed_out (it was killed with SIGKILL after limit_s), and the wall time seen by the
 * parent. A failure to start (missing program, fork failure) is CM_ERR_IO naming the
 * program. The log file is created or truncated.
 *
 * Test hooks (environment of the coupler, never set by users):
 *   HBSIM_CP_FAULT=CALL:SITE:N  the CALL-th launch (1-based, per coupler process) runs
 *                               with HBSIM_FAULT=SITE:N; every other launch runs without
 *                               HBSIM_FAULT, so a fault hits exactly one child; CALL 0
 *                               names the persistent workers' starts (each of them then
 *                               runs with HBSIM_FAULT=SITE:N);
 *   HBSIM_CP_KILL=CALL[,CALL..] the CALL-th launch is killed with SIGKILL as it starts
 *                               (each call named);
 *   HBSIM_CP_SELFKILL=CALL      the coupler kills itself (SIGKILL) after that launch ends.
 * Calls are counted (in the counter the caller passes: no static state) alike for launches
 * and persistent-worker calls (cp_worker_call), so
 * HBSIM_CP_KILL and HBSIM_CP_SELFKILL name the same call whichever way it is made (a
 * worker named by HBSIM_CP_KILL is killed, and its death awaited, before the command is sent:
 * the call fails whatever the scheduling);
 * HBSIM_CP_FAULT applies to launches only (a worker's environment is set when it starts).
 */
#ifndef CP_PROC_H
#define CP_PROC_H

#include <stddef.h>

typedef struct {
    int exit_code;    /* 0..255; -1 when a signal ended it */
    int signal;       /* 0 or the signal number */
    int timed_out;
    double wall_s;    /* launch to reap, as the parent saw it */
    double worker_wall_s; /* a worker's `ok T_S` reply: its own time on the call (NaN: none) */
} cp_proc_result;

/* calls: the caller's count of its calls (one per coupler run: cp_protocol.h), incremented,
 * which numbers the call for the test hooks; NULL: not counted and never hit by the test
 * hooks (the up-front scene checks of `coupler run`, which must not shift the numbering of
 * the run's calls). */
int cp_proc_run(char *const argv[], const char *log_path, double limit_s, long *calls, cp_proc_result *res);

/* A persistent worker (`flowsim serve SCENE`, `mechsim serve`): one child with its stdin
 * and stdout on a socket pair, stderr appended to a log. cp_worker_call() sends one command
 * line and waits for the one-line reply (ok | error CODE MESSAGE) within limit_s; the
 * result is reported as cp_proc_run() reports a child: exit_code 0 for ok, CODE for an
 * error reply, -1 with the signal when the worker died (EOF), timed_out when the limit
 * passed. After anything but ok the worker has been killed and reaped (an `error` reply:
 * unless keep_on_error is set); the next call starts it again. The worker is started by the first call. */
typedef struct {
    char *argv[10];   /* malloc'ed copies (mpiexec, its options, the program, serve, the scene) */
    char log[4096];
    int pid;          /* 0: not running */
    int fd;           /* the coupler's end of the socket pair */
    int logfd;        /* the log, open for appending the coupler's "== " lines (-1: not yet) */
    long starts, calls;
    long *counter;    /* the caller's call counter (see cp_proc_run), shared with its launches */
    long call;        /* the number of the call in progress (cp_worker_send) */
    double t_call;    /* when it was sent */
    int dead;         /* its command could not be sent */
    int keep_on_error; /* an `error` reply leaves the worker running (the caller's choice: a worker
                          holding state in memory that a failed call did not change) */
    char *frame;      /* the frame of the last reply (exchange/cmdline.h), until taken; NULL: none */
    size_t frame_len;
    char *summary;    /* the summary text of the last reply (`--summary -`), until taken; NULL: none */
    size_t summary_len;
} cp_worker;

/* Set up (does not start the child). argv: the program and its arguments, NULL-ended;
 * counter: as cp_proc_run()'s calls (must outlive the worker; not NULL). */
int cp_worker_init(cp_worker *w, char *const argv[], const char *log_path, long *counter);
/* The same for `mpiexec -n RANKS PROG serve` (the MPI flavour of mechsim, [coupling] ranks_mech). */
int cp_worker_init_mpi(cp_worker *w, const char *mpiexec, int ranks, const char *prog, const char *log_path,
                       long *counter);
/* ... `mpiexec -n RANKS PROG serve ARG` (ARG NULL: none; flowsim's scene, ranks_flow). */
int cp_worker_init_mpi_arg(cp_worker *w, const char *mpiexec, int ranks, const char *prog, const char *arg,
                           const char *log_path, long *counter);
/* line: the command without the newline; reply (n bytes): the reply line or a message. */
int cp_worker_call(cp_worker *w, const char *line, double limit_s, char *reply, int n, cp_proc_result *res);
/* cp_worker_call in two halves, so that the coupler can work (or call the other worker)
 * while this one runs: send the command (starting the worker if needed), then wait for its
 * reply. One call in progress per worker. */
int cp_worker_send(cp_worker *w, const char *line);
int cp_worker_finish(cp_worker *w, double limit_s, char *reply, int n, cp_proc_result *res);
/* Frames (exchange/cmdline.h: an exchange block in memory): send_frame sends frame (flen
 * bytes; NULL: none) before the command line; a reply may carry one frame before its line,
 * kept by cp_worker_finish until cp_worker_take_frame hands it over (malloc'ed, *len bytes;
 * NULL when the last reply had none). A malformed reply (a bad frame line, no line) is a
 * failed call (exit_code 1), and the worker is killed. */
int cp_worker_send_frame(cp_worker *w, const char *line, const char *frame, size_t flen);
char *cp_worker_take_frame(cp_worker *w, size_t *len);
/* A reply may also carry, first, the call's summary (`summary LEN`, exchange/cmdline.h),
 * kept the same way until taken (NULL: none). */
char *cp_worker_take_summary(cp_worker *w, size_t *len);
/* Close the command channel (the worker ends at EOF), reap it; kill it if it lingers. */
void cp_worker_stop(cp_worker *w);
void cp_worker_free(cp_worker *w);

/* Last non-empty lines of a log (up to n bytes), for messages. */
void cp_proc_log_tail(const char *log_path, char *buf, int n);

#endif
