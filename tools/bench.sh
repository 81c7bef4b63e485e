#!/bin/sh
# bench.sh - speed and memory benchmarks, measured side by side in one run (make bench).
# Prints tables of wall time, iterations and peak memory against problem size, with the
# growth exponent fitted in log-log (least squares), and the targets of the issues.
set -u
BIN=${1:-bin}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
TIME=/usr/bin/time
[ -x "$TIME" ] || { echo "bench: /usr/bin/time is missing (apt-get install time)"; exit 1; }

fit() { # reads "n value" lines, prints the slope of log(value) against log(n)
    awk '{x=log($1); y=log($2); sx+=x; sy+=y; sxx+=x*x; sxy+=x*y; n++}
         END {if (n > 1) printf "%.3f", (n*sxy - sx*sy)/(n*sxx - sx*sx); else printf "n/a"}'
}

echo "== flowsim: 1D depressurisation with hydrate dissociation, 1000 cells, 30 days (cases/depress-1d.ini)"
$TIME -f "%e %M" -o "$TMP/t" "$BIN/flowsim" run cases/depress-1d.ini --out "$TMP/dep" --quiet
read wall rss < "$TMP/t"
steps=$(grep '"steps"' "$TMP/dep/summary.json" | tr -dc '0-9')
newton=$(grep '"newton_iterations"' "$TMP/dep/summary.json" | tr -dc '0-9')
echo "   wall $wall s (target < 1.5 s; a peer code is reported at ~11 s), $steps steps, $newton Newton iterations, peak RSS $rss KiB"

echo
echo "== flowsim: 2D hydrate-bearing square (AqH, S_H = 0.5, 100 m) depressurised from one face to 4 MPa, 8 steps of 600 s"
printf "   %8s %9s %8s %10s %9s %10s\n" cells wall_s newton newton/step linsolve% rss_KiB
: > "$TMP/fw"; : > "$TMP/fm"
# 1e5 cells (316 x 316) takes several minutes (10 Newton iterations a step there, the
# depressurisation front sweeps ~3e4 cells in the first step): BENCH_LARGE=1 adds it
FLOW_SIZES="10 32 100"
[ "${BENCH_LARGE:-0}" = 1 ] && FLOW_SIZES="10 32 100 316"
for n in $FLOW_SIZES; do
    cells=$((n * n))
    cat > "$TMP/b$n.ini" <<EOS
[run]
name = bench-2d-$n
t_end_s = 4800
dt_init_s = 600
dt_max_s = 600
[mesh]
nx = $n
nz = $n
length_x_m = 100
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
    $TIME -f "%e %M" -o "$TMP/t" "$BIN/flowsim" run "$TMP/b$n.ini" --out "$TMP/o$n" --quiet
    read wall rss < "$TMP/t"
    s="$TMP/o$n/summary.json"
    steps=$(grep '"steps"' "$s" | tr -dc '0-9')
    newton=$(grep '"newton_iterations"' "$s" | tr -dc '0-9')
    lin=$(grep '"linear_solve"' "$s" | sed 's/.*: *//; s/,//')
    fl=$(grep '"flow"' "$s" | sed 's/.*: *//; s/,//')
    awk -v c=$cells -v w=$wall -v nw=$newton -v st=$steps -v l=$lin -v f=$fl -v r=$rss \
        'BEGIN {printf "   %8d %9.3f %8d %10.2f %8.1f%% %10d\n", c, w, nw, nw/st, 100*l/f, r}'
    echo "$cells $wall" >> "$TMP/fw"
    echo "$cells $rss" >> "$TMP/fm"
done
echo "   growth exponent of wall time: $(fit < "$TMP/fw") (target <= 1.2); of peak memory between the two largest sizes: $(tail -2 "$TMP/fm" | fit) (target: linear, <= 1; small runs are dominated by the fixed ~18 MB)"

echo
echo "== flowsim: r-z Class 3 deposit around a well at 4 MPa (60 x 40 rings from r = 0.1 m, growth 1.12,"
echo "   40 well cells), 1 year, flow only (cases/bench-rz-2400.ini): the linear solver before / after (issue 11)"
echo "   target: 10x the wall time of the issue's measurement (124-128 s there: KLU or CPR-AMG, 60 ms a solve)"
# before: KLU (the issue's perf: 67 % in klu_refactor) and CPR with the AMG pressure stage (the
# default until then; this row runs it with today's kernels: the code before issue 11 gave
# lin/jac 2.0 here, KLU 3.4-3.6); after: the default (auto: CPR, pressure stage by sparse LU
# while cheap).
# BENCH_LARGE=1 adds the 1e4-cell scenes (bench-rz-1e4 100 x 100 and field-class3-rz 120 x 84,
# 2 years each; target: under 2 minutes).
rz_row() { # label, scene, [solver] lines
    sed "s/^\[output\]/[solver]\n$3\n\n[output]/" "$2" > "$TMP/rz.ini"
    rm -rf "$TMP/rz"
    $TIME -f "%e %U" -o "$TMP/t" "$BIN/flowsim" run "$TMP/rz.ini" --out "$TMP/rz" --quiet
    read wall cpu < "$TMP/t"
    s="$TMP/rz/summary.json"
    [ -f "$s" ] || { echo "   $1: no summary"; return; }
    newton=$(grep '"newton_iterations"' "$s" | tr -dc '0-9')
    lin=$(grep '"linear_solve"' "$s" | sed 's/.*: *//; s/,//')
    fl=$(grep '"flow"' "$s" | sed 's/.*: *//; s/,//')
    jac=$(grep '"jacobian"' "$s" | sed 's/.*: *//; s/,//')
    awk -v l="$1" -v w=$wall -v c=$cpu -v nw=$newton -v li=$lin -v f=$fl -v j=$jac \
        'BEGIN {printf "   %-30s %8.2f %8.2f %7d %9.2f %8.1f%% %9.2f\n", l, w, c, nw, 1e3*li/nw, 100*li/f, li/j}'
    echo "$1 $wall" >> "$TMP/rzw"
}
printf "   %-30s %8s %8s %7s %9s %9s %9s\n" solver wall_s cpu_s newton ms/solve linsolve% lin/jac
: > "$TMP/rzw"
rz_row "klu (before)" cases/bench-rz-2400.ini "linear = klu"
rz_row "cpr_amg, AMG stage" cases/bench-rz-2400.ini "linear = cpr_amg\ncpr_pressure = amg"
rz_row "auto, quasi-IMPES (before)" cases/bench-rz-2400.ini "linear = auto\ncpr_weights = quasi"
rz_row "auto (after: true-IMPES)" cases/bench-rz-2400.ini "linear = auto"
awk '{w[NR] = $NF} END {if (NR == 4) printf "   wall time: auto %.2fx faster than klu, %.2fx than cpr_amg with the AMG stage, %.2fx than quasi-IMPES\n", w[1]/w[4], w[2]/w[4], w[3]/w[4]}' "$TMP/rzw"
echo "   lin/jac: linear-solve over Jacobian seconds of the same run (the Jacobian's work is the same in"
echo "   every row, so this ratio compares the solvers on a shared, loaded machine)."
if [ "${BENCH_LARGE:-0}" = 1 ]; then
    : > "$TMP/rzw"
    rz_row "1e4 cells, 2 years, auto" cases/bench-rz-1e4.ini "linear = auto"
    # the field Class 3 deposit (120 x 84 = 10080 cells, 1e-12 / 1e-17 m2 layers, bhp well,
    # 2 years; target: under 2 minutes): before the CPR fallback of common/sparse.c (a stalled
    # CPR attempt stopped at 150 iterations, ILU-first solves after it) 3353 s wall loaded,
    # 2.2 s a solve
    rz_row "field-class3-rz, 2 years, quasi-IMPES" cases/field-class3-rz.ini "linear = auto\ncpr_weights = quasi"
    rz_row "field-class3-rz, 2 years, auto" cases/field-class3-rz.ini "linear = auto"
fi

# ---- flowsim per Newton iteration (issue 11 speed target, issue 13 item 2) -----------------
echo
echo "== flowsim: cost per Newton iteration against the targets: cases/bench-rz-2400.ini (60 x 40 graded r-z,"
echo "   1 year, flow only; target 10x the issue's 124-128 s, i.e. 12.4 s) and cases/bench-3d-30.ini (3D 30^3"
echo "   AqH cube depressurised from one face, 3 steps of 600 s; target <= 0.1 s a Newton iteration, 0.40 s before)"
printf "   %-22s %7s %7s %7s %9s %9s %9s %9s %6s %8s\n" scene wall_s cpu_s newton jac_ms/it lin_ms/it cpu_ms/it target ratio peak_MB
it_row() { # label, scene, target (s), "run" (target is the whole run's cpu s) or "it" (per iteration), [VAR=value]
    rm -rf "$TMP/it"
    $TIME -f "%e %U %M" -o "$TMP/t" env ${5:-} "$BIN/flowsim" run "$2" --out "$TMP/it" --quiet
    read wall cpu mem_kb < "$TMP/t"
    s="$TMP/it/summary.json"
    [ -f "$s" ] || { echo "   $1: no summary"; return; }
    newton=$(grep '"newton_iterations"' "$s" | tr -dc '0-9')
    lin=$(grep '"linear_solve"' "$s" | sed 's/.*: *//; s/,//')
    jac=$(grep '"jacobian"' "$s" | sed 's/.*: *//; s/,//')
    fl=$(grep '"flow"' "$s" | sed 's/.*: *//; s/,//')
    # per iteration on the CPU: the Newton loop's share (jacobian + linear of the run's flow
    # wall time) of the process's user time, so a loaded machine's waiting is left out
    awk -v l="$1" -v w=$wall -v c=$cpu -v nw=$newton -v li=$lin -v j=$jac -v f=$fl -v tg=$3 -v k=$4 -v mk=$mem_kb \
        'BEGIN {it = c * (li + j) / w / nw; v = k == "run" ? c : it;
                printf "   %-22s %7.2f %7.2f %7d %9.1f %9.1f %9.1f %8gs %6.2fx %8.0f\n", l, w, c, nw, 1e3*j/nw, 1e3*li/nw, 1e3*it, tg, v/tg, mk/1024}'
}
it_row "rz-2400 (whole run)" cases/bench-rz-2400.ini 12.4 run
it_row "3d-30^3 (per iter)" cases/bench-3d-30.ini 0.1 it
# the inexact Newton forcing term (fs_sim.c FS_ETA_MAX) against every solve to 1e-10
it_row "3d-30^3, exact solves" cases/bench-3d-30.ini 0.1 it HBSIM_NEWTON_FORCING=0
# the Jacobian's flux columns by differences of full flux evaluations (fs_sim.c jacobian,
# before flux_jac's chain rule): compare its jac_ms/it with the first 3d row's
it_row "3d-30^3, flux by diffs" cases/bench-3d-30.ini 0.1 it HBSIM_JAC_FLUX_FD=1
# the CPR's AMG hierarchy built afresh at every time step (before session 9: fs_sim.c
# amg_across keeps it across steps on 3D meshes): compare its lin_ms/it with the first 3d row's
it_row "3d-30^3, AMG per step" cases/bench-3d-30.ini 0.1 it HBSIM_AMG_ACROSS=0
if [ "${BENCH_LARGE:-0}" = 1 ]; then
    # field-class3-rz flow only, 2 years (issue 11: under 2 minutes), forcing term on / off
    it_row "field-class3-rz (run)" cases/field-class3-rz.ini 120 run
    it_row "field-class3-rz, exact" cases/field-class3-rz.ini 120 run HBSIM_NEWTON_FORCING=0
    # a million cells (issue 13: 1e6 cells within 24 GiB, the cost per iteration and the
    # memory printed): bench-3d-30 at 100^3, one 600 s step; peak memory from time -v
    sed -e 's/^name = bench-3d-30/name = bench-3d-100/' -e 's/^t_end_s = 1800/t_end_s = 600/' \
        -e 's/^n\([xyz]\) = 30/n\1 = 100/' cases/bench-3d-30.ini > "$TMP/bench-3d-100.ini"
    it_row "3d-100^3 (per iter)" "$TMP/bench-3d-100.ini" 0.1 it
fi
echo "   jac/lin ms/it: the run's own wall split (inflated on a loaded machine); cpu_ms/it: the Newton loop's share"
echo "   of the user CPU time per iteration; ratio: cpu figure over the target (<= 1 meets it: the whole run's CPU"
echo "   seconds for rz-2400 and field-class3-rz, cpu_ms/it for 3D); 'exact solves': HBSIM_NEWTON_FORCING=0, every"
echo "   linear solve to 1e-10 as before the inexact Newton forcing term; 'flux by diffs': HBSIM_JAC_FLUX_FD=1, the"
echo "   Jacobian's flux derivatives by one-sided differences of full flux evaluations (before flux_jac); 'AMG per"
echo "   step': HBSIM_AMG_ACROSS=0, a fresh CPR pressure hierarchy at every time step (before session 9)."
if [ "${BENCH_CALLGRIND:-0}" = 1 ] && command -v valgrind >/dev/null && command -v callgrind_annotate >/dev/null; then
    # instructions, which a loaded machine does not move: bench-3d-30's first 600 s step under
    # callgrind (~3 min), split into the Jacobian (fs_sim.c jacobian(), property evaluations and
    # fluxes included) and the linear solver (factor + solve) of the whole Newton loop
    sed 's/^t_end_s = 1800/t_end_s = 600/' cases/bench-3d-30.ini > "$TMP/b1.ini"
    rm -rf "$TMP/cg"
    valgrind --tool=callgrind --callgrind-out-file="$TMP/cg.out" "$BIN/flowsim" run "$TMP/b1.ini" --out "$TMP/cg" --quiet 2>/dev/null
    nw=$(grep '"newton_iterations"' "$TMP/cg/summary.json" | tr -dc '0-9')
    callgrind_annotate --inclusive=yes "$TMP/cg.out" 2>/dev/null | tr -d ',' | awk -v nw="$nw" '
        /fs_sim.c:newton[. ]/ && !n {n = $1} /fs_sim.c:jacobian / && !j {j = $1}
        /sparse.c:cm_linsolver_factor / && !f {f = $1} /sparse.c:cm_linsolver_solve / && !s {s = $1}
        END {fmt = "   3d-30^3 one step, callgrind: %d Newton iterations; per iteration %.3g instructions in the loop, ";
             printf fmt "%.3g Jacobian, %.3g linear (factor + solve)\n", nw, n / nw, j / nw, (f + s) / nw}'
fi

echo
echo "== mechsim: plane-strain block under a footing (mechsim bench), implicit Newton"
printf "   %8s %12s %8s %12s %8s\n" zones elastic_s newton mohr_coulomb_s newton
: > "$TMP/me"; : > "$TMP/mm"
for n in 10 32 100 316; do
    zones=$((n * n))
    le=$("$BIN/mechsim" bench --nx $n --nz $n --model elastic 2>&1 | tail -1)
    lp=$("$BIN/mechsim" bench --nx $n --nz $n --model mohr-coulomb 2>&1 | tail -1)
    e=$(echo "$le" | sed -n 's/.*solve \([0-9.e+-]*\) s.*/\1/p'); ne=$(echo "$le" | sed -n 's/.*(\([0-9]*\) Newton.*/\1/p')
    p=$(echo "$lp" | sed -n 's/.*solve \([0-9.e+-]*\) s.*/\1/p'); np=$(echo "$lp" | sed -n 's/.*(\([0-9]*\) Newton.*/\1/p')
    printf "   %8d %12s %8s %12s %8s\n" $zones "$e" "$ne" "$p" "$np"
    echo "$zones $e" >> "$TMP/me"; echo "$zones $p" >> "$TMP/mm"
done
echo "   growth exponent: elastic $(fit < "$TMP/me"), Mohr-Coulomb $(fit < "$TMP/mm") (targets at 1e4 zones: < 0.5 s elastic, < 3 s Mohr-Coulomb)"
echo "   an explicit FLAC-style relaxation needs of order N^(4/3) cycles of O(N) work each,"
echo "   i.e. a growth exponent near 2.3 against the implicit solver's figure above."
echo "   a coupling call's mechanics (issue 11: the fine field scene's ~1e4 zones, ~1 pore-pressure import"
echo "   a call, solved by a persistent worker's kept workspace): 100 x 100 elastic, 20 calls after the first"
for v in "" --vary-moduli; do
    l=$("$BIN/mechsim" bench --nx 100 --nz 100 --model elastic --calls 20 $v 2>&1 | tail -1)
    echo "   ${v:-same moduli (the kept factorisation serves)}: $(echo "$l" | sed -n 's/.*workspace: //p')"
done

# ---- mechsim 3D (issue 13 item 1: the elasticity AMG, common/saamg.h) -------------------
echo
echo "== mechsim: 3D elastic oedometer (mechsim bench --ny: n^3 zones of 1 m, rollers, 1 MPa on top), issue 13"
echo "   direct = UMFPACK (umfpack_dl), amg = CG + smoothed-aggregation AMG with the rigid-body modes"
echo "   targets: 40^3 in <= 3 s, 1e6 unknowns in <= 60 s, error <= 1e-6 of the closed form, growth exponent"
echo "   <= 1.2 from 1e4 to 1e6 unknowns; before (issue 13's table): 16^3 2.5 s / 343 MB, 22^3 12.2 s / 1.0 GB,"
echo "   27000 hexahedra failed after 220-347 s (UMFPACK status -1, reported as a collapse); amg memory before"
echo "   the fused Galerkin product and the slot-free assembly (session 8): 40^3 930 MB, 68^3 4.5 GB (docs/scaling.md 3)"
echo "   load average at the start: $(cut -d' ' -f1-3 /proc/loadavg) (2 cores; cpu_s = user + system)"
printf "   %6s %8s %9s %8s %8s %8s %9s %7s %9s\n" n^3 unknowns solver wall_s cpu_s rss_MB B/unknown newton error
: > "$TMP/m3a"
M3_SIZES=${BENCH_MECH3D_SIZES:-"16 22 30 40"}
[ "${BENCH_LARGE:-0}" = 1 ] && M3_SIZES="16 22 30 40 50 60 68"
m3_row() { # n solver [model]
    $TIME -f "%e %U %S %M" -o "$TMP/t" "$BIN/mechsim" bench --nx $1 --ny $1 --nz $1 --solver $2 --model ${3:-elastic} \
        > "$TMP/m3.out" 2>&1
    read wall us ss rss < "$TMP/t"
    l=$(tail -1 "$TMP/m3.out")
    unk=$(echo "$l" | sed -n 's/.* \([0-9]*\) unknowns.*/\1/p')
    nw=$(echo "$l" | sed -n 's/.*(\([0-9]*\) Newton.*/\1/p')
    er=$(echo "$l" | sed -n 's/.*error \([0-9.e+-]*\),.*/\1/p')
    [ -n "${3:-}" ] && er="mc:$(echo "$l" | sed -n 's/.* \([0-9]*\) plastic zones.*/\1/p')pl"
    if [ -z "$unk" ]; then printf "   %6s %8s %9s  failed: %s\n" "$1" "" "$2" "$(echo "$l" | cut -c1-90)"; return; fi
    awk -v n=$1 -v u=$unk -v s=$2 -v w=$wall -v c=$us -v y=$ss -v r=$rss -v nw=$nw -v e="$er" \
        'BEGIN {printf "   %6d %8d %9s %8.2f %8.2f %8.0f %9.0f %7s %9s\n", n, u, s, w, c+y, r/1024, r*1024/u, nw, e}'
    [ "$2" = amg ] && [ -z "${3:-}" ] && echo "$unk $wall $us $ss" >> "$TMP/m3a"
}
for n in $M3_SIZES; do
    # the direct solver where it fits in memory and minutes (UMFPACK's fill grows as n^2 in 3D);
    # BENCH_LARGE adds 30^3 (umfpack_dl: 109 s cpu, 4.9 GB; the 32-bit interface failed there)
    if [ "$n" -le 22 ] || { [ "${BENCH_LARGE:-0}" = 1 ] && [ "$n" -eq 30 ]; }; then m3_row $n direct; fi
    m3_row $n amg
done
echo "   growth exponent of amg wall time over these sizes: $(awk '{print $1, $2}' "$TMP/m3a" | fit),"\
     "of its cpu time: $(awk '{print $1, $3 + $4}' "$TMP/m3a" | fit) (target <= 1.2)"
echo "   Mohr-Coulomb (3 MPa, c = 0.1 MPa, phi = 30, psi = 0: non-symmetric tangent, GMRES) on the same meshes:"
# 40^3: every zone yields; GMRES to 1e-4 on the plastic tangent (solve.c MS_ETA_PLASTIC) with
# the elastic hierarchy kept: 2 Newton iterations, 71 GMRES iterations, 18 s cpu (measured
# 2026-12-17; before: stalled at 3e-6 after 1000 iterations, 196 s cpu a solve, then cuts)
M3_MC=${BENCH_MECH3D_MC:-"16 40"}
for n in $M3_MC; do [ "$n" -le 22 ] && m3_row $n direct mohr-coulomb; m3_row $n amg mohr-coulomb; done
echo "   (error: largest |u - u_exact| over the nodes / top settlement; mc:N = N plastic zones, no closed form)"
# thin, flat cells (issue 11/13: every layered deposit): the 3D field scene's geostatic solve,
# 24 x 12 x 35 zones of 50 x 50 x 2 m in the HL band (aspect 25). Before the line smoother
# (common/saamg.h, session 7): CG 167 iterations, 1.81 s cpu a solve; with it: 16, 0.30 s.
echo "   thin cells: cases/field-3d-coarse.ini's mechanics alone (mechsim run: one geostatic solve, 31465 unknowns,"
echo "   cells up to 50 x 50 x 2 m, aspect 25); before the line smoother: CG 167 iterations, 1.81 s cpu a solve"
$TIME -f "%e %U %S %M" -o "$TMP/t" env HBSIM_LS_DEBUG=1 "$BIN/mechsim" run cases/field-3d-coarse.ini --out "$TMP/fc3d" \
    > "$TMP/fc3d.out" 2>&1
read wall us ss rss < "$TMP/t"
l=$(grep "saamg: CG" "$TMP/fc3d.out" | tail -1)
echo "   $(echo "$l" | sed 's/^saamg: //'); run: wall $wall s, cpu $(awk -v a=$us -v b=$ss 'BEGIN{print a+b}') s, $((rss / 1024)) MB"

echo
echo "== coupler: report scene (cases/report-10x20.ini, 10 x 20 cells, 15 days), process per call vs persistent workers"
echo "   targets (issue 5): < 5 s wall with a process per call in the time-step scheme, < 1 s with persistent workers"
printf "   %-10s %-11s %7s %7s %6s %7s %6s %6s %6s %7s %6s %s\n" scheme workers wall_s spawn_s spawn% io_s io% flow_s mech_s cpu_s calls "finished / history vs spawn"
# the machine is shared: each configuration runs BENCH_REPEAT times (default 3), the fastest
# (by wall time) is shown
rep=${BENCH_REPEAT:-3}
for sch in ${BENCH_SCHEMES:-jacobian time-step}; do
for w in spawn persistent; do
    out="$TMP/cw_${sch}_$w"
    best=""
    for r in $(seq "$rep"); do
        rm -rf "$out.try"
        HBSIM_CP_WORKERS=$w $TIME -f "%e %U %S" -o "$TMP/tw" "$BIN/coupler" run cases/report-10x20.ini --scheme $sch \
            --out "$out.try" --quiet > "$out.try.log" 2>&1
        t=$(tail -1 "$TMP/tw" | awk '{print $1}')
        if [ -z "$best" ] || awk -v a="$t" -v b="$best" 'BEGIN {exit !(a < b)}'; then
            best=$t; rm -rf "$out"; mv "$out.try" "$out"; mv "$out.try.log" "$out.log"; cp "$TMP/tw" "$TMP/tw_best"
        fi
    done
    rm -rf "$out.try" "$out.try.log"
    read wall us ss <<EOT
$(tail -1 "$TMP/tw_best")
EOT
    s="$out/summary.json"
    [ -f "$s" ] || { echo "   $sch $w: no summary: $(tail -1 "$out.log")"; continue; }
    num() { grep -E "\"$1\": *[-0-9]" "$s" | head -1 | sed 's/.*: *//; s/,//'; }
    tot=$(num total); sp=$(num spawn); io=$(num io); fl=$(num flow); me=$(num mech)
    fc=$(num flow_calls); mc=$(num mech_calls); st=$(num steps); tf=$(num time_final_s)
    status=$(grep '"status"' "$s" | head -1 | sed 's/.*: *"//; s/",*$//')
    if [ "$status" = ok ]; then fin="finished ($st steps)"
    else fin="stopped at day $(awk -v t=$tf 'BEGIN {printf "%.3g", t / 86400}') after $st steps: $(grep '"message"' "$s" | sed 's/.*"message": *"//' | cut -c1-60)..."; fi
    same=""
    [ "$w" = persistent ] && { cmp -s "$TMP/cw_${sch}_spawn/history.csv" "$out/history.csv" && same="; identical" || same="; DIFFERENT"; }
    awk -v sc=$sch -v w=$w -v t=$tot -v s=$sp -v i=$io -v f=$fl -v m=$me -v u=$us -v y=$ss -v c=$((fc + mc)) -v h="$fin$same" \
        'BEGIN {printf "   %-10s %-11s %7.2f %7.2f %5.1f%% %7.2f %5.1f%% %6.2f %6.2f %7.2f %6d %s\n", sc, w, t, s, 100*s/t, i, 100*i/t, f, m, u+y, c, h}'
done
done
echo "   best of $rep runs each (BENCH_REPEAT)."
echo "   wall_s.spawn: per call, the coupler's wall time of the call minus the child's own wall_s (spawn: process"
echo "   start and exit; persistent: the command/reply round trip, the workers' start in their first call);"
echo "   io: the coupler's file work plus the children's wall time outside Newton (flow_s) and solves (mech_s):"
echo "   state/SAV/exchange files, summaries, set-up (published by rename; the coupler fsyncs only what a step"
echo "   accepts, before progress.json: common/fsutil.h); cpu_s: user + system of all processes."
echo "   The time-step scheme diverges on this scene (tau = b^2 M / K_dr ~ 10-20 > 1) and is stopped with that"
echo "   message after a few steps: its wall time is that of the stop, not of 15 days."

echo
echo "== coupler: 60-cell Terzaghi column (cases/cp-terzaghi.ini with nz = 60, dt_max 28 s: ~166 steps to"
echo "   4500 s; tau ~80), Jacobian scheme, persistent workers, by [coupling] acceleration"
# issue 12's column: at ab8a241 (b^2/K in the fixed-stress term, no acceleration) 168 steps,
# 2394 coupling iterations (14.3 per step) on this machine under load
sed -e 's/^nz = 40/nz = 60/' -e 's/^dt_max_s = 200/dt_max_s = 28/' -e 's/^name = cp-terzaghi/name = bench-terzaghi-60/' \
    cases/cp-terzaghi.ini > "$TMP/tz60.ini"
printf "   %-9s %6s %7s %9s %8s %8s %11s %12s\n" accel steps iters iter/step wall_s io+sp_s "io+spawn %" p_base_pa
for acc in none aitken anderson iqn-ils; do
    sed "s/^\[coupling\]/[coupling]\nacceleration = $acc/" "$TMP/tz60.ini" > "$TMP/tz60_$acc.ini"
    "$BIN/coupler" run "$TMP/tz60_$acc.ini" --out "$TMP/tz_$acc" --workers persistent --quiet > "$TMP/tz_$acc.log" 2>&1
    s="$TMP/tz_$acc/summary.json"
    [ -f "$s" ] || { echo "   $acc: no summary: $(tail -1 "$TMP/tz_$acc.log")"; continue; }
    num() { grep -E "\"$1\": *[-0-9]" "$s" | head -1 | sed 's/.*: *//; s/,//'; }
    pb=$(tail -1 "$TMP/tz_$acc/history.csv" | cut -d, -f8)
    awk -v a=$acc -v st=$(num steps) -v it=$(num coupling_iterations) -v t=$(num total) -v i=$(num io) -v sp=$(num spawn) -v pb="$pb" \
        'BEGIN {printf "   %-9s %6d %7d %9.2f %8.2f %8.2f %10.1f%% %12s\n", a, st, it, it/st, t, i+sp, 100*(i+sp)/t, pb}'
done
echo "   target (issue 12): <= 5 coupling iterations per step, io + spawn <= 25 % of wall; the results the same"
echo "   within the coupling tolerance (tol_pressure_pa = 1 Pa: the last column, the base pressure at 4500 s, agrees)."

echo
echo "== coupler: the cost of a coupling iteration before / after (issue 12), persistent workers, Jacobian"
echo "   before: the binaries in BENCH_BEFORE (a bin folder of the code before, e.g. a worktree of the"
echo "   commit before built with make, or its bin/ copied to /tmp); after: $BIN. Same machine, one after"
echo "   the other; the load (uptime) is printed with each pair: wall times move with it, cpu_s less."
cost_row() { # label, bin folder, scene, out
    rm -rf "$4"
    $TIME -f "%e %U %S" -o "$TMP/tc" "$2/coupler" run "$3" --out "$4" --workers persistent --quiet > "$4.log" 2>&1
    s="$4/summary.json"
    [ -f "$s" ] || { echo "   $1: no summary: $(tail -1 "$4.log")"; return; }
    read wall us ss < "$TMP/tc"
    num() { grep -E "\"$1\": *[-0-9]" "$s" | head -1 | sed 's/.*: *//; s/,//'; }
    res=$(tail -1 "$4/history.csv" | cut -d, -f8)
    # other (summary.json wall_s.other, session 10 on; before, part of io): set-up, summaries and
    # blocks in memory, neither files nor the channel nor compute; io+spawn+other %: everything
    # that is not flow or mech, so that moving time from io to other never meets a target
    ot=$(num other); ot=${ot:-0}
    awk -v l="$1" -v st=$(num steps) -v it=$(num coupling_iterations) -v t=$(num total) -v i=$(num io) -v sp=$(num spawn) \
        -v f=$(num flow) -v m=$(num mech) -v o=$ot -v c="$us $ss" -v r="$res" \
        'BEGIN {split(c, cc, " "); printf "   %-8s %6d %9.2f %8.2f %8.2f %7.2f %6.2f %6.2f %6.2f %6.2f %10.1f%% %10.1f%% %14s\n", l, st, it/st, t, cc[1]+cc[2], i, sp, o, f, m, 100*(i+sp)/t, 100*(i+sp+o)/t, r}'
    # for ratio_row: wall, cpu, io + spawn
    awk -v t=$(num total) -v i=$(num io) -v sp=$(num spawn) -v c="$us $ss" \
        'BEGIN {split(c, cc, " "); print t, cc[1]+cc[2], i+sp}' > "$4.vals"
}
ratio_row() { # before out, after out: after / before of wall, cpu and io + spawn, measured side by side
    [ -f "$1.vals" ] && [ -f "$2.vals" ] || return 0
    read bw bc bi < "$1.vals"
    read aw ac ai < "$2.vals"
    awk -v bw=$bw -v bc=$bc -v bi=$bi -v aw=$aw -v ac=$ac -v ai=$ai 'BEGIN {
        printf "   after / before: wall %.2f (%.2f -> %.2f s), cpu %.2f (%.2f -> %.2f s), io + spawn %.2f (%.2f -> %.2f s)\n",
               aw / bw, bw, aw, ac / bc, bc, ac, ai / bi, bi, ai}'
}
for sc in tz60 report; do
    if [ $sc = tz60 ]; then scene="$TMP/tz60.ini"; echo "   60-cell Terzaghi column (above; last column: the base pressure at 4500 s, Pa)"
    else scene=cases/report-10x20.ini; echo "   report scene (cases/report-10x20.ini, 15 days; last column: history.csv's 8th column at the end)"; fi
    printf "   %-8s %6s %9s %8s %8s %7s %6s %6s %6s %6s %11s %11s %14s\n" code steps iter/step wall_s cpu_s io_s spawn other flow mech "io+spawn %" "+other %" result
    echo "   load: $(uptime | sed 's/.*load average: //')"
    if [ -n "${BENCH_BEFORE:-}" ] && [ -x "$BENCH_BEFORE/coupler" ]; then cost_row before "$BENCH_BEFORE" "$scene" "$TMP/cost_${sc}_before"
    else echo "   before   (set BENCH_BEFORE=DIR to a bin folder of the code before)"; fi
    cost_row after "$BIN" "$scene" "$TMP/cost_${sc}_after"
    ratio_row "$TMP/cost_${sc}_before" "$TMP/cost_${sc}_after"
    # the same binaries with every iteration's exchange files on disk (keep_iterations = all):
    # what passing the candidates in memory saves (exchange/xblock.h); the history is the same
    sed "s/^\[coupling\]/[coupling]\nkeep_iterations = all/" "$scene" > "$TMP/cost_${sc}_all.ini"
    cost_row files "$BIN" "$TMP/cost_${sc}_all.ini" "$TMP/cost_${sc}_files"
    cmp -s "$TMP/cost_${sc}_after/history.csv" "$TMP/cost_${sc}_files/history.csv" \
        && echo "   (files: keep_iterations = all; history.csv identical to after)" \
        || echo "   (files: keep_iterations = all; history.csv DIFFERENT from after)"
    # the same binaries with every step a durable checkpoint (checkpoint_interval_s = 0: the
    # fsyncs of each step's state, SAV, exchange files, history and progress.json, as before
    # the checkpoint cadence; coupler/cp_rundir.h)
    sed "s/^\[coupling\]/[coupling]\ncheckpoint_interval_s = 0/" "$scene" > "$TMP/cost_${sc}_dur.ini"
    cost_row durable "$BIN" "$TMP/cost_${sc}_dur.ini" "$TMP/cost_${sc}_dur"
    cmp -s "$TMP/cost_${sc}_after/history.csv" "$TMP/cost_${sc}_dur/history.csv" \
        && echo "   (durable: a checkpoint every step; history.csv identical to after)" \
        || echo "   (durable: a checkpoint every step; history.csv DIFFERENT from after)"
    echo "   load after: $(uptime | sed 's/.*load average: //')"
done
# the two figures against their targets, from the after rows above
if [ -f "$TMP/cost_tz60_after.vals" ] && [ -f "$TMP/cost_report_after.vals" ]; then
    read tw tc tis < "$TMP/cost_tz60_after.vals"
    read rw rc ris < "$TMP/cost_report_after.vals"
    awk -v tw=$tw -v tis=$tis -v rw=$rw 'BEGIN {
        printf "   issue 12 targets: Terzaghi column io + spawn %.1f %% of wall (target <= 25 %%: %s); report scene persistent %.2f s wall (target <= 1.0 s: %s)\n",
               100 * tis / tw, (tis <= 0.25 * tw ? "met" : "not met"), rw, (rw <= 1.0 ? "met" : "not met")}'
fi
echo "   targets (issue 12): Terzaghi column io + spawn <= 25 % of wall, <= 5 coupling iterations per step;"
echo "   report scene persistent <= 1.0 s; the results the same within the coupling tolerance (1 Pa)."
echo "   other (session 10 on; in io before): the children's time outside Newton, solves and file work (a"
echo "   simulation's set-up, secondaries outside Newton, blocks applied and built) and the coupler's frame and"
echo "   summary work in memory; +other %: io + spawn + other, all that is not compute."
echo "   cpu_s: user + system of the coupler and its workers; flow, mech: the children's Newton and solve time."
echo "   after: every step commits by rename, a durable checkpoint (fsyncs) every checkpoint_interval_s = 10 s"
echo "   of wall and at the last step; durable: the same binaries with a checkpoint every step."
echo "   after: the candidates pass over the workers' sockets as exchange blocks (keep_iterations = accepted);"
echo "   on a loaded machine wall time follows cpu_s times load / cores, so compare cpu_s; spawn in persistent"
echo "   mode is the two wake-ups of a round trip plus, before session 12, the worker's frame and summary work"
echo "   in memory (since: its reply \`ok T_S\` gives its own time on the call, the part beyond its summary's"
echo "   wall_s is other; +other % is unmoved by it)."
echo "   after (session 9 on): an accepted step's commit runs while the next call's worker computes (session 12:"
echo "   on the coupler's job thread, with the calls' summaries parsed there); the part not waited on is"
echo "   summary.json's wall_s.io_overlapped and other_overlapped, outside io, other and total."

echo
echo "== coupler: report scene (cases/report-10x20.ini), Jacobian, persistent workers, by acceleration"
printf "   %-9s %6s %7s %9s %8s\n" accel steps iters iter/step wall_s
for acc in none aitken anderson; do
    sed "s/^\[coupling\]/[coupling]\nacceleration = $acc/" cases/report-10x20.ini > "$TMP/rep_$acc.ini"
    "$BIN/coupler" run "$TMP/rep_$acc.ini" --out "$TMP/rep_$acc" --workers persistent --quiet > "$TMP/rep_$acc.log" 2>&1
    s="$TMP/rep_$acc/summary.json"
    [ -f "$s" ] || { echo "   $acc: no summary: $(tail -1 "$TMP/rep_$acc.log")"; continue; }
    num() { grep -E "\"$1\": *[-0-9]" "$s" | head -1 | sed 's/.*: *//; s/,//'; }
    awk -v a=$acc -v st=$(num steps) -v it=$(num coupling_iterations) -v t=$(num total) \
        'BEGIN {printf "   %-9s %6d %7d %9.2f %8.2f\n", a, st, it, it/st, t}'
done
echo "   target (issue 12): persistent <= 1.0 s"
