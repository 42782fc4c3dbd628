#!/bin/bash
# CPU time of the README's two commands on a fresh clone (the book's
# performance page, "Building"): bash scripts/build-cpu.sh CLONE LABEL
# writes /tmp/bt-LABEL-{release,testbuild,testrun}.time (user, system and
# wall seconds). Run it on two fresh clones at the same time to compare
# two commits on a shared machine.
set -u
cd "$1" || exit 1
unset CARGO_TARGET_DIR
T="/usr/bin/time -f"
$T "$2 release: user %U sys %S wall %e" -o "/tmp/bt-$2-release.time" cargo run --release --timings -- run > "/tmp/bt-$2-release.log" 2>&1
$T "$2 testbuild: user %U sys %S wall %e" -o "/tmp/bt-$2-testbuild.time" cargo test --no-run --timings > "/tmp/bt-$2-testbuild.log" 2>&1
$T "$2 testrun: user %U sys %S wall %e" -o "/tmp/bt-$2-testrun.time" cargo test > "/tmp/bt-$2-test.log" 2>&1
