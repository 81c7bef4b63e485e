/*
 * ms_internal.h - the mechanical model's state (struct ms_model), for the modules that
 * build, store or solve it: model.c (storage), scene_mech.c (construction), sav.c (its file),
 * solve.c (equilibrium), coupling.c, history.c, deposit.c, io.c and summary.c (its fields).
 * The modules above them (batch.c, main.c) use model.h's accessors; other
 * programs never include it, they meet mechsim in exchange files. Materials and their
 * constitutive models are mat_ops.h's (the layer below).
 *
 * State convention: everything the SAV must hold lives in this struct as plain arrays, so
 * that restore + save reproduces a SAV exactly. Per Gauss point: EFFECTIVE stress (tension
 * positive, Pa), total strain and plastic strain (engineering shear), MC state flags. Per
 * zone: current moduli and cohesion (from the hydrate/ice law), the coupling inputs of the
 * last equilibrium (pore pressure, temperature, saturations), porosity bookkeeping. Per
 * node: displacement (dim components). Total stress = effective - biot p I (mat_elastic.h).
 */
#ifndef MS_INTERNAL_H
#define MS_INTERNAL_H

#include "common/fault.h"
#include "common/mesh.h"
#include "mechsim/element.h"
#include "mechsim/mat_ops.h"

#define MS_SAV_FORMAT "hbsim-mechsim-sav"
#define MS_SAV_MAJOR 1
#define MS_SAV_MINOR 2   /* 1.1: /control layer_mat, well_zmin_m, well_zmax_m (deposit.h);
                          * 1.2: /mesh geometry 2, a general mesh (nodes, cells, volumes, centers),
                          * and the well-bore boundary's members (wellbore.h) */
#define MS_SAV_GEOM_GENERAL 2

typedef enum { MS_BC_FIXED = 0, MS_BC_ROLLER = 1, MS_BC_TRACTION = 2, MS_BC_PLATEN = 3, MS_BC_WELLBORE = 4 } ms_bc_type;
#define MS_WELL_SCREEN 3  /* ms_bc.well_pore of a screened well bore (wellbore.h) */
typedef enum { MS_RATIO_LOCAL = 0, MS_RATIO_AVERAGE = 1, MS_RATIO_MAX = 2 } ms_ratio_kind;

typedef struct {
    char label[MS_LABEL_MAX];
    int face;               /* cm_face */
    int type;               /* ms_bc_type */
    double disp_m[3];       /* prescribed displacement per axis (fixed), or [axis] (roller) */
    double pressure_pa;     /* traction/platen: compressive normal stress on the face, Pa */
    double force_n;         /* platen: total compressive force (used when use_force) */
    int use_force;
    int sea;                /* traction: pressure_pa = sea ([mech_initial] sea pressure) */
    /* wellbore (wellbore.h): the open interval [open_zmin_m, open_zmax_m] carries
     * p_w(z) = pressure_pa + well_rho_kg_m3 g (well_zref_m - z), the rest of the face is cased
     * (a roller); well_pore: the wall zone's pore pressure instead, 1 before production
     * (time_s <= 0), 2 always (pressure = formation), 0 never; MS_WELL_SCREEN (3): completion =
     * screen, the open interval held at u_r = 0 and unloaded like the casing */
    double open_zmin_m, open_zmax_m, well_zref_m, well_rho_kg_m3;
    int well_pore;
} ms_bc;

typedef struct {
    char name[MS_LABEL_MAX];
    int kind;               /* a quantity of history.h */
    int index;              /* node or zone index */
    int comp;               /* component */
    int n, cap;
    double *v;              /* values, one per solve */
} ms_history;

typedef struct ms_model {
    char scene[256];
    cm_mesh *mesh;
    int geom, n[3];
    double *edges[3];       /* copies, for the SAV */
    int general;            /* a general mesh (a file's nodes and hexahedra, common/mesh.h): n = {nz, 1, 1},
                             * edges NULL; the SAV holds its nodes, cells, volumes and centres */
    double lo[3], hi[3];    /* the nodes' bounding box */
    unsigned char *node_side; /* nn: bit f set when the node lies on side f (cm_face) of the box */
    int side_n[6];          /* zone faces on each side: zone, local face (element.h's order) */
    int *side_zone[6], *side_face[6];
    double *zone_w;         /* nz*ngp: each zone's Gauss weights (m^3, ms_elem_weights; 1 each for a degenerate
                             * zone), computed with the mesh (ms_model_build_mesh): zone averages use them */
    double *zone_vol;       /* nz: their sums */
    ms_elem_kind ek;
    int dim, npz, ngp, ndof_e;
    int nn, nz;             /* nodes, zones */

    /* control ([mechanics]) */
    double ratio_target;
    int ratio_kind;
    int max_newton;
    int substeps;           /* initial number of load sub-steps per solve */
    int max_cuts;           /* halvings of a failed sub-step before collapse is declared */
    int plasticity;         /* 0: every model is treated as elastic */
    double gravity_m_s2;    /* 0 = off */
    double temperature_ref_k;
    double max_disp_m;      /* displacement beyond this in one solve = collapse */
    int linear_solver;      /* cm_ls_kind */
    cm_fault *fault;        /* the program's fault table for the solves (io.h), NULL: none */
    int reset_displacement; /* run: zero u and strain after the initial solve */
    /* deposit outputs (deposit.h; SAV /control) */
    int layer_mat;          /* material whose compaction is reported (-1: none) */
    double well_zmin_m, well_zmax_m; /* the well's z range on the axis (NAN: the layer's) */

    int n_mat;
    ms_material *mat;
    int *zmat;              /* nz: material index */
    int n_bc;
    ms_bc *bc;

    /* per zone */
    double *K, *G, *coh;    /* current drained moduli and cohesion, Pa */
    double *pp, *temp;      /* coupling inputs at the last equilibrium: Pa, K */
    double *sh, *si;        /* hydrate and ice saturation */
    double *pp_t, *temp_t;  /* targets of the next solve (import sets them) */
    double *pp0, *temp0;    /* reference (at SAV creation): porosity models */
    double *poro;           /* current porosity (updated per successful solve) */
    double *ev_last;        /* zone volumetric strain at the last successful solve */
    double *pp_last;        /* pore pressure at the last successful solve */

    /* per Gauss point (nz*ngp) */
    double *sig;            /* effective stress, 6 each */
    double *eps;            /* total strain, 6 each */
    double *epsp;           /* plastic strain, 6 each */
    double *epeq;           /* equivalent plastic strain */
    int *flags;             /* MC state bits */

    /* per node */
    double *u;              /* nn*dim */
    double *u_presc;        /* nn*dim target of prescribed components (NaN: free) */

    /* bookkeeping */
    long n_solves, n_newton, n_substeps_done, n_cuts;
    double last_ratio;
    int last_status;        /* 0 ok, else the failed solve's code */
    int n_hist;
    ms_history *hist;

    /* import header (step, iteration, times) to stamp exports */
    long long step;
    int iteration;
    double time_s, dt_s;
    char scheme[16];
} ms_model;

/* model.c: allocate every array of a model whose mesh, n_mat, n_bc are set (zeroed, u_presc
 * NaN); build the mesh-derived members from geom/n/edges. */
int ms_model_alloc(ms_model *m);
int ms_model_build_mesh(ms_model *m);
/* A general mesh for the model (m->general set, m->mesh replaced): nn nodes, nz hexahedra
 * (VTK order, collapsed ones for wedges), their volumes and centres; checked as
 * cm_mesh_create_general does. Then ms_model_build_mesh. */
int ms_model_general_mesh(ms_model *m, int nn, const double *nodes, int nz, const int *cells, const double *vol,
                          const double *ctr);
/* The largest extent of the model's box, m. */
double ms_model_extent(const ms_model *m);
/* Moduli and cohesion of every zone from its material and saturations (mat_ops.h's law). */
int ms_model_update_props(ms_model *m);
/* Gauss point coordinates of zone z (ngp x 3) and its node coordinates (npz x 3). */
int ms_zone_coords(const ms_model *m, int z, double *xe);
#endif
