#!/bin/sh
# replay-step.sh BIN RUN NITER OUT [DT [SCENE]] - replay the next coupling step of a coupled run
# folder as plain (unaccelerated) coupling iterations, from its last accepted step, with the
# coupler's own command lines (docs/architecture.md 8: flowsim step, then mechsim batch
# restore / import / solve / export), flowsim under HBSIM_DEBUG=1; then `exchange diff` of the
# flow_to_mech files of successive iterations names the cell whose pressure, saturations and
# temperature move most. Why: a coupled run that stalls late (cases/field-class1-rz.ini, day
# 328 of a run that takes an hour to get there) is diagnosed from a copy of its folder in
# seconds of CPU a coupling iteration. DT defaults to the run's next step (progress.json);
# SCENE (default RUN/scene.ini) may differ from the run's in its flow keys (a heating rate, a
# solver setting): the state files keep their cell and equation counts. Nothing in RUN is
# written. OUT receives flow_KK.log (the Newton and phase-switch trace), f2m_KK.h5,
# m2f_in_KK.h5, m2f_out_KK.h5, mech_KK.log and diff_KK.txt.
set -eu
[ $# -ge 4 ] || { echo "usage: replay-step.sh BIN RUN NITER OUT [DT [SCENE]]" >&2; exit 2; }
BIN=$1; RUN=$2; NI=$3; OUT=$4
[ -f "$RUN/progress.json" ] || { echo "replay-step.sh: $RUN/progress.json: no coupled run folder" >&2; exit 2; }
mkdir -p "$OUT"
cp "$RUN/progress.json" "$OUT/progress.json" # the run may move on while we read it
key() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$OUT/progress.json" "$1"; }
N=$(key step)
[ "$N" -gt 0 ] || { echo "replay-step.sh: $RUN has no accepted step yet" >&2; exit 2; }
DT=${5:-$(key dt_next_s)}
T_END=$(python3 -c "import sys; print(float(sys.argv[1]) + float(sys.argv[2]))" "$(key time_s)" "$DT")
cp "${6:-$RUN/scene.ini}" "$OUT/scene.ini"
cp "$RUN/$(key flow_state)" "$OUT/state.h5"
cp "$RUN/$(key mech_sav)" "$OUT/mech.sav"
cp "$RUN/$(key mech_to_flow)" "$OUT/m2f_in_00.h5"
echo "replay-step.sh: step $((N + 1)) of $RUN, t = $T_END s, dt = $DT s, $NI plain iterations" >&2
k=0
while [ "$k" -lt "$NI" ]; do
    kk=$(printf %02d "$k"); k1=$(printf %02d $((k + 1)))
    HBSIM_DEBUG=1 "$BIN/flowsim" step "$OUT/scene.ini" --to "$T_END" --save "$OUT/flow_$kk.h5" \
        --state "$OUT/state.h5" --mech "$OUT/m2f_in_$kk.h5" --export "$OUT/f2m_$kk.h5" --scheme jacobian \
        --step $((N + 1)) --iter "$k" --dt "$DT" --summary "$OUT/flow_$kk.json" > "$OUT/flow_$kk.log" 2>&1 ||
        { echo "replay-step.sh: flowsim failed at iteration $k (see $OUT/flow_$kk.log)" >&2; exit 1; }
    printf 'restore %s\nimport %s\nsolve\nexport %s\n' "$OUT/mech.sav" "$OUT/f2m_$kk.h5" "$OUT/m2f_out_$kk.h5" \
        > "$OUT/mech_$kk.ini"
    "$BIN/mechsim" batch "$OUT/mech_$kk.ini" --summary "$OUT/mech_$kk.json" > "$OUT/mech_$kk.log" 2>&1 ||
        { echo "replay-step.sh: mechsim failed at iteration $k (see $OUT/mech_$kk.log)" >&2; exit 1; }
    cp "$OUT/m2f_out_$kk.h5" "$OUT/m2f_in_$k1.h5"
    echo "iteration $k: $(grep -c 'cut at' "$OUT/flow_$kk.log" || true) flow cuts," \
        "$(grep -c ' -> ' "$OUT/flow_$kk.log" || true) phase switches"
    if [ "$k" -gt 0 ]; then
        kp=$(printf %02d $((k - 1)))
        "$BIN/exchange" diff "$OUT/f2m_$kp.h5" "$OUT/f2m_$kk.h5" > "$OUT/diff_$kk.txt" 2>&1 || true
        grep -E "pore_pressure_effective|sat_hydrate|temperature" "$OUT/diff_$kk.txt" | sed 's/^/    /'
    fi
    k=$((k + 1))
done
