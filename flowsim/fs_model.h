/*
 * fs_model.h - the flow model: what a scene switches on, per-cell rock properties,
 * initial and boundary conditions, sources, solver and output control.
 *
 * Built once from a scene (fs_model_from_scene) and read-only afterwards; the
 * evolving state lives in fs_state (fs_state.h). Everything is SI; the scene's keys
 * carry units in their names and are converted on reading (degC -> K here only).
 *
 * Scene sections read here (all keys validated; unknown keys are errors):
 *   [run]       name, t_end_s | t_end_d, dt_init_s, dt_max_s, dt_min_s, max_steps
 *   [physics]   heat, hydrate = none|equilibrium|kinetic, ice = auto|on|off, salt,
 *               gravity_m_s2, kinetic_k0_mol_m2_pa_s, kinetic_ea_j_mol, kinetic_area_factor
 *   [material L] region_m (6 numbers, default whole mesh), porosity, permeability_m2
 *               (1 or 3 values), pore_compressibility_1_pa, thermal_expansivity_1_k,
 *               grain_density_kg_m3, grain_heat_capacity_j_kg_k, conductivity_dry_w_m_k,
 *               conductivity_wet_w_m_k, relperm = stone|corey|power, relperm_n,
 *               s_lr, s_gr, saturation_basis = pore|fluid, capillary = none|vangenuchten,
 *               vg_alpha_1_pa, vg_m, vg_s_lr, pc_max_pa, perm_reduction = none|epm|power,
 *               perm_reduction_n, perm_reduction_phi_c
 *   [initial]   state, pressure_pa, temperature_degC | temperature_k, sat_hydrate,
 *               sat_gas, sat_ice, x_methane_aqueous, hydrostatic, geothermal_k_per_m
 *   [boundary L] face, state, pressure_pa, temperature_degC, sat_*, mass_flow (Dirichlet face)
 *   [source L]  type = mass|pressure|heat, cell_xyz_m or cell, rate_kg_s, heat_w,
 *               pressure_pa, pi_m3, enthalpy_j_kg, component
 *   [solver]    newton_max, tol_rel, balance_tol_rel, linear = auto|klu|umfpack|ilu_gmres|cpr_amg,
 *               cpr_pressure = auto|amg|lu (the CPR pressure-stage solver, common/sparse.h),
 *               cpr_weights = quasi|true (its decoupling weights), amg_sweeps (its AMG
 *               V-cycle's Gauss-Seidel sweeps before and after, 1-8), ilu_fill (the
 *               block ILU's fill level, 0-8, or -1 = auto: 1 on 2D-like meshes), ilu_single
 *               (its factors in single precision: 0, 1, or -1 = auto: on 2D-like meshes), dt_grow,
 *               dt_cut, iter_grow, max_cuts, ds_max, dt_max_k, dp_max_rel
 *   [output]    times_s | times_d, every_steps
 *   [monitor L] cell_xyz_m or cell
 *   [initial NAME] per-region initial states and the seafloor column keys of [initial]
 *               (fs_initial.h); [well NAME] production wells (fs_well.h)
 */
#ifndef FS_MODEL_H
#define FS_MODEL_H

#include "common/mesh.h"
#include "common/scene.h"
#include "common/sparse.h"
#include "flowsim/prop_hydrate_clap.h"

/* Phase indices. Aqueous and gas flow; hydrate and ice are immobile. */
enum { FS_A = 0, FS_G = 1, FS_H = 2, FS_I = 3, FS_NPH = 4 };

/* Equation (component) indices: water and methane always; then hydrate (kinetic model),
 * salt (inhibitor) and heat when the scene switches them on (fs_model eq_h, eq_s, eq_e).
 * The primary variables of a cell use the same slots: x0, x1, then S_H (kinetic), X_salt
 * (salt), then T or the state's third variable (heat). */
enum { FS_EQ_W = 0, FS_EQ_M = 1, FS_NEQ_MAX = 5 };

typedef enum { FS_RP_STONE = 0, FS_RP_COREY = 1, FS_RP_POWER = 2 } fs_relperm_kind;
typedef enum { FS_PC_NONE = 0, FS_PC_VG = 1 } fs_cap_kind;
typedef enum { FS_KR_NONE = 0, FS_KR_EPM = 1, FS_KR_POWER = 2 } fs_permred_kind;

typedef struct {
    char name[64];
    double phi0, k_m2[3];
    double comp_1_pa, expan_1_k;       /* pore compressibility, thermal expansivity */
    double rho_r, c_r;                 /* grain density kg/m3, heat capacity J/(kg K) */
    double lam_dry, lam_wet;           /* W/(m K) */
    fs_relperm_kind rp;
    double rp_n, s_lr, s_gr;
    int sat_fluid_basis;               /* 1: kr of S_beta/(S_A+S_G) (EPM); 0: of S_beta */
    fs_cap_kind pc;
    double vg_alpha, vg_m, vg_slr, pc_max;
    fs_permred_kind kred;
    double kred_n, kred_phic;
} fs_material;

typedef enum { FS_SRC_MASS = 0, FS_SRC_PRESSURE = 1, FS_SRC_HEAT = 2 } fs_src_kind;

typedef struct {
    char name[64];
    fs_src_kind kind;
    int cell;
    double rate_kg_s;     /* FS_SRC_MASS: < 0 production (phases by mobility), > 0 injection */
    int inj_component;    /* injection: FS_EQ_W or FS_EQ_M */
    double inj_h_j_kg;    /* injection enthalpy */
    double p_wb_pa, pi_m3;/* FS_SRC_PRESSURE: q_beta = PI lambda_beta (P_beta - P_wb) */
    double heat_w;        /* FS_SRC_HEAT */
    int tab_n, tab_off;   /* a time table (GENER LTAB > 1): tab_n points at fs_model.src_tab +
                             3 tab_off (times, then rates kg/s or W, then enthalpies J/kg;
                             flowsim/fs_rate_table.h); tab_n = 0: the constant rate above */
} fs_source;

/* A primary-variable description of a fixed state (initial or boundary). */
typedef struct {
    int state;               /* fs_phase_state */
    double p_pa, t_k;
    double s_h, s_g, s_i, x_ma;
    double x_s;              /* salt mass fraction in the aqueous phase */
} fs_fixed_state;

typedef struct {
    char name[64];
    int face;                /* cm_face */
    fs_fixed_state st;
    int mass_flow;           /* 0: a heat-only face (conduction, no fluid crosses it) */
    int n;                   /* cells on the face */
    const int *cells;
    const double *area, *dist;
} fs_boundary;

typedef struct {
    char name[64];
    int cell;
} fs_monitor;

struct fs_init_field;            /* fs_initial.h */
typedef struct fs_well fs_well;  /* fs_well.h */

typedef struct fs_model {
    const cm_scene *scene;
    char scene_name[128];
    cm_mesh *mesh;
    int n_cells;
    /* physics switches: what is off is neither solved nor allocated nor written */
    int heat, hydrate, ice;  /* hydrate: 0 none, 1 equilibrium, 2 kinetic */
    int kinetic, salt;
    int neq;                 /* 2 + kinetic + salt + heat */
    int eq_h, eq_s, eq_e;    /* equation (and PV slot) of hydrate, salt, heat; -1 when off */
    double kin_k0, kin_ea, kin_fa; /* Kim-Bishnoi rate constant mol/(m2 Pa s), J/mol, area factor */
    double gravity;          /* m/s2 along -z */
    double t_q_k, p_q_pa;    /* quadruple point (ice and hydrate on) */
    double h_ice_ref;        /* ice enthalpy at (0.1 MPa, 273.15 K) on the IF97 scale, J/kg */
    int hyd_enth;            /* [physics] hydrate_enthalpy: FS_HENTH_* of fs_props.h */
    int ch4_eos;             /* [physics] methane_eos: FS_CH4_* of fs_props.h */
    double p_hyd_ref, h_hyd_ref; /* its reference point (consistent model), Pa and J/kg */
    int hyd_peq;             /* [physics] hydrate_equilibrium: FS_PEQ_* of fs_props.h */
    fs_peq_table peq_tab;    /* its Clapeyron curve (FS_PEQ_CLAPEYRON), fs_pr_hydrate_setup */
    /* materials */
    fs_material *mat;
    int n_mat;
    int *cell_mat;           /* material of each cell */
    /* initial state */
    fs_fixed_state init;
    int hydrostatic;
    double geotherm_k_per_m;
    char restart_path[512];
    struct fs_init_field *init_field; /* per-cell states ([initial NAME], seafloor column); NULL: init everywhere */
    /* wells */
    fs_well *well;
    int n_well;
    int *cell_well, *cell_well_slot;  /* well of each cell and its open-cell index; -1: none */
    unsigned char *cell_fixed;        /* TOUGH's inactive elements (a MESH file's `ina`, the mesh
                                         property INACTIVE): their state is held, their fluxes
                                         with active cells are boundary inflow; NULL: none */
    int n_fixed;
    /* boundaries and sources */
    fs_boundary *bnd;
    int n_bnd;
    fs_source *src;
    int n_src;
    double *src_tab;         /* the sources' time tables, 3 tab_n values each (fs_source) */
    int n_src_tab;           /* points in src_tab */
    fs_monitor *mon;
    int n_mon;
    /* time control */
    double t_end_s, dt_init_s, dt_max_s, dt_min_s;
    long max_steps;
    double *out_times;
    int n_out;
    long out_every;
    int tough_save;          /* [output] tough_save: write DIR/SAVE (T+H's layout) at the end */
    int element_table;       /* [output] element_table: DIR/element_table/elements_NNNN.csv per output */
    /* solver */
    int newton_max;
    double tol_rel, balance_tol_rel;
    cm_ls_kind linear;
    cm_cpr_pressure cpr_pressure;
    cm_cpr_weights cpr_weights;
    int amg_sweeps;
    int ilu_fill;            /* block-ILU fill level of the iterative solvers; -1 = auto (fs_sim.c) */
    int ilu_single;          /* its factors applied in single precision: 0, 1, -1 = auto (fs_sim.c) */
    double dt_grow, dt_cut;
    int iter_grow, max_cuts;
    double ds_max, dt_max_k, dp_max_rel;
} fs_model;

int fs_model_from_scene(const cm_scene *sc, fs_model **out);
/* "water", "methane", "hydrate", "salt" or "energy" for equation k. */
const char *fs_equation_name(const fs_model *m, int k);
void fs_model_free(fs_model *m);

#endif
