/* test_fs_deposit.c - layered oceanic deposits and wells (fs_initial, fs_well, fs_production):
 * per-region initial states against an independent hydrostatic integral; the phase-state
 * checks of the initial state (hydrate outside the stability zone, free gas inside it, an
 * uncovered cell: exit 2 with the cell named); a deposit without a well stays at rest; the
 * methane and water accounts of a producing deposit close; a bhp well in a confined
 * aquifer against the steady radial (Thiem) rate; a rate well delivers its rate. */
#include "tests/testlib.h"
#include "tests/flowsim/test_fs_util.h"
#include "flowsim/fs_model.h"
#include "flowsim/fs_props.h"
#include "flowsim/fs_sim.h"
#include "common/scene.h"
#include "common/status.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char out[1 << 16];

/* A small deposit column in r-z: mesh z 0..80 m (underburden 0-30, hydrate layer 30-50,
 * overburden 50-80), seafloor 270 m above the mesh top under 1000 m of sea water, 4 degC
 * and 0.03 K/m; `extra` is appended (regions, wells, boundaries). nr rings to 200 m. */
static void deposit_scene(char *buf, size_t n, int nr, const char *t_end_d, const char *hl_depths,
                          const char *extra)
{
    snprintf(buf, n,
        "[run]\nname = deposit\nt_end_d = %s\ndt_init_s = 10\ndt_max_s = 864000\n\n"
        "[mesh]\ngeometry = rz\nnx = %d\norigin_x_m = 0.1\nlength_x_m = 199.9\ngrowth_x = 1.5\n"
        "nz = 8\ndz_m = 15 10 5 5 5 5 15 20\n\n"
        "[physics]\nheat = true\nhydrate = equilibrium\ngravity_m_s2 = 9.81\n\n"
        "[material BURDEN]\nporosity = 0.3\npermeability_m2 = 1e-17\npore_compressibility_1_pa = 1e-9\n"
        "conductivity_dry_w_m_k = 2.0\nconductivity_wet_w_m_k = 2.0\n\n"
        "[material HL]\nregion_m = 0 1000 -1 1 30 50\nporosity = 0.3\npermeability_m2 = 1e-12\n"
        "pore_compressibility_1_pa = 1e-9\nconductivity_dry_w_m_k = 2.0\nconductivity_wet_w_m_k = 2.0\n"
        "relperm = stone\nrelperm_n = 3.572\ns_lr = 0.25\ns_gr = 0.02\n\n"
        "[initial]\nwater_depth_m = 1000\nseafloor_temperature_degC = 4\ngeothermal_k_per_m = 0.03\n"
        "seafloor_z_m = 350\n\n"
        "[initial SEDIMENT]\nstate = Aqu\n\n"
        "[initial HL]\ndepth_below_seafloor_m = %s\nstate = AqH\nsat_hydrate = 0.6\n\n"
        "%s\n", t_end_d, nr, hl_depths, extra);
}

static void write_scene(const char *tag, const char *text, char *path, size_t n)
{
    snprintf(path, n, "%s/%s.ini", t_tmpdir(), tag);
    t_write_text(path, text);
}

static fs_model *load_model(const char *path, cm_scene **sc)
{
    CHECK_MSG(cm_scene_load(path, sc) == CM_OK, "%s", cm_error_msg());
    fs_model *m = NULL;
    CHECK_MSG(fs_model_from_scene(*sc, &m) == CM_OK, "%s", cm_error_msg());
    return m;
}

/* Hydrostatic pressure at depth d below the seafloor, integrated independently of the
 * simulator's discrete column: RK2 (midpoint) steps of 0.05 m of dP/dz = rho_w(P, T(z)) g
 * with IF97 water (fs_pr_water) along the geotherm. */
static double p_hydro(double p_sf, double t_sf, double grad, double d)
{
    int ns = (int)ceil(d / 0.05);
    double h = d / ns, p = p_sf, rho, hh, mu;
    for (int i = 0; i < ns; i++) {
        double z = i * h;
        fs_pr_water(p, t_sf + grad * z, &rho, &hh, &mu);
        double pm = p + 0.5 * h * rho * 9.81;
        fs_pr_water(pm, t_sf + grad * (z + 0.5 * h), &rho, &hh, &mu);
        p += h * rho * 9.81;
    }
    return p;
}

TEST(fs_deposit_layered_initial_states)
{
    char text[8192], path[1024];
    /* a LENS region (box) later in the file overrides part of the hydrate layer */
    deposit_scene(text, sizeof text, 6, "1", "300 320",
                  "[initial LENS]\nregion_m = 0 10 -1 1 35 45\nstate = AqH\nsat_hydrate = 0.3\n");
    write_scene("layers", text, path, sizeof path);
    cm_scene *sc;
    fs_model *m = load_model(path, &sc);
    fs_sim *s = NULL;
    CHECK_MSG(fs_sim_create(m, &s) == CM_OK && fs_sim_init(s) == CM_OK, "%s", cm_error_msg());
    const double *ctr = cm_mesh_centers(m->mesh);
    const double p_sf = 101325.0 + 1025.0 * 9.81 * 1000.0, t_sf = 277.15;
    double worst_p = 0;
    int n_hl = 0, n_lens = 0;
    for (int c = 0; c < m->n_cells; c++) {
        const fs_sec *v = fs_sim_sec(s, c);
        double r = ctr[3 * c], z = ctr[3 * c + 2], d = 350.0 - z;
        int in_hl = z > 30 && z < 50, in_lens = in_hl && r < 10 && z > 35 && z < 45;
        CHECK_INT(fs_sim_cell_state(s, c), in_hl ? 4 /* FS_AQH */ : 1 /* FS_AQU */);
        CHECK_ABS(v->s[FS_H], in_lens ? 0.3 : in_hl ? 0.6 : 0.0, 1e-15);
        CHECK_ABS(v->s[FS_A], in_lens ? 0.7 : in_hl ? 0.4 : 1.0, 1e-15);
        n_hl += in_hl;
        n_lens += in_lens;
        CHECK_ABS(v->t, t_sf + 0.03 * d, 1e-9);
        /* discrete column against the fine integral: they differ by the density change
         * over a cell times its height (< 0.05 kg/m3 x 10 m x g ~ 5 Pa), < 1e-6 relative */
        double pe = p_hydro(p_sf, t_sf, 0.03, d), e = fabs(v->p_a - pe) / pe;
        if (e > worst_p) worst_p = e;
    }
    t_info("hydrostatic column: worst |P - P_hydro| / P_hydro = %.3g over %d cells (%d in the layer, %d in the lens)",
           worst_p, m->n_cells, n_hl, n_lens);
    CHECK(worst_p < 1e-6);
    CHECK(n_hl == 6 * 3 && n_lens == 2); /* layer cells centred at z 32.5, 37.5, 42.5; the lens in the first ring */
    fs_sim_free(s);
    fs_model_free(m);
    cm_scene_free(sc);
}

/* flowsim check on the scene: exit code, message in out. */
static int check_scene(const char *tag, const char *text)
{
    char path[1024];
    write_scene(tag, text, path, sizeof path);
    return t_run(out, sizeof out, "%s/flowsim check %s", t_bin(), path);
}

TEST(fs_deposit_initial_state_checks)
{
    char text[8192];
    /* hydrate 480-500 m below the seafloor: T = 18.7 degC, P_eq(T) ~ 20 MPa > P ~ 15 MPa */
    deposit_scene(text, sizeof text, 4, "1", "300 320",
                  "[initial DEEP]\nz_top_m = 10\nz_bottom_m = 0\nstate = AqH\nsat_hydrate = 0.5\n");
    char *deep = strstr(text, "seafloor_z_m = 350");
    CHECK(deep);
    memcpy(deep, "seafloor_z_m = 530", 18); /* the whole column 180 m deeper */
    int rc = check_scene("deep", text);
    CHECK_INT(rc, 2);
    CHECK_HAS(out, "[initial DEEP]");
    CHECK_HAS(out, "cell 0 (r = ");
    CHECK_HAS(out, "outside the hydrate stability zone: P_eq(T) = ");
    /* free gas inside the stability zone */
    deposit_scene(text, sizeof text, 4, "1", "300 320",
                  "[initial GAS]\nz_top_m = 80\nz_bottom_m = 70\nstate = AqG\nsat_gas = 0.2\n");
    rc = check_scene("gas", text);
    CHECK_INT(rc, 2);
    CHECK_HAS(out, "[initial GAS]");
    CHECK_HAS(out, "inside the hydrate stability zone");
    /* a cell no section covers */
    deposit_scene(text, sizeof text, 4, "1", "300 320", "");
    char *sed = strstr(text, "[initial SEDIMENT]\nstate = Aqu\n");
    CHECK(sed);
    snprintf(sed, (size_t)(text + sizeof text - sed), "[initial SEDIMENT]\nstate = Aqu\nz_bottom_m = 20\nz_top_m = 80\n\n"
             "[initial HL]\ndepth_below_seafloor_m = 300 320\nstate = AqH\nsat_hydrate = 0.6\n");
    rc = check_scene("cover", text);
    CHECK_INT(rc, 2);
    CHECK_HAS(out, "cell 0 (centre");
    CHECK_HAS(out, "is in no [initial] section");
    /* the same scene as the first, shallow: accepted */
    deposit_scene(text, sizeof text, 4, "1", "300 320", "");
    CHECK_INT(check_scene("ok", text), 0);
}

/* Column of history.csv (by name) at its first and last row. */
static void hist_ends(const char *dir, const char *col, double *first, double *last, int *rows)
{
    char path[1100];
    snprintf(path, sizeof path, "%s/history.csv", dir);
    FILE *f = fopen(path, "r");
    CHECK_MSG(f != NULL, "cannot open %s", path);
    static char line[1 << 15];
    CHECK(fgets(line, sizeof line, f));
    line[strcspn(line, "\r\n")] = 0;
    int ic = -1, k = 0;
    for (char *tok = strtok(line, ","); tok; tok = strtok(NULL, ","), k++) if (!strcmp(tok, col)) ic = k;
    CHECK_MSG(ic > 0, "%s: no column %s", path, col);
    *rows = 0;
    while (fgets(line, sizeof line, f)) {
        k = 0;
        for (char *tok = strtok(line, ","); tok; tok = strtok(NULL, ","), k++)
            if (k == ic) { double v = strtod(tok, NULL); if (*rows == 0) *first = v; *last = v; }
        (*rows)++;
    }
    fclose(f);
    CHECK(*rows > 0);
}

static void run_dir(const char *tag, const char *text, char *dir, size_t n)
{
    char path[1024];
    write_scene(tag, text, path, sizeof path);
    snprintf(dir, n, "%s/%s", t_tmpdir(), tag);
    int rc = t_run(out, sizeof out, "%s/flowsim run %s --out %s --quiet", t_bin(), path, dir);
    CHECK_MSG(rc == 0, "flowsim exit %d:\n%s", rc, out);
}

TEST(fs_deposit_at_rest_without_a_well)
{
    /* top and bottom faces hold the initial state; 200 days in steps up to 10 days. The
     * start is the discrete hydrostatic state, so the flow residual is round-off and P stays;
     * the conductivities are equal in every layer, so the linear geotherm is steady too. */
    char text[8192], dir[1024], sum[1100];
    deposit_scene(text, sizeof text, 4, "200", "300 320",
                  "[boundary TOP]\nface = zmax\nstate = initial\n\n[boundary BOTTOM]\nface = zmin\nstate = initial\n\n"
                  "[monitor OVER]\ncell_xyz_m = 0.5 0 77\n\n[monitor HL]\ncell_xyz_m = 0.5 0 40\n\n"
                  "[monitor UNDER]\ncell_xyz_m = 0.5 0 3\n");
    run_dir("rest", text, dir, sizeof dir);
    static const char *const cols[] = {"OVER_pressure_aqueous_pa", "HL_pressure_aqueous_pa", "UNDER_pressure_aqueous_pa"};
    for (int i = 0; i < 3; i++) {
        double a, b;
        int rows;
        hist_ends(dir, cols[i], &a, &b, &rows);
        t_info("%s: %.10g -> %.10g Pa over %d steps (%.2g relative)", cols[i], a, b, rows, fabs(b - a) / a);
        CHECK_REL(b, a, 1e-6);
    }
    double a, b;
    int rows;
    hist_ends(dir, "HL_temperature_k", &a, &b, &rows);
    CHECK_ABS(b, a, 1e-6);
    snprintf(sum, sizeof sum, "%s/summary.json", dir);
    double w0 = t_json_num(sum, "water_inventory_kg.initial");
    double wb = t_json_num(sum, "water_inventory_kg.net_inflow_boundaries");
    t_info("water through the faces over 200 days: %.3g kg of %.6g kg", wb, w0);
    CHECK(fabs(wb) < 1e-9 * w0);
}

TEST(fs_deposit_production_accounts_close)
{
    /* the layer produced for 60 days through a well at 3 MPa at the top of the layer: the
     * methane account (hydrate, gas, dissolved; produced; boundaries) closes to the balance
     * tolerance (per step 1e-9 of the inventory scale, ~30 steps: 1e-8), and the
     * history's rates integrate to the summary's cumulatives */
    char text[8192], dir[1024], sum[1100];
    deposit_scene(text, sizeof text, 8, "60", "300 320",
                  "[boundary TOP]\nface = zmax\nstate = initial\n\n[boundary BOTTOM]\nface = zmin\nstate = initial\n\n"
                  "[well W]\nz_top_m = 50\nz_bottom_m = 30\ncontrol = bhp\nbhp_pa = 3e6\n\n"
                  "[monitor WELL]\ncell_xyz_m = 0.15 0 40\n");
    run_dir("prod", text, dir, sizeof dir);
    snprintf(sum, sizeof sum, "%s/summary.json", dir);
    double vp = t_json_num(sum, "production.methane_produced_cum_kg");
    double vr = t_json_num(sum, "production.methane_released_cum_kg");
    double mw = t_json_num(sum, "production.water_produced_cum_kg");
    double clo = t_json_num(sum, "methane_inventory_kg.closure_rel");
    double h0 = t_json_num(sum, "methane_inventory_kg.hydrate_initial");
    double h1 = t_json_num(sum, "methane_inventory_kg.hydrate_final");
    double wclo = t_json_num(sum, "water_inventory_kg.closure_rel");
    t_info("V_P %.6g kg, V_R %.6g kg, M_W %.6g kg; methane closure %.3g, water closure %.3g", vp, vr, mw, clo, wclo);
    CHECK(vp > 0 && vr > 0 && mw > 0);
    CHECK_ABS(clo, 0, 1e-8);
    CHECK_ABS(wclo, 0, 1e-8);
    CHECK_ABS(vr, h0 - h1, 1e-9 * h0); /* the summary's 10 digits of h0 */
    /* sum of rate x dt over the history rows against the cumulative (10 digits written) */
    char path[1100];
    snprintf(path, sizeof path, "%s/history.csv", dir);
    FILE *f = fopen(path, "r");
    CHECK(f);
    static char line[1 << 15];
    CHECK(fgets(line, sizeof line, f));
    int it = -1, iq = -1, k = 0;
    for (char *tok = strtok(line, ",\r\n"); tok; tok = strtok(NULL, ",\r\n"), k++) {
        if (!strcmp(tok, "time_s")) it = k;
        if (!strcmp(tok, "W_methane_rate_kg_s")) iq = k;
    }
    CHECK(it == 0 && iq > 0);
    double t_prev = 0, integral = 0;
    while (fgets(line, sizeof line, f)) {
        double t = 0, q = 0;
        k = 0;
        for (char *tok = strtok(line, ",\r\n"); tok; tok = strtok(NULL, ",\r\n"), k++) {
            if (k == it) t = strtod(tok, NULL);
            if (k == iq) q = strtod(tok, NULL);
        }
        integral += q * (t - t_prev);
        t_prev = t;
    }
    fclose(f);
    CHECK_REL(integral, vp, 1e-8);
    CHECK_REL(t_json_num(sum, "wells.W.methane_produced_cum_kg"), vp, 1e-12);
}

TEST(fs_deposit_inventory_closes_within_the_balance_tolerance)
{
    /* The conservation law the balance tolerance stands for: over a whole run, the change of
     * each inventory minus its net inflow (production, boundaries) stays within the scene's
     * balance_tol_rel of the inventory scale, however many sub-steps it takes; and so does
     * every step's own balance. The producing layer of fs_deposit_production_accounts_close,
     * 60 days in steps of at most 1 day (73 steps), at two tolerances. Newton enforced the
     * tolerance only per step before, on a larger scale than the one reported, and the
     * steps' errors, one sign while the layer depletes, added up: methane closure -2.26e-9
     * with balance_tol_rel = 1e-9 (worst step 1.15e-9), water 1.64e-10 with 1e-10 (session-8
     * binaries). Both closures relative to the initial inventory, which here is the balance
     * scale (the production account, fs_production.h, and flowsim's balance_cumulative_rel,
     * fs_sim.c balance_scale). */
    static const char *const tols[] = {"1e-9", "1e-10"};
    for (int i = 0; i < 2; i++) {
        char text[8192], extra[1024], dir[1024], sum[1100], tag[32];
        snprintf(extra, sizeof extra,
                 "[boundary TOP]\nface = zmax\nstate = initial\n\n[boundary BOTTOM]\nface = zmin\nstate = initial\n\n"
                 "[well W]\nz_top_m = 50\nz_bottom_m = 30\ncontrol = bhp\nbhp_pa = 3e6\n\n"
                 "[solver]\nbalance_tol_rel = %s\n", tols[i]);
        deposit_scene(text, sizeof text, 8, "60", "300 320", extra);
        char *dm = strstr(text, "dt_max_s = 864000");
        CHECK(dm != NULL);
        if (dm) memcpy(dm, "dt_max_s =  86400", 17); /* 1 day, the same length of text */
        snprintf(tag, sizeof tag, "closure_%d", i);
        run_dir(tag, text, dir, sizeof dir);
        snprintf(sum, sizeof sum, "%s/summary.json", dir);
        double tol = atof(tols[i]);
        double cm = t_json_num(sum, "production.methane_inventory_kg.closure_rel");
        double cw = t_json_num(sum, "production.water_inventory_kg.closure_rel");
        t_info("balance_tol_rel %s, %g steps: closure methane %.3g, water %.3g; cumulative balance %.3g %.3g %.3g; "
               "worst step %.3g %.3g %.3g", tols[i], t_json_num(sum, "counts.steps"), cm, cw,
               t_json_num(sum, "balance_cumulative_rel.water"), t_json_num(sum, "balance_cumulative_rel.methane"),
               t_json_num(sum, "balance_cumulative_rel.energy"), t_json_num(sum, "balance_rel.water"),
               t_json_num(sum, "balance_rel.methane"), t_json_num(sum, "balance_rel.energy"));
        CHECK(t_json_num(sum, "production.methane_produced_cum_kg") > 0);
        CHECK_ABS(cm, 0, tol);
        CHECK_ABS(cw, 0, tol);
        static const char *const eq[] = {"water", "methane", "energy"};
        for (int k = 0; k < 3; k++) {
            char key[64];
            snprintf(key, sizeof key, "balance_cumulative_rel.%s", eq[k]);
            CHECK_ABS(t_json_num(sum, key), 0, tol);
            snprintf(key, sizeof key, "balance_rel.%s", eq[k]);
            CHECK_ABS(t_json_num(sum, key), 0, tol);
        }
    }
}

TEST(fs_deposit_well_thiem_steady_rate)
{
    /* Confined aquifer ring 0.1-100 m, 10 m thick, single-phase water, isothermal 20 degC,
     * no gravity; the outer face held at 10 MPa, the well at 9 MPa. At steady state
     * (diffusivity k/(mu phi c_t) ~ 2 m2/s: 100 m in ~1e4 s; run 2e6 s)
     *   q = 2 pi k h / ln(r_e/r_w) * integral_{P_w}^{P_e} rho/mu dP   (Thiem 1906),
     * the integral by Simpson over IF97 rho/mu (nearly linear in P: error < 1e-10).
     * The discrete rate differs by the IFD conductance error of the rings: the well index
     * is exact (Thiem from r_w to r_c1), each ring connection has 2 pi r_f h / (r_c2 - r_c1)
     * instead of 2 pi h / ln(r_c2/r_c1), the outer half cell (r_e - r_cN)/r_e instead of
     * ln(r_e/r_cN). That relative error, e_geo, is computed here from the mesh edges; the
     * upstream weighting of the mobility adds < 1e-4 (rho/mu changes by ~5e-4 over 1 MPa,
     * one cell's share of it). Tolerance: 2 e_geo + 2e-4. */
    for (int pass = 0; pass < 2; pass++) {
        int nr = pass == 0 ? 40 : 80;
        double g = pass == 0 ? 1.2 : 1.095;
        char text[4096], dir[1024], sum[1100], tag[32];
        snprintf(tag, sizeof tag, "thiem%d", nr);
        snprintf(text, sizeof text,
            "[run]\nname = thiem\nt_end_s = 2e6\ndt_init_s = 1\ndt_max_s = 2e5\n\n"
            "[mesh]\ngeometry = rz\nnx = %d\norigin_x_m = 0.1\nlength_x_m = 99.9\ngrowth_x = %.17g\ndz_m = 10\n\n"
            "[physics]\nheat = false\nhydrate = none\n\n"
            "[material AQ]\nporosity = 0.3\npermeability_m2 = 1e-12\npore_compressibility_1_pa = 1e-9\n\n"
            "[initial]\nstate = Aqu\npressure_pa = 10e6\ntemperature_degC = 20\n\n"
            "[boundary OUTER]\nface = xmax\nstate = Aqu\npressure_pa = 10e6\ntemperature_degC = 20\n\n"
            "[well W]\ncontrol = bhp\nbhp_pa = 9e6\n", nr, g);
        run_dir(tag, text, dir, sizeof dir);
        snprintf(sum, sizeof sum, "%s/summary.json", dir);
        double q = t_json_num(sum, "wells.W.water_rate_final_kg_s");
        /* the mesh's ring edges, as common/mesh.c builds them (length + growth) */
        char path[1024];
        cm_scene *sc;
        snprintf(path, sizeof path, "%s/%s.ini", t_tmpdir(), tag);
        fs_model *m = load_model(path, &sc);
        const double *e = cm_mesh_edges(m->mesh, 0);
        double rw = e[0], re = e[nr], lnx = log(re / rw), rd = log(0.5 * (e[0] + e[1]) / rw);
        for (int i = 0; i + 1 < nr; i++) rd += (0.5 * (e[i + 1] + e[i + 2]) - 0.5 * (e[i] + e[i + 1])) / e[i + 1];
        rd += (re - 0.5 * (e[nr - 1] + e[nr])) / re;
        double e_geo = fabs(lnx / rd - 1);
        fs_model_free(m);
        cm_scene_free(sc);
        double integ = 0, rho, h, mu;
        for (int k = 0; k <= 8; k++) {
            double p = 9e6 + 1e6 * k / 8.0, wgt = (k == 0 || k == 8) ? 1 : (k % 2 ? 4 : 2);
            fs_pr_water(p, 293.15, &rho, &h, &mu);
            integ += wgt * rho / mu;
        }
        integ *= 1e6 / 8.0 / 3.0;
        double q_thiem = 2 * M_PI * 1e-12 * 10.0 / lnx * integ;
        t_info("%d rings: q = %.8g kg/s, Thiem %.8g kg/s, relative difference %.3g (mesh conductance error %.3g)",
               nr, q, q_thiem, fabs(q / q_thiem - 1), e_geo);
        CHECK(e_geo < 5e-3);
        CHECK_REL(q, q_thiem, 2 * e_geo + 2e-4);
        fs_test_balance(sum, 1, 1e-9, 1e-8);
    }
}

TEST(fs_deposit_rate_well_delivers_its_rate)
{
    /* two layers (1e-12 and 1e-13 m2) open to one rate well producing 2 kg/s of water; the
     * split follows the mobility, the total is the rate to round-off */
    char text[4096], dir[1024], sum[1100];
    snprintf(text, sizeof text,
        "[run]\nname = rate\nt_end_d = 2\ndt_init_s = 10\ndt_max_s = 43200\n\n"
        "[mesh]\ngeometry = rz\nnx = 20\norigin_x_m = 0.1\nlength_x_m = 199.9\ngrowth_x = 1.3\nnz = 2\ndz_m = 5\n\n"
        "[physics]\nheat = false\nhydrate = none\n\n"
        "[material TIGHT]\nporosity = 0.3\npermeability_m2 = 1e-13\npore_compressibility_1_pa = 1e-9\n\n"
        "[material SAND]\nregion_m = 0 1000 -1 1 5 10\nporosity = 0.3\npermeability_m2 = 1e-12\npore_compressibility_1_pa = 1e-9\n\n"
        "[initial]\nstate = Aqu\npressure_pa = 10e6\ntemperature_degC = 20\n\n"
        "[well W]\ncontrol = rate\nrate_kg_s = 2\n");
    run_dir("rate", text, dir, sizeof dir);
    snprintf(sum, sizeof sum, "%s/summary.json", dir);
    CHECK_REL(t_json_num(sum, "wells.W.water_rate_final_kg_s"), 2.0, 1e-12);
    CHECK_REL(t_json_num(sum, "production.water_produced_cum_kg"), 2.0 * 2 * 86400, 1e-12);
    CHECK_ABS(t_json_num(sum, "water_inventory_kg.closure_rel"), 0, 1e-9);
}

/* One column of the last history row. */
static double hist_last(const char *dir, const char *col)
{
    double a, b;
    int rows;
    hist_ends(dir, col, &a, &b, &rows);
    return b;
}

TEST(fs_deposit_horizontal_well_peaceman)
{
    /* A horizontal well (along y) through the centre cell of a 41 x 41 grid of 1 m cells in
     * the x-z plane (plane strain, dy = 1 m), the four sides held at 10 MPa, single-phase
     * water, no gravity, steady. Peaceman (1978): on the 5-point grid the cell pressures
     * around a well follow the steady radial law P(r) - P_c = q ln(r/r_o) / (2 pi k L lambda)
     * with r_o = 0.198 dx the equivalent radius the well index uses (fs_well.h; the
     * anisotropic form reduces to it for kx = kz, square cells). Checked on the cells 2 to 5
     * dx from the well: within 2 % (Peaceman's fit of r_o is 1 %; the square boundary 20 dx
     * away bends the radial law by (r/R)^4 ~ 1e-3). */
    char text[8192], dir[1024], sum[1100];
    int n = snprintf(text, sizeof text,
        "[run]\nname = peaceman\nt_end_s = 2e5\ndt_init_s = 1\ndt_max_s = 2e4\n\n"
        "[mesh]\nnx = 41\nnz = 41\ndx_m = 1\ndy_m = 1\ndz_m = 1\n\n"
        "[physics]\nheat = false\nhydrate = none\n\n"
        "[material AQ]\nporosity = 0.3\npermeability_m2 = 1e-12\npore_compressibility_1_pa = 1e-9\n\n"
        "[initial]\nstate = Aqu\npressure_pa = 10e6\ntemperature_degC = 20\n\n"
        "[solver]\nlinear = klu\n\n"
        "[well H]\ntype = horizontal\nx_m = 20.5\nz_m = 20.5\nwell_radius_m = 0.1\ncontrol = bhp\nbhp_pa = 9e6\n\n"
        "[monitor C]\ncell_xyz_m = 20.5 0.5 20.5\n\n");
    static const char *const faces[] = {"xmin", "xmax", "zmin", "zmax"};
    for (int f = 0; f < 4; f++)
        n += snprintf(text + n, sizeof text - (size_t)n, "[boundary B%d]\nface = %s\nstate = Aqu\npressure_pa = 10e6\n"
                      "temperature_degC = 20\n\n", f, faces[f]);
    for (int k = 2; k <= 5; k++)
        n += snprintf(text + n, sizeof text - (size_t)n, "[monitor R%d]\ncell_xyz_m = %g 0.5 20.5\n\n", k, 20.5 + k);
    run_dir("peaceman", text, dir, sizeof dir);
    snprintf(sum, sizeof sum, "%s/summary.json", dir);
    double q = t_json_num(sum, "wells.H.water_rate_final_kg_s");
    double pc = hist_last(dir, "C_pressure_aqueous_pa"), rho, h, mu;
    fs_pr_water(pc, 293.15, &rho, &h, &mu);
    double coef = q * mu / (2 * M_PI * 1e-12 * 1.0 * rho), ro = 0.198;
    /* the well cell itself: P_c - P_w = coef ln(r_o / r_w) by the well index */
    double ro_cell = 0.1 * exp((pc - 9e6) / coef);
    t_info("q = %.6g kg/s; the well cell gives r_o = %.4g m (0.28 sqrt(2)/2 = %.4g)", q, ro_cell, 0.28 * sqrt(2.0) / 2);
    CHECK_REL(ro_cell, 0.28 * sqrt(2.0) / 2, 1e-3);
    for (int k = 2; k <= 5; k++) {
        char col[64];
        snprintf(col, sizeof col, "R%d_pressure_aqueous_pa", k);
        double pk = hist_last(dir, col), want = coef * log(k / ro);
        t_info("r = %d dx: P - P_c = %.6g Pa, radial law from r_o = 0.198 dx: %.6g Pa (%.3g)", k, pk - pc, want,
               (pk - pc) / want - 1);
        CHECK_REL(pk - pc, want, 0.02);
    }
}

TEST(fs_deposit_vertical_well_3d_peaceman_anisotropic)
{
    /* A vertical well through the centre column of a 41 x 41 x 2 grid of 2 m x 1 m x 1 m cells
     * with kx = 4 ky (3D Cartesian), the four sides held at 10 MPa, single-phase water, no
     * gravity, steady. The map x' = x (k/kx)^1/2, y' = y (k/ky)^1/2, k = sqrt(kx ky), turns
     * the problem into an isotropic one on square cells of side dx' = sqrt(2) m, where the
     * 5-point solution around a well follows the radial law from Peaceman's r_o' = 0.198 dx'
     * (Peaceman 1978). So the cells i = 2..5 columns away along x and along y both satisfy
     * P - P_c = coef ln(i / 0.198), coef = q mu / (2 pi k L rho): within 2 % as in the
     * horizontal-well test. The well cell against the bore checks the index itself:
     * P_c - P_w = coef ln(r_o / r_w) with Peaceman's anisotropic r_o (fs_well.h) worked here
     * by hand: 0.28 sqrt(0.5 x 4 + 2 x 1) / (0.25^1/4 + 4^1/4) = 0.26399 m. */
    char text[8192], dir[1024], sum[1100];
    int n = snprintf(text, sizeof text,
        "[run]\nname = peaceman3d\nt_end_s = 2e5\ndt_init_s = 1\ndt_max_s = 2e4\n\n"
        "[mesh]\nnx = 41\nny = 41\nnz = 2\ndx_m = 2\ndy_m = 1\ndz_m = 1\n\n"
        "[physics]\nheat = false\nhydrate = none\n\n"
        "[material AQ]\nporosity = 0.3\npermeability_m2 = 4e-12 1e-12 1e-12\npore_compressibility_1_pa = 1e-9\n\n"
        "[initial]\nstate = Aqu\npressure_pa = 10e6\ntemperature_degC = 20\n\n"
        "[solver]\nlinear = klu\n\n"
        "[well V]\ntype = vertical\nx_m = 41\ny_m = 20.5\nwell_radius_m = 0.1\ncontrol = bhp\nbhp_pa = 9e6\n"
        "bhp_profile = constant\n\n"
        "[monitor C]\ncell_xyz_m = 41 20.5 0.5\n\n");
    static const char *const faces[] = {"xmin", "xmax", "ymin", "ymax"};
    for (int f = 0; f < 4; f++)
        n += snprintf(text + n, sizeof text - (size_t)n, "[boundary B%d]\nface = %s\nstate = Aqu\npressure_pa = 10e6\n"
                      "temperature_degC = 20\n\n", f, faces[f]);
    for (int k = 2; k <= 5; k++)
        n += snprintf(text + n, sizeof text - (size_t)n, "[monitor X%d]\ncell_xyz_m = %g 20.5 0.5\n\n"
                      "[monitor Y%d]\ncell_xyz_m = 41 %g 0.5\n\n", k, 41.0 + 2 * k, k, 20.5 + k);
    run_dir("peaceman3d", text, dir, sizeof dir);
    snprintf(sum, sizeof sum, "%s/summary.json", dir);
    double q = t_json_num(sum, "wells.V.water_rate_final_kg_s");
    double pc = hist_last(dir, "C_pressure_aqueous_pa"), rho, h, mu;
    fs_pr_water(pc, 293.15, &rho, &h, &mu);
    double coef = q * mu / (2 * M_PI * 2e-12 * 2.0 * rho);
    double ro_cell = 0.1 * exp((pc - 9e6) / coef), ro_want = 0.28 * 2.0 / (pow(0.25, 0.25) + pow(4.0, 0.25));
    t_info("q = %.6g kg/s; the well cell gives r_o = %.5g m (Peaceman %.5g)", q, ro_cell, ro_want);
    CHECK(q > 0);
    CHECK_REL(ro_cell, ro_want, 1e-3);
    for (int k = 2; k <= 5; k++) {
        char cx[64], cy[64];
        snprintf(cx, sizeof cx, "X%d_pressure_aqueous_pa", k);
        snprintf(cy, sizeof cy, "Y%d_pressure_aqueous_pa", k);
        double px = hist_last(dir, cx) - pc, py = hist_last(dir, cy) - pc, want = coef * log(k / 0.198);
        t_info("%d cells along x: %.6g Pa, along y: %.6g Pa, radial law: %.6g Pa", k, px, py, want);
        CHECK_REL(px, want, 0.02);
        CHECK_REL(py, want, 0.02);
    }
}

TEST(fs_deposit_well_heating_is_a_heat_input)
{
    /* Well-bore heating (fs_well.h heat_w_per_m) is a heat input of heat_w_per_m x the well's
     * length in each open cell. A closed r-z column of 3 rings x 2 layers (dz 1 and 3 m) with
     * a well that produces nothing (bhp above the pore pressure) and 50 W/m of heating must
     * give the same temperatures as the column with [source] type = heat of 50 W and 150 W in
     * the two well cells (to 1e-12 of the rise), and the heat it holds at the end must be the
     * 200 W x 1e5 s put in: sum over the cells of V (0.7 rho_r c_r + 0.3 rho_w c_w) dT within
     * 1 % (rho_w c_w taken at 10 degC and 10 MPa, 4.19e6 J/(m3 K), moves by < 0.3 % over the
     * 0-3 K rise; the thermal pressurisation's work is < 1e-4 of the heat). */
    static const char *const base =
        "[run]\nname = NAME\nt_end_s = 1e5\ndt_init_s = 100\ndt_max_s = 5000\n\n"
        "[mesh]\ngeometry = rz\nnx = 3\norigin_x_m = 0.1\ndx_m = 0.2 0.4 0.8\nnz = 2\ndz_m = 1 3\ndy_m = 1\n\n"
        "[physics]\nheat = true\nhydrate = none\n\n"
        "[material AQ]\nporosity = 0.3\npermeability_m2 = 1e-13\npore_compressibility_1_pa = 1e-9\n"
        "grain_density_kg_m3 = 2600\ngrain_heat_capacity_j_kg_k = 1000\nconductivity_dry_w_m_k = 1\nconductivity_wet_w_m_k = 3\n\n"
        "[initial]\nstate = Aqu\npressure_pa = 10e6\ntemperature_degC = 10\n\n"
        "[solver]\nlinear = klu\n\n"
        "[monitor C00]\ncell_xyz_m = 0.2 0 0.5\n\n[monitor C10]\ncell_xyz_m = 0.5 0 0.5\n\n[monitor C20]\ncell_xyz_m = 1.1 0 0.5\n\n"
        "[monitor C01]\ncell_xyz_m = 0.2 0 2.5\n\n[monitor C11]\ncell_xyz_m = 0.5 0 2.5\n\n[monitor C21]\ncell_xyz_m = 1.1 0 2.5\n\n";
    char text[8192], d1[1024], d2[1024];
    snprintf(text, sizeof text, "%s[well W]\ncontrol = bhp\nbhp_pa = 20e6\nbhp_profile = constant\nheat_w_per_m = 50\n", base);
    *strstr(text, "NAME") = 'h';
    run_dir("wheat_well", text, d1, sizeof d1);
    snprintf(text, sizeof text, "%s[source H1]\ntype = heat\nheat_w = 50\ncell_xyz_m = 0.2 0 0.5\n\n"
             "[source H2]\ntype = heat\nheat_w = 150\ncell_xyz_m = 0.2 0 2.5\n", base);
    *strstr(text, "NAME") = 's';
    run_dir("wheat_src", text, d2, sizeof d2);
    static const double re[4] = {0.1, 0.3, 0.7, 1.5}, dz[2] = {1, 3};
    double heat = 0;
    for (int k = 0; k < 2; k++)
        for (int i = 0; i < 3; i++) {
            char col[64];
            snprintf(col, sizeof col, "C%d%d_temperature_k", i, k);
            double a0, a1, b0, b1;
            int na, nb;
            hist_ends(d1, col, &a0, &a1, &na);
            hist_ends(d2, col, &b0, &b1, &nb);
            CHECK_INT(na, nb);
            t_info("%s: heated well %.12g K, heat sources %.12g K", col, a1, b1);
            CHECK(fabs(a1 - b1) <= 1e-12 * fabs(a1 - a0) + 1e-13 * a1);
            double vol = M_PI * (re[i + 1] * re[i + 1] - re[i] * re[i]) * dz[k];
            heat += vol * (0.7 * 2600 * 1000 + 0.3 * 4.19e6) * (a1 - a0);
        }
    t_info("heat held %.6g J, put in %.6g J", heat, 200 * 1e5);
    CHECK_REL(heat, 200 * 1e5, 0.01);
}

TEST(fs_deposit_vertical_well_cartesian_refusals)
{
    /* A vertical well in a 2D x-z mesh, or outside a 3D mesh, is an input error naming the key. */
    static const char *const cases[][2] = {
        {"[mesh]\nnx = 5\nnz = 3\ndx_m = 1\ndy_m = 1\ndz_m = 1\n", "type"},
        {"[mesh]\nnx = 5\nny = 5\nnz = 3\ndx_m = 1\ndy_m = 1\ndz_m = 1\n", "x_m"},
    };
    for (int i = 0; i < 2; i++) {
        char text[4096], key[64];
        snprintf(text, sizeof text,
                 "[run]\nname = wref\nt_end_s = 10\n\n%s\n[physics]\nheat = false\nhydrate = none\n\n"
                 "[material AQ]\nporosity = 0.3\npermeability_m2 = 1e-12\n\n"
                 "[initial]\nstate = Aqu\npressure_pa = 10e6\ntemperature_degC = 20\n\n"
                 "[well V]\ntype = vertical\nx_m = 50\ny_m = 0.5\nwell_radius_m = 0.1\ncontrol = bhp\nbhp_pa = 9e6\n",
                 cases[i][0]);
        CHECK_INT(check_scene("wref", text), 2);
        snprintf(key, sizeof key, "%s", cases[i][1]);
        CHECK_HAS(out, "[well V]");
        CHECK_HAS(out, key);
    }
}
