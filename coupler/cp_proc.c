/* cp_proc.c - child processes (see cp_proc.h). */
#include "coupler/cp_proc.h"
#include "common/fsutil.h"
#include "common/status.h"
#include "exchange/cmdline.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <poll.h>
#include <math.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

/* A file descriptor that becomes readable when the child ends (Linux >= 5.3), or -1. */
static int pidfd_open_(pid_t pid)
{
#ifdef SYS_pidfd_open
    return (int)syscall(SYS_pidfd_open, pid, 0);
#else
    (void)pid;
    return -1;
#endif
}

static long env_long(const char *name)
{
    const char *v = getenv(name);
    return v && *v ? strtol(v, NULL, 10) : 0;
}

/* Whether call is one of the comma-separated numbers of variable name (test hooks). */
static int env_names(const char *name, long call)
{
    const char *v = getenv(name);
    while (call && v && *v) {
        char *end;
        long c = strtol(v, &end, 10);
        if (end == v) return 0;
        if (c == call) return 1;
        v = *end == ',' ? end + 1 : NULL;
    }
    return 0;
}

/* The child's environment: ours without HBSIM_FAULT, plus HBSIM_FAULT=... for the one
 * launch HBSIM_CP_FAULT names. One malloc'ed block: the array, then that variable's text. */
#define ENV_FAULT_MAX 256
static char **child_env(long call)
{
    size_t n = 0;
    while (environ[n]) n++;
    char **e = calloc(1, (n + 2) * sizeof *e + ENV_FAULT_MAX);
    if (!e) return NULL;
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        if (strncmp(environ[i], "HBSIM_FAULT=", 12) != 0) e[k++] = environ[i];
    const char *f = getenv("HBSIM_CP_FAULT");
    if (f && *f) {
        char *end = NULL;
        long c = strtol(f, &end, 10);
        if (c == call && end && *end == ':') {
            char *buf = (char *)(e + n + 2);
            snprintf(buf, ENV_FAULT_MAX, "HBSIM_FAULT=%s", end + 1);
            e[k++] = buf;
        }
    }
    e[k] = NULL;
    return e;
}

/* call: the launch's number for the test hooks (0: none applies) */
static int proc_run(char *const argv[], const char *log_path, double limit_s, cp_proc_result *res, long call);

int cp_proc_run(char *const argv[], const char *log_path, double limit_s, long *calls, cp_proc_result *res)
{
    return proc_run(argv, log_path, limit_s, res, calls ? ++*calls : 0);
}

static int proc_run(char *const argv[], const char *log_path, double limit_s, cp_proc_result *res, long call)
{
    memset(res, 0, sizeof *res);
    res->worker_wall_s = NAN;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    posix_spawn_file_actions_addclose(&fa, 0);
    char **env = child_env(call);
    if (!env) { posix_spawn_file_actions_destroy(&fa); CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
    double t0 = cm_wall_s();
    pid_t pid;
    int err = posix_spawn(&pid, argv[0], &fa, NULL, argv, env);
    posix_spawn_file_actions_destroy(&fa);
    free(env);
    if (err) CM_FAIL(CM_ERR_IO, "cannot start %s: %s", argv[0], strerror(err));
    if (env_names("HBSIM_CP_KILL", call)) kill(pid, SIGKILL);
    int status = 0;
    /* woken the moment the child ends (a pidfd is readable then); without pidfds, polled
     * every 0.2 ms doubling to 5 ms (a few ms late a call: a cost per call) */
    int pfd = pidfd_open_(pid);
    struct timespec nap = {0, 200000};
    for (;;) {
        pid_t w = waitpid(pid, &status, WNOHANG);
        if (w == pid) break;
        if (w < 0 && errno != EINTR) {
            if (pfd >= 0) close(pfd);
            CM_FAIL(CM_ERR_IO, "waitpid %s: %s", argv[0], strerror(errno));
        }
        double left = limit_s > 0 ? limit_s - (cm_wall_s() - t0) : HUGE_VAL;
        if (left <= 0 && !res->timed_out) {
            res->timed_out = 1;
            kill(pid, SIGKILL);
        }
        if (pfd >= 0) {
            struct pollfd pf = {pfd, POLLIN, 0};
            (void)poll(&pf, 1, res->timed_out || left > 1e6 ? -1 : (int)(left * 1000) + 1);
        } else {
            nanosleep(&nap, NULL);
            if (nap.tv_nsec < 5000000) nap.tv_nsec *= 2;
        }
    }
    if (pfd >= 0) close(pfd);
    res->wall_s = cm_wall_s() - t0;
    if (WIFEXITED(status)) res->exit_code = WEXITSTATUS(status);
    else { res->exit_code = -1; res->signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0; }
    if (call && env_long("HBSIM_CP_SELFKILL") == call) raise(SIGKILL);
    return CM_OK;
}

void cp_proc_log_tail(const char *log_path, char *buf, int n)
{
    buf[0] = 0;
    char *text = NULL;
    size_t len = 0;
    if (cm_read_file(log_path, &text, &len) != CM_OK) return;
    while (len > 0 && (text[len - 1] == '\n' || text[len - 1] == ' ')) text[--len] = 0;
    size_t start = len > (size_t)(n - 1) ? len - (size_t)(n - 1) : 0;
    /* begin at a line start when we can */
    for (size_t i = start; i < len && start > 0; i++)
        if (text[i] == '\n') { start = i + 1; break; }
    snprintf(buf, (size_t)n, "%s", text + start);
    free(text);
}

/* ---------------------------------------------------------------- persistent workers */

int cp_worker_init(cp_worker *w, char *const argv[], const char *log_path, long *counter)
{
    memset(w, 0, sizeof *w);
    w->fd = -1;
    w->logfd = -1;
    for (int i = 0; argv[i] && i < 9; i++)
        if (!(w->argv[i] = strdup(argv[i]))) { cp_worker_free(w); CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
    snprintf(w->log, sizeof w->log, "%s", log_path);
    w->counter = counter;
    return CM_OK;
}

int cp_worker_init_mpi(cp_worker *w, const char *mpiexec, int ranks, const char *prog, const char *log_path,
                       long *counter)
{
    return cp_worker_init_mpi_arg(w, mpiexec, ranks, prog, NULL, log_path, counter);
}

int cp_worker_init_mpi_arg(cp_worker *w, const char *mpiexec, int ranks, const char *prog, const char *arg,
                           const char *log_path, long *counter)
{
    /* OpenMPI (Debian's mpiexec) refuses root without --allow-run-as-root and more ranks than
     * cores without --oversubscribe; stdin goes to rank 0, every rank's stdout and stderr out */
    char n[16];
    snprintf(n, sizeof n, "%d", ranks);
    char *argv[9] = {(char *)mpiexec, "--oversubscribe", "-n", n, (char *)prog, "serve", (char *)arg, NULL, NULL};
    if (geteuid() == 0) {
        memmove(argv + 2, argv + 1, 6 * sizeof argv[0]);
        argv[1] = "--allow-run-as-root";
    }
    return cp_worker_init(w, argv, log_path, counter);
}

/* One line appended to the log (open once: an open and a close a call cost more than the
 * write; O_APPEND, so the worker's own lines on its descriptor interleave whole). */
static void log_line(cp_worker *w, const char *fmt, const char *a, long b)
{
    if (w->logfd < 0) w->logfd = open(w->log, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (w->logfd < 0) return;
    /* formatted here and written once (dprintf adds an fstat and an lseek a call) */
    char buf[4096 + 64];
    int n = snprintf(buf, sizeof buf, fmt, b, a);
    if (n > 0) (void)!write(w->logfd, buf, (size_t)n < sizeof buf ? (size_t)n : sizeof buf - 1);
}

/* Kill (unless it already ended), reap; the wait status. */
static int worker_kill(cp_worker *w)
{
    int status = 0;
    if (w->fd >= 0) close(w->fd);
    w->fd = -1;
    if (w->pid > 0) {
        kill((pid_t)w->pid, SIGKILL);
        while (waitpid((pid_t)w->pid, &status, 0) < 0 && errno == EINTR) {}
    }
    w->pid = 0;
    return status;
}

static int worker_start(cp_worker *w)
{
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
        CM_FAIL(CM_ERR_IO, "socketpair for %s: %s", w->argv[0], strerror(errno));
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, sv[1], 0);
    posix_spawn_file_actions_adddup2(&fa, sv[1], 1);
    posix_spawn_file_actions_addopen(&fa, 2, w->log, O_WRONLY | O_CREAT | O_APPEND, 0644);
    char **env = child_env(0);
    if (!env) { posix_spawn_file_actions_destroy(&fa); close(sv[0]); close(sv[1]); CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
    pid_t pid;
    int err = posix_spawn(&pid, w->argv[0], &fa, NULL, w->argv, env);
    posix_spawn_file_actions_destroy(&fa);
    free(env);
    close(sv[1]);
    if (err) { close(sv[0]); CM_FAIL(CM_ERR_IO, "cannot start %s: %s", w->argv[0], strerror(err)); }
    w->pid = (int)pid;
    w->fd = sv[0];
    w->starts++;
    log_line(w, "== worker start %ld: %s\n", w->argv[1] ? w->argv[1] : "", w->starts);
    return CM_OK;
}

static void fill_status(cp_proc_result *res, int status)
{
    if (WIFEXITED(status)) res->exit_code = WEXITSTATUS(status) ? WEXITSTATUS(status) : 1;
    else { res->exit_code = -1; res->signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0; }
}

int cp_worker_send(cp_worker *w, const char *line) { return cp_worker_send_frame(w, line, NULL, 0); }

int cp_worker_send_frame(cp_worker *w, const char *line, const char *frame, size_t flen)
{
    w->call = ++*w->counter;
    w->calls++;
    w->t_call = cm_wall_s();
    w->dead = 0;
    free(w->frame);
    w->frame = NULL;
    w->frame_len = 0;
    free(w->summary);
    w->summary = NULL;
    w->summary_len = 0;
    if (w->pid <= 0) CM_TRY(worker_start(w));
    log_line(w, "== call %ld: %s\n", line, w->call);
    if (env_names("HBSIM_CP_KILL", w->call)) {
        /* the test hook: the worker dies before the command reaches it (awaited, not
         * reaped), so that the call fails whatever the scheduling: a kill after the send
         * could land after the worker's reply */
        kill((pid_t)w->pid, SIGKILL);
        siginfo_t si;
        while (waitid(P_PID, (id_t)w->pid, &si, WEXITED | WNOWAIT) < 0 && errno == EINTR) {}
    }
    /* the frame line, its bytes and the command line in one buffer: one send */
    size_t len = strlen(line);
    char head[48] = "";
    int hl = frame ? snprintf(head, sizeof head, "frame %zu\n", flen) : 0;
    size_t total = (size_t)hl + (frame ? flen : 0) + len + 1;
    char *msg = malloc(total);
    if (!msg) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    size_t at = 0;
    if (frame) { memcpy(msg, head, (size_t)hl); memcpy(msg + hl, frame, flen); at = (size_t)hl + flen; }
    memcpy(msg + at, line, len);
    msg[at + len] = '\n';
    for (size_t off = 0; off < total;) {
        ssize_t k = send(w->fd, msg + off, total - off, MSG_NOSIGNAL);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) { w->dead = 1; break; }
        off += (size_t)k;
    }
    free(msg);
    return CM_OK;
}

/* One tagged blob at buf[at..got): "TAG LEN\n" and LEN bytes (tag "frame" or "summary").
 * 1: *bstart, *blen locate it and *next follows it; 0: not this tag, or more is needed
 * (*more set); -1: a malformed blob line. */
static int blob(const char *buf, size_t got, size_t at, const char *tag, size_t *bstart, size_t *blen, size_t *next,
                int *more)
{
    size_t tl = strlen(tag);
    *more = 0;
    if (got - at < tl + 1) { *more = !strncmp(buf + at, tag, got - at); return 0; }
    if (strncmp(buf + at, tag, tl) || buf[at + tl] != ' ') return 0;
    const char *nl = memchr(buf + at, '\n', got - at);
    if (!nl) { *more = 1; return 0; }
    char line[64];
    size_t l = (size_t)(nl - (buf + at));
    if (l >= sizeof line) return -1;
    memcpy(line, buf + at, l);
    line[l] = 0;
    size_t n = 0;
    /* the same "LEN" rule as a frame line (exchange/cmdline.h) */
    char fl[80];
    snprintf(fl, sizeof fl, "frame%s", line + tl);
    if (ex_serve_frame_line(fl, &n) != 1) return -1;
    size_t s0 = at + l + 1;
    if (got - s0 < n) { *more = 1; return 0; }
    *bstart = s0;
    *blen = n;
    *next = s0 + n;
    return 1;
}

/* What the worker sent so far (buf, got bytes): 1 when it holds the reply line (after a
 * summary and a frame, each if it came: *sstart, *slen and *fstart, *flen locate their
 * bytes), 0 when more is needed, -1 when a summary or frame line is malformed. *rstart:
 * where the reply line starts. */
static int reply_complete(const char *buf, size_t got, size_t *sstart, size_t *slen, size_t *fstart, size_t *flen,
                          size_t *rstart)
{
    *sstart = *slen = *fstart = *flen = 0;
    *rstart = 0;
    size_t at = 0, next = 0;
    int more = 0;
    int b = blob(buf, got, at, "summary", sstart, slen, &next, &more);
    if (b < 0) return -1;
    if (more) return 0;
    if (b) at = next;
    b = blob(buf, got, at, "frame", fstart, flen, &next, &more);
    if (b < 0) return -1;
    if (more) return 0;
    if (b) at = next;
    if (!memchr(buf + at, '\n', got - at)) return 0;
    *rstart = at;
    return 1;
}

int cp_worker_finish(cp_worker *w, double limit_s, char *reply, int n, cp_proc_result *res)
{
    memset(res, 0, sizeof *res);
    res->worker_wall_s = NAN;
    reply[0] = 0;
    double t0 = w->t_call;
    int dead = w->dead, bad = 0;
    /* room for a reply's summary, frame and line in one recv (a report-scene mechanics reply
     * is ~14 kB: 4 kB at a time was four wake-ups of the loop) */
    size_t got = 0, cap = 65536, fstart = 0, flen = 0, rstart = 0, sstart = 0, slen = 0;
    char *buf = malloc(cap + 1);
    if (!buf) dead = 1;
    while (!dead) {
        int ms = -1;
        if (limit_s > 0) {
            double left = limit_s - (cm_wall_s() - t0);
            if (left <= 0) { res->timed_out = 1; break; }
            ms = (int)(left * 1000) + 1;
        }
        struct pollfd pf = {w->fd, POLLIN, 0};
        int pr = poll(&pf, 1, ms);
        if (pr < 0 && errno == EINTR) continue;
        if (pr < 0) { dead = 1; break; }
        if (pr == 0) continue; /* the deadline check above */
        if (got == cap) {
            /* a frame (at most EX_FRAME_MAX) or an over-long reply line */
            if (cap > EX_FRAME_MAX + 8192) { bad = 1; break; }
            char *nb = realloc(buf, 2 * cap + 1);
            if (!nb) { bad = 1; break; }
            buf = nb;
            cap *= 2;
        }
        ssize_t k = recv(w->fd, buf + got, cap - got, 0);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) { dead = 1; break; }
        got += (size_t)k;
        int c = reply_complete(buf, got, &sstart, &slen, &fstart, &flen, &rstart);
        if (c < 0) { bad = 1; break; }
        if (c > 0) break;
        if (got > 65536 && !memchr(buf, '\n', got)) { bad = 1; break; } /* no line in sight: not a reply */
    }
    if (buf && !dead && !res->timed_out && !bad) {
        const char *r0 = buf + rstart, *nl = memchr(r0, '\n', got - rstart);
        size_t l = nl ? (size_t)(nl - r0) : got - rstart;
        if (l > (size_t)n - 1) l = (size_t)n - 1;
        memcpy(reply, r0, l);
        reply[l] = 0;
        if (flen && (w->frame = malloc(flen)) != NULL) {
            memcpy(w->frame, buf + fstart, flen);
            w->frame_len = flen;
        }
        if (slen && (w->summary = malloc(slen)) != NULL) {
            memcpy(w->summary, buf + sstart, slen);
            w->summary_len = slen;
        }
    }
    free(buf);
    res->wall_s = cm_wall_s() - t0;
    if (res->timed_out) {
        worker_kill(w);
        res->exit_code = -1;
        res->signal = SIGKILL;
        snprintf(reply, (size_t)n, "timed out");
    } else if (dead) {
        fill_status(res, worker_kill(w));
        snprintf(reply, (size_t)n, "the worker ended (EOF on its reply channel)");
    } else if (bad) {
        worker_kill(w);
        res->exit_code = 1;
        snprintf(reply, (size_t)n, "a malformed reply (a bad frame line, or no reply line)");
    } else {
        /* `ok [T_S]` or `error CODE MESSAGE` (exchange/cmdline.h); anything else is exit 1 */
        int code = 1;
        const char *msg = reply;
        double ww = NAN;
        if (ex_serve_reply_read(reply, &code, &msg, &ww) != CM_OK) { cm_error_clear(); code = 1; msg = reply; }
        res->exit_code = code;
        res->worker_wall_s = ww;
        if (code != 0) {
            if (msg != reply) memmove(reply, msg, strlen(msg) + 1);
            if (!w->keep_on_error) worker_kill(w);
        }
    }
    if (env_long("HBSIM_CP_SELFKILL") == w->call) raise(SIGKILL);
    return CM_OK;
}

char *cp_worker_take_summary(cp_worker *w, size_t *len)
{
    char *t = w->summary;
    *len = w->summary_len;
    w->summary = NULL;
    w->summary_len = 0;
    return t;
}

char *cp_worker_take_frame(cp_worker *w, size_t *len)
{
    char *f = w->frame;
    *len = w->frame_len;
    w->frame = NULL;
    w->frame_len = 0;
    return f;
}

int cp_worker_call(cp_worker *w, const char *line, double limit_s, char *reply, int n, cp_proc_result *res)
{
    memset(res, 0, sizeof *res);
    reply[0] = 0;
    CM_TRY(cp_worker_send(w, line));
    return cp_worker_finish(w, limit_s, reply, n, res);
}

void cp_worker_stop(cp_worker *w)
{
    if (w->pid <= 0) return;
    shutdown(w->fd, SHUT_WR); /* EOF on the worker's stdin: it exits 0 */
    double t0 = cm_wall_s();
    struct timespec nap = {0, 200000};
    int status;
    for (;;) {
        pid_t r = waitpid((pid_t)w->pid, &status, WNOHANG);
        if (r == (pid_t)w->pid || (r < 0 && errno != EINTR)) { w->pid = 0; break; }
        if (cm_wall_s() - t0 > 5.0) break;
        nanosleep(&nap, NULL);
        if (nap.tv_nsec < 5000000) nap.tv_nsec *= 2;
    }
    worker_kill(w);
}

void cp_worker_free(cp_worker *w)
{
    cp_worker_stop(w);
    if (w->logfd >= 0) close(w->logfd);
    w->logfd = -1;
    free(w->summary);
    w->summary = NULL;
    free(w->frame);
    w->frame = NULL;
    for (int i = 0; i < 10; i++) { free(w->argv[i]); w->argv[i] = NULL; }
}
