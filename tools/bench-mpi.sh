#!/bin/sh
# bench-mpi.sh BIN MPI_BIN - strong scaling of the MPI flavour (make bench-mpi;
# docs/scaling.md; BENCH_MPI_PROGRAMS="mechsim flowsim" selects). mechsim: a 3-D elastic oedometer of ~1e5 hexahedra (46^3 = 97336 zones, 3.2e5
# unknowns; BENCH_MPI_N=N for N^3) run on 1 and 2 ranks side by side, each REPEAT times
# (BENCH_MPI_REPEAT, default 2; the best wall kept), with the machine's load beside every wall.
# Prints per run: wall, the CPU time of the busiest rank (with oversubscribed or loaded cores
# the walls mostly measure the other processes), the CPU time of each phase (element
# integration + MatSetValues, PC set-up, Krylov), Krylov iterations, peak resident memory per
# rank, the settlement against the closed form p H / (K + 4G/3); then the 1 -> 2 speed-ups
# (wall and CPU; the issue's target is >= 1.6) and the measured costs per zone the paper
# estimate of docs/scaling.md starts from.
# flowsim: a 3-D hydrate depressurization of ~1e5 cells (cases/bench-3d-30.ini's physics on
# 46^3 = 97336 cells, BENCH_MPI_FLOW_N=N for N^3; 3 steps of 600 s) on 1 and 2 ranks, the
# same figures per phase (Jacobian columns, block-ILU set-up, GMRES), the largest relative
# difference between the 1- and 2-rank results (exchange diff) and the memory per rank.
# BENCH_MPI_CALLGRIND=N (e.g. 24): instead, both scenes at N^3 under callgrind on 1 and 2
# ranks: the instructions of each rank without MPI's progress loop (opal_progress: a waiting
# rank's polling) and the 1 -> 2 ratio of the busiest, which the machine's load does not
# move (docs/scaling.md 3; ~3 min a run at N = 24). Every 1 -> 2 row gives Amdahl's serial
# fraction s = 2 T2 / T1 - 1 (T = s + (1 - s) / N): the share of the 1-rank work that did
# not halve (replicated work, waiting, extra iterations); 1.6x needs s <= 0.25.
# BENCH_MPI_OPTS: PETSc options for every run (e.g.
# "-pc_gamg_agg_nsmooths 1" for smoothed aggregation). OpenMPI's ranks yield the core while
# they wait in a collective (mpi_yield_when_idle): on a shared machine a rank that spins
# while its partner is descheduled would count the other processes' time as its own CPU.
set -u
BIN=${1:-bin}
MPI_BIN=${2:-bin-mpi}
N=${BENCH_MPI_N:-46}
REPEAT=${BENCH_MPI_REPEAT:-2}
OPTS=${BENCH_MPI_OPTS:-}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
[ -x "$MPI_BIN/mechsim" ] || { echo "bench-mpi: no $MPI_BIN/mechsim (make mpi)"; exit 1; }
command -v mpiexec > /dev/null || { echo "bench-mpi: no mpiexec"; exit 1; }
MPX="mpiexec"
mpiexec --version 2>&1 | grep -qi "open.*mpi\|openrte" && MPX="mpiexec --allow-run-as-root --oversubscribe --mca mpi_yield_when_idle 1"

# json NAME FILE: the number after "NAME": (first match); jarr NAME FILE: the list after it
json() { sed -n "s/.*\"$1\": *\([-0-9.eE+]*\).*/\1/p" "$2" | head -1; }
jarr() { sed -n "s/.*\"$1\": *\[\([^]]*\)\].*/\1/p" "$2" | head -1 | tr -d ' '; }
amax() { echo "$1" | tr ',' '\n' | sort -g | tail -1; }
want() { case " ${BENCH_MPI_PROGRAMS:-mechsim flowsim} " in *" $1 "*) return 0;; esac; return 1; }
CG=${BENCH_MPI_CALLGRIND:-}
if [ -n "$CG" ]; then
    command -v valgrind > /dev/null && command -v callgrind_annotate > /dev/null ||
        { echo "bench-mpi: BENCH_MPI_CALLGRIND needs valgrind and callgrind_annotate"; exit 1; }
    N=$CG
fi
# cg_run PROG SCENE NP ARGS...: callgrind on each rank; prints "rank Ir_without_polling" lines
cg_run() {
    prog=$1; scene=$2; np=$3; shift 3
    d="$TMP/cg-$prog-$np"
    mkdir -p "$d"
    OMPI_MCA_mpi_yield_when_idle=1 $MPX -n "$np" valgrind --tool=callgrind \
        --callgrind-out-file="$d/cg.%q{OMPI_COMM_WORLD_RANK}" "$MPI_BIN/$prog" run "$scene" --out "$d/out" "$@" \
        > "$d/log" 2>&1 || { echo "bench-mpi: $prog under callgrind on $np ranks failed:"; tail -5 "$d/log"; exit 1; }
    for f in "$d"/cg.*; do
        callgrind_annotate --inclusive=yes --threshold=100 "$f" > "$f.txt" 2>/dev/null
        tot=$(sed -n 's/^ *\([0-9,]*\) .*PROGRAM TOTALS.*/\1/p' "$f.txt" | tr -d ,)
        pol=$(sed -n 's/^ *\([0-9,]*\) .*:opal_progress .*/\1/p' "$f.txt" | head -1 | tr -d ,)
        echo "${f##*.} $((tot - ${pol:-0})) ${pol:-0}"
    done
}
cg_report() {  # cg_report PROG SCENE ARGS...
    prog=$1; scene=$2; shift 2
    cg_run "$prog" "$scene" 1 "$@" > "$TMP/cg1" || exit 1
    cg_run "$prog" "$scene" 2 "$@" > "$TMP/cg2" || exit 1
    awk -v p="$prog" 'FNR == NR { one = $2; next } { r[$1] = $2; w[$1] = $3; if ($2 > b) b = $2 }
        END { printf "   %s: instructions 1 rank %.3e; 2 ranks %.3e, %.3e (polling %.2e, %.2e); 1 -> 2 (busiest) %.2fx; Amdahl serial fraction %.3f\n",
                     p, one, r[0], r[1], w[0], w[1], one / b, 2 * b / one - 1 }' "$TMP/cg1" "$TMP/cg2"
}

if want mechsim; then
cat > "$TMP/oed.ini" <<EOS
[run]
name = bench-mpi-oedometer-$N
[mesh]
nx = $N
ny = $N
nz = $N
length_x_m = $N
length_y_m = $N
length_z_m = $N
[mech_material SAND]
model = elastic
bulk_modulus_pa = 375e6
shear_modulus_pa = 343e6
[mech_boundary LEFT]
face = xmin
type = roller
[mech_boundary RIGHT]
face = xmax
type = roller
[mech_boundary FRONT]
face = ymin
type = roller
[mech_boundary BACK]
face = ymax
type = roller
[mech_boundary BASE]
face = zmin
type = roller
[mech_boundary TOP]
face = zmax
type = traction
pressure_pa = 1e6
EOS


zones=$((N * N * N))
if [ -n "$CG" ]; then
    echo "== mechsim MPI flavour under callgrind: 3-D elastic oedometer, $N^3 = $zones hexahedra"
    cg_report mechsim "$TMP/oed.ini" --rtol 1e-8 $OPTS
else
echo "== mechsim MPI flavour: 3-D elastic oedometer, $N^3 = $zones hexahedra, $((3 * (N + 1) * (N + 1) * (N + 1))) unknowns, CG + GAMG (rigid-body modes), rtol 1e-8 ${OPTS:+($OPTS)}"
printf "   %5s %8s %6s %9s %9s %9s %9s %5s %14s %9s\n" ranks wall_s load cpu_max_s integr_s pcsetup_s krylov_s its rss_MB/rank settle_err
for np in 1 2; do
    best=
    for rep in $(seq 1 "$REPEAT"); do
        load=$(cut -d' ' -f1 /proc/loadavg)
        $MPX -n $np "$MPI_BIN/mechsim" run "$TMP/oed.ini" --out "$TMP/r$np-$rep" --rtol 1e-8 $OPTS > "$TMP/log$np-$rep" 2>&1 ||
            { echo "bench-mpi: $np ranks failed:"; cat "$TMP/log$np-$rep"; exit 1; }
        j="$TMP/r$np-$rep/mpi.json"
        wall=$(sed -n 's/.*"wall_s": {"total": \([0-9.]*\).*/\1/p' "$j")
        cpu=$(amax "$(jarr cpu_s "$j")")
        integ=$(amax "$(jarr integrate_cpu_s "$j")")
        setup=$(amax "$(jarr pc_setup_cpu_s "$j")")
        kspc=$(amax "$(jarr ksp_cpu_s "$j")")
        its=$(json ksp_iterations "$j")
        rss=$(jarr peak_rss_mb "$j")
        top=$("$BIN/exchange" dump "$TMP/r$np-$rep/results.h5" displacement 2>/dev/null | tail -1 | awk '{print $NF}')
        err=$(awk -v u="$top" -v n="$N" 'BEGIN { M = 375e6 + 4.0 / 3 * 343e6; e = -1e6 * n / M; r = u / e - 1; if (u == "") print "n/a"; else printf "%.1e", r < 0 ? -r : r }')
        printf "   %5d %8.2f %6s %9.2f %9.2f %9.2f %9.2f %5s %14s %9s\n" $np "$wall" "$load" "$cpu" "$integ" "$setup" "$kspc" "$its" "$rss" "$err"
        echo "$np $wall $cpu $integ $setup $kspc" >> "$TMP/rows"
    done
done
awk -v z=$zones '
    { if (!($1 in w) || $2 < w[$1]) w[$1] = $2; if (!($1 in c) || $3 < c[$1]) { c[$1] = $3; ig[$1] = $4; su[$1] = $5; ks[$1] = $6 } }
    END {
        printf "   speed-up 1 -> 2 ranks: wall %.2fx (best of each), CPU of the busiest rank %.2fx (target >= 1.6); Amdahl serial fraction (CPU) %.3f\n", w[1] / w[2], c[1] / c[2], 2 * c[2] / c[1] - 1
        printf "   per zone on 1 rank (CPU): element integration + MatSetValues %.1f us (all assemblies), PC set-up %.1f us, Krylov %.1f us, whole run %.1f us\n",
               1e6 * ig[1] / z, 1e6 * su[1] / z, 1e6 * ks[1] / z, 1e6 * c[1] / z
    }' "$TMP/rows"
echo "   load: the 1-minute load average of this (shared) machine when each run started"
fi
fi

if want flowsim; then
[ -x "$MPI_BIN/flowsim" ] || { echo "bench-mpi: no $MPI_BIN/flowsim (make mpi)"; exit 1; }
NF=${CG:-${BENCH_MPI_FLOW_N:-46}}
cat > "$TMP/flow.ini" <<EOS
[run]
name = bench-mpi-flow-$NF
t_end_s = 1800
dt_init_s = 600
dt_max_s = 600
[mesh]
nx = $NF
ny = $NF
nz = $NF
length_x_m = 100
length_y_m = 100
length_z_m = 100
[physics]
heat = true
hydrate = equilibrium
[material SAND]
porosity = 0.3
permeability_m2 = 1e-13
pore_compressibility_1_pa = 1e-9
relperm = power
relperm_n = 3
saturation_basis = fluid
[initial]
state = AqH
pressure_pa = 10e6
temperature_degC = 12
sat_hydrate = 0.5
[boundary WELL]
face = xmin
state = Aqu
pressure_pa = 4e6
temperature_degC = 12
EOS
cells=$((NF * NF * NF))
if [ -n "$CG" ]; then
    echo "== flowsim MPI flavour under callgrind: 3-D hydrate depressurization, $NF^3 = $cells cells, 3 steps"
    cg_report flowsim "$TMP/flow.ini" --quiet
else
echo "== flowsim MPI flavour: 3-D hydrate depressurization, $NF^3 = $cells cells, $((3 * cells)) unknowns, GMRES + block-Jacobi ILU(0), 3 steps"
printf "   %5s %8s %6s %9s %9s %9s %9s %9s %6s %6s %14s\n" ranks wall_s load cpu_max_s jac_s ilu_s gmres_s comm_s newton its rss_MB/rank
rm -f "$TMP/frows"
for np in 1 2; do
    for rep in $(seq 1 "$REPEAT"); do
        load=$(cut -d' ' -f1 /proc/loadavg)
        OMPI_MCA_mpi_yield_when_idle=1 $MPX -n $np "$MPI_BIN/flowsim" run "$TMP/flow.ini" --out "$TMP/f$np-$rep" --quiet > "$TMP/flog$np-$rep" 2>&1 ||
            { echo "bench-mpi: flowsim on $np ranks failed:"; cat "$TMP/flog$np-$rep"; exit 1; }
        j="$TMP/f$np-$rep/mpi.json"
        wall=$(sed -n 's/.*"wall_s": {"total": \([0-9.]*\).*/\1/p' "$j")
        cpu=$(amax "$(jarr cpu_s "$j")")
        jac=$(amax "$(jarr jacobian_cpu_s "$j")")
        setup=$(amax "$(jarr pc_setup_cpu_s "$j")")
        kspc=$(amax "$(jarr ksp_cpu_s "$j")")
        comm=$(awk -v a="$(jarr assemble_cpu_s "$j")" -v b="$(jarr exchange_cpu_s "$j")" 'BEGIN { n = split(a, x, ","); split(b, y, ","); m = 0; for (i = 1; i <= n; i++) if (x[i] + y[i] > m) m = x[i] + y[i]; printf "%.2f", m }')
        its=$(json ksp_iterations "$j")
        newton=$(json newton_iterations "$j")
        rss=$(jarr peak_rss_mb "$j")
        printf "   %5d %8.2f %6s %9.2f %9.2f %9.2f %9.2f %9s %6s %6s %14s\n" $np "$wall" "$load" "$cpu" "$jac" "$setup" "$kspc" "$comm" "$newton" "$its" "$rss"
        echo "$np $wall $cpu $jac $setup $kspc $(amax "$rss")" >> "$TMP/frows"
    done
done
# 1 against 2 ranks: the largest relative difference of any field of any step
"$BIN/exchange" diff "$TMP/f1-1/results.h5" "$TMP/f2-1/results.h5" > "$TMP/fdiff" 2>&1
dr=$(sed -n 's/.*max rel diff \([-0-9.eE+]*\).*/\1/p' "$TMP/fdiff" | sort -g | tail -1)
dp=$(grep '/pressure_gas:' "$TMP/fdiff" | sed -n 's/.*max rel diff \([-0-9.eE+]*\).*/\1/p' | sort -g | tail -1)
awk -v z=$cells -v dr="${dr:-0 (identical)}, gas pressure ${dp:-0}" '
    { if (!($1 in w) || $2 < w[$1]) w[$1] = $2; if (!($1 in c) || $3 < c[$1]) { c[$1] = $3; jc[$1] = $4; su[$1] = $5; ks[$1] = $6; rs[$1] = $7 } }
    END {
        printf "   speed-up 1 -> 2 ranks: wall %.2fx (best of each), CPU of the busiest rank %.2fx (target >= 1.6); Jacobian %.2fx, ILU set-up %.2fx, GMRES %.2fx; Amdahl serial fraction (CPU) %.3f\n",
               w[1] / w[2], c[1] / c[2], jc[1] / jc[2], su[1] / su[2], ks[1] / ks[2], 2 * c[2] / c[1] - 1
        printf "   1 vs 2 ranks: largest relative difference of any field %s; memory %.1f KB a cell on 1 rank, %.1f KB an owned cell on 2 (largest rank)\n",
               dr, 1024 * rs[1] / z, 1024 * rs[2] / (z / 2)
        printf "   per cell on 1 rank (CPU): Jacobian %.2f us (all iterations), ILU set-up %.2f us, GMRES %.2f us, whole run %.1f us\n",
               1e6 * jc[1] / z, 1e6 * su[1] / z, 1e6 * ks[1] / z, 1e6 * c[1] / z
    }' "$TMP/frows"
echo "   load: the 1-minute load average of this (shared) machine when each run started; comm: the busiest rank's assembly + agreement + ghost exchange CPU"
fi
fi
