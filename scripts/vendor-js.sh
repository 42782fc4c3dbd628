#!/usr/bin/env bash
# The JavaScript libraries embedded in report.html (crates/auvtrack-plot/vendor/),
# fetched from the npm registry with `npm pack` and checked against the
# SHA-256 sums recorded here.
#
#   bash scripts/vendor-js.sh          verify the vendored files (no network)
#   bash scripts/vendor-js.sh fetch    download the packages again and re-extract them
#
# To move to a new version: change the version below, run `fetch` (it stops at
# the first checksum that differs and prints the new one), review the new
# files and their licences, and update the sums and the paths in
# crates/auvtrack-plot/src/report/mod.rs.
set -euo pipefail
cd "$(dirname "$0")/.."
vendor=crates/auvtrack-plot/vendor

# package@version | SHA-256 of the npm tarball | file taken from it | what it is
packages=(
  "uplot@1.6.32|4b8a8191e425658e3ea8c8c1314b0fc679c861ee3a1af2b20c7b16ba50b5133d|package/dist/uPlot.iife.min.js|UPLOT_JS"
  "uplot@1.6.32|4b8a8191e425658e3ea8c8c1314b0fc679c861ee3a1af2b20c7b16ba50b5133d|package/dist/uPlot.min.css|UPLOT_CSS"
  "uplot@1.6.32|4b8a8191e425658e3ea8c8c1314b0fc679c861ee3a1af2b20c7b16ba50b5133d|package/LICENSE|UPLOT_LICENSE"
)

if [ "${1:-}" = fetch ]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  for entry in "${packages[@]}"; do
    IFS='|' read -r spec tar_sum file _ <<<"$entry"
    name=${spec%@*}
    version=${spec##*@}
    dir="$vendor/${name}-${version}"
    tarball="$tmp/${name}-${version}.tgz"
    if [ ! -f "$tarball" ]; then
      (cd "$tmp" && npm pack --silent "$spec" >/dev/null)
      echo "$tar_sum  $tarball" | sha256sum --check --quiet ||
        { echo "tarball of $spec: checksum differs: $(sha256sum "$tarball")"; exit 1; }
      mkdir -p "$tmp/$name-$version"
      tar xzf "$tarball" -C "$tmp/$name-$version"
    fi
    mkdir -p "$dir"
    cp "$tmp/$name-$version/$file" "$dir/$(basename "$file")"
  done
fi

# Verify every vendored file against SHA256SUMS.
(cd "$vendor" && sha256sum --check --quiet SHA256SUMS)
echo "vendored JavaScript verified: $(wc -l <"$vendor/SHA256SUMS") files match $vendor/SHA256SUMS"
