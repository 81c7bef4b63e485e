/* test_fs_scene_walk.c - every numeric key of every shipped case (cases/NAME.ini), given an
 * absurd value, is refused by the programs that read it (issue 10, item 7).
 *
 * For each key line whose value is a list of numbers, its first (and, for lists, its last)
 * number is replaced by 1e308, -1e308, 1e-300, nan and inf, and the scene is read as the
 * programs read it, in this process: flowsim's `check` (fs_model_from_scene,
 * fs_reference_from_scene, unread [reference] keys) when the scene has [initial], mechsim's
 * model (ms_model_from_scene) when it has [mech_material], and the coupler's keys
 * (cp_config_read) when it has both. A value is refused when some reader returns
 * CM_ERR_INPUT (exit 2) with the key in its message. 1e-300 counts as absurd only where 0 is
 * refused too (elsewhere it is as good as the 0 the key accepts). The test asserts that no
 * absurd value is accepted and that no refusal is of another kind or leaves the key unnamed;
 * it reports the counts of keys and of (key, value) pairs. */
#include "tests/testlib.h"
#include "common/scene.h"
#include "common/status.h"
#include "coupler/cp_config.h"
#include "flowsim/fs_model.h"
#include "flowsim/fs_reference.h"
#include "mechsim/model.h"

#include <ctype.h>
#include <glob.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* 0: every reader accepted; 1: refused with the key named (exit 2); -1: refused as bad input
 * without naming the key (a check across keys); -2: refused as another kind of error
 * (*why: the message) */
static int read_scene(const char *path, const char *key, char *why, size_t nwhy)
{
    cm_scene *sc = NULL;
    int rc = cm_scene_load(path, &sc);
    int flow = 0, mech = 0;
    if (!rc) {
        flow = cm_scene_find(sc, "initial") != NULL;
        mech = cm_scene_find(sc, "mech_material") != NULL;
    }
    if (!rc && flow) {
        fs_model *m = NULL;
        fs_reference *ref = NULL;
        rc = fs_model_from_scene(sc, &m);
        if (!rc) rc = fs_reference_from_scene(m, sc, &ref);
        static const char *const owned[] = {"reference", NULL};
        if (!rc) rc = cm_scene_check_unread(sc, owned);
        fs_reference_free(ref);
        fs_model_free(m);
    }
    if (!rc && mech) {
        ms_model *mm = NULL;
        rc = ms_model_from_scene(sc, &mm);
        ms_model_free(mm);
    }
    cm_scene_free(sc);
    if (!rc && mech && flow) {
        cp_config c;
        rc = cp_config_read(path, -1, NULL, &c);
        if (!rc) cp_config_free(&c);
    }
    if (!rc) return 0;
    snprintf(why, nwhy, "%s", cm_error_msg());
    cm_error_clear();
    char named[128];
    snprintf(named, sizeof named, "%s", key);
    if (rc != CM_ERR_INPUT) return -2;
    return strstr(why, named) ? 1 : -1;
}

static int is_number(const char *tok)
{
    char *end;
    strtod(tok, &end);
    return end != tok && *end == '\0';
}

/* distinct "[type] key" names; key_add returns 1 when name was already in ks */
typedef struct { char name[160][64]; int n; } key_set;
static int key_add(key_set *ks, const char *name)
{
    for (int i = 0; i < ks->n; i++) if (!strcmp(ks->name[i], name)) return 1;
    if (ks->n < 160) snprintf(ks->name[ks->n++], sizeof ks->name[0], "%.63s", name);
    return 0;
}

typedef struct {
    int pairs_accepted, pairs_other, pairs_refused;
    key_set walked, big, tiny, nonfinite; /* accepting +-1e308, 1e-300 (0 refused), nan/inf */
} walk_counts;

/* Scene text with the number at token position tok (-1: last) of line `line` (0-based)
 * replaced by val. */
static void mutate(const char *text, int line, int tok, const char *val, char *out, size_t n)
{
    size_t o = 0;
    int ln = 0;
    for (const char *p = text; *p && o + 1 < n;) {
        const char *eol = strchr(p, '\n');
        size_t len = eol ? (size_t)(eol - p) : strlen(p);
        if (ln == line) {
            const char *eq = memchr(p, '=', len);
            size_t head = (size_t)(eq - p) + 1;
            const char *v = eq + 1, *end = p + len;
            const char *cmt = strstr(v, " ;");
            if (cmt && cmt < end) end = cmt;
            /* token boundaries */
            const char *ts[64], *te[64];
            int nt = 0;
            for (const char *q = v; q < end && nt < 64;) {
                while (q < end && (isspace((unsigned char)*q) || *q == ',')) q++;
                if (q >= end) break;
                ts[nt] = q;
                while (q < end && !isspace((unsigned char)*q) && *q != ',') q++;
                te[nt++] = q;
            }
            int k = tok < 0 ? nt - 1 : tok;
            o += (size_t)snprintf(out + o, n - o, "%.*s", (int)head, p);
            o += (size_t)snprintf(out + o, n - o, "%.*s%s%.*s", (int)(ts[k] - v), v, val,
                                  (int)(p + len - te[k]), te[k]);
        } else {
            o += (size_t)snprintf(out + o, n - o, "%.*s", (int)len, p);
        }
        if (eol && o + 1 < n) out[o++] = '\n';
        out[o] = '\0';
        p += len + (eol ? 1 : 0);
        ln++;
    }
}

static void walk_case(const char *file, walk_counts *wc)
{
    FILE *f = fopen(file, "r");
    CHECK_MSG(f, "cannot open %s", file);
    static char text[1 << 16], mut[1 << 16], why[2048];
    size_t len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[len] = '\0';
    char path[1024];
    snprintf(path, sizeof path, "%s/walk.ini", t_tmpdir());
    t_write_text(path, text);
    int base = read_scene(path, "", why, sizeof why);
    CHECK_MSG(base == 0, "%s as shipped is refused: %s", file, why);
    char section[512] = "";
    static key_set seen;
    seen.n = 0;
    int ln = 0;
    for (const char *p = text; *p; ln++) {
        const char *eol = strchr(p, '\n');
        size_t l = eol ? (size_t)(eol - p) : strlen(p);
        char buf[512];
        snprintf(buf, sizeof buf, "%.*s", (int)(l < sizeof buf - 1 ? l : sizeof buf - 1), p);
        p += l + (eol ? 1 : 0);
        char *t = buf;
        int indented = isspace((unsigned char)*t);
        while (isspace((unsigned char)*t)) t++;
        if (*t == '[') {
            char *c = strchr(t, ']');
            if (c) *c = '\0';
            snprintf(section, sizeof section, "%s", t + 1);
            continue;
        }
        char *eq = strchr(t, '=');
        if (indented || !*t || *t == ';' || *t == '#' || !eq) continue;
        *eq = '\0';
        char key[128];
        snprintf(key, sizeof key, "%.120s", t);
        for (size_t k = strlen(key); k > 0 && isspace((unsigned char)key[k - 1]);) key[--k] = '\0';
        char val[512];
        snprintf(val, sizeof val, "%.500s", eq + 1);
        char *cmt = strstr(val, " ;");
        if (cmt) *cmt = '\0';
        int ntok = 0, numeric = 1;
        for (char *tk = strtok(val, " \t,"); tk; tk = strtok(NULL, " \t,")) { ntok++; numeric &= is_number(tk); }
        if (!ntok || !numeric) continue;
        char tkey[200], fkey[200];
        snprintf(tkey, sizeof tkey, "[%.*s] %s", (int)strcspn(section, " "), section, key);
        key_add(&wc->walked, tkey);
        /* a key of a labelled section type walked once a file: its other sections of the same
         * type ([material A], [material B]) go through the same reader, and a deposit's
         * repeated layers would multiply the walk's model builds */
        snprintf(fkey, sizeof fkey, "[%.*s%s] %s", (int)strcspn(section, " "), section,
                 strchr(section, ' ') ? " NAME" : "", key);
        if (key_add(&seen, fkey)) continue;
        int big = 0, tiny = 0, nonfinite = 0;
        for (int pos = 0; pos < (ntok > 1 ? 2 : 1); pos++) {
            int tok = pos == 0 ? 0 : -1;
            mutate(text, ln, tok, "0", mut, sizeof mut);
            t_write_text(path, mut);
            int zero = read_scene(path, key, why, sizeof why), zero_refused = zero != 0;
            static const char *const absurd[] = {"1e308", "-1e308", "1e-300", "nan", "inf", "-inf"};
            for (int a = 0; a < 6; a++) {
                if (a == 2 && !zero_refused) continue;
                mutate(text, ln, tok, absurd[a], mut, sizeof mut);
                t_write_text(path, mut);
                int r = read_scene(path, key, why, sizeof why);
                if (r == 0) {
                    wc->pairs_accepted++;
                    if (a < 2) big = 1; else if (a == 2) tiny = 1; else nonfinite = 1;
                    t_info("%s: [%s] %s: %s accepted (token %d)", file, section, key, absurd[a], tok);
                } else if (r < 0 && !(a == 2 && r == -1 && zero == -1)) {
                    /* (1e-300 refused by the same check across keys that refuses 0 is right) */
                    wc->pairs_other++;
                    t_info("%s: [%s] %s = %s refused without naming the key or not as bad input: %s", file,
                           section, key, absurd[a], why);
                } else wc->pairs_refused++;
            }
        }
        if (big) key_add(&wc->big, tkey);
        if (tiny) key_add(&wc->tiny, tkey);
        if (nonfinite) key_add(&wc->nonfinite, tkey);
    }
}

TEST(fs_scene_walk_absurd_values_refused)
{
    glob_t g;
    CHECK_INT(glob("cases/*.ini", 0, NULL, &g), 0);
    CHECK_MSG(g.gl_pathc >= 10, "only %zu shipped cases found", g.gl_pathc);
    static walk_counts wc;
    /* the files scenes name beside them (a corner-point grid, a MESH): the walked copy
     * lives in the test's folder */
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "find cases -maxdepth 1 -type f ! -name '*.ini' -exec cp {} '%s/' ';'", t_tmpdir());
    CHECK_INT(t_run(NULL, 0, "%s", cmd), 0);
    for (size_t i = 0; i < g.gl_pathc; i++) {
        /* cases/field-3d.ini is cases/field-3d-coarse.ini on 25 x the cells (252 000): its
         * walk would build that model once a (key, value) pair (an hour here). It is walked
         * on the coarse scene's columns (nx, ny, dx_m, dy_m), so that its own keys
         * (ranks_flow, ranks_mech, call_timeout_s) are walked too; the coupler's reader wants
         * the MPI programs to exist (a build without `make mpi` has none), so mpi_bin_dir
         * names two stand-ins that are never run */
        if (!strcmp(g.gl_pathv[i], "cases/field-3d.ini")) {
            char shrunk[1024], stubs[1024], abs_stubs[4096];
            snprintf(shrunk, sizeof shrunk, "%s/field-3d-columns-50m.ini", t_tmpdir());
            snprintf(stubs, sizeof stubs, "%s/mpi-stand-ins", t_tmpdir());
            CHECK_INT(t_run(NULL, 0, "mkdir -p '%s' && for p in mechsim flowsim; do printf '#!/bin/sh\nexit 2\n' > '%s'/$p; "
                                     "chmod +x '%s'/$p; done", stubs, stubs, stubs), 0);
            CHECK_MSG(realpath(stubs, abs_stubs) != NULL, "%s", stubs);
            CHECK_INT(t_run(NULL, 0, "sed -e 's/^nx = 120$/nx = 24/' -e 's/^ny = 60$/ny = 12/' -e 's/^dx_m = 10$/dx_m = 50/' "
                                     "-e 's/^dy_m = 10$/dy_m = 50/' -e 's|^ranks_mech = 2$|ranks_mech = 2\\nmpi_bin_dir = %s|' "
                                     "cases/field-3d.ini > '%s' && grep -q '^nx = 24$' '%s' && grep -q '^dy_m = 50$' '%s' && "
                                     "grep -q '^mpi_bin_dir = ' '%s'", abs_stubs, shrunk, shrunk, shrunk, shrunk), 0);
            walk_case(shrunk, &wc);
            continue;
        }
        walk_case(g.gl_pathv[i], &wc);
    }
    t_info("%zu cases, %d distinct numeric keys walked: %d (line, value) cases refused with the key named, %d accepted, "
           "%d refused otherwise; keys accepting +-1e308: %d, 1e-300 (0 refused): %d, nan/inf: %d",
           g.gl_pathc, wc.walked.n, wc.pairs_refused, wc.pairs_accepted, wc.pairs_other, wc.big.n,
           wc.tiny.n, wc.nonfinite.n);
    globfree(&g);
    CHECK_INT(wc.pairs_accepted, 0);
    CHECK_INT(wc.pairs_other, 0);
}
