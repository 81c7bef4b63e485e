/* test_mpi_mechsim.c - the MPI flavour of mechsim (bin-mpi/mechsim, `make test-mpi`; not in
 * `make test`) against the serial mechsim and exact solutions: 1, 2 and 3 ranks (3: a
 * middle rank with a halo each way) give the serial displacements and stresses to the
 * Krylov tolerance on a graded 3-D oedometer (and its settlement p H / (K + 4G/3)), a
 * plane-strain one, a non-associated Mohr-Coulomb biaxial test (GMRES; the exact peak
 * strength and dilatant lateral strain) and yielding around a stiff inclusion; the
 * parallel results file passes the serial `exchange check` and `exchange xdmf`; a bad
 * command line and a platen scene are refused with exit 2; a coupled run whose mechanics
 * worker is `mpiexec -n 2 bin-mpi/mechsim serve` ([coupling] ranks_mech = 2) gives the
 * serial coupled run's settlement and pressures within the coupling tolerances, and
 * ranks_mech without the MPI program is refused with exit 2; `mpiexec -n 2 mechsim serve`
 * answers a request stream (bad lines, a failing batch, good batches after it) as the
 * serial `mechsim serve` does and its exported, saved and results files equal the serial
 * ones to the Krylov tolerance. Skipped (a line says so) when
 * mpiexec or bin-mpi/mechsim ($HBSIM_BIN_MPI) is missing. */
#include "tests/testlib.h"
#include "exchange/series.h"
#include "exchange/writer.h"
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
    char path[512];
    snprintf(path, sizeof path, "%s/mechsim", mpi_bin());
    if (access(path, X_OK) != 0) { t_info("skipped: no %s (make mpi)", path); return ""; }
    char out[512];
    if (t_run(out, sizeof out, "command -v mpiexec") != 0) { t_info("skipped: no mpiexec on PATH"); return ""; }
    int ompi = t_run(out, sizeof out, "mpiexec --version") == 0 && (t_contains(out, "Open MPI") || t_contains(out, "OpenRTE") || t_contains(out, "open-mpi"));
    /* OpenMPI refuses root without --allow-run-as-root and more ranks than cores without
     * --oversubscribe (this machine: 2 cores shared) */
    snprintf(cmd, sizeof cmd, "mpiexec %s", ompi ? "--allow-run-as-root --oversubscribe" : "");
    return cmd;
}

/* Displacement (n_nodes x 3) and effective stress (n_cells x 6) of a results file. */
static void read_results(const char *path, double **u, double **s, int64_t *nn, int64_t *nz)
{
    ex_series_reader *r = NULL;
    CHECK_MSG(ex_series_reader_open(path, &r) == CM_OK, "%s", cm_error_msg());
    const ex_header *h = ex_series_reader_header(r);
    *nn = h->n_nodes;
    *nz = h->n_cells;
    *u = malloc(sizeof(double) * 3 * (size_t)*nn);
    *s = malloc(sizeof(double) * 6 * (size_t)*nz);
    CHECK(*u && *s);
    CHECK_MSG(ex_series_reader_get(r, 0, "displacement", *u, *nn) == CM_OK, "%s", cm_error_msg());
    CHECK_MSG(ex_series_reader_get(r, 0, "stress_effective", *s, *nz) == CM_OK, "%s", cm_error_msg());
    ex_series_reader_close(r);
}

static double max_abs(const double *v, size_t n)
{
    double m = 0.0;
    for (size_t i = 0; i < n; i++) m = fmax(m, fabs(v[i]));
    return m;
}

static double max_diff(const double *a, const double *b, size_t n)
{
    double m = 0.0;
    for (size_t i = 0; i < n; i++) m = fmax(m, fabs(a[i] - b[i]));
    return m;
}

/* Run scene serially and on 1, 2 and 3 ranks (3: a middle rank with a halo each way);
 * compare every displacement and effective stress
 * with the serial run's, relative to their largest magnitude, against tol. u_ser and s_ser
 * (may be NULL) get the serial fields, u_2 the 2-rank displacements. */
static void run_three(const char *mpx, const char *name, const char *scene, double rtol, double tol, double **u_ser,
                      double **u_2, int64_t *nn_out)
{
    const char *d = t_tmpdir();
    char path[1024], out[8192];
    snprintf(path, sizeof path, "%s/%s.ini", d, name);
    t_write_text(path, scene);
    int ec = t_run(out, sizeof out, "%s/mechsim run %s --out %s/%s-serial", t_bin(), path, d, name);
    CHECK_MSG(ec == 0, "serial mechsim exit %d:\n%s", ec, out);
    double *us, *ss;
    int64_t nn, nz;
    char res[1200];
    snprintf(res, sizeof res, "%s/%s-serial/results.h5", d, name);
    read_results(res, &us, &ss, &nn, &nz);
    for (int ranks = 1; ranks <= 3; ranks++) {
        ec = t_run(out, sizeof out, "%s -n %d %s/mechsim run %s --out %s/%s-np%d --rtol %g", mpx, ranks, mpi_bin(), path,
                   d, name, ranks, rtol);
        CHECK_MSG(ec == 0, "%d ranks: exit %d:\n%s", ranks, ec, out);
        double *um, *sm;
        int64_t nn2, nz2;
        snprintf(res, sizeof res, "%s/%s-np%d/results.h5", d, name, ranks);
        read_results(res, &um, &sm, &nn2, &nz2);
        CHECK_INT(nn2, nn);
        CHECK_INT(nz2, nz);
        double eu = max_diff(um, us, 3 * (size_t)nn) / max_abs(us, 3 * (size_t)nn);
        double es = max_diff(sm, ss, 6 * (size_t)nz) / max_abs(ss, 6 * (size_t)nz);
        t_info("%s, %d rank%s: displacement rel diff %.2g, effective stress rel diff %.2g (tolerance %.0e)", name,
               ranks, ranks > 1 ? "s" : "", eu, es, tol);
        CHECK(eu <= tol);
        CHECK(es <= tol);
        /* the serial tools read the parallel file unchanged */
        ec = t_run(out, sizeof out, "%s/exchange check %s", t_bin(), res);
        CHECK_MSG(ec == 0, "exchange check %s: exit %d\n%s", res, ec, out);
        ec = t_run(out, sizeof out, "%s/exchange xdmf %s", t_bin(), res);
        CHECK_MSG(ec == 0, "exchange xdmf %s: exit %d\n%s", res, ec, out);
        if (ranks == 2 && u_2) *u_2 = um; else free(um);
        free(sm);
    }
    if (u_ser) *u_ser = us; else free(us);
    free(ss);
    if (nn_out) *nn_out = nn;
}

static const char *OED_BC =
    "[mech_material SAND]\nmodel = elastic\nbulk_modulus_pa = 375e6\nshear_modulus_pa = 343e6\n"
    "[mech_boundary LEFT]\nface = xmin\ntype = roller\n[mech_boundary RIGHT]\nface = xmax\ntype = roller\n"
    "[mech_boundary BASE]\nface = zmin\ntype = roller\n"
    "[mech_boundary TOP]\nface = zmax\ntype = traction\npressure_pa = 1e6\n";

TEST(mpi_oedometer_3d_and_plane_match_serial_and_closed_form)
{
    const char *mpx = mpiexec();
    if (!*mpx) return;
    /* The runs solve to ||r|| <= 1e-12 ||b|| (--rtol); the relative error of the
     * displacement is at most cond(K) times that, and the condition number of these small
     * graded meshes is below 1e4: 1e-8 bounds the difference from the serial direct solve
     * (UMFPACK, round-off) with room to spare */
    double M = 375e6 + 4.0 / 3.0 * 343e6, H = 20.0, exact = -1e6 * H / M;
    char scene[4096];
    snprintf(scene, sizeof scene,
             "[mesh]\nnx = 4\nny = 3\nnz = 9\nlength_x_m = 4\nlength_y_m = 3\nlength_z_m = 20\ngrowth_z = 1.2\n%s"
             "[mech_boundary FRONT]\nface = ymin\ntype = roller\n[mech_boundary BACK]\nface = ymax\ntype = roller\n",
             OED_BC);
    double *us = NULL, *u2 = NULL;
    int64_t nn = 0;
    run_three(mpx, "oed3d", scene, 1e-12, 1e-8, &us, &u2, &nn);
    /* every top node (k = nz, the last (nx+1)(ny+1) nodes) settles p H / M */
    int top = 5 * 4;
    double e_ser = 0.0, e_mpi = 0.0;
    for (int64_t n = nn - top; n < nn; n++) {
        e_ser = fmax(e_ser, fabs(us[3 * n + 2] / exact - 1));
        e_mpi = fmax(e_mpi, fabs(u2[3 * n + 2] / exact - 1));
    }
    t_info("3-D settlement exact %.9g m: serial rel err %.2g, 2 ranks %.2g", exact, e_ser, e_mpi);
    CHECK(e_ser <= 1e-10);
    CHECK(e_mpi <= 1e-8);
    free(us); free(u2);
    /* plane strain (quads; the 2-D near-null space: two translations and the rotation) */
    snprintf(scene, sizeof scene, "[mesh]\nnx = 3\nnz = 12\ndx_m = 1\nlength_z_m = 20\ngrowth_z = 0.9\n%s", OED_BC);
    run_three(mpx, "oed2d", scene, 1e-12, 1e-8, &us, &u2, &nn);
    e_mpi = 0.0;
    for (int64_t n = nn - 4; n < nn; n++) e_mpi = fmax(e_mpi, fabs(u2[3 * n + 2] / exact - 1));
    t_info("plane settlement, 2 ranks: rel err %.2g", e_mpi);
    CHECK(e_mpi <= 1e-8);
    free(us); free(u2);
}

TEST(mpi_mohr_coulomb_biaxial_matches_serial_and_peak_strength)
{
    const char *mpx = mpiexec();
    if (!*mpx) return;
    /* tests/mechsim/test_ms_plastic.c's biaxial test with non-associated flow (psi = 15 deg:
     * a non-symmetric tangent, GMRES), on 4 zone layers so each of 2 ranks has two: the
     * lateral displacement of the top corner is exact (elastic part + N_psi x the plastic
     * axial shortening). Each run stops at a ratio below 1e-10 with linear solves to 1e-10:
     * the runs differ by less than 1e-7 of the displacement. */
    const char *scene =
        "[mesh]\nnx = 2\nny = 2\nnz = 4\ndx_m = 0.05\ndy_m = 0.05\ndz_m = 0.05\n"
        "[mechanics]\nsubsteps = 4\nratio_target = 1e-10\n"
        "[mech_material SAND]\nmodel = mohr-coulomb\nbulk_modulus_pa = 375e6\nshear_modulus_pa = 343e6\n"
        "cohesion_pa = 1e6\nfriction_deg = 30\ndilation_deg = 15\n"
        "[mech_initial]\nstress = uniform\nstress_xx_pa = -2e6\nstress_yy_pa = -2e6\nstress_zz_pa = -2e6\n"
        "[mech_boundary X0]\nface = xmin\ntype = roller\n[mech_boundary Y0]\nface = ymin\ntype = roller\n"
        "[mech_boundary Z0]\nface = zmin\ntype = roller\n"
        "[mech_boundary X1]\nface = xmax\ntype = traction\npressure_pa = 2e6\n"
        "[mech_boundary Y1]\nface = ymax\ntype = roller\n"
        "[mech_boundary Z1]\nface = zmax\ntype = roller\ndisplacement_m = -0.008\n";
    double *us = NULL, *u2 = NULL;
    int64_t nn = 0;
    run_three(mpx, "biaxial", scene, 1e-10, 1e-7, &us, &u2, &nn);
    double K = 375e6, G = 343e6, E = 9 * K * G / (3 * K + G), nu = (3 * K - 2 * G) / (2 * (3 * K + G));
    double sp = 0.5, q = (2 * 1e6 * sqrt(0.75) + 2 * 2e6 * sp) / (1 - sp);
    double spsi = sin(15.0 * 3.14159265358979323846 / 180), Npsi = (1 + spsi) / (1 - spsi);
    double lam = 0.04 - q * (1 - nu * nu) / E, exx = nu * (1 + nu) * q / E + Npsi * lam;
    int64_t corner = nn - 1;   /* (i, j, k) = (nx, ny, nz): the last node */
    t_info("u_x corner exact %.6g m: serial rel err %.2g, 2 ranks %.2g", exx * 0.1, fabs(us[3 * corner] / (exx * 0.1) - 1),
           fabs(u2[3 * corner] / (exx * 0.1) - 1));
    CHECK_REL(us[3 * corner], exx * 0.1, 1e-9);
    CHECK_REL(u2[3 * corner], exx * 0.1, 1e-7);
    free(us); free(u2);
}

TEST(mpi_refuses_bad_input_with_exit_2)
{
    const char *mpx = mpiexec();
    if (!*mpx) return;
    const char *d = t_tmpdir();
    char path[1024], out[8192];
    int ec = t_run(out, sizeof out, "%s/mechsim check x.ini", mpi_bin());
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "run, serve and batch run under MPI");
    ec = t_run(out, sizeof out, "%s -n 1 %s/mechsim serve extra < /dev/null", mpx, mpi_bin());
    CHECK_INT(ec, 2);
    snprintf(path, sizeof path, "%s/platen.ini", d);
    t_write_text(path, "[mesh]\nnx = 2\nnz = 4\n[mech_material S]\nmodel = elastic\nbulk_modulus_pa = 1e9\n"
                       "shear_modulus_pa = 1e9\n[mech_boundary B]\nface = zmin\ntype = roller\n"
                       "[mech_boundary T]\nface = zmax\ntype = platen\npressure_pa = 1e6\n");
    ec = t_run(out, sizeof out, "%s -n 2 %s/mechsim run %s --out %s/p", mpx, mpi_bin(), path, d);
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "[mech_boundary T]: type = platen is not supported");
    /* more ranks than zone layers */
    snprintf(path, sizeof path, "%s/thin.ini", d);
    t_write_text(path, "[mesh]\nnx = 2\nnz = 1\n[mech_material S]\nmodel = elastic\nbulk_modulus_pa = 1e9\n"
                       "shear_modulus_pa = 1e9\n[mech_boundary B]\nface = zmin\ntype = fixed\n");
    ec = t_run(out, sizeof out, "%s -n 2 %s/mechsim run %s --out %s/t", mpx, mpi_bin(), path, d);
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "fewer zone layers than the 2 ranks");
    /* `--summary -` of `mechsim batch` (no reply channel) is refused, not written to a
     * file named "-" (the serve loops send it on the channel: mpi_serve_summaries_on_the_channel;
     * a bare "-" is a value, not a PETSc option, so the batch sees it and says why) */
    char bin[4096];
    CHECK_MSG(realpath(mpi_bin(), bin) != NULL, "%s not found", mpi_bin());
    ec = t_run(out, sizeof out, "cd %s && %s -n 1 %s/mechsim batch none.ini --summary -", d, mpx, bin);
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "--summary -: only in mechsim serve");
    snprintf(path, sizeof path, "%s/-", d);
    CHECK_MSG(access(path, F_OK) != 0, "a file named '-' was written in %s", d);
}

/* `--summary -` on the MPI serve loops (exchange/cmdline.h: `summary LEN` and the text
 * before the reply, rank 0's; flowsim/mpi_serve.c, mechsim/mpi_serve.c), so the coupler
 * takes the MPI workers' summaries on the channel as the serial ones'. Oracle: the same
 * call with `--summary PATH` (the file the serial schema writes): the text on the channel
 * must parse with the same steps, Newton iterations and end time (10 s, the call's --to:
 * exact), and a failed batch's summary must come first on the channel, status "failed". */
TEST(mpi_serve_summaries_on_the_channel)
{
    const char *mpx = mpiexec();
    if (!*mpx) return;
    const char *d = t_tmpdir();
    char out[8192], bin[4096], scene[4096], path[1200], file[1200];
    CHECK_MSG(realpath(mpi_bin(), bin) != NULL, "%s not found", mpi_bin());
    CHECK_MSG(realpath("cases/cp-terzaghi.ini", scene) != NULL, "cases/cp-terzaghi.ini not found from the test's folder");
    /* two calls from the initial state: the first to the channel, the second to a file */
    int ec = t_run(out, sizeof out, "cd %s && printf -- '--to 10 --save s1.h5 --summary -\\n--to 10 --save s2.h5 "
                   "--summary f.json\\n' | %s -n 2 %s/flowsim serve %s > chan.txt && "
                   "{ read l; head -c \"${l#summary }\" > c.json; read r; echo \"$l | $r\"; } < chan.txt",
                   d, mpx, bin, scene);
    CHECK_MSG(ec == 0, "flowsim serve on 2 ranks: exit %d\n%s", ec, out);
    CHECK_HAS(out, "summary ");
    CHECK_HAS(out, "| ok");
    snprintf(path, sizeof path, "%s/c.json", d);
    snprintf(file, sizeof file, "%s/f.json", d);
    CHECK_ABS(t_json_num(path, "time_s"), 10.0, 1e-9);
    CHECK_ABS(t_json_num(path, "steps"), t_json_num(file, "steps"), 0.5);
    CHECK_ABS(t_json_num(path, "newton_iterations"), t_json_num(file, "newton_iterations"), 0.5);
    CHECK_MSG(t_json_num(path, "steps") >= 1, "no step in the channel's summary");
    t_info("flowsim serve, 2 ranks: channel summary %g steps, %g Newton; file %g, %g", t_json_num(path, "steps"),
           t_json_num(path, "newton_iterations"), t_json_num(file, "steps"), t_json_num(file, "newton_iterations"));
    snprintf(path, sizeof path, "%s/-", d);
    CHECK_MSG(access(path, F_OK) != 0, "a file named '-' was written in %s", d);
    /* mechsim serve: a failed batch's summary first, then the serial worker's reply */
    char sout[8192], sbin[4096];
    CHECK_MSG(realpath(t_bin(), sbin) != NULL, "%s not found", t_bin());
    t_run(sout, sizeof sout, "cd %s && printf 'batch none.ini --summary -\\n' | %s/mechsim serve 2> /dev/null | "
          "grep -a '^error' | tr -d '\\n'", d, sbin);
    CHECK_HAS(sout, "error 1 cannot open none.ini");
    ec = t_run(out, sizeof out, "cd %s && printf 'batch none.ini --summary -\\n' | %s -n 2 %s/mechsim serve > m.txt; "
               "{ read l; head -c \"${l#summary }\" > m.json; read r; echo \"$l | $r\"; } < m.txt", d, mpx, bin);
    CHECK_HAS(out, "summary ");
    CHECK_HAS(out, sout);
    snprintf(path, sizeof path, "%s/m.json", d);
    CHECK_MSG(t_json_str(path, "status") && !strcmp(t_json_str(path, "status"), "failed"), "status of %s", path);
    CHECK_MSG(t_json_str(path, "message") && t_contains(t_json_str(path, "message"), "none.ini"),
              "the failed batch's summary does not name none.ini");
}

TEST(mpi_mohr_coulomb_yielding_around_an_inclusion_matches_serial)
{
    const char *mpx = mpiexec();
    if (!*mpx) return;
    /* a heterogeneous plastic solve: the biaxial block of 6 x 6 x 8 zones with a ten times
     * stiffer elastic corner, pushed 2.5 % so that most zones yield. GMRES preconditioned by
     * GAMG on the elastic stiffness (mpi_solve.h) must take the serial run's path (sub-steps
     * and Newton iterations are decided on the ratio, which agrees to the linear tolerance)
     * and land on its state: measured 7e-15 of the largest displacement and stress; 1e-8 */
    const char *scene =
        "[mesh]\nnx = 6\nny = 6\nnz = 8\ndx_m = 0.1\ndy_m = 0.1\ndz_m = 0.1\n"
        "[mechanics]\nsubsteps = 4\n"
        "[mech_material SAND]\nmodel = mohr-coulomb\nbulk_modulus_pa = 375e6\nshear_modulus_pa = 343e6\n"
        "cohesion_pa = 1e6\nfriction_deg = 30\ndilation_deg = 15\n"
        "[mech_material STIFF]\nmodel = elastic\nbulk_modulus_pa = 3.75e9\nshear_modulus_pa = 3.43e9\n"
        "region_m = -1 0.3 -1 0.3 -1 0.3\n"
        "[mech_initial]\nstress = uniform\nstress_xx_pa = -2e6\nstress_yy_pa = -2e6\nstress_zz_pa = -2e6\n"
        "[mech_boundary X0]\nface = xmin\ntype = roller\n[mech_boundary Y0]\nface = ymin\ntype = roller\n"
        "[mech_boundary Z0]\nface = zmin\ntype = roller\n"
        "[mech_boundary X1]\nface = xmax\ntype = traction\npressure_pa = 2e6\n"
        "[mech_boundary Y1]\nface = ymax\ntype = roller\n"
        "[mech_boundary Z1]\nface = zmax\ntype = roller\ndisplacement_m = -0.02\n";
    run_three(mpx, "inclusion", scene, 1e-10, 1e-8, NULL, NULL, NULL);
    char p1[1200], p2[1200];
    snprintf(p1, sizeof p1, "%s/inclusion-serial/summary.json", t_tmpdir());
    snprintf(p2, sizeof p2, "%s/inclusion-np2/summary.json", t_tmpdir());
    double ns = t_json_num(p1, "plastic_zones_final"), nm = t_json_num(p2, "plastic_zones_final");
    t_info("plastic zones: serial %.0f, 2 ranks %.0f of 288", ns, nm);
    CHECK(ns > 100);
    CHECK_INT((long)nm, (long)ns);
}

/* Column col (by its header name) of every row of a history.csv into v (at most n). */
static int history_column(const char *path, const char *col, double *v, int n)
{
    FILE *f = fopen(path, "r");
    CHECK_MSG(f != NULL, "%s", path);
    if (!f) return 0;
    char line[16384];
    int k = -1, rows = 0;
    if (fgets(line, sizeof line, f)) {
        int i = 0;
        for (char *t = strtok(line, ",\n"); t; t = strtok(NULL, ",\n"), i++)
            if (!strcmp(t, col)) k = i;
    }
    CHECK_MSG(k >= 0, "%s: no column %s", path, col);
    while (k >= 0 && rows < n && fgets(line, sizeof line, f)) {
        int i = 0;
        for (char *t = strtok(line, ",\n"); t; t = strtok(NULL, ",\n"), i++)
            if (i == k) v[rows++] = strtod(t, NULL);
    }
    fclose(f);
    return rows;
}

/* Terzaghi's column (cases/cp-terzaghi.ini: 40 zone layers, the jacobian scheme) to 20 s,
 * persistent workers, with the serial mechsim and with ranks_mech = 2. Both runs converge
 * each step to tol_pressure_pa = 1 Pa and tol_porosity = 1e-9 (relative), so the monitors'
 * pressures may differ by ~1 Pa and the settlement by ~tol_porosity x the column's 10 m
 * = 1e-8 m; the Krylov tolerance (1e-10) is far below both. */
TEST(mpi_coupled_terzaghi_with_ranks_mech_2_matches_serial)
{
    const char *mpx = mpiexec();
    if (!*mpx) return;
    const char *d = t_tmpdir();
    static char head[65536], tail[65536], scene[140000];
    char path[1024], path2[1024], out[8192], a[1200], b[1200], key[1400];
    FILE *f = fopen("cases/cp-terzaghi.ini", "r");
    CHECK(f != NULL);
    if (!f) return;
    size_t lh = 0, lt = 0;
    int after = 0;            /* past [coupling]: the rest goes to tail, the key between */
    char line[4096];
    while (fgets(line, sizeof line, f) && lh < sizeof head - 4096 && lt < sizeof tail - 4096) {
        char *dst = after ? tail : head;
        size_t *l = after ? &lt : &lh;
        if (!strncmp(line, "t_end_s", 7)) *l += (size_t)snprintf(dst + *l, sizeof head - *l, "t_end_s = 20\n");
        else *l += (size_t)snprintf(dst + *l, sizeof head - *l, "%s", line);
        if (!strncmp(line, "[coupling]", 10)) {
            lh += (size_t)snprintf(head + lh, sizeof head - lh, "workers = persistent\n");
            after = 1;
        }
    }
    fclose(f);
    CHECK(after);
    snprintf(path, sizeof path, "%s/terz.ini", d);
    snprintf(scene, sizeof scene, "%s%s", head, tail);
    t_write_text(path, scene);
    snprintf(path2, sizeof path2, "%s/terz2.ini", d);
    snprintf(key, sizeof key, "ranks_mech = 2\nmpi_bin_dir = %s\n", mpi_bin());
    snprintf(scene, sizeof scene, "%s%s%s", head, key, tail);
    t_write_text(path2, scene);
    int ec = t_run(out, sizeof out, "%s/coupler run %s --out %s/serial --quiet", t_bin(), path, d);
    CHECK_MSG(ec == 0, "serial coupled run: exit %d\n%s", ec, out);
    ec = t_run(out, sizeof out, "%s/coupler run %s --out %s/np2 --quiet", t_bin(), path2, d);
    CHECK_MSG(ec == 0, "ranks_mech = 2: exit %d\n%s", ec, out);
    snprintf(a, sizeof a, "%s/serial/summary.json", d);
    snprintf(b, sizeof b, "%s/np2/summary.json", d);
    CHECK(t_json_num(a, "counts.steps") == t_json_num(b, "counts.steps"));
    double sa = t_json_num(a, "results.settlement_top_max_m"), sb = t_json_num(b, "results.settlement_top_max_m");
    t_info("settlement %.12g m serial, %.12g m on 2 ranks (diff %.2g m, tolerance 1e-8 m)", sa, sb, fabs(sa - sb));
    CHECK(sa > 1e-3);                         /* the column did settle */
    CHECK(fabs(sa - sb) <= 1e-8);
    /* the MPI worker really ran: the worker's start line names mpiexec's options */
    snprintf(a, sizeof a, "%s/np2/logs/mech_worker.log", d);
    CHECK_MSG(t_run(out, sizeof out, "grep -E 'worker start 1: --(oversubscribe|allow-run-as-root)' %s", a) == 0, "%s", out);
    static const char *const cols[] = {"BASE_pressure_pa", "TOP_pressure_pa", "settlement_top_max_m"};
    for (int c = 0; c < 3; c++) {
        double va[64], vb[64];
        snprintf(a, sizeof a, "%s/serial/history.csv", d);
        snprintf(b, sizeof b, "%s/np2/history.csv", d);
        int na = history_column(a, cols[c], va, 64), nb = history_column(b, cols[c], vb, 64);
        CHECK_INT(na, nb);
        CHECK(na >= 3);
        double e = 0.0;
        for (int i = 0; i < na && i < nb; i++) e = fmax(e, fabs(va[i] - vb[i]));
        double tol = c < 2 ? 1.0 : 1e-8;
        t_info("%s: max diff over %d steps %.2g (tolerance %.0e)", cols[c], na, e, tol);
        CHECK(e <= tol);
    }
    /* without the MPI program: exit 2 naming the key */
    snprintf(scene, sizeof scene, "%s%s%s", head, "ranks_mech = 2\nmpi_bin_dir = /nonexistent\n", tail);
    t_write_text(path2, scene);
    ec = t_run(out, sizeof out, "%s/coupler run %s --out %s/none --quiet", t_bin(), path2, d);
    CHECK_INT(ec, 2);
    CHECK_HAS(out, "ranks_mech");
    CHECK_HAS(out, "make mpi");
}

/* A 2 x 8 plane-strain column of hydrate-bearing Mohr-Coulomb sand (8 zone layers: 2 ranks
 * of 4) and one flow->mech file for it: pressure -1 MPa, +5 K, S_H 0.5 -> 0.2. */
static const char *SERVE_SCENE =
    "[run]\nname = serve\n[mesh]\nnx = 2\nnz = 8\ndx_m = 1\nlength_z_m = 8\n"
    "[mech_material HBS]\nmodel = mohr-coulomb\nbulk_modulus_pa = 85.6e6\nshear_modulus_pa = 78.3e6\n"
    "bulk_modulus_per_solid_sat_pa = 578.8e6\nshear_modulus_per_solid_sat_pa = 529.4e6\n"
    "cohesion_pa = 0.29e6\ncohesion_per_solid_sat_pa = 1.68e6\nfriction_deg = 30\n"
    "thermal_expansion_per_k = 1e-5\nporosity_model = poroelastic\nporosity = 0.4\n"
    "[mech_initial]\nstress = uniform\nstress_xx_pa = -7.5e6\nstress_yy_pa = -7.5e6\nstress_zz_pa = -10e6\n"
    "pore_pressure_pa = 5e6\nsat_hydrate = 0.5\ntemperature_k = 285\n"
    "[mech_boundary L]\nface = xmin\ntype = roller\n[mech_boundary R]\nface = xmax\ntype = roller\n"
    "[mech_boundary B]\nface = zmin\ntype = roller\n"
    "[mech_boundary T]\nface = zmax\ntype = traction\npressure_pa = 10e6\n";

static void write_f2m16_sat(const char *path, double s0, double ds);
static void write_f2m16(const char *path) { write_f2m16_sat(path, 0.2, 0.0); }

/* S_H = s0 + ds i in cell i (the moduli and cohesion of every zone follow it). */
static void write_f2m16_sat(const char *path, double s0, double ds)
{
    ex_header h;
    ex_header_init(&h, EX_KIND_FLOW_TO_MECH);
    snprintf(h.producer, sizeof h.producer, "test");
    snprintf(h.scheme, sizeof h.scheme, "iterative");
    h.n_cells = 16;
    h.step = 1;
    h.iteration = 1;
    h.time_s = 86400.0;
    h.dt_s = 3600.0;
    ex_writer *w = NULL;
    CHECK_MSG(ex_writer_open(path, &h, NULL, &w) == CM_OK, "%s", cm_error_msg());
    double P[16], T[16], S[16], A[16], G[16];
    for (int i = 0; i < 16; i++) { P[i] = 4e6; T[i] = 290.0; S[i] = s0 + ds * i; A[i] = 0.8; G[i] = 0.0; }
    CHECK_INT(ex_writer_put(w, "pore_pressure_effective", P, 16), CM_OK);
    CHECK_INT(ex_writer_put(w, "temperature", T, 16), CM_OK);
    CHECK_INT(ex_writer_put(w, "sat_hydrate", S, 16), CM_OK);
    CHECK_INT(ex_writer_put(w, "pressure_aqueous", P, 16), CM_OK);
    CHECK_INT(ex_writer_put(w, "pressure_gas", P, 16), CM_OK);
    CHECK_INT(ex_writer_put(w, "sat_aqueous", A, 16), CM_OK);
    CHECK_INT(ex_writer_put(w, "sat_gas", G, 16), CM_OK);
    CHECK_MSG(ex_writer_commit(w) == CM_OK, "%s", cm_error_msg());
}

/* SERVE_SCENE in d and its serial run (d/run/mech.sav: the SAV the calls restore). */
static void serve_start(const char *d)
{
    char path[1024], out[8192];
    snprintf(path, sizeof path, "%s/serve.ini", d);
    t_write_text(path, SERVE_SCENE);
    int ec = t_run(out, sizeof out, "%s/mechsim run %s --out %s/run", t_bin(), path, d);
    CHECK_MSG(ec == 0, "mechsim run: exit %d\n%s", ec, out);
}

TEST(mpi_serve_answers_and_writes_as_the_serial_serve)
{
    const char *mpx = mpiexec();
    if (!*mpx) return;
    const char *d = t_tmpdir();
    char path[1024], in[1024], out[16384], out_ser[16384], text[4096];
    serve_start(d);
    snprintf(path, sizeof path, "%s/f2m.h5", d);
    write_f2m16(path);
    int ec;
    static const char *const who[2] = {"ser", "mpi"};
    for (int k = 0; k < 2; k++) {
        snprintf(path, sizeof path, "%s/call-%s.ini", d, who[k]);
        snprintf(text, sizeof text, "restore %s/run/mech.sav\nimport %s/f2m.h5\nsolve ratio=1e-9 steps=30\n"
                 "export %s/m2f-%s.h5\nsave %s/s-%s.sav\nresults %s/r-%s.h5\nprint summary\n",
                 d, d, d, who[k], d, who[k], d, who[k]);
        t_write_text(path, text);
    }
    snprintf(path, sizeof path, "%s/bad.ini", d);
    t_write_text(path, "restore x.sav\nsolve ratio=2\n");
    snprintf(path, sizeof path, "%s/pipe.ini", d);
    snprintf(text, sizeof text, "restore %s/run/mech.sav\nimport -\nsolve ratio=1e-9 steps=30\nexport -\n", d);
    t_write_text(path, text);
    /* per run: a missing file, a bad line, a batch with a bad line 2, the call, the call
     * again, a damaged frame before a batch that imports it (exit 2: refused, never
     * trusted), that batch without a frame (`import -` has none: exit 2) */
    for (int k = 0; k < 2; k++) {
        snprintf(in, sizeof in, "%s/in-%s.txt", d, who[k]);
        snprintf(text, sizeof text, "batch /nonexistent/F.INI\nhello\nbatch %s/bad.ini\n"
                 "batch %s/call-%s.ini --summary %s/sum-%s.json\nbatch %s/call-%s.ini\n"
                 "frame 16\nXXXXXXXXXXXXXXXXbatch %s/pipe.ini\nbatch %s/pipe.ini\nquit\n",
                 d, d, who[k], d, who[k], d, who[k], d, d);
        t_write_text(in, text);
    }
    snprintf(in, sizeof in, "%s/in-ser.txt", d);
    ec = t_run(out_ser, sizeof out_ser, "%s/mechsim serve < %s 2>%s/ser.err", t_bin(), in, d);
    CHECK_INT(ec, 0);
    snprintf(in, sizeof in, "%s/in-mpi.txt", d);
    ec = t_run(out, sizeof out, "%s -n 2 %s/mechsim serve --rtol 1e-12 < %s 2>%s/mpi.err", mpx, mpi_bin(), in, d);
    CHECK_INT(ec, 0);
    t_info("serial replies:\n%s\nMPI replies:\n%s", out_ser, out);
    /* the same replies, line by line (the names of the call files differ only in ser/mpi) */
    int n_ok = 0, lines = 0;
    for (char *a = out_ser, *b = out; *a && *b; lines++) {
        char *ea = strchr(a, '\n'), *eb = strchr(b, '\n');
        if (!ea || !eb) break;
        /* ok | error C (`ok T_S`: each worker's own time, exchange/cmdline.h) */
        CHECK(!strncmp(a, "ok", 2) ? !strncmp(b, "ok", 2) : strncmp(a, b, 8) == 0);
        n_ok += !strncmp(b, "ok", 2);
        a = ea + 1;
        b = eb + 1;
    }
    CHECK_INT(lines, 7);
    CHECK_INT(n_ok, 2);
    CHECK_HAS(out, "\nerror 2 mechsim serve: the frame received");
    CHECK_HAS(out, "import -");
    CHECK_HAS(out, "bad.ini:2");
    /* the files rank 0 and the ranks together wrote, against the serial ones, to 1e-9
     * relative (Krylov tolerance 1e-12) and 1e-6 absolute (Pa, m, 1): shear stresses that
     * are 0 carry the round-off of the ~1e7 Pa normal ones (2e-9 Pa measured); the
     * displacements are compared below to 1e-9 of the largest */
    static const char *const files[3][2] = {{"m2f-ser.h5", "m2f-mpi.h5"}, {"r-ser.h5", "r-mpi.h5"},
                                            {"s-ser.sav", "s-mpi.sav"}};
    for (int f = 0; f < 3; f++) {
        ec = t_run(out, sizeof out, "%s/exchange diff %s/%s %s/%s --rtol 1e-9 --atol 1e-6", t_bin(), d, files[f][0], d,
                   files[f][1]);
        CHECK_MSG(ec == 0, "%s against %s:\n%s", files[f][1], files[f][0], out);
    }
    double *ua, *sa, *ub, *sb;
    int64_t nn, nz, nn2, nz2;
    snprintf(path, sizeof path, "%s/r-ser.h5", d);
    read_results(path, &ua, &sa, &nn, &nz);
    snprintf(path, sizeof path, "%s/r-mpi.h5", d);
    read_results(path, &ub, &sb, &nn2, &nz2);
    CHECK_INT(nn2, nn);
    double umax = max_abs(ua, 3 * (size_t)nn), eu = max_diff(ua, ub, 3 * (size_t)nn) / umax;
    t_info("serve, 2 ranks: displacement rel diff %.2g of %.3g m (tolerance 1e-9)", eu, umax);
    CHECK(umax > 1e-4);
    CHECK(eu <= 1e-9);
    free(ua); free(sa); free(ub); free(sb);
    /* the call's summary (rank 0's, the serial schema) */
    char p2[1100];
    snprintf(path, sizeof path, "%s/sum-mpi.json", d);
    snprintf(p2, sizeof p2, "%s/sum-ser.json", d);
    CHECK(!strcmp(t_json_str(path, "status"), "ok"));
    double sm = t_json_num(path, "results.settlement_top_max_m"), ss = t_json_num(p2, "results.settlement_top_max_m");
    CHECK(fabs(sm - ss) <= 1e-9 * fabs(ss));
    ec = t_run(out, sizeof out, "%s/exchange check %s/r-mpi.h5", t_bin(), d);
    CHECK_MSG(ec == 0, "%s", out);
}

/* Two coupled calls of a persistent worker whose second import changes every zone's moduli
 * (S_H 0.2 -> 0.2 + 0.005 i): on 2 ranks the second Mohr-Coulomb solve is preconditioned by
 * the first call's GAMG hierarchy on the elastic stiffness of the first call's moduli (kept
 * stale, mpi_solve.h), with -mechsim_pc_stale 0 by a fresh one of the current moduli. Both
 * must give the serial serve's (direct solver) exported block and results to 1e-9 relative
 * (Krylov tolerance 1e-12), as the test above; the run without the stale P sets GAMG up
 * once a call (the moduli differ), the default one at most as often. A fourth run without
 * --rtol takes the Newton rule's Krylov tolerance (1e-2 x the ratio target 1e-9 / the ratio
 * now, mpi_solve.c newton_eta) and starts the second call's solve from the first call's
 * correction: its equilibrium is the ratio target's, so its displacements may differ from the
 * exact solve's by about the target times the stiffness's conditioning: 1e-7 relative is
 * allowed (measured below it by orders); the guess is taken in the second call only. */
TEST(mpi_serve_stale_preconditioner_across_calls_matches_serial)
{
    const char *mpx = mpiexec();
    if (!*mpx) return;
    const char *d = t_tmpdir();
    char path[1024], in[1024], out[16384], text[4096];
    serve_start(d);
    int ec;
    snprintf(path, sizeof path, "%s/f2m-a.h5", d);
    write_f2m16_sat(path, 0.2, 0.0);
    snprintf(path, sizeof path, "%s/f2m-b.h5", d);
    write_f2m16_sat(path, 0.2, 0.005);
    static const char *const who[4] = {"ser", "mpi", "fresh", "newton"};
    static const char *const how[4] = {"", " --rtol 1e-12", " --rtol 1e-12 -mechsim_pc_stale 0", ""};
    for (int k = 0; k < 4; k++) {
        for (int c = 0; c < 2; c++) {
            snprintf(path, sizeof path, "%s/call-%c-%s.ini", d, "ab"[c], who[k]);
            snprintf(text, sizeof text, "restore %s/run/mech.sav\nimport %s/f2m-%c.h5\nsolve ratio=1e-9 steps=30\n"
                     "export %s/m2f-%c-%s.h5\nresults %s/r-%c-%s.h5\n", d, d, "ab"[c], d, "ab"[c], who[k], d,
                     "ab"[c], who[k]);
            t_write_text(path, text);
        }
        snprintf(in, sizeof in, "%s/in-%s.txt", d, who[k]);
        snprintf(text, sizeof text, "batch %s/call-a-%s.ini\nbatch %s/call-b-%s.ini\nquit\n", d, who[k], d, who[k]);
        t_write_text(in, text);
        /* (a reply `ok T_S` read as `ok`: T_S is the worker's time on the call, exchange/cmdline.h) */
        if (k == 0) ec = t_run(out, sizeof out, "%s/mechsim serve < %s 2>%s/ser.err | sed 's/^ok [0-9.e+-]*$/ok/'",
                               t_bin(), in, d);
        else ec = t_run(out, sizeof out, "MECHSIM_MPI_MEM=1 %s -n 2 %s/mechsim serve%s < %s 2>%s/%s.err | "
                        "sed 's/^ok [0-9.e+-]*$/ok/'", mpx, mpi_bin(), how[k], in, d, who[k]);
        CHECK_MSG(ec == 0, "%s serve: exit %d\n%s", who[k], ec, out);
        CHECK_MSG(!strncmp(out, "ok\nok\n", 6), "%s serve replies:\n%s", who[k], out);
    }
    for (int k = 1; k < 4; k++) {
        static const char *const f[2] = {"m2f-b", "r-b"};
        double tol = k == 3 ? 1e-7 : 1e-9;
        for (int i = 0; i < 2; i++) {
            ec = t_run(out, sizeof out, "%s/exchange diff %s/%s-ser.h5 %s/%s-%s.h5 --rtol %g --atol 1e-6", t_bin(), d,
                       f[i], d, f[i], who[k], tol);
            CHECK_MSG(ec == 0, "%s-%s against the serial serve's:\n%s", f[i], who[k], out);
        }
        double *ua, *sa, *ub, *sb;
        int64_t nn, nz, nn2, nz2;
        snprintf(path, sizeof path, "%s/r-b-ser.h5", d);
        read_results(path, &ua, &sa, &nn, &nz);
        snprintf(path, sizeof path, "%s/r-b-%s.h5", d, who[k]);
        read_results(path, &ub, &sb, &nn2, &nz2);
        CHECK_INT(nn2, nn);
        double umax = max_abs(ua, 3 * (size_t)nn), eu = max_diff(ua, ub, 3 * (size_t)nn) / umax;
        t_info("second call, 2 ranks (%s): displacement rel diff %.2g of %.3g m (tolerance %g)",
               k == 1 ? "stale preconditioner" : k == 2 ? "fresh preconditioner" : "Newton rule and guess", eu, umax, tol);
        CHECK(umax > 1e-4);
        CHECK(eu <= tol);
        free(ua); free(sa); free(ub); free(sb);
    }
    /* the set-ups (MECHSIM_MPI_MEM's notes): the moduli differ, so the fresh run sets up twice */
    long n[3] = {0, 0, 0};
    for (int k = 1; k < 3; k++) {
        t_run(out, sizeof out, "grep -c 'rank 0 pc set up' %s/%s.err", d, who[k]);
        n[k] = strtol(out, NULL, 10);
    }
    t_info("GAMG set-ups on rank 0 over the two calls: %ld with the stale preconditioner, %ld without", n[1], n[2]);
    CHECK(n[2] >= 2);
    CHECK(n[1] >= 1 && n[1] <= n[2]);
    /* the guess (with any tolerance): none in the first call (no correction before it), one in
     * the second */
    for (int k = 1; k < 4; k++) {
        t_run(out, sizeof out, "grep -c 'rank 0 krylov guess' %s/%s.err", d, who[k]);
        CHECK_MSG(strtol(out, NULL, 10) == 1, "%s: %s Krylov guesses over the two calls, expected 1", who[k], out);
    }
}
