/* batch.c - batch command files and the session they run in (see batch.h). */
#include "mechsim/batch.h"
#include "mechsim/history.h"
#include "mechsim/sav.h"
#include "mechsim/io.h"
#include "common/fsutil.h"
#include "common/status.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ---- the command file ----------------------------------------------------------- */

enum { C_RESTORE, C_IMPORT, C_SOLVE, C_EXPORT, C_SAVE, C_RESULTS, C_HISTORY, C_PRINT, C_ACCEPT };
typedef struct {
    int cmd, line;
    char arg[1024];        /* file, history name, or print topic */
    char arg2[64];         /* history quantity */
    double ratio;          /* solve */
    int steps;             /* solve */
    int index;             /* history/print */
    int no_xdmf;           /* results FILE xdmf=no: no sidecar (a coupled run's run.xmf covers the file) */
} command;

static int parse_int(const char *s, int *out)
{
    char *e;
    errno = 0;
    long v = strtol(s, &e, 10);
    if (errno || e == s || *e || v < 0 || v > 1000000000) return -1;
    *out = (int)v;
    return 0;
}

/* FLAC3D's spellings of the same commands (FLAC3D 6/7 command reference: model restore,
 * model save, model solve ratio R, model history ... mechanical ratio, zone history ...
 * zone-id N / gridpoint-id N) rewritten in place to hbsim's words; quotes around a file
 * name are dropped. What FLAC3D means differently is refused with the reason: cycles (an
 * explicit code's step count; mechsim solves implicitly to a ratio) and positions. */
static int flac3d_spelling(const char *file, int line, char **tok, int *nt, char spelled[4][80])
{
    for (int i = 0; i < *nt; i++) { /* 'file.sav' or "file.sav" */
        size_t l = strlen(tok[i]);
        if (l >= 2 && (tok[i][0] == '\'' || tok[i][0] == '"') && tok[i][l - 1] == tok[i][0]) {
            tok[i][l - 1] = 0;
            tok[i]++;
        }
    }
    if (!strcmp(tok[0], "model") && *nt >= 2) {
        if (!strcmp(tok[1], "restore") || !strcmp(tok[1], "save")) {
            for (int i = 1; i < *nt; i++) tok[i - 1] = tok[i];
            (*nt)--;
            return CM_OK;
        }
        if (!strcmp(tok[1], "solve")) {
            int o = 1;
            for (int i = 2; i < *nt; i++) {
                const char *k = tok[i];
                if (!strcmp(k, "cycles") || !strcmp(k, "cycle") || !strcmp(k, "time-total") || !strcmp(k, "time"))
                    CM_FAIL(CM_ERR_INPUT, "%s:%d: model solve %s: mechsim solves implicitly to an unbalanced-force ratio "
                            "(give ratio R)", file, line, k);
                if (strncmp(k, "ratio", 5) || i + 1 >= *nt)
                    CM_FAIL(CM_ERR_INPUT, "%s:%d: model solve: expected ratio R (ratio, ratio-average, ratio-local), "
                            "got '%s'", file, line, k);
                if (o >= 4) CM_FAIL(CM_ERR_INPUT, "%s:%d: model solve: too many keywords", file, line);
                snprintf(spelled[o], sizeof spelled[o], "ratio=%s", tok[++i]);
                tok[o] = spelled[o];
                o++;
            }
            tok[0] = "solve";
            *nt = o;
            return CM_OK;
        }
        if (!strcmp(tok[1], "history")) { /* model history [name NAME | name=NAME] mechanical ratio[-*] */
            const char *name = NULL;
            int i = 2;
            if (i < *nt && !strncmp(tok[i], "name=", 5)) name = tok[i++] + 5;
            else if (i + 1 < *nt && !strcmp(tok[i], "name")) { name = tok[i + 1]; i += 2; }
            if (!(i + 1 < *nt && !strcmp(tok[i], "mechanical") && !strncmp(tok[i + 1], "ratio", 5)) || i + 2 != *nt)
                CM_FAIL(CM_ERR_INPUT, "%s:%d: model history: expected [name NAME] mechanical ratio", file, line);
            tok[0] = "history";
            tok[1] = (char *)(name ? name : "ratio");
            tok[2] = "ratio";
            *nt = 3;
            return CM_OK;
        }
    }
    if (!strcmp(tok[0], "zone") && *nt >= 2 && !strcmp(tok[1], "history")) {
        /* zone history [name NAME | name=NAME] QUANTITY zone-id N | gridpoint-id N */
        const char *name = NULL;
        int i = 2;
        if (i < *nt && !strncmp(tok[i], "name=", 5)) name = tok[i++] + 5;
        else if (i + 1 < *nt && !strcmp(tok[i], "name")) { name = tok[i + 1]; i += 2; }
        if (i + 3 != *nt)
            CM_FAIL(CM_ERR_INPUT, "%s:%d: zone history: expected [name NAME] QUANTITY zone-id N (or gridpoint-id N for "
                    "a displacement); positions are not supported", file, line);
        const char *q = tok[i], *where = tok[i + 1], *idx = tok[i + 2];
        char hq[64];
        if (!strncmp(q, "displacement-", 13)) snprintf(hq, sizeof hq, "disp_%s", q + 13);
        else {
            snprintf(hq, sizeof hq, "%s", q);
            for (char *p = hq; *p; p++) if (*p == '-') *p = '_';
        }
        int node = !strcmp(where, "gridpoint-id");
        if (!node && strcmp(where, "zone-id"))
            CM_FAIL(CM_ERR_INPUT, "%s:%d: zone history: '%s': expected zone-id N or gridpoint-id N", file, line, where);
        /* FLAC3D's ids count from 1 */
        int id;
        if (parse_int(idx, &id) || id < 1)
            CM_FAIL(CM_ERR_INPUT, "%s:%d: zone history: %s %s: expected an id >= 1", file, line, where, idx);
        snprintf(spelled[0], sizeof spelled[0], "%s", name ? name : hq);
        snprintf(spelled[1], sizeof spelled[1], "%s", hq);
        snprintf(spelled[2], sizeof spelled[2], "%s=%d", node ? "node" : "zone", id - 1);
        tok[0] = "history";
        tok[1] = spelled[0];
        tok[2] = spelled[1];
        tok[3] = spelled[2];
        *nt = 4;
        return CM_OK;
    }
    return CM_OK;
}

static int parse_line(const char *file, int line, char *text, command *c, int *empty)
{
    *empty = 0;
    char *cm = strpbrk(text, ";#");
    if (cm) *cm = 0;
    char *tok[8];
    int nt = 0;
    for (char *p = strtok(text, " \t\r\n"); p; p = strtok(NULL, " \t\r\n")) {
        if (nt == 8) CM_FAIL(CM_ERR_INPUT, "%s:%d: too many words", file, line);
        tok[nt++] = p;
    }
    if (nt == 0) { *empty = 1; return CM_OK; }
    char spelled[4][80];
    CM_TRY(flac3d_spelling(file, line, tok, &nt, spelled));
    memset(c, 0, sizeof *c);
    c->line = line;
    c->ratio = -1;
    c->index = -1;
    const char *w = tok[0];
    static const char *const one_file[] = {"restore", "import", "export", "save", "results"};
    static const int one_code[] = {C_RESTORE, C_IMPORT, C_EXPORT, C_SAVE, C_RESULTS};
    for (int i = 0; i < 5; i++)
        if (strcmp(w, one_file[i]) == 0) {
            /* results FILE xdmf=no|yes: with or without the XDMF sidecar (default: with) */
            if (one_code[i] == C_RESULTS && nt == 3) {
                if (strcmp(tok[2], "xdmf=no") && strcmp(tok[2], "xdmf=yes"))
                    CM_FAIL(CM_ERR_INPUT, "%s:%d: results: expected xdmf=no or xdmf=yes after the file name, got '%s'",
                            file, line, tok[2]);
                c->no_xdmf = !strcmp(tok[2], "xdmf=no");
                nt = 2;
            }
            if (nt != 2) CM_FAIL(CM_ERR_INPUT, "%s:%d: %s: expected one file name, got %d arguments", file, line, w, nt - 1);
            if (strlen(tok[1]) >= sizeof c->arg) CM_FAIL(CM_ERR_INPUT, "%s:%d: %s: path too long", file, line, w);
            c->cmd = one_code[i];
            snprintf(c->arg, sizeof c->arg, "%s", tok[1]);
            return CM_OK;
        }
    if (strcmp(w, "solve") == 0) {
        c->cmd = C_SOLVE;
        for (int i = 1; i < nt; i++) {
            char *eq = strchr(tok[i], '=');
            if (!eq) CM_FAIL(CM_ERR_INPUT, "%s:%d: solve: expected key=value, got '%s'", file, line, tok[i]);
            *eq = 0;
            const char *k = tok[i], *v = eq + 1;
            if (strcmp(k, "ratio") == 0) {
                char *e;
                c->ratio = strtod(v, &e);
                if (e == v || *e || !(c->ratio > 0 && c->ratio < 1))
                    CM_FAIL(CM_ERR_INPUT, "%s:%d: solve: ratio=%s: expected a number in (0, 1)", file, line, v);
            } else if (strcmp(k, "steps") == 0) {
                if (parse_int(v, &c->steps) || c->steps < 1)
                    CM_FAIL(CM_ERR_INPUT, "%s:%d: solve: steps=%s: expected a positive integer", file, line, v);
            } else {
                CM_FAIL(CM_ERR_INPUT, "%s:%d: solve: unknown key '%s' (known: ratio, steps)", file, line, k);
            }
        }
        return CM_OK;
    }
    if (strcmp(w, "history") == 0) {
        c->cmd = C_HISTORY;
        if (nt < 3 || nt > 4)
            CM_FAIL(CM_ERR_INPUT, "%s:%d: history: expected NAME QUANTITY [zone=N|node=N]", file, line);
        if (strlen(tok[1]) >= 64) CM_FAIL(CM_ERR_INPUT, "%s:%d: history: name too long", file, line);
        snprintf(c->arg, sizeof c->arg, "%s", tok[1]);
        int k = ms_history_quantity(tok[2]), where = -1, comp;
        if (k < 0) CM_FAIL(CM_ERR_INPUT, "%s:%d: history: unknown quantity '%s'", file, line, tok[2]);
        ms_history_kind(k, &where, &comp);
        snprintf(c->arg2, sizeof c->arg2, "%s", tok[2]);
        const char *need = where == MS_HIST_NODE ? "node" : where == MS_HIST_ZONE ? "zone" : NULL;
        if (!need && nt == 4) CM_FAIL(CM_ERR_INPUT, "%s:%d: history: %s takes no location", file, line, tok[2]);
        if (need) {
            char pre[8];
            snprintf(pre, sizeof pre, "%s=", need);
            if (nt != 4 || strncmp(tok[3], pre, strlen(pre)) != 0 || parse_int(tok[3] + strlen(pre), &c->index))
                CM_FAIL(CM_ERR_INPUT, "%s:%d: history: %s needs %sN (N >= 0)", file, line, tok[2], pre);
        }
        return CM_OK;
    }
    if (strcmp(w, "accept") == 0) { /* the session's accepted model (batch.h) */
        if (nt != 1) CM_FAIL(CM_ERR_INPUT, "%s:%d: accept: takes no argument", file, line);
        c->cmd = C_ACCEPT;
        return CM_OK;
    }
    if (strcmp(w, "print") == 0) {
        c->cmd = C_PRINT;
        if (nt < 2) CM_FAIL(CM_ERR_INPUT, "%s:%d: print: expected ratio|summary|history|zone N|node N", file, line);
        snprintf(c->arg, sizeof c->arg, "%s", tok[1]);
        if (!strcmp(tok[1], "zone") || !strcmp(tok[1], "node")) {
            if (nt != 3 || parse_int(tok[2], &c->index))
                CM_FAIL(CM_ERR_INPUT, "%s:%d: print %s: expected an index >= 0", file, line, tok[1]);
        } else if (strcmp(tok[1], "ratio") && strcmp(tok[1], "summary") && strcmp(tok[1], "history")) {
            CM_FAIL(CM_ERR_INPUT, "%s:%d: print: unknown topic '%s' (ratio, summary, history, zone N, node N)",
                    file, line, tok[1]);
        } else if (nt != 2) {
            CM_FAIL(CM_ERR_INPUT, "%s:%d: print %s: takes no argument", file, line, tok[1]);
        }
        return CM_OK;
    }
    CM_FAIL(CM_ERR_INPUT, "%s:%d: unknown command '%s' (restore, import, solve, export, save, results, "
            "history, print, accept; or FLAC3D's model restore|save|solve|history, zone history)", file, line, w);
}

static void print_zone(const ms_model *m, int z)
{
    double s[6], se[6], e[6];
    ms_model_zone_stress(m, z, 0, s);
    ms_model_zone_stress(m, z, 1, se);
    ms_model_zone_strain(m, z, e);
    printf("zone %d: stress_pa %.9g %.9g %.9g %.9g %.9g %.9g\n", z, s[0], s[1], s[2], s[3], s[4], s[5]);
    printf("zone %d: stress_eff_pa %.9g %.9g %.9g %.9g %.9g %.9g\n", z, se[0], se[1], se[2], se[3], se[4], se[5]);
    printf("zone %d: strain %.9g %.9g %.9g %.9g %.9g %.9g\n", z, e[0], e[1], e[2], e[3], e[4], e[5]);
    printf("zone %d: pore_pressure_pa %.9g temperature_k %.9g K_pa %.9g G_pa %.9g cohesion_pa %.9g "
           "porosity %.9g state %d\n", z, ms_model_zone_pore_pressure(m, z), ms_model_zone_temperature(m, z),
           ms_model_zone_bulk(m, z), ms_model_zone_shear(m, z), ms_model_zone_cohesion(m, z),
           ms_model_zone_porosity(m, z), ms_model_zone_flags(m, z));
}

/* ---- the session: restore cache and solver workspace ------------------------------ */

/* The last SAV restored or saved: its bytes and the model read from them (or saved). A
 * restore of a file with the same bytes copies the model instead of parsing HDF5 again (the
 * coupler's iterations of one step all restore the SAV of the last accepted step, which the
 * worker itself saved). Keyed by content, never by name or time, so the copy is what
 * ms_sav_read() would give (ms_sav_clone(): what ms_sav_read() of ms_sav_write() builds). */
#define BT_N 4 /* batch files a serving session keeps the text of */

struct ms_session {
    int cache_on;
    cm_io io;               /* the program's options for the files the batches write */
    char *bytes;
    size_t len;
    ms_model *m;
    ms_model *acc;          /* the accepted model (`accept`, `restore -`); NULL: none */
    ms_solver *solver;      /* kept between solves (solve.h) */
    ms_session_hooks hooks; /* the MPI flavour's (batch.h); zero: serial */
    const ex_xblock *pipe_in;   /* `import -`: the flow_to_mech block mechsim serve received (not owned) */
    ex_xblock *pipe_out;        /* `export -`: the mech_to_flow block for serve to send (owned) */
    int serving;                /* mechsim serve's session: `export -` has a reader */
    /* the last batch files read (serving): path, what stat said of it, text; the coupler
     * names the same few files at every iteration (coupler/cp_protocol.c shared_batch) */
    struct {
        char *path, *text;
        size_t len;
        struct stat st;
    } bt[BT_N];
    int bt_next;
};

int ms_session_create(int restore_cache, ms_session **out)
{
    *out = NULL;
    ms_session *s = calloc(1, sizeof *s);
    if (!s) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    s->io = (cm_io){1, NULL};
    int rc = ms_solver_create(&s->solver);
    if (rc != CM_OK) { free(s); return rc; }
    s->cache_on = restore_cache != 0;
    s->hooks.writer = 1;
    *out = s;
    return CM_OK;
}

static void cache_drop(ms_session *s)
{
    free(s->bytes);
    ms_model_free(s->m);
    s->bytes = NULL;
    s->len = 0;
    s->m = NULL;
}

void ms_session_free(ms_session *s)
{
    if (!s) return;
    cache_drop(s);
    for (int i = 0; i < BT_N; i++) { free(s->bt[i].path); free(s->bt[i].text); }
    ms_model_free(s->acc);
    ms_solver_free(s->solver);
    ex_xblock_free(s->pipe_out);
    free(s);
}

/* Cache a copy of m under the bytes *b (len); the cache takes *b (set to NULL) on success. */
static void cache_put(ms_session *s, char **b, size_t len, const ms_model *m)
{
    ms_model *copy = NULL;
    if (ms_sav_clone(m, &copy) != CM_OK) { cm_error_clear(); return; }
    cache_drop(s);
    s->bytes = *b;
    s->len = len;
    s->m = copy;
    *b = NULL;
}

/* After `save`: the model under the bytes now in path (the coupler renames the file only
 * after the batch's reply, so these are the bytes ms_sav_write() wrote). */
static void remember(ms_session *s, const char *path, const ms_model *m)
{
    char *b = NULL;
    size_t len = 0;
    if (cm_read_file(path, &b, &len) == CM_OK) cache_put(s, &b, len, m);
    cm_error_clear();
    free(b);
}

static int restore(ms_session *s, const char *path, ms_model **out)
{
    if (!s->cache_on) return ms_sav_read(path, out);
    char *b = NULL;
    size_t len = 0;
    if (cm_read_file(path, &b, &len) != CM_OK) { cm_error_clear(); return ms_sav_read(path, out); }
    if (s->m && len == s->len && memcmp(b, s->bytes, len) == 0) {
        free(b);
        return ms_sav_clone(s->m, out);
    }
    int rc = ms_sav_read(path, out);
    if (rc != CM_OK) { free(b); return rc; }
    /* cache it unless the file changed while it was read (then next time, again) */
    char *b2 = NULL;
    size_t len2 = 0;
    if (cm_read_file(path, &b2, &len2) == CM_OK && len2 == len && memcmp(b, b2, len) == 0) cache_put(s, &b, len, *out);
    cm_error_clear();
    free(b);
    free(b2);
    return CM_OK;
}

/* src: the files this batch's model came from ("model restored from S.sav, imported
 * F.h5"; NULL: none yet), named in the message of a later solve, export, save or results
 * failure, so a collapse or a numeric failure says which inputs led to it. */
static int exec(ms_session *ss, const char *file, const command *c, ms_model **mp, ms_batch_stats *st,
                const char *src)
{
    ms_model *m = *mp;
    if (c->cmd != C_RESTORE && !m)
        CM_FAIL(CM_ERR_INPUT, "%s:%d: no model: the file must `restore` a SAV first", file, c->line);
    double t0 = cm_wall_s();
    int rc = CM_OK;
    switch (c->cmd) {
    case C_RESTORE: {
        ms_model *n = NULL;
        /* `restore -`: a copy of the accepted model, as a restore of its SAV would give
         * (ms_sav_clone's contract: what ms_sav_read() of ms_sav_write() builds), into the
         * model in hand when it has the accepted one's mesh (ms_sav_clone_into) */
        if (!strcmp(c->arg, "-"))
            rc = ss->acc ? ms_sav_clone_into(mp, ss->acc)
                         : cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s:%d: `restore -`: no accepted model in "
                                           "this session (a batch's `accept` keeps one)", file, c->line);
        else if ((rc = restore(ss, c->arg, &n)) == CM_OK) { ms_model_free(*mp); *mp = n; }
        st->io_s += cm_wall_s() - t0;
        break;
    }
    case C_IMPORT:
        if (strcmp(c->arg, "-") != 0) rc = ms_io_import(m, c->arg);
        else if (!ss->pipe_in)
            rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s:%d: `import -` takes the block mechsim serve "
                                 "received with the line (a frame, exchange/cmdline.h), and there is none", file, c->line);
        else rc = ms_io_import_block(m, ss->pipe_in, "the coupler's flow_to_mech frame");
        /* io_s is file work (the summary's wall_s.io); a frame's block is in memory, so
         * its decoding and export's encoding below are the rest of the call's wall time */
        if (strcmp(c->arg, "-") != 0) st->io_s += cm_wall_s() - t0;
        break;
    case C_EXPORT:
        if (!ss->hooks.writer) { /* the MPI flavour's other ranks: rank 0 writes */
        } else if (strcmp(c->arg, "-") != 0) rc = ms_io_export(m, c->arg, &ss->io);
        else if (!ss->serving)
            rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "`export -` passes the block back to the coupler "
                                 "through mechsim serve; a batch run alone needs a file name");
        else {
            ex_xblock_free(ss->pipe_out);
            ss->pipe_out = NULL;
            rc = ms_io_export_block(m, &ss->pipe_out);
        }
        if (strcmp(c->arg, "-") != 0) st->io_s += cm_wall_s() - t0;
        break;
    case C_SAVE:
        if (!ss->hooks.writer) break;
        rc = ms_sav_write(m, c->arg, &ss->io);
        if (rc == CM_OK && ss->cache_on) remember(ss, c->arg, m);
        st->io_s += cm_wall_s() - t0;
        break;
    case C_RESULTS:
        rc = ss->hooks.results ? ss->hooks.results(ss->hooks.ctx, m, c->arg, &ss->io)
                               : ms_io_write_results_opt(m, c->arg, NULL, 0, &ss->io, !c->no_xdmf);
        st->io_s += cm_wall_s() - t0;
        break;
    case C_SOLVE: {
        ms_solve_info si;
        ms_model_set_fault(m, ss->io.fault);
        rc = ss->hooks.solve ? ss->hooks.solve(ss->hooks.ctx, m, c->ratio, c->steps, &si)
                             : ms_model_solve_with(m, ss->solver, c->ratio, c->steps, &si);
        st->mech_s += cm_wall_s() - t0;
        st->n_solves++;
        if (rc == CM_OK) rc = ms_history_record(m);
        if (rc == CM_OK && ss->hooks.writer)
            fprintf(stderr, "mechsim: solve: ratio %.3g (local %.3g, average %.3g), %d Newton iterations, "
                    "%d sub-steps, %d cuts, %d plastic zones, %.3f s\n", si.ratio, si.ratio_local,
                    si.ratio_average, si.newton, si.substeps, si.cuts, si.n_plastic, si.wall_s);
        break;
    }
    case C_HISTORY: rc = ms_history_add(m, c->arg, c->arg2, c->index); break;
    case C_ACCEPT: /* a copy, so that the batches after it cannot change it (into the last one's arrays) */
        rc = ms_sav_clone_into(&ss->acc, m);
        break;
    case C_PRINT:
        if (!ss->hooks.writer) break;
        if (!strcmp(c->arg, "ratio")) printf("ratio %.6g\n", ms_model_last_ratio(m));
        else if (!strcmp(c->arg, "summary"))
            printf("scene %s: %d zones, %d nodes, %ld solves, %ld Newton iterations, last ratio %.3g, "
                   "settlement_max_m %.9g\n", ms_model_scene(m), ms_model_n_zones(m), ms_model_n_nodes(m),
                   ms_model_n_solves(m), ms_model_n_newton(m), ms_model_last_ratio(m), ms_model_settlement_max(m));
        else if (!strcmp(c->arg, "history")) {
            for (int i = 0; i < ms_model_n_histories(m); i++) {
                int kind, n;
                const double *v;
                const char *name = ms_model_history(m, i, &kind, &v, &n);
                printf("history %s %s", name, ms_history_quantity_name(kind));
                for (int k = 0; k < n; k++) printf(" %.9g", v[k]);
                printf("\n");
            }
        } else if (!strcmp(c->arg, "zone")) {
            int nz = ms_model_n_zones(m);
            if (c->index >= nz) CM_FAIL(CM_ERR_INPUT, "%s:%d: print zone %d: the model has %d zones", file, c->line, c->index, nz);
            print_zone(m, c->index);
        } else {
            int nn = ms_model_n_nodes(m), dim = ms_model_dim(m);
            if (c->index >= nn) CM_FAIL(CM_ERR_INPUT, "%s:%d: print node %d: the model has %d nodes", file, c->line, c->index, nn);
            const double *u = ms_model_displacement(m);
            printf("node %d: displacement_m", c->index);
            for (int k = 0; k < dim; k++) printf(" %.9g", u[c->index * dim + k]);
            printf("\n");
        }
        fflush(stdout);
        break;
    }
    if (rc != CM_OK) {
        static const char *const names[] = {"restore", "import", "solve", "export", "save", "results", "history", "print",
                                            "accept"};
        int of_model = c->cmd == C_SOLVE || c->cmd == C_EXPORT || c->cmd == C_SAVE || c->cmd == C_RESULTS;
        if (src && of_model) cm_error_prefix("%s:%d: %s: %s", file, c->line, names[c->cmd], src);
        else cm_error_prefix("%s:%d: %s", file, c->line, names[c->cmd]);
    }
    return rc;
}

void ms_session_set_hooks(ms_session *s, const ms_session_hooks *h)
{
    if (!s) return;
    if (h) s->hooks = *h;
    else { memset(&s->hooks, 0, sizeof s->hooks); s->hooks.writer = 1; }
}

void ms_session_set_pipe_in(ms_session *s, const ex_xblock *b) { s->pipe_in = b; }
void ms_session_set_serving(ms_session *s, int on) { if (s) s->serving = on != 0; }

ex_xblock *ms_session_take_pipe_out(ms_session *s)
{
    ex_xblock *b = s->pipe_out;
    s->pipe_out = NULL;
    return b;
}

void ms_session_set_io(ms_session *s, const cm_io *io)
{
    if (s) s->io = io ? *io : (cm_io){1, NULL};
}

int ms_batch_run(const char *path, const cm_io *io, ms_model **model, ms_batch_stats *stats)
{
    ms_session *s = NULL;
    CM_TRY(ms_session_create(0, &s));
    ms_session_set_io(s, io);
    int rc = ms_batch_run_in(s, path, model, stats);
    ms_session_free(s);
    return rc;
}

/* The batch file's text (malloc'ed, *len bytes, NUL-ended). A serving session reads a file
 * it read before, with the same identity, size and modification time (one stat), from its
 * copy: the coupler names the same few files at every iteration (one entry a path: a
 * changed file replaces its own). */
static int read_batch(ms_session *ss, const char *path, char **text, size_t *len)
{
    struct stat st;
    int have = ss->serving && stat(path, &st) == 0;
    int slot = -1; /* the entry of this path (one a path), whatever its stat said */
    for (int i = 0; have && slot < 0 && i < BT_N; i++)
        if (ss->bt[i].path && !strcmp(ss->bt[i].path, path)) slot = i;
    if (slot >= 0) {
        const struct stat *c = &ss->bt[slot].st;
        if (st.st_ino == c->st_ino && st.st_dev == c->st_dev && st.st_size == c->st_size &&
            st.st_mtim.tv_sec == c->st_mtim.tv_sec && st.st_mtim.tv_nsec == c->st_mtim.tv_nsec) {
            int i = slot;
            *text = malloc(ss->bt[i].len + 1);
            if (!*text) CM_FAIL(CM_ERR_NOMEM, "out of memory");
            memcpy(*text, ss->bt[i].text, ss->bt[i].len + 1);
            *len = ss->bt[i].len;
            return CM_OK;
        }
    }
    CM_TRY(cm_read_file(path, text, len));
    /* kept for the next calls, under what stat said before the read (a file changed since
     * is read again next time); best effort: a copy that cannot be made is no error */
    if (!have) return CM_OK;
    int i = slot;
    if (i < 0) {
        i = ss->bt_next;
        ss->bt_next = (i + 1) % BT_N;
    }
    free(ss->bt[i].path);
    free(ss->bt[i].text);
    ss->bt[i].path = strdup(path);
    ss->bt[i].text = malloc(*len + 1);
    if (!ss->bt[i].path || !ss->bt[i].text) {
        free(ss->bt[i].path);
        free(ss->bt[i].text);
        ss->bt[i].path = ss->bt[i].text = NULL;
        return CM_OK;
    }
    memcpy(ss->bt[i].text, *text, *len + 1);
    ss->bt[i].len = *len;
    ss->bt[i].st = st;
    return CM_OK;
}

int ms_batch_run_in(ms_session *ss, const char *path, ms_model **model, ms_batch_stats *stats)
{
    ms_batch_stats dummy;
    if (!stats) stats = &dummy;
    memset(stats, 0, sizeof *stats);
    char *text = NULL;
    size_t len = 0;
    int rc = read_batch(ss, path, &text, &len);
    if (rc != CM_OK) return ss->hooks.agree ? ss->hooks.agree(ss->hooks.ctx, rc) : rc;
    int cap = 16, n = 0;
    command *cmds = malloc(sizeof *cmds * (size_t)cap);
    if (!cmds) { free(text); CM_FAIL(CM_ERR_NOMEM, "out of memory"); }
    int line = 0;
    for (char *p = text; p && *p && rc == CM_OK;) {
        char *nl = strchr(p, '\n');
        if (nl) *nl = 0;
        line++;
        if (strlen(p) > 4000) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s:%d: line too long", path, line); break; }
        if (n == cap) {
            command *c2 = realloc(cmds, sizeof *cmds * (size_t)(cap *= 2));
            if (!c2) { rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory"); break; }
            cmds = c2;
        }
        int empty;
        rc = parse_line(path, line, p, &cmds[n], &empty);
        if (rc == CM_OK && !empty) n++;
        p = nl ? nl + 1 : NULL;
    }
    free(text);
    if (rc == CM_OK && n == 0) rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: no commands", path);
    if (ss->hooks.agree) rc = ss->hooks.agree(ss->hooks.ctx, rc);
    /* the SAV restored and the file imported last, for the messages (exec) */
    const char *sav = NULL, *imp = NULL;
    char src[2 * sizeof cmds[0].arg + 64] = "";
    for (int i = 0; i < n && rc == CM_OK; i++) {
        rc = exec(ss, path, &cmds[i], model, stats, src[0] ? src : NULL);
        if (ss->hooks.agree) rc = ss->hooks.agree(ss->hooks.ctx, rc);   /* every rank stops together */
        if (rc != CM_OK) break;
        /* the MPI flavour's other ranks: rank 0 has written the SAV (the agree waited for it)
         * and remembered it; they remember it too, so that the next call's `restore` of it is
         * a copy on every rank, not a parse of the whole file on all but rank 0 */
        if (cmds[i].cmd == C_SAVE && !ss->hooks.writer && ss->cache_on) remember(ss, cmds[i].arg, *model);
        if (cmds[i].cmd == C_RESTORE) { sav = cmds[i].arg; imp = NULL; }
        else if (cmds[i].cmd == C_IMPORT) imp = cmds[i].arg;
        else continue;
        if (sav && imp) snprintf(src, sizeof src, "model restored from %s, imported %s", sav, imp);
        else if (sav) snprintf(src, sizeof src, "model restored from %s", sav);
        else snprintf(src, sizeof src, "imported %s", imp);
    }
    free(cmds);
    return rc;
}
