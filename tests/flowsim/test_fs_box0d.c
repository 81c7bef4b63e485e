/* test_fs_box0d.c - an independent 0-D closed-box model of the report box's lumped
 * equations (issue 15), holding a one-cell flowsim run to it.
 *
 * The box: one 1 m3 cell, closed and adiabatic, AGH at 285 K (S_H 0.5, S_G 0.1), no
 * capillarity, rigid pores, total mass produced at 5e-5 kg/s split by mobility (as
 * flowsim's mass source). Lumped equations, per bulk volume (fs_state.c's accumulation,
 * restated here): with P = P_eq(T),
 *   M_w = phi (S_A rho_w (1 - X) + S_G rho_g Y_w + S_H rho_H (1 - x_Hm))
 *   M_m = phi (S_A rho_w X + S_G rho_g (1 - Y_w) + S_H rho_H x_Hm)
 *   E   = (1 - phi) rho_R c_R (T - 273.15) + phi sum S_b rho_b u_b
 *   dM_w/dt = q (f_A (1 - X) + f_G Y_w), dM_m/dt = q (f_A X + f_G (1 - Y_w)),
 *   dE/dt = q (f_A h_A + f_G h_G), f_A = lam_A / (lam_A + lam_G).
 * Integrated with classical RK4 in (M_w, M_m, E), 300 s steps, the state (T, S_G, S_A)
 * recovered from M by Newton at every stage; the properties are flowsim's own functions
 * (fs_props.h), so the comparison tests the solver, the state machine and the balance
 * bookkeeping, not the property laws (tests/flowsim/test_prop_*.c do). */
#include "tests/testlib.h"
#include "tests/flowsim/test_fs_util.h"
#include "flowsim/fs_props.h"
#include "flowsim/fs_model.h"
#include "flowsim/prop_const.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PHI 0.30
#define RHO_R 2600.0
#define C_R 1000.0
#define RATE (-5e-5)

typedef struct {
    fs_model m;
    fs_material mat;
    double comp, p_ref, rate;  /* pore compressibility 1/Pa and its reference P; produced kg/s per m3 */
} box;

typedef struct { double mw, mm, e, qw, qm, qe, p, phi, mh; } lumped;

static void box_init(box *b, int henth, int peq, int eos)
{
    memset(b, 0, sizeof *b);
    b->m.hyd_enth = henth;
    b->m.ch4_eos = eos;
    b->m.hyd_peq = peq;
    CHECK_INT(fs_pr_hydrate_setup(&b->m), CM_OK);
    b->mat.rp = FS_RP_POWER;
    b->mat.rp_n = 3;
    b->mat.s_lr = 0.12;
    b->mat.s_gr = 0.02;
    b->mat.sat_fluid_basis = 1;
    b->mat.pc = FS_PC_NONE;
    b->rate = RATE;
}

/* Lumped conserved quantities and their rates at x = (T, S_G, S_A). */
static void eval(const box *b, const double x[3], lumped *o)
{
    double t = x[0], sg = x[1], sa = x[2], sh = 1 - sg - sa, p, d;
    fs_pr_hyd_peq(&b->m, t, 0.0, &p, &d);
    double s[4] = {sa, sg, sh, 0}, kra, krg;
    /* P_A = P_G + P_c (fluid-basis van Genuchten when the material has it); porosity
     * phi_0 exp(c (P_G - P_ref)); liquids at P_A, gas and hydrate at P_G (fs_state.c) */
    double pa = p + fs_pr_capillary(&b->mat, s), pw = pa > 1e4 ? pa : 1e4;
    double phi = PHI * exp(b->comp * (p - b->p_ref));
    double rw, hw, mw, rg, hm, mg, fug;
    fs_pr_water(pw, t, &rw, &hw, &mw);
    fs_pr_methane(&b->m, p, t, &rg, &hm, &mg, &fug);
    double ps = fs_pr_psat(t), y = ps / p;
    double yw = y * FS_M_H2O_KG_PER_MOL / (y * FS_M_H2O_KG_PER_MOL + (1 - y) * FS_M_CH4_KG_PER_MOL);
    double xmol = fug * (1 - ps / p) * p / fs_pr_henry(t);
    double xm = xmol * FS_M_CH4_KG_PER_MOL / (xmol * FS_M_CH4_KG_PER_MOL + (1 - xmol) * FS_M_H2O_KG_PER_MOL);
    double ha = (1 - xm) * hw + xm * (hm + fs_pr_hsol(t));
    double hg = (1 - yw) * hm + yw * (hw + fs_pr_hvap(t));
    double rh = fs_pr_hydrate_density(), xhm = fs_pr_hydrate_xm();
    double hh = fs_pr_hydrate_enthalpy(&b->m, p, t, hw, hm);
    double uh = b->m.hyd_enth == FS_HENTH_KAMATH ? hh : hh - p / rh;
    o->p = p;
    o->phi = phi;
    o->mw = phi * (sa * rw * (1 - xm) + sg * rg * yw + sh * rh * (1 - xhm));
    o->mm = phi * (sa * rw * xm + sg * rg * (1 - yw) + sh * rh * xhm);
    o->mh = phi * sh * rh * xhm;
    o->e = (1 - phi) * RHO_R * C_R * (t - 273.15) +
           phi * (sa * rw * (ha - pa / rw) + sg * rg * (hg - p / rg) + sh * rh * uh);
    fs_pr_relperm(&b->mat, s, &kra, &krg);
    double la = kra * rw / mw, lg = krg * rg / mg, fa = la / (la + lg);
    o->qw = b->rate * (fa * (1 - xm) + (1 - fa) * yw);
    o->qm = b->rate * (fa * xm + (1 - fa) * (1 - yw));
    o->qe = b->rate * (fa * ha + (1 - fa) * hg);
}

/* x such that the lumped quantities equal (mw, mm, e): Newton with a difference Jacobian,
 * scaled residuals; x holds the start and the answer. */
static void invert(const box *b, double x[3], double mw, double mm, double e)
{
    const double sc[3] = {1.0 / 300.0, 1.0 / 20.0, 1.0 / 1e7};
    for (int it = 0; it < 30; it++) {
        lumped l;
        eval(b, x, &l);
        double r[3] = {(l.mw - mw) * sc[0], (l.mm - mm) * sc[1], (l.e - e) * sc[2]};
        double rn = fabs(r[0]) + fabs(r[1]) + fabs(r[2]);
        if (rn < 1e-13) return;
        if (it == 29) CHECK_MSG(0, "0-D box: state inversion did not converge (scaled residual %.3g at T %.6f)", rn, x[0]);
        double J[3][3], h[3] = {1e-5, 1e-7, 1e-7};
        for (int j = 0; j < 3; j++) {
            double xp[3] = {x[0], x[1], x[2]};
            xp[j] += h[j];
            lumped lp;
            eval(b, xp, &lp);
            J[0][j] = (lp.mw - l.mw) * sc[0] / h[j];
            J[1][j] = (lp.mm - l.mm) * sc[1] / h[j];
            J[2][j] = (lp.e - l.e) * sc[2] / h[j];
        }
        /* Cramer's rule for the 3x3 system J dx = -r */
        double det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                     J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                     J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
        CHECK(fabs(det) > 0);
        double dx[3];
        for (int k = 0; k < 3; k++) {
            double A[3][3];
            memcpy(A, J, sizeof A);
            for (int i = 0; i < 3; i++) A[i][k] = -r[i];
            dx[k] = (A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
                     A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                     A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0])) / det;
        }
        for (int k = 0; k < 3; k++) x[k] += dx[k];
        if (fabs(dx[0]) < 1e-10 && fabs(dx[1]) < 1e-12 && fabs(dx[2]) < 1e-12) return;
    }
}

/* RK4 over [t0, t1] in steps <= 300 s; M = (mw, mm, e), x the warm start and result. */
static void advance(const box *b, double *M, double x[3], double t0, double t1)
{
    int n = (int)ceil((t1 - t0) / 300.0 - 1e-9);
    if (n < 1) n = 1;
    double h = (t1 - t0) / n;
    for (int i = 0; i < n; i++) {
        double k[4][3], Ms[3], xs[3] = {x[0], x[1], x[2]};
        for (int st = 0; st < 4; st++) {
            double w = st == 0 ? 0 : (st == 3 ? 1 : 0.5);
            for (int q = 0; q < 3; q++) Ms[q] = M[q] + (st ? w * h * k[st - 1][q] : 0);
            invert(b, xs, Ms[0], Ms[1], Ms[2]);
            lumped l;
            eval(b, xs, &l);
            k[st][0] = l.qw; k[st][1] = l.qm; k[st][2] = l.qe;
        }
        for (int q = 0; q < 3; q++) M[q] += h / 6 * (k[0][q] + 2 * k[1][q] + 2 * k[2][q] + k[3][q]);
        invert(b, x, M[0], M[1], M[2]);
    }
}

typedef fs_test_rows rows;
static void read_hist(const char *dir, rows *r) { fs_test_read_box_history(dir, r, 10); }

/* flowsim on the one-cell box with dt_max, the 0-D model at the same output times: the
 * largest differences in T, S_H, S_G and the relative one in P. */
static const char *const peq_name[] = {"moridis", "clapeyron"};
static const char *const eos_name[] = {"pr", "sw91", "sw91_table"};

static void compare(int henth, int peq, int eos, double dt_max, double *dT, double *dsh, double *dsg, double *dp, double *t_last)
{
    char dir[1024], ini[1100], out[4096];
    snprintf(dir, sizeof dir, "%s/box-%s-%s-%s-%g", t_tmpdir(), henth ? "kamath" : "consistent", peq_name[peq],
             eos_name[eos], dt_max);
    snprintf(ini, sizeof ini, "%s.ini", dir);
    char text[2048];
    snprintf(text, sizeof text,
             "[run]\nname = box0d\nt_end_d = 7\ndt_init_s = 100\ndt_max_s = %g\n"
             "[mesh]\nnx = 1\nny = 1\nnz = 1\ndx_m = 1\ndy_m = 1\ndz_m = 1\n"
             "[physics]\nheat = true\nhydrate = equilibrium\nice = on\nhydrate_enthalpy = %s\nhydrate_equilibrium = %s\nmethane_eos = %s\n"
             "[material SAND]\nporosity = %g\npermeability_m2 = 1e-12\npore_compressibility_1_pa = 0\n"
             "grain_density_kg_m3 = %g\ngrain_heat_capacity_j_kg_k = %g\nrelperm = power\nrelperm_n = 3\n"
             "s_lr = 0.12\ns_gr = 0.02\nsaturation_basis = fluid\ncapillary = none\nperm_reduction = none\n"
             "[initial]\nstate = AGH\ntemperature_k = 285\nsat_hydrate = 0.5\nsat_gas = 0.1\n"
             "[source WELL]\ntype = mass\nrate_kg_s = %g\ncell_xyz_m = 0.5 0.5 0.5\n"
             "[monitor BOX]\ncell_xyz_m = 0.5 0.5 0.5\n",
             dt_max, henth ? "kamath" : "consistent", peq_name[peq], eos_name[eos], PHI, RHO_R, C_R, RATE);
    t_write_text(ini, text);
    int rc = t_run(out, sizeof out, "%s/flowsim run %s --out %s", getenv("HBSIM_BIN") ? getenv("HBSIM_BIN") : "bin", ini, dir);
    CHECK_MSG(rc == 0, "flowsim run failed (%d):\n%s", rc, out);
    char sum[1100];
    snprintf(sum, sizeof sum, "%s/summary.json", dir);
    fs_test_balance(sum, 3, 1e-9, 1e-8);
    static rows r;
    read_hist(dir, &r);
    box b;
    box_init(&b, henth, peq, eos);
    double x[3] = {285.0, 0.1, 0.4};
    lumped l;
    eval(&b, x, &l);
    double M[3] = {l.mw, l.mm, l.e}, t = 0;
    *dT = *dsh = *dsg = *dp = 0;
    for (int i = 0; i < r.n; i++) {
        CHECK_MSG(!strcmp(r.st[i], "AGH"), "the box left AGH at %.0f s (%s): the scene must stay above the quadruple point",
                  r.t[i], r.st[i]);
        advance(&b, M, x, t, r.t[i]);
        t = r.t[i];
        eval(&b, x, &l);
        *dT = fmax(*dT, fabs(r.T[i] - x[0]));
        *dsh = fmax(*dsh, fabs(r.sh[i] - (1 - x[1] - x[2])));
        *dsg = fmax(*dsg, fabs(r.sg[i] - x[1]));
        *dp = fmax(*dp, fabs(r.p[i] / l.p - 1));
    }
    *t_last = x[0];
    t_info("%s, %s, %s, dt_max %g s: 0-D box at 7 d: T %.4f K, S_H %.4f, S_G %.4f; flowsim T %.4f, S_H %.4f; worst |dT| %.2e K, "
           "|dS_H| %.2e, |dS_G| %.2e, |dP|/P %.2e", henth ? "Kamath" : "consistent", peq_name[peq], eos_name[eos], dt_max, x[0], 1 - x[1] - x[2], x[1],
           r.T[r.n - 1], r.sh[r.n - 1], *dT, *dsh, *dsg, *dp);
}

/* Tolerances: flowsim is backward Euler, first order in dt; the 0-D RK4 solution (300 s
 * steps) is far more accurate. The error must fall with dt_max (first order: halving
 * dt_max makes it at least 1.5x smaller; observed 2.0x) and, at dt_max = 1800 s, stay
 * below 0.015 K, 5e-4 in the saturations and 1.5e-3 in P (observed 5.6e-3 K, 1.3e-4,
 * 5.6e-4 = dlnP_eq/dT x dT). */
TEST(fs_box0d_closed_box_matches_lumped_model)
{
    /* (hydrate enthalpy, curve, gas): the defaults, the Kamath form on them, the session-3 set */
    static const int cases[3][3] = {{FS_HENTH_CONSISTENT, FS_PEQ_CLAPEYRON, FS_CH4_SW91_TAB},
                                    {FS_HENTH_KAMATH, FS_PEQ_CLAPEYRON, FS_CH4_SW91_TAB},
                                    {FS_HENTH_CONSISTENT, FS_PEQ_MORIDIS, FS_CH4_PR}};
    for (int k = 0; k < 3; k++) {
        int henth = cases[k][0], peq = cases[k][1], eos = cases[k][2];
        double a[4], c[4], ta, tc;
        compare(henth, peq, eos, 3600.0, &a[0], &a[1], &a[2], &a[3], &ta);
        compare(henth, peq, eos, 1800.0, &c[0], &c[1], &c[2], &c[3], &tc);
        CHECK_ABS(c[0], 0, 0.015);
        CHECK_ABS(c[1], 0, 5e-4);
        CHECK_ABS(c[2], 0, 5e-4);
        CHECK_ABS(c[3], 0, 1.5e-3);
        CHECK_MSG(c[0] < a[0] / 1.5 && c[1] < a[1] / 1.5, "no first-order convergence to the 0-D model: "
                  "|dT| %.3g -> %.3g, |dS_H| %.3g -> %.3g", a[0], c[0], a[1], c[1]);
        /* the box cooled towards the quadruple point and dissociated */
        CHECK(tc < 281.0 && tc > 273.2);
    }
}

/* The report box (cases/report-10x20-flow.ini: 10 x 20 cells of 1 m3, its material with
 * van Genuchten P_c on the fluid basis and pore compressibility 1e-9 1/Pa, 0.012 kg/s from
 * the edge cell at mid-height), started in AGH at 285.15 K (S_H 0.5, S_G 0.1: the 0-D model
 * has no AqH stage) and run 6 days, short of the quadruple point (day 7.4). With 1e-12 m2
 * the box stays nearly uniform, so its state is that of the 0-D box with the same material
 * producing 0.012/200 kg/s per m3. Held: the hydrate's methane (summary.json inventory, the
 * box average of phi S_H) and, at every step, the pressure of the production cell and of the
 * far corner cell. Tolerances: the far corner within 2e-3 in P (the one-cell run's
 * time-stepping error at dt_max 3600 s is 1.1e-3; measured 7.4e-4); the production cell runs
 * cooler by the heat its outflow carries (cells differ by 0.12 K measured, held < 0.3 K, the
 * issue's uniformity) and its P_eq with it, so it is held to d ln P_eq/dT (<= 0.15 1/K on
 * 275-286 K) x that spread + 2e-3 (measured 1.2e-2); the average hydrate within 2e-3 relative
 * (first order in dt, and the well cell's mobility split differing from the average's;
 * measured -8.5e-4). 2.6 s. */
typedef struct { int n; double t[FS_TEST_NROW], pw[FS_TEST_NROW], pf[FS_TEST_NROW], tw[FS_TEST_NROW], tf[FS_TEST_NROW]; char sw[FS_TEST_NROW][8], sf[FS_TEST_NROW][8]; } rows2;

static void read_hist2(const char *dir, rows2 *r)
{
    char path[1100];
    snprintf(path, sizeof path, "%s/history.csv", dir);
    FILE *f = fopen(path, "r");
    CHECK_MSG(f != NULL, "cannot open %s", path);
    static char line[4096];
    CHECK(fgets(line, sizeof line, f));
    CHECK_HAS(line, "time_s,WELL_pressure_gas_pa,WELL_pressure_aqueous_pa,WELL_temperature_k,WELL_sat_aqueous,"
                    "WELL_sat_gas,WELL_sat_hydrate,WELL_sat_ice,WELL_state,FAR_pressure_gas_pa,FAR_pressure_aqueous_pa,"
                    "FAR_temperature_k");
    r->n = 0;
    while (fgets(line, sizeof line, f) && r->n < FS_TEST_NROW) {
        double d[6];
        int k = r->n;
        if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%7[A-Za-z],%lf,%lf,%lf,%lf,%lf,%lf,%lf,%7[A-Za-z]", &r->t[k],
                   &r->pw[k], &d[0], &r->tw[k], &d[1], &d[2], &d[3], &d[4], r->sw[k], &r->pf[k], &d[5], &r->tf[k], &d[0],
                   &d[1], &d[2], &d[3], r->sf[k]) == 17)
            r->n++;
    }
    fclose(f);
    CHECK(r->n > 10);
}

TEST(fs_box0d_report_box_2d_matches_lumped_model)
{
    char dir[1024], ini[1100], out[4096], text[3072];
    snprintf(dir, sizeof dir, "%s/box2d", t_tmpdir());
    snprintf(ini, sizeof ini, "%s.ini", dir);
    snprintf(text, sizeof text,
             "[run]\nname = box2d\nt_end_d = 6\ndt_init_s = 100\ndt_max_s = 3600\n"
             "[mesh]\nnx = 10\nnz = 20\ndx_m = 1\ndy_m = 1\ndz_m = 1\n"
             "[physics]\nheat = true\nhydrate = equilibrium\nice = on\ngravity_m_s2 = 0\n"
             "[material SAND]\nporosity = %g\npermeability_m2 = 1e-12\npore_compressibility_1_pa = 1e-9\n"
             "grain_density_kg_m3 = %g\ngrain_heat_capacity_j_kg_k = %g\nconductivity_dry_w_m_k = 2.0\n"
             "conductivity_wet_w_m_k = 2.5\nrelperm = power\nrelperm_n = 3\ns_lr = 0.12\ns_gr = 0.02\n"
             "saturation_basis = fluid\ncapillary = vangenuchten\nvg_alpha_1_pa = 8e-5\nvg_m = 0.45\nvg_s_lr = 0.12\n"
             "pc_max_pa = 5e6\nperm_reduction = none\n"
             "[initial]\nstate = AGH\ntemperature_k = 285.15\nsat_hydrate = 0.5\nsat_gas = 0.1\n"
             "[source WELL]\ntype = mass\nrate_kg_s = -0.012\ncell_xyz_m = 0.5 0.5 10.5\n"
             "[monitor WELL]\ncell_xyz_m = 0.5 0.5 10.5\n[monitor FAR]\ncell_xyz_m = 9.5 0.5 19.5\n",
             PHI, RHO_R, C_R);
    t_write_text(ini, text);
    int rc = t_run(out, sizeof out, "%s/flowsim run %s --out %s", getenv("HBSIM_BIN") ? getenv("HBSIM_BIN") : "bin", ini, dir);
    CHECK_MSG(rc == 0, "flowsim run failed (%d):\n%s", rc, out);
    char sum[1100];
    snprintf(sum, sizeof sum, "%s/summary.json", dir);
    fs_test_balance(sum, 3, 1e-9, 1e-8);
    static rows2 r;
    read_hist2(dir, &r);
    box b;
    box_init(&b, FS_HENTH_CONSISTENT, FS_PEQ_CLAPEYRON, FS_CH4_SW91_TAB);
    b.mat.pc = FS_PC_VG;
    b.mat.vg_alpha = 8e-5;
    b.mat.vg_m = 0.45;
    b.mat.vg_slr = 0.12;
    b.mat.pc_max = 5e6;
    b.comp = 1e-9;
    b.rate = -0.012 / 200.0;
    double x[3] = {285.15, 0.1, 0.4};
    /* flowsim's porosity reference is [initial] pressure_pa, absent (0) for an AGH state given
     * by its temperature: phi = phi_0 at P = 0 (the initial inventory below checks it) */
    b.p_ref = 0.0;
    lumped l;
    eval(&b, x, &l);
    const double vol = 200.0;
    CHECK_REL(t_json_num(sum, "production.methane_inventory_kg.hydrate_initial"), l.mh * vol, 1e-6);
    double M[3] = {l.mw, l.mm, l.e}, t = 0, dpw = 0, dpf = 0, dtc = 0;
    for (int i = 0; i < r.n; i++) {
        CHECK_MSG(!strcmp(r.sw[i], "AGH") && !strcmp(r.sf[i], "AGH"), "the box left AGH at %.0f s (%s, %s)", r.t[i], r.sw[i], r.sf[i]);
        advance(&b, M, x, t, r.t[i]);
        t = r.t[i];
        eval(&b, x, &l);
        dpw = fmax(dpw, fabs(r.pw[i] / l.p - 1));
        dpf = fmax(dpf, fabs(r.pf[i] / l.p - 1));
        dtc = fmax(dtc, fabs(r.tw[i] - r.tf[i]));
    }
    double mh_2d = t_json_num(sum, "production.methane_inventory_kg.hydrate_final");
    t_info("2D report box at 6 d: 0-D T %.4f K, P %.4f MPa, S_H %.4f; flowsim hydrate CH4 %.2f kg vs 0-D %.2f kg "
           "(%+.2e); worst |dP|/P well cell %.2e, far cell %.2e; cells differ by <= %.3f K",
           x[0], l.p / 1e6, 1 - x[1] - x[2], mh_2d, l.mh * vol, mh_2d / (l.mh * vol) - 1, dpw, dpf, dtc);
    CHECK(dtc < 0.3);
    CHECK(dpf < 2e-3);
    CHECK(dpw < 0.15 * dtc + 2e-3);
    CHECK_REL(mh_2d, l.mh * vol, 2e-3);
}
