/* test_fs_gsh.c - the gas + hydrate state GsH (flowsim/fs_state.h): its secondary variables
 * and switches in this process, and a closed one-cell box driven from AGH to water
 * exhaustion (GsH) and back to AGH by bin/flowsim, held to the state an independent lumped
 * model gives for the box's conserved totals.
 *
 * The box: 1 m3, porosity 0.3, rigid pores, no capillarity, adiabatic and closed; AGH at
 * 285 K with S_H 0.85, S_G 0.1, S_A 0.05 (15 kg of water outside the hydrate). Leg 1:
 * methane injected at 5e-5 kg/s (enthalpy 5e5 J/kg) for a day: it turns the water into
 * hydrate (AGH, P = P_eq(T) rising as the heat of formation warms the box) until none is
 * left (GsH), then compresses the gas above P_eq. Leg 2, restarted from leg 1's
 * restart.h5: no injection, 100 W of heat for a day: T rises until P_eq(T) passes the gas
 * pressure and the hydrate dissociates into gas and water (AGH). A closed box's state is a
 * function of its totals of water, methane and energy alone (path independent), so each
 * leg's final state must be the one whose accumulation terms equal
 *   M_w = M_w0, M_m = M_m0 + r t_1, E = E_0 + r h t_1 (+ Q t_2),
 * solved here by Newton from accumulation terms restated from docs/physics-flow.md 3.1
 * and 1.3 (not fs_state.c's code; the property laws are flowsim's own fs_props.h, as in
 * tests/flowsim/test_fs_box0d.c). */
#include "tests/testlib.h"
#include "tests/flowsim/test_fs_util.h"
#include "flowsim/fs_model.h"
#include "flowsim/fs_props.h"
#include "flowsim/fs_state.h"
#include "flowsim/fs_sim.h"
#include "flowsim/prop_const.h"
#include "common/scene.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PHI 0.30
#define RHO_R 2600.0
#define C_R 1000.0
#define RATE 5e-5   /* kg/s of methane, leg 1 */
#define H_INJ 5e5   /* J/kg */
#define HEAT 100.0  /* W, leg 2 */
#define DAY 86400.0

/* The box scene; leg 2 swaps the injection for the heater. capillary: "none" or a van
 * Genuchten law (the in-process checks use it for the P_c continuity). */
static void box_scene(char *buf, size_t n, int leg, const char *capillary)
{
    snprintf(buf, n,
             "[run]\nname = gsh-box-%d\nt_end_d = %d\ndt_init_s = 100\ndt_max_s = 3600\n"
             "[mesh]\nnx = 1\nny = 1\nnz = 1\ndx_m = 1\ndy_m = 1\ndz_m = 1\n"
             "[physics]\nheat = true\nhydrate = equilibrium\nice = on\n"
             "[material SAND]\nporosity = %g\npermeability_m2 = 1e-12\npore_compressibility_1_pa = 0\n"
             "grain_density_kg_m3 = %g\ngrain_heat_capacity_j_kg_k = %g\nrelperm = power\nrelperm_n = 3\n"
             "s_lr = 0.12\ns_gr = 0.02\nsaturation_basis = fluid\n%s\nperm_reduction = none\n"
             "[initial]\nstate = AGH\ntemperature_k = 285\nsat_hydrate = 0.85\nsat_gas = 0.1\n"
             "%s"
             "[monitor BOX]\ncell_xyz_m = 0.5 0.5 0.5\n",
             leg, leg, PHI, RHO_R, C_R, capillary,
             leg == 1 ? "[source CH4]\ntype = mass\nrate_kg_s = 5e-5\ncomponent = methane\nenthalpy_j_kg = 5e5\n"
                        "cell_xyz_m = 0.5 0.5 0.5\n"
                      : "[source HEAT]\ntype = heat\nheat_w = 100\ncell_xyz_m = 0.5 0.5 0.5\n");
}

static fs_model *load_model(const char *capillary, cm_scene **sc)
{
    char text[4096], path[1100];
    box_scene(text, sizeof text, 1, capillary);
    snprintf(path, sizeof path, "%s/model.ini", t_tmpdir());
    t_write_text(path, text);
    CHECK_MSG(cm_scene_load(path, sc) == CM_OK, "%s", cm_error_msg());
    fs_model *m = NULL;
    CHECK_MSG(fs_model_from_scene(*sc, &m) == CM_OK, "%s", cm_error_msg());
    return m;
}

static void cellref(const fs_model *m, fs_cellref *cr)
{
    memset(cr, 0, sizeof *cr);
    cr->mat = &m->mat[0];
    cr->t_fixed = 285;
    cr->p_ref = 1e7;
    cr->t_ref = 285;
    cr->phi_ref = m->mat[0].phi0;
    cr->kfac_mech = 1;
    cr->pc_scale = 1;
}

/* ---- lumped accumulation terms of the box (no capillarity, rigid pores) ------------ */

typedef struct { double mw, mm, e, p; } lumped;

/* Methane and water vapour of the gas at (p, t): density, methane enthalpy, fugacity
 * coefficient; the vapour's mass fraction from its mole fraction y. */
static double mass_frac_w(double y)
{
    return y * FS_M_H2O_KG_PER_MOL / (y * FS_M_H2O_KG_PER_MOL + (1 - y) * FS_M_CH4_KG_PER_MOL);
}

/* Per bulk volume (docs/physics-flow.md 3.1): M_w, M_m, E of a cell whose pores hold gas
 * (S_G), hydrate (S_H) and water (S_A) at gas pressure p and temperature t; the vapour mole
 * fraction y_w is p_sat/p over liquid (AGH) or p_sat/p (f_eq/f_G)^(1/N_H) over hydrate
 * without liquid (GsH, docs/physics-flow.md 1.3). */
static void accumulate(const fs_model *m, double p, double t, double sg, double sa, int gsh, lumped *o)
{
    double sh = 1 - sg - sa;
    double rw, hw, mw, rg, hm, mg, fug;
    CHECK_INT(fs_pr_water(p, t, &rw, &hw, &mw), CM_OK);
    CHECK_INT(fs_pr_methane(m, p, t, &rg, &hm, &mg, &fug), CM_OK);
    double ps = fs_pr_psat(t), y = ps / p;
    if (gsh) {
        double peq, d, r2, h2, m2, fug_eq;
        CHECK_INT(fs_pr_hyd_peq(m, t, 0.0, &peq, &d), CM_OK);
        CHECK_INT(fs_pr_methane(m, peq, t, &r2, &h2, &m2, &fug_eq), CM_OK);
        double xhm = fs_pr_hydrate_xm();
        double nh = (1 - xhm) / xhm * FS_M_CH4_KG_PER_MOL / FS_M_H2O_KG_PER_MOL;
        y *= pow(fug_eq * peq / (fug * p), 1.0 / nh);
    }
    double yw = mass_frac_w(y);
    double xmol = fug * (1 - ps / p) * p / fs_pr_henry(t);
    double xm = xmol * FS_M_CH4_KG_PER_MOL / (xmol * FS_M_CH4_KG_PER_MOL + (1 - xmol) * FS_M_H2O_KG_PER_MOL);
    double ha = (1 - xm) * hw + xm * (hm + fs_pr_hsol(t));
    double hg = (1 - yw) * hm + yw * (hw + fs_pr_hvap(t));
    double rh = fs_pr_hydrate_density(), xhm = fs_pr_hydrate_xm();
    double hh = fs_pr_hydrate_enthalpy(m, p, t, hw, hm);
    double uh = m->hyd_enth == FS_HENTH_KAMATH ? hh : hh - p / rh;
    o->p = p;
    o->mw = PHI * (sa * rw * (1 - xm) + sg * rg * yw + sh * rh * (1 - xhm));
    o->mm = PHI * (sa * rw * xm + sg * rg * (1 - yw) + sh * rh * xhm);
    o->e = (1 - PHI) * RHO_R * C_R * (t - 273.15) + PHI * (sa * rw * (ha - p / rw) + sg * rg * (hg - p / rg) + sh * rh * uh);
}

/* AGH: x = (T, S_G, S_A), P = P_eq(T); GsH: x = (P, S_G, T), S_A = 0. */
static void eval(const fs_model *m, int gsh, const double x[3], lumped *o)
{
    if (gsh) { accumulate(m, x[0], x[2], x[1], 0.0, 1, o); return; }
    double p, d;
    CHECK_INT(fs_pr_hyd_peq(m, x[0], 0.0, &p, &d), CM_OK);
    accumulate(m, p, x[0], x[1], x[2], 0, o);
}

/* x with the lumped totals (mw, mm, e): Newton, difference Jacobian, Cramer's rule. */
static void invert(const fs_model *m, int gsh, double x[3], double mw, double mm, double e)
{
    const double sc[3] = {1.0 / 300.0, 1.0 / 30.0, 1.0 / 1e7};
    const double h[3] = {gsh ? 10.0 : 1e-5, 1e-7, gsh ? 1e-5 : 1e-7};
    for (int it = 0; it < 40; it++) {
        lumped l;
        eval(m, gsh, x, &l);
        double r[3] = {(l.mw - mw) * sc[0], (l.mm - mm) * sc[1], (l.e - e) * sc[2]};
        if (fabs(r[0]) + fabs(r[1]) + fabs(r[2]) < 1e-14) return;
        double J[3][3];
        for (int j = 0; j < 3; j++) {
            double xp[3] = {x[0], x[1], x[2]};
            xp[j] += h[j];
            lumped lp;
            eval(m, gsh, xp, &lp);
            J[0][j] = (lp.mw - l.mw) * sc[0] / h[j];
            J[1][j] = (lp.mm - l.mm) * sc[1] / h[j];
            J[2][j] = (lp.e - l.e) * sc[2] / h[j];
        }
#define DET3(A) ((A)[0][0] * ((A)[1][1] * (A)[2][2] - (A)[1][2] * (A)[2][1]) - \
                 (A)[0][1] * ((A)[1][0] * (A)[2][2] - (A)[1][2] * (A)[2][0]) + \
                 (A)[0][2] * ((A)[1][0] * (A)[2][1] - (A)[1][1] * (A)[2][0]))
        double det = DET3(J);
        CHECK(fabs(det) > 0);
        double dx[3];
        for (int k = 0; k < 3; k++) {
            double A[3][3];
            memcpy(A, J, sizeof A);
            for (int i = 0; i < 3; i++) A[i][k] = -r[i];
            dx[k] = DET3(A) / det;
        }
        for (int k = 0; k < 3; k++) x[k] += dx[k];
    }
    CHECK_MSG(0, "lumped box: the state inversion (%s) did not converge", gsh ? "GsH" : "AGH");
}

/* ---- history --------------------------------------------------------------------- */

typedef fs_test_rows rows;
static void read_hist(const char *dir, rows *r) { fs_test_read_box_history(dir, r, 5); }

/* Every history row: saturations sum to 1; AGH on its line P_G = P_eq(T); GsH without
 * water, inside the stability zone P_G >= P_eq(T). Returns the state path ("AGH>GsH"). */
static void check_rows(const fs_model *m, const rows *r, char *path, size_t n)
{
    path[0] = 0;
    const char *prev = "";
    for (int i = 0; i < r->n; i++) {
        double peq, d;
        CHECK_INT(fs_pr_hyd_peq(m, r->T[i], 0.0, &peq, &d), CM_OK);
        CHECK_ABS(r->sa[i] + r->sg[i] + r->sh[i] + r->si[i], 1, 3e-8); /* 8 digits printed */
        if (!strcmp(r->st[i], "AGH")) CHECK_REL(r->p[i], peq, 1e-6);
        else if (!strcmp(r->st[i], "GsH")) {
            CHECK_ABS(r->sa[i], 0, 0);
            CHECK_MSG(r->p[i] >= peq * (1 - 1e-6), "t = %g s: GsH at P_G %.9g Pa below P_eq(T) %.9g Pa", r->t[i], r->p[i], peq);
        } else CHECK_MSG(0, "t = %g s: state %s (the box should be in AGH or GsH)", r->t[i], r->st[i]);
        if (strcmp(r->st[i], prev)) {
            if (path[0]) strncat(path, ">", n - strlen(path) - 1);
            strncat(path, r->st[i], n - strlen(path) - 1);
            prev = r->st[i];
        }
    }
}

/* ---- tests ----------------------------------------------------------------------- */

/* GsH's secondaries against the three-phase state it borders and the equilibrium it
 * implies, and the switches into and out of it (fs_switch), in this process. */
TEST(fs_gsh_secondaries_and_switches)
{
    cm_scene *sc;
    fs_model *m = load_model("capillary = vangenuchten\nvg_alpha_1_pa = 8e-5\nvg_m = 0.45\nvg_s_lr = 0.12\n"
                             "pc_max_pa = 5e6", &sc);
    fs_cellref cr;
    cellref(m, &cr);
    const double t = 287.0;
    double peq, d;
    CHECK_INT(fs_pr_hyd_peq(m, t, 0, &peq, &d), CM_OK);
    /* on the three-phase line GsH and AGH with no water are the same state: every
     * secondary and accumulation term equal (no jump at the switch), P_A = P_G + P_c(dry) */
    double xa[FS_NEQ_MAX] = {0}, xg[FS_NEQ_MAX] = {0};
    xa[0] = 0.2; xa[1] = 0.0; xa[m->eq_e] = t;
    xg[0] = peq; xg[1] = 0.2; xg[m->eq_e] = t;
    fs_sec va, vg;
    CHECK_INT(fs_secondary(m, &cr, FS_AGH, xa, &va), CM_OK);
    CHECK_INT(fs_secondary(m, &cr, FS_GSH, xg, &vg), CM_OK);
    CHECK_REL(vg.p_g, va.p_g, 1e-15);
    CHECK_REL(vg.p_a, va.p_a, 1e-15);
    CHECK(vg.p_a < vg.p_g - 1e6); /* the dry end of the retention curve */
    CHECK_REL(vg.y_mg, va.y_mg, 1e-14);
    for (int q = 0; q < m->neq; q++) CHECK_REL(vg.acc[q], va.acc[q], 1e-13);
    /* inside the stability zone: S_A = 0, saturations sum to 1, and the vapour in
     * equilibrium with hydrate, N_H ln(f_w / p_sat) = -ln(f_CH4 / f_CH4(P_eq)) (the
     * hydrate's chemical potential, docs/physics-flow.md 1.3), below the vapour over water */
    xg[0] = 1.5 * peq;
    CHECK_INT(fs_secondary(m, &cr, FS_GSH, xg, &vg), CM_OK);
    CHECK_ABS(vg.s[FS_A], 0, 0);
    CHECK_ABS(vg.s[FS_A] + vg.s[FS_G] + vg.s[FS_H] + vg.s[FS_I], 1, 1e-15);
    CHECK_REL(vg.s[FS_H], 0.8, 1e-15);
    double rho, h, mu, f_g, f_eq;
    CHECK_INT(fs_pr_methane(m, vg.p_g, t, &rho, &h, &mu, &f_g), CM_OK);
    CHECK_INT(fs_pr_methane(m, peq, t, &rho, &h, &mu, &f_eq), CM_OK);
    double yw = 1 - vg.y_mg, ymol = yw / FS_M_H2O_KG_PER_MOL / (yw / FS_M_H2O_KG_PER_MOL + vg.y_mg / FS_M_CH4_KG_PER_MOL);
    double xhm = fs_pr_hydrate_xm(), nh = (1 - xhm) / xhm * FS_M_CH4_KG_PER_MOL / FS_M_H2O_KG_PER_MOL;
    t_info("N_H %.4f; at 1.5 P_eq the vapour is %.4f of its pressure over water", nh, ymol * vg.p_g / fs_pr_psat(t));
    /* the mole fraction back from the mass fraction at y ~ 1e-4 keeps ~1e-12 of it; the
     * term held is ln(0.95) ~ -0.05 */
    CHECK_ABS(nh * log(ymol * vg.p_g / fs_pr_psat(t)) + log(f_g * vg.p_g / (f_eq * peq)), 0, 1e-9);
    CHECK(ymol * vg.p_g < fs_pr_psat(t));

    int ns;
    double xn[FS_NEQ_MAX];
    fs_sec vn;
    /* AGH whose water is used up -> GsH at the same P and T */
    xa[1] = -1e-4;
    CHECK_INT(fs_secondary(m, &cr, FS_AGH, xa, &va), CM_OK);
    CHECK_INT(fs_switch(m, &cr, FS_AGH, &va, &ns, xn), 1);
    CHECK_INT(ns, FS_GSH);
    CHECK_INT(fs_secondary(m, &cr, ns, xn, &vn), CM_OK);
    CHECK_REL(vn.p_g, va.p_g, 1e-15);
    CHECK_REL(vn.t, t, 1e-15);
    CHECK_ABS(vn.s[FS_G], 0.2, 1e-15);
    /* GsH inside the zone stays; below P_eq it dissociates into AGH at its own pressure */
    xg[0] = 1.01 * peq;
    CHECK_INT(fs_secondary(m, &cr, FS_GSH, xg, &vg), CM_OK);
    CHECK_INT(fs_switch(m, &cr, FS_GSH, &vg, &ns, xn), 0);
    xg[0] = 0.99 * peq;
    CHECK_INT(fs_secondary(m, &cr, FS_GSH, xg, &vg), CM_OK);
    CHECK_INT(fs_switch(m, &cr, FS_GSH, &vg, &ns, xn), 1);
    CHECK_INT(ns, FS_AGH);
    CHECK_INT(fs_secondary(m, &cr, ns, xn, &vn), CM_OK);
    CHECK_REL(vn.p_g, vg.p_g, 1e-9);
    CHECK(vn.s[FS_A] > 0 && vn.t < t);
    /* hydrate used up -> Gas */
    xg[0] = 1.2 * peq; xg[1] = 1.0001;
    CHECK_INT(fs_secondary(m, &cr, FS_GSH, xg, &vg), CM_OK);
    CHECK_INT(fs_switch(m, &cr, FS_GSH, &vg, &ns, xn), 1);
    CHECK_INT(ns, FS_GAS);
    /* gas in the zone whose vapour is at its pressure over water forms hydrate (GsH) from
     * the excess vapour, and the water stays where it was (mass-consistent start) */
    double xgas[FS_NEQ_MAX] = {0};
    xgas[0] = 1.2 * peq; xgas[1] = 1 - mass_frac_w(fs_pr_psat(t) / xgas[0]); xgas[m->eq_e] = t;
    fs_sec v0;
    CHECK_INT(fs_secondary(m, &cr, FS_GAS, xgas, &v0), CM_OK);
    CHECK_INT(fs_switch(m, &cr, FS_GAS, &v0, &ns, xn), 1);
    CHECK_INT(ns, FS_GSH);
    CHECK_INT(fs_secondary(m, &cr, ns, xn, &vn), CM_OK);
    t_info("Gas -> GsH: S_H %.3g from the excess vapour", vn.s[FS_H]);
    CHECK(vn.s[FS_H] > 0 && vn.s[FS_H] < 1e-4);
    CHECK_REL(vn.acc[FS_EQ_W], v0.acc[FS_EQ_W], 1e-4); /* equal to first order in S_H */
    /* below the quadruple point: GsH outside the zone -> IGH (ice, not water); IGH whose
     * ice is used up -> GsH */
    const double tc = 270.0;
    double peqc;
    CHECK_INT(fs_pr_hyd_peq(m, tc, 0, &peqc, &d), CM_OK);
    xg[0] = 0.99 * peqc; xg[1] = 0.2; xg[m->eq_e] = tc;
    CHECK_INT(fs_secondary(m, &cr, FS_GSH, xg, &vg), CM_OK);
    CHECK_INT(fs_switch(m, &cr, FS_GSH, &vg, &ns, xn), 1);
    CHECK_INT(ns, FS_IGH);
    double xi[FS_NEQ_MAX] = {0};
    xi[0] = 0.2; xi[1] = -1e-4; xi[m->eq_e] = tc;
    fs_sec vi;
    CHECK_INT(fs_secondary(m, &cr, FS_IGH, xi, &vi), CM_OK);
    CHECK_INT(fs_switch(m, &cr, FS_IGH, &vi, &ns, xn), 1);
    CHECK_INT(ns, FS_GSH);
    CHECK_INT(fs_secondary(m, &cr, ns, xn, &vn), CM_OK);
    CHECK_REL(vn.p_g, vi.p_g, 1e-15);
    /* the name and its code: appended after the eleven T+H states */
    CHECK_INT(fs_state_from_name("GsH"), 11);
    CHECK(!strcmp(fs_state_name(FS_GSH), "GsH"));
    CHECK_INT(FS_NSTATES, 12);
    fs_model_free(m);
    cm_scene_free(sc);
}

/* The closed box through AGH -> GsH (leg 1) and GsH -> AGH (leg 2, restarted). */
TEST(fs_gsh_closed_box_agh_gsh_agh_conserves)
{
    cm_scene *sc;
    fs_model *m = load_model("capillary = none", &sc);
    char text[4096], ini[1100], dir1[1100], dir2[1100], sum[1200], path[128], out[4096];
    static rows r;
    /* totals at the start: AGH at 285 K, S_G 0.1, S_A 0.05 */
    double x[3] = {285.0, 0.1, 0.05};
    lumped l0;
    eval(m, 0, x, &l0);

    /* leg 1 */
    box_scene(text, sizeof text, 1, "capillary = none");
    snprintf(ini, sizeof ini, "%s/leg1.ini", t_tmpdir());
    snprintf(dir1, sizeof dir1, "%s/leg1", t_tmpdir());
    t_write_text(ini, text);
    int rc = t_run(out, sizeof out, "%s/flowsim run %s --out %s --quiet", t_bin(), ini, dir1);
    CHECK_MSG(rc == 0, "flowsim leg 1 failed (%d):\n%s", rc, out);
    snprintf(sum, sizeof sum, "%s/summary.json", dir1);
    fs_test_balance(sum, 3, 1e-9, 1e-8);
    read_hist(dir1, &r);
    check_rows(m, &r, path, sizeof path);
    t_info("leg 1 states %s", path);
    CHECK_MSG(!strcmp(path, "AGH>GsH"), "leg 1 visited %s", path);
    CHECK(!strcmp(t_json_str(sum, "results.BOX_state"), "GsH"));
    double g[3] = {1.5e7, 0.09, 289.0};
    invert(m, 1, g, l0.mw, l0.mm + RATE * DAY, l0.e + RATE * H_INJ * DAY);
    double p1 = t_json_num(sum, "results.BOX_pressure_gas_pa"), t1 = t_json_num(sum, "results.BOX_temperature_k");
    double sh1 = t_json_num(sum, "results.BOX_sat_hydrate");
    t_info("leg 1 end: lumped P %.8g Pa, T %.7f K, S_H %.8f; flowsim - lumped: P %.2e relative, T %.2e K, S_H %.2e", g[0],
           g[2], 1 - g[1], p1 / g[0] - 1, t1 - g[2], sh1 - (1 - g[1]));
    /* tolerances: flowsim's totals agree with the lumped ones to its cumulative balance
     * (held <= 1e-8 relative above), which bounds the state's error at ~1e-8 in P and S_H
     * and ~1e-7 K in T (1e-8 of ~3e7 J/m3 over ~2.4e6 J/(m3 K)); measured 6e-9, 5e-8 K,
     * 2e-10 (leg 1), 2e-9, 1e-8 K, 8e-10 (leg 2). The vapour alone moves S_H by ~1e-5. */
    CHECK_REL(p1, g[0], 1e-7);
    CHECK_ABS(t1, g[2], 1e-6);
    CHECK_ABS(sh1, 1 - g[1], 1e-8);
    double peq1, d;
    CHECK_INT(fs_pr_hyd_peq(m, t1, 0, &peq1, &d), CM_OK);
    CHECK(p1 > 1.1 * peq1); /* the leg ends well inside the zone, not at its edge */

    /* leg 2: the heater, from leg 1's restart file */
    box_scene(text, sizeof text, 2, "capillary = none");
    snprintf(ini, sizeof ini, "%s/leg2.ini", t_tmpdir());
    snprintf(dir2, sizeof dir2, "%s/leg2", t_tmpdir());
    t_write_text(ini, text);
    rc = t_run(out, sizeof out, "%s/flowsim run %s --out %s --restart %s/restart.h5 --quiet", t_bin(), ini, dir2, dir1);
    CHECK_MSG(rc == 0, "flowsim leg 2 failed (%d):\n%s", rc, out);
    snprintf(sum, sizeof sum, "%s/summary.json", dir2);
    fs_test_balance(sum, 3, 1e-9, 1e-8);
    read_hist(dir2, &r);
    check_rows(m, &r, path, sizeof path);
    t_info("leg 2 states %s", path);
    CHECK_MSG(!strcmp(path, "GsH>AGH"), "leg 2 visited %s", path);
    double a[3] = {t1 + 2, 0.09, 0.01};
    invert(m, 0, a, l0.mw, l0.mm + RATE * DAY, l0.e + RATE * H_INJ * DAY + HEAT * DAY);
    lumped l2;
    eval(m, 0, a, &l2);
    double p2 = t_json_num(sum, "results.BOX_pressure_gas_pa"), t2 = t_json_num(sum, "results.BOX_temperature_k");
    double sh2 = t_json_num(sum, "results.BOX_sat_hydrate");
    t_info("leg 2 end: lumped P %.8g Pa, T %.7f K, S_H %.8f, S_A %.6f; flowsim - lumped: P %.2e relative, T %.2e K, "
           "S_H %.2e", l2.p, a[0], 1 - a[1] - a[2], a[2], p2 / l2.p - 1, t2 - a[0], sh2 - (1 - a[1] - a[2]));
    CHECK(a[2] > 1e-3); /* water again */
    CHECK_REL(p2, l2.p, 1e-7);
    CHECK_ABS(t2, a[0], 1e-6);
    CHECK_ABS(sh2, 1 - a[1] - a[2], 1e-8);
    fs_model_free(m);
    cm_scene_free(sc);
}

/* A GsH initial state as a scene states it: sat_hydrate alone (sat_gas follows), the cell
 * then holds gas and hydrate at the given P and T; a sat_gas that leaves room for water is
 * refused naming the key (exit 2 class: CM_ERR_INPUT). */
TEST(fs_gsh_initial_state_read_and_refused)
{
    static const char *const fmt =
        "[run]\nname = gsh-init\nt_end_s = 1\n"
        "[mesh]\nnx = 1\nny = 1\nnz = 1\ndx_m = 1\ndy_m = 1\ndz_m = 1\n"
        "[physics]\nheat = true\nhydrate = equilibrium\n"
        "[material SAND]\nporosity = 0.3\npermeability_m2 = 1e-12\ncapillary = none\n"
        "[initial]\nstate = GsH\npressure_pa = 2e7\ntemperature_k = 287\nsat_hydrate = 0.8\n%s";
    char text[2048], path[1100];
    snprintf(text, sizeof text, fmt, "");
    snprintf(path, sizeof path, "%s/good.ini", t_tmpdir());
    t_write_text(path, text);
    cm_scene *sc;
    CHECK_MSG(cm_scene_load(path, &sc) == CM_OK, "%s", cm_error_msg());
    fs_model *m = NULL;
    CHECK_MSG(fs_model_from_scene(sc, &m) == CM_OK, "%s", cm_error_msg());
    fs_sim *s = NULL;
    CHECK_MSG(fs_sim_create(m, &s) == CM_OK && fs_sim_init(s) == CM_OK, "%s", cm_error_msg());
    const fs_sec *v = fs_sim_sec(s, 0);
    CHECK_INT(fs_sim_cell_state(s, 0), FS_GSH);
    CHECK_REL(v->p_g, 2e7, 1e-15);
    CHECK_REL(v->t, 287, 1e-15);
    CHECK_ABS(v->s[FS_A], 0, 0);
    CHECK_REL(v->s[FS_G], 0.2, 1e-14);
    fs_sim_free(s);
    fs_model_free(m);
    cm_scene_free(sc);
    snprintf(text, sizeof text, fmt, "sat_gas = 0.1\n");
    snprintf(path, sizeof path, "%s/bad.ini", t_tmpdir());
    t_write_text(path, text);
    CHECK_MSG(cm_scene_load(path, &sc) == CM_OK, "%s", cm_error_msg());
    m = NULL;
    CHECK_INT(fs_model_from_scene(sc, &m), CM_ERR_INPUT);
    t_info("%s", cm_error_msg());
    CHECK_HAS(cm_error_msg(), "sat_gas");
    CHECK_HAS(cm_error_msg(), "1 - sat_hydrate");
    cm_scene_free(sc);
}
