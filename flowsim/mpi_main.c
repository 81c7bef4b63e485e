/*
 * mpi_main.c - bin-mpi/flowsim, the MPI flavour of flowsim (`make mpi`; built with PETSc and
 * the MPI flavour of HDF5, never the serial one): `mpiexec -n N bin-mpi/flowsim run SCENE
 * --out DIR` does what `flowsim run` does (main.c) on a contiguous partition of the cells
 * (mpi_part.h) with PETSc's GMRES (mpi_sim.h): every rank reads the scene and builds the
 * model and the initial state with flowsim's own code (fs_model_from_scene, fs_sim_init), so
 * the start is the serial program's bit for bit; DIR/results.h5 is written collectively
 * (mpi_output.h; the serial schema) with history.csv, steps.csv, summary.json and
 * DIR/mpi.json (ranks, the solver, its iterations, and the CPU time of each phase and the
 * peak resident memory of every rank). PETSc options follow the command. Only `run` exists
 * and `serve` (mpi_serve.h, the coupler's persistent worker, [coupling] ranks_flow) here, for
 * structured meshes (sources and wells included; inactive cells refused, exit 2); check and
 * step are the serial program's. Exit codes as flowsim's: 0 ok, 2 bad
 * input, 3 did not converge, 1 other.
 */
#include "flowsim/fs_model.h"
#include "flowsim/fs_reference.h"
#include "flowsim/fs_sim.h"
#include "flowsim/fs_sim_parts.h"
#include "flowsim/mpi_output.h"
#include "flowsim/mpi_part.h"
#include "flowsim/mpi_serve.h"
#include "flowsim/mpi_sim.h"
#include "common/fsutil.h"
#include "common/scene.h"
#include "common/status.h"
#include "common/version.h"

#include <petscsys.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *USAGE =
    "usage: mpiexec -n N flowsim run SCENE --out DIR [--rtol R] [--quiet] [PETSc options]\n"
    "       mpiexec -n N flowsim serve SCENE [--rtol R] [PETSc options]\n"
    "The MPI flavour of flowsim (bin-mpi/flowsim): builds the model from the scene as\n"
    "`flowsim run` does, splits its cells into N contiguous ranges (slabs across the slowest\n"
    "axis), advances it with flowsim's Newton and time stepping, each linear system solved\n"
    "by PETSc (GMRES, block-Jacobi ILU(0); R a fixed relative tolerance, default the serial\n"
    "inexact-Newton forcing 1e-4 .. 1e-10), and writes DIR/results.h5 (one file, written\n"
    "collectively), results.xmf, history.csv, steps.csv, summary.json and DIR/mpi.json\n"
    "(ranks, solver, iterations, CPU time and memory per rank).\n"
    "Structured meshes with sources and wells; no inactive cells or restart yet (exit 2).\n"
    "serve: `flowsim serve`, the coupler's persistent worker ([coupling] ranks_flow = N),\n"
    "every call's steps on the N ranks (rank 0 reads the calls, writes the replies, the state,\n"
    "the flow->mech file and the summary); whole steps only (no --newton/--iterate); the\n"
    "accepted state (--accept, --state -, save STATE --accepted) kept whole on every rank.\n"
    "Other commands (check, step): the serial bin/flowsim.\n"
    "exit codes: 0 ok, 2 bad input, 3 did not converge, 1 other failures\n";

/* Per-rank figures of mpi.json, in this order. */
enum { PR_RSS, PR_CPU, PR_JAC, PR_RES, PR_UPD, PR_ASM, PR_SETUP, PR_KSP, PR_XCH, PR_CELLS, PR_GHOST, PR_N };
static const char *const PR_NAMES[PR_N] = {"peak_rss_mb", "cpu_s", "jacobian_cpu_s", "residual_cpu_s", "update_cpu_s",
                                           "assemble_cpu_s", "pc_setup_cpu_s", "ksp_cpu_s", "exchange_cpu_s", "cells",
                                           "ghost_cells"};

static int write_mpi_json(const char *path, const fs_mpi_part *p, const fs_model *m, const fs_counters *k,
                          const fs_mpi_stats *st, double build_s, double run_s, double io_s, double total_s,
                          const double *pr)
{
    size_t cap = 4096 + (size_t)p->size * PR_N * 24;
    char *b = malloc(cap);
    if (!b) CM_FAIL(CM_ERR_NOMEM, "out of memory");
    int n = snprintf(b, cap,
                     "{\n  \"program\": \"flowsim-mpi\",\n  \"version\": \"%s\",\n  \"ranks\": %d,\n"
                     "  \"cells\": %d,\n  \"equations\": %d,\n  \"unknowns\": %ld,\n  \"partition\": \"contiguous\",\n"
                     "  \"ksp_type\": \"%s\",\n  \"pc_type\": \"%s\",\n  \"steps\": %ld,\n  \"newton_iterations\": %ld,\n"
                     "  \"ksp_solves\": %ld,\n  \"ksp_iterations\": %ld,\n"
                     "  \"wall_s\": {\"total\": %.4f, \"build\": %.4f, \"run\": %.4f, \"jacobian\": %.4f, "
                     "\"linear_solve\": %.4f, \"ksp\": %.4f, \"io\": %.4f},\n  \"per_rank\": {",
                     HBSIM_VERSION, p->size, m->n_cells, m->neq, (long)m->n_cells * m->neq, st->ksp_type, st->pc_type,
                     k->steps, k->newton, st->ksp_solves, st->ksp_its, total_s, build_s, run_s, k->wall_jacobian_s,
                     k->wall_linear_s, st->ksp_wall_s, io_s);
    for (int q = 0; q < PR_N && n > 0 && (size_t)n < cap; q++) {
        n += snprintf(b + n, cap - (size_t)n, "%s\n    \"%s\": [", q ? "," : "", PR_NAMES[q]);
        for (int r = 0; r < p->size && n > 0 && (size_t)n < cap; r++)
            n += snprintf(b + n, cap - (size_t)n, "%s%.4g", r ? ", " : "", pr[r * PR_N + q]);
        if (n > 0 && (size_t)n < cap) n += snprintf(b + n, cap - (size_t)n, "]");
    }
    if (n > 0 && (size_t)n < cap) n += snprintf(b + n, cap - (size_t)n, "\n  }\n}\n");
    int rc = n > 0 && (size_t)n < cap ? cm_write_file_atomic(path, b, (size_t)n, NULL)
                                       : cm_error_set_at(__FILE__, __LINE__, CM_ERR_INTERNAL, "mpi.json too long");
    free(b);
    return rc;
}

static int fail(int rank, int rc, const char *what)
{
    if (rank == 0) fprintf(stderr, "flowsim %s: %s\n", what, cm_error_msg());
    return cm_exit_code(rc);
}

/* Every rank: the scene, the model and its validation, as main.c's. */
static int load(const char *scene, cm_scene **sc, fs_model **m)
{
    CM_TRY(cm_scene_load(scene, sc));
    CM_TRY(fs_model_from_scene(*sc, m));
    fs_reference *ref = NULL;
    int rc = fs_reference_from_scene(*m, *sc, &ref);   /* read so its keys validate; compared by bin/flowsim */
    fs_reference_free(ref);
    if (rc == CM_OK) {
        static const char *const owned[] = {"reference", NULL};
        rc = cm_scene_check_unread(*sc, owned);
    }
    if (rc == CM_OK && (*m)->restart_path[0])
        rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: [initial] restart: a restart is not supported by the "
                             "MPI flavour of flowsim yet", scene);
    if (rc == CM_OK && ((*m)->tough_save || (*m)->element_table))
        rc = cm_error_set_at(__FILE__, __LINE__, CM_ERR_INPUT, "%s: [output] %s: not written by the MPI flavour of "
                             "flowsim yet", scene, (*m)->tough_save ? "tough_save" : "element_table");
    return rc;
}

static int cmd_serve(const char *scene, double rtol)
{
    MPI_Comm comm = PETSC_COMM_WORLD;
    int rank;
    MPI_Comm_rank(comm, &rank);
    cm_scene *sc = NULL;
    fs_model *m = NULL;
    int rc = cm_mpi_agree(comm, load(scene, &sc, &m));
    if (rc != CM_OK) {
        int ec = fail(rank, rc, "serve");
        fs_model_free(m);
        cm_scene_free(sc);
        return ec;
    }
    m->linear = CM_LS_ILU_GMRES; /* the serial solver is never used: the cheapest to create */
    int ec = fs_mpi_serve(comm, m, rtol);
    fs_model_free(m);
    cm_scene_free(sc);
    return ec;
}

static int cmd_run(const char *scene, const char *out, double rtol, int quiet)
{
    MPI_Comm comm = PETSC_COMM_WORLD;
    int rank;
    MPI_Comm_rank(comm, &rank);
    double t0 = cm_wall_s();
    cm_scene *sc = NULL;
    fs_model *m = NULL;
    fs_sim *s = NULL;
    fs_mpi_part p;
    memset(&p, 0, sizeof p);
    fs_mpi_sim *w = NULL;
    fs_mpi_output *o = NULL;
    int rc = cm_mpi_agree(comm, load(scene, &sc, &m));
    fs_mpi_part pre = {.rank = rank};   /* for the notes before the partition exists */
    fs_mpi_note(&pre, "model loaded");
    if (rc == CM_OK) {
        /* the serial solver is never used here: not built (fs_sim_parts.h) */
        rc = fs_sim_part_create_bare(m, &s);
        fs_mpi_note(&pre, "simulation created");
        if (rc == CM_OK) rc = fs_sim_init(s);
        fs_mpi_note(&pre, "initialised");
        rc = cm_mpi_agree(comm, rc);
    }
    if (rc == CM_OK) rc = cm_mpi_agree(comm, fs_mpi_part_init(comm, m, &p));
    fs_mpi_opts opts = {rtol};
    if (rc == CM_OK) rc = cm_mpi_agree(comm, fs_mpi_sim_create(s, &p, &opts, &w));
    if (rc == CM_OK) rc = fs_mpi_output_create(m, &p, out, &o);
    if (rc != CM_OK) {
        int ec = fail(rank, rc, "run");
        fs_mpi_sim_free(w); fs_mpi_part_free(&p); fs_sim_free(s); fs_model_free(m); cm_scene_free(sc);
        return ec;
    }
    fs_mpi_note(&p, "model built");
    if (!quiet && rank == 0)
        fprintf(stderr, "flowsim (MPI, %d ranks): %s: %d cells, %d equations, heat %s, hydrate %s, ice %s\n", p.size,
                m->scene_name, m->n_cells, m->neq, m->heat ? "on" : "off",
                m->hydrate == 2 ? "kinetic" : m->hydrate ? "equilibrium" : "off", m->ice ? "on" : "off");
    double t1 = cm_wall_s();
    rc = fs_mpi_output_fields(o, s);
    fs_mpi_note(&p, "first output");
    double next_report = cm_wall_s();
    while (!rc && fs_sim_time(s) < m->t_end_s * (1 - 1e-12)) {
        if (fs_sim_counters(s)->steps >= m->max_steps) {
            rc = cm_error_set_at(__FILE__, __LINE__, CM_NOT_CONVERGED, "reached max_steps = %ld", m->max_steps);
            break;
        }
        long sw0 = fs_sim_counters(s)->switches;
        rc = fs_mpi_sim_step(w);
        if (rc) break;
        rc = fs_mpi_sim_production(w, fs_mpi_output_production(o));
        if (!rc) rc = fs_mpi_output_step(o, s, fs_mpi_sim_dt_last(w));
        const fs_counters *k = fs_sim_counters(s);
        if (!quiet && rank == 0 && (cm_wall_s() >= next_report || k->switches != sw0)) {
            fprintf(stderr, "  step %6ld  t = %12.6g s  dt = %10.4g s  newton %6ld  cuts %4ld  switches %+ld\n",
                    k->steps, fs_sim_time(s), fs_sim_dt(s), k->newton, k->cuts, k->switches - sw0);
            next_report = cm_wall_s() + 1.0;
        }
        /* output times, as main.c's (every rank sees the same time) */
        for (int i = 0; i < m->n_out && !rc; i++)
            if (fabs(m->out_times[i] - fs_sim_time(s)) <= 1e-9 * m->out_times[i] && fs_sim_time(s) < m->t_end_s * (1 - 1e-12))
                rc = fs_mpi_output_fields(o, s);
        if (!rc && m->out_every > 0 && k->steps % m->out_every == 0 && fs_sim_time(s) < m->t_end_s * (1 - 1e-12))
            rc = fs_mpi_output_fields(o, s);
    }
    fs_mpi_note(&p, "run");
    int rc_run = rc;
    char msg[2048];
    snprintf(msg, sizeof msg, "%s", rc_run ? cm_error_msg() : "");
    double t2 = cm_wall_s();
    rc = fs_mpi_output_fields(o, s);   /* the last accepted state, also after a failure */
    if (rc && !rc_run) { rc_run = rc; snprintf(msg, sizeof msg, "%s", cm_error_msg()); }
    int rc_fin = fs_mpi_output_finish(o, s, rc_run, msg, cm_wall_s() - t0);
    fs_mpi_note(&p, "written");
    double t3 = cm_wall_s();
    const fs_mpi_stats *st = fs_mpi_sim_stats(w);
    double mine[PR_N] = {fs_mpi_peak_rss_mb(), fs_mpi_cpu_s(), st->jac_cpu_s, st->resid_cpu_s, st->update_cpu_s,
                         st->assemble_cpu_s, st->setup_cpu_s, st->ksp_cpu_s, st->exchange_cpu_s, p.c1 - p.c0,
                         p.n_ghost};
    double *all = rank == 0 ? malloc(sizeof(double) * PR_N * (size_t)p.size) : NULL;
    (void)MPI_Gather(mine, PR_N, MPI_DOUBLE, all, PR_N, MPI_DOUBLE, 0, comm);
    const fs_counters *k = fs_sim_counters(s);
    int jrc = CM_OK;
    if (rank == 0) {
        char pj[4200];
        cm_path_join(pj, sizeof pj, out, "mpi.json");
        jrc = all ? write_mpi_json(pj, &p, m, k, st, t1 - t0, t2 - t1, fs_mpi_output_io_s(o), t3 - t0, all)
                  : cm_error_set_at(__FILE__, __LINE__, CM_ERR_NOMEM, "out of memory");
        if (!quiet || rc_run) {
            fprintf(stderr, "flowsim (MPI, %d ranks): %s at t = %.6g s: %ld steps, %ld Newton iterations, %ld cuts, "
                    "%ld GMRES iterations (%s/%s), wall %.3f s, balance (worst step)", p.size,
                    rc_run ? "FAILED" : "done", fs_sim_time(s), k->steps, k->newton, k->cuts, st->ksp_its, st->ksp_type,
                    st->pc_type, t3 - t0);
            for (int q = 0; q < m->neq; q++) fprintf(stderr, " %s %.2e", fs_equation_name(m, q), k->balance_step_worst[q]);
            fprintf(stderr, "\n");
        }
        if (!quiet && fs_production_reported(m) && fs_mpi_output_production(o))
            fs_production_print(fs_mpi_output_production(o), stderr);
    }
    free(all);
    jrc = cm_mpi_agree(comm, jrc);
    fs_mpi_output_free(o);
    fs_mpi_sim_free(w);
    fs_mpi_part_free(&p);
    fs_sim_free(s);
    fs_model_free(m);
    cm_scene_free(sc);
    if (rc_run) {
        if (rank == 0) fprintf(stderr, "flowsim: %s\n", msg);
        return cm_exit_code(rc_run);
    }
    if (rc_fin) return fail(rank, rc_fin, "writing results");
    if (jrc) return fail(rank, jrc, "writing mpi.json");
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
        printf("%s (MPI flavour, PETSc %d.%d.%d)\n", cm_version_string("flowsim", v, sizeof v), PETSC_VERSION_MAJOR,
               PETSC_VERSION_MINOR, PETSC_VERSION_SUBMINOR);
        return 0;
    }
    int is_serve = !strcmp(argv[1], "serve");
    if (strcmp(argv[1], "run") != 0 && !is_serve) {
        fprintf(stderr, "flowsim (MPI flavour): unknown command '%s': only `run` and `serve` run under MPI; "
                "check and step are bin/flowsim's\n%s", argv[1], USAGE);
        return 2;
    }
    const char *cmd = is_serve ? "flowsim serve" : "flowsim run";
    const char *scene = NULL, *out = NULL;
    double rtol = 0.0;
    int quiet = 0;
    for (int i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) { fputs(USAGE, stdout); return 0; }
        if (!strcmp(argv[i], "--out") && i + 1 < argc && !is_serve) out = argv[++i];
        else if (!strcmp(argv[i], "--quiet")) quiet = 1;
        else if (!strcmp(argv[i], "--restart")) {
            fprintf(stderr, "flowsim run: --restart is not supported by the MPI flavour yet (bin/flowsim runs it)\n");
            return 2;
        } else if (!strcmp(argv[i], "--rtol") && i + 1 < argc) {
            char *end;
            rtol = strtod(argv[++i], &end);
            if (*end || !(rtol > 0 && rtol < 1)) {
                fprintf(stderr, "%s: --rtol '%s': expected a number in (0, 1)\n", cmd, argv[i]);
                return 2;
            }
        } else if (petsc_option(argv[i])) break;    /* PETSc's options from here */
        else if (argv[i][0] == '-' || scene) {
            fprintf(stderr, "%s: unexpected argument '%s'\n%s", cmd, argv[i], USAGE);
            return 2;
        } else scene = argv[i];
    }
    if (is_serve && !scene) { fprintf(stderr, "flowsim serve: need SCENE\n%s", USAGE); return 2; }
    if (!is_serve && (!scene || !out)) { fprintf(stderr, "flowsim run: need SCENE and --out DIR\n%s", USAGE); return 2; }
    if (PetscInitialize(&argc, &argv, NULL, NULL)) { fprintf(stderr, "%s: PETSc failed to start\n", cmd); return 1; }
    int ec = is_serve ? cmd_serve(scene, rtol) : cmd_run(scene, out, rtol, quiet);
    PetscFinalize();
    return ec;
}
