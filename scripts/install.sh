#!/usr/bin/env bash
# Install auvtrack with its FMU library: `cargo install` installs the
# executable only, and `auvtrack fmu` packs the library found beside it
# (docs/fmu.md). Extra arguments go to `cargo install` (e.g. --root DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo install --locked --path crates/auvtrack "$@"
cargo build --locked --release -p auvtrack-fmu
root="${CARGO_INSTALL_ROOT:-${CARGO_HOME:-$HOME/.cargo}}"
for ((i = 1; i <= $#; i++)); do
  if [ "${!i}" = "--root" ]; then
    j=$((i + 1))
    root="${!j}"
  fi
done
case "$(uname -s)" in
  Darwin) library=libauvtrack_fmu.dylib ;;
  MINGW* | MSYS* | CYGWIN*) library=auvtrack_fmu.dll ;;
  *) library=libauvtrack_fmu.so ;;
esac
target="${CARGO_TARGET_DIR:-target}"
cp "$target/release/$library" "$root/bin/"
echo "installed $root/bin/auvtrack and $root/bin/$library"
