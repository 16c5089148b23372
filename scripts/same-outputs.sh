#!/usr/bin/env bash
# Byte-identity of two ridelab binaries' outputs: the same simulate (every shipped
# scenario), tune, frequency, robustness and compare commands run with OLD and NEW, and
# every output file compared (wall times masked: history.csv's time columns, the timing
# keys of results.json and the timing rows of report.md; run.json and checkpoints left
# out). Prints `same NAME` or `DIFF NAME FILE` per command.
#
#     scripts/same-outputs.sh OLD_BINARY NEW_BINARY [NAME_FILTER]
#
# Run it before and after a change meant to keep the outputs (e.g. a faster kernel).
OLD=$(realpath "$1"); NEW=$(realpath "$2"); FILTER=${3:-}
S="$(cd "$(dirname "$0")/../scenarios" && pwd)"
R="${TMPDIR:-/tmp}/ridelab-same-outputs"; rm -rf "$R"; mkdir -p "$R"
run() { # name, args...
  local name=$1; shift
  [ -n "$FILTER" ] && [[ $name != *$FILTER* ]] && return
  for b in old new; do
    local bin=$OLD; [ $b = new ] && bin=$NEW
    mkdir -p $R/$b/$name
    (cd $R/$b/$name && $bin "$@" --out . >stdout 2>stderr; echo $? > rc)
  done
  # compare all files except those with times
  local bad=0
  for f in $(cd $R/old/$name && find . -type f | sort); do
    case $f in *stderr|*stdout|*report.html|*run.json|*.lock|*checkpoint.json) continue;; esac
    case $f in
      *history.csv) a=$(cut -d, -f1-5 $R/old/$name/$f); b=$(cut -d, -f1-5 $R/new/$name/$f 2>/dev/null)
                    [ "$a" = "$b" ] || { echo "DIFF $name $f"; bad=1; } ;;
      *results.json|*report.md) f1=$(grep -vE '^ *"(simulate|simulate_tuned|tuning|tune|frequency|robustness|figures|total|traces|report|seconds|evaluation_seconds)": [0-9.e-]+,?$|^\| (simulating|frequency|rendering|total|tuning|robustness).* \| [0-9.]+ \|$' $R/old/$name/$f); f2=$(grep -vE '^ *"(simulate|simulate_tuned|tuning|tune|frequency|robustness|figures|total|traces|report|seconds|evaluation_seconds)": [0-9.e-]+,?$|^\| (simulating|frequency|rendering|total|tuning|robustness).* \| [0-9.]+ \|$' $R/new/$name/$f)
                    [ "$f1" = "$f2" ] || { echo "DIFF $name $f"; bad=1; } ;;
      *) if ! cmp -s $R/old/$name/$f $R/new/$name/$f; then echo "DIFF $name $f"; bad=1; fi ;;
    esac
  done
  [ $bad = 0 ] && echo "same $name ($(cd $R/old/$name && find . -type f | wc -l) files, rc $(cat $R/old/$name/rc)/$(cat $R/new/$name/rc))"
}
for s in paper quanser-rig quanser-rig-uncertain iso8608-class-c lqr mismatch passive skyhook smc smc-boundary-layer csv-road half-car; do
  run sim-$s simulate $S/$s.toml
done
run tune-hosmc tune $S/paper.toml --controller hosmc --pop 40 --gen 20 --seed 3
run tune-smc-unc tune $S/quanser-rig-uncertain.toml --controller smc --pop 20 --gen 5
run tune-half tune $S/half-car.toml --controller hosmc --pop 20 --gen 5
run freq frequency $S/paper.toml --controllers passive,hosmc
run freq-half frequency $S/half-car.toml --controllers passive,smc
run rob robustness $S/quanser-rig-uncertain.toml --samples 30 --controllers passive,hosmc
run cmp-quanser compare $S/quanser-rig.toml
run tune-aw tune $S/quanser-rig-uncertain.toml --controller hosmc --pop 20 --gen 4 --seed 5
run cmp-tune compare $S/quanser-rig-uncertain.toml --tune --pop 8 --gen 2 --samples 3 --set simulation.duration=2 --set frequency.points=4
