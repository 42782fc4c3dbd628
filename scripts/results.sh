#!/usr/bin/env bash
# The commands behind the tables of the book's Results chapter
# (docs/book/src/results.md), in its order. Each writes into runs/ (or
# OUT=DIR). Full length the campaigns and tunings take up to an hour on
# two cores; --quick runs each with few runs and a small budget, to check
# that the commands still work (its numbers are not the book's).
#
#   bash scripts/results.sh [--quick]
#   AUVTRACK=target/debug/auvtrack bash scripts/results.sh --quick   # a built binary
set -euo pipefail
cd "$(dirname "$0")/.."
quick=0
if [ "${1:-}" = "--quick" ]; then quick=1; fi
out="${OUT:-runs/results}"
if [ -n "${AUVTRACK:-}" ]; then
  at="$AUVTRACK"
else
  cargo build --release -p auvtrack
  at=target/release/auvtrack
fi
mc_runs=1000; remus_runs=500; tune_runs=50; budget=1000; remus_budget=300
if [ "$quick" = 1 ]; then mc_runs=20; remus_runs=10; tune_runs=5; budget=8; remus_budget=8; fi
ok() { "$@" || [ $? -eq 1 ]; }  # exit 1: some run ended early, files complete

# The paper study (the book test compares this table with the book's).
ok $at run paper --no-plots --out "$out/paper" --force
# Beyond the paper: the effect scenarios.
for s in saturation thruster-fault sensor-noise current waypoints; do
  ok $at run "$s" --no-plots --quiet --out "$out/$s" --force
done
# REMUS 100.
ok $at run remus100-helix --no-plots --quiet --out "$out/remus100-helix" --force
ok $at mc remus100-mc --runs "$remus_runs" --seed 1 --quiet --no-plots --out "$out/remus100-mc" --force
# Monte Carlo and the robust guidance options (the single-option rows are
# paper-mc with that one key set; see the chapter).
for s in paper-mc paper-mc-robust heading-mc heading-mc-robust; do
  ok $at mc "$s" --runs "$mc_runs" --seed 1 --quiet --no-plots --jobs 2 --out "$out/$s" --force
done
# Tuning (log scales over the k-gains as in the chapter).
gains=(--param controller.gains.k1=0.05..1.5 --param controller.gains.k2=0.05..1.5
  --param controller.gains.k3=0.05..1.5 --param controller.gains.k4=0.2..5
  --param controller.gains.k5=0.2..5 --param controller.gains.k6=0.5..10)
logs=(--log-scale controller.gains.k1 controller.gains.k2 controller.gains.k3
  controller.gains.k4 controller.gains.k5 controller.gains.k6 controller.gains.k7 controller.gains.k8)
$at tune paper-mc "${gains[@]}" --param controller.gains.k7=0.5..10 --param controller.gains.k8=0.5..10 \
  "${logs[@]}" --runs "$tune_runs" --seed 1 --budget "$budget" --duration 30 --quiet --no-plots \
  --out "$out/paper-mc-tune" --force
$at tune paper-mc-robust "${gains[@]}" --param controller.gains.k7=0.5..10 --param controller.gains.k8=0.5..10 \
  --param controller.guidance.max_loop_gain=0.3..0.8 --param controller.guidance.relaxed_loop_gain=0.81..1.2 \
  --param controller.guidance.soft_linear=0.3..0.85 \
  "${logs[@]}" --runs "$tune_runs" --seed 1 --budget "$budget" --duration 30 --quiet --no-plots \
  --out "$out/paper-mc-robust-tune" --force
$at tune remus100-mc "${gains[@]}" --param controller.gains.k7=0.5..3 --param controller.gains.k8=0.5..3 \
  "${logs[@]}" --runs "$tune_runs" --seed 1 --budget "$remus_budget" --duration 60 --quiet --no-plots \
  --out "$out/remus100-mc-tune" --force
echo "results in $out"
