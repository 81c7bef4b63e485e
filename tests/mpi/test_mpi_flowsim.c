/* test_mpi_flowsim.c - the MPI flavour of flowsim (bin-mpi/flowsim, `make test-mpi`; not in
 * `make test`) against the serial flowsim: hydrate depressurization (AqH at 10 MPa, 12 degC,
 * S_H = 0.5, one face held at 4 MPa in the aqueous state: dissociation, gas, phase switches)
 * on a 3-D box, a 2-D hydrostatic section and a 1-D line (its steps cut, two output times),
 * run serially with the direct solver and on 1 and 2 ranks (the line also on 3: a middle
 * rank with ghosts each way); the pressures, temperatures and saturations of every output
 * agree with the serial run's to the Newton corrections' solve tolerance, the discrete
 * balances meet the scene's tolerance, the parallel results file and summary pass the
 * serial `exchange check`; bad command lines, missing and unsupported scenes are refused
 * with exit 2, an output folder that cannot be made fails with exit 1, all ranks stopping
 * together. Skipped (a line says so) when mpiexec or bin-mpi/flowsim ($HBSIM_BIN_MPI) is
 * missing. */
#include "tests/testlib.h"
#include "exchange/series.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char *mpi_bin(void)
{
    const char *b = getenv("HBSIM_BIN_MPI");
    return b && *b ? b : "bin-mpi";
}

/* The mpiexec line prefix ("" when MPI cannot run here: the test is then skipped). */
static const char *mpiexec(void)
{
    static char cmd[256];
    char path[512], out[512];
    snprintf(path, sizeof path, "%s/flowsim", mpi_bin());
    if (access(path, X_OK) != 0) { t_info("skipped: no %s (make mpi)", path); return ""; }
    if (t_run(out, sizeof out, "command -v mpiexec") != 0) { t_info("skipped: no mpiexec on PATH"); return ""; }
    int ompi = t_run(out, sizeof out, "mpiexec --version") == 0 &&
               (t_contains(out, "Open MPI") || t_contains(out, "OpenRTE") || t_contains(out, "open-mpi"));
    snprintf(cmd, sizeof cmd, "mpiexec %s", ompi ? "--allow-run-as-root --oversubscribe" : "");
    return cmd;
}

enum { NF = 5 };
static const char *const FIELDS[NF] = {"pressure_gas", "temperature", "sat_aqueous", "sat_gas", "sat_hydrate"};

/* The fields of every output step of a results file (steps x NF x n_cells) and the steps'
 * times. */
static double *read_steps(const char *path, int64_t *nc, int *ns, double **times)
{
    ex_series_reader *r = NULL;
    CHECK_MSG(ex_series_reader_open(path, &r) == CM_OK, "%s", cm_error_msg());
    *nc = ex_series_reader_header(r)->n_cells;
    *ns = ex_series_reader_nsteps(r);
    CHECK(*ns >= 2);
    double *v = malloc(sizeof(double) * NF * (size_t)*nc * (size_t)*ns);
    *times = malloc(sizeof(double) * (size_t)*ns);
    CHECK(v && *times);
    for (int i = 0; i < *ns; i++) {
        CHECK(ex_series_reader_step(r, i, NULL, &(*times)[i], NULL) == CM_OK);
        for (int f = 0; f < NF; f++)
            CHECK_MSG(ex_series_reader_get(r, i, FIELDS[f], v + ((size_t)i * NF + f) * *nc, *nc) == CM_OK, "%s",
                      cm_error_msg());
    }
    ex_series_reader_close(r);
    return v;
}

static const char *DEPRESS =
    "[physics]\nheat = true\nhydrate = equilibrium\n"
    "[material SAND]\nporosity = 0.3\npermeability_m2 = 1e-13\npore_compressibility_1_pa = 1e-9\n"
    "relperm = power\nrelperm_n = 3\nsaturation_basis = fluid\n"
    "[initial]\nstate = AqH\npressure_pa = 10e6\ntemperature_degC = 12\nsat_hydrate = 0.5\n%s"
    "[boundary WELL]\nface = xmin\nstate = Aqu\npressure_pa = 4e6\ntemperature_degC = 12\n"
    "[solver]\nlinear = klu\n";

/* Run the scene serially (KLU) and on 1 .. max_ranks ranks (GMRES to 1e-12); compare the
 * fields of every output against each field's scale (pressure, temperature: their largest value;
 * saturations: 1). Why 1e-7: Newton's tolerance alone (|R| <= tol_rel V M, tol_rel 1e-5)
 * admits converged states ~7e-4 apart in pressure (1e-5 / c_t, c_t ~ 1.5e-9 1/Pa of pores
 * and water), but both programs evaluate the same residual and Jacobian (the serial
 * functions, fs_sim_parts.h, in the same order) and solve each correction to round-off
 * (KLU) or 1e-12 (GMRES), so they take the same iterates up to those solves' errors:
 * measured 1e-9 here. A flux term missed at a rank boundary or a ghost cell out of date
 * moves these fields by 1e-4 or more. */
static void run_compare(const char *mpx, const char *name, const char *scene, int max_ranks, int want_cuts)
{
    const char *d = t_tmpdir();
    char path[1024], out[8192], res[1200], sum[1200];
    snprintf(path, sizeof path, "%s/%s.ini", d, name);
    t_write_text(path, scene);
    int ec = t_run(out, sizeof out, "%s/flowsim run %s --out %s/%s-serial --quiet", t_bin(), path, d, name);
    CHECK_MSG(ec == 0, "serial flowsim exit %d:\n%s", ec, out);
    snprintf(res, sizeof res, "%s/%s-serial/results.h5", d, name);
    int64_t nc;
    int ns;
    double *ts;
    double *vs = read_steps(res, &nc, &ns, &ts);
    double scale[NF] = {0, 0, 1, 1, 1};
    for (size_t i = 0; i < (size_t)ns; i++)
        for (int f = 0; f < 2; f++)
            for (int64_t c = 0; c < nc; c++) scale[f] = fmax(scale[f], fabs(vs[(i * NF + f) * nc + c]));
    /* the run must have done something: gas appeared where hydrate dissociated */
    double sg_max = 0;
    for (int64_t c = 0; c < nc; c++) sg_max = fmax(sg_max, vs[((size_t)(ns - 1) * NF + 3) * nc + c]);
    CHECK_MSG(sg_max > 1e-3, "%s: no gas after depressurization (max S_G %g)", name, sg_max);
    snprintf(sum, sizeof sum, "%s/%s-serial/summary.json", d, name);
    /* a scene meant to cut its steps does (the parallel restore is then exercised) */
    if (want_cuts) CHECK_MSG(t_json_num(sum, "counts.dt_cuts") > 0, "%s: the serial run made no cut", name);
    double bal_ser[3];
    const char *eqs[3] = {"water", "methane", "energy"};
    for (int k = 0; k < 3; k++) {
        char key[64];
        snprintf(key, sizeof key, "balance_rel.%s", eqs[k]);
        bal_ser[k] = t_json_num(sum, key);
    }
    /* the parallel solves to 1e-11: 6 orders below Newton's tol_rel, so the runs differ from
     * the serial direct solves by round-off only; at 1e-12 GMRES broke down (PETSc's
     * DIVERGED_BREAKDOWN after 270 iterations, line1d at t = 43200 s on 2 ranks), and the
     * extra cut took that run down another step sequence */
    for (int ranks = 1; ranks <= max_ranks; ranks++) {
        ec = t_run(out, sizeof out, "%s -n %d %s/flowsim run %s --out %s/%s-np%d --rtol 1e-11 --quiet", mpx, ranks,
                   mpi_bin(), path, d, name, ranks);
        CHECK_MSG(ec == 0, "%s, %d ranks: exit %d:\n%s", name, ranks, ec, out);
        snprintf(res, sizeof res, "%s/%s-np%d/results.h5", d, name, ranks);
        int64_t nc2;
        int ns2;
        double *tm;
        double *vm = read_steps(res, &nc2, &ns2, &tm);
        CHECK_INT(nc2, nc);
        CHECK_INT(ns2, ns);   /* the output times: t = 0, [output] times, the end */
        double worst = 0;
        int wf = 0;
        for (size_t i = 0; i < (size_t)ns; i++) {
            CHECK_REL(tm[i], ts[i], 1e-12);
            for (int f = 0; f < NF; f++)
                for (int64_t c = 0; c < nc; c++) {
                    size_t at = (i * NF + f) * nc + c;
                    double e = fabs(vm[at] - vs[at]) / scale[f];
                    if (e > worst) { worst = e; wf = f; }
                }
        }
        snprintf(sum, sizeof sum, "%s/%s-np%d/summary.json", d, name, ranks);
        CHECK_HAS(t_json_str(sum, "status"), "ok");
        double bal[3];
        for (int k = 0; k < 3; k++) {
            char key[64];
            snprintf(key, sizeof key, "balance_rel.%s", eqs[k]);
            bal[k] = t_json_num(sum, key);
        }
        t_info("%s (%lld cells, %d outputs, %g cuts), %d rank%s: largest difference from the serial run %.2g of the "
               "scale (%s); worst step balance water %.2g methane %.2g energy %.2g (serial %.2g %.2g %.2g)", name,
               (long long)nc, ns, t_json_num(sum, "counts.dt_cuts"), ranks, ranks > 1 ? "s" : "", worst, FIELDS[wf],
               bal[0], bal[1], bal[2], bal_ser[0], bal_ser[1], bal_ser[2]);
        CHECK(worst <= 1e-7);
        /* the step balances: what Newton's balance test enforces (balance_tol_rel 1e-9 of
         * the inventory), as the serial run's */
        for (int k = 0; k < 3; k++) CHECK_MSG(bal[k] <= 1e-9, "%s balance %g", eqs[k], bal[k]);
        /* the serial tool reads the parallel results file and the summary unchanged */
        ec = t_run(out, sizeof out, "%s/exchange check %s/%s-np%d", t_bin(), d, name, ranks);
        CHECK_MSG(ec == 0, "exchange check %s: exit %d\n%s", res, ec, out);
        CHECK_HAS(out, "flowsim run summary, ok");
        free(vm);
        free(tm);
    }
    free(vs);
    free(ts);
}

TEST(mpi_flowsim_depressurization_3d_2d_1d_match_serial)
{
    const char *mpx = mpiexec();
    if (!*mpx) return;
    char scene[4096];
    /* 3-D box, 6 x 5 x 8 = 240 cells: 2 ranks own 4 z layers each */
    snprintf(scene, sizeof scene,
             "[run]\nname = mpi-box\nt_end_s = 1800\ndt_init_s = 300\ndt_max_s = 600\n"
             "[mesh]\nnx = 6\nny = 5\nnz = 8\nlength_x_m = 20\nlength_y_m = 20\nlength_z_m = 20\n"
             "[monitor M]\ncell_xyz_m = 5 10 10\n");
    size_t n = strlen(scene);
    snprintf(scene + n, sizeof scene - n, DEPRESS, "");
    run_compare(mpx, "box3d", scene, 2, 0);
    /* 2-D x-z section under gravity, hydrostatic start, 16 x 12 = 192 cells */
    snprintf(scene, sizeof scene,
             "[run]\nname = mpi-xz\nt_end_s = 3600\ndt_init_s = 300\ndt_max_s = 900\n"
             "[mesh]\nnx = 16\nny = 1\nnz = 12\nlength_x_m = 32\nlength_y_m = 1\nlength_z_m = 24\n");
    n = strlen(scene);
    snprintf(scene + n, sizeof scene - n, DEPRESS, "hydrostatic = true\n");
    run_compare(mpx, "xz2d", scene, 2, 0);
    /* 1-D line of 60 cells along x: the partition splits x (3 ranks: a middle one); a first
     * step too long for Newton (newton_max 6), so steps are cut and the ranks restore their
     * cells together, and two output times in between */
    snprintf(scene, sizeof scene,
             "[run]\nname = mpi-line\nt_end_s = 86400\ndt_init_s = 20000\ndt_max_s = 40000\n"
             "[mesh]\nnx = 60\nny = 1\nnz = 1\nlength_x_m = 30\nlength_y_m = 1\nlength_z_m = 1\n"
             "[output]\ntimes_s = 3600 43200\n");
    n = strlen(scene);
    snprintf(scene + n, sizeof scene - n, DEPRESS, "");
    n = strlen(scene);
    snprintf(scene + n, sizeof scene - n, "newton_max = 6\n");
    run_compare(mpx, "line1d", scene, 3, 1);
}

TEST(mpi_flowsim_refuses_bad_input_with_exit_2)
{
    const char *mpx = mpiexec();
    if (!*mpx) return;
    const char *d = t_tmpdir();
    char path[1024], out[8192];
    int ec = t_run(out, sizeof out, "%s/flowsim step x.ini --to 1 --save s.h5", mpi_bin());
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "only `run` and `serve` run under MPI");
    ec = t_run(out, sizeof out, "%s/flowsim run x.ini", mpi_bin());
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "need SCENE and --out DIR");
    ec = t_run(out, sizeof out, "%s/flowsim run x.ini --out %s/x --restart r.h5", mpi_bin(), d);
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "--restart is not supported");
    ec = t_run(out, sizeof out, "%s/flowsim run x.ini --out %s/x --rtol 2", mpi_bin(), d);
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "--rtol '2'");
    const char *base = "[run]\nt_end_s = 100\n[mesh]\nnx = %d\nny = 1\nnz = 1\n[physics]\nheat = false\nhydrate = none\n"
                       "[material S]\nporosity = 0.3\npermeability_m2 = 1e-13\n[initial]\nstate = Aqu\n"
                       "pressure_pa = 1e7\ntemperature_degC = 10\n%s";
    char scene[2048];
    ec = t_run(out, sizeof out, "%s/flowsim serve", mpi_bin());
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "flowsim serve: need SCENE");
    /* more ranks than cells */
    snprintf(path, sizeof path, "%s/one.ini", d);
    snprintf(scene, sizeof scene, base, 1, "");
    t_write_text(path, scene);
    ec = t_run(out, sizeof out, "%s -n 2 %s/flowsim run %s --out %s/o", mpx, mpi_bin(), path, d);
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "1 cells for 2 ranks");
    /* a preconditioner that cannot take the block matrix, refused before it is set up */
    snprintf(path, sizeof path, "%s/gamg.ini", d);
    snprintf(scene, sizeof scene, base, 4, "");
    t_write_text(path, scene);
    ec = t_run(out, sizeof out, "%s -n 2 %s/flowsim run %s --out %s/g -pc_type gamg", mpx, mpi_bin(), path, d);
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "-pc_type gamg: not for flowsim's block (BAIJ) matrix");
    /* a missing scene: every rank stops with the same status, none waits for the others */
    ec = t_run(out, sizeof out, "%s -n 2 %s/flowsim run %s/none.ini --out %s/n", mpx, mpi_bin(), d, d);
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "none.ini");
    /* an output folder that cannot be made (rank 0 makes it): exit 1, an I/O failure */
    snprintf(path, sizeof path, "%s/afile", d);
    t_write_text(path, "x");
    char okscene[1024];
    snprintf(okscene, sizeof okscene, "%s/ok.ini", d);
    snprintf(scene, sizeof scene, base, 4, "");
    t_write_text(okscene, scene);
    ec = t_run(out, sizeof out, "%s -n 2 %s/flowsim run %s --out %s/afile/sub", mpx, mpi_bin(), okscene, d);
    CHECK_INT(ec, 1);
    CHECK_HAS(out, "afile/sub");
    /* a bad key: the serial validation, the file and key named */
    snprintf(path, sizeof path, "%s/badkey.ini", d);
    snprintf(scene, sizeof scene, base, 4, "[solver]\nnewton_maxx = 3\n");
    t_write_text(path, scene);
    ec = t_run(out, sizeof out, "%s -n 2 %s/flowsim run %s --out %s/b", mpx, mpi_bin(), path, d);
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "newton_maxx");
}
