/*
 * mpi_main.c - bin-mpi/mechsim, the MPI flavour of mechsim (`make mpi`; built with PETSc and
 * the MPI flavour of HDF5, never the serial one): `mpiexec -n N bin-mpi/mechsim run SCENE
 * --out DIR` does what `mechsim run` does (main.c) on a slab partition of the zones
 * (mpi_part.h) with PETSc's Krylov solvers and AMG (mpi_solve.h): DIR/results.h5 written
 * collectively (mpi_results.h; the serial schema), and from rank 0, after the state is
 * gathered, DIR/results.xmf, DIR/results.subsidence.csv, DIR/mech.sav, DIR/summary.json,
 * plus DIR/mpi.json (ranks, unknowns, the solver, its iterations and walls, and the peak
 * resident memory of every rank). PETSc options (-ksp_type, -pc_type hypre, -ksp_rtol,
 * -log_view) follow the command. `serve` and `batch FILE` are the serial program's persistent
 * worker and batch call on the partition (mpi_serve.h; the coupler's ranks_mech); check and
 * bench are the serial program's. Exit codes as mechsim's: 0 ok, 2 bad input, 3 collapse,
 * 1 other.
 */
#include "mechsim/model.h"
#include "mechsim/ms_internal.h"
#include "mechsim/coupling.h"
#include "mechsim/deposit.h"
#include "mechsim/history.h"
#include "mechsim/mpi_part.h"
#include "mechsim/mpi_results.h"
#include "mechsim/mpi_serve.h"
#include "mechsim/mpi_solve.h"
#include "mechsim/sav.h"
#include "mechsim/summary.h"
#include "common/fsutil.h"
#include "common/hugepage.h"
#include "common/status.h"
#include "common/version.h"

#include <petscsys.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

static const char *USAGE =
    "usage: mpiexec -n N mechsim run SCENE --out DIR [--rtol R] [PETSc options]\n"
    "       mpiexec -n N mechsim serve [--rtol R] [PETSc options]\n"
    "       mpiexec -n N mechsim batch FILE [--summary PATH] [--no-sync] [--rtol R] [PETSc options]\n"
    "The MPI flavour of mechsim (bin-mpi/mechsim): builds the model from the scene as\n"
    "`mechsim run` does, splits its zones into N slabs along z, solves to equilibrium with\n"
    "PETSc (CG or GMRES, GAMG with the rigid-body modes; R the relative tolerance of each\n"
    "linear solve; default: each Newton correction's from the ratio target, 1e-2 x target /\n"
    "ratio within [1e-10, 1e-4]) and writes DIR/results.h5 (one file, written collectively),\n"
    "DIR/results.xmf, DIR/mech.sav, DIR/summary.json and DIR/mpi.json (ranks, solver,\n"
    "iterations, walls, memory per rank). Structured meshes; no platen boundaries yet.\n"
    "serve and batch: `mechsim serve` and `mechsim batch` (the coupler's persistent worker\n"
    "with [coupling] ranks_mech = N) with every solve on the N ranks; rank 0 reads the\n"
    "requests and writes the replies, the exports, the SAVs and the summaries; results files\n"
    "are written collectively. Other commands (check, bench): the serial bin/mechsim.\n"
    "exit codes: 0 ok, 2 bad input, 3 no equilibrium (collapse), 1 other failures\n";

static double peak_rss_mb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss / 1024.0;   /* Linux: kB */
}

/* Per-rank figures of mpi.json, in this order. */
enum { PR_RSS, PR_CPU, PR_INTEGRATE, PR_ASSEMBLE, PR_SETUP, PR_KSP, PR_N };
static const char *const PR_NAMES[PR_N] = {"peak_rss_mb", "cpu_s", "integrate_cpu_s", "assemble_cpu_s",
                                           "pc_setup_cpu_s", "ksp_cpu_s"};

static double cpu_total_s(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec + (double)ru.ru_stime.tv_sec +
           1e-6 * (double)ru.ru_stime.tv_usec;
}

/* DIR/mpi.json from rank 0: what the run cost; pr[r * PR_N + k] the per-rank figures. */
static int write_mpi_json(const char *path, const ms_mpi_part *p, const ms_model *m, const ms_solve_info *si,
                          const ms_mpi_stats *st, double build_s, double solve_s, double io_s, double total_s,
                          const double *pr)
{
    size_t cap = 4096 + (size_t)p->size * PR_N * 24;
    char *b = malloc(cap);
    if (!b) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    int n = snprintf(b, cap,
                     "{\n  \"program\": \"mechsim-mpi\",\n  \"version\": \"%s\",\n  \"ranks\": %d,\n"
                     "  \"zones\": %d,\n  \"nodes\": %d,\n  \"unknowns\": %d,\n  \"partition\": \"slab-z\",\n"
                     "  \"ksp_type\": \"%s\",\n  \"pc_type\": \"%s\",\n  \"newton_iterations\": %d,\n"
                     "  \"ksp_solves\": %d,\n  \"pc_setups\": %d,\n  \"ksp_iterations\": %ld,\n  \"ratio\": %.6g,\n"
                     "  \"wall_s\": {\"total\": %.4f, \"build\": %.4f, \"solve\": %.4f, \"assemble\": %.4f, "
                     "\"pc_setup\": %.4f, \"ksp\": %.4f, \"io\": %.4f},\n  \"per_rank\": {",
                     HBSIM_VERSION, p->size, m->nz, m->nn, m->nn * m->dim, st->ksp_type, st->pc_type, si->newton,
                     st->ksp_solves, st->pc_setups, st->ksp_its, si->ratio, total_s, build_s, solve_s, st->assemble_s, st->setup_s,
                     st->ksp_s, io_s);
    for (int k = 0; k < PR_N && n > 0 && (size_t)n < cap; k++) {
        n += snprintf(b + n, cap - (size_t)n, "%s\n    \"%s\": [", k ? "," : "", PR_NAMES[k]);
        for (int r = 0; r < p->size && n > 0 && (size_t)n < cap; r++)
            n += snprintf(b + n, cap - (size_t)n, "%s%.4g", r ? ", " : "", pr[r * PR_N + k]);
        if (n > 0 && (size_t)n < cap) n += snprintf(b + n, cap - (size_t)n, "]");
    }
    if (n > 0 && (size_t)n < cap) n += snprintf(b + n, cap - (size_t)n, "\n  }\n}\n");
    int rc = n > 0 && (size_t)n < cap ? cm_write_file_atomic(path, b, (size_t)n, NULL)
                                       : cm_error_set_at(__FILE__, __LINE__, CM_ERR_INTERNAL, "mpi.json too long");
    free(b);
    return rc;
}

/* PETSc's allocations through malloc with huge-page advice for the large ones
 * (common/hugepage.h): the matrix and GAMG's hierarchy are most of a rank's memory, and their
 * first-touch page faults were ~2.5-2.8 s of system time a rank at 46^3 on 1 and on 2 ranks
 * alike (`/usr/bin/time` under mpiexec, load 16-19; 165 000-170 000 minor faults a rank), the
 * part of the run that did not shrink with the ranks. PETSC_MEMALIGN is 16 here, which malloc
 * gives. */
static PetscErrorCode hp_malloc(size_t n, PetscBool clear, int line, const char fn[], const char file[], void **r)
{
    (void)line; (void)fn; (void)file;
    if (!n) { *r = NULL; return 0; }
    void *q = clear ? calloc(n, 1) : malloc(n);
    if (!q) return PETSC_ERR_MEM;
    *r = cm_hugepage_advise(q, n);
    return 0;
}

static PetscErrorCode hp_free(void *q, int line, const char fn[], const char file[])
{
    (void)line; (void)fn; (void)file;
    free(q);
    return 0;
}

static PetscErrorCode hp_realloc(size_t n, int line, const char fn[], const char file[], void **r)
{
    (void)line; (void)fn; (void)file;
    if (!n) { free(*r); *r = NULL; return 0; }
    void *q = realloc(*r, n);
    if (!q) return PETSC_ERR_MEM;
    *r = cm_hugepage_advise(q, n);
    return 0;
}

/* Before PetscInitialize (PETSc's rule); -malloc_debug and friends still replace it. */
static void petsc_hugepages(void)
{
    if (!getenv("MECHSIM_MPI_PLAIN_MALLOC")) (void)PetscMallocSet(hp_malloc, hp_free, hp_realloc);
}

static int fail(int rank, int rc, const char *what)
{
    if (rank == 0) fprintf(stderr, "mechsim %s: %s: %s\n", what, cm_status_name(rc), cm_error_msg());
    return cm_exit_code(rc);
}

static int cmd_run(const char *scene, const char *out, double rtol)
{
    MPI_Comm comm = PETSC_COMM_WORLD;
    int rank;
    MPI_Comm_rank(comm, &rank);
    double t0 = cm_wall_s();
    ms_model *m = NULL;
    ms_mpi_part p;
    int rc = cm_mpi_agree(comm, ms_model_load(scene, &m));
    if (rc == CM_OK) rc = cm_mpi_agree(comm, ms_mpi_part_init(comm, m, &p));
    if (rc == CM_OK && rank == 0) rc = cm_mkdir_p(out);
    rc = cm_mpi_agree(comm, rc);
    if (rc != CM_OK) { ms_model_free(m); return fail(rank, rc, "run"); }
    char p_sum[4096], p_res[4096], p_sav[4096], p_mpi[4096], msg[2048];
    cm_path_join(p_sum, sizeof p_sum, out, "summary.json");
    cm_path_join(p_res, sizeof p_res, out, "results.h5");
    cm_path_join(p_sav, sizeof p_sav, out, "mech.sav");
    cm_path_join(p_mpi, sizeof p_mpi, out, "mpi.json");
    ms_mpi_note(&p, "model built");
    double t1 = cm_wall_s();
    double r_init[3] = {NAN, NAN, NAN};
    if (ms_mpi_unbalanced(m, &p, r_init) != CM_OK) cm_error_clear();
    ms_mpi_opts o = {rtol, NULL};
    ms_solve_info si;
    ms_mpi_stats st;
    int src = ms_mpi_solve(m, &p, &o, 0, 0, &si, &st);
    double t2 = cm_wall_s();
    ms_mpi_note(&p, "solved");
    snprintf(msg, sizeof msg, "%s", src == CM_OK ? "" : cm_error_msg());
    if (src < 0) { ms_model_free(m); return fail(rank, src, "run"); }
    /* rank 0 gets the whole state for the serial writers; the porosity update, the reset
     * and the histories in the order `mechsim run` (main.c, solve.c) applies them */
    rc = cm_mpi_agree(comm, ms_mpi_gather_state(m, &p));
    if (rc == CM_OK && src == CM_OK) {
        if (rank == 0) {
            fprintf(stderr, "mechsim run: initial ratio %.3g (local; average %.3g), ratio %.3g, %d Newton iterations, "
                    "%d sub-steps, %d cuts, %d plastic zones, %.3f s (%d ranks, %s/%s, %ld Krylov iterations)\n",
                    r_init[0], r_init[1], si.ratio, si.newton, si.substeps, si.cuts, si.n_plastic, si.wall_s,
                    p.size, st.ksp_type, st.pc_type, st.ksp_its);
        }
        /* each rank its own zones' porosity, gathered into rank 0 (mpi_solve.h) */
        rc = ms_mpi_update_porosity(m, &p, 0);
        if (rc == CM_OK && ms_model_resets_displacement(m)) ms_model_reset_displacement(m);
        if (rc == CM_OK && rank == 0) rc = ms_history_record(m);
        rc = cm_mpi_agree(comm, rc);
    }
    ms_mpi_note(&p, "gathered");
    /* the last rank lays results.h5 out while rank 0 writes the CSV and the SAV (serial
     * files of the gathered state); then every rank writes its rows (mpi_results.h) */
    if (rc == CM_OK) {
        ms_mpi_results_tmp rt;
        ms_mpi_results_layout(m, &p, p_res, &rt);
        int wrc = CM_OK;
        if (rank == 0) {
            char csv[4200];
            ms_deposit_csv_path(p_res, csv, sizeof csv);
            wrc = ms_deposit_write_csv(m, csv, NULL);
            if (wrc == CM_OK && src == CM_OK) wrc = ms_sav_write(m, p_sav, NULL);
        }
        ms_mpi_note(&p, "sav and layout");
        rc = ms_mpi_results_finish(m, &p, &rt);
        wrc = cm_mpi_agree(comm, wrc);
        if (rc == CM_OK) rc = wrc;
    }
    ms_mpi_note(&p, "results written");
    double t3 = cm_wall_s();
    double mine[PR_N] = {peak_rss_mb(), cpu_total_s(), st.integrate_cpu_s, st.assemble_cpu_s, st.setup_cpu_s,
                         st.ksp_cpu_s};
    double *all = rank == 0 ? malloc(sizeof(double) * PR_N * (size_t)p.size) : NULL;
    int gathered = MPI_Gather(mine, PR_N, MPI_DOUBLE, all, PR_N, MPI_DOUBLE, 0, comm) == MPI_SUCCESS;
    if (!gathered) { free(all); all = NULL; }
    int final = rc != CM_OK ? rc : src;
    if (rc != CM_OK) snprintf(msg, sizeof msg, "%s", cm_error_msg());
    int jrc = CM_OK;
    if (rank == 0) {
        ms_walls w = {t3 - t0, t2 - t1, t3 - t2};
        jrc = ms_summary_write(p_sum, m, NULL, final, msg, &w, NULL);
        if (jrc == CM_OK)
            jrc = all ? write_mpi_json(p_mpi, &p, m, &si, &st, t1 - t0, t2 - t1, t3 - t2, t3 - t0, all)
                      : gathered ? cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory")
                                 : cm_error_set_at(__FILE__, __LINE__, CM_ERR_IO, "cannot gather the ranks' figures (MPI_Gather)");
    }
    free(all);
    jrc = cm_mpi_agree(comm, jrc);
    ms_model_free(m);
    if (final != CM_OK) {
        cm_error_set_at(__FILE__, __LINE__, final, "%s", msg);
        return fail(rank, final, "run");
    }
    if (jrc != CM_OK) return fail(rank, jrc, "run");
    return 0;
}

/* A PETSc option: "-x..." (one dash, then a name). A bare "-" is a value (--summary -,
 * standard output), "--x" one of ours. */
static int petsc_option(const char *a) { return a[0] == '-' && a[1] && a[1] != '-'; }

int main(int argc, char **argv)
{
    /* help and version without MPI (PETSc would take --help for its own) */
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        fputs(USAGE, argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    if (!strcmp(argv[1], "--version")) {
        char v[256];
        printf("%s (MPI flavour, PETSc %d.%d.%d)\n", cm_version_string("mechsim", v, sizeof v), PETSC_VERSION_MAJOR,
               PETSC_VERSION_MINOR, PETSC_VERSION_SUBMINOR);
        return 0;
    }
    cm_hugepage_reexec(argv);   /* every MPI command is long-lived (common/hugepage.h) */
    int is_run = !strcmp(argv[1], "run"), is_serve = !strcmp(argv[1], "serve"), is_batch = !strcmp(argv[1], "batch");
    if (!is_run && !is_serve && !is_batch) {
        fprintf(stderr, "mechsim (MPI flavour): unknown command '%s': run, serve and batch run under MPI; "
                "check and bench are bin/mechsim's\n%s", argv[1], USAGE);
        return 2;
    }
    if (!is_run) {
        /* our arguments up to the first PETSc option (-x); --rtol taken out */
        char *args[16] = {argv[1]};   /* "batch" (ex_mech_batch_parse's argv[0]) */
        int na = 1, i;
        double rtol = 0.0;
        for (i = 2; i < argc && !(petsc_option(argv[i])); i++) {
            if (!strcmp(argv[i], "--help")) { fputs(USAGE, stdout); return 0; }
            if (!strcmp(argv[i], "--rtol") && i + 1 < argc) {
                char *end;
                rtol = strtod(argv[++i], &end);
                if (*end || !(rtol > 0 && rtol < 1)) {
                    fprintf(stderr, "mechsim %s: --rtol '%s': expected a number in (0, 1)\n", argv[1], argv[i]);
                    return 2;
                }
            } else if (na < 15) args[na++] = argv[i];
            else { fprintf(stderr, "mechsim %s: too many arguments\n%s", argv[1], USAGE); return 2; }
        }
        args[na] = NULL;
        if (is_serve && na > 1) { fprintf(stderr, "mechsim serve: unexpected argument '%s'\n%s", args[1], USAGE); return 2; }
        /* OpenMPI: a rank waiting in a collective yields its core (a worker shares the
         * machine with flowsim and the coupler; mpiexec --mca or the environment override) */
        setenv("OMPI_MCA_mpi_yield_when_idle", "1", 0);
        petsc_hugepages();
        if (PetscInitialize(&argc, &argv, NULL, NULL)) { fprintf(stderr, "mechsim %s: PETSc failed to start\n", argv[1]); return 1; }
        int ec = is_serve ? ms_mpi_serve(PETSC_COMM_WORLD, rtol) : ms_mpi_batch(PETSC_COMM_WORLD, rtol, na, args);
        PetscFinalize();
        return ec;
    }
    const char *scene = NULL, *out = NULL;
    double rtol = 0.0;
    int i;
    for (i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) { fputs(USAGE, stdout); return 0; }
        if (!strcmp(argv[i], "--out") && i + 1 < argc) out = argv[++i];
        else if (!strcmp(argv[i], "--rtol") && i + 1 < argc) {
            char *end;
            rtol = strtod(argv[++i], &end);
            if (*end || !(rtol > 0 && rtol < 1)) {
                fprintf(stderr, "mechsim run: --rtol '%s': expected a number in (0, 1)\n", argv[i]);
                return 2;
            }
        } else if (petsc_option(argv[i])) break;    /* PETSc's options from here */
        else if (argv[i][0] == '-' || scene) {
            fprintf(stderr, "mechsim run: unexpected argument '%s'\n%s", argv[i], USAGE);
            return 2;
        } else scene = argv[i];
    }
    if (!scene || !out) { fprintf(stderr, "mechsim run: need SCENE and --out DIR\n%s", USAGE); return 2; }
    petsc_hugepages();
    if (PetscInitialize(&argc, &argv, NULL, NULL)) { fprintf(stderr, "mechsim run: PETSc failed to start\n"); return 1; }
    int ec = cmd_run(scene, out, rtol);
    PetscFinalize();
    return ec;
}
